"""Pareto sets of payoff vectors, shared by every multi-objective agent (PQL, MOXCS, ParetoXCS).

Every objective is maximised; a *set* is a ``(m, k)`` float array of ``m`` distinct vectors. There is one
non-dominated filter and one 2-D hypervolume sweep: the kernels :func:`nd_filter` and
:func:`hypervolume_2d` are plain loops, compiled with numba under the same switch as the classifier
systems (``MO_LCS_NO_NUMBA``), so PQL calls them inside its own kernels; :func:`non_dominated` and
:func:`hypervolume` are the set-level entry points built on them (``ND()`` of thesis §2.5).
This module imports only numpy and (optionally) numba.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.lcs.backend import jit

# ------------------------------------------------------------------------------------------ kernels
NEITHER, EQUAL, DOMINATES = 0, 1, 2


@jit
def compare(points: np.ndarray, j: int, i: int) -> int:
    """How row ``j`` of ``points`` stands to row ``i`` (maximisation): ``DOMINATES`` (>= in every
    objective, > in one), ``EQUAL``, or ``NEITHER``."""
    greater = False
    for k in range(points.shape[1]):
        if points[j, k] < points[i, k]:
            return NEITHER
        if points[j, k] > points[i, k]:
            greater = True
    return DOMINATES if greater else EQUAL


@jit
def nd_filter(points: np.ndarray, m: int, out: np.ndarray) -> int:
    """Write the distinct non-dominated rows of ``points[:m]`` (maximisation) to ``out``; return how many.

    The rows come out sorted by the first objective, descending. Two objectives: one sweep after sorting
    (within equal first objectives only the largest second survives, once); more: pairwise tests.
    """
    if m == 0:
        return 0
    d = points.shape[1]
    order = np.argsort(-points[:m, 0], kind="mergesort")
    count = 0
    if d == 2:
        best = -np.inf
        i = 0
        while i < m:
            x = points[order[i], 0]
            y = points[order[i], 1]
            j = i + 1
            while j < m and points[order[j], 0] == x:
                if points[order[j], 1] > y:
                    y = points[order[j], 1]
                j += 1
            if y > best:
                out[count, 0] = x
                out[count, 1] = y
                count += 1
                best = y
            i = j
        return count
    for ii in range(m):
        i = order[ii]
        keep = True
        for jj in range(m):
            if jj == ii:
                continue
            relation = compare(points, order[jj], i)
            # dominated, or an exact duplicate of a row that comes earlier in the order
            if relation == DOMINATES or (relation == EQUAL and jj < ii):
                keep = False
                break
        if keep:
            for k in range(d):
                out[count, k] = points[i, k]
            count += 1
    return count


@jit
def hypervolume_2d(points: np.ndarray, m: int, ref: np.ndarray) -> float:
    """The exact hypervolume of ``points[:m]`` (maximisation, 2 objectives) above ``ref``.

    A sweep over the points sorted by the first objective, descending; points that do not dominate
    ``ref`` add nothing. The points need not be non-dominated.
    """
    if m == 0:
        return 0.0
    order = np.argsort(-points[:m, 0], kind="mergesort")
    volume = 0.0
    height = ref[1]
    for ii in range(m):
        i = order[ii]
        x = points[i, 0]
        y = points[i, 1]
        if x <= ref[0]:
            break
        if y > height:
            volume += (x - ref[0]) * (y - height)
            height = y
    return volume


# ------------------------------------------------------------------------------------------ sets
def non_dominated(points: Any) -> np.ndarray:
    """``ND()``: the distinct rows of ``points`` that no other row Pareto-dominates, in lexicographic
    order (so two equal sets come out as equal arrays; with 2 objectives: first objective ascending)."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if pts.ndim != 2:
        raise ValueError(f"points must be a 2-D array, got shape {pts.shape}")
    out = np.empty_like(pts)
    kept = out[: nd_filter(pts, len(pts), out)]
    return kept[np.lexsort(kept.T[::-1])]


def is_non_dominated(points: Any) -> bool:
    """True when no row of ``points`` dominates another and no two rows are equal."""
    pts = np.asarray(points, dtype=np.float64)
    return non_dominated(pts).shape[0] == pts.shape[0]


def hypervolume(points: Any, ref: Any) -> float:
    """The volume dominated by ``points`` and dominating ``ref`` (exact, any number of objectives): the
    2-D sweep :func:`hypervolume_2d`, and above 2 objectives slices along the last one."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    reference = np.asarray(ref, dtype=np.float64)
    if pts.ndim != 2 or reference.shape != (pts.shape[1],):
        raise ValueError(f"points must be (m, k) and ref (k,), got shapes {pts.shape} and {reference.shape}")
    pts = pts[np.all(pts > reference, axis=1)]
    k = pts.shape[1]
    if pts.shape[0] == 0:
        return 0.0
    if k == 1:
        return float(pts[:, 0].max() - reference[0])
    if k == 2:
        return float(hypervolume_2d(pts, len(pts), reference))
    # Between consecutive levels of the last objective the dominated region is the (k-1)-dimensional
    # hypervolume of the points at or above the upper level.
    pts = non_dominated(pts)
    levels = np.unique(pts[:, -1])[::-1]
    total, lower = 0.0, np.append(levels[1:], reference[-1])
    for top, bottom in zip(levels, lower, strict=True):
        total += hypervolume(pts[pts[:, -1] >= top, :-1], reference[:-1]) * (top - bottom)
    return total
