"""Sets of payoff vectors for ParetoXCS (thesis chapter 3): Pareto filtering, set distances, hypervolume.

Every objective is maximised. A *set* is a ``(m, k)`` float array of ``m`` distinct vectors. The four
distances between two sets ``A`` and ``B`` are the ones thesis §3.2.1 takes from its reference [59]
(clustering's linkage distances between point sets), over the Euclidean distance of vectors whose
objectives are divided by the payoff range ``span`` (so one error threshold ``epsilon_0`` serves every
objective and every env):

- single-link:   ``min_{a in A, b in B} d(a, b)``
- complete-link: ``max_{a in A, b in B} d(a, b)``
- core:          ``d(mean(A), mean(B))``, the distance between the sets' centroids ("cores")
- Jaccard:       ``1 - |A n B| / |A u B|``, two vectors being equal when every objective differs by at
  most ``tol * span`` (in [0, 1] already, so not scaled)
"""

from __future__ import annotations

import numpy as np

DISTANCES = ("single", "complete", "core", "jaccard")


def non_dominated(points: np.ndarray) -> np.ndarray:
    """``ND()`` of thesis §2.5: the distinct rows no other row Pareto-dominates, in lexicographic order."""
    pts = np.asarray(points, dtype=np.float64)
    if pts.shape[0] <= 1:
        return pts.reshape(-1, pts.shape[-1]).copy()
    pts = np.unique(pts, axis=0)
    ge = np.all(pts[None, :, :] >= pts[:, None, :], axis=2)  # ge[i, j]: j is >= i everywhere
    gt = np.any(pts[None, :, :] > pts[:, None, :], axis=2)
    return pts[~np.any(ge & gt, axis=1)]


def is_non_dominated(points: np.ndarray) -> bool:
    """True when no row of ``points`` dominates another and no two rows are equal."""
    return non_dominated(points).shape[0] == np.asarray(points).shape[0]


def same_set(a: np.ndarray, b: np.ndarray, span: np.ndarray, tol: float) -> bool:
    """Two sorted sets hold the same vectors (each objective within ``tol * span``)."""
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= tol * span))


def set_distance(kind: str, a: np.ndarray, b: np.ndarray, span: np.ndarray, tol: float = 1e-6) -> float:
    """``||A, B||`` of eq 3.5 for ``kind`` in :data:`DISTANCES`; see the module docstring."""
    if kind == "core":
        return float(np.sqrt(np.sum(((a.mean(axis=0) - b.mean(axis=0)) / span) ** 2)))
    diff = (a[:, None, :] - b[None, :, :]) / span
    if kind == "jaccard":
        equal = np.all(np.abs(diff) <= tol, axis=2)
        inter = int(np.count_nonzero(equal.any(axis=1)))
        return 1.0 - inter / (a.shape[0] + b.shape[0] - inter)
    d = np.sqrt(np.sum(diff * diff, axis=2))
    if kind == "single":
        return float(d.min())
    if kind == "complete":
        return float(d.max())
    raise ValueError(f"distance must be one of {DISTANCES}, got {kind!r}")


def hypervolume(points: np.ndarray, ref: np.ndarray) -> float:
    """The volume dominated by ``points`` and dominating ``ref`` (exact; sweep in 2-d, slicing above)."""
    pts = np.asarray(points, dtype=np.float64)
    pts = pts[np.all(pts > ref, axis=1)]
    if pts.shape[0] == 0:
        return 0.0
    if pts.shape[1] == 1:
        return float(pts[:, 0].max() - ref[0])
    pts = non_dominated(pts)
    if pts.shape[1] == 2:
        order = np.argsort(-pts[:, 0], kind="stable")
        x, y = pts[order, 0], pts[order, 1]  # x falling, so y rises along a non-dominated set
        widths = x - np.append(x[1:], ref[0])
        return float(np.sum(widths * (y - ref[1])))
    # Slice along the last objective: between consecutive levels the dominated region is the
    # (k-1)-dimensional hypervolume of the points at or above the level.
    levels = np.unique(pts[:, -1])[::-1]
    total, lower = 0.0, np.append(levels[1:], ref[-1])
    for top, bottom in zip(levels, lower, strict=True):
        total += hypervolume(pts[pts[:, -1] >= top, :-1], ref[:-1]) * (top - bottom)
    return total
