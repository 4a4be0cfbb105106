"""The CoinRun engine: OpenAI's 2018 ``coinrun.cpp`` agent physics, re-implemented in pure Python (SPEC §3).

One engine serves every level. Units are cells and ``y`` points up (level row ``r`` of a level drawn
top-first is ``y = H - 1 - r``). The state ``(x, y, vx, vy, spring)`` is IEEE-754 single precision: every
arithmetic result is rounded to float32 (through a one-slot ``array("f")``, which is much cheaper than
numpy scalars), and the constants are the float32 values of the C++ ``float`` constants, so that traces
match the compiled engine bit for bit.

Two physics variants:

- ``"coinrun2018"`` (default): the original engine. The jump spring charges while jump is held on the
  ground and the jump fires when it is *released*; two half-steps per step, each vertical then
  horizontal; crates are one-way platforms.
- ``"procgen"``: procgen's CoinRun variant: the agent is a 1 x 1.157 box centred on ``(x, y)``, the jump
  fires as soon as jump is pressed on the ground (so holding jump re-jumps on every landing), air
  acceleration 0.015, and the motion is split in at least 4 per-axis sub-steps. Crates stay one-way
  platforms so that the same levels mean the same thing under both physics.

The engine knows nothing about rewards: it reports what happened in ``collected`` (the coins touched in
the last step, as ``(row, col, char)``), ``dead`` (a lethal cell was touched) and ``done`` (a coin in
``terminal_coins`` was collected, or the agent died). The env turns those into rewards.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Callable, Iterable, Sequence
from typing import Any

# --- level codes of the 2018 engine ------------------------------------------------------------------
WALL_CHARS = frozenset("ASab")  # wall middle, wall surface and the two decorated wall variants
CRATE_CHARS = frozenset("#$&%")  # crates: one-way platforms
COIN_CHARS = frozenset("12")
LETHAL_CHARS = frozenset("^|P")  # lava surface, lava middle, spikes
SKY = "."
LEVEL_CHARS = frozenset(SKY) | WALL_CHARS | CRATE_CHARS | COIN_CHARS | LETHAL_CHARS
OUTSIDE = "A"  # outside the level reads (and collides) as wall

PHYSICS = ("coinrun2018", "procgen")
JUMP_NOISE = (None, "thesis")

# --- actions, thesis Table 5.1 -------------------------------------------------------------------------
ACTION_NAMES = ("nothing", "right", "left", "jump", "right-jump", "left-jump", "down")
ACTION_DELTAS: tuple[tuple[int, int], ...] = ((0, 0), (1, 0), (-1, 0), (0, 1), (1, 1), (-1, 1), (0, -1))
NOTHING, RIGHT, LEFT, JUMP, RIGHT_JUMP, LEFT_JUMP, DOWN = range(7)
N_ACTIONS = len(ACTION_DELTAS)
_DX = tuple(d[0] for d in ACTION_DELTAS)
_DY = tuple(d[1] for d in ACTION_DELTAS)

_SLOT = array("f", [0.0])


def f32(value: float) -> float:
    """``value`` rounded to the nearest IEEE-754 single (as a Python float)."""
    _SLOT[0] = value
    return _SLOT[0]


# --- constants of coinrun.cpp (float32) ----------------------------------------------------------------
GRAVITY = f32(0.2)
MAX_JUMP = f32(1.5)
MAX_SPEED = f32(0.5)
AIR_CONTROL = f32(0.15)
MIX_RATE = f32(0.2)
GROUND_DECAY = f32(1.0 - MIX_RATE)  # 0.8
GROUND_ACCEL = f32(MIX_RATE * MAX_SPEED)  # 0.1, also the speed below which the agent stops
AIR_ACCEL = f32(AIR_CONTROL * MIX_RATE)  # 0.03
AIR_DECAY = f32(1.0 - AIR_ACCEL)  # 0.97
SPRING_STEP = f32(MAX_JUMP / 4.0)  # 0.375
SPRING_DOWN = f32(-0.01)
FOOT_LEFT = f32(0.1)  # the feet tested when falling: x + 0.1 and x + 0.9
FOOT_RIGHT = f32(0.9)
HALF = f32(0.5)
# thesis eqs 5.4-5.5: vy = (0.8 + 0.2 u2) * 1.5, vx += (2 u1 - 1) * 0.25
NOISE_VY_BASE = f32(0.8)
NOISE_VY_SPAN = f32(0.2)
NOISE_VX_SPAN = f32(0.25)

# --- procgen variant -------------------------------------------------------------------------------------
PROCGEN_HEIGHT = f32(1.157)
PROCGEN_HALF_HEIGHT = f32(PROCGEN_HEIGHT / 2.0)
PROCGEN_AIR_ACCEL = f32(0.015)
PROCGEN_MIN_SUBSTEPS = 4
PROCGEN_SUBSTEP = 0.1  # at most this far per sub-step (cells), so no wall is ever skipped
_EPS = 1e-4  # contact tolerance of the procgen box tests

# Padding of wall cells around the level, so that every lookup the physics makes is in range.
PAD = 3


class CoinRunEngine:
    """The CoinRun agent on one level: float32 state, one ``step(action)`` per engine step.

    Args:
        rows: the level, top row first, in the 2018 codes (validated by the env, see ``check_level``).
        physics: ``"coinrun2018"`` or ``"procgen"``.
        jump_noise: ``None`` or ``"thesis"`` (then ``uniform`` is called twice per jump).
        terminal_coins: the coin cells ``(row, col)`` whose collection ends the episode; ``None`` means
            every coin does.
        uniform: a function returning a float in [0, 1), used only for ``jump_noise="thesis"``.
    """

    def __init__(
        self,
        rows: Sequence[str],
        *,
        physics: str = "coinrun2018",
        jump_noise: str | None = None,
        terminal_coins: Iterable[tuple[int, int]] | None = None,
        uniform: Callable[[], float] | None = None,
    ) -> None:
        self.rows = tuple(rows)
        self.height, self.width = len(self.rows), len(self.rows[0])
        self.physics = physics
        self.jump_noise = jump_noise
        self.uniform = uniform
        self.stride = self.width + 2 * PAD
        size = self.stride * (self.height + 2 * PAD)
        self._wall = bytearray(b"\x01" * size)
        self._crate = bytearray(size)
        self._lethal = bytearray(size)
        self._coin_start = bytearray(size)
        for r, line in enumerate(self.rows):
            for c, ch in enumerate(line):
                i = self.index(c, self.height - 1 - r)
                self._wall[i] = ch in WALL_CHARS
                self._crate[i] = ch in CRATE_CHARS
                self._lethal[i] = ch in LETHAL_CHARS
                self._coin_start[i] = ord(ch) if ch in COIN_CHARS else 0
        if terminal_coins is None:
            self._terminal = bytearray(self._coin_start)
        else:
            self._terminal = bytearray(size)
            for r, c in terminal_coins:
                self._terminal[self.index(c, self.height - 1 - r)] = 1
        self._coin = bytearray(self._coin_start)
        self.x = self.y = self.vx = self.vy = self.spring = 0.0
        self.supported = False
        self.dead = False
        self.done = False
        self.collected: list[tuple[int, int, str]] = []
        self._step = self._step_procgen if physics == "procgen" else self._step_2018

    # ------------------------------------------------------------------ geometry
    def index(self, cx: int, cy: int) -> int:
        """Flat index of the cell ``(cx, cy)`` (x right, y up) in the padded arrays."""
        return (cy + PAD) * self.stride + cx + PAD

    def spawn_position(self, row: int, col: int) -> tuple[float, float]:
        """``(x, y)`` of an agent standing in the cell ``(row, col)``."""
        cy = self.height - 1 - row
        if self.physics == "procgen":
            return f32(col + HALF), f32(cy + PROCGEN_HALF_HEIGHT)
        return float(col), float(cy)

    def corner(self) -> tuple[float, float]:
        """The bottom-left corner of the agent box (the 2018 engine's ``(x, y)``)."""
        if self.physics == "procgen":
            return self.x - HALF, self.y - PROCGEN_HALF_HEIGHT
        return self.x, self.y

    def cell(self) -> tuple[int, int]:
        """The agent's rounded cell ``(row, col)``: ``col = floor(x + 0.5)``, ``row = H - 1 - floor(y + 0.5)``
        for the box's bottom-left corner ``(x, y)`` (SPEC §3)."""
        x, y = self.corner()
        return self.height - 1 - math.floor(y + 0.5), math.floor(x + 0.5)

    def coin_state(self) -> bytes:
        """A cheap snapshot of which coins are left (changes only when one is collected)."""
        return bytes(self._coin)

    def coins_left(self) -> list[tuple[int, int, str]]:
        """The coins still in the level, as ``(row, col, char)``."""
        out = []
        for r in range(self.height):
            for c in range(self.width):
                code = self._coin[self.index(c, self.height - 1 - r)]
                if code:
                    out.append((r, c, chr(code)))
        return out

    # ------------------------------------------------------------------ state
    def reset(self, row: int, col: int) -> None:
        """Puts the agent at rest in the cell ``(row, col)`` and restores every coin."""
        self.x, self.y = self.spawn_position(row, col)
        self.vx = self.vy = self.spring = 0.0
        self.supported = False
        self.dead = self.done = False
        self.collected = []
        self._coin[:] = self._coin_start

    def key(self) -> tuple:
        """Everything the future depends on: the float32 state and the coins left (for searches)."""
        return (self.x, self.y, self.vx, self.vy, self.spring, bytes(self._coin))

    def get_state(self) -> tuple:
        return (self.x, self.y, self.vx, self.vy, self.spring, self.supported, self.dead, self.done,
                bytes(self._coin))  # fmt: skip

    def set_state(self, state: tuple) -> None:
        self.x, self.y, self.vx, self.vy, self.spring, self.supported, self.dead, self.done, coins = state
        self._coin[:] = coins
        self.collected = []

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        del state["_step"]  # a bound method: rebuilt on unpickling
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._step = self._step_procgen if self.physics == "procgen" else self._step_2018

    def step(self, action: int) -> None:
        """One engine step of ``action`` (an int in ``[0, 7)``, not checked here: the env checks it)."""
        self.collected = []
        self._step(action)

    # ------------------------------------------------------------------ coinrun2018
    def _touch(self, base: int) -> None:
        """Touches the 2x2 cells from flat index ``base``: coins are collected, lethal cells kill."""
        coin, stride = self._coin, self.stride
        for i in (base, base + 1, base + stride, base + stride + 1):
            code = coin[i]
            if code:
                coin[i] = 0
                cy, cx = divmod(i, stride)
                self.collected.append((self.height - 1 - (cy - PAD), cx - PAD, chr(code)))
                if self._terminal[i]:
                    self.done = True
            if self._lethal[i]:
                self.dead = self.done = True

    def _step_2018(self, action: int) -> None:
        dx, dy = _DX[action], _DY[action]
        slot = _SLOT
        wall, crate, stride = self._wall, self._crate, self.stride
        x, y, vx, vy, spring = self.x, self.y, self.vx, self.vy, self.spring
        supported = False
        if spring > 0.0 and vy == 0.0 and dy == 0:
            # the jump fires when jump is released (SPEC §3)
            vy = MAX_JUMP
            if self.jump_noise is not None:
                vx, vy = self._noisy_jump(vx)
            spring = 0.0
            supported = True
        else:
            slot[0] = vy - GRAVITY
            vy = slot[0]
        if vy > MAX_JUMP:
            vy = MAX_JUMP
        elif vy < -MAX_JUMP:
            vy = -MAX_JUMP
        if vx > MAX_SPEED:
            vx = MAX_SPEED
        elif vx < -MAX_SPEED:
            vx = -MAX_SPEED
        for _ in (0, 1):
            hvx, hvy = vx * HALF, vy * HALF  # exact in float32
            ix = int(x)
            if hvy < 0.0:
                slot[0] = y + hvy
                ny = slot[0]
                iny = int(ny)
                row = (iny + PAD) * stride + PAD
                slot[0] = x + FOOT_LEFT
                a = row + int(slot[0])
                slot[0] = x + FOOT_RIGHT
                b = row + int(slot[0])
                if wall[a] or wall[b] or ((crate[a] or crate[b]) and dy >= 0 and int(y) != iny):
                    y = float(iny + 1)
                    vy = 0.0
                    supported = True
                else:
                    y = ny
            elif hvy > 0.0:
                slot[0] = y + hvy
                ny = slot[0]
                slot[0] = ny + 1.0
                head = int(slot[0])
                row = (head + PAD) * stride + PAD
                slot[0] = x + FOOT_LEFT
                a = row + int(slot[0])
                slot[0] = x + FOOT_RIGHT
                b = row + int(slot[0])
                if wall[a] or wall[b]:
                    y = float(head - 1)
                    vy = 0.0
                else:
                    y = ny
            if hvx != 0.0:
                slot[0] = x + hvx
                nx = slot[0]
                row = (int(y) + PAD) * stride + PAD
                if hvx > 0.0:
                    slot[0] = nx + 1.0
                    c = int(slot[0])
                    if wall[row + c]:
                        x = float(c - 1)
                        vx = 0.0
                    else:
                        x = nx
                else:
                    c = int(nx)
                    if wall[row + c]:
                        x = float(c + 1)
                        vx = 0.0
                    else:
                        x = nx
            self._touch((int(y) + PAD) * stride + ix + PAD)
            if self.done or (vx == 0.0 and vy == 0.0):
                break
        if supported:
            if dy > 0:
                slot[0] = spring + SPRING_STEP
                spring = slot[0]
            elif dy < 0:
                spring = SPRING_DOWN
            elif spring < 0.0:
                spring = 0.0
            if spring > MAX_JUMP:
                spring = MAX_JUMP
            elif spring < -MAX_JUMP:
                spring = -MAX_JUMP
            slot[0] = GROUND_DECAY * vx
            vx = slot[0]
            if spring == 0.0 and dx:
                slot[0] = vx + GROUND_ACCEL * dx
                vx = slot[0]
            if -GROUND_ACCEL < vx < GROUND_ACCEL:
                vx = 0.0
        else:
            spring = 0.0
            slot[0] = AIR_DECAY * vx
            slot[0] = slot[0] + AIR_ACCEL * dx
            vx = slot[0]
        self.x, self.y, self.vx, self.vy, self.spring = x, y, vx, vy, spring
        self.supported = supported

    def _noisy_jump(self, vx: float) -> tuple[float, float]:
        """The thesis' jump shift (eqs 5.4-5.5): a random take-off speed and horizontal kick."""
        if self.uniform is None:
            raise RuntimeError("jump_noise='thesis' needs a uniform() source of randomness")
        u1, u2 = self.uniform(), self.uniform()
        vy = f32(f32(NOISE_VY_BASE + f32(NOISE_VY_SPAN * f32(u2))) * MAX_JUMP)
        vx = f32(vx + f32(f32(2.0 * f32(u1) - 1.0) * NOISE_VX_SPAN))
        return min(max(vx, -MAX_SPEED), MAX_SPEED), vy

    # ------------------------------------------------------------------ procgen
    def _box_cells(self, x: float, y: float) -> tuple[range, range]:
        """The cell columns and rows (y up) the procgen box centred on ``(x, y)`` overlaps."""
        left, right = x - HALF + _EPS, x + HALF - _EPS
        bottom, top = y - PROCGEN_HALF_HEIGHT + _EPS, y + PROCGEN_HALF_HEIGHT - _EPS
        return range(math.floor(left), math.floor(right) + 1), range(math.floor(bottom), math.floor(top) + 1)

    def _box_hits(self, x: float, y: float, mask: bytearray) -> bool:
        cols, rows = self._box_cells(x, y)
        return any(mask[self.index(c, r)] for r in rows for c in cols)

    def _on_ground(self, x: float, y: float, dropping: bool) -> bool:
        """A wall (or, unless dropping, a crate whose top the feet rest on) right under the box."""
        feet = y - PROCGEN_HALF_HEIGHT
        below = math.floor(feet - 2 * _EPS)
        if abs(feet - (below + 1)) > 2 * _EPS:
            return False
        cols, _ = self._box_cells(x, y)
        for c in cols:
            i = self.index(c, below)
            if self._wall[i] or (self._crate[i] and not dropping):
                return True
        return False

    def _step_procgen(self, action: int) -> None:
        dx, dy = _DX[action], _DY[action]
        x, y, vx, vy = self.x, self.y, self.vx, self.vy
        dropping = dy < 0
        supported = self._on_ground(x, y, dropping)
        if supported:
            vx = f32(f32(GROUND_DECAY * vx) + GROUND_ACCEL * dx)
            if dy > 0:  # procgen jumps as soon as jump is pressed on the ground
                vy = MAX_JUMP
                if self.jump_noise is not None:
                    vx, vy = self._noisy_jump(vx)
            else:
                vy = f32(vy - GRAVITY)
        else:
            vx = f32(vx + PROCGEN_AIR_ACCEL * dx)
            vy = f32(vy - GRAVITY)
        vx = min(max(vx, -MAX_SPEED), MAX_SPEED)
        vy = min(max(vy, -MAX_JUMP), MAX_JUMP)
        n = max(PROCGEN_MIN_SUBSTEPS, math.ceil(max(abs(vx), abs(vy)) / PROCGEN_SUBSTEP))
        sx, sy = f32(vx / n), f32(vy / n)
        landed = False
        for _ in range(n):
            if sx != 0.0:
                nx = f32(x + sx)
                if self._box_hits(nx, y, self._wall):
                    # stop flush against the wall
                    nx = (
                        f32(math.floor(nx + HALF - _EPS) - HALF)
                        if sx > 0
                        else f32(math.floor(nx - HALF + _EPS) + 1 + HALF)
                    )
                    sx = vx = 0.0
                x = nx
            if sy != 0.0:
                ny = f32(y + sy)
                if sy < 0.0:
                    feet_before = y - PROCGEN_HALF_HEIGHT
                    feet = ny - PROCGEN_HALF_HEIGHT
                    floor_row = math.floor(feet)
                    cols, _ = self._box_cells(x, ny)
                    solid = False
                    for c in cols:
                        i = self.index(c, floor_row)
                        if self._wall[i] or (
                            self._crate[i] and not dropping and feet_before >= floor_row + 1 - _EPS
                        ):
                            solid = True
                    if solid:
                        ny = f32(floor_row + 1 + PROCGEN_HALF_HEIGHT)
                        sy = vy = 0.0
                        landed = True
                elif self._box_hits(x, ny, self._wall):
                    ny = f32(math.floor(ny + PROCGEN_HALF_HEIGHT - _EPS) - PROCGEN_HALF_HEIGHT)
                    sy = vy = 0.0
                y = ny
            self._touch_box(x, y)
            if self.done:
                break
        if landed and abs(vx) < GROUND_ACCEL and dx == 0:
            vx = 0.0
        self.x, self.y, self.vx, self.vy = x, y, vx, vy
        self.spring = 0.0
        self.supported = supported or landed

    def _touch_box(self, x: float, y: float) -> None:
        cols, rows = self._box_cells(x, y)
        for r in rows:
            for c in cols:
                i = self.index(c, r)
                code = self._coin[i]
                if code:
                    self._coin[i] = 0
                    self.collected.append((self.height - 1 - r, c, chr(code)))
                    if self._terminal[i]:
                        self.done = True
                if self._lethal[i]:
                    self.dead = self.done = True
