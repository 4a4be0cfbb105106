"""Exact hypervolume of a point set (all objectives maximised) with respect to a reference point.

Two objectives, the case of every grid world, use an exact O(k log k) sweep written here. Three or more
use moocore (the maintained C implementation of Fonseca, Paquete and Lopez-Ibanez's algorithms), the
``hv`` extra: ``pip install "mo-lcs-envs[hv]"``.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from mo_lcs_envs.core.pareto import as_points


def hypervolume(points: Iterable[Iterable[float]] | np.ndarray, ref: Iterable[float] | np.ndarray) -> float:
    """The volume of objective space dominated by ``points`` and dominating ``ref`` (maximisation).

    Points that do not strictly dominate ``ref`` in every objective contribute nothing. Duplicates and
    dominated points are allowed. An empty set has volume 0.
    """
    ref_point = np.asarray(ref, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(ref_point)):
        raise ValueError(f"ref must be finite, got {ref_point!r}")
    array = as_points(points)
    if array.size == 0:
        return 0.0
    if array.shape[1] != ref_point.shape[0]:
        raise ValueError(f"points have {array.shape[1]} objectives but ref has {ref_point.shape[0]}")
    array = array[np.all(array > ref_point, axis=1)]
    if array.shape[0] == 0:
        return 0.0
    if ref_point.shape[0] == 1:
        return float(array[:, 0].max() - ref_point[0])
    if ref_point.shape[0] == 2:
        return _hypervolume_2d(array, ref_point)
    return _hypervolume_moocore(array, ref_point)


def _hypervolume_2d(points: np.ndarray, ref: np.ndarray) -> float:
    # Sweep from the largest first objective down; each point adds the strip between its second
    # objective and the best second objective seen so far.
    order = np.lexsort((-points[:, 1], -points[:, 0]))
    volume = 0.0
    best_y = ref[1]
    for x, y in points[order]:
        if y > best_y:
            volume += (x - ref[0]) * (y - best_y)
            best_y = y
    return float(volume)


def _hypervolume_moocore(points: np.ndarray, ref: np.ndarray) -> float:
    try:
        import moocore
    except ImportError as error:  # pragma: no cover - the test extra installs moocore
        raise ImportError(
            "the hypervolume of 3 or more objectives needs moocore: pip install 'mo-lcs-envs[hv]'"
        ) from error
    return float(moocore.hypervolume(points, ref=ref, maximise=True))
