"""MO-Gymnasium's wrappers and vector env run over our envs."""

from __future__ import annotations

import gymnasium as gym
import mo_gymnasium
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward, MORecordEpisodeStatistics
from mo_gymnasium.wrappers.vector import MOAsyncVectorEnv, MOSyncVectorEnv

import mo_lcs_envs  # noqa: F401

IDS = ["MOMaze4-v0", "MODeepSeaTreasure-v0", "MOMultiMaze-v0", "MOMountainCarZeroThrottle-v0"]


@pytest.mark.parametrize("env_id", IDS)
def test_linear_reward(env_id):
    weights = np.array([0.25, 0.75], dtype=np.float32)
    env = LinearReward(mo_gymnasium.make(env_id), weight=weights)
    env.reset(seed=0)
    for _ in range(30):
        _, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isscalar(reward) or np.ndim(reward) == 0
        np.testing.assert_allclose(reward, np.dot(weights, info["vector_reward"]), rtol=1e-6)
        if terminated or truncated:
            env.reset()


@pytest.mark.parametrize("env_id", IDS[:3])
def test_record_episode_statistics(env_id):
    env = MORecordEpisodeStatistics(mo_gymnasium.make(env_id), gamma=0.9)
    env.reset(seed=0, options={"start": env.unwrapped.open_cells[0]})
    total = np.zeros(2, dtype=np.float32)
    for _ in range(200):
        _, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        if terminated or truncated:
            episode = info["episode"]
            np.testing.assert_allclose(episode["r"], total)
            assert episode["r"].shape == (2,) and episode["dr"].shape == (2,)
            assert episode["l"] == -total[0]  # one -1 per step
            break
    else:
        pytest.fail("no episode ended")


@pytest.mark.parametrize("vector_env", [MOSyncVectorEnv, MOAsyncVectorEnv])
def test_mo_vector_envs(vector_env):
    """Both of MO-Gymnasium's vector envs, through autoresets (MOAsyncVectorEnv fails to start on
    gymnasium 1.4 with mo-gymnasium 1.3.2: the pair the dependency caps exclude)."""
    envs = vector_env([lambda: mo_gymnasium.make("MOMaze4-v0") for _ in range(3)])
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (3, 16)
    ended = np.zeros(3, dtype=bool)
    episodes = 0
    for _ in range(200):
        obs, rewards, terminated, truncated, _ = envs.step(envs.action_space.sample())
        assert rewards.shape == (3, 2) and obs.shape == (3, 16)
        # Gymnasium 1.x autoresets on the step after an episode ends, with a zero reward
        np.testing.assert_array_equal(rewards[:, 0], np.where(ended, 0.0, -1.0))
        ended = terminated | truncated
        episodes += int(ended.sum())
    assert episodes > 3
    envs.close()


VECTOR_IDS = ["MOMaze4-v0", "MODeepSeaTreasure-v0", "MOMountainCarZeroThrottle-v0", "MOCoinRun-Env1-v0"]


@pytest.mark.parametrize("vector_mode", ["sync", "async"])
@pytest.mark.parametrize("env_id", VECTOR_IDS)
def test_make_vec_batches_float32_reward_vectors_through_autoresets(env_id, vector_mode):
    """``gym.make_vec(id, N)`` (the id's vector entry point, the default mode) in both of its modes:
    rewards ``(N, reward_dim)`` ``float32``, copy i stepping exactly as a single env seeded ``seed + i``."""
    n = 3
    envs = gym.make_vec(env_id, num_envs=n, vector_mode=vector_mode, max_episode_steps=8)
    singles = [gym.make(env_id, max_episode_steps=8) for _ in range(n)]
    k = singles[0].unwrapped.reward_space.shape[0]
    obs, _ = envs.reset(seed=10)
    expected = [single.reset(seed=10 + i)[0] for i, single in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(expected))
    rng = np.random.default_rng(0)
    ended = np.zeros(n, dtype=bool)
    autoresets = 0
    for _ in range(30):
        actions = rng.integers(singles[0].action_space.n, size=n)
        obs, rewards, terminated, truncated, _ = envs.step(actions)
        assert rewards.dtype == np.float32 and rewards.shape == (n, k)
        for i, single in enumerate(singles):
            if ended[i]:  # Gymnasium's next-step autoreset: this step resets the copy, with a zero reward
                autoresets += 1
                np.testing.assert_array_equal(rewards[i], np.zeros(k, dtype=np.float32))
                single.reset()
                continue
            _, r, te, tr, _ = single.step(int(actions[i]))
            np.testing.assert_array_equal(rewards[i], r)
            assert (terminated[i], truncated[i]) == (te, tr)
        ended = terminated | truncated
    assert autoresets > 0
    envs.close()


def test_gymnasium_own_vector_envs_hold_one_float_per_copy():
    """``vectorization_mode="sync"`` picks Gymnasium's own SyncVectorEnv, whose rewards are one float per
    copy, so a vector reward cannot be stored; the default mode (the vector entry point) holds it."""
    envs = gym.make_vec("MOMaze4-v0", num_envs=2, vectorization_mode="sync")
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="sequence"):
        envs.step(np.array([0, 0]))
    assert type(gym.make_vec("MOMaze4-v0", num_envs=2)).__name__ == "GridVectorEnv"


def test_make_vec_refuses_an_unknown_vector_mode():
    with pytest.raises(ValueError, match="vector_mode"):
        gym.make_vec("MOMaze4-v0", num_envs=2, vector_mode="threads")


def test_gymnasium_vector_env_with_vector_rewards_is_not_our_contract():
    """Gymnasium's own SyncVectorEnv expects scalar rewards; MOSyncVectorEnv is the one to use."""
    env = gym.make("MOMaze4-v0")
    assert env.unwrapped.reward_space.shape == (2,)
