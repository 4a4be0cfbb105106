"""Pareto helpers shared by every environment and by the evaluation protocol.

All objectives are maximised. Points are rows of a ``(k, d)`` float array.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

# Two returns closer than this (absolute, per objective) are the same point: the fronts are computed in
# float64 from integers and powers of gamma, so genuine distinct points are never this close.
DUPLICATE_ATOL = 1e-12


class SearchBudgetExceeded(RuntimeError):
    """A front search visited more states than its budget before it finished, so its answer would be
    incomplete (CoinRun's ``search`` and ``pareto_front``); a ``RuntimeError``.

    ``depth`` is the number of decisions it had searched completely (breadth-first: every sequence that
    long or shorter) and ``found`` what those sequences reach (``outcome -> actions``, as ``search``
    returns), for a caller that can use a partial answer if it says so."""

    def __init__(self, message: str, *, depth: int = 0, found: dict | None = None) -> None:
        super().__init__(message)
        self.depth = depth
        self.found = dict(found or {})


def as_points(points: Iterable[Iterable[float]] | np.ndarray, *, name: str = "points") -> np.ndarray:
    """Return ``points`` as a finite 2-D float64 array, raising ``ValueError`` naming ``name``."""
    array = np.asarray(points, dtype=np.float64)
    if array.ndim == 1 and array.size == 0:
        return array.reshape(0, 0)
    if array.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array of shape (k, n_objectives), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array!r}")
    return array


def non_dominated(points: Iterable[Iterable[float]] | np.ndarray) -> np.ndarray:
    """Return the non-dominated rows of ``points`` (maximisation), duplicates removed, sorted by column 0.

    A point is dominated when another is at least as good in every objective and better in one.
    """
    array = as_points(points)
    if array.shape[0] == 0:
        return array
    # Sort lexicographically (all columns descending) so that a point can only be dominated by an
    # earlier one; duplicates become neighbours and are dropped.
    order = np.lexsort(tuple(-array[:, j] for j in reversed(range(array.shape[1]))))
    kept: list[np.ndarray] = []
    for point in array[order]:
        if kept and np.all(np.abs(kept[-1] - point) <= DUPLICATE_ATOL):
            continue
        if any(np.all(k >= point) for k in kept):
            continue
        kept.append(point)
    front = np.array(kept)
    return front[np.lexsort(tuple(front[:, j] for j in reversed(range(front.shape[1]))))]


def convex_coverage_set(front: Iterable[Iterable[float]] | np.ndarray, *, atol: float = 1e-9) -> np.ndarray:
    """Return the points of ``front`` that maximise ``w . p`` for some weight ``w >= 0``, ``sum(w) = 1``.

    Points on a face of the convex hull (ties for some weight) are included. Exact for two objectives
    (a sweep over the upper hull); for more objectives one linear programme per point (scipy's HiGHS).
    """
    points = non_dominated(front)
    k = points.shape[0]
    if k <= 1:
        return points
    if points.shape[1] == 2:
        return points[_ccs_mask_2d(points, atol)]
    return points[_ccs_mask_lp(points, atol)]


def _ccs_mask_2d(points: np.ndarray, atol: float) -> np.ndarray:
    # A non-dominated 2-D front sorted by x ascending has y descending. Point i is optimal for some weight
    # iff the slopes to every point on its left and right allow one supporting line through it:
    # max over right of (y_i - y_j)/(x_j - x_i) <= min over left of (y_j - y_i)/(x_i - x_j)  (as weight
    # ratios w_x/w_y). Compare with cross products to stay exact and avoid division by zero.
    k = points.shape[0]
    mask = np.zeros(k, dtype=bool)
    for i in range(k):
        p = points[i]
        ok = True
        for a in range(i):
            for b in range(i + 1, k):
                # p must not lie strictly below the segment from points[a] to points[b].
                left, right = points[a], points[b]
                cross = (right[0] - left[0]) * (p[1] - left[1]) - (right[1] - left[1]) * (p[0] - left[0])
                if cross < -atol * max(1.0, np.abs(points).max()):
                    ok = False
                    break
            if not ok:
                break
        mask[i] = ok
    return mask


def _ccs_mask_lp(points: np.ndarray, atol: float) -> np.ndarray:
    try:
        from scipy.optimize import linprog
    except ImportError as error:  # pragma: no cover - the test extra installs scipy
        raise ImportError(
            "the convex coverage set of 3 or more objectives needs scipy: pip install 'mo-lcs-envs[hv]'"
        ) from error

    k, d = points.shape
    mask = np.zeros(k, dtype=bool)
    for i in range(k):
        others = np.delete(points, i, axis=0)
        # maximise t subject to w . (p_i - p_j) >= t for all j, w in the simplex; variables (w, t).
        c = np.zeros(d + 1)
        c[-1] = -1.0
        a_ub = np.hstack([-(points[i] - others), np.ones((k - 1, 1))])
        b_ub = np.zeros(k - 1)
        a_eq = np.hstack([np.ones((1, d)), np.zeros((1, 1))])
        bounds = [(0.0, 1.0)] * d + [(None, None)]
        result = linprog(c, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=[1.0], bounds=bounds, method="highs")
        mask[i] = bool(result.success and -result.fun >= -atol * max(1.0, np.abs(points).max()))
    return mask


def discounted_steps(steps: int, gamma: float) -> float:
    """``sum_{t < steps} gamma^t``: the discounted count of ``steps`` steps (``steps`` when ``gamma = 1``),
    so ``-discounted_steps(d, gamma)`` is the time objective of a ``d``-step path."""
    return float(steps) if gamma == 1.0 else (1.0 - gamma**steps) / (1.0 - gamma)


def discounted_return(steps: int, value: float, gamma: float) -> tuple[float, float]:
    """The ``[time, treasure]`` return of a path of ``steps`` steps ending in a final cell of ``value``.

    ``[-(1 - gamma**d) / (1 - gamma), value * gamma**(d - 1)]``, ``[-d, value]`` for
    ``gamma = 1``.
    """
    return -discounted_steps(steps, gamma), float(value) * gamma ** (steps - 1)


def check_gamma(gamma: float) -> float:
    """Validate a discount factor in (0, 1]."""
    if isinstance(gamma, bool) or not isinstance(gamma, (int, float, np.floating)):
        raise ValueError(f"gamma must be a number in (0, 1], got {gamma!r}")
    gamma = float(gamma)
    if not 0.0 < gamma <= 1.0:
        raise ValueError(f"gamma must be in (0, 1], got {gamma}")
    return gamma


def front_from_distances(
    distances: Mapping[tuple[int, int], int], values: Mapping[tuple[int, int], float], gamma: float
) -> np.ndarray:
    """The Pareto front of ``[time, treasure]`` returns given the step count to each final cell.

    Only the shortest path to a final cell can be non-dominated: a longer one is worse in time and, the
    values being positive, no better in treasure.
    """
    returns = [discounted_return(d, values[cell], gamma) for cell, d in distances.items()]
    if not returns:
        return np.zeros((0, 2))
    return non_dominated(returns)
