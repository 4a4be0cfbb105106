"""Targets: what a run of an experiment must show, read from its stored seeds, and the verdict on it.

A :class:`Target` names a metric of a snapshot (a curve row of a stored seed, ``DIR/seeds/seed_<k>.json``),
the checkpoint it is read at, how the seeds' values are aggregated (the median by default) and the
figure the aggregate is compared with. The thesis' own figures are targets (the results page,
``docs/results.md``, gives each experiment's verdict against them); so are the project's acceptance
checks, which the slow tests assert.

A metric is a key the evaluation protocol writes into a row (``"op"``, ``"thv_ratio"``, ``"cardinality"``
...) or one of the task metrics of :data:`TASK_METRICS`, computed from such a row: a name with an
optional ``:parameter`` (``"op_weight:1"``, ``"coin_within:7"``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from mo_lcs_envs.benchmark.experiment import Experiment

REPRODUCED, BEATEN, MISSED = "reproduced", "beaten", "missed"
NOT_REACHED = "not reached"  # the run stopped before the target's checkpoint (a reduced budget)
OPS = (">=", "<=", "<", ">", "==", "~")
AGGREGATES: dict[str, Callable[[np.ndarray], float]] = {
    "median": lambda v: float(np.median(v)),
    "mean": lambda v: float(np.mean(v)),
    "min": lambda v: float(np.min(v)),
    "max": lambda v: float(np.max(v)),
}


@dataclass(frozen=True)
class Target:
    """``aggregate over seeds of metric at checkpoint  op  value``.

    ``at``: the checkpoint (problems, or steps) the metric is read at; ``None`` the last one; ``"best"``
    the checkpoint whose aggregate is best (``better`` says which way). ``op`` is a threshold (``>=``,
    ``<=``, ``<``, ``>``, ``==``: reproduced or missed, or beaten when ``better`` says the miss lies on
    the better side) or ``"~"``, a figure to match within the relative
    ``tolerance``: better than that by more (``better="higher"`` or ``"lower"``) is beaten.
    ``source`` says whose figure it is (``"thesis"`` or ``"project"``); ``note`` what the page adds.
    """

    metric: str
    op: str
    value: float
    at: int | str | None = None
    over: str = "median"
    tolerance: float = 0.0
    better: str | None = None
    source: str = "thesis"
    note: str = ""

    def __post_init__(self) -> None:
        if self.op not in OPS:
            raise ValueError(f"op must be one of {OPS}, got {self.op!r}")
        if self.over not in AGGREGATES:
            raise ValueError(f"over must be one of {sorted(AGGREGATES)}, got {self.over!r}")
        if self.better not in (None, "higher", "lower"):
            raise ValueError(f"better must be 'higher', 'lower' or None, got {self.better!r}")
        if self.at == "best" and self.better is None:
            raise ValueError("at='best' needs better='higher' or 'lower'")
        metric_function(self.metric)  # an unknown metric fails here, not after a run

    def text(self) -> str:
        """The target in words: ``median op_weight:1 >= 1 at 400``."""
        value = f"{self.value:g}"
        op = f"≈ {value} (± {100 * self.tolerance:g} %)" if self.op == "~" else f"{self.op} {value}"
        where = {None: "at the end", "best": "at the best checkpoint"}.get(self.at, f"at {self.at}")  # type: ignore[arg-type]
        return f"{self.over} {self.metric} {op} {where}"

    def verdict(self, ours: float) -> str:
        """``reproduced``, ``beaten`` or ``missed`` for the aggregate ``ours``."""
        if ours != ours:  # NaN: the metric was not measured
            return MISSED
        if self.op == "~":
            slack = self.tolerance * abs(self.value)
            if abs(ours - self.value) <= slack:
                return REPRODUCED
            if self.better == "higher" and ours > self.value:
                return BEATEN
            if self.better == "lower" and ours < self.value:
                return BEATEN
            return MISSED
        met = {
            ">=": ours >= self.value,
            "<=": ours <= self.value,
            "<": ours < self.value,
            ">": ours > self.value,
            "==": math.isclose(ours, self.value, rel_tol=1e-9, abs_tol=1e-12),
        }[self.op]
        if met:
            return REPRODUCED
        # a threshold the thesis' figure stays on the worse side of ("fluctuates below 100 %", "130
        # never found"): crossing it the ``better`` way beats the figure
        if (self.better == "higher" and ours >= self.value) or (
            self.better == "lower" and ours <= self.value
        ):
            return BEATEN
        return MISSED


@dataclass(frozen=True)
class Measured:
    """A target read from the seeds of a run: the checkpoint, every seed's value there, the aggregate,
    the median and inter-quartile range, and the verdict."""

    checkpoint: int | None
    values: tuple[float, ...]
    aggregate: float
    median: float
    q1: float
    q3: float
    verdict: str


# ---------------------------------------------------------------------------------- task metrics
def _op_weight(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """%OP (a fraction) of the evaluation weight with index ``parameter``."""
    return float(row["op_per_weight"][int(parameter)])


def _steps(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """The steps of the greedy episode from the start, averaged over the evaluation weights."""
    return float(np.mean(row["steps_per_weight"]))


def _coin_within(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """The share of the evaluation weights whose greedy episode collects a coin in at most
    ``parameter`` decisions (CoinRun)."""
    limit = int(parameter)
    hits = [
        coins > 0 and steps <= limit
        for coins, steps in zip(row["coins_per_weight"], row["steps_per_weight"], strict=True)
    ]
    return float(np.mean(hits))


def _coin_of_front(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """The share of the evaluation weights whose greedy episode collects the coin of the start front's
    point that is best for the weight (Step vs Reward: the near coin for time-heavy weights, the far
    one for coin-heavy ones); a weight for which two front points tie is not counted. The coin a point
    stands for is read by rank: the point with the larger (discounted) coin objective is the coin of
    the larger value."""
    if "front_start" not in row:
        return math.nan
    front = np.asarray(row["front_start"], dtype=np.float64)
    coins = sorted(facts["coin_values"])
    ranks = sorted(set(front[:, 0].tolist()))
    hits = []
    for w, reached in zip(np.asarray(row["weights"]), row["returns_per_weight"], strict=True):
        scores = front @ w
        if np.sum(np.isclose(scores, scores.max())) > 1:
            continue
        best = front[int(np.argmax(scores))]
        wanted = coins[len(coins) - len(ranks) + ranks.index(float(best[0]))]
        hits.append(math.isclose(float(reached[0]), wanted))
    return float(np.mean(hits)) if hits else math.nan


def _goal_all_ordered(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """1 when the greedy episode of every evaluation weight reaches the goal (ends before the time
    limit) and the zero-throttle counts rise with the weights' order (Mountain Car), else 0."""
    steps = row["steps_per_weight"]
    zeros = row["zero_throttle_per_weight"]
    goal = all(s < facts["max_steps"] for s in steps)
    ordered = all(a <= b for a, b in itertools.pairwise(zeros))
    return float(goal and ordered)


def _treasures(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """The number of distinct treasures the greedy episodes from the start cell end on, over every
    evaluation weight: the distinct positive values of the second objective (Deep Sea Treasure,
    scored undiscounted)."""
    returns = np.asarray(row["returns_start"], dtype=np.float64)
    return float(len({round(v, 9) for v in returns[:, 1].tolist() if v > 0}))


def _op_start(row: Mapping[str, Any], parameter: str, facts: Mapping[str, Any]) -> float:
    """%OP (a fraction) of the greedy episodes from the start cell only, as the thesis tests Deep Sea
    Treasure and its corridor ("each trail starts from the top left state", §4.5.1): the share of the
    evaluation weights whose return from the start attains the best scalarised value of the start's
    front (:func:`mo_lcs_envs.evaluation.protocol.attains`)."""
    front = facts.get("front_start")
    if front is None or "returns_start" not in row:
        return math.nan
    from mo_lcs_envs.evaluation.protocol import attains

    points = np.asarray(front, dtype=np.float64)
    hits = [
        attains(float(np.dot(w, reached)), float((points @ w).max()))
        for w, reached in zip(np.asarray(row["weights"]), np.asarray(row["returns_start"]), strict=True)
    ]
    return float(np.mean(hits)) if hits else math.nan


TASK_METRICS: dict[str, Callable[[Mapping[str, Any], str, Mapping[str, Any]], float]] = {
    "op_weight": _op_weight,
    "op_start": _op_start,
    "steps": _steps,
    "coin_within": _coin_within,
    "coin_of_front": _coin_of_front,
    "goal_all_ordered": _goal_all_ordered,
    "treasures": _treasures,
}


def metric_function(metric: str) -> Callable[[Mapping[str, Any], Mapping[str, Any]], float]:
    """``row, facts -> float`` for ``metric``: a task metric, or a number the protocol stores."""
    name, _, parameter = metric.partition(":")
    if name in TASK_METRICS:
        task = TASK_METRICS[name]
        return lambda row, facts: task(row, parameter, facts)
    if parameter:
        raise ValueError(f"metric {metric!r}: only the task metrics {sorted(TASK_METRICS)} take a parameter")
    return lambda row, facts: float(row[name]) if name in row else math.nan


def _start_front(base: Any, gamma: float) -> tuple[tuple[float, ...], ...] | None:
    """The Pareto front from the start cell of a grid world with a fixed start, else ``None``."""
    if not hasattr(base, "open_cells") or not hasattr(base, "pareto_front"):
        return None
    try:
        front = base.pareto_front(gamma)
    except ValueError:  # a random start: no single start front
        return None
    return tuple(tuple(float(v) for v in point) for point in np.asarray(front, dtype=np.float64))


@lru_cache(maxsize=64)
def _facts(experiment_json: str) -> dict[str, Any]:
    import json

    import mo_lcs_envs  # noqa: F401  (registers the ids)

    experiment = Experiment.from_dict(json.loads(experiment_json))
    env = experiment.make_env(evaluation=True)
    try:
        spec = env.spec
        base = env.unwrapped
        task = getattr(base, "task", None)
        values = dict(getattr(task, "coin_values", ()) or ())
        return {
            "max_steps": int(spec.max_episode_steps) if spec and spec.max_episode_steps else math.inf,
            "coin_values": tuple(float(v) for v in values.values()),
            "front_start": _start_front(base, experiment.gamma),
        }
    finally:
        env.close()


def env_facts(experiment: Experiment) -> dict[str, Any]:
    """What the task metrics need to know of the env scored on: its time limit and coin values."""
    import json

    return _facts(json.dumps(experiment.to_dict(), sort_keys=True, default=str))


def measure(target: Target, experiment: Experiment, seed_results: Sequence[Mapping[str, Any]]) -> Measured:
    """``target`` read from the stored results of a run of ``experiment`` (one per seed)."""
    read = metric_function(target.metric)
    facts = env_facts(experiment)
    points = experiment.checkpoints
    if target.at is None:
        candidates = [len(points) - 1]
    elif target.at == "best":
        candidates = list(range(len(points)))
    elif target.at in points:
        candidates = [points.index(target.at)]  # type: ignore[arg-type]
    else:
        return Measured(None, (), math.nan, math.nan, math.nan, math.nan, NOT_REACHED)
    best = None
    for i in candidates:
        values = np.array([read(r["curve"][i], facts) for r in seed_results], dtype=np.float64)
        aggregate = AGGREGATES[target.over](values) if values.size else math.nan
        better = {
            "higher": best is not None and aggregate > best[1],
            "lower": best is not None and aggregate < best[1],
        }
        if best is None or better.get(target.better or "", False):
            best = (i, aggregate, values)
    assert best is not None
    i, aggregate, values = best
    q1, median, q3 = (float(np.percentile(values, q)) for q in (25, 50, 75))
    return Measured(points[i], tuple(values.tolist()), aggregate, median, q1, q3, target.verdict(aggregate))
