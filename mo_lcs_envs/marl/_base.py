"""What the multi-agent grid worlds share: tables taken from the one grid-world core, spaces, checks, drawing.

The movement rule, the observation encoders and the maps are the single-agent core's
(:class:`mo_lcs_envs.core.grid_world.GridWorld`): each multi-agent env builds one core env for its map and
tabulates, once, where every action leads from every passable cell and what an agent there observes. A
step is then a few list lookups per agent, as in the core.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium import logger, spaces
from gymnasium.error import InvalidAction, ResetNeeded
from gymnasium.utils import seeding
from pettingzoo.utils.env import ParallelEnv

from mo_lcs_envs.core.grid_world import COMPASS_MOVES, COMPASS_NAMES, GridWorld
from mo_lcs_envs.core.validation import (
    check_action,
    check_positive_int,
    check_render_mode,
    check_reset_options,
)

Position = tuple[int, int]

# Action types accepted without the slow ``action_space.contains`` check (what ``Discrete.sample`` and
# plain Python code hand in); anything else goes through the space, and bools are always refused.
_FAST_INT_TYPES = frozenset(
    {int, np.int64, np.int32, np.int16, np.int8, np.uint64, np.uint32, np.uint16, np.uint8, np.intp}
)


class GridTables:
    """Transition and observation tables of a core grid world, shared by all the agents on its map.

    States are the passable cells in the core's order (open cells, then final cells). ``next_state[s][a]``
    is the cell the core's movement rule reaches from state ``s`` with action ``a``, final cells included
    (a Deep Sea Treasure whose treasure was taken becomes open water that submarines swim out of).
    """

    def __init__(self, world: GridWorld) -> None:
        self.world = world
        self.cells: tuple[Position, ...] = world.open_cells + tuple(sorted(world.final_cells))
        self.state_of: dict[Position, int] = {cell: s for s, cell in enumerate(self.cells)}
        values = world.final_cells
        #: Treasure value of each state, ``None`` for open cells.
        self.value: list[float | None] = [values.get(cell) for cell in self.cells]
        # The core's movement rule, the one place the grid's moves are defined (GridWorld.move).
        self.next_state: list[list[int]] = [
            [self.state_of[world.move(cell, move)] for move in COMPASS_MOVES] for cell in self.cells
        ]
        #: The core's observation of each state (int for "index", an int array otherwise).
        self.obs: list[Any] = [world.observation_of(cell) for cell in self.cells]
        for obs in self.obs:
            if isinstance(obs, np.ndarray):
                obs.flags.writeable = False  # handed out as copies only


def frozen(values: Sequence[float]) -> np.ndarray:
    """A read-only ``float32`` reward template (``step`` returns copies)."""
    array = np.array(values, dtype=np.float32)
    array.flags.writeable = False
    return array


class GridParallelEnv(ParallelEnv):
    """Base of the multi-agent grid worlds: agents, spaces, seeding, action checks, rendering, pickling.

    Subclasses build ``self.tables`` and the per-agent spaces, then implement ``reset`` and ``step``.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array", "human", "ansi"],
        "render_fps": 4,
        "is_parallelizable": True,
        "name": "grid_parallel_env",
    }

    def __init__(
        self,
        tables: GridTables,
        agent_names: Sequence[str],
        observation_spaces: Mapping[str, spaces.Space],
        reward_low: Sequence[float],
        reward_high: Sequence[float],
        *,
        max_cycles: int,
        render_mode: str | None,
    ) -> None:
        check_positive_int(max_cycles, "max_cycles")
        check_render_mode(render_mode, self.metadata)
        self.tables = tables
        self.render_mode = render_mode
        self.max_cycles = int(max_cycles)
        self.possible_agents: list[str] = list(agent_names)
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self.action_names = COMPASS_NAMES
        self._n_actions = len(COMPASS_MOVES)
        # One space object per agent, so that seeding one agent's space leaves the others alone.
        self.observation_spaces = dict(observation_spaces)
        self.action_spaces = {agent: spaces.Discrete(self._n_actions) for agent in self.possible_agents}
        low, high = np.array(reward_low, dtype=np.float32), np.array(reward_high, dtype=np.float32)
        self.reward_spaces = {
            agent: spaces.Box(low=low, high=high, dtype=np.float32) for agent in self.possible_agents
        }
        self.reward_dim = len(low)
        self._np_random: np.random.Generator | None = None
        self._np_random_seed: int | None = None
        self._states: list[int] | None = None  # the state of every possible agent, None before reset
        self._cycles = 0
        self._renderers: dict[Any, Any] = {}

    # ------------------------------------------------------------------ PettingZoo / MOMAland API
    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    def reward_space(self, agent: str) -> spaces.Box:
        """The ``float32`` ``Box`` that contains every reward ``agent`` can receive (MOMAland)."""
        return self.reward_spaces[agent]

    @property
    def np_random(self) -> np.random.Generator:
        """The env's only source of randomness, seeded by ``reset(seed=...)``."""
        if self._np_random is None:
            self._np_random, self._np_random_seed = seeding.np_random()
        return self._np_random

    @property
    def np_random_seed(self) -> int | None:
        return self._np_random_seed

    @property
    def world(self) -> GridWorld:
        """The single-agent core env of this map (layout, final cells, Pareto helpers)."""
        return self.tables.world

    @property
    def open_cells(self) -> tuple[Position, ...]:
        """The cells an agent can start in or pass through (``options={"start": ...}`` takes these); as
        the single-agent env's ``open_cells``, which the start-cell error points to."""
        return self.world.open_cells

    @property
    def agent_cells(self) -> dict[str, Position]:
        """The cell of every possible agent (a finished agent stays where it ended); empty before reset."""
        if self._states is None:
            return {}
        cells = self.tables.cells
        return {agent: cells[s] for agent, s in zip(self.possible_agents, self._states, strict=True)}

    @property
    def cycles(self) -> int:
        """Steps taken since the last reset."""
        return self._cycles

    def render(self) -> np.ndarray | str | None:
        if self.render_mode is None:
            logger.warn(
                "render() was called without a render_mode; pass render_mode='rgb_array', 'ansi' or 'human'"
            )
            return None
        # Every possible agent is drawn, so that agent k keeps colour k after others finished.
        agents = list(self.agent_cells.values())
        return self._renderer().render(self.render_mode, agents, self.metadata["render_fps"])

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers = {}

    def __getstate__(self) -> dict[str, Any]:
        # Renderers may hold a pygame window, which cannot be copied; they are rebuilt on the next render.
        state = self.__dict__.copy()
        state["_renderers"] = {}
        return state

    def __deepcopy__(self, memo: dict[int, Any]) -> GridParallelEnv:
        clone = type(self).__new__(type(self))
        memo[id(self)] = clone
        clone.__dict__.update(copy.deepcopy(self.__getstate__(), memo))
        return clone

    # ------------------------------------------------------------------ helpers for subclasses
    def _seed(self, seed: int | None) -> None:
        if seed is not None or self._np_random is None:
            self._np_random, self._np_random_seed = seeding.np_random(seed)

    def _checked_actions(self, actions: Mapping[str, Any]) -> None:
        """Raise ``ResetNeeded`` / ``InvalidAction`` unless ``actions`` has one action per agent in ``agents``."""
        if self._states is None:
            raise ResetNeeded("call reset() before step()")
        if not self.agents:
            raise ResetNeeded("every agent has finished: call reset() to start a new episode")
        if not isinstance(actions, Mapping):
            raise InvalidAction(f"actions must be a dict agent -> action, got {type(actions).__name__}")
        missing = [agent for agent in self.agents if agent not in actions]
        extra = [agent for agent in actions if agent not in self._index or agent not in self.agents]
        if missing or extra:
            raise InvalidAction(
                f"actions must have exactly one action for each agent in env.agents {self.agents}; "
                f"missing {missing}, not active {extra}"
            )

    def _checked_action(self, agent: str, action: Any) -> Any:
        """``action`` if it is a legal action of ``agent`` (fast path for ints), else ``InvalidAction``."""
        if action.__class__ in _FAST_INT_TYPES and 0 <= action < self._n_actions:
            return action
        return check_action(action, self.action_spaces[agent], self.action_names, who=agent)

    def _positions(self) -> np.ndarray:
        """Every agent's ``[row, col]``, ``possible_agents`` order, flattened (the start of ``state()``)."""
        if self._states is None:
            raise ResetNeeded("state() is defined after reset()")  # as step() before reset()
        return np.array([rc for s in self._states for rc in self.tables.cells[s]], dtype=np.int64)

    def _start_options(self, options: Mapping[str, Any] | None) -> dict[str, Position]:
        """``options["start"]``: a dict agent -> (row, col). Any other key is a ``ValueError``, as in the
        single-agent envs, except ``"options"``, which is ignored: PettingZoo's ``api_test`` and
        ``parallel_api_test`` reset with ``options={"options": 1}``."""
        options = check_reset_options(options, ("start", "options"))
        start = options.get("start")
        if start is None:
            return {}
        if not isinstance(start, Mapping):
            raise ValueError(f'options["start"] must be a dict agent -> (row, col), got {start!r}')
        unknown = [agent for agent in start if agent not in self._index]
        if unknown:
            raise ValueError(
                f'options["start"] names unknown agents {unknown}; the agents are {self.possible_agents}'
            )
        return {
            agent: self.world.check_open_cell(cell, f'options["start"][{agent!r}]')
            for agent, cell in start.items()
        }

    def _renderer(self, key: Any = None, layout: Sequence[str] | None = None, values: Mapping | None = None):
        renderer = self._renderers.get(key)
        if renderer is None:
            from mo_lcs_envs.rendering import GridRenderer  # pygame is imported only when rendering

            world = self.world
            renderer = GridRenderer(
                world.layout if layout is None else layout,
                world.final_cells if values is None else values,
                title=self.metadata["name"],
            )
            self._renderers[key] = renderer
        return renderer
