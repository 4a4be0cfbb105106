"""Tests for the thesis chapter 6 observation wrappers (Tables 6.1-6.2, Fig 6.2)."""

from __future__ import annotations

import copy
import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.spaces import Box, Discrete, MultiBinary, MultiDiscrete, Space
from hypothesis import given, settings
from hypothesis import strategies as st

from mo_lcs_envs.envs.mountain_car import MOMountainCarZeroThrottle
from mo_lcs_envs.wrappers import BinaryObservation, DiscretizeObservation

# Thesis Table 6.1: position bin i is (-1.2 + 0.15 i, -1.2 + 0.15 (i + 1)]; the inner edges are these.
TABLE_6_1_EDGES = [-1.05, -0.9, -0.75, -0.6, -0.45, -0.3, -0.15, 0.0, 0.15, 0.3, 0.45]
# Thesis Table 6.2: velocity bin i is (-0.07 + 0.007 i, -0.07 + 0.007 (i + 1)].
TABLE_6_2_EDGES = [
    -0.063, -0.056, -0.049, -0.042, -0.035, -0.028, -0.021, -0.014, -0.007, 0.0,
    0.007, 0.014, 0.021, 0.028, 0.035, 0.042, 0.049, 0.056, 0.063,
]  # fmt: skip
# The observation bounds as float32 values widened to Python floats (hypothesis wants exact bounds).
POSITION_RANGE = (float(np.float32(-1.2)), float(np.float32(0.6)))
VELOCITY_RANGE = (float(np.float32(-0.07)), float(np.float32(0.07)))


class SpaceEnv(gym.Env[Any, int]):
    """A do-nothing env with a chosen observation space, to exercise the wrappers' validation."""

    def __init__(self, observation_space: Space[Any]) -> None:
        self.observation_space = observation_space
        self.action_space = Discrete(1)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action: int) -> tuple[Any, float, bool, bool, dict]:
        return self.observation_space.sample(), 0.0, False, False, {}


def thesis_wrappers() -> tuple[DiscretizeObservation, BinaryObservation]:
    discrete = DiscretizeObservation(MOMountainCarZeroThrottle())
    return discrete, BinaryObservation(discrete)


def obs(position: float, velocity: float) -> np.ndarray:
    return np.array([position, velocity], dtype=np.float32)


def test_spaces() -> None:
    discrete, binary = thesis_wrappers()
    assert discrete.observation_space == MultiDiscrete([12, 20])
    assert discrete.observation_space.dtype == np.int64
    assert discrete.bins == (12, 20)
    assert binary.bits == 5
    assert binary.observation_space == MultiBinary(10)
    assert binary.observation_space.dtype == np.int8


def test_edges_are_the_thesis_tables_in_float32() -> None:
    discrete, _ = thesis_wrappers()
    assert len(discrete.edges) == 2
    for edges, table in zip(discrete.edges, (TABLE_6_1_EDGES, TABLE_6_2_EDGES), strict=True):
        assert edges.dtype == np.float32
        np.testing.assert_array_equal(edges, np.array(table, dtype=np.float32))


def test_fig_6_2_example_follows_table_6_1() -> None:
    """Fig 6.2 prints bin 5 for -0.25; Table 6.1 puts it in (-0.3, -0.15], bin 6, and the table wins."""
    discrete, binary = thesis_wrappers()
    bins = discrete.observation(obs(-0.25, 0.029))
    assert bins.dtype == np.int64
    np.testing.assert_array_equal(bins, [6, 14])
    code = binary.observation(bins)
    assert code.dtype == np.int8
    assert "".join(map(str, code)) == "0011001110"


def test_minimum_is_in_bin_0_and_maximum_in_the_last_bin() -> None:
    discrete, _ = thesis_wrappers()
    low, high = discrete.env.observation_space.low, discrete.env.observation_space.high
    np.testing.assert_array_equal(discrete.bin_of(low), [0, 0])
    np.testing.assert_array_equal(discrete.bin_of(obs(-1.2, -0.07)), [0, 0])
    np.testing.assert_array_equal(discrete.bin_of(high), [11, 19])


@pytest.mark.parametrize("dim", [0, 1])
def test_value_exactly_at_an_edge_goes_to_the_lower_bin(dim: int) -> None:
    discrete, _ = thesis_wrappers()
    table = (TABLE_6_1_EDGES, TABLE_6_2_EDGES)[dim]
    other = np.float32(0.0)
    for i, edge in enumerate(table):
        at = np.float32(edge)
        above = np.nextafter(at, np.float32(np.inf))
        point = [at, other] if dim == 0 else [other, at]
        assert discrete.bin_of(np.array(point, dtype=np.float32))[dim] == i
        point = [above, other] if dim == 0 else [other, above]
        assert discrete.bin_of(np.array(point, dtype=np.float32))[dim] == i + 1


@pytest.mark.parametrize(
    ("position", "expected"),
    [(-1.2, 0), (-1.1, 0), (-1.05, 0), (-1.0, 1), (-0.3, 5), (-0.25, 6), (-0.15, 6), (0.0, 7), (0.01, 8),
     (0.45, 10), (0.5, 11), (0.6, 11)],
)  # fmt: skip
def test_table_6_1_rows(position: float, expected: int) -> None:
    discrete, _ = thesis_wrappers()
    assert discrete.bin_of(obs(position, 0.0))[0] == expected


@pytest.mark.parametrize(
    ("velocity", "expected"),
    [(-0.07, 0), (-0.063, 0), (-0.06, 1), (-0.007, 8), (0.0, 9), (0.001, 10), (0.028, 13), (0.029, 14),
     (0.035, 14), (0.069, 19), (0.07, 19)],
)  # fmt: skip
def test_table_6_2_rows(velocity: float, expected: int) -> None:
    discrete, _ = thesis_wrappers()
    assert discrete.bin_of(obs(0.0, velocity))[1] == expected


def test_out_of_bounds_values_are_clipped_into_the_outer_bins() -> None:
    discrete, _ = thesis_wrappers()
    np.testing.assert_array_equal(discrete.bin_of(obs(-5.0, -1.0)), [0, 0])
    np.testing.assert_array_equal(discrete.bin_of(obs(5.0, 1.0)), [11, 19])
    np.testing.assert_array_equal(discrete.bin_of([-np.inf, np.inf]), [0, 19])


def test_bin_of_rejects_bad_observations() -> None:
    discrete, _ = thesis_wrappers()
    with pytest.raises(ValueError, match="NaN"):
        discrete.bin_of([np.nan, 0.0])
    with pytest.raises(ValueError, match="shape"):
        discrete.bin_of([0.0, 0.0, 0.0])


def test_int_bins_apply_to_every_dimension() -> None:
    discrete = DiscretizeObservation(MOMountainCarZeroThrottle(), bins=4)
    assert discrete.bins == (4, 4)
    assert discrete.observation_space == MultiDiscrete([4, 4])
    assert [len(e) for e in discrete.edges] == [3, 3]
    single = DiscretizeObservation(MOMountainCarZeroThrottle(), bins=(1, 3))
    np.testing.assert_array_equal(single.bin_of(obs(0.3, 0.07)), [0, 2])


@pytest.mark.parametrize(
    "bins", [(12,), (12, 20, 3), (0, 20), (12, -1), (12.0, 20), (True, 20), "12", 0, 1.5, None]
)
def test_bad_bins_raise(bins: Any) -> None:
    with pytest.raises(ValueError, match="bins"):
        DiscretizeObservation(MOMountainCarZeroThrottle(), bins=bins)


@pytest.mark.parametrize(
    ("space", "error"),
    [
        (Discrete(3), TypeError),
        (MultiDiscrete([3, 3]), TypeError),
        (Box(-1.0, 1.0, shape=(2, 2), dtype=np.float32), ValueError),
        (Box(-np.inf, np.inf, shape=(2,), dtype=np.float32), ValueError),
        (Box(np.array([0.0, 1.0]), np.array([1.0, 1.0]), dtype=np.float64), ValueError),
    ],
    ids=["discrete", "multidiscrete", "2d-box", "infinite-box", "empty-interval"],
)
def test_discretize_rejects_bad_spaces(space: Space[Any], error: type[Exception]) -> None:
    with pytest.raises(error, match="Box"):
        DiscretizeObservation(SpaceEnv(space), bins=3)


def test_discretize_generic_float64_box() -> None:
    env = SpaceEnv(Box(np.array([0.0, -1.0]), np.array([1.0, 1.0]), dtype=np.float64))
    discrete = DiscretizeObservation(env, bins=(4, 2))
    assert discrete.edges[0].dtype == np.float64
    np.testing.assert_array_equal(discrete.edges[0], [0.25, 0.5, 0.75])
    np.testing.assert_array_equal(discrete.bin_of([0.5, 0.0]), [1, 0])
    np.testing.assert_array_equal(discrete.bin_of([0.50001, 1e-9]), [2, 1])


def test_binary_code_is_most_significant_bit_first() -> None:
    _, binary = thesis_wrappers()
    np.testing.assert_array_equal(binary.encode([1, 0]), [0, 0, 0, 0, 1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(binary.encode([11, 19]), [0, 1, 0, 1, 1, 1, 0, 0, 1, 1])


def test_binary_bits_argument() -> None:
    discrete, _ = thesis_wrappers()
    wide = BinaryObservation(discrete, bits=8)
    assert wide.observation_space == MultiBinary(16)
    np.testing.assert_array_equal(wide.encode([6, 14]), [0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 1, 1, 1, 0])
    with pytest.raises(ValueError, match="bits"):
        BinaryObservation(discrete, bits=4)  # 19 needs 5 bits
    for bad in (0, -1, True, 5.0, "5"):
        with pytest.raises(ValueError, match="bits"):
            BinaryObservation(discrete, bits=bad)  # type: ignore[arg-type]


def test_binary_default_bits_cover_the_largest_dimension() -> None:
    assert BinaryObservation(SpaceEnv(MultiDiscrete([2, 3]))).bits == 2
    assert BinaryObservation(SpaceEnv(MultiDiscrete([2, 2]))).bits == 1
    assert BinaryObservation(SpaceEnv(MultiDiscrete([1]))).bits == 1
    assert BinaryObservation(SpaceEnv(MultiDiscrete([9, 16]))).bits == 4
    assert BinaryObservation(SpaceEnv(MultiDiscrete([17]))).bits == 5


def test_binary_of_discrete_is_one_integer() -> None:
    binary = BinaryObservation(SpaceEnv(Discrete(6)))
    assert binary.bits == 3
    assert binary.observation_space == MultiBinary(3)
    np.testing.assert_array_equal(binary.observation(np.int64(5)), [1, 0, 1])
    shifted = BinaryObservation(SpaceEnv(Discrete(4, start=10)))
    np.testing.assert_array_equal(shifted.observation(np.int64(12)), [1, 0])


def test_binary_rejects_bad_spaces_and_values() -> None:
    with pytest.raises(TypeError, match="MultiDiscrete"):
        BinaryObservation(SpaceEnv(Box(0.0, 1.0, shape=(2,))))
    with pytest.raises(TypeError, match="MultiDiscrete"):
        BinaryObservation(SpaceEnv(MultiBinary(4)))
    with pytest.raises(ValueError, match="1-D"):
        BinaryObservation(SpaceEnv(MultiDiscrete([[2, 2], [2, 2]])))
    _, binary = thesis_wrappers()
    with pytest.raises(ValueError, match="outside"):
        binary.encode([12, 0])
    with pytest.raises(ValueError, match="outside"):
        binary.encode([0, -1])
    with pytest.raises(ValueError, match="integers"):
        binary.encode([0.5, 1.0])
    with pytest.raises(ValueError, match="integers"):
        binary.encode([1, 2, 3])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_rollouts_stay_inside_the_new_spaces(seed: int) -> None:
    discrete, binary = thesis_wrappers()
    binary.action_space.seed(seed)
    code, _ = binary.reset(seed=seed)
    assert binary.observation_space.contains(code)
    for _ in range(300):
        code, reward, terminated, truncated, _ = binary.step(binary.action_space.sample())
        assert binary.observation_space.contains(code), code
        assert binary.unwrapped.reward_space.contains(reward)  # type: ignore[attr-defined]
        raw = np.asarray(discrete.env.unwrapped.state, dtype=np.float32)  # type: ignore[attr-defined]
        bins = discrete.bin_of(raw)
        assert discrete.observation_space.contains(bins), bins
        np.testing.assert_array_equal(binary.encode(bins), code)
        if terminated or truncated:
            break


def test_energy_pumping_rollout_visits_many_bins() -> None:
    """A goal-reaching rollout: every discretized observation is valid and the car ends in bin 11."""
    discrete = DiscretizeObservation(MOMountainCarZeroThrottle())
    bins, _ = discrete.reset(seed=0)
    seen = {tuple(bins.tolist())}
    for _ in range(1000):
        velocity = discrete.env.unwrapped.state[1]  # type: ignore[attr-defined]
        bins, _, terminated, _, _ = discrete.step(2 if velocity >= 0 else 0)
        assert discrete.observation_space.contains(bins)
        seen.add(tuple(bins.tolist()))
        if terminated:
            break
    assert terminated
    assert bins[0] == 11
    assert len(seen) > 20


@pytest.mark.parametrize("method", ["deepcopy", "pickle"])
def test_wrapped_env_copies_continue_identically(method: str) -> None:
    _, binary = thesis_wrappers()
    binary.reset(seed=4)
    for _ in range(30):
        binary.step(2)
    clone = copy.deepcopy(binary) if method == "deepcopy" else pickle.loads(pickle.dumps(binary))
    for action in [0, 1, 2] * 17:
        code_a, reward_a, term_a, trunc_a, _ = binary.step(action)
        code_b, reward_b, term_b, trunc_b, _ = clone.step(action)
        np.testing.assert_array_equal(code_a, code_b)
        np.testing.assert_array_equal(reward_a, reward_b)
        assert (term_a, trunc_a) == (term_b, trunc_b)


def near_edges(table: list[float]) -> st.SearchStrategy[float]:
    """The float32 table edges and their float32 neighbours, where an off-by-one would show."""
    points = []
    for edge in table:
        at = np.float32(edge)
        points += [at, np.nextafter(at, np.float32(-np.inf)), np.nextafter(at, np.float32(np.inf))]
    return st.sampled_from([float(p) for p in points])


@settings(max_examples=300, deadline=None)
@given(
    position=st.one_of(st.floats(*POSITION_RANGE, width=32), near_edges(TABLE_6_1_EDGES)),
    velocity=st.one_of(st.floats(*VELOCITY_RANGE, width=32), near_edges(TABLE_6_2_EDGES)),
)
def test_any_in_range_value_lands_in_its_left_open_interval(position: float, velocity: float) -> None:
    discrete, binary = thesis_wrappers()
    x = obs(position, velocity)
    bins = discrete.bin_of(x)
    for d, edges in enumerate(discrete.edges):
        i = int(bins[d])
        assert 0 <= i < discrete.bins[d]
        assert i == 0 or edges[i - 1] < x[d]
        assert i == discrete.bins[d] - 1 or x[d] <= edges[i]
    code = binary.encode(bins)
    decoded = [int("".join(map(str, code[k : k + 5])), 2) for k in (0, 5)]
    assert decoded == bins.tolist()


@settings(max_examples=100, deadline=None)
@given(values=st.lists(st.integers(0, 99), min_size=1, max_size=6), extra_bits=st.integers(0, 3))
def test_binary_code_round_trips(values: list[int], extra_bits: int) -> None:
    nvec = [v + 1 for v in values]
    env = SpaceEnv(MultiDiscrete(nvec))
    bits = max(1, (max(nvec) - 1).bit_length()) + extra_bits
    binary = BinaryObservation(env, bits=bits)
    code = binary.encode(np.array(values, dtype=np.int64))
    assert binary.observation_space.contains(code)
    chunks = code.reshape(len(values), bits)
    assert [int("".join(map(str, row)), 2) for row in chunks] == values
