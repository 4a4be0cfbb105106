"""The evaluation protocol (docs/benchmark.md): score any agent with ``act(obs, weights)`` against exact fronts.

Scores are computed on an evaluation copy of the env, never on the one the agent learns in. For grid
worlds every open cell is a start (thesis §3.3.2): THV (eqs 3.7-3.8), THV*, %OP per weight, and front
recall and precision (eqs 8.2-8.3). Envs without per-cell fronts (CoinRun, Mountain Car) get the
start-state metrics and task metrics instead.

A linear weight reaches only the convex coverage set of a front, so an agent that holds a whole Pareto
set (Pareto Q-learning, ParetoXCS) shows only part of it through ``act(obs, weights)``. An agent that
offers ``predict_front(obs)`` or ``track(obs, target)`` is also scored on its own set of policies
(:func:`agent_set`), against the full front and against the convex coverage set side by side.
"""

from __future__ import annotations

import contextlib
import copy
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from mo_lcs_envs.core.pareto import (
    SearchBudgetExceeded,
    as_points,
    convex_coverage_set,
    discounted_steps,
    non_dominated,
)
from mo_lcs_envs.core.time_limit import TimeLimited
from mo_lcs_envs.evaluation.hypervolume import hypervolume

# %OP (docs/benchmark.md, "What is measured"): a learned return attains the optimum when within this
# relative tolerance (plus an absolute floor for an optimum of exactly 0, which no relative tolerance
# reaches).
OP_RTOL = 1e-6
OP_ATOL = 1e-12
# Two returns are the same front point when they agree to this relative tolerance (recall, precision).
POINT_RTOL = 1e-6
# A rollout of an env built without a TimeLimit stops after this many steps.
DEFAULT_MAX_STEPS = 1000
# The attribute that marks an exception raised inside one of the agent's methods (its value names the
# method), so that a caller reports it as the agent's error, with its traceback, not as its own.
RAISED_IN_AGENT = "mo_lcs_raised_in_agent"


class Agent(Protocol):
    """What the protocol needs of an agent: a greedy action for a linear preference."""

    def act(self, obs: Any, weights: np.ndarray) -> Any: ...


@contextlib.contextmanager
def in_agent(method: str) -> Iterator[None]:
    """Mark an exception raised in the block as raised inside the agent's ``method`` (the innermost
    block marks it first), so that a caller reports it as the agent's error."""
    try:
        yield
    except Exception as error:
        if raised_in_agent(error) is None:
            with contextlib.suppress(AttributeError):  # an exception type without a __dict__: unmarked
                setattr(error, RAISED_IN_AGENT, method)
        raise


def raised_in_agent(error: BaseException) -> str | None:
    """The agent method that raised ``error`` (``"act(obs, weights)"``, ``"learn(env, ...)"``), or ``None``
    for an error of the protocol, the harness or the env."""
    method = getattr(error, RAISED_IN_AGENT, None)
    return method if isinstance(method, str) else None


def default_weights(reward_dim: int = 2) -> np.ndarray:
    """11 evenly spaced bi-objective weights from (0, 1) to (1, 0) (thesis §3.3.2); the single weight
    ``[[1.0]]`` for a scalar env (CoinRun-Env1/5)."""
    if reward_dim == 1:
        return np.ones((1, 1))
    if reward_dim != 2:
        raise ValueError(f"default weights are bi-objective; pass weights= for {reward_dim} objectives")
    w = np.linspace(0.0, 1.0, 11)
    return np.stack([w, 1.0 - w], axis=1)


def check_weights(weights: Any, reward_dim: int) -> np.ndarray:
    """Validate evaluation weights: shape ``(k, reward_dim)``, non-negative, each row summing to 1."""
    if weights is None:
        return default_weights(reward_dim)
    array = np.array(weights, dtype=np.float64)  # a copy: the caller's array is never the one scored
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] != reward_dim:
        raise ValueError(f"weights must have shape (k, {reward_dim}), got {array.shape}")
    if not np.all(np.isfinite(array)) or np.any(array < 0):
        raise ValueError(f"weights must be finite and non-negative, got {array.tolist()}")
    if not np.allclose(array.sum(axis=1), 1.0, atol=1e-9):
        raise ValueError(f"each weight vector must sum to 1, got sums {array.sum(axis=1).tolist()}")
    return array


def as_env(env: str | gym.Env, **kwargs: Any) -> gym.Env:
    """An evaluation env: made from an id, or a deep copy of a made one (whose state stays untouched).

    A copy of a ``render_mode="human"`` env does not render: scoring runs thousands of episodes."""
    if isinstance(env, str):
        return gym.make(env, **kwargs)
    if not isinstance(env, gym.Env):
        raise TypeError(f"env must be an id or a gymnasium.Env, got {type(env).__name__}")
    copied = copy.deepcopy(env)
    base = copied.unwrapped
    if getattr(base, "render_mode", None) == "human":
        base.render_mode = None
    return sync_time_limit(copied)


def sync_time_limit(env: gym.Env) -> gym.Env:
    """Set the unwrapped env's ``max_episode_steps`` (which its fronts and reference point count with) to
    the limit of its ``TimeLimit`` wrapper, which it cannot see: ``gym.make(id, max_episode_steps=n)``
    changes only the wrapper. In place; the protocol does it on its copies, the harness on the envs it
    makes. Returns ``env``."""
    base = env.unwrapped
    if isinstance(base, TimeLimited):
        limit = env.spec.max_episode_steps if env.spec is not None else None
        wrapper = env
        while not limit and isinstance(wrapper, gym.Wrapper):  # a TimeLimit put on by hand has no spec
            if isinstance(wrapper, gym.wrappers.TimeLimit):
                limit = wrapper._max_episode_steps
            wrapper = wrapper.env
        if limit:
            base.max_episode_steps = limit
    return env


def _max_steps(env: gym.Env) -> int:
    if env.spec is not None and env.spec.max_episode_steps:
        return int(env.spec.max_episode_steps)
    return int(getattr(env.unwrapped, "max_episode_steps", DEFAULT_MAX_STEPS))


def _episode(
    agent: Agent,
    env: gym.Env,
    weights: np.ndarray,
    options: dict | None,
    seed: int | None,
    gamma: float,
    actions: list | None = None,
):
    """One greedy episode: (discounted return, undiscounted return, steps, last info); the actions taken
    are appended to ``actions`` when given. ``act`` is handed a copy of ``weights`` at every step, so an
    agent that changes the array it is given changes neither the caller's weights nor its own score."""
    act = agent.act

    def choose(obs: Any) -> Any:
        with in_agent("act(obs, weights)"):
            return act(obs, weights.copy())

    return _run_episode(env, choose, options, seed, gamma, actions)


def _run_episode(
    env: gym.Env,
    choose: Callable[[Any], Any],
    options: dict | None,
    seed: int | None,
    gamma: float,
    actions: list | None = None,
    observe: Callable[[list[float]], None] | None = None,
):
    """One episode with ``choose(obs) -> action``, ``observe(reward)`` told of each reward (as floats):
    (discounted return, undiscounted return, steps, last info)."""
    obs, info = env.reset(seed=seed, options=options)
    reward_dim = env.unwrapped.reward_dim
    # Python floats: this loop runs 25 cells x 11 weights x the episode length per snapshot
    discounted = [0.0] * reward_dim
    total = [0.0] * reward_dim
    discount = 1.0
    limit = _max_steps(env)
    steps = 0
    step = env.step
    while steps < limit:
        action = choose(obs)
        if actions is not None:
            actions.append(action)
        obs, reward, terminated, truncated, info = step(action)
        values = np.asarray(reward, dtype=np.float64).reshape(-1).tolist()
        if len(values) != reward_dim:
            raise ValueError(
                f"the env returned the reward {reward!r} for reward_dim={reward_dim}: score on the env "
                "without a scalarising wrapper (such as mo_gymnasium's LinearReward)"
            )
        for i, value in enumerate(values):
            discounted[i] += discount * value
            total[i] += value
        if observe is not None:
            observe(values)
        discount *= gamma
        steps += 1
        if terminated or truncated:
            break
    return np.array(discounted), np.array(total), steps, info


def rollout(
    agent: Agent,
    env: str | gym.Env,
    weights: Sequence[float] | np.ndarray,
    start: tuple[int, int] | None = None,
    gamma: float = 1.0,
    *,
    seed: int | None = None,
) -> np.ndarray:
    """``J(agent, env, weights, start, gamma)``: the discounted return of one greedy episode.

    The episode starts in ``start`` (``reset(options={"start": start})``) or wherever ``reset(seed=seed)``
    puts it. As every score, it runs on a copy of ``env``: yours is left as it was, its generator
    included, so calls with ``seed=None`` replay the same episode (pass ``seed`` or ``start`` to vary it).
    """
    env = as_env(env)
    rows = check_weights(weights, env.unwrapped.reward_dim)
    if rows.shape[0] != 1:
        raise ValueError(f"rollout takes one weight vector, got {rows.shape[0]}: call it once per weight")
    w = rows[0]
    options = None if start is None else {"start": tuple(start)}
    return _episode(agent, env, w, options, seed, gamma)[0]


def attains(value: float, optimum: float) -> bool:
    """%OP's test (docs/benchmark.md, "What is measured"): ``value`` attains ``optimum`` within the
    relative tolerance ``OP_RTOL`` (an optimum of exactly 0 with the absolute ``OP_ATOL``)."""
    return value >= optimum - (OP_RTOL * abs(optimum) + OP_ATOL)


def _optimal_points(front: np.ndarray, weights: np.ndarray) -> list[np.ndarray]:
    """Per weight, every front point maximising ``w . J`` (ties included)."""
    out = []
    for w in weights:
        values = front @ w
        best = values.max()
        out.append(front[np.isclose(values, best, rtol=OP_RTOL, atol=OP_ATOL)])
    return out


def reference_point(env: gym.Env, gamma: float = 1.0) -> np.ndarray:
    """The env's ``hv_reference_point(gamma)``, or else the worst return the reward bounds allow within
    the time limit: ``min(0, low)`` per objective, summed (discounted) over every step. (Computed on a
    copy, so that a shorter ``TimeLimit`` counts.)"""
    return _reference_point(as_env(env), gamma)


def _reference_point(env: gym.Env, gamma: float) -> np.ndarray:
    """:func:`reference_point` on ``env`` itself (already the synced evaluation copy)."""
    base = env.unwrapped
    if hasattr(base, "hv_reference_point"):
        return np.asarray(base.hv_reference_point(gamma), dtype=np.float64)
    limit = _max_steps(env)
    horizon = discounted_steps(limit, gamma)
    return np.minimum(0.0, np.asarray(base.reward_space.low, dtype=np.float64)) * horizon


def start_cell(env: gym.Env, fronts: dict | None = None, gamma: float = 1.0) -> tuple[int, int] | None:
    """The cell the start-state metrics use: the env's fixed start, else the open cell whose front has the
    most points (the first in row-major order), so that the start-state front shows a trade-off.
    ``fronts`` are the per-cell fronts at the evaluation's ``gamma`` (computed when not given)."""
    base = env.unwrapped
    if getattr(base, "fixed_start", None) is not None:
        return base.fixed_start
    if not _has_cells(env):
        return None
    fronts = fronts if fronts is not None else base.pareto_fronts(gamma)
    return max(base.open_cells, key=lambda c: len(fronts[c]))


def _has_cells(env: gym.Env) -> bool:
    return hasattr(env.unwrapped, "open_cells") and hasattr(env.unwrapped, "pareto_front")


def _require_cells(env: gym.Env, what: str) -> None:
    if not _has_cells(env):
        spec = env.unwrapped.spec
        name = spec.id if spec is not None else type(env.unwrapped).__name__
        raise ValueError(
            f"{what} needs per-cell fronts (a grid world); {name} has none: use evaluate() for its "
            "start-state metrics"
        )


def thv_star(env: str | gym.Env, weights: Iterable | np.ndarray | None = None, gamma: float = 1.0) -> float:
    """THV*: over every open cell, the hypervolume of the true ``w``-optimal returns for the weights."""
    env = as_env(env)
    _require_cells(env, "thv_star")
    base = env.unwrapped
    w = check_weights(weights, base.reward_dim)
    ref = base.hv_reference_point(gamma)
    total = 0.0
    for front in base.pareto_fronts(gamma).values():
        total += hypervolume(np.concatenate(_optimal_points(front, w)), ref)
    return total


def _cell_returns(
    agent: Agent, env: gym.Env, weights: np.ndarray, gamma: float
) -> dict[tuple[int, int], np.ndarray]:
    """``cell -> (k, reward_dim)`` returns of the greedy policy for each weight, from every open cell."""
    return {
        cell: np.array([_episode(agent, env, w, {"start": cell}, None, gamma)[0] for w in weights])
        for cell in env.unwrapped.open_cells
    }


def thv(
    agent: Agent, env: str | gym.Env, weights: Iterable | np.ndarray | None = None, gamma: float = 1.0
) -> float:
    """THV (thesis eqs 3.7-3.8): the sum over open cells of the hypervolume of the agent's returns."""
    env = as_env(env)
    _require_cells(env, "thv")
    return _evaluate(agent, env, weights, gamma)["thv"]


def op_rate(
    agent: Agent, env: str | gym.Env, weights: Iterable | np.ndarray | None = None, gamma: float = 1.0
):
    """%OP (thesis §3.3.2) as ``(mean over weights, per-weight array)``, as fractions in [0, 1]."""
    env = as_env(env)
    _require_cells(env, "op_rate")
    result = _evaluate(agent, env, weights, gamma)
    return result["op"], np.asarray(result["op_per_weight"])


def _same_point(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.allclose(a, b, rtol=POINT_RTOL, atol=1e-9))


def front_recall(learned: Iterable | np.ndarray, true_front: Iterable | np.ndarray) -> float:
    """Thesis eq 8.2: the share of the true front's points that the learned returns reach."""
    learned_points, true_points = as_points(learned), as_points(true_front)
    if true_points.shape[0] == 0:
        return 1.0
    hits = sum(any(_same_point(t, p) for p in learned_points) for t in true_points)
    return hits / true_points.shape[0]


def front_precision(learned: Iterable | np.ndarray, true_front: Iterable | np.ndarray) -> float:
    """Thesis eq 8.3: the share of the distinct learned returns that lie on the true front."""
    distinct = _distinct(as_points(learned))
    true_points = as_points(true_front)
    if distinct.shape[0] == 0:
        return 0.0
    hits = sum(any(_same_point(p, t) for t in true_points) for p in distinct)
    return hits / distinct.shape[0]


def _distinct(points: np.ndarray) -> np.ndarray:
    if points.shape[0] == 0:
        return points
    kept: list[np.ndarray] = []
    for p in points:
        if not any(_same_point(p, k) for k in kept):
            kept.append(p)
    return np.array(kept).reshape(-1, points.shape[1] if points.ndim == 2 else 0)


# ------------------------------------------------------------------ an agent's own set of policies
# How ``agent_set`` reads the set of an agent, by the methods it offers.
TRACKED = "tracked"  # track(obs, p) followed for each point p of predict_front(obs): the returns reached
PREDICTED = "predicted"  # predict_front(obs) itself: the agent has no track
TRACKED_TRUE_FRONT = "tracked true front"  # track(obs, p) for each point p of the true front


def set_source(agent: Any) -> str | None:
    """How :func:`agent_set` reads ``agent``'s set of policies (``"tracked"``, ``"predicted"`` or
    ``"tracked true front"``), or ``None`` when it offers neither ``predict_front`` nor ``track``."""
    tracks = callable(getattr(agent, "track", None))
    if callable(getattr(agent, "predict_front", None)):
        return TRACKED if tracks else PREDICTED
    return TRACKED_TRUE_FRONT if tracks else None


def agent_discount(agent: Any, gamma: float) -> float:
    """The discount of the returns ``agent`` predicts and tracks: its ``config.gamma``, else its ``gamma``,
    else the evaluation's ``gamma``. ``track``'s target moves on as ``(target - reward) / discount``."""
    for source in (getattr(agent, "config", None), agent):
        value = getattr(source, "gamma", None)
        if isinstance(value, int | float) and not isinstance(value, bool) and 0.0 < value <= 1.0:
            return float(value)
    return float(gamma)


def agent_set(
    agent: Any,
    env: str | gym.Env,
    start: tuple[int, int] | None = None,
    gamma: float = 1.0,
    *,
    seed: int | None = None,
) -> np.ndarray:
    """The returns of the policies ``agent`` holds, from ``start`` (or ``reset(seed=seed)``), as a
    ``(k, reward_dim)`` array of discounted returns, on a copy of ``env``.

    With ``predict_front(obs)`` and ``track(obs, target)``: each predicted point is followed by tracking
    (``target`` moving on as ``(target - reward) / discount``, :func:`agent_discount`) and the return
    the episode reached is kept, so a wrong prediction counts only if the policy behind it is right.
    With ``predict_front`` alone: the predictions. With ``track`` alone: the true front's points are the
    targets (the env's ``pareto_front(gamma, start)``). ``ValueError`` for an agent with neither."""
    env = as_env(env)
    source = set_source(agent)
    if source is None:
        raise ValueError(f"{type(agent).__name__} offers neither predict_front(obs) nor track(obs, target)")
    options = None if start is None else {"start": tuple(start)}
    front = None
    if source == TRACKED_TRUE_FRONT:
        base = env.unwrapped
        front = base.pareto_front(gamma, start) if start is not None else base.pareto_front(gamma)
    return _agent_set(agent, env, source, options, seed, gamma, front)


def _agent_set(
    agent: Any,
    env: gym.Env,
    source: str,
    options: dict | None,
    seed: int | None,
    gamma: float,
    front: np.ndarray | None,
) -> np.ndarray:
    """:func:`agent_set` on ``env`` itself (the evaluation copy); ``front`` is the true front there."""
    reward_dim = env.unwrapped.reward_dim
    if source == TRACKED_TRUE_FRONT:
        assert front is not None
        targets = as_points(front)
    else:
        obs, _ = env.reset(seed=seed, options=options)
        with in_agent("predict_front(obs)"):
            predicted = agent.predict_front(obs)
        targets = _distinct(as_points(predicted, name=f"{type(agent).__name__}.predict_front()"))
        if targets.shape[0] == 0:
            return np.zeros((0, reward_dim))
        if targets.shape[1] != reward_dim:
            raise ValueError(
                f"{type(agent).__name__}.predict_front() returned points of {targets.shape[1]} objectives, "
                f"the env has {reward_dim}"
            )
    if source == PREDICTED:
        return targets
    discount = agent_discount(agent, gamma)
    reached = [_tracked_return(agent, env, target, options, seed, gamma, discount) for target in targets]
    return np.array(reached).reshape(-1, reward_dim)


def _tracked_return(
    agent: Any,
    env: gym.Env,
    point: np.ndarray,
    options: dict | None,
    seed: int | None,
    gamma: float,
    discount: float,
) -> np.ndarray:
    """The discounted return of one episode following ``agent.track(obs, target)`` from ``point``."""
    track = agent.track
    target = np.array(point, dtype=np.float64)

    def choose(obs: Any) -> Any:
        with in_agent("track(obs, target)"):
            return track(obs, target.copy())

    def observe(values: list[float]) -> None:
        nonlocal target
        target = (target - np.asarray(values)) / discount

    return _run_episode(env, choose, options, seed, gamma, observe=observe)[0]


def _set_scores(own: np.ndarray, front: np.ndarray, ccs: np.ndarray) -> tuple[float, float, float]:
    """(recall against the full front, recall against the convex coverage set, precision)."""
    return front_recall(own, front), front_recall(own, ccs), front_precision(own, front)


# ------------------------------------------------------------------ morl-baselines' definitions
def cardinality(front: Iterable | np.ndarray) -> int:
    """The number of points of a front approximation (morl-baselines: ``len(front)``)."""
    return int(as_points(front).shape[0])


def sparsity(front: Iterable | np.ndarray) -> float:
    """PGMORL's sparsity as morl-baselines computes it: summed squared gaps per objective over ``k - 1``."""
    points = as_points(front)
    if points.shape[0] < 2:
        return 0.0
    gaps = np.diff(np.sort(points, axis=0), axis=0)
    return float(np.sum(gaps**2) / (points.shape[0] - 1))


def expected_utility(front: Iterable | np.ndarray, weights: Iterable | np.ndarray) -> float:
    """Zintgraf et al.'s expected utility: the mean over weights of the best ``w . p`` on the front."""
    points = as_points(front, name="front")
    w = as_points(weights, name="weights")
    if points.shape[0] == 0 or w.shape[0] == 0:
        raise ValueError("expected_utility needs at least one front point and one weight")
    _same_objectives(points, w, "front", "weights")
    return float(np.mean((points @ w.T).max(axis=0)))


def _same_objectives(a: np.ndarray, b: np.ndarray, name_a: str, name_b: str) -> None:
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"{name_a} has {a.shape[1]} objectives and {name_b} {b.shape[1]}")


def igd(known_front: Iterable | np.ndarray, estimate: Iterable | np.ndarray) -> float:
    """Inverted generational distance (pymoo's, as morl-baselines uses it): the mean over the known front
    of the Euclidean distance to the nearest estimated point."""
    known, points = as_points(known_front, name="known_front"), as_points(estimate, name="estimate")
    if known.shape[0] == 0:
        raise ValueError("igd needs a known front of at least one point")
    if points.shape[0] == 0:
        return float("inf")
    _same_objectives(known, points, "known_front", "estimate")
    distances = np.linalg.norm(known[:, None, :] - points[None, :, :], axis=2)
    return float(distances.min(axis=1).mean())


# ------------------------------------------------------------------ the whole protocol
def evaluate(
    agent: Agent,
    env: str | gym.Env,
    weights: Iterable | np.ndarray | None = None,
    gamma: float = 1.0,
    *,
    set_every_cell: bool = True,
) -> dict[str, Any]:
    """Every metric of the protocol for one snapshot of ``agent``.

    Grid worlds: ``thv``, ``thv_star``, ``op``, ``op_per_weight``, ``front_recall``, ``ccs_recall``
    (recall against the convex coverage set) and ``front_precision`` (averaged over open cells), and from
    the start cell (:func:`start_cell`) ``front_recall_start``, ``ccs_recall_start``, ``hv_start``,
    ``hv_start_star``, ``cardinality``, ``sparsity``, ``expected_utility``, ``igd`` and
    ``returns_start``. Other envs: the start-state metrics from ``reset(seed=0)`` plus task metrics
    (``steps_per_weight``, ``returns_per_weight`` undiscounted, and ``coins_per_weight`` when the env
    reports ``coins_collected``, ``zero_throttle_per_weight`` for Mountain Car).

    An agent with ``predict_front`` or ``track`` is also scored on its own set (:func:`agent_set`):
    ``set_source``, ``set_recall``, ``set_ccs_recall`` and ``set_precision`` (per open cell, averaged;
    from the start for other envs), ``set_recall_start``, ``set_ccs_recall_start`` (grid worlds) and
    ``set_start``, the set's returns from the start. Following the set from every open cell costs as
    much again as the greedy rollouts for a few weights: ``set_every_cell=False`` follows it from the
    start cell only, leaving out the three per-cell averages (the harness does so at every snapshot
    but the last).
    """
    return _evaluate(agent, as_env(env), weights, gamma, set_every_cell)


def _evaluate(
    agent: Agent, env: gym.Env, weights: Any, gamma: float, set_every_cell: bool = True
) -> dict[str, Any]:
    """:func:`evaluate` on ``env`` itself (already the evaluation copy)."""
    base = env.unwrapped
    w = check_weights(weights, base.reward_dim)
    if not _has_cells(env):
        return _evaluate_from_start(agent, env, w, gamma)

    ref = base.hv_reference_point(gamma)
    fronts = base.pareto_fronts(gamma)
    start = start_cell(env, fronts)
    assert start is not None  # an env with open cells always has one
    returns = _cell_returns(agent, env, w, gamma)
    source = set_source(agent)
    thv_value = thv_star_value = 0.0
    hits = np.zeros(len(w))
    recalls, ccs_recalls, precisions, set_scores = [], [], [], []
    ccs_of, sets = {}, {}
    for cell, front in fronts.items():
        learned = returns[cell]
        optimal = _optimal_points(front, w)
        thv_value += hypervolume(learned, ref)
        thv_star_value += hypervolume(np.concatenate(optimal), ref)
        for i, weight in enumerate(w):
            best = float(optimal[i][0] @ weight)
            got = float(learned[i] @ weight)
            hits[i] += attains(got, best)
        ccs_of[cell] = convex_coverage_set(front)
        recalls.append(front_recall(learned, front))
        ccs_recalls.append(front_recall(learned, ccs_of[cell]))
        precisions.append(front_precision(learned, front))
        if source is not None and (set_every_cell or cell == start):
            sets[cell] = _agent_set(agent, env, source, {"start": cell}, None, gamma, front)
            set_scores.append(_set_scores(sets[cell], front, ccs_of[cell]))
    n_cells = len(fronts)
    start_returns = returns[start]
    start_front = fronts[start]
    estimate = non_dominated(start_returns)
    op_per_weight = hits / n_cells
    result = {
        "thv": thv_value,
        "thv_star": thv_star_value,
        "thv_ratio": thv_value / thv_star_value if thv_star_value > 0 else float("nan"),
        "op": float(op_per_weight.mean()),
        "op_per_weight": op_per_weight.tolist(),
        "front_recall": float(np.mean(recalls)),
        "ccs_recall": float(np.mean(ccs_recalls)),
        "front_precision": float(np.mean(precisions)),
        "start": list(start),
        "front_recall_start": front_recall(start_returns, start_front),
        "ccs_recall_start": front_recall(start_returns, ccs_of[start]),
        "hv_start": hypervolume(start_returns, ref),
        "hv_start_star": hypervolume(start_front, ref),
        "cardinality": cardinality(estimate),
        "sparsity": sparsity(estimate),
        "expected_utility": expected_utility(start_returns, w),
        "igd": igd(start_front, estimate),
        "returns_start": start_returns.tolist(),
        "weights": w.tolist(),
    }
    if source is not None:
        start_scores = _set_scores(sets[start], start_front, ccs_of[start])
        result.update(
            set_source=source,
            set_recall_start=start_scores[0],
            set_ccs_recall_start=start_scores[1],
            set_start=sets[start].tolist(),
        )
        if set_every_cell:
            averages = np.mean(set_scores, axis=0).tolist()
            result.update(zip(("set_recall", "set_ccs_recall", "set_precision"), averages, strict=True))
    return result


def _start_front(base: Any, gamma: float, result: dict[str, Any]) -> np.ndarray | None:
    """The exact start-state front of an env without open cells (CoinRun's, found by search), or None
    when it defines none for ``gamma`` (single-objective and Action Bias ids; Multi-Coin below gamma 1)
    or its search exceeds the budget; then ``result["front_unavailable"]`` says why, and the
    front-based metrics are left out rather than scored against a wrong front."""
    if not hasattr(base, "pareto_front"):
        return None
    if hasattr(base, "has_pareto_front") and not base.has_pareto_front(gamma):
        result["front_unavailable"] = (
            f"{base.spec.id if base.spec else type(base).__name__} defines no front at gamma={gamma}"
        )
        return None
    try:
        return np.asarray(base.pareto_front(gamma), dtype=np.float64)
    except SearchBudgetExceeded as error:
        result["front_unavailable"] = str(error)
        return None


def _evaluate_from_start(agent: Agent, env: gym.Env, weights: np.ndarray, gamma: float) -> dict[str, Any]:
    base = env.unwrapped
    taken: list[list] = [[] for _ in weights]
    episodes = [_episode(agent, env, w, None, 0, gamma, taken[i]) for i, w in enumerate(weights)]
    returns = np.array([e[0] for e in episodes])
    estimate = non_dominated(returns)
    result: dict[str, Any] = {
        "returns_start": returns.tolist(),
        "returns_per_weight": [e[1].tolist() for e in episodes],
        "steps_per_weight": [e[2] for e in episodes],
        "cardinality": cardinality(estimate),
        "sparsity": sparsity(estimate),
        "expected_utility": expected_utility(returns, weights),
        "weights": weights.tolist(),
    }
    ref = _reference_point(env, gamma)  # env is the evaluation copy: no second deep copy
    result["hv_start"] = hypervolume(returns, ref)
    front = _start_front(base, gamma, result)
    if front is not None:
        result["front_start"] = front.tolist()  # what the front plot draws, without searching again
        result["hv_start_star"] = hypervolume(front, ref)
        result["igd"] = igd(front, estimate)
        result["front_recall"] = front_recall(returns, front)
        result["ccs_recall"] = front_recall(returns, convex_coverage_set(front))
        result["front_precision"] = front_precision(returns, front)
    source = set_source(agent)
    if source is not None and (front is not None or source != TRACKED_TRUE_FRONT):
        own = _agent_set(agent, env, source, None, 0, gamma, front)
        result["set_source"] = source
        result["set_start"] = own.tolist()
        if front is not None:
            scores = _set_scores(own, front, convex_coverage_set(front))
            result.update(zip(("set_recall", "set_ccs_recall", "set_precision"), scores, strict=True))
    if hasattr(base, "zero_throttle_action"):  # Mountain Car's second objective, as a count
        result["zero_throttle_per_weight"] = [
            sum(int(a) == base.zero_throttle_action for a in actions) for actions in taken
        ]
    if all("coins_collected" in e[3] for e in episodes):
        result["coins_per_weight"] = [int(e[3]["coins_collected"]) for e in episodes]
    return result
