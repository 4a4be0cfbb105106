"""The one grid-world core every map family uses.

Movement, walls, bounds, start sampling, the N/E/S/W action order, the ``[time, treasure]`` reward and
the Pareto helpers live here, once, using the observation encoders of :mod:`mo_lcs_envs.core.observations`
and the drawing of :mod:`mo_lcs_envs.rendering`. A family (mazes, Deep Sea Treasure, Multi-Maze) only
supplies its layout, the value of each final cell and its start rule.

Every transition is tabulated when the env is built, so ``step`` is one table lookup: that is what makes
these envs fast enough to benchmark learning classifier systems over thousands of problems.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from mo_lcs_envs.core import observations
from mo_lcs_envs.core.cells import SYMBOL_CODES, Cell
from mo_lcs_envs.core.pareto import check_gamma, convex_coverage_set, discounted_steps, front_from_distances
from mo_lcs_envs.core.time_limit import TimeLimited
from mo_lcs_envs.core.validation import (
    FLOAT32_MAX,
    check_action,
    check_cell,
    check_render_mode,
    check_reset_options,
)

Position = tuple[int, int]

NORTH, EAST, SOUTH, WEST = (-1, 0), (0, 1), (1, 0), (0, -1)
# 0 = north, 1 = east, 2 = south, 3 = west: the thesis' N, E, S, W (§3.2.1), for every grid world.
COMPASS_MOVES: tuple[Position, ...] = (NORTH, EAST, SOUTH, WEST)
COMPASS_NAMES: tuple[str, ...] = ("north", "east", "south", "west")

START_RULES = ("random", "fixed")


def check_layout(layout: Sequence[str]) -> tuple[str, ...]:
    """Validate a layout: equal-length rows of known chars with at least one open and one final cell."""
    rows = tuple(str(row) for row in layout)
    if not rows or not rows[0]:
        raise ValueError("layout must have at least one row and one column")
    if len({len(row) for row in rows}) != 1:
        raise ValueError(f"layout rows must all have the same length, got lengths {[len(r) for r in rows]}")
    unknown = {c for row in rows for c in row} - set(Cell.ALL)
    if unknown:
        raise ValueError(f"layout has unknown chars {sorted(unknown)}; the accepted chars are {Cell.ALL}")
    if not any(Cell.OPEN in row for row in rows):
        raise ValueError("layout has no open cell '.'")
    if not any(c in Cell.FINALS for row in rows for c in row):
        raise ValueError(f"layout has no final cell (one of {Cell.FINALS})")
    return rows


def check_values(values: Sequence[float], expected: int, name: str) -> tuple[float, ...]:
    """Validate treasure values: ``expected`` finite positive numbers (positive keeps fronts exact)."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence | np.ndarray):
        raise ValueError(f"{name} must be a sequence of {expected} numbers, got {values!r}")
    if len(values) != expected:
        raise ValueError(f"{name} must have {expected} values, got {len(values)}: {tuple(values)!r}")
    try:
        floats = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must contain numbers, got {tuple(values)!r}") from None
    # finite in float32 too: the rewards and reward_space are float32 (1e39 would be inf there)
    if not all(np.isfinite(v) and 0 < v <= FLOAT32_MAX for v in floats):
        raise ValueError(f"{name} must be finite (in float32) and positive, got {floats!r}")
    return floats


@dataclass(frozen=True)
class TransitionTables:
    """A grid world's dynamics as arrays over its states (open cells first, then the final ones)."""

    next_state: np.ndarray  # (states, actions): the state an action leads to
    reward: np.ndarray  # (states, 2) float32: the [time, treasure] reward of entering each state
    terminal: np.ndarray  # (states,): the final cells, which end the episode
    observation: np.ndarray  # (states, ...): each state's observation (int64 for "index")
    cell: np.ndarray  # (states,) of (row, col) tuples: info["cell"]
    neighbors: np.ndarray  # (states,) of str: info["neighbors"]
    n_open: int  # states 0 .. n_open - 1 are the open cells a random start draws from
    start: int | None  # the fixed start state, None when episodes start at random


class GridWorld(TimeLimited, gym.Env):
    """Base class of every grid world: a map, final cells with treasure values, and a start rule.

    Subclasses call ``super().__init__`` with the layout and the value of each final cell; they write the
    env docstring (the fixed sections of STYLE.md) and nothing else. A layout is checked when built: a
    ``ValueError`` for unknown chars, ragged rows, no open or final cell, a start that reaches no final
    cell, or a final cell that no start can reach.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array", "ansi"], "render_fps": 4}

    #: The step limit the fronts count with (and the registry's TimeLimit applies) unless set.
    default_max_episode_steps: ClassVar[int] = 50

    def __init__(
        self,
        layout: Sequence[str],
        final_values: Mapping[Position, float],
        *,
        obs_mode: str = "neighbors",
        start: str | Position = "random",
        fixed_start: Position | None = None,
        moves: Sequence[Position] = COMPASS_MOVES,
        action_names: Sequence[str] = COMPASS_NAMES,
        render_mode: str | None = None,
    ) -> None:
        self._layout = check_layout(layout)
        self._obs_mode = observations.check_obs_mode(obs_mode)
        check_render_mode(render_mode, self.metadata)
        self.render_mode = render_mode
        self.n_rows, self.n_cols = len(self._layout), len(self._layout[0])

        self._final_values: dict[Position, float] = {
            (int(c[0]), int(c[1])): float(v) for c, v in final_values.items()
        }
        finals_in_map = {
            (r, c) for r, row in enumerate(self._layout) for c, ch in enumerate(row) if ch in Cell.FINALS
        }
        if set(self._final_values) != finals_in_map:
            raise ValueError(
                f"final_values must give a value for exactly the final cells {sorted(finals_in_map)}, "
                f"got {sorted(self._final_values)}"
            )
        self._open_cells: tuple[Position, ...] = tuple(
            (r, c) for r, row in enumerate(self._layout) for c, ch in enumerate(row) if ch == Cell.OPEN
        )
        # States are every passable cell: the open cells first, then the final (terminal) ones.
        self._cells = self._open_cells + tuple(sorted(self._final_values))
        self._state_of = {cell: s for s, cell in enumerate(self._cells)}
        self._moves = tuple(moves)
        self.action_names = tuple(action_names)

        self._bits = observations.bits_per_cell(self._layout)
        self.observation_space = observations.observation_space(
            self._obs_mode, (self.n_rows, self.n_cols), self._bits
        )
        self.action_space = spaces.Discrete(len(self._moves))
        self._n_actions = len(self._moves)

        values = list(self._final_values.values())
        self.reward_dim = 2
        # [time, treasure]: -1 every step; the value of the final cell entered, 0 otherwise.
        self.reward_space = spaces.Box(
            low=np.array([-1.0, min(0.0, *values)], dtype=np.float32),
            high=np.array([-1.0, max(0.0, *values)], dtype=np.float32),
            dtype=np.float32,
        )

        self._fixed_start = None if fixed_start is None else self.check_open_cell(fixed_start, "fixed_start")
        self._start_cell = self._checked_start(start)  # None: uniform over the open cells

        self._build_tables()
        self._distance_cache: dict[Position, dict[Position, int]] | None = None  # built when first asked
        self._check_reachable()
        self._state: int | None = None
        self._terminated = False  # the episode ended on a final cell: stepping on would pay it again
        self._renderer: Any = None

    # ------------------------------------------------------------------ public helpers (docs/index.md)
    @property
    def layout(self) -> tuple[str, ...]:
        """The map as the family's docs page draws it, row 0 on top."""
        return self._layout

    @property
    def open_cells(self) -> tuple[Position, ...]:
        """Every non-final passable cell, in row-major order."""
        return self._open_cells

    @property
    def final_cells(self) -> dict[Position, float]:
        """``(row, col) -> treasure value`` of every final cell (a fresh dict)."""
        return dict(self._final_values)

    @property
    def symbol_codes(self) -> Mapping[str, int]:
        """The fixed "neighbors" code table of the grid family (rock reads as ``T``)."""
        return SYMBOL_CODES

    @property
    def fixed_start(self) -> Position | None:
        """The fixed start cell (DST's surface ``(0, 0)``, or a ``start=`` cell); ``None`` if there is none.

        ``pareto_front()`` without ``start`` uses it, even when the episodes themselves start at random.
        """
        return self._fixed_start

    @property
    def obs_mode(self) -> str:
        return self._obs_mode

    @property
    def bits_per_cell(self) -> int:
        """Bits per neighbor in the "neighbors" observation."""
        return self._bits

    @property
    def agent_cell(self) -> Position | None:
        """The agent's current cell, ``None`` before the first reset."""
        return None if self._state is None else self._cells[self._state]

    def neighbors(self, cell: Position) -> str:
        """The 8 chars the "neighbors" view reads around ``cell`` (NW, N, NE, W, E, SW, S, SE)."""
        return observations.neighbor_chars(self._layout, self._checked_cell(cell, "cell"))

    def observation_of(self, cell: Position) -> np.ndarray | int:
        """The observation the agent receives in ``cell`` (a fresh copy)."""
        obs = self._obs[self._state_of[self._checked_cell(cell, "cell")]]
        return obs if isinstance(obs, int) else obs.copy()

    def transition_tables(self) -> TransitionTables:
        """The env's dynamics as arrays over its states (every passable cell, the open ones first), for
        code that steps many copies at once (:mod:`mo_lcs_envs.vector`)."""
        outcomes = self._outcomes
        cells = np.empty(len(self._cells), dtype=object)
        cells[:] = self._cells
        neighbors = np.empty(len(self._cells), dtype=object)
        neighbors[:] = [info["neighbors"] for info in self._info]
        return TransitionTables(
            next_state=np.array([[o[0] for o in row] for row in outcomes], dtype=np.int64),
            reward=np.stack(
                [np.array([-1.0, self._final_values.get(c, 0.0)], dtype=np.float32) for c in self._cells]
            ),
            terminal=np.array([c in self._final_values for c in self._cells]),
            observation=np.array(self._obs, dtype=np.int64 if self._obs_is_int else self._obs[0].dtype),
            cell=cells,
            neighbors=neighbors,
            n_open=len(self._open_cells),
            start=None if self._start_cell is None else self._state_of[self._start_cell],
        )

    def state_of(self, cell: Position) -> int:
        """The index of an open cell in :meth:`transition_tables` (a ``ValueError`` for any other cell)."""
        return self._state_of[self.check_open_cell(cell, "cell")]

    def pareto_front(self, gamma: float = 1.0, start: Position | None = None) -> np.ndarray:
        """The non-dominated discounted ``[time, treasure]`` returns reachable from ``start``.

        ``start`` defaults to the env's fixed start. An env that starts each episode in a random open
        cell has no single front (each episode's return is one cell's): there ``pareto_front(gamma)``
        is a ``ValueError`` saying to pass ``start=``, to call ``pareto_fronts(gamma)``, or to make the
        env with ``start=(row, col)``, whose episodes and front then share that cell. Rows are sorted by
        the first objective. Exact for any ``gamma`` in (0, 1]: computed from the shortest path to each
        final cell (docs/design.md, "Pareto fronts and hypervolume"), keeping the paths that fit in the time limit (``max_episode_steps``); when
        none fits, the one return is the time-out's, ``hv_reference_point(gamma)``.
        """
        gamma = check_gamma(gamma)
        if start is None:
            if self._fixed_start is None:
                name = self.spec.id if self.spec is not None else type(self).__name__
                raise ValueError(
                    f"{name} starts each episode in a random open cell, so it has no single Pareto front: "
                    "pass start=(row, col) for one cell's front (env.unwrapped.open_cells lists them), "
                    "call pareto_fronts(gamma) for every cell's, or make the env with start=(row, col) "
                    f"(gym.make({name!r}, start=(row, col))) so that its episodes and pareto_front() "
                    "share that cell"
                )
            start = self._fixed_start
        cell = self.check_open_cell(start, "start")
        limit = self.max_episode_steps
        distances = {f: d for f, d in self._distances()[cell].items() if d <= limit}
        if not distances:  # no final cell within the limit: every episode times out with nothing
            return self.hv_reference_point(gamma)[None, :]
        return front_from_distances(distances, self._final_values, gamma)

    def pareto_fronts(self, gamma: float = 1.0) -> dict[Position, np.ndarray]:
        """``open cell -> pareto_front(gamma, cell)`` for every open cell."""
        return {cell: self.pareto_front(gamma, cell) for cell in self._open_cells}

    def convex_coverage_set(self, gamma: float = 1.0, start: Position | None = None) -> np.ndarray:
        """The points of ``pareto_front(gamma, start)`` optimal for some linear weight (ties included)."""
        return convex_coverage_set(self.pareto_front(gamma, start))

    def hv_reference_point(self, gamma: float = 1.0) -> np.ndarray:
        """A point weakly dominated by every return reachable within the time limit.

        Time: the discounted cost of running the whole limit; treasure: 0 (the values are positive, and an
        episode that ends without a treasure collects 0).
        """
        gamma = check_gamma(gamma)
        limit = self.max_episode_steps
        worst_time = -discounted_steps(limit, gamma)
        return np.array([worst_time, 0.0])

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        start = check_reset_options(options, ("start",)).get("start")
        if start is not None:
            cell = self.check_open_cell(start, 'options["start"]')
        elif self._start_cell is None:
            cell = self._open_cells[int(self.np_random.integers(len(self._open_cells)))]
        else:
            cell = self._start_cell
        self._state = self._state_of[cell]
        self._terminated = False
        if self.render_mode == "human":
            self.render()
        obs = self._obs[self._state]
        return (obs if isinstance(obs, int) else obs.copy()), dict(self._info[self._state])

    def step(self, action):
        if self._terminated:
            raise ResetNeeded("the episode has terminated: call reset() before step()")
        if action.__class__ is not int or not 0 <= action < self._n_actions:
            action = self._checked_action(action)
        try:
            state, obs, reward, terminated, info = self._outcomes[self._state][action]  # type: ignore[index]
        except TypeError:
            raise ResetNeeded("call reset() before step()") from None
        self._state = state
        self._terminated = terminated
        if self.render_mode == "human":
            self.render()
        return (obs if self._obs_is_int else obs.copy()), reward.copy(), terminated, False, dict(info)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "render() was called without a render_mode; pass render_mode='rgb_array', 'ansi' or 'human' "
                "to gym.make"
            )
            return None
        agents = [] if self._state is None else [self._cells[self._state]]
        return self._get_renderer().render(self.render_mode, agents, self.metadata["render_fps"])

    def draw(self, agents: Sequence[Position] = ()) -> np.ndarray:
        """An ``rgb_array`` frame of the map with agents drawn at ``agents`` (whatever the render mode)."""
        return self._get_renderer().rgb_array([self._checked_cell(c, "agents") for c in agents])

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        # The renderer holds pygame surfaces and windows, which cannot be pickled; it is rebuilt lazily.
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state

    # ------------------------------------------------------------------ internals
    def _get_renderer(self):
        if self._renderer is None:
            from mo_lcs_envs.rendering import GridRenderer  # pygame is imported only when rendering

            title = self.spec.id if self.spec is not None else type(self).__name__
            self._renderer = GridRenderer(self._layout, self._final_values, title=title)
        return self._renderer

    def _build_tables(self) -> None:
        self._obs = [
            observations.encode(self._obs_mode, self._layout, cell, self._bits) for cell in self._cells
        ]
        self._obs_is_int = self._obs_mode == "index"
        self._info = [
            {"cell": cell, "neighbors": observations.neighbor_chars(self._layout, cell)}
            for cell in self._cells
        ]
        rewards = []
        for cell in self._cells:
            reward = np.array([-1.0, self._final_values.get(cell, 0.0)], dtype=np.float32)
            reward.flags.writeable = False  # step hands out copies; the table itself must never change
            rewards.append(reward)
        self._outcomes = []
        for cell in self._cells:
            row = []
            for move in self._moves:
                target = self.move(cell, move)
                s = self._state_of[target]
                row.append((s, self._obs[s], rewards[s], target in self._final_values, self._info[s]))
            self._outcomes.append(tuple(row))

    def move(self, cell: Position, move: Position) -> Position:
        """The cell reached from ``cell`` by the offset ``move``: a wall or the edge leaves it in place."""
        r, c = cell[0] + move[0], cell[1] + move[1]
        if 0 <= r < self.n_rows and 0 <= c < self.n_cols and self._layout[r][c] in Cell.PASSABLE:
            return (r, c)
        return cell  # a move into a wall or off the grid leaves the agent in place

    def _check_reachable(self) -> None:
        """An unreachable goal is a ``ValueError``. Every start an episode can have must reach a
        final cell (else its episodes could only time out), and every final cell must be reachable.
        Two searches over the transition table (forward from the starts, backward from the finals), so
        building a large custom map stays linear in its size."""
        starts = self._open_cells if self._start_cell is None else (self._start_cell,)
        n_open = len(self._open_cells)  # states 0 .. n_open - 1 are open, the rest final (terminal)
        forward = [
            {t for t, *_ in self._outcomes[s]} if s < n_open else set() for s in range(len(self._cells))
        ]
        backward: list[set[int]] = [set() for _ in self._cells]
        for s, targets in enumerate(forward):
            for t in targets:
                backward[t].add(s)

        def closure(sources: set[int], edges: list[set[int]]) -> set[int]:
            seen, stack = set(sources), list(sources)
            while stack:
                for t in edges[stack.pop()]:
                    if t not in seen:
                        seen.add(t)
                        stack.append(t)
            return seen

        start_states = {self._state_of[c] for c in starts}
        finals = set(range(n_open, len(self._cells)))
        stuck = sorted(self._cells[s] for s in start_states - closure(finals, backward))
        if stuck:
            raise ValueError(f"no final cell is reachable from the start cells {stuck}")
        unreachable = sorted(self._cells[s] for s in finals - closure(start_states, forward))
        if unreachable:
            raise ValueError(f"the final cells {unreachable} are unreachable from every start cell")

    def _distances(self) -> dict[Position, dict[Position, int]]:
        """Shortest step counts from every open cell to every reachable final cell (BFS, computed once)."""
        if self._distance_cache is None:
            cache: dict[Position, dict[Position, int]] = {}
            for source in self._open_cells:
                seen = {source: 0}
                reached: dict[Position, int] = {}
                queue = deque([source])
                while queue:
                    cell = queue.popleft()
                    for move in self._moves:
                        target = self.move(cell, move)
                        if target in seen:
                            continue
                        seen[target] = seen[cell] + 1
                        if target in self._final_values:
                            reached[target] = seen[target]  # final cells end the episode: no path through
                        else:
                            queue.append(target)
                cache[source] = reached
            self._distance_cache = cache
        return self._distance_cache

    def _checked_action(self, action: Any) -> int:
        return check_action(action, self.action_space, self.action_names)

    def _checked_cell(self, cell: Any, name: str) -> Position:
        return check_cell(cell, (self.n_rows, self.n_cols), name)

    def check_open_cell(self, cell: Any, name: str) -> Position:
        """``cell`` as a ``(row, col)`` tuple if it is an open cell, else a ``ValueError`` naming ``name``."""
        r, c = self._checked_cell(cell, name)
        if self._layout[r][c] != Cell.OPEN:
            raise ValueError(
                f"{name} {(r, c)} is not an open cell (it is {self._layout[r][c]!r}); "
                "choose one of env.unwrapped.open_cells"
            )
        return (r, c)

    def _checked_start(self, start: Any) -> Position | None:
        if isinstance(start, str):
            if start not in START_RULES:
                raise ValueError(f"start must be one of {START_RULES} or a (row, col) cell, got {start!r}")
            if start == "fixed":
                if self._fixed_start is None:
                    raise ValueError(
                        f"start='fixed' needs a fixed start cell, which {type(self).__name__} has not"
                    )
                return self._fixed_start
            return None
        cell = self.check_open_cell(start, "start")
        self._fixed_start = cell
        return cell
