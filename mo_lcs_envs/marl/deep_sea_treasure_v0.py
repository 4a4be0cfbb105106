"""Deep Sea Treasure for two or more submarines racing for treasures that vanish once taken.

MOMAland-style module: ``parallel_env()`` / ``raw_env`` give the parallel env, ``env()`` its AEC form.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar, cast

import numpy as np
from gymnasium import spaces

from mo_lcs_envs.core.cells import Cell
from mo_lcs_envs.envs.deep_sea_treasure import SURFACE_START, MODeepSeaTreasure
from mo_lcs_envs.maps import grids
from mo_lcs_envs.marl._base import GridParallelEnv, GridTables, frozen
from mo_lcs_envs.marl._conversions import mo_parallel_to_aec
from mo_lcs_envs.rendering.grid import MAX_AGENTS

__all__ = ["DeepSeaTreasureParallelEnv", "env", "parallel_env", "raw_env"]

MIN_SUBMARINES = 2
MAX_SUBMARINES = MAX_AGENTS  # the renderer's number of distinct agent colours
START_RULES = ("fixed", "random")
DEFAULT_MAX_CYCLES = 100  # the single-agent Deep Sea Treasure time limit
N_TREASURES = len(grids.DST_TREASURE_CELLS)
# A renderer is cached per set of remaining treasures (its static layer shows only those); bounded.
MAX_CACHED_RENDERERS = 16


class DeepSeaTreasureParallelEnv(GridParallelEnv):
    """Deep Sea Treasure for several submarines: the first to reach a treasure takes it, for the others it is gone.

    ## Description
    The Deep Sea Treasure map of `MODeepSeaTreasure-v0` (Vamplew et al. 2011; thesis §4.5.2), 11 rows x
    10 columns with ten treasures at the bottom of the columns, explored by `n_submarines` (2 to 8)
    submarines `submarine_0, ...` that move simultaneously. A submarine that enters a treasure takes it:
    it receives the treasure's value, terminates and leaves `env.agents`. The treasure then vanishes for
    the others: its cell becomes open water, worth nothing and not terminal, that they may swim through.
    Submarines do not block each other (several can share a cell).

    **Simultaneous arrivals.** When several submarines enter the same treasure in the same step, the
    winner is drawn uniformly among them from the env's `np_random` (seeded by `reset(seed=...)`), one
    draw per contested treasure, treasures taken in depth order; the losers stay on the now empty cell
    with a treasure reward of 0. No random number is drawn when no treasure is contested.

    ## Observation Space
    Per submarine, `MultiDiscrete([11, 10] + [2] * 10)` as `int64`: its own `[row, col]` (the core's
    "position" encoder, row 0 is the surface) followed by one bit per treasure in depth order, 1 while the
    treasure is still there. The other submarines are not observed; `state()` has every submarine's
    `[row, col]` and the ten bits, `MultiDiscrete([11, 10] * n_submarines + [2] * 10)`.
    `infos[agent]["cell"]` is the submarine's cell.

    ## Action Space
    `Discrete(4)` per submarine: 0 = north (up), 1 = east, 2 = south (down), 3 = west; moving into rock
    or off the map leaves it in place. An action outside the space raises
    `gymnasium.error.InvalidAction`.

    ## Reward Space
    Per submarine, `float32`:

    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 every step | -1 | -1 |
    | 1 | treasure: the value of the treasure taken, 0 otherwise | 0 | max(treasures) |

    ## Starting State
    Every submarine at the surface cell `(0, 0)` (`start="fixed"`, default); `start="random"` draws a
    uniform open cell for each submarine from the seeded `np_random`, and
    `reset(options={"start": {"submarine_0": (row, col), ...}})` places some or all on chosen open cells.

    ## Episode End
    A submarine terminates when it takes a treasure. The submarines still diving are truncated after
    `max_cycles` steps (default 100, the single-agent limit). The episode is over when `env.agents` is
    empty.

    ## Arguments
    ```python
    from mo_lcs_envs.marl import deep_sea_treasure_v0

    par = deep_sea_treasure_v0.parallel_env(n_submarines=3, treasures="convex", start="fixed")
    aec = deep_sea_treasure_v0.env(render_mode="rgb_array")  # AEC form with vector rewards
    ```
    Like every PettingZoo env it is not registered with `gym.make(...)`. `treasures` is any of the
    single-agent sets (`"thesis"` by default, `"original"`, `"convex"`) or 10 positive numbers.

    ## Pareto Front
    A submarine alone faces the single-agent front, `env.unwrapped.world.pareto_front()`: every treasure
    at its Manhattan depth (1, 3, 5, 7, 8, 9, 13, 14, 17, 19 steps from `(0, 0)`). With rivals it is a
    game: a treasure is worth its value only to the submarine that gets there first, so a point of
    that front is an upper bound on what each submarine can secure, and no two submarines can both
    reach the same point.

    ## Version History
    - v0: initial release
    """

    metadata: ClassVar[dict[str, Any]] = {**GridParallelEnv.metadata, "name": "deep_sea_treasure_v0"}

    def __init__(
        self,
        n_submarines: int = 2,
        treasures: str | Sequence[float] = "thesis",
        *,
        start: str = "fixed",
        max_cycles: int = DEFAULT_MAX_CYCLES,
        render_mode: str | None = None,
    ) -> None:
        if (
            isinstance(n_submarines, bool)
            or not isinstance(n_submarines, int | np.integer)
            or not MIN_SUBMARINES <= n_submarines <= MAX_SUBMARINES
        ):
            raise ValueError(
                f"n_submarines must be an int in {MIN_SUBMARINES}..{MAX_SUBMARINES}, got {n_submarines!r}"
            )
        if start not in START_RULES:
            raise ValueError(f"start must be one of {START_RULES}, got {start!r}")
        world = MODeepSeaTreasure(treasures, obs_mode="position", start="fixed")
        tables = GridTables(world)
        agents = [f"submarine_{k}" for k in range(int(n_submarines))]
        self.treasures = world.treasures
        self.start = start
        obs_nvec = [world.n_rows, world.n_cols] + [2] * N_TREASURES
        super().__init__(
            tables,
            agents,
            {agent: spaces.MultiDiscrete(obs_nvec) for agent in agents},
            reward_low=[-1.0, 0.0],
            reward_high=[-1.0, max(self.treasures)],
            max_cycles=max_cycles,
            render_mode=render_mode,
        )
        self.state_space = spaces.MultiDiscrete(
            [world.n_rows, world.n_cols] * len(agents) + [2] * N_TREASURES
        )
        # Treasure k (depth order) of each state, None for open water.
        depth_of = {cell: k for k, cell in enumerate(grids.DST_TREASURE_CELLS)}
        self._treasure_of: list[int | None] = [depth_of.get(cell) for cell in tables.cells]
        self._take_reward = [frozen([-1.0, value]) for value in self.treasures]
        self._swim_reward = frozen([-1.0, 0.0])
        self._present = np.ones(N_TREASURES, dtype=np.int64)

    @property
    def remaining_treasures(self) -> dict[tuple[int, int], float]:
        """``(row, col) -> value`` of the treasures not taken yet."""
        return {
            cell: value
            for cell, value, present in zip(
                grids.DST_TREASURE_CELLS, self.treasures, self._present, strict=True
            )
            if present
        }

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        self._seed(seed)
        chosen = self._start_options(options)
        open_cells = self.world.open_cells
        states = []
        for agent in self.possible_agents:
            if agent in chosen:
                cell = chosen[agent]
            elif self.start == "random":
                cell = open_cells[int(self.np_random.integers(len(open_cells)))]
            else:
                cell = SURFACE_START
            states.append(self.tables.state_of[cell])
        self._states = states
        self._present = np.ones(N_TREASURES, dtype=np.int64)
        self._cycles = 0
        self.agents = self.possible_agents[:]
        if self.render_mode == "human":
            self.render()
        return (
            {agent: self._observe(s) for agent, s in zip(self.agents, states, strict=True)},
            {agent: {"cell": self.tables.cells[s]} for agent, s in zip(self.agents, states, strict=True)},
        )

    def step(self, actions: dict[str, Any]):
        self._checked_actions(actions)
        # every action is checked before any submarine moves, so an illegal one leaves the env unchanged
        chosen = [self._checked_action(agent, actions[agent]) for agent in self.agents]
        self._cycles += 1
        states = cast("list[int]", self._states)  # _checked_actions raised ResetNeeded if None
        index, present = self._index, self._present
        next_state, treasure_of = self.tables.next_state, self._treasure_of
        claims: dict[int, list[str]] = {}
        for agent, action in zip(self.agents, chosen, strict=True):
            i = index[agent]
            s = states[i] = next_state[states[i]][action]
            k = treasure_of[s]
            if k is not None and present[k]:
                claims.setdefault(k, []).append(agent)
        rewards = {agent: self._swim_reward.copy() for agent in self.agents}
        terminations = dict.fromkeys(self.agents, False)
        for k in sorted(claims):  # depth order: the documented order of the tie-breaking draws
            claimants = claims[k]
            winner = (
                claimants[0]
                if len(claimants) == 1
                else claimants[int(self.np_random.integers(len(claimants)))]
            )
            present[k] = 0
            rewards[winner] = self._take_reward[k].copy()
            terminations[winner] = True
        out_of_time = self._cycles >= self.max_cycles
        truncations = {agent: out_of_time and not terminations[agent] for agent in self.agents}
        observations = {agent: self._observe(states[index[agent]]) for agent in self.agents}
        infos = {agent: {"cell": self.tables.cells[states[index[agent]]]} for agent in self.agents}
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])]
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """Every submarine's ``[row, col]`` (``possible_agents`` order), then the ten treasure bits."""
        return np.concatenate((self._positions(), self._present))

    def _observe(self, s: int) -> np.ndarray:
        return np.concatenate((self.tables.obs[s], self._present))

    def _renderer(self, key: Any = None, layout: Sequence[str] | None = None, values: Any = None):
        # The static layer shows the treasures still there: one renderer per set of remaining treasures.
        key = tuple(self._present.tolist())
        if key not in self._renderers:
            if len(self._renderers) >= MAX_CACHED_RENDERERS:
                # Dropped without close(): a window it opened belongs to pygame's one display, still in use.
                self._renderers.pop(next(iter(self._renderers)))
            grid = [list(row) for row in self.world.layout]
            for (r, c), present in zip(grids.DST_TREASURE_CELLS, key, strict=True):
                if not present:
                    grid[r][c] = Cell.OPEN
            layout = ["".join(row) for row in grid]
            return super()._renderer(key, layout, self.remaining_treasures)
        return super()._renderer(key)


raw_env = DeepSeaTreasureParallelEnv


def parallel_env(**kwargs: Any) -> DeepSeaTreasureParallelEnv:
    """The parallel env (``raw_env``), MOMAland's ``parallel_env()``."""
    return DeepSeaTreasureParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The AEC form: PettingZoo's parallel -> AEC conversion with vector rewards kept."""
    return mo_parallel_to_aec(DeepSeaTreasureParallelEnv(**kwargs))
