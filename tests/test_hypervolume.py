"""Hypervolume and Pareto utilities against brute-force computations."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mo_lcs_envs.evaluation import convex_coverage_set, hypervolume, non_dominated


def grid_volume(points: np.ndarray, ref: np.ndarray) -> float:
    """Exact volume for integer points: count the unit boxes dominated by some point."""
    points = points[np.all(points > ref, axis=1)]
    if len(points) == 0:
        return 0.0
    upper = points.max(axis=0)
    count = 0
    for corner in itertools.product(*(range(int(r), int(u)) for r, u in zip(ref, upper, strict=True))):
        centre = np.array(corner) + 0.5
        count += bool(np.any(np.all(points >= centre, axis=1)))
    return float(count)


def test_two_d_by_hand():
    assert hypervolume([[1, 1]], [0, 0]) == 1
    assert hypervolume([[2, 1], [1, 2]], [0, 0]) == 3
    assert hypervolume([[2, 1], [1, 2], [1, 1], [2, 1]], [0, 0]) == 3  # dominated and duplicates
    assert hypervolume([[-1, 5], [3, -2]], [0, 0]) == 0  # nothing strictly dominates the reference
    assert hypervolume(np.zeros((0, 2)), [0, 0]) == 0
    assert hypervolume([[-19, 124], [-1, 1]], [-25, 0]) == 6 * 124 + 18 * 1


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.integers(-5, 6), st.integers(-5, 6)), min_size=1, max_size=12))
def test_two_d_against_grid_count(points):
    array = np.array(points, dtype=float)
    ref = np.array([-6.0, -6.0])
    assert hypervolume(array, ref) == grid_volume(array, ref)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(*(st.integers(0, 5),) * 3), min_size=1, max_size=8))
def test_three_d_against_grid_count(points):
    array = np.array(points, dtype=float)
    ref = np.array([-1.0, -1.0, -1.0])
    assert hypervolume(array, ref) == pytest.approx(grid_volume(array, ref))


def test_hypervolume_errors():
    with pytest.raises(ValueError, match="objectives"):
        hypervolume([[1, 2, 3]], [0, 0])
    with pytest.raises(ValueError, match="finite"):
        hypervolume([[1, np.nan]], [0, 0])
    with pytest.raises(ValueError, match="2-D"):
        hypervolume([1, 2], [0, 0])


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6), st.integers(0, 3)), min_size=1, max_size=15))
def test_non_dominated_against_brute_force(points):
    array = np.array(points, dtype=float)
    expected = {tuple(p) for p in array if not any(np.all(q >= p) and np.any(q > p) for q in array)}
    got = non_dominated(array)
    assert {tuple(p) for p in got} == expected and len(got) == len(expected)


def test_ccs_two_and_three_objectives():
    front = np.array([[0, 10], [4, 9], [5, 5], [6, 6], [10, 0]], dtype=float)
    # (5, 5) is dominated by (6, 6); (6, 6) lies below the chord (4, 9)-(10, 0)? 9 - 1.5*2 = 6: on it
    ccs = convex_coverage_set(front)
    assert {tuple(p) for p in ccs} == {(0, 10), (4, 9), (6, 6), (10, 0)}
    three = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.3, 0.3, 0.3], [0.4, 0.4, 0.4]])
    assert {tuple(p) for p in convex_coverage_set(three)} == {
        (1, 0, 0),
        (0, 1, 0),
        (0, 0, 1),
        (0.4, 0.4, 0.4),
    }
