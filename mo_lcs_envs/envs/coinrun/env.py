"""The CoinRun environments of thesis chapter 5: the Gymnasium API over four layers, one module each.

- ``engine.py``: one engine step of the 2018 ``coinrun.cpp`` physics (or procgen's variant) on a level;
- ``search.py``: decisions (``n1`` engine steps of the action, then ``n2`` of *nothing*, thesis §5.3.3)
  on frozen ``Dynamics``, and the breadth-first search over decisions behind ``pareto_front``;
- ``tasks.py``: each task's reward space, per-decision reward and how an outcome scores on the front;
- ``observations.py``: what the agent sees under each ``obs_mode``;
- ``env.py`` (this module): levels (``levels.py``), ``info``, time limits and rendering, and the
  aliasing census of ``census.py``.

A change to the physics belongs in the engine, to what one ``step`` means in ``search.py``, to a reward
in ``tasks.py``, and to what the agent sees in ``observations.py``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from mo_lcs_envs.core.pareto import check_gamma
from mo_lcs_envs.core.time_limit import TimeLimited
from mo_lcs_envs.core.validation import (
    check_action,
    check_cell,
    check_positive_int,
    check_render_mode,
    check_reset_options,
)
from mo_lcs_envs.envs.coinrun import census
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun import search as srch
from mo_lcs_envs.envs.coinrun.levels import (
    CHANGED_DYNAMICS_BUDGET,
    REACHABILITY_BUDGET,
    check_level,
    check_reachable,
    named_level,
)
from mo_lcs_envs.envs.coinrun.observations import SYMBOL_CODES, View, check_obs_mode
from mo_lcs_envs.envs.coinrun.search import (
    DEFAULT_MAX_ENGINE_STEPS,
    DEFAULT_SUB_ACTIONS,
    SEARCH_BUDGET,
    Dynamics,
)
from mo_lcs_envs.envs.coinrun.tasks import CoinTask, Task, check_coin_values, make_task

Position = tuple[int, int]

MO_TASKS = ("action_bias", "step_vs_reward", "multi_coin")


class CoinRunBase(TimeLimited, gym.Env):
    """Shared machinery of the CoinRun envs; ``CoinRun`` and ``MOCoinRun`` choose the task."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 8}
    #: The registry's decision limit (thesis §5.4.2: 100 main steps mean "coin not reached").
    default_max_episode_steps: ClassVar[int] = 100

    def __init__(
        self,
        level: str | Sequence[str] = "env1",
        *,
        task: Task,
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
            spec = named_level(level)
            self.level_name: str | None = level
            rows, level_start, level_markers = spec.rows, spec.start, spec.markers
            goal = spec.goal if goal is None else goal
        else:
            self.level_name = None
            rows, level_start, level_markers = check_level(level), None, ()
        self._rows = rows
        self.n_rows, self.n_cols = len(rows), len(rows[0])
        self._obs_mode = check_obs_mode(obs_mode)
        self.render_mode = check_render_mode(render_mode, self.metadata)
        if not isinstance(markers, (bool, np.bool_)):
            raise ValueError(f"markers must be True or False, got {markers!r}")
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
        self.dynamics = Dynamics(rows, goal, sub_actions, max_engine_steps, physics, jump_noise)
        self.engine = self.dynamics.engine(self._uniform)
        if start is None:
            if level_start is None:
                raise ValueError("a custom level needs start=(row, col), a free '.' cell")
            start = level_start
        self.start = self._checked_free_cell(start, "start")

        # "neighbors" / "chars": markers change what is read, never the physics (thesis §5.3.2).
        view = [list(line) for line in rows]
        for (r, c), ch in self.markers:
            view[r][c] = ch
        self._view = View(
            ["".join(line) for line in view], {cell for cell, _ in self.markers}, self.coin_cells, goal
        )
        self.observation_space = self._view.space(obs_mode, (self.n_rows, self.n_cols))
        self.action_space = spaces.Discrete(eng.N_ACTIONS)
        self.action_names = eng.ACTION_NAMES
        self.task = task
        self.reward_dim = task.reward_dim
        self.reward_space = task.reward_space(self.coin_cells, goal)
        if self.level_name is None:
            self._check_reachable(REACHABILITY_BUDGET)
        elif (self.start, self.sub_actions, physics) != (level_start, DEFAULT_SUB_ACTIONS, "coinrun2018"):
            # The thesis levels are known solvable with their own start and dynamics only: procgen's
            # taller box, for one, cannot leave Jump Left's one-cell tunnel. A short search proves such a
            # dead start. Not checked: a shorter max_engine_steps (a time limit, as for the grid worlds)
            # and jump noise (the search draws one outcome per jump, so it proves nothing).
            self._check_reachable(CHANGED_DYNAMICS_BUDGET)

        # observations per (cell, coins left): two episodes can collect the same number of coins but
        # different ones (Multi-Coin), so the key holds the engine's snapshot of which are left
        self._obs_cache: dict[tuple, np.ndarray] = {}
        self._engine_steps = self._coins_collected = 0
        self._coins_left = self.engine.coin_state()
        self._needs_reset = True
        self._renderer: Any = None

    # ------------------------------------------------------------------ public helpers
    sub_actions = property(lambda self: self.dynamics.sub_actions, doc="``(n1, n2)`` of a decision.")
    max_engine_steps = property(lambda self: self.dynamics.max_engine_steps, doc="The engine-step limit.")
    physics = property(lambda self: self.dynamics.physics, doc='``"coinrun2018"`` or ``"procgen"``.')
    jump_noise = property(lambda self: self.dynamics.jump_noise, doc='``None`` or ``"thesis"``.')
    goal = property(lambda self: self.dynamics.goal, doc="The episode-ending coin (``None``: every coin).")

    @property
    def layout(self) -> tuple[str, ...]:
        """The level as given, top row first (2018 codes, markers not applied)."""
        return self._rows

    @property
    def observed_layout(self) -> tuple[str, ...]:
        """The level as the "neighbors" view reads it: markers overlaid."""
        return self._view.rows

    @property
    def symbol_codes(self) -> Mapping[str, int]:
        return SYMBOL_CODES

    @property
    def bits_per_cell(self) -> int:
        return self._view.bits

    @property
    def obs_mode(self) -> str:
        return self._obs_mode

    def get_keys_to_action(self) -> dict[str, int]:
        """Keys for ``gymnasium.utils.play.play``: d right, a left, w jump (fires on release), s down."""
        return {"d": eng.RIGHT, "a": eng.LEFT, "w": eng.JUMP, "dw": eng.RIGHT_JUMP, "aw": eng.LEFT_JUMP,
                "s": eng.DOWN}  # fmt: skip

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        start = self.start
        chosen = check_reset_options(options, ("start",)).get("start")
        if chosen is not None:
            start = self._checked_free_cell(chosen, 'options["start"]')
        self.engine.reset(*start)
        self._engine_steps = self._coins_collected = 0
        self._coins_left = self.engine.coin_state()
        self._needs_reset = False
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info()

    def step(self, action):
        if action.__class__ is not int or not 0 <= action < eng.N_ACTIONS:
            action = check_action(action, self.action_space, eng.ACTION_NAMES)
        if self._needs_reset:
            raise ResetNeeded("call reset() before step(), and after an episode ends")
        engine = self.engine
        limit = self.dynamics.max_engine_steps
        collected, used = srch.decide(engine, action, self.dynamics.sub_actions, limit - self._engine_steps)
        self._engine_steps += used
        if collected:
            self._coins_collected += len(collected)
            self._coins_left = engine.coin_state()
        terminated = engine.done
        # the engine-step limit is the env's own; the decision limit is Gymnasium's TimeLimit
        truncated = not terminated and self._engine_steps >= limit
        self._needs_reset = terminated or truncated
        reward = self.task.reward(action, collected, terminated and not engine.dead)
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated, self._info()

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
    def neighbors(self, cell: Position | None = None) -> str:
        """The 8 chars the "neighbors" view reads around ``cell`` (default: the agent's cell)."""
        cell = self.engine.cell() if cell is None else self._checked_cell(cell, "cell")
        return self._view.neighbors(self.engine, cell)

    def _observation(self) -> np.ndarray:
        mode = self._obs_mode
        if mode == "rgb":
            return self._get_renderer().agent_view(self.engine)
        if mode == "rgb_chw":
            return np.ascontiguousarray(self._get_renderer().agent_view(self.engine).transpose(2, 0, 1))
        if mode not in self._view.cached_modes:
            return self._view.observe(self.engine, mode)
        key = (*self.engine.cell(), self._coins_left)
        obs = self._obs_cache.get(key)
        if obs is None:
            obs = self._obs_cache[key] = self._view.observe(self.engine, mode)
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
    def search(
        self,
        start: Position | None = None,
        horizon: int | None = None,
        stop: Callable[[Mapping[tuple, list[int]]], bool] | None = None,
        max_states: int = SEARCH_BUDGET,
    ) -> dict[tuple, list[int]]:
        """``search.search`` from ``start`` (default: the level's start) over ``horizon`` decisions
        (default: the time limit): ``outcome -> shortest action list`` for every episode end found, an
        outcome being the sorted coins ``(row, col, char)`` collected, plus ``"dead"`` for a death.
        ``stop(found)``, called after each depth, ends the search when true. The episode is untouched.

        Raises ``SearchBudgetExceeded`` (a ``RuntimeError``) when more than ``max_states`` distinct
        states are visited with depths left to search, as the answer would be incomplete (a level whose
        goal is far or unreachable can have tens of millions of exact float32 states); the error carries
        the depth searched completely and what it found there.
        """
        budget = check_positive_int(max_states, "max_states")
        start = self._start_or_default(start)
        horizon = self.max_episode_steps if horizon is None else int(horizon)
        result = srch.search(self.dynamics, start, horizon, stop, budget, self._uniform)
        if result.over_budget:
            raise srch.budget_error(result, start, budget)
        return dict(result.found)

    def shortest_decisions(
        self, start: Position | None = None, horizon: int | None = None, max_states: int = SEARCH_BUDGET
    ) -> int | None:
        """The fewest decisions from ``start`` to any episode-ending coin (``None`` if none within horizon)."""
        found = self.search(start, horizon, srch.coin_reached, max_states)
        return min((len(p) for outcome, p in found.items() if srch.DEAD not in outcome), default=None)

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
        (default: the time limit) and stops as soon as the best value is reached, since every later
        return is dominated. Env1/Env5 take well under a second, Jump Block (coin 1 after 14 decisions)
        about a minute. Answers are memoised for the process per dynamics (``search.pareto_front``), so
        asking again, from a copy or a fresh env of the same id, costs nothing; so is
        ``SearchBudgetExceeded``, raised again without a search."""
        budget = check_positive_int(max_states, "max_states")
        start = self._start_or_default(start)
        horizon = self.max_episode_steps if horizon is None else int(horizon)
        return srch.pareto_front(self.dynamics, self.task, gamma, start, horizon, budget, self._uniform)

    def aliasing(
        self,
        gamma: float = 0.9,
        horizon: int | None = None,
        *,
        obs_mode: str | None = None,
        lookahead: int = census.DEFAULT_LOOKAHEAD,
        route_lookahead: int = census.DEFAULT_ROUTE_LOOKAHEAD,
        max_states: int = census.CENSUS_BUDGET,
    ) -> census.Aliasing:
        """The aliasing census from the level's start (``census.py``, ``docs/coinrun.md``): the decision
        states within ``horizon`` decisions, their distinct observations under ``obs_mode`` (default:
        the env's; not the pixel modes), and the observations that states with different optimal
        actions or values share, per weight of the evaluation protocol at discount ``gamma`` (< 1), with
        those on and next to the optimal routes. ``horizon`` defaults to the longest optimal route
        (``census.default_horizon``); states are searched ``lookahead`` decisions past it, and up to
        ``route_lookahead`` below the unsettled states on or next to the routes, until ``max_states``
        states are known. Raises ``SearchBudgetExceeded`` if the states within ``horizon + lookahead``
        decisions alone pass ``max_states``. The episode is untouched."""
        budget = check_positive_int(max_states, "max_states")
        mode = self._obs_mode if obs_mode is None else check_obs_mode(obs_mode)
        return census.aliasing(self, self._view, gamma, horizon, mode, lookahead, route_lookahead, budget)

    def has_pareto_front(self, gamma: float = 1.0) -> bool:
        """Whether ``pareto_front(gamma)`` is defined for this id: the Step vs Reward, Jump Block and Jump
        Left tasks at any ``gamma``, Multi-Coin at ``gamma = 1`` (its search may still exceed a budget)."""
        return self.task.front_problem(check_gamma(gamma)) is None

    # ------------------------------------------------------------------ validation
    def _uniform(self) -> float:
        return float(self.np_random.random())

    def _check_reachable(self, budget: int) -> None:
        """Raise ``ValueError`` if no coin is reachable from the start (``levels.check_reachable``)."""
        check_reachable(self.dynamics, self.start, self.default_max_episode_steps, budget)

    def _start_or_default(self, start: Position | None) -> Position:
        return self.start if start is None else self._checked_free_cell(start, "start")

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
    physics and for the layers: engine, decisions, task, env). One `step` is one *decision* of
    `sub_actions=(4, 5)`: 4 engine steps of the action, then 5 of *nothing* (thesis §5.3.3, the 9-step
    "main step"). Surprising but faithful: holding jump never jumps, the jump fires when jump is released
    (the 5 *nothing* steps release it); crates are one-way platforms.

    | id | level |
    |---|---|
    | `CoinRun-Env1-v0` | Env1 (11x11), thesis Fig 5.2 |
    | `CoinRun-Env5-v0` | Env5 (11x11), thesis Fig 5.3 |

    ## Observation Space
    `obs_mode="neighbors"` (default): the 8 chars around the agent's cell (NW, N, NE, W, E, SW, S, SE;
    outside the level reads `A`), the de-aliasing markers (thesis §5.3.2) replacing the chars they sit
    on, each as a fixed CoinRun code (`.`=0 `A`=1 `S`=2 `%`=3 `$`=4 `1`=5 `T`=6 `N`=7 `2`=8 `#`=9 ...)
    in 3 bits, most significant first: `MultiBinary(24)`. The agent's cell is the thesis' (§5.3.1): the
    cell its box's bottom-left corner `(x, y)` lies in, `col = floor(x)`, `row = H - 1 - floor(y)`; the
    markers were placed for that mapping. `"neighbors_markov"` (an extension beyond the thesis): the same
    24 bits, then 3 bits of the eighth of its cell along x that the box corner lies in and 1 bit set
    while it rises (`vy > 0`), `MultiBinary(28)`: the fewest extra bits after which the aliasing census
    (`env.unwrapped.aliasing()`, `docs/coinrun.md`) finds no two states on or next to the optimal routes
    that share an observation but need different actions. `"chars"`: the 8 codes, `MultiDiscrete([16]*8)`; `"state"`:
    `Box` `[x, y, vx, vy]` float32; `"rgb"`: a 64x64 `uint8` view centred on the agent, height x width x
    channel `(64, 64, 3)` as the procgen benchmark gives it; `"rgb_chw"`: the same pixels channel-first,
    `Box(0, 255, (3, 64, 64), uint8)`, for CNN agents that take channels first (PyTorch convolutions,
    morl-baselines' `NatureCNN`). `info` holds `agent_state` `(x, y, vx, vy)`, `engine_steps`, `cell`
    `(row, col)` and `coins_collected`.

    ## Action Space
    `Discrete(7)` (thesis Table 5.1): 0 nothing, 1 right, 2 left, 3 jump, 4 right-jump, 5 left-jump,
    6 down.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | coin: 1000 on the decision that collects it, 0 otherwise (a Python float) | 0 | 1000 |

    A scalar env, as Gymnasium's: `step` returns a `float`, and `env.unwrapped.reward_space` is the
    shape-`()` `Box(0, 1000, (), float32)` that contains it (`reward_dim` is 1), so MO-Gymnasium's
    `LinearReward` and its env checks take the id as they take a multi-objective one.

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
    `"procgen"`; `jump_noise`: `None` or `"thesis"` (eqs 5.4-5.5); `obs_mode`: `"neighbors"`,
    `"neighbors_markov"`, `"chars"`, `"state"`, `"rgb"` or `"rgb_chw"`; `markers`; `render_mode`:
    `rgb_array`, `human`.
    `env.unwrapped.get_keys_to_action()` is the key map of `gymnasium.utils.play.play`.

    ## Pareto Front
    Single objective: no front. `env.unwrapped.shortest_decisions()` is the fewest decisions to the coin
    (7 in Env1, 6 in Env5 with the default `sub_actions`), by breadth-first search over decisions;
    `env.unwrapped.aliasing(gamma)` is the aliasing census of the observation along the optimal routes.

    ## Version History
    - v0: initial release
    """

    def __init__(self, level: str | Sequence[str] = "env1", **kwargs: Any) -> None:
        super().__init__(level, task=CoinTask(), **kwargs)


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
    | `MOCoinRunMultiCoin-Env1-v0`, `-Env5-v0` | `multi_coin` (§5.8.1) | Multi-Coin, Figs 5.51-5.52 (Env1 with one ceiling cell a crate, below) | `[coins collected, -1 per decision]` |

    Train/test pairs for generalisation are `mo_lcs_envs.GENERALIZATION_PAIRS`.

    Multi-Coin Env1 is Fig 5.51 with the ceiling cell `(5, 4)` a crate. As drawn, its goal coin cannot
    be won with decisions: the ceiling (row 5) sits one cell above the goal platform (row 7), a
    decision's jump from rest rises straight up, and so the agent never gets from the ground onto the
    platform. A crate is a one-way platform: a jump from the last ground cell before the platform rises
    through it and lands on the ceiling, along which the agent walks right and drops through the gap
    (columns 8-9) onto the goal platform. Fig 5.51 is a sketch of future work the thesis never ran; this
    is the smallest change found (one cell) after which every coin is reachable and the front trades
    coins against decisions as Fig 5.53 draws (`docs/coinrun.md` lists the changes tried):
    ```
    A.........A   rows 0-3 are sky like this one
    A1..1..1..A   row 4
    ASSS%SSS..A   row 5: the ceiling, (5, 4) a crate
    A.....%..1A   row 6: the goal coin (6, 9)
    A1...SSSSSA   row 7
    A....AAAAAA
    A....AAAAAA   row 9: the start (9, 1)
    ASSSSAAAAAA
    ```

    ## Observation Space
    As `CoinRun`: `obs_mode="neighbors"` (default) reads the 8 chars around the agent's cell (the
    thesis' floored cell, §5.3.1) in the fixed CoinRun code table, in the fewest bits covering the
    largest code of the level (3 bits, 24 in all, for Env1/Env5; 4 bits once `2` or `#` appear, so each
    train/test pair shares one encoding). Markers (`markers=True`) overlay the Env1/Env5-based levels.
    `"neighbors_markov"` as `CoinRun` (those bits plus 4), and in Multi-Coin 3 more bits counting the
    coins collected besides the goal. `"chars"`, `"state"`, `"rgb"` and `"rgb_chw"` (`Box(0, 255, (3,
    64, 64), uint8)`, channel-first for CNN agents) as `CoinRun`.

    ## Action Space
    `Discrete(7)` (thesis Table 5.1): 0 nothing, 1 right, 2 left, 3 jump, 4 right-jump, 5 left-jump,
    6 down.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | Action Bias: right-jump bonus; Step vs Reward / Jump Block / Jump Left: coin value; Multi-Coin: coins | 0 | 300 / best coin value one step can collect / number of coins |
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
    As `CoinRun`, plus `task` (set by the id; `env.unwrapped.task` is the task's rule, whose `name` is
    this string), `coin_values` (a `{"1": v1, "2": v2}` dict for the coin-value tasks) and `goal` (the
    episode-ending coin of Multi-Coin).

    ## Pareto Front
    `env.unwrapped.pareto_front(gamma)` searches decision sequences breadth-first from the start (exact
    float32 states deduplicated) within the time limit. Step vs Reward: coin 2 in 1 decision (30) and
    coin 1 in 7 (Env1) or 6 (Env5) decisions (60), the thesis' two points (Fig 5.50). Jump Block: 30 in
    1 and 60 in 14; Jump Left: 30 in 8 and 60 in 11. Multi-Coin (gamma 1): Env1 3, 4 and 5 coins in 7,
    9 and 12 decisions; Env5 3, 4 and 5 coins in 8, 10 and 12. The Action Bias front is not computed
    (it grows with the time limit: every extra right-jump decision adds 150). A search that would visit
    more than `max_states` (default 1,000,000) states raises `SearchBudgetExceeded` (a `RuntimeError`)
    instead of answering incompletely.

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
        if task not in MO_TASKS:
            raise ValueError(f"task must be one of {MO_TASKS}, got {task!r}")
        #: The values of coins 1 and 2 (the coin-value tasks read them; default Step vs Reward's).
        self.coin_values = check_coin_values(coin_values)
        super().__init__(level, task=make_task(task, self.coin_values), **kwargs)
        if task == "multi_coin" and self.goal is None:
            raise ValueError("task='multi_coin' needs goal=(row, col), the coin that ends the episode")
