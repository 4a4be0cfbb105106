"""The suite every registered id of the package passes (STYLE.md "Tests"): new envs join automatically."""

from __future__ import annotations

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from conftest import PACKAGE_IDS
from gymnasium.utils.env_checker import check_env
from helpers import assert_doc_sections, doc_section, scripted_episodes

VECTOR_REWARD_WARNING = "The reward returned by `step()` must be a float"


# The single-objective CoinRun ids (docs/envs/coinrun.md) return a Python float reward, inside a shape-() reward_space.
SCALAR_REWARD_IDS = {"CoinRun-Env1-v0", "CoinRun-Env5-v0"}


def assert_reward(env: gym.Env, reward) -> None:
    space = env.unwrapped.reward_space
    if env.spec is not None and env.spec.id in SCALAR_REWARD_IDS:
        assert type(reward) is float, type(reward)
        assert space.shape == () and env.unwrapped.reward_dim == 1
        assert space.contains(np.asarray(reward, dtype=np.float32)), f"{reward} outside {space}"
        return
    assert isinstance(reward, np.ndarray), type(reward)
    assert reward.dtype == np.float32, reward.dtype
    assert reward.shape == (env.unwrapped.reward_dim,) == space.shape
    assert space.contains(reward), f"{reward} outside {space}"


def assert_same(a, b) -> None:
    """Exact equality of observations, rewards, flags and infos (arrays compared element-wise)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys()
        for key in a:
            assert_same(a[key], b[key])
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype
        np.testing.assert_array_equal(a, b)
    else:
        assert type(a) is type(b) and a == b, (a, b)


def run(env: gym.Env, actions: list[int]) -> list[tuple]:
    """Step ``actions``, resetting (unseeded, so the env's own generator continues) after each episode."""
    out = []
    for action in actions:
        result = env.step(action)
        out.append(result)
        if result[2] or result[3]:
            out.append(env.reset())
    return out


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_check_env(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    others = [str(w.message) for w in caught if VECTOR_REWARD_WARNING not in str(w.message)]
    assert not others, others
    env.close()


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_random_rollouts_rewards_inside_reward_space(env_id):
    env = gym.make(env_id)
    rng = np.random.default_rng(1)
    obs, _ = env.reset(seed=1)
    episodes = 0
    for _ in range(3000):
        obs, reward, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
        assert_reward(env, reward)
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            episodes += 1
            obs, _ = env.reset()
    assert episodes >= 1


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_scripted_rollouts_reach_every_goal(env_id):
    env = gym.make(env_id)
    count = 0
    for episode in scripted_episodes(env):
        obs, info = env.reset(seed=episode.seed, options=episode.options)
        for t in range(env.spec.max_episode_steps):
            obs, reward, terminated, truncated, info = env.step(episode.policy(obs, info, t))
            assert_reward(env, reward)
            assert env.observation_space.contains(obs)
            if terminated or truncated:
                break
        assert terminated and not truncated, f"{episode.name}: the goal was not reached"
        episode.check_end(env, reward, info)
        count += 1
    assert count >= 1


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_seeded_determinism(env_id):
    actions = np.random.default_rng(2).integers(0, gym.make(env_id).action_space.n, 400).tolist()
    first, second = gym.make(env_id), gym.make(env_id)
    assert_same(first.reset(seed=42), second.reset(seed=42))
    assert_same(run(first, actions), run(second, actions))
    # a fresh env seeded alike starts alike, whatever ran before
    assert_same(first.reset(seed=42), gym.make(env_id).reset(seed=42))


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_mid_episode_copy_continues_identically(env_id, how):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    for _ in range(7):
        _, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
        if terminated or truncated:
            env.reset()
    env.render()  # a renderer with pygame state must not stop the copy
    clone = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    actions = rng.integers(0, env.action_space.n, 300).tolist()
    assert_same(run(env, actions), run(clone, actions))
    np.testing.assert_array_equal(env.render(), clone.render())
    env.close()
    clone.close()


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_every_render_mode_headless(env_id):
    modes = gym.make(env_id).metadata["render_modes"]
    assert "rgb_array" in modes and "human" in modes
    for mode in modes:
        env = gym.make(env_id, render_mode=mode)
        env.reset(seed=0)
        env.step(0)
        frame = env.render()
        if mode == "rgb_array":
            assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
            assert frame.ndim == 3 and frame.shape[2] == 3 and min(frame.shape[:2]) >= 64
        elif mode == "ansi":
            assert isinstance(frame, str) and frame.strip()
        else:
            assert frame is None
        env.close()
        env.close()  # close is idempotent


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_docstring_sections(env_id):
    doc = type(gym.make(env_id).unwrapped).__doc__
    assert_doc_sections(doc)
    assert "gym.make(" in doc_section(doc, "Arguments")


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_reward_space_bounds_are_float32(env_id):
    env = gym.make(env_id).unwrapped
    assert env.reward_space.dtype == np.float32
    assert env.reward_dim == int(np.prod(env.reward_space.shape))  # 1 for a scalar id's shape-() space
    assert np.all(env.reward_space.low <= env.reward_space.high)


@pytest.mark.parametrize("env_id", PACKAGE_IDS)
def test_an_unknown_reset_option_is_a_value_error_naming_it(env_id):
    env = gym.make(env_id)
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['strat'\]; this env takes \['"):
        env.reset(seed=0, options={"strat": (1, 1)})
    with pytest.raises(ValueError, match="options must be a dict or None"):
        env.reset(seed=0, options=[("start", (1, 1))])
    env.reset(seed=0, options={})  # an empty dict is no option
