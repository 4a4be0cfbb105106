"""The native vector envs: copy i is the single env seeded ``seed + i``, step for step, across autoresets."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mo_lcs_envs
from mo_lcs_envs.registration import COINRUN_IDS, GRID_IDS

NATIVE_IDS = sorted(GRID_IDS)


def _replay(env_id: str, n: int, seed: int, actions: np.ndarray, kwargs: dict, start=None) -> None:
    """Step ``gym.make_vec`` and ``n`` single envs side by side and compare everything they return."""
    envs = gym.make_vec(env_id, num_envs=n, **kwargs)
    assert type(envs).__name__ == "GridVectorEnv"
    singles = [gym.make(env_id, **kwargs) for _ in range(n)]
    options = None if start is None else {"start": start}
    obs, infos = envs.reset(seed=seed, options=options)
    starts = start if isinstance(start, list) else [start] * n
    for i, single in enumerate(singles):
        o, info = single.reset(seed=seed + i, options=None if starts[i] is None else {"start": starts[i]})
        np.testing.assert_array_equal(obs[i], o)
        assert infos["cell"][i] == info["cell"] and infos["neighbors"][i] == info["neighbors"]
    ended = np.zeros(n, dtype=bool)
    autoresets = 0
    for row in actions:
        obs, rewards, terminated, truncated, infos = envs.step(row)
        assert rewards.dtype == np.float32 and rewards.shape == (n, 2)
        assert envs.observation_space.contains(obs)
        for i, single in enumerate(singles):
            if ended[i]:  # next-step autoreset: the single env resets without a seed, as SyncVectorEnv does
                o, info = single.reset()
                r, te, tr = np.zeros(2, dtype=np.float32), False, False
                autoresets += 1
            else:
                o, r, te, tr, info = single.step(int(row[i]))
            np.testing.assert_array_equal(obs[i], o)
            np.testing.assert_array_equal(rewards[i], r)
            assert (bool(terminated[i]), bool(truncated[i])) == (te, tr)
            assert infos["cell"][i] == info["cell"] and infos["neighbors"][i] == info["neighbors"]
        ended = terminated | truncated
    envs.close()


@pytest.mark.parametrize("env_id", NATIVE_IDS)
def test_every_copy_follows_the_single_env_through_autoresets(env_id):
    rng = np.random.default_rng(1)
    n = 5
    actions = rng.integers(gym.make(env_id).action_space.n, size=(160, n))
    _replay(env_id, n, seed=7, actions=actions, kwargs={"max_episode_steps": 12})


@settings(max_examples=25, deadline=None)
@given(
    env_id=st.sampled_from(NATIVE_IDS),
    n=st.integers(1, 6),
    seed=st.integers(0, 2**31 - 1),
    steps=st.integers(1, 80),
    limit=st.integers(1, 60),
    obs_mode=st.sampled_from(["neighbors", "position", "index"]),
    data=st.data(),
)
def test_random_actions_and_seeds_match_the_single_envs(env_id, n, seed, steps, limit, obs_mode, data):
    n_actions = gym.make(env_id).action_space.n
    actions = np.array(data.draw(st.lists(st.lists(st.integers(0, n_actions - 1), min_size=n, max_size=n),
                                          min_size=steps, max_size=steps)))  # fmt: skip
    _replay(env_id, n, seed, actions, {"max_episode_steps": limit, "obs_mode": obs_mode})


def test_start_cells_broadcast_or_one_per_copy():
    rng = np.random.default_rng(0)
    actions = rng.integers(4, size=(40, 3))
    _replay("MOMaze4-v0", 3, 0, actions, {}, start=(3, 5))
    _replay("MOMaze4-v0", 3, 0, actions, {}, start=[(3, 5), None, (1, 1)])
    envs = gym.make_vec("MOMaze4-v0", num_envs=2)
    with pytest.raises(ValueError, match="not an open cell"):
        envs.reset(options={"start": (0, 0)})
    with pytest.raises(ValueError, match="unknown reset option"):
        envs.reset(options={"strat": (3, 5)})


def test_the_vector_api():
    envs = gym.make_vec("MODeepSeaTreasure-v0", num_envs=4, render_mode="rgb_array")
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert envs.single_observation_space == gym.make("MODeepSeaTreasure-v0").observation_space
    assert envs.observation_space.shape == (4, 2) and envs.action_space.shape == (4,)
    assert envs.reward_space == gym.make("MODeepSeaTreasure-v0").unwrapped.reward_space
    with pytest.raises(gym.error.ResetNeeded):
        envs.step(np.zeros(4, dtype=np.int64))
    envs.reset(seed=0)
    frames = envs.render()
    assert len(frames) == 4 and all(f.dtype == np.uint8 and f.ndim == 3 for f in frames)
    for bad in (np.array([0, 1, 2, 4]), np.array([0, 1, 2]), np.array([0.0, 1.0, 2.0, 3.0]), [-1, 0, 0, 0]):
        with pytest.raises(gym.error.InvalidAction):
            envs.step(bad)
    assert envs.step([0, 1, 2, 3])[1].shape == (4, 2)  # a list of ints is a batch of actions too
    envs.close()
    envs.close()  # idempotent


def test_modes_and_their_errors():
    assert type(gym.make_vec("MOMaze4-v0", 2, vector_mode="sync")).__name__ == "MOSyncVectorEnv"
    assert type(gym.make_vec("MOMountainCarZeroThrottle-v0", 2)).__name__ == "MOSyncVectorEnv"
    with pytest.raises(ValueError, match="vector_mode must be one of"):
        gym.make_vec("MOMountainCarZeroThrottle-v0", 2, vector_mode="native")
    with pytest.raises(ValueError, match="vector_mode must be one of"):
        gym.make_vec("MOMaze4-v0", 2, vector_mode="serial")
    assert set(mo_lcs_envs.ENV_IDS) >= GRID_IDS | COINRUN_IDS and not GRID_IDS & COINRUN_IDS
    assert "MOMountainCarZeroThrottle-v0" not in GRID_IDS | COINRUN_IDS


def test_mo_gymnasium_episode_statistics_wrap_the_native_env():
    from mo_gymnasium.wrappers.vector import MORecordEpisodeStatistics

    envs = MORecordEpisodeStatistics(gym.make_vec("MOMaze4-v0", num_envs=4), gamma=0.9)
    envs.reset(seed=0)
    for _ in range(200):
        *_, infos = envs.step(envs.action_space.sample())
        if "episode" in infos:
            done = infos["_episode"]
            returns = infos["episode"]["r"][done]
            assert returns.shape[1] == 2 and (returns[:, 0] < 0).all()  # [time, treasure] per episode
            break
    else:
        pytest.fail("no episode ended in 200 steps")
