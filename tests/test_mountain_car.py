"""Tests for the bi-objective Mountain Car (thesis chapter 6)."""

from __future__ import annotations

import os

# Headless pygame for the human-mode test; must be set before pygame is first imported.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import copy
import inspect
import pickle
import re
import subprocess
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import InvalidAction, ResetNeeded
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

from mo_lcs_envs.envs.mountain_car import MOMountainCarZeroThrottle

ENV_ID = "MOMountainCarZeroThrottle-v0"
MAX_EPISODE_STEPS = 1000
GOAL_POSITION = 0.5
SEEDS = (0, 1, 2, 3, 7, 42)
REPO_ROOT = Path(__file__).resolve().parents[1]

# gymnasium's passive checker insists on a scalar reward; a vector reward is the point of this env.
VECTOR_REWARD_WARNING = r".*reward returned by `step\(\)` must be a float.*"
IGNORE_VECTOR_REWARD = pytest.mark.filterwarnings(f"ignore:{VECTOR_REWARD_WARNING}:UserWarning")

INVALID_ACTIONS: list[Any] = [
    3,
    -1,
    1.5,
    "1",
    True,
    False,
    np.bool_(True),
    None,
    np.array([1]),
    np.float32(1.0),
]
VALID_ACTIONS: list[Any] = [
    0,
    1,
    2,
    np.int64(1),
    np.uint8(2),
    np.int32(0),
    np.array(1),
    np.array(2, dtype=np.int8),
]

DOCSTRING_SECTIONS = [
    "## Description",
    "## Observation Space",
    "## Action Space",
    "## Reward Space",
    "## Starting State",
    "## Episode End",
    "## Arguments",
    "## Pareto Front",
    "## Version History",
]


def energy_pumping(obs: np.ndarray) -> int:
    """Push in the direction of the velocity: the classic hand-written Mountain Car controller."""
    return 2 if obs[1] >= 0 else 0


def make_envs() -> list[tuple[str, Callable[[], gym.Env[Any, Any]]]]:
    """The ways to build the env: directly, and through gym.make once the lead has registered the id."""
    factories: list[tuple[str, Callable[[], gym.Env[Any, Any]]]] = [("direct", MOMountainCarZeroThrottle)]
    if ENV_ID in gym.registry:
        factories.append(("make", lambda: gym.make(ENV_ID)))
    return factories


FACTORIES = make_envs()


def run_policy(
    env: gym.Env[Any, Any], seed: int, policy: Callable[[np.ndarray], int], max_steps: int
) -> list[tuple[np.ndarray, np.ndarray, bool, bool]]:
    obs, _ = env.reset(seed=seed)
    trace = []
    for _ in range(max_steps):
        obs, reward, terminated, truncated, _ = env.step(policy(obs))
        trace.append((obs, reward, terminated, truncated))
        if terminated or truncated:
            break
    return trace


def test_check_env() -> None:
    env = MOMountainCarZeroThrottle()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    others = [str(w.message) for w in caught if not re.match(VECTOR_REWARD_WARNING, str(w.message), re.S)]
    assert others == []


def test_spaces() -> None:
    env = MOMountainCarZeroThrottle()
    assert env.reward_dim == 2
    assert env.reward_space.dtype == np.float32
    np.testing.assert_array_equal(env.reward_space.low, np.array([-1, -1], dtype=np.float32))
    np.testing.assert_array_equal(env.reward_space.high, np.array([-1, 0], dtype=np.float32))
    assert env.action_space == gym.spaces.Discrete(3)
    assert env.observation_space == gym.spaces.Box(
        np.array([-1.2, -0.07], dtype=np.float32), np.array([0.6, 0.07], dtype=np.float32), dtype=np.float32
    )


def test_reuses_gymnasium_dynamics() -> None:
    """Same seed and actions as Gymnasium's MountainCar: identical observations and flags."""
    ours = MOMountainCarZeroThrottle()
    theirs = gym.envs.classic_control.mountain_car.MountainCarEnv()
    rng = np.random.default_rng(5)
    obs_a, _ = ours.reset(seed=11)
    obs_b, _ = theirs.reset(seed=11)
    np.testing.assert_array_equal(obs_a, obs_b)
    for action in rng.integers(0, 3, size=300):
        obs_a, _, term_a, trunc_a, _ = ours.step(int(action))
        obs_b, _, term_b, trunc_b, _ = theirs.step(int(action))
        np.testing.assert_array_equal(obs_a, obs_b)
        assert (term_a, trunc_a) == (term_b, trunc_b)
        if term_a:
            break


@IGNORE_VECTOR_REWARD
@pytest.mark.parametrize(("name", "factory"), FACTORIES, ids=[name for name, _ in FACTORIES])
@pytest.mark.parametrize("seed", SEEDS)
def test_energy_pumping_reaches_goal(name: str, factory: Callable[[], gym.Env[Any, Any]], seed: int) -> None:
    env = factory()
    reward_space = env.unwrapped.reward_space  # type: ignore[attr-defined]
    trace = run_policy(env, seed, energy_pumping, MAX_EPISODE_STEPS)
    for obs, reward, _, _ in trace:
        assert reward.dtype == np.float32
        assert reward.shape == (2,)
        assert reward_space.contains(reward), reward
        assert env.observation_space.contains(obs), obs
    last_obs, last_reward, terminated, truncated = trace[-1]
    assert terminated
    assert not truncated
    assert last_obs[0] >= GOAL_POSITION
    assert len(trace) < MAX_EPISODE_STEPS
    # The goal step keeps its time penalty (MO-Gymnasium sets it to 0).
    assert last_reward.tolist() in ([-1.0, -1.0], [-1.0, 0.0])
    assert all(not t for _, _, t, _ in trace[:-1])


def test_mo_gymnasium_goal_step_sets_the_time_reward_to_zero() -> None:
    """Documents the claim in our docstring: mo-mountaincar-v0 sets the time reward to 0 on the goal step,
    outside its own reward_space before mo-gymnasium 1.3.3 (time component bounded by [-1, -1]) and
    inside it from 1.3.3 on, which widened the bound."""
    mo_gym = pytest.importorskip("mo_gymnasium")
    from importlib import metadata

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = mo_gym.make("mo-mountaincar-v0")
        trace = run_policy(env, 0, energy_pumping, MAX_EPISODE_STEPS)
    reward_space = env.unwrapped.reward_space
    _, last_reward, terminated, _ = trace[-1]
    assert terminated
    assert all(reward_space.contains(r) for _, r, _, _ in trace[:-1])
    assert last_reward[0] == 0.0
    version = tuple(int(part) for part in metadata.version("mo-gymnasium").split(".")[:3])
    assert reward_space.contains(last_reward) == (version >= (1, 3, 3))


@pytest.mark.parametrize(("action", "expected"), [(0, [-1, -1]), (1, [-1, 0]), (2, [-1, -1])])
def test_reward_per_action(action: int, expected: list[float]) -> None:
    env = MOMountainCarZeroThrottle()
    env.reset(seed=0)
    _, reward, terminated, _, _ = env.step(action)
    assert not terminated
    np.testing.assert_array_equal(reward, np.array(expected, dtype=np.float32))
    assert reward.dtype == np.float32


@pytest.mark.parametrize("action", VALID_ACTIONS, ids=repr)
def test_valid_action_types(action: Any) -> None:
    env = MOMountainCarZeroThrottle()
    env.reset(seed=0)
    _, reward, _, _, _ = env.step(action)
    assert reward[1] == (0.0 if int(action) == 1 else -1.0)


@pytest.mark.parametrize("action", INVALID_ACTIONS, ids=repr)
def test_invalid_action_raises(action: Any) -> None:
    env = MOMountainCarZeroThrottle()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"\[0, 3\)") as info:
        env.step(action)
    message = str(info.value)
    assert repr(action) in message
    assert type(action).__name__ in message


def test_invalid_action_raises_under_python_O() -> None:
    """`python -O` strips Gymnasium's assert; our check must survive it."""
    code = (
        "import sys\n"
        "from gymnasium.error import InvalidAction\n"
        "from mo_lcs_envs.envs.mountain_car import MOMountainCarZeroThrottle\n"
        "if sys.flags.optimize < 1:\n"
        "    raise SystemExit('not running under -O')\n"
        "env = MOMountainCarZeroThrottle()\n"
        "env.reset(seed=0)\n"
        "for action in (3, -1, 1.5, '1', True):\n"
        "    try:\n"
        "        env.step(action)\n"
        "    except InvalidAction:\n"
        "        continue\n"
        "    raise SystemExit(f'{action!r} accepted')\n"
        "print('ok')\n"
    )
    result = subprocess.run(
        [sys.executable, "-O", "-c", code],
        capture_output=True,
        text=True,
        cwd=REPO_ROOT,
        env={**os.environ, "PYTHONPATH": str(REPO_ROOT)},
        check=False,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def test_step_before_reset_raises() -> None:
    with pytest.raises(ResetNeeded):
        MOMountainCarZeroThrottle().step(1)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"render_mode": "ansi"}, "render_mode"),
        ({"render_mode": "rgb"}, "render_mode"),
        ({"goal_velocity": "0"}, "goal_velocity"),
        ({"goal_velocity": float("nan")}, "goal_velocity"),
        ({"goal_velocity": True}, "goal_velocity"),
    ],
)
def test_bad_constructor_arguments(kwargs: dict[str, Any], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        MOMountainCarZeroThrottle(**kwargs)


def test_goal_velocity_is_passed_to_gymnasium() -> None:
    env = MOMountainCarZeroThrottle(goal_velocity=0.05)
    assert env.goal_velocity == 0.05


@pytest.mark.parametrize("method", ["deepcopy", "pickle"])
def test_copy_mid_episode_continues_identically(method: str) -> None:
    env = MOMountainCarZeroThrottle(render_mode="rgb_array")
    obs, _ = env.reset(seed=3)
    for _ in range(40):
        obs, *_ = env.step(energy_pumping(obs))
    frame = env.render()
    assert frame is not None
    clone = copy.deepcopy(env) if method == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert clone.screen is None  # pygame objects are dropped and recreated lazily
    rng = np.random.default_rng(0)
    for _ in range(50):
        action = int(rng.integers(0, 3))
        obs_a, reward_a, term_a, trunc_a, info_a = env.step(action)
        obs_b, reward_b, term_b, trunc_b, info_b = clone.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(reward_a, reward_b)
        assert term_a == term_b
        assert trunc_a == trunc_b
        assert info_a == info_b
    # Rendering resumes on both, and the copy draws the same picture.
    np.testing.assert_array_equal(env.render(), clone.render())
    # The random generator was copied too: the next reset without a seed agrees.
    np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])
    clone.close()
    env.close()


def test_rgb_array_render() -> None:
    env = MOMountainCarZeroThrottle(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.dtype == np.uint8
    assert frame.ndim == 3
    assert frame.shape == (env.screen_height, env.screen_width, 3)
    env.close()


def test_human_render_headless() -> None:
    env = MOMountainCarZeroThrottle(render_mode="human")
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        obs, *_ = env.step(energy_pumping(obs))
    assert env.render() is None
    env.close()


def test_close_is_idempotent() -> None:
    env = MOMountainCarZeroThrottle(render_mode="rgb_array")
    env.close()  # never rendered
    env.reset(seed=0)
    env.render()
    env.close()
    env.close()
    assert env.screen is None


@pytest.mark.parametrize("seed", SEEDS)
def test_reset_is_deterministic(seed: int) -> None:
    env_a, env_b = MOMountainCarZeroThrottle(), MOMountainCarZeroThrottle()
    obs_a, info_a = env_a.reset(seed=seed)
    obs_b, info_b = env_b.reset(seed=seed)
    np.testing.assert_array_equal(obs_a, obs_b)
    assert info_a == info_b
    assert -0.6 <= obs_a[0] <= -0.4
    assert obs_a[1] == 0.0
    # A second seeded reset on a used env gives the same start again.
    env_a.step(2)
    np.testing.assert_array_equal(env_a.reset(seed=seed)[0], obs_b)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), actions=st.lists(st.integers(0, 2), min_size=1, max_size=200))
def test_any_action_sequence_stays_in_spaces(seed: int, actions: list[int]) -> None:
    env = MOMountainCarZeroThrottle()
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        assert env.observation_space.contains(obs)
        assert env.reward_space.contains(reward)
        assert reward[1] == (0.0 if action == 1 else -1.0)
        assert not truncated
        if terminated:
            break


def test_docstring_sections_in_order() -> None:
    doc = inspect.getdoc(MOMountainCarZeroThrottle)
    assert doc is not None
    summary = doc.splitlines()[0]
    assert summary and not summary.startswith("#")
    positions = [doc.find(f"\n{section}\n") for section in DOCSTRING_SECTIONS]
    assert all(p >= 0 for p in positions), dict(zip(DOCSTRING_SECTIONS, positions, strict=True))
    assert positions == sorted(positions)
    assert "chapter 6" in doc
    assert "mo-mountaincar-v0" in doc
    assert f'gym.make("{ENV_ID}"' in doc
    assert "| index | objective | min | max |" in doc
    assert "- v0: initial release" in doc


@IGNORE_VECTOR_REWARD
@pytest.mark.skipif(ENV_ID not in gym.registry, reason=f"{ENV_ID} not registered yet")
def test_registered_time_limit() -> None:
    env = gym.make(ENV_ID)
    assert env.spec is not None
    assert env.spec.max_episode_steps == MAX_EPISODE_STEPS
    assert isinstance(env.unwrapped, MOMountainCarZeroThrottle)
    # Coasting never reaches the flag from the valley floor: the episode is truncated at the limit.
    trace = run_policy(env, 0, lambda obs: 1, MAX_EPISODE_STEPS + 10)
    assert len(trace) == MAX_EPISODE_STEPS
    assert trace[-1][3] and not trace[-1][2]
    env.close()


def test_stepping_after_the_goal_needs_a_reset() -> None:
    from gymnasium.error import ResetNeeded

    env = gym.make("MOMountainCarZeroThrottle-v0")
    env.reset(seed=0)
    env.unwrapped.state = np.array([0.49, 0.07])  # one push from the flag
    *_, terminated, _, _ = env.step(2)
    assert terminated
    with pytest.raises(ResetNeeded):
        env.step(1)
    env.reset(seed=1)
    env.step(1)
