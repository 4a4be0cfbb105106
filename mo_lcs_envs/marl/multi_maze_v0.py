"""Multi-Maze for three agents: one per copy of the small maze, acting at once, with a shared team objective.

MOMAland-style module: ``parallel_env()`` / ``raw_env`` give the parallel env, ``env()`` its AEC form.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any, ClassVar, cast

import numpy as np
from gymnasium import spaces

from mo_lcs_envs.envs.multi_maze import MOMultiMaze
from mo_lcs_envs.maps import grids
from mo_lcs_envs.marl._base import GridParallelEnv, GridTables, frozen
from mo_lcs_envs.marl._conversions import mo_parallel_to_aec

__all__ = ["MultiMazeParallelEnv", "env", "parallel_env", "raw_env"]

N_AGENTS = grids.MULTI_MAZE_COPIES
# Copy k of the small maze occupies columns COPY_WIDTH * k .. COPY_WIDTH * (k + 1) (borders shared).
COPY_WIDTH = len(grids.SMALL_MAZE[0]) - 1
DEFAULT_MAX_CYCLES = 50  # the single-agent Multi-Maze time limit

# Reward indices: the single-agent [time, treasure] vector, then the shared team objective.
TIME, TREASURE, TEAM = 0, 1, 2


class MultiMazeParallelEnv(GridParallelEnv):
    """Multi-Maze for three agents: each searches its own copy of the small maze, all pay while any searches.

    ## Description
    The map of `MOMultiMaze-v0` (thesis §4.6.1, Fig 4.18): three copies of the small maze side by side
    (6 rows x 19 columns, `F` worth 20 top-right and `G` worth 60 bottom-left in every copy). Agent
    `agent_k` lives in copy `k` (columns `6k .. 6k+6`; the copies are walled off from each other) and the
    three agents move simultaneously. Each agent's reward is the single-agent `[time, treasure]` vector
    plus a third, shared **team** objective: `-1` every step while any agent is still searching. An
    agent that took the far `G` makes the whole team wait, so each agent trades its own treasure against
    finishing together.

    An agent that enters `F` or `G` stops searching: it stays on the treasure (its actions are still
    required and ignored), its time component is `0` from then on, and it keeps paying the team cost
    until the last agent has found a treasure. Then the episode ends for all and they leave
    `env.agents`. (Removing a finished agent at once would stop its reward stream, and its team
    objective would just repeat its time objective.)

    ## Observation Space
    The single-agent core's encoders, per agent. `obs_mode="neighbors"` (default): the 8 surrounding
    cells, 2 bits each (`.`=0 `T`=1 `F`=2 `G`=3), `MultiBinary(16)` as `int8` -- the same in every copy,
    so one policy serves all agents. `"position"`: `MultiDiscrete([6, 19])`, the `[row, col]` on the
    whole map; `"index"`: `Discrete(114)`. `infos[agent]` holds `"cell"` and `"searching"`;
    `state()` is the `[row, col]` of the three agents, `MultiDiscrete([6, 19] * 3)`.

    ## Action Space
    `Discrete(4)` per agent: 0 = north, 1 = east, 2 = south, 3 = west; moving into a wall leaves the
    agent in place. An action outside the space raises `gymnasium.error.InvalidAction`.

    ## Reward Space
    Per agent, `float32`:

    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 every step while this agent searches, 0 after it found a treasure | -1 | 0 |
    | 1 | treasure: the value of the final cell entered, 0 otherwise | 0 | max(final_rewards) |
    | 2 | team: -1 every step while any agent is still searching | -1 | -1 |

    ## Starting State
    Each agent uniformly on one of the 14 open cells of its copy, drawn from the env's seeded
    `np_random`. `reset(options={"start": {"agent_0": (row, col), ...}})` places some or all agents on
    chosen open cells of their copies.

    ## Episode End
    All agents terminate on the step when the last of them enters a treasure. All agents still present
    are truncated after `max_cycles` steps (default 50, the single-agent limit). Either way every agent
    leaves `env.agents` at once.

    ## Arguments
    ```python
    from mo_lcs_envs.marl import multi_maze_v0

    par = multi_maze_v0.parallel_env(final_rewards=(20, 60), obs_mode="neighbors", max_cycles=50)
    aec = multi_maze_v0.env(render_mode="rgb_array")  # AEC form with vector rewards
    ```
    Like every PettingZoo env it is not registered with `gym.make(...)`; `final_rewards` are the values
    of `F` and `G` in every copy, `render_mode` is `"rgb_array"`, `"human"` or `"ansi"`.

    ## Pareto Front
    Each agent's `[time, treasure]` front is the single-agent one of its start cell,
    `env.unwrapped.world.pareto_front(start=cell)` (at most two points: the near `F`, the far `G`). If
    agent `k` walks a shortest path of `d_k` steps to its treasure `v_k`, its return is
    `[-d_k, v_k, -max(d_0, d_1, d_2)]`: an agent that takes `G` instead of a nearer `F` gains 40 in
    treasure and may cost every agent in the team objective.

    ## Version History
    - v0: initial release
    """

    metadata: ClassVar[dict[str, Any]] = {**GridParallelEnv.metadata, "name": "multi_maze_v0"}

    def __init__(
        self,
        final_rewards: Sequence[float] = (20, 60),
        *,
        obs_mode: str = "neighbors",
        max_cycles: int = DEFAULT_MAX_CYCLES,
        render_mode: str | None = None,
    ) -> None:
        world = MOMultiMaze("multi", final_rewards, obs_mode=obs_mode)
        tables = GridTables(world)
        agents = [f"agent_{k}" for k in range(N_AGENTS)]
        self.final_rewards = world.final_rewards
        super().__init__(
            tables,
            agents,
            # one copy of the core's space per agent: observation_space(agent) is that agent's own object
            {agent: copy.deepcopy(world.observation_space) for agent in agents},
            reward_low=[-1.0, 0.0, -1.0],
            reward_high=[0.0, max(self.final_rewards), -1.0],
            max_cycles=max_cycles,
            render_mode=render_mode,
        )
        self.copy_open_cells: dict[str, tuple[tuple[int, int], ...]] = {
            agent: tuple(c for c in world.open_cells if COPY_WIDTH * k < c[1] < COPY_WIDTH * (k + 1))
            for k, agent in enumerate(agents)
        }
        self.state_space = spaces.MultiDiscrete([world.n_rows, world.n_cols] * N_AGENTS)
        # Reward templates: searching and moving to state s; waiting on a treasure.
        self._search_reward = [frozen([-1.0, v or 0.0, -1.0]) for v in tables.value]
        self._wait_reward = frozen([0.0, 0.0, -1.0])
        self._obs_is_int = obs_mode == "index"
        self._searching: list[bool] = [False] * N_AGENTS

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        self._seed(seed)
        chosen = self._start_options(options)
        state_of = self.tables.state_of
        states = []
        for agent in self.possible_agents:
            cells = self.copy_open_cells[agent]
            if agent in chosen:
                if chosen[agent] not in cells:
                    raise ValueError(
                        f'options["start"][{agent!r}] {chosen[agent]} is not an open cell of its copy; '
                        f"choose one of {cells}"
                    )
                cell = chosen[agent]
            else:
                cell = cells[int(self.np_random.integers(len(cells)))]
            states.append(state_of[cell])
        self._states = states
        self._searching = [True] * N_AGENTS
        self._cycles = 0
        self.agents = self.possible_agents[:]
        if self.render_mode == "human":
            self.render()
        return (
            {agent: self._observe(s) for agent, s in zip(self.agents, states, strict=True)},
            {agent: self._info(i, s) for i, (agent, s) in enumerate(zip(self.agents, states, strict=True))},
        )

    def step(self, actions: dict[str, Any]):
        self._checked_actions(actions)
        # every action is checked before any agent moves, so an illegal one leaves the env unchanged
        chosen = [self._checked_action(agent, actions[agent]) for agent in self.agents]
        self._cycles += 1
        states = cast("list[int]", self._states)  # _checked_actions raised ResetNeeded if None
        searching, index = self._searching, self._index
        next_state, value = self.tables.next_state, self.tables.value
        rewards = {}
        for agent, action in zip(self.agents, chosen, strict=True):
            i = index[agent]
            if searching[i]:
                s = states[i] = next_state[states[i]][action]
                rewards[agent] = self._search_reward[s].copy()
                if value[s] is not None:
                    searching[i] = False
            else:
                rewards[agent] = self._wait_reward.copy()
        finished = not any(searching)
        out_of_time = not finished and self._cycles >= self.max_cycles
        observations = {agent: self._observe(states[index[agent]]) for agent in self.agents}
        infos = {agent: self._info(index[agent], states[index[agent]]) for agent in self.agents}
        terminations = dict.fromkeys(self.agents, finished)
        truncations = dict.fromkeys(self.agents, out_of_time)
        if finished or out_of_time:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The ``[row, col]`` of every agent, in ``possible_agents`` order."""
        return self._positions()

    def _observe(self, s: int):
        obs = self.tables.obs[s]
        return obs if self._obs_is_int else obs.copy()

    def _info(self, i: int, s: int) -> dict[str, Any]:
        return {"cell": self.tables.cells[s], "searching": self._searching[i]}


raw_env = MultiMazeParallelEnv


def parallel_env(**kwargs: Any) -> MultiMazeParallelEnv:
    """The parallel env (``raw_env``), MOMAland's ``parallel_env()``."""
    return MultiMazeParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The AEC form: PettingZoo's parallel -> AEC conversion with vector rewards kept."""
    return mo_parallel_to_aec(MultiMazeParallelEnv(**kwargs))
