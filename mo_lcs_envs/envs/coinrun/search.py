"""Search over decisions: what a CoinRun level allows, independent of any env instance.

``Dynamics`` is the frozen value that decides every decision's effect (level, goal coin, sub-actions,
engine-step limit, physics, jump noise). ``decide`` runs one decision (thesis §5.3.3: ``n1`` engine steps
of the action, then ``n2`` of *nothing*) on an engine, and the env's ``step`` runs its decisions through
it too. ``search`` is a breadth-first search over decision sequences on exact float32 states; it returns
a ``SearchResult`` and touches no env. ``pareto_front`` scores the outcomes it finds with a task
(``tasks.py``) and is memoised per ``(dynamics, task, gamma, start, horizon, budget)`` for the whole
process: a benchmark makes a fresh env per seed and an evaluation scores on deep copies, and Jump Block's
front takes about a minute. ``clear_front_cache()`` forgets every answer.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mo_lcs_envs.core.pareto import SearchBudgetExceeded, check_gamma, non_dominated
from mo_lcs_envs.core.validation import check_positive_int
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.tasks import Coin, Task

Position = tuple[int, int]
#: An episode's end: the coins collected (sorted), plus ``"dead"`` if it ended by death.
Outcome = tuple[Any, ...]
DEAD = "dead"

#: One decision = n1 engine steps of the action then n2 of "nothing" (thesis §5.3.3). (4, 5) is the only
#: split of 9 giving 6-7 decisions from the start to the coin in both Env1 and Env5 (thesis §5.4.2);
#: tests/test_coinrun_engine.py re-derives it by breadth-first search over decisions.
DEFAULT_SUB_ACTIONS = (4, 5)
DEFAULT_MAX_ENGINE_STEPS = 1000
#: States ``search`` (so ``shortest_decisions`` and ``pareto_front``) visits at most by default (a few
#: minutes on 2 shared cores; Jump Block's front needs 200,000-400,000) before it raises rather than
#: answer incompletely.
SEARCH_BUDGET = 1_000_000


@dataclass(frozen=True)
class Dynamics:
    """Everything a decision's effect depends on: the level (2018 codes, top row first), the goal coin
    (``None``: every coin ends the episode), ``sub_actions``, the engine-step limit, the physics and the
    jump noise. Checked when made (``ValueError`` naming the field); hashable, so that searches can be
    memoised on it."""

    rows: tuple[str, ...]
    goal: Position | None = None
    sub_actions: tuple[int, int] = DEFAULT_SUB_ACTIONS
    max_engine_steps: int = DEFAULT_MAX_ENGINE_STEPS
    physics: str = "coinrun2018"
    jump_noise: str | None = None

    def __post_init__(self) -> None:
        if self.physics not in eng.PHYSICS:
            raise ValueError(f"physics must be one of {eng.PHYSICS}, got {self.physics!r}")
        if self.jump_noise not in eng.JUMP_NOISE:
            raise ValueError(f"jump_noise must be one of {eng.JUMP_NOISE}, got {self.jump_noise!r}")
        try:
            n1, n2 = self.sub_actions
            ok = all(isinstance(n, int | np.integer) and not isinstance(n, bool) for n in (n1, n2))
        except (TypeError, ValueError):
            ok = False
        if not ok or n1 < 1 or n2 < 0:
            raise ValueError(
                f"sub_actions must be a pair (n1 >= 1, n2 >= 0) of ints, got {self.sub_actions!r}"
            )
        # normalised so that equal dynamics compare (and hash) equal
        object.__setattr__(self, "rows", tuple(self.rows))
        object.__setattr__(self, "sub_actions", (int(n1), int(n2)))
        object.__setattr__(
            self, "max_engine_steps", check_positive_int(self.max_engine_steps, "max_engine_steps")
        )

    def engine(self, uniform: Callable[[], float] | None = None) -> eng.CoinRunEngine:
        """A fresh engine for these dynamics (``uniform`` draws the jump noise, if any)."""
        return eng.CoinRunEngine(
            self.rows,
            physics=self.physics,
            jump_noise=self.jump_noise,
            terminal_coins=None if self.goal is None else [self.goal],
            uniform=uniform,
        )


def decide(
    engine: eng.CoinRunEngine, action: int, sub_actions: tuple[int, int], limit: int
) -> tuple[list[Coin], int]:
    """Run one decision on ``engine``: ``n1`` steps of ``action``, then ``n2`` of nothing, stopping when
    the episode ends or after ``limit`` engine steps. Returns the coins collected and the steps run."""
    n1, n2 = sub_actions
    collected: list[Coin] = []
    step, nothing = engine.step, eng.NOTHING
    steps = 0
    for i in range(min(n1 + n2, limit)):
        step(action if i < n1 else nothing)
        steps += 1
        if engine.collected:
            collected += engine.collected
        if engine.done:
            break
    return collected, steps


@dataclass(frozen=True)
class SearchResult:
    """What a ``search`` found: ``outcome -> shortest action list`` for every episode end reached,
    ``depth`` (decisions searched completely), ``exhausted`` (every reachable state was visited) and
    ``over_budget`` (it stopped at its state budget with depths left: ``found`` is incomplete)."""

    found: Mapping[Outcome, list[int]]
    depth: int
    exhausted: bool
    over_budget: bool


def search(
    dynamics: Dynamics,
    start: Position,
    horizon: int,
    stop: Callable[[Mapping[Outcome, list[int]]], bool] | None = None,
    budget: float = SEARCH_BUDGET,
    uniform: Callable[[], float] | None = None,
) -> SearchResult:
    """Breadth-first search over decision sequences of at most ``horizon`` decisions from ``start``.

    States are deduplicated on the exact float32 engine state (and the coins left); a node is expanded
    only while a whole decision fits in the engine-step limit. ``stop(found)``, called after each depth,
    ends the search early when true. The search stops at ``budget`` distinct states only with depths
    left to search (after the last one its answer is complete). With jump noise, ``uniform`` draws one
    outcome per jump, so the answer is one sample, not the level's possibilities."""
    engine = dynamics.engine(uniform)
    engine.reset(*start)
    seen = {engine.key()}
    # node: (engine state, coins collected so far (sorted tuple), path, engine steps)
    frontier: list[tuple[tuple, tuple, list[int], int]] = [(engine.get_state(), (), [], 0)]
    found: dict[Outcome, list[int]] = {}
    per_decision = sum(dynamics.sub_actions)
    depth, over_budget = 0, False
    while depth < horizon:
        nxt = []
        for state, coins, path, steps in frontier:
            if steps + per_decision > dynamics.max_engine_steps:
                continue
            for action in range(eng.N_ACTIONS):
                engine.set_state(state)
                collected, used = decide(engine, action, dynamics.sub_actions, per_decision)
                got = tuple(sorted(coins + tuple(collected))) if collected else coins
                if engine.done:
                    outcome = (*got, DEAD) if engine.dead else got
                    if outcome not in found:
                        found[outcome] = [*path, action]
                    continue
                key = engine.key()
                if key in seen:
                    continue
                seen.add(key)
                nxt.append((engine.get_state(), got, [*path, action], steps + used))
        frontier = nxt
        depth += 1
        if not frontier or (stop is not None and stop(found)):
            break
        if len(seen) > budget and depth < horizon:
            over_budget = True
            break
    return SearchResult(found, depth, exhausted=not frontier, over_budget=over_budget)


def coin_reached(found: Mapping[Outcome, Sequence[int]]) -> bool:
    """Whether some episode found ends on a coin (not by death)."""
    return any(DEAD not in outcome for outcome in found)


def budget_error(result: SearchResult, start: Position, budget: int) -> SearchBudgetExceeded:
    """The error of a search that stopped at its budget; it carries what the search completed."""
    return SearchBudgetExceeded(
        f"the search visited more than {budget:,} states without finishing (from {start}, "
        f"{len(result.found)} outcome(s) found so far): pass a smaller horizon= or a larger max_states=",
        depth=result.depth,
        found=dict(result.found),
    )


def _front(
    dynamics: Dynamics,
    task: Task,
    gamma: float,
    start: Position,
    horizon: int,
    budget: int,
    uniform: Callable[[], float] | None,
) -> np.ndarray:
    """The front itself, searched (``pareto_front`` without its memo)."""
    coin_cells = {
        (r, c): ch
        for r, line in enumerate(dynamics.rows)
        for c, ch in enumerate(line)
        if ch in eng.COIN_CHARS
    }
    best = task.best_value(coin_cells)

    def done(found: Mapping[Outcome, list[int]]) -> bool:
        # every later outcome takes more decisions for at most the best value: dominated
        return any(DEAD not in o and task.value(o) >= best for o in found)

    result = search(dynamics, start, horizon, done, budget, uniform)
    if result.over_budget:
        raise budget_error(result, start, budget)
    points = [task.front_point(o, len(path), gamma) for o, path in result.found.items() if DEAD not in o]
    return non_dominated(points)


_FRONTS: dict[tuple, np.ndarray | SearchBudgetExceeded] = {}


def pareto_front(
    dynamics: Dynamics,
    task: Task,
    gamma: float,
    start: Position,
    horizon: int,
    budget: int = SEARCH_BUDGET,
    uniform: Callable[[], float] | None = None,
) -> np.ndarray:
    """The non-dominated returns ``[value, time]`` of ``task`` from ``start`` within ``horizon``
    decisions, rows sorted by the first objective.

    Memoised for deterministic dynamics, the budget error included (raised again without a search);
    with jump noise every call searches (``uniform`` draws the noise). Raises ``ValueError`` where the
    task has no front at ``gamma`` and ``SearchBudgetExceeded`` when the search runs out of budget."""
    gamma = check_gamma(gamma)
    problem = task.front_problem(gamma)
    if problem is not None:
        raise ValueError(problem)
    if dynamics.jump_noise is not None:
        return _front(dynamics, task, gamma, start, horizon, budget, uniform)
    key = (dynamics, task, gamma, start, horizon, budget)
    if key not in _FRONTS:
        try:
            _FRONTS[key] = _front(dynamics, task, gamma, start, horizon, budget, None)
        except SearchBudgetExceeded as error:
            _FRONTS[key] = error
    answer = _FRONTS[key]
    if isinstance(answer, SearchBudgetExceeded):
        raise SearchBudgetExceeded(*answer.args, depth=answer.depth, found=answer.found)
    return answer.copy()


def clear_front_cache() -> None:
    """Forget every memoised front (the next ``pareto_front`` call searches again)."""
    _FRONTS.clear()
