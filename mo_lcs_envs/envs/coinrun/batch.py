"""Many CoinRun agents on one level, stepped together: the engine of ``engine.py`` on arrays.

:func:`step_2018` is ``CoinRunEngine._step_2018`` (with its ``_touch`` and ``_noisy_jump``) for a batch of
agents, each with its own state and its own coins, written once in the subset of Python that numba
compiles. Every stored value and every constant is a float32 and every integer is converted explicitly,
so each arithmetic result is rounded to float32 exactly where the scalar engine rounds it; run compiled
(numba, optional, imported on first use) or uncompiled over numpy float32 scalars (the same function),
it gives the scalar engine's states bit for bit (``tests/test_vector_coinrun.py`` checks both against
the scalar engine). ``physics="procgen"`` has no batched step: :class:`AgentBatch` then steps one scalar
engine per agent.

:meth:`AgentBatch.decide` is ``search.decide`` (one decision: ``n1`` engine steps of the action, then
``n2`` of *nothing*, thesis §5.3.3) for the whole batch. With ``jump_noise="thesis"`` the two uniforms of
a jump (thesis eqs 5.4-5.5) are drawn, before each engine step, from the ``uniform`` of each agent whose
jump is about to fire, in the order the scalar engine draws them.

The compiled path is used when numba imports and ``MO_LCS_NO_NUMBA`` is not set to a true value (``1``,
``true``, ``yes``, ``on``); the compiled kernel is cached on disk (numba's ``cache=True``), so only the
first use on a machine compiles it (tens of seconds).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun import search as srch

Coin = tuple[int, int, str]

NO_NUMBA_VAR = "MO_LCS_NO_NUMBA"

# columns of AgentBatch.state and AgentBatch.flags, rows of the level array
X, Y, VX, VY, SPRING = range(5)
SUPPORTED, DEAD, DONE = range(3)
WALL, CRATE, LETHAL, TERMINAL = range(4)
INACTIVE = -1  # an action that leaves its agent untouched in step_2018

PAD = eng.PAD
DX = np.array(eng._DX, dtype=np.int64)
DY = np.array(eng._DY, dtype=np.int64)
DXF = DX.astype(np.float32)
ZERO = np.float32(0.0)
ONE = np.float32(1.0)
TWO = np.float32(2.0)
HALF = np.float32(eng.HALF)
GRAVITY = np.float32(eng.GRAVITY)
MAX_JUMP = np.float32(eng.MAX_JUMP)
NEG_MAX_JUMP = np.float32(-eng.MAX_JUMP)
MAX_SPEED = np.float32(eng.MAX_SPEED)
NEG_MAX_SPEED = np.float32(-eng.MAX_SPEED)
GROUND_DECAY = np.float32(eng.GROUND_DECAY)
GROUND_ACCEL = np.float32(eng.GROUND_ACCEL)
NEG_GROUND_ACCEL = np.float32(-eng.GROUND_ACCEL)
AIR_DECAY = np.float32(eng.AIR_DECAY)
AIR_ACCEL = np.float32(eng.AIR_ACCEL)
SPRING_STEP = np.float32(eng.SPRING_STEP)
SPRING_DOWN = np.float32(eng.SPRING_DOWN)
FOOT_LEFT = np.float32(eng.FOOT_LEFT)
FOOT_RIGHT = np.float32(eng.FOOT_RIGHT)
NOISE_VY_BASE = np.float32(eng.NOISE_VY_BASE)
NOISE_VY_SPAN = np.float32(eng.NOISE_VY_SPAN)
NOISE_VX_SPAN = np.float32(eng.NOISE_VX_SPAN)
# engine.corner(): procgen's (x, y) is the box's centre, the 2018 engine's its bottom-left corner
CORNER_OFFSETS = {"coinrun2018": (0.0, 0.0), "procgen": (eng.HALF, eng.PROCGEN_HALF_HEIGHT)}


def step_2018(level, stride, state, flags, coins, collected, actions, noise):
    """One 2018 engine step of every agent ``i`` with ``actions[i] >= 0`` (in place).

    ``level``: the ``(4, cells)`` tables ``WALL``, ``CRATE``, ``LETHAL``, ``TERMINAL`` (uint8, padded as
    ``engine.LevelTables``); ``state``: ``(n, 5)`` float32 ``x, y, vx, vy, spring``; ``flags``: ``(n, 3)``
    bool ``supported, dead, done``; ``coins``: ``(n, cells)`` uint8, each agent's coins left; ``collected``:
    ``(n, 1 + coins in the level)`` int64, a count then the flat indices of the coins collected, appended
    to; ``noise``: ``(n, 2)`` float32 uniforms ``u1, u2`` for the jumps that fire this step, or ``(0, 2)``
    without jump noise."""
    wall = level[WALL]
    crate = level[CRATE]
    lethal = level[LETHAL]
    terminal = level[TERMINAL]
    for i in range(actions.shape[0]):
        action = actions[i]
        if action < 0:
            continue
        dx = DX[action]
        dy = DY[action]
        x = state[i, X]
        y = state[i, Y]
        vx = state[i, VX]
        vy = state[i, VY]
        spring = state[i, SPRING]
        supported = False
        if spring > ZERO and vy == ZERO and dy == 0:
            vy = MAX_JUMP  # the jump fires when jump is released (docs/coinrun.md)
            if noise.shape[0] > 0:  # thesis eqs 5.4-5.5
                vy = (NOISE_VY_BASE + NOISE_VY_SPAN * noise[i, 1]) * MAX_JUMP
                vx = vx + (TWO * noise[i, 0] - ONE) * NOISE_VX_SPAN
                if vx < NEG_MAX_SPEED:
                    vx = NEG_MAX_SPEED
                elif vx > MAX_SPEED:
                    vx = MAX_SPEED
            spring = ZERO
            supported = True
        else:
            vy = vy - GRAVITY
        if vy > MAX_JUMP:
            vy = MAX_JUMP
        elif vy < NEG_MAX_JUMP:
            vy = NEG_MAX_JUMP
        if vx > MAX_SPEED:
            vx = MAX_SPEED
        elif vx < NEG_MAX_SPEED:
            vx = NEG_MAX_SPEED
        for _half in range(2):
            hvx = vx * HALF
            hvy = vy * HALF
            ix = int(x)
            if hvy < ZERO:
                ny = y + hvy
                iny = int(ny)
                row = (iny + PAD) * stride + PAD
                a = row + int(x + FOOT_LEFT)
                b = row + int(x + FOOT_RIGHT)
                on_crate = (crate[a] != 0 or crate[b] != 0) and dy >= 0 and int(y) != iny
                if wall[a] != 0 or wall[b] != 0 or on_crate:
                    y = np.float32(iny + 1)
                    vy = ZERO
                    supported = True
                else:
                    y = ny
            elif hvy > ZERO:
                ny = y + hvy
                head = int(ny + ONE)
                row = (head + PAD) * stride + PAD
                a = row + int(x + FOOT_LEFT)
                b = row + int(x + FOOT_RIGHT)
                if wall[a] != 0 or wall[b] != 0:
                    y = np.float32(head - 1)
                    vy = ZERO
                else:
                    y = ny
            if hvx != ZERO:
                nx = x + hvx
                row = (int(y) + PAD) * stride + PAD
                if hvx > ZERO:
                    c = int(nx + ONE)
                    if wall[row + c] != 0:
                        x = np.float32(c - 1)
                        vx = ZERO
                    else:
                        x = nx
                else:
                    c = int(nx)
                    if wall[row + c] != 0:
                        x = np.float32(c + 1)
                        vx = ZERO
                    else:
                        x = nx
            # the 2x2 cells from (int(x before), int(y)); a touch ends the episode, not the step
            base = (int(y) + PAD) * stride + ix + PAD
            for j in range(4):
                cell = base + (j & 1) + (j >> 1) * stride
                if coins[i, cell] != 0:
                    coins[i, cell] = 0
                    count = collected[i, 0] + 1
                    collected[i, count] = cell
                    collected[i, 0] = count
                    if terminal[cell] != 0:
                        flags[i, DONE] = True
                if lethal[cell] != 0:
                    flags[i, DEAD] = True
                    flags[i, DONE] = True
            if vx == ZERO and vy == ZERO:
                break
        if supported:
            if dy > 0:
                spring = spring + SPRING_STEP
            elif dy < 0:
                spring = SPRING_DOWN
            elif spring < ZERO:
                spring = ZERO
            if spring > MAX_JUMP:
                spring = MAX_JUMP
            elif spring < NEG_MAX_JUMP:
                spring = NEG_MAX_JUMP
            vx = GROUND_DECAY * vx
            if spring == ZERO and dx != 0:
                vx = vx + GROUND_ACCEL * DXF[action]
            if NEG_GROUND_ACCEL < vx < GROUND_ACCEL:
                vx = ZERO
        else:
            spring = ZERO
            vx = AIR_DECAY * vx
            vx = vx + AIR_ACCEL * DXF[action]
        state[i, X] = x
        state[i, Y] = y
        state[i, VX] = vx
        state[i, VY] = vy
        state[i, SPRING] = spring
        flags[i, SUPPORTED] = supported


_COMPILED: dict[str, Any] = {}


def numba_selected() -> bool:
    """Whether the compiled kernel will be used: numba imports and ``MO_LCS_NO_NUMBA`` is not set true."""
    if os.environ.get(NO_NUMBA_VAR, "").strip().lower() in {"1", "true", "yes", "on"}:
        return False
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def kernel(compiled: bool) -> Callable[..., None]:
    """:func:`step_2018`, compiled by numba (``compiled=True``, cached on disk) or as it is."""
    if not compiled:
        return step_2018
    if "step_2018" not in _COMPILED:
        import numba

        _COMPILED["step_2018"] = numba.njit(cache=True, nogil=True)(step_2018)
    return _COMPILED["step_2018"]


class AgentBatch:
    """``n`` agents on the level of ``dynamics``, each with its own coins, stepped together.

    ``state`` (``x, y, vx, vy, spring``, float32), ``flags`` (``supported, dead, done``) and ``coins`` hold
    what each agent's ``CoinRunEngine`` would hold; ``uniforms[i]`` draws agent ``i``'s jump noise (as the
    engine's ``uniform``). ``compiled``: numba's kernel (default: :func:`numba_selected`); it is ignored
    for ``physics="procgen"``, which steps one scalar engine per agent.
    """

    def __init__(
        self,
        dynamics: srch.Dynamics,
        n: int,
        uniforms: Sequence[Callable[[], float]] | None = None,
        compiled: bool | None = None,
    ) -> None:
        self.dynamics = dynamics
        self.n = n
        self.physics = dynamics.physics
        self._uniforms = uniforms
        self._template = template = dynamics.engine()
        tables = template.level_tables()
        self.height, self.width, self.stride = template.height, template.width, tables.stride
        self.level = np.array([np.frombuffer(t, np.uint8) for t in tables[:4]], dtype=np.uint8)
        self.coin_start = np.frombuffer(tables.coins, np.uint8).copy()
        #: flat indices of the level's coins, row by row (``coins_left``'s order)
        self.coin_index = np.array(
            [template.index(c, self.height - 1 - r) for r, c, _ in template.coins_left()], dtype=np.int64
        )
        self.state = np.zeros((n, 5), dtype=np.float32)
        self.flags = np.zeros((n, 3), dtype=np.bool_)
        self.coins = np.tile(self.coin_start, (n, 1))
        self.collected = np.zeros((n, 1 + len(self.coin_index)), dtype=np.int64)
        self.compiled = False
        self._engines: list[eng.CoinRunEngine] | None = None
        if self.physics == "coinrun2018":
            self.compiled = numba_selected() if compiled is None else bool(compiled)
            self._step = kernel(self.compiled)
        else:
            self._engines = [dynamics.engine(None if uniforms is None else uniforms[i]) for i in range(n)]
            self._got: list[list[Coin]] = [[] for _ in range(n)]
        self._noisy = dynamics.jump_noise is not None
        self._no_noise = np.zeros((0, 2), dtype=np.float32)
        self._noise = np.zeros((n, 2), dtype=np.float32)

    # ------------------------------------------------------------------ reading
    @property
    def done(self) -> np.ndarray:
        return self.flags[:, DONE]

    @property
    def dead(self) -> np.ndarray:
        return self.flags[:, DEAD]

    def coins_left(self) -> np.ndarray:
        """``(n, coins in the level)`` bool: which of the level's coins (``coin_index``) each agent has left."""
        return self.coins[:, self.coin_index] != 0

    def corners(self) -> np.ndarray:
        """``(n, 2)`` float64: each agent box's bottom-left corner, as ``CoinRunEngine.corner`` gives it."""
        ox, oy = CORNER_OFFSETS[self.physics]
        corners = self.state[:, :2].astype(np.float64)
        if ox or oy:
            corners[:, 0] -= ox
            corners[:, 1] -= oy
        return corners

    def cells(self, corners: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Each agent's cell as ``(rows, cols)``, ``CoinRunEngine.cell``'s floored mapping."""
        corners = self.corners() if corners is None else corners
        floors = np.floor(corners).astype(np.int64)
        return self.height - 1 - floors[:, 1], floors[:, 0]

    def collected_coins(self, i: int) -> list[Coin]:
        """The coins agent ``i`` collected in its last decision, as ``(row, col, char)``, in order."""
        if self._engines is not None:
            return list(self._got[i])
        stride, h = self.stride, self.height
        out = []
        for cell in self.collected[i, 1 : 1 + self.collected[i, 0]].tolist():
            cy, cx = divmod(cell, stride)
            out.append((h - 1 - (cy - PAD), cx - PAD, chr(self.coin_start[cell])))
        return out

    def engine_state(self, i: int) -> tuple:
        """Agent ``i`` as ``CoinRunEngine.get_state()`` gives an engine's state."""
        if self._engines is not None:
            return self._engines[i].get_state()
        x, y, vx, vy, spring = self.state[i].tolist()
        supported, dead, done = self.flags[i].tolist()
        return (x, y, vx, vy, spring, supported, False, dead, done, self.coins[i].tobytes())

    # ------------------------------------------------------------------ stepping
    def reset(self, indices: np.ndarray, row: int, col: int) -> None:
        """Puts the agents ``indices`` at rest in the cell ``(row, col)`` with every coin restored."""
        if self._engines is not None:
            for i in indices.tolist():
                self._engines[i].reset(row, col)
            self._sync(indices)
            return
        x, y = self._template.spawn_position(row, col)
        self.state[indices] = (x, y, 0.0, 0.0, 0.0)
        self.flags[indices] = False
        self.coins[indices] = self.coin_start

    def decide(self, actions: np.ndarray, active: np.ndarray, budget: np.ndarray) -> np.ndarray:
        """One decision of ``actions[i]`` for every agent ``i`` with ``active[i]``: ``search.decide`` with
        ``budget[i]`` engine steps left. Returns the engine steps each agent ran; the coins collected are
        then ``collected_coins(i)``, their number ``collected[:, 0]``."""
        n1, n2 = self.dynamics.sub_actions
        if self._engines is not None:
            return self._decide_engines(actions, active, budget)
        self.collected[:, 0] = 0
        steps = np.where(active, np.minimum(n1 + n2, budget), 0)
        used = np.zeros(self.n, dtype=np.int64)
        todo = np.zeros(self.n, dtype=np.int64)
        nothing = np.full(self.n, eng.NOTHING, dtype=np.int64)
        flags, state = self.flags, self.state
        for k in range(n1 + n2):
            going = (steps > k) & ~flags[:, DONE]
            if not np.count_nonzero(going):
                break
            np.copyto(todo, actions if k < n1 else nothing)
            np.copyto(todo, INACTIVE, where=~going)
            noise = self._no_noise
            if self._noisy:
                noise = self._draw(todo)
            self._step(self.level, self.stride, state, flags, self.coins, self.collected, todo, noise)
            used += going
        return used

    def _draw(self, todo: np.ndarray) -> np.ndarray:
        """The uniforms ``u1, u2`` of the agents whose jump fires on this engine step (its condition in
        ``step_2018``), drawn in the scalar engine's order."""
        s = self.state
        fire = (todo >= 0) & (s[:, SPRING] > 0) & (s[:, VY] == 0)
        fire &= DY[np.maximum(todo, 0)] == 0
        if self._uniforms is None and fire.any():
            raise RuntimeError("jump_noise='thesis' needs a uniform() source of randomness per agent")
        for i in np.flatnonzero(fire).tolist():
            u1 = self._uniforms[i]()  # type: ignore[index]
            u2 = self._uniforms[i]()  # type: ignore[index]
            self._noise[i] = (u1, u2)
        return self._noise

    def _decide_engines(self, actions: np.ndarray, active: np.ndarray, budget: np.ndarray) -> np.ndarray:
        used = np.zeros(self.n, dtype=np.int64)
        counts = self.collected[:, 0]
        counts[:] = 0
        engines = self._engines
        assert engines is not None
        indices = np.flatnonzero(active)
        for i in indices.tolist():
            got, used[i] = srch.decide(engines[i], int(actions[i]), self.dynamics.sub_actions, int(budget[i]))
            self._got[i] = got
            counts[i] = len(got)
        self._sync(indices)
        return used

    def _sync(self, indices: np.ndarray) -> None:
        engines = self._engines
        assert engines is not None
        for i in indices.tolist():
            e = engines[i]
            self.state[i] = (e.x, e.y, e.vx, e.vy, e.spring)
            self.flags[i] = (e.supported, e.dead, e.done)
            self.coins[i] = np.frombuffer(e.coin_state(), np.uint8)
