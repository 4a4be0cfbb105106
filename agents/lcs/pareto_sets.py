"""Distances between sets of payoff vectors for ParetoXCS (thesis chapter 3); the non-dominated filter
and the hypervolume are :mod:`agents._pareto`, shared with the other multi-objective agents.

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

from agents.config import DISTANCES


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
