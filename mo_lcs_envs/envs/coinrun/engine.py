"""The CoinRun engine: OpenAI's 2018 ``coinrun.cpp`` agent physics, re-implemented in pure Python.

One engine serves every level. Units are cells and ``y`` points up (level row ``r`` of a level drawn
top-first is ``y = H - 1 - r``). The state ``(x, y, vx, vy, spring)`` is IEEE-754 single precision: every
arithmetic result is rounded to float32 (through a one-slot ``array("f")``, which is much cheaper than
numpy scalars), and the constants are the float32 values of the C++ ``float`` constants, so that traces
match the compiled engine bit for bit.

Two physics variants:

- ``"coinrun2018"`` (default): the original engine. The jump spring charges while jump is held on the
  ground and the jump fires when it is *released*; two half-steps per step, each vertical then
  horizontal; crates are one-way platforms.
- ``"procgen"``: procgen's CoinRun variant: the agent is a 1 x 1.1574 box centred on ``(x, y)``, the jump
  fires as soon as jump is pressed on the ground (so holding jump re-jumps on every landing), air
  acceleration 0.015, and the motion is split in at least 4 per-axis sub-steps. Crates stay one-way
  platforms so that the same levels mean the same thing under both physics.

The engine knows nothing about rewards: it reports what happened in ``collected`` (the coins touched in
the last step, as ``(row, col, char)``), ``dead`` (a lethal cell was touched) and ``done`` (a coin in
``terminal_coins`` was collected, or the agent died). It is the first of CoinRun's four layers: engine,
then decisions (``search.py``), then the task's rewards (``tasks.py``), then the env (``env.py``); see
``docs/coinrun.md``.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Callable, Iterable, Sequence
from typing import Any, NamedTuple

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

# --- procgen variant (procgen's coinrun.cpp and basic-abstract-game.cpp, see docs/coinrun.md) ----------
PG_RX = HALF  # agent->rx
PG_RY = f32(0.5787)  # agent->ry: the box is 1 x 1.1574, centred on (x, y)
PROCGEN_HALF_HEIGHT = PG_RY
PROCGEN_HEIGHT = f32(2.0 * PG_RY)
PG_MARGIN = f32(0.98)  # sub_step tests the corners at 0.98 rx, 0.98 ry
PG_RX98 = f32(PG_MARGIN * PG_RX)
PG_RY98 = f32(PG_MARGIN * PG_RY)
PG_SUPPORT_DX = 0.5 - 0.01  # set_action_xy: the feet tested at (x -+ (rx - .01), y - (ry + .01)), in double
PG_SUPPORT_DY = PG_RY + 0.01
PG_TOUCH_RX = f32(PG_RX - f32(0.001))  # check_grid_collisions: the box shrunk by 0.001
PG_TOUCH_RY = f32(PG_RY - f32(0.001))
PG_GROUND_KEEP = f32(1.0 - MIX_RATE)  # update_agent_velocity on support: vx = 0.8 vx + 0.1 dx
PG_GROUND_ACCEL = f32(MIX_RATE * MAX_SPEED)  # 0.1, also the speed below which vx is zeroed
PG_AIR_MIX = f32(MIX_RATE * AIR_CONTROL)  # 0.03 in the air
PG_AIR_KEEP = f32(1.0 - PG_AIR_MIX)  # 0.97
PG_AIR_ACCEL = f32(PG_AIR_MIX * MAX_SPEED)  # 0.015, also the speed below which vx is zeroed
PG_CRATE_RSUM_Y = f32(HALF + PG_RY)  # crate.ry + agent.ry
PG_CRATE_HX = f32(f32(HALF + PG_RX) + f32(-0.001))  # has_collision(agent, crate, -0.001)
PG_CRATE_HY = f32(PG_CRATE_RSUM_Y + f32(-0.001))
_PG_PCT = [0.0] + [f32(1.0 / k) for k in range(1, 16)]
_PG_FRAC = [[]] + [[f32(c / k) for c in range(k + 1)] for k in range(1, 16)]
_PG_XY = (0, 1)
_PG_YX = (1, 0)

# Padding of wall cells around the level, so that every lookup the physics makes is in range.
PAD = 3


def _pg_flush(
    pos: float,
    moved: float,
    forward: bool,
    r: float,
    span_of: Callable[[float], tuple[int, int]],
    span: tuple[int, int],
) -> tuple[float, tuple[int, int]]:
    """procgen's ``sub_step`` after a blocked move from ``pos`` to ``moved`` along one axis: the box of
    half-size ``r`` put flush against the cell border it crossed (moving ``forward``: towards larger
    coordinates). Returns the new position and the cells ``span_of`` it gives its corners (``span``,
    theirs before the move, if the box is back where it was)."""
    slot = _SLOT
    if forward:
        slot[0] = moved + r
        slot[0] = math.floor(slot[0]) - r
    else:
        slot[0] = moved - r
        slot[0] = math.ceil(slot[0]) + r
    flush = slot[0]
    return flush, (span if flush == pos else span_of(flush))


class LevelTables(NamedTuple):
    """The padded cell tables the physics reads, one byte per cell at the flat index
    ``CoinRunEngine.index(cx, cy)``: for code that steps many agents on one level at once (``batch.py``)."""

    wall: bytes
    crate: bytes
    lethal: bytes
    terminal: bytes  # 1 at the coins whose collection ends the episode
    coins: bytes  # the coin char's code (``ord``) where a coin starts, else 0
    stride: int  # the padded row length: one row up is ``index + stride``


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
        self._special = bytearray(1 if (self._coin_start[i] or self._lethal[i]) else 0 for i in range(size))
        self._has_crates = any(self._crate)
        # procgen: whether a crate (for _pg_crates) or a coin or lethal cell (for the touch test) lies among
        # the 3x3 cells around the cell (int(x), int(y)) of the box's centre, the only ones the box can reach
        self._crate_near = self._near(self._crate)
        self._special_near = self._near(self._special)
        self.x = self.y = self.vx = self.vy = self.spring = 0.0
        self.supported = False
        self.on_crate = False  # procgen's is_on_crate: landed on a crate in the last step
        self.dead = False
        self.done = False
        self.collected: list[tuple[int, int, str]] = []
        self._step = self._step_procgen if physics == "procgen" else self._step_2018

    # ------------------------------------------------------------------ geometry
    def _near(self, cells: bytearray) -> bytearray:
        """1 at every flat index within one cell (diagonals included) of a non-zero entry of ``cells``."""
        near = bytearray(len(cells))
        for i, flag in enumerate(cells):
            if flag:
                for ry in (-1, 0, 1):
                    for rx in (-1, 0, 1):
                        j = i + ry * self.stride + rx
                        if 0 <= j < len(cells):
                            near[j] = 1
        return near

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
        """The agent's cell ``(row, col)``: ``col = floor(x)``, ``row = H - 1 - floor(y)`` for the box's
        bottom-left corner ``(x, y)``. Thesis §5.3.1: a position in ``x = [0, 1), y = [0, 1)`` is the
        state of that cell; the de-aliasing markers of §5.3.2 were placed for this mapping."""
        x, y = self.corner()
        return self.height - 1 - math.floor(y), math.floor(x)

    def level_tables(self) -> LevelTables:
        """The level as the physics reads it (walls, crates, lethal cells, coins), padded with walls."""
        return LevelTables(bytes(self._wall), bytes(self._crate), bytes(self._lethal), bytes(self._terminal),
                           bytes(self._coin_start), self.stride)  # fmt: skip

    def coin_present(self, row: int, col: int) -> bool:
        """Whether the level cell ``(row, col)`` holds a coin that has not been collected."""
        return bool(self._coin[self.index(col, self.height - 1 - row)])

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
        self.supported = self.on_crate = False
        self.dead = self.done = False
        self.collected = []
        self._coin[:] = self._coin_start

    def key(self) -> tuple:
        """Everything the future depends on: the float32 state and the coins left (for searches)."""
        return (self.x, self.y, self.vx, self.vy, self.spring, self.on_crate, bytes(self._coin))

    def get_state(self) -> tuple:
        return (self.x, self.y, self.vx, self.vy, self.spring, self.supported, self.on_crate, self.dead,
                self.done, bytes(self._coin))  # fmt: skip

    def set_state(self, state: tuple) -> None:
        (self.x, self.y, self.vx, self.vy, self.spring, self.supported, self.on_crate, self.dead, self.done,
         coins) = state  # fmt: skip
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
            # the jump fires when jump is released (docs/coinrun.md)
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
            # A coin or a lethal cell touched here ends the episode but not the step: coinrun.cpp's
            # half-step loop stops only when both velocities are zero, so the agent completes its move.
            self._touch((int(y) + PAD) * stride + ix + PAD)
            if vx == 0.0 and vy == 0.0:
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
    def _pg_corner_cols(self, x: float) -> tuple[int, int]:
        slot = _SLOT
        slot[0] = x - PG_RX98
        a = int(slot[0])
        slot[0] = x + PG_RX98
        return a, int(slot[0])

    def _pg_corner_rows(self, y: float) -> tuple[int, int]:
        """Padded row offsets of the box corners' rows (procgen's ``0.98 * ry`` collision margin)."""
        slot, stride = _SLOT, self.stride
        slot[0] = y - PG_RY98
        a = int(slot[0])
        slot[0] = y + PG_RY98
        return (a + PAD) * stride + PAD, (int(slot[0]) + PAD) * stride + PAD

    def _pg_crates(
        self, x: float, y: float, vy: float, ady: int, last_y: float, depth: int
    ) -> tuple[float, float]:
        """procgen's entity loop of a vertical ``sub_step`` for the crates (one-way platforms).

        A crate overlapping the box (``has_collision`` with margin -0.001) blocks it only while the agent
        falls (``vy < 0``), is not pressing down, and its feet were on or above the crate's top at the end
        of the previous step (``last_agent_y``); then ``push_obj`` moves the agent onto the crate (a nested
        ``sub_step``, depth at most 5) and zeroes ``vy`` (``coinrun.cpp`` ``is_blocked_ents``). Returns
        ``(y, pushed)``; sets ``self._pg_pushed_vy`` semantics through the caller (``vy = 0`` if pushed).
        """
        if vy >= 0.0 or ady < 0:
            return y, 0.0
        slot, crate, stride = _SLOT, self._crate, self.stride
        cx0 = int(x)
        cy0 = int(y)
        pushed = 0.0
        for cy in (cy0 + 1, cy0, cy0 - 1):  # the only rows and columns a crate can overlap the box from
            row = (cy + PAD) * stride + PAD
            for cx in (cx0 - 1, cx0, cx0 + 1):
                if not crate[row + cx]:
                    continue
                slot[0] = x - (cx + 0.5)
                if not -PG_CRATE_HX < slot[0] < PG_CRATE_HX:
                    continue
                ccy = cy + 0.5
                slot[0] = y - ccy
                if not -PG_CRATE_HY < slot[0] < PG_CRATE_HY:
                    continue
                slot[0] = cy + 1.0 + PG_RY  # crate.y + crate.ry (exact) + agent.ry
                if slot[0] > last_y:
                    continue
                self.on_crate = True
                pushed = 1.0
                if depth <= 4:
                    d = y - ccy
                    sign = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else 0.0)
                    slot[0] = PG_CRATE_RSUM_Y * sign + ccy - y
                    y, _ = self._pg_vertical(x, y, vy, slot[0], ady, last_y, depth + 1)
                vy = 0.0  # push_obj zeroes vy, so the later crates of the loop never block
                return y, pushed
        return y, pushed

    def _pg_vertical(
        self, x: float, y: float, vy: float, dy: float, ady: int, last_y: float, depth: int
    ) -> tuple[float, bool]:
        """A general vertical ``sub_step`` (used for pushes and at crates; the hot loop inlines the rest)."""
        slot, wall = _SLOT, self._wall
        slot[0] = y + dy
        ny = slot[0]
        cl, cr = self._pg_corner_cols(x)
        rb, rt = self._pg_corner_rows(ny)
        blocked = wall[rb + cl] or wall[rb + cr] or wall[rt + cl] or wall[rt + cr]
        if blocked:
            ny, _ = _pg_flush(y, ny, dy > 0.0, PG_RY, self._pg_corner_rows, (rb, rt))
        if self._has_crates:
            ny, pushed = self._pg_crates(x, ny, vy, ady, last_y, depth)
            if pushed:
                blocked = True
        return ny, bool(blocked)

    def _step_procgen(self, action: int) -> None:
        """One step of procgen's ``CoinRun::game_step`` (``coinrun.cpp`` + ``basic-abstract-game.cpp``)."""
        dx, ady = _DX[action], _DY[action]
        slot, wall, stride = _SLOT, self._wall, self.stride
        x, y, vx, vy = self.x, self.y, self.vx, self.vy
        last_y = y  # last_agent_y: the agent's y at the end of the previous step
        # -- CoinRun::set_action_xy: support = a wall under either foot or a crate landed on, and vy == 0
        slot[0] = y - PG_SUPPORT_DY
        row = (int(slot[0]) + PAD) * stride + PAD
        slot[0] = x - PG_SUPPORT_DX
        a = int(slot[0])
        slot[0] = x + PG_SUPPORT_DX
        support = (self.on_crate or wall[row + a] or wall[row + int(slot[0])]) and vy == 0.0
        self.on_crate = False
        if not support and ady > 0:
            ady = 0  # no jump in the air
        # -- CoinRun::update_agent_velocity: vx mixes towards dx at the ground's or the air's rate and is
        # zeroed below one step of it; a jump (only ever supported: see above) or gravity for vy
        keep, accel = (PG_GROUND_KEEP, PG_GROUND_ACCEL) if support else (PG_AIR_KEEP, PG_AIR_ACCEL)
        slot[0] = keep * vx
        if dx:
            slot[0] = slot[0] + accel * dx
        vx = slot[0]
        if -accel < vx < accel:
            vx = 0.0
        if ady > 0:
            vy = MAX_JUMP
            if self.jump_noise is not None:
                vx, vy = self._noisy_jump(vx)
        else:
            if ady < 0 and support:  # down on support pushes down; in the air it does nothing
                slot[0] = vy + ady * 0.2
                vy = slot[0]
            slot[0] = vy - GRAVITY
            vy = slot[0]
        vy = MAX_JUMP if vy > MAX_JUMP else (-MAX_JUMP if vy < -MAX_JUMP else vy)
        # -- BasicAbstractGame::basic_step_object: n = max(4, int(4 |v|)) sub-steps of 1/n of the velocity
        sq = vx * vx + vy * vy
        if sq < 1.5:
            n = 4
        else:
            slot[0] = vx * vx
            sx2 = slot[0]
            slot[0] = vy * vy
            slot[0] = sx2 + slot[0]
            n = int(math.sqrt(slot[0]) * 4.0)
            if n < 4:
                n = 4
        pct = _PG_PCT[n]
        if ady:
            x_first = False
        elif dx:
            x_first = True
        else:
            x_first = abs(vx) >= abs(vy)  # procgen breaks an exact tie at random; x first here
        axes = _PG_XY if x_first else _PG_YX
        slot[0] = pct * vx
        sx = slot[0]
        slot[0] = pct * vy
        sy = slot[0]
        crate_near = self._crate_near if self._has_crates else None
        slot[0] = x - PG_RX98
        cl = int(slot[0])
        slot[0] = x + PG_RX98
        cr = int(slot[0])
        slot[0] = y - PG_RY98
        rb = (int(slot[0]) + PAD) * stride + PAD
        slot[0] = y + PG_RY98
        rt = (int(slot[0]) + PAD) * stride + PAD
        free_x = free_y = 0
        for k in range(n):
            x0, y0, vy0, sy0 = x, y, vy, sy
            hit_x = hit_y = False
            for axis in axes:
                if axis == 0 and sx != 0.0:
                    # horizontal sub-step: blocked by walls only, then flush against the wall
                    slot[0] = x + sx
                    nx = slot[0]
                    slot[0] = nx - PG_RX98
                    ncl = int(slot[0])
                    slot[0] = nx + PG_RX98
                    ncr = int(slot[0])
                    if wall[rb + ncl] or wall[rb + ncr] or wall[rt + ncl] or wall[rt + ncr]:
                        x, (cl, cr) = _pg_flush(x, nx, sx > 0.0, PG_RX, self._pg_corner_cols, (cl, cr))
                        hit_x = True
                    else:
                        x, cl, cr = nx, ncl, ncr
                    continue
                # vertical sub-step (the x sub-step of a zero vx counts as one, as in procgen)
                d = sy if axis == 1 else 0.0
                if d != 0.0:
                    slot[0] = y + d
                    ny = slot[0]
                    slot[0] = ny - PG_RY98
                    nrb = (int(slot[0]) + PAD) * stride + PAD
                    slot[0] = ny + PG_RY98
                    nrt = (int(slot[0]) + PAD) * stride + PAD
                else:
                    ny, nrb, nrt = y, rb, rt
                blocked = wall[nrb + cl] or wall[nrb + cr] or wall[nrt + cl] or wall[nrt + cr]
                if blocked:
                    y, (rb, rt) = _pg_flush(y, ny, d > 0.0, PG_RY, self._pg_corner_rows, (rb, rt))
                else:
                    y, rb, rt = ny, nrb, nrt
                if (
                    crate_near is not None
                    and vy < 0.0
                    and ady >= 0
                    and crate_near[(int(y) + PAD) * stride + int(x) + PAD]
                ):
                    y2, pushed = self._pg_crates(x, y, vy, ady, last_y, 0)
                    if pushed:
                        blocked = True
                        vy = sy = 0.0
                        if y2 != y:
                            y = y2
                            rb, rt = self._pg_corner_rows(y)
                if blocked:
                    if axis == 0:
                        hit_x = True
                    else:
                        hit_y = True
            # A sub-step that moved nothing (standing, pressed against a wall) leaves the next ones the same
            # state to start from, so they repeat it exactly: count them with it and stop.
            still = x == x0 and y == y0 and vy == vy0 and sy == sy0
            times = n - k if still else 1
            if not hit_x:
                free_x += times
            if not hit_y:
                free_y += times
            if still or (hit_x and hit_y):
                break
        if free_x != n:
            slot[0] = vx * _PG_FRAC[n][free_x]
            vx = slot[0]
        if free_y != n:
            slot[0] = vy * _PG_FRAC[n][free_y]
            vy = slot[0]
        self.x, self.y, self.vx, self.vy = x, y, vx, vy
        self.spring = 0.0
        self.supported = bool(support)
        # -- BasicAbstractGame::check_grid_collisions: the box shrunk by 0.001 touches coins and lava
        if not self._special_near[(int(y) + PAD) * stride + int(x) + PAD]:
            return
        slot[0] = x - PG_TOUCH_RX
        c0 = int(slot[0])
        slot[0] = x + PG_TOUCH_RX
        c1 = int(slot[0])
        slot[0] = y - PG_TOUCH_RY
        r0 = int(slot[0])
        slot[0] = y + PG_TOUCH_RY
        r1 = int(slot[0])
        special = self._special
        for c in range(c0, c1 + 1):
            for r in range(r0, r1 + 1):
                i = (r + PAD) * stride + c + PAD
                if special[i]:
                    self._touch_cell(i)

    def _touch_cell(self, i: int) -> None:
        code = self._coin[i]
        if code:
            self._coin[i] = 0
            cy, cx = divmod(i, self.stride)
            self.collected.append((self.height - 1 - (cy - PAD), cx - PAD, chr(code)))
            if self._terminal[i]:
                self.done = True
        if self._lethal[i]:
            self.dead = self.done = True
