"""The CoinRun environments of thesis chapter 5 over the one engine of ``engine.py`` (SPEC §3).

``CoinRunBase`` holds everything: level validation, sub-actions (one decision = ``n1`` engine steps of the
action, then ``n2`` of *nothing*), the observation encoders, the engine-step limit, rendering and the
search over decision sequences behind ``pareto_front``. ``CoinRun`` (single objective) and ``MOCoinRun``
(the four multi-objective tasks) only add their reward rule and docstring.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from mo_lcs_envs.core.observations import NEIGHBOR_OFFSETS
from mo_lcs_envs.core.pareto import SearchBudgetExceeded, check_gamma, discounted_steps, non_dominated
from mo_lcs_envs.core.time_limit import TimeLimited
from mo_lcs_envs.core.validation import (
    check_action,
    check_cell,
    check_positive_int,
    check_render_mode,
    check_reset_options,
)
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.maps.coinrun_levels import LEVELS

Position = tuple[int, int]

#: One decision = n1 engine steps of the action then n2 of "nothing" (thesis §5.3.3). (4, 5) is the only
#: split of 9 giving 6-7 decisions from the start to the coin in both Env1 and Env5 (thesis §5.4.2);
#: tests/test_coinrun_engine.py re-derives it by breadth-first search over decisions.
DEFAULT_SUB_ACTIONS = (4, 5)
DEFAULT_MAX_ENGINE_STEPS = 1000
OBS_MODES = ("neighbors", "chars", "state", "rgb")
TASKS = ("coin", "action_bias", "step_vs_reward", "multi_coin")

# The fixed "neighbors" code table of the whole CoinRun family (SPEC §3), so train/test pairs share it.
SYMBOL_CODES: Mapping[str, int] = {
    ch: i
    for i, ch in enumerate((".", "A", "S", "%", "$", "1", "T", "N", "2", "#", "&", "^", "|", "P", "a", "b"))
}
RGB_VIEW = 64

COIN_REWARD = 1000.0  # thesis §5.2.2: the coin is worth 1000
RIGHT_JUMP_BONUS = 150.0  # Action Bias: 150 per right-jump decision, and 150 on the coin
DEFAULT_COIN_VALUES: Mapping[str, float] = {"1": 60.0, "2": 30.0}  # Step vs Reward, thesis §5.6.2
#: States a custom level's reachability check visits at most (about a second of search).
REACHABILITY_BUDGET = 20_000
#: States the same check visits on a thesis level whose start or dynamics were changed (under a second).
CHANGED_DYNAMICS_BUDGET = 2_000
#: States ``search`` (so ``shortest_decisions`` and ``pareto_front``) visits at most by default (a few
#: minutes, about 4 on 2 shared cores; Jump Block's front needs 200,000-400,000) before it raises rather than
#: answer incompletely.
SEARCH_BUDGET = 1_000_000


def check_level(rows: Any, name: str = "level") -> tuple[str, ...]:
    """Validate a level: equal-length strings of the 2018 codes, walls down both sides and along the
    bottom, at least one coin. Raises ``ValueError`` naming ``name``."""
    if isinstance(rows, str) or not isinstance(rows, Sequence) or not rows:
        raise ValueError(f"{name} must be a non-empty list of equal-length strings, got {rows!r}")
    if not all(isinstance(r, str) and r for r in rows):
        raise ValueError(f"{name} must contain non-empty strings only, got {rows!r}")
    rows = tuple(rows)
    if len({len(r) for r in rows}) != 1:
        raise ValueError(f"{name} rows must have equal lengths (ragged rows), got {[len(r) for r in rows]}")
    unknown = sorted({c for r in rows for c in r} - eng.LEVEL_CHARS)
    if unknown:
        raise ValueError(
            f"{name} has unknown chars {unknown}; accepted are {''.join(sorted(eng.LEVEL_CHARS))}"
        )
    if len(rows) < 3 or len(rows[0]) < 3:
        raise ValueError(f"{name} must be at least 3x3 (border walls around free cells)")
    border = [rows[-1], "".join(r[0] for r in rows), "".join(r[-1] for r in rows)]
    if any(c not in eng.WALL_CHARS for side in border for c in side):
        raise ValueError(
            f"{name} needs a border of walls ({''.join(sorted(eng.WALL_CHARS))}) down the first and last "
            "columns and along the bottom row"
        )
    if not any(c in eng.COIN_CHARS for r in rows for c in r):
        raise ValueError(f"{name} has no coin (1 or 2)")
    return rows


class _SharedCache(dict):
    """A dict that deep copies share: the evaluation protocol scores on a deep copy of the env, and the
    front it searches there (up to minutes) must serve the next checkpoint too. Pickling still copies it."""

    def __deepcopy__(self, memo: dict[int, Any]) -> _SharedCache:
        return self

    def __reduce__(self) -> Any:
        return (_SharedCache, (dict(self),))


_FRONT_CACHES: dict[tuple, _SharedCache] = {}
"""One front cache per deterministic dynamics in this process: every env built with the same class,
task, coin values, level, goal, sub-actions, engine-step limit and physics (and no jump noise) shares
it. A benchmark builds a fresh env for every seed, and Jump Block's front takes about a minute to
search; this way a process searches it once. The cache's keys carry the rest (gamma, start, horizon,
budget)."""


class CoinRunBase(TimeLimited, gym.Env):
    """Shared machinery of the CoinRun envs; ``CoinRun`` and ``MOCoinRun`` set the reward rule."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 8}
    #: The registry's decision limit (thesis §5.4.2: 100 main steps mean "coin not reached").
    default_max_episode_steps: ClassVar[int] = 100
    task: str = "coin"

    def __init__(
        self,
        level: str | Sequence[str] = "env1",
        *,
        start: Position | None = None,
        sub_actions: tuple[int, int] = DEFAULT_SUB_ACTIONS,
        max_engine_steps: int = DEFAULT_MAX_ENGINE_STEPS,
        physics: str = "coinrun2018",
        jump_noise: str | None = None,
        obs_mode: str = "neighbors",
        markers: bool = True,
        goal: Position | None = None,
        render_mode: str | None = None,
    ) -> None:
        if isinstance(level, str):
            if level not in LEVELS:
                raise ValueError(f"level must be one of {sorted(LEVELS)} or a list of strings, got {level!r}")
            spec = LEVELS[level]
            self.level_name: str | None = level
            rows, level_start, level_markers = spec.rows, spec.start, spec.markers
            goal = spec.goal if goal is None else goal
        else:
            self.level_name = None
            rows, level_start, level_markers = check_level(level), None, ()
        self._rows = rows
        self.n_rows, self.n_cols = len(rows), len(rows[0])
        if physics not in eng.PHYSICS:
            raise ValueError(f"physics must be one of {eng.PHYSICS}, got {physics!r}")
        if jump_noise not in eng.JUMP_NOISE:
            raise ValueError(f"jump_noise must be one of {eng.JUMP_NOISE}, got {jump_noise!r}")
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode must be one of {OBS_MODES}, got {obs_mode!r}")
        check_render_mode(render_mode, self.metadata)
        self.sub_actions = self._checked_sub_actions(sub_actions)
        check_positive_int(max_engine_steps, "max_engine_steps")
        self.max_engine_steps = int(max_engine_steps)
        if not isinstance(markers, (bool, np.bool_)):
            raise ValueError(f"markers must be True or False, got {markers!r}")
        self.physics, self.jump_noise, self.render_mode = physics, jump_noise, render_mode
        self._obs_mode = obs_mode
        self.markers: tuple[tuple[Position, str], ...] = tuple(level_markers) if markers else ()
        self.coin_cells: dict[Position, str] = {
            (r, c): ch for r, line in enumerate(rows) for c, ch in enumerate(line) if ch in eng.COIN_CHARS
        }
        if goal is not None:
            goal = self._checked_cell(goal, "goal")
            if goal not in self.coin_cells:
                raise ValueError(
                    f"goal {goal} is not a coin cell; the coins are at {sorted(self.coin_cells)}"
                )
        self.goal = goal
        self.engine = eng.CoinRunEngine(
            rows,
            physics=physics,
            jump_noise=jump_noise,
            terminal_coins=None if goal is None else [goal],
            uniform=self._uniform,
        )
        if start is None:
            if level_start is None:
                raise ValueError("a custom level needs start=(row, col), a free '.' cell")
            start = level_start
        self.start = self._checked_free_cell(start, "start")

        # "neighbors" / "chars": markers change what is read, never the physics (thesis §5.3.2).
        view = [list(line) for line in rows]
        for (r, c), ch in self.markers:
            view[r][c] = ch
        self._view = tuple("".join(line) for line in view)
        self._marked = {cell for cell, _ in self.markers}
        largest = max(SYMBOL_CODES[ch] for line in (*self._view, eng.OUTSIDE) for ch in line)
        self._bits = max(1, int(largest).bit_length())
        self.observation_space = self._make_observation_space()
        self.action_space = spaces.Discrete(eng.N_ACTIONS)
        self.action_names = eng.ACTION_NAMES
        self._setup_rewards()
        if self.level_name is None:
            self._check_reachable(REACHABILITY_BUDGET)
        elif (self.start, self.sub_actions, physics) != (level_start, DEFAULT_SUB_ACTIONS, "coinrun2018"):
            # The thesis levels are known solvable with their own start and dynamics only: procgen's
            # taller box, for one, cannot leave Jump Left's one-cell tunnel. A short search proves such a
            # dead start. Not checked: a shorter max_engine_steps (a time limit, as for the grid worlds)
            # and jump noise (the search draws one outcome per jump, so it proves nothing).
            self._check_reachable(CHANGED_DYNAMICS_BUDGET)

        self._obs_cache: dict[tuple, np.ndarray] = {}
        # pareto_front's answers (or its budget error) per (gamma, start, horizon, max_states): the level
        # and the dynamics are fixed per instance, and the search can take minutes (Jump Block)
        self._front_cache: dict[tuple, np.ndarray | SearchBudgetExceeded] = self._shared_front_cache()
        self._engine_steps = 0
        self._decisions = 0
        self._coins_collected = 0
        # which coins are left, as the engine's snapshot: part of the observation cache's key, because
        # two episodes can collect the same number of coins but different ones (Multi-Coin)
        self._coins_left = self.engine.coin_state()
        self._needs_reset = True
        self._renderer: Any = None

    def _shared_front_cache(self) -> _SharedCache:
        """This env's entry of :data:`_FRONT_CACHES`; a cache of its own with jump noise, where a search's
        answer depends on the random draws."""
        if self.jump_noise is not None:
            return _SharedCache()
        values = tuple(sorted(getattr(self, "coin_values", {}).items()))
        dynamics = (type(self), self.task, values, self._rows, self.goal, self.sub_actions,
                    self.max_engine_steps, self.physics)  # fmt: skip
        return _FRONT_CACHES.setdefault(dynamics, _SharedCache())

    # ------------------------------------------------------------------ reward rule (subclasses)
    def _setup_rewards(self) -> None:
        raise NotImplementedError

    def _decision_reward(self, action: int, collected: list[tuple[int, int, str]]) -> Any:
        raise NotImplementedError

    # ------------------------------------------------------------------ public helpers
    @property
    def layout(self) -> tuple[str, ...]:
        """The level as given, top row first (2018 codes, markers not applied)."""
        return self._rows

    @property
    def observed_layout(self) -> tuple[str, ...]:
        """The level as the "neighbors" view reads it: markers overlaid."""
        return self._view

    @property
    def symbol_codes(self) -> Mapping[str, int]:
        return SYMBOL_CODES

    @property
    def bits_per_cell(self) -> int:
        return self._bits

    @property
    def obs_mode(self) -> str:
        return self._obs_mode

    def get_keys_to_action(self) -> dict[str, int]:
        """Keys for ``gymnasium.utils.play.play``: d right, a left, w jump (fires on release), s down."""
        return {
            "d": eng.RIGHT,
            "a": eng.LEFT,
            "w": eng.JUMP,
            "dw": eng.RIGHT_JUMP,
            "aw": eng.LEFT_JUMP,
            "s": eng.DOWN,
        }

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        start = self.start
        chosen = check_reset_options(options, ("start",)).get("start")
        if chosen is not None:
            start = self._checked_free_cell(chosen, 'options["start"]')
        self.engine.reset(*start)
        self._engine_steps = self._decisions = self._coins_collected = 0
        self._coins_left = self.engine.coin_state()
        self._needs_reset = False
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info()

    def step(self, action):
        if action.__class__ is not int or not 0 <= action < eng.N_ACTIONS:
            action = self._checked_action(action)
        if self._needs_reset:
            raise ResetNeeded("call reset() before step(), and after an episode ends")
        engine = self.engine
        n1, n2 = self.sub_actions
        collected: list[tuple[int, int, str]] = []
        truncated = False
        for i in range(n1 + n2):
            engine.step(action if i < n1 else eng.NOTHING)
            self._engine_steps += 1
            if engine.collected:
                collected += engine.collected
            if engine.done:
                break
            if self._engine_steps >= self.max_engine_steps:
                truncated = True  # the engine-step limit is the env's own (SPEC §3)
                break
        self._decisions += 1
        if collected:
            self._coins_collected += len(collected)
            self._coins_left = engine.coin_state()
        terminated = engine.done
        self._needs_reset = terminated or truncated
        reward = self._decision_reward(action, collected)
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated and not terminated, self._info()

    def render(self):
        renderer = self._renderer
        if renderer is not None and self.render_mode == "rgb_array":
            return renderer.rgb_array(self.engine)  # the per-step path, after the first frame
        if self.render_mode is None:
            gym.logger.warn(
                "render() was called without a render_mode; pass render_mode='rgb_array' or 'human'"
            )
            return None
        renderer = self._get_renderer()
        if self.render_mode == "rgb_array":
            return renderer.rgb_array(self.engine)
        renderer.human(self.engine, self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # pygame surfaces and windows cannot be pickled; rebuilt lazily
        state["_obs_cache"] = {}
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.engine.uniform = self._uniform

    # ------------------------------------------------------------------ observations
    def _make_observation_space(self) -> spaces.Space:
        if self._obs_mode == "neighbors":
            return spaces.MultiBinary(len(NEIGHBOR_OFFSETS) * self._bits)
        if self._obs_mode == "chars":
            return spaces.MultiDiscrete([len(SYMBOL_CODES)] * len(NEIGHBOR_OFFSETS))
        if self._obs_mode == "state":
            limit = max(eng.MAX_JUMP, eng.MAX_SPEED)
            return spaces.Box(
                low=np.array([0.0, 0.0, -eng.MAX_SPEED, -eng.MAX_JUMP], dtype=np.float32),
                high=np.array([self.n_cols, self.n_rows, eng.MAX_SPEED, limit], dtype=np.float32),
                dtype=np.float32,
            )
        return spaces.Box(0, 255, (RGB_VIEW, RGB_VIEW, 3), dtype=np.uint8)

    def neighbors(self, cell: Position | None = None) -> str:
        """The 8 chars the "neighbors" view reads around ``cell`` (default: the agent's rounded cell)."""
        row, col = self.engine.cell() if cell is None else self._checked_cell(cell, "cell")
        coins = self.engine._coin
        chars = []
        for dr, dc in NEIGHBOR_OFFSETS:
            r, c = row + dr, col + dc
            if not (0 <= r < self.n_rows and 0 <= c < self.n_cols):
                chars.append(eng.OUTSIDE)
                continue
            ch = self._view[r][c]
            gone = (r, c) in self.coin_cells and not coins[self.engine.index(c, self.n_rows - 1 - r)]
            if gone and (r, c) not in self._marked:
                ch = eng.SKY  # a collected coin is gone
            chars.append(ch)
        return "".join(chars)

    def _observation(self) -> np.ndarray:
        mode = self._obs_mode
        if mode == "state":
            e = self.engine
            return np.array([e.x, e.y, e.vx, e.vy], dtype=np.float32)
        if mode == "rgb":
            return self._get_renderer().agent_view(self.engine)
        key = (*self.engine.cell(), self._coins_left)
        obs = self._obs_cache.get(key)
        if obs is None:
            codes = [SYMBOL_CODES[ch] for ch in self.neighbors()]
            if mode == "chars":
                obs = np.array(codes, dtype=np.int64)
            else:
                bits = self._bits
                obs = np.array(
                    [(code >> (bits - 1 - b)) & 1 for code in codes for b in range(bits)], dtype=np.int8
                )
            self._obs_cache[key] = obs
        return obs.copy()

    def _info(self) -> dict[str, Any]:
        e = self.engine
        return {
            "agent_state": (float(e.x), float(e.y), float(e.vx), float(e.vy)),
            "engine_steps": self._engine_steps,
            "cell": e.cell(),
            "coins_collected": self._coins_collected,
        }

    # ------------------------------------------------------------------ search over decisions
    def _decide(self, action: int) -> tuple[list[tuple[int, int, str]], bool, int]:
        """Runs one decision on the engine without touching the episode counters (for searches)."""
        engine, (n1, n2) = self.engine, self.sub_actions
        collected: list[tuple[int, int, str]] = []
        steps = 0
        for i in range(n1 + n2):
            engine.step(action if i < n1 else eng.NOTHING)
            steps += 1
            if engine.collected:
                collected += engine.collected
            if engine.done:
                break
        return collected, engine.done, steps

    def search(
        self,
        start: Position | None = None,
        horizon: int | None = None,
        stop: Any = None,
        max_states: int = SEARCH_BUDGET,
    ) -> dict[tuple, list[int]]:
        """Breadth-first search over decision sequences from ``start`` (default: the level's start).

        Returns ``outcome -> shortest action list`` for every distinct episode-ending outcome found within
        ``horizon`` decisions (default: the time limit), where an outcome is the tuple of coins
        ``(row, col, char)`` collected on the way, in order of collection sets (sorted), plus ``"dead"`` for
        deaths. The engine-step limit is respected. States are deduplicated on the exact float32 state.
        ``stop(found)``, called after each depth, ends the search early when it returns true. The env's
        episode is left untouched.

        Raises ``SearchBudgetExceeded`` (a ``RuntimeError``) when more than ``max_states`` distinct states
        are visited before the search ends (exhausted, ``stop`` or ``horizon``): its answer would be
        incomplete, and the exact float32 states of a level whose goal is far (or unreachable) can number
        in the tens of millions.
        """
        check_positive_int(max_states, "max_states")
        saved = self.engine.get_state()
        try:
            found = self._search(start, horizon, stop, int(max_states))
        finally:
            self.engine.set_state(saved)
        if self._search_over_budget:
            raise SearchBudgetExceeded(
                f"the search visited more than {max_states:,} states without finishing (from "
                f"{self.start if start is None else start}, {len(found)} outcome(s) found so far): pass a "
                "smaller horizon= or a larger max_states=",
                depth=self._search_depth,
                found=found,
            )
        return found

    def _search(
        self, start: Position | None, horizon: int | None, stop: Any, budget: float = float("inf")
    ) -> dict[tuple, list[int]]:
        start = self.start if start is None else self._checked_free_cell(start, "start")
        horizon = self.max_episode_steps if horizon is None else int(horizon)
        engine = self.engine
        self._search_over_budget = False
        engine.reset(*start)
        root = engine.get_state()
        seen = {engine.key()}
        # node: (engine state, coins collected so far (sorted tuple), path, engine steps)
        frontier: list[tuple[tuple, tuple, list[int], int]] = [(root, (), [], 0)]
        found: dict[tuple, list[int]] = {}
        per_decision = sum(self.sub_actions)
        self._search_depth = 0  # depths searched completely, for SearchBudgetExceeded
        for _depth in range(horizon):
            nxt = []
            for state, coins, path, steps in frontier:
                if steps + per_decision > self.max_engine_steps:
                    continue
                for action in range(eng.N_ACTIONS):
                    engine.set_state(state)
                    collected, done, used = self._decide(action)
                    got = tuple(sorted(coins + tuple(collected))) if collected else coins
                    if done:
                        outcome = (*got, "dead") if engine.dead else got
                        if outcome not in found:
                            found[outcome] = [*path, action]
                        continue
                    key = engine.key()
                    if key in seen:
                        continue
                    seen.add(key)
                    nxt.append((engine.get_state(), got, [*path, action], steps + used))
            frontier = nxt
            self._search_depth = _depth + 1
            if not frontier or (stop is not None and stop(found)):
                break
            # over budget only with depths left to search: after the last one the answer is complete
            if len(seen) > budget and _depth < horizon - 1:
                self._search_over_budget = True
                break
        self._search_exhausted = not frontier
        return found

    def shortest_decisions(
        self, start: Position | None = None, horizon: int | None = None, max_states: int = SEARCH_BUDGET
    ) -> int | None:
        """The fewest decisions from ``start`` to any episode-ending coin (``None`` if none within horizon)."""

        def reached(found: dict[tuple, list[int]]) -> bool:
            return any("dead" not in outcome for outcome in found)

        found = self.search(start, horizon, reached, max_states)
        paths = [p for outcome, p in found.items() if "dead" not in outcome]
        return min((len(p) for p in paths), default=None)

    def pareto_front(
        self,
        gamma: float = 1.0,
        start: Position | None = None,
        horizon: int | None = None,
        max_states: int = SEARCH_BUDGET,
    ) -> np.ndarray:
        """The non-dominated discounted returns from ``start``, by search over decision sequences.

        Exact for the Step vs Reward, Jump Block and Jump Left ids (an episode's return depends only on
        which coin ends it and after how many decisions) for any ``gamma`` in (0, 1], and for Multi-Coin
        at ``gamma = 1``; rows sorted by the first objective. The search covers ``horizon`` decisions
        (default: the time limit) and stops as soon as the best coin value is reached, since every later
        return is dominated. Pure Python: Env1/Env5 take well under a second, Jump Block (coin 1 after
        14 decisions) about a minute. The answer is cached, for this env, its copies and every env of the
        process with the same dynamics (:data:`_FRONT_CACHES`), so asking again (an evaluation at every
        checkpoint, the next seed) costs nothing; so is ``SearchBudgetExceeded``, raised again without a
        search."""
        gamma = check_gamma(gamma)
        problem = self._front_problem(gamma)
        if problem is not None:
            raise ValueError(problem)
        start = self.start if start is None else self._checked_free_cell(start, "start")
        # the limit the search uses, not the argument: max_episode_steps can change, and copies share this
        horizon = self.max_episode_steps if horizon is None else int(horizon)
        key = (gamma, start, horizon, max_states)
        if key not in self._front_cache:
            try:
                self._front_cache[key] = self._pareto_front(gamma, start, horizon, max_states)
            except SearchBudgetExceeded as error:
                self._front_cache[key] = error
        cached = self._front_cache[key]
        if isinstance(cached, SearchBudgetExceeded):
            raise SearchBudgetExceeded(*cached.args, depth=cached.depth, found=cached.found)
        return cached.copy()

    def has_pareto_front(self, gamma: float = 1.0) -> bool:
        """Whether ``pareto_front(gamma)`` is defined for this id: the Step vs Reward, Jump Block and Jump
        Left tasks at any ``gamma``, Multi-Coin at ``gamma = 1``. (It may still exceed its search budget:
        Multi-Coin Env1's goal is unreachable by decisions.)"""
        return self._front_problem(check_gamma(gamma)) is None

    def _front_problem(self, gamma: float) -> str | None:
        if self.task not in ("step_vs_reward", "multi_coin"):
            return (
                f"pareto_front is defined for the step_vs_reward and multi_coin tasks, not {self.task!r}: "
                "the Action Bias front grows with the time limit and the single-objective ids have none"
            )
        if self.task == "multi_coin" and gamma != 1.0:
            return "the Multi-Coin front is computed for gamma = 1 only"
        return None

    def _pareto_front(
        self, gamma: float, start: Position, horizon: int | None, max_states: int
    ) -> np.ndarray:
        if self.task == "multi_coin":
            best = float(len(self.coin_cells))
        else:
            best = max(self.coin_values[ch] for ch in self.coin_cells.values())

        def value(outcome: tuple) -> float:
            if self.task == "multi_coin":
                return float(len(outcome))
            return sum(self.coin_values[ch] for _, _, ch in outcome)

        def done(found: dict[tuple, list[int]]) -> bool:
            # every later outcome takes more decisions for at most the best value: dominated
            return any("dead" not in o and value(o) >= best for o in found)

        points = []
        for outcome, path in self.search(start, horizon, done, max_states).items():
            if "dead" in outcome:
                continue
            d = len(path)
            time = -discounted_steps(d, gamma)
            points.append([value(outcome) * (1.0 if self.task == "multi_coin" else gamma ** (d - 1)), time])
        return non_dominated(points)

    # ------------------------------------------------------------------ validation
    def _uniform(self) -> float:
        return float(self.np_random.random())

    def _check_reachable(self, budget: int) -> None:
        """Raise if no coin is reachable. First a flood fill over the non-wall cells: the 1 x 1 box only
        ever overlaps cells of the 4-connected region of its start, and the engine touches the 2 x 2 cells
        from its corner, so it can collect only coins within one cell (diagonals included) of that region;
        a coin farther is unreachable for certain. Then a bounded search of the dynamics, which raises
        only when it has provably visited every state reachable from the start: a large custom level
        whose coins the search cannot settle within ``budget`` states is accepted (never rejected on a
        hunch)."""
        open_cells = {self.start}
        frontier = [self.start]
        while frontier:
            r, c = frontier.pop()
            for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                inside = 0 <= nr < self.n_rows and 0 <= nc < self.n_cols
                if inside and (nr, nc) not in open_cells and self._rows[nr][nc] not in eng.WALL_CHARS:
                    open_cells.add((nr, nc))
                    frontier.append((nr, nc))
        touchable = {(r + dr, c + dc) for r, c in open_cells for dr in (-1, 0, 1) for dc in (-1, 0, 1)}
        if not touchable & self.coin_cells.keys():
            raise ValueError(
                f"level has no coin reachable from start {self.start}: walls enclose every coin "
                f"(coins at {sorted(self.coin_cells)})"
            )

        def reached(found: dict[tuple, list[int]]) -> bool:
            return any("dead" not in outcome for outcome in found)

        saved = self.engine.get_state()
        try:
            found = self._search(None, self.default_max_episode_steps, reached, budget)
        finally:
            self.engine.set_state(saved)
        if not reached(found) and self._search_exhausted:
            raise ValueError(
                f"level has no coin reachable from start {self.start} with sub_actions={self.sub_actions}, "
                f"physics={self.physics!r}, max_engine_steps={self.max_engine_steps} (every reachable state "
                "was searched)"
            )

    def _checked_sub_actions(self, sub_actions: Any) -> tuple[int, int]:
        try:
            n1, n2 = sub_actions
            ok = all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) for n in (n1, n2))
        except (TypeError, ValueError):
            ok = False
        if not ok or n1 < 1 or n2 < 0:
            raise ValueError(f"sub_actions must be a pair (n1 >= 1, n2 >= 0) of ints, got {sub_actions!r}")
        return int(n1), int(n2)

    def _checked_action(self, action: Any) -> int:
        return check_action(action, self.action_space, eng.ACTION_NAMES)

    def _checked_cell(self, cell: Any, name: str) -> Position:
        return check_cell(cell, (self.n_rows, self.n_cols), name, what="level")

    def _checked_free_cell(self, cell: Any, name: str) -> Position:
        r, c = self._checked_cell(cell, name)
        if self._rows[r][c] != eng.SKY:
            raise ValueError(
                f"{name} {(r, c)} is not a free '.' cell (it is {self._rows[r][c]!r}, e.g. inside a wall)"
            )
        return (r, c)

    def _get_renderer(self):
        if self._renderer is None:
            from mo_lcs_envs.rendering.coinrun import CoinRunRenderer  # pygame only when rendering

            title = self.spec.id if self.spec is not None else type(self).__name__
            self._renderer = CoinRunRenderer(self._rows, self.markers, title=title)
        return self._renderer


class CoinRun(CoinRunBase):
    """CoinRun (single objective): reach the coin; 1000 on the coin, returned as a Python float.

    ## Description
    OpenAI's 2018 CoinRun (thesis chapter 5, §5.2-§5.5) on the thesis' small fixed levels Env1 (Fig 5.2)
    and Env5 (Fig 5.3), re-implemented step for step in pure Python (see `docs/coinrun.md` for the
    physics). One `step` is one *decision* of `sub_actions=(4, 5)`: 4 engine steps of the action, then
    5 of *nothing* (thesis §5.3.3, the 9-step "main step"). Surprising but faithful: holding jump never
    jumps, the jump fires when jump is released (the 5 *nothing* steps release it); crates are one-way
    platforms.

    | id | level |
    |---|---|
    | `CoinRun-Env1-v0` | Env1 (11x11), thesis Fig 5.2 |
    | `CoinRun-Env5-v0` | Env5 (11x11), thesis Fig 5.3 |

    ## Observation Space
    `obs_mode="neighbors"` (default): the 8 chars around the agent's rounded cell (NW, N, NE, W, E, SW, S,
    SE; outside the level reads `A`), the de-aliasing markers (thesis §5.3.2) replacing the chars they sit
    on, each as a fixed CoinRun code (`.`=0 `A`=1 `S`=2 `%`=3 `$`=4 `1`=5 `T`=6 `N`=7 `2`=8 `#`=9 ...)
    in 3 bits, most significant first: `MultiBinary(24)`. `"chars"`: the 8 codes, `MultiDiscrete([16]*8)`;
    `"state"`: `Box` `[x, y, vx, vy]` float32; `"rgb"`: a 64x64x3 `uint8` view centred on the agent.
    `info` holds `agent_state` `(x, y, vx, vy)`, `engine_steps`, `cell` `(row, col)` and
    `coins_collected`.

    ## Action Space
    `Discrete(7)` (thesis Table 5.1): 0 nothing, 1 right, 2 left, 3 jump, 4 right-jump, 5 left-jump,
    6 down.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | coin: 1000 on the decision that collects it, 0 otherwise (a Python float) | 0 | 1000 |

    ## Starting State
    At rest in the start cell `(9, 1)`, on the left-hand ground; `reset(options={"start": (row, col)})`
    starts in another free cell.

    ## Episode End
    Terminates on the decision that collects the coin, or on death (lava `^`/`|`, spikes `P`). Truncated
    after 100 decisions (`max_episode_steps`, the thesis' limit) or `max_engine_steps=1000` engine steps,
    whichever comes first: the engine-step limit is enforced by the env itself and reported as
    `truncated=True`. With `sub_actions=(1, 0)` pass `max_episode_steps=1000` to `gym.make` as well.

    ## Arguments
    ```python
    import gymnasium as gym
    import mo_lcs_envs

    env = gym.make("CoinRun-Env1-v0", sub_actions=(4, 5), obs_mode="neighbors", render_mode="rgb_array")
    ```
    `level`: a level name or a list of strings in the 2018 codes (then `start=(row, col)` is required,
    and the level is checked: a `ValueError` for a missing border, an unknown code, a start off a free
    cell, or no coin the start can reach; a coin walled off (more than a cell away from the region the
    agent can move in) is always caught, one out of jumping reach only when the search of the level's
    states finishes within `REACHABILITY_BUDGET`);
    `start`; `sub_actions=(n1, n2)`; `max_engine_steps`; `physics`: `"coinrun2018"` (default) or
    `"procgen"`; `jump_noise`: `None` or `"thesis"` (eqs 5.4-5.5); `obs_mode`; `markers`;
    `render_mode`: `rgb_array`, `human`. `env.unwrapped.get_keys_to_action()` is the key map of
    `gymnasium.utils.play.play`.

    ## Pareto Front
    Single objective: no front. `env.unwrapped.shortest_decisions()` is the fewest decisions to the coin
    (7 in Env1, 6 in Env5 with the default `sub_actions`), by breadth-first search over decisions.

    ## Version History
    - v0: initial release
    """

    task = "coin"

    def _setup_rewards(self) -> None:
        self.reward_dim = 1
        self.reward_space = spaces.Box(0.0, COIN_REWARD, (1,), dtype=np.float32)

    def _decision_reward(self, action: int, collected: list[tuple[int, int, str]]) -> float:
        return COIN_REWARD if self.engine.done and not self.engine.dead else 0.0


class MOCoinRun(CoinRunBase):
    """Multi-objective CoinRun: Action Bias, Step vs Reward, Jump Block, Jump Left and Multi-Coin.

    ## Description
    The bi-objective CoinRun tasks of thesis chapter 5 over the same engine as `CoinRun` (2018 physics,
    decisions of `sub_actions=(4, 5)`; jump fires on release, crates are one-way platforms):

    | id | task | level | reward vector |
    |---|---|---|---|
    | `MOCoinRun-Env1-v0`, `-Env5-v0` | `action_bias` (§5.2.2) | Env1 / Env5 | `[150 per right-jump decision + 150 on the coin, 1000 on the coin]` |
    | `MOCoinRunStepVsReward-Env1-v0`, `-Env5-v0` | `step_vs_reward` (§5.6.2) | Env1 / Env5 + coin `2` at (4, 1) | `[coin value (2 = 30, 1 = 60), -1 per decision]` |
    | `MOCoinRunJumpBlock-Block4-v0`, `-Block7-v0` | `step_vs_reward` (§5.8.3) | Jump Block, Figs 5.58-5.59 | as Step vs Reward |
    | `MOCoinRunJumpLeft-Env1-v0`, `-Env5-v0` | `step_vs_reward` (§5.8.3) | Jump Left, Figs 5.60-5.61 | values swapped (`2` = 60, `1` = 30) |
    | `MOCoinRunMultiCoin-Env1-v0`, `-Env5-v0` | `multi_coin` (§5.8.1) | Multi-Coin, Figs 5.51-5.52 | `[coins collected, -1 per decision]` |

    Train/test pairs for generalisation are `mo_lcs_envs.GENERALIZATION_PAIRS`.

    ## Observation Space
    As `CoinRun`: `obs_mode="neighbors"` (default) reads the 8 chars around the rounded cell in the fixed
    CoinRun code table, in the fewest bits covering the largest code of the level (3 bits, 24 in all, for
    Env1/Env5; 4 bits once `2` or `#` appear, so each train/test pair shares one encoding). Markers
    (`markers=True`) overlay the Env1/Env5-based levels. `"chars"`, `"state"`, `"rgb"` as `CoinRun`.

    ## Action Space
    `Discrete(7)` (thesis Table 5.1): 0 nothing, 1 right, 2 left, 3 jump, 4 right-jump, 5 left-jump,
    6 down.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | Action Bias: right-jump bonus; Step vs Reward / Jump Block / Jump Left: coin value; Multi-Coin: coins | 0 | 300 / largest coin value / number of coins |
    | 1 | Action Bias: 1000 on the coin; the others: -1 per decision | 0 / -1 | 1000 / -1 |

    `env.unwrapped.reward_space` holds the exact bounds of each id.

    ## Starting State
    At rest in the level's start cell (`(9, 1)`; `(10, 1)` in Jump Left Env1);
    `reset(options={"start": (row, col)})` starts in another free cell.

    ## Episode End
    Terminates on the coin (any coin; in Multi-Coin only the right-hand goal coin, the others are
    collected on the way) or on death. Truncated after 100 decisions (`max_episode_steps`) or
    `max_engine_steps=1000` engine steps (enforced by the env, `truncated=True`), whichever comes first.

    ## Arguments
    ```python
    import gymnasium as gym
    import mo_lcs_envs

    env = gym.make("MOCoinRunStepVsReward-Env1-v0", sub_actions=(4, 5), render_mode="rgb_array")
    front = env.unwrapped.pareto_front(gamma=1.0)
    ```
    As `CoinRun`, plus `task` (set by the id), `coin_values` (a `{"1": v1, "2": v2}` dict for the
    coin-value tasks) and `goal` (the episode-ending coin of Multi-Coin).

    ## Pareto Front
    `env.unwrapped.pareto_front(gamma)` searches decision sequences breadth-first from the start (exact
    float32 states deduplicated) within the time limit. Step vs Reward: coin 2 in 1 decision (30) and
    coin 1 in 7 (Env1) or 6 (Env5) decisions (60), the thesis' two points (Fig 5.50). Jump Block: 30 in
    1 and 60 in 14; Jump Left: 30 in 8 and 60 in 11; Multi-Coin Env5 (gamma 1): 3, 4 and 5 coins in 8,
    10 and 12 decisions. Multi-Coin Env1's goal coin is not reachable with decisions (no sequence of up
    to 12 decisions, and the physics says none at all: see `docs/coinrun.md`), only with raw steps
    (`sub_actions=(1, 0)`, 22 steps). The Action Bias front is not computed (it grows with the time
    limit: every extra right-jump decision adds 150). A search that would visit more than `max_states`
    (default 1,000,000) states raises `RuntimeError` instead of answering incompletely.

    ## Version History
    - v0: initial release
    """

    def __init__(
        self,
        level: str | Sequence[str] = "env1",
        *,
        task: str = "action_bias",
        coin_values: Mapping[str, float] | None = None,
        **kwargs: Any,
    ) -> None:
        if task not in TASKS[1:]:
            raise ValueError(f"task must be one of {TASKS[1:]}, got {task!r}")
        self.task = task
        values = dict(DEFAULT_COIN_VALUES if coin_values is None else coin_values)
        if set(values) != set(eng.COIN_CHARS) or not all(
            isinstance(v, (int, float)) and np.isfinite(v) and v >= 0 for v in values.values()
        ):
            raise ValueError(
                f"coin_values must map both '1' and '2' to finite values >= 0, got {coin_values!r}"
            )
        self.coin_values = {k: float(v) for k, v in values.items()}
        super().__init__(level, **kwargs)
        if task == "multi_coin" and self.goal is None:
            raise ValueError("task='multi_coin' needs goal=(row, col), the coin that ends the episode")

    def _setup_rewards(self) -> None:
        self.reward_dim = 2
        if self.task == "action_bias":
            low, high = [0.0, 0.0], [2 * RIGHT_JUMP_BONUS, COIN_REWARD]
        elif self.task == "multi_coin":
            low, high = [0.0, -1.0], [float(len(self.coin_cells)), -1.0]
        else:
            # a decision ends at the first coin, inside one 2x2 touch window: bound by the best window
            best = 0.0
            for r in range(self.n_rows):
                for c in range(self.n_cols):
                    window = [self.coin_cells.get((r + i, c + j)) for i in (0, 1) for j in (0, 1)]
                    best = max(best, sum(self.coin_values[ch] for ch in window if ch))
            low, high = [0.0, -1.0], [best, -1.0]
        self.reward_space = spaces.Box(
            np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32
        )

    def _decision_reward(self, action: int, collected: list[tuple[int, int, str]]) -> np.ndarray:
        coin = self.engine.done and not self.engine.dead
        if self.task == "action_bias":
            bonus = RIGHT_JUMP_BONUS * (action == eng.RIGHT_JUMP) + RIGHT_JUMP_BONUS * coin
            return np.array([bonus, COIN_REWARD * coin], dtype=np.float32)
        if self.task == "multi_coin":
            return np.array([len(collected), -1.0], dtype=np.float32)
        return np.array([sum(self.coin_values[ch] for _, _, ch in collected), -1.0], dtype=np.float32)
