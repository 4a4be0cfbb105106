"""The CoinRun env layer: the thesis' cell mapping and its markers, the observation modes, and the
scalar ids' reward space as Gymnasium and MO-Gymnasium check it."""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import mo_gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence

import mo_lcs_envs
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.env import CoinRun
from mo_lcs_envs.envs.coinrun.observations import OBS_MODES

COINRUN_IDS = [i for i in mo_lcs_envs.ENV_IDS if "CoinRun" in i]


# ----------------------------------------------------------------------------------- cell and markers
def test_the_cell_is_the_one_the_box_corner_lies_in():
    """Thesis §5.3.1: x in [c, c + 1) is column c, however close to c + 1; rows count from the top."""
    env = gym.make("CoinRun-Env1-v0", sub_actions=(1, 0), max_episode_steps=1000)
    _, info = env.reset(seed=0, options={"start": (9, 2)})
    cells = [info["cell"]]
    xs = [info["agent_state"][0]]
    for _ in range(6):
        _, _, _, _, info = env.step(eng.RIGHT)
        cells.append(info["cell"])
        xs.append(info["agent_state"][0])
    assert all(cell == (9, math.floor(x)) for cell, x in zip(cells, xs, strict=True))
    assert xs[5] == pytest.approx(2.819, abs=1e-3) and cells[5] == (9, 2)  # nearer column 3, still S2
    assert cells[6] == (9, 3)


@pytest.mark.parametrize("level", ["env1", "env5"])
def test_the_markers_give_every_standing_cell_its_own_condition(level):
    """Thesis §5.3.2: without markers S2 (9, 2) and S3 (9, 3) both read '.....SSS'; with the marker T
    at (10, 3) they read '.....SST' and '.....STS', and no cell the agent stands on shares its
    condition with another free cell."""
    plain, marked = CoinRun(level, markers=False), CoinRun(level)
    layout = plain.layout
    free = [(r, c) for r, line in enumerate(layout) for c, ch in enumerate(line) if ch == eng.SKY]
    below = eng.WALL_CHARS | eng.CRATE_CHARS
    standing = [(r, c) for r, c in free if r + 1 < len(layout) and layout[r + 1][c] in below]
    assert plain.neighbors((9, 2)) == plain.neighbors((9, 3)) == ".....SSS"
    assert (marked.neighbors((9, 2)), marked.neighbors((9, 3))) == (".....SST", ".....STS")
    assert marked.neighbors((9, 1)) == "A..A.ASS"  # S1, thesis §5.3.1
    for cell in standing:
        sharing = [
            other for other in free if other != cell and marked.neighbors(other) == marked.neighbors(cell)
        ]
        assert sharing == [], (cell, sharing)
    aliased = [
        cell
        for cell in standing
        if any(o != cell and plain.neighbors(o) == plain.neighbors(cell) for o in free)
    ]
    assert (9, 2) in aliased and (9, 3) in aliased


def test_the_observation_reads_the_floored_cell_as_the_agent_moves():
    """Walking right from S2 the agent reads S2's condition until its corner crosses x = 3."""
    env = gym.make("CoinRun-Env1-v0", sub_actions=(1, 0), obs_mode="chars", max_episode_steps=1000)
    codes = env.unwrapped.symbol_codes
    s2, s3 = ([codes[ch] for ch in text] for text in (".....SST", ".....STS"))
    obs, info = env.reset(seed=0, options={"start": (9, 2)})
    seen = []
    while info["agent_state"][0] < 3.5:
        seen.append((info["agent_state"][0], obs.tolist()))
        obs, _, _, _, info = env.step(eng.RIGHT)
    assert [o for x, o in seen if x < 3] and all(o == s2 for x, o in seen if x < 3)
    assert [o for x, o in seen if x >= 3] and all(o == s3 for x, o in seen if x >= 3)


# ------------------------------------------------------------------------------------ observation modes
@pytest.mark.parametrize("env_id", ["CoinRun-Env1-v0", "MOCoinRunMultiCoin-Env5-v0"])
def test_rgb_chw_is_the_rgb_view_channel_first(env_id):
    hwc, chw = gym.make(env_id, obs_mode="rgb"), gym.make(env_id, obs_mode="rgb_chw")
    assert chw.observation_space == gym.spaces.Box(0, 255, (3, 64, 64), np.uint8)
    assert hwc.observation_space == gym.spaces.Box(0, 255, (64, 64, 3), np.uint8)
    a, _ = hwc.reset(seed=0)
    b, _ = chw.reset(seed=0)
    first = b.copy()
    for action in [eng.RIGHT, eng.RIGHT_JUMP, eng.NOTHING, eng.RIGHT, eng.RIGHT_JUMP, eng.RIGHT]:
        a, *_ = hwc.step(action)
        b, *_ = chw.step(action)
        assert chw.observation_space.contains(b) and b.flags.c_contiguous
        np.testing.assert_array_equal(b, a.transpose(2, 0, 1))
    assert not np.array_equal(b, first)  # the view follows the agent


@pytest.mark.filterwarnings("ignore:.*The reward returned by `step..` must be a float")  # vector rewards
@pytest.mark.parametrize("env_id", COINRUN_IDS)
@pytest.mark.parametrize("obs_mode", OBS_MODES)
def test_every_obs_mode_works_in_every_id(env_id, obs_mode):
    """Gymnasium's check_env, the observations of random rollouts inside the (exact) space, the same
    episodes after a seeded reset and after a pickle round trip mid-episode."""
    env = gym.make(env_id, obs_mode=obs_mode)
    check_env(env.unwrapped, skip_render_check=True)
    space = env.observation_space
    if obs_mode in ("neighbors", "neighbors_markov"):
        # 8 cells, then (markov) the eighth of the cell, the rising bit and in Multi-Coin the coins count
        extra = 0 if obs_mode == "neighbors" else 4 + 3 * ("MultiCoin" in env_id)
        assert space == gym.spaces.MultiBinary(8 * env.unwrapped.bits_per_cell + extra)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, eng.N_ACTIONS, 200).tolist()
    first = rollout(env, actions)
    assert all(space.contains(obs) and obs.shape == space.shape for obs in first)
    assert len({o.tobytes() for o in first}) > 1
    again = rollout(gym.make(env_id, obs_mode=obs_mode), actions)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    env.reset(seed=0)
    for action in actions[:5]:
        if any(env.step(action)[2:4]):
            env.reset()
    clone = pickle.loads(pickle.dumps(env))
    for action in actions[5:40]:
        a, b = env.step(action), clone.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        if a[2] or a[3]:
            np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])


def rollout(env: gym.Env, actions: list[int]) -> list[np.ndarray]:
    """The observations of ``actions`` from ``reset(seed=0)``, resetting after each episode."""
    obs, _ = env.reset(seed=0)
    seen = [obs]
    for action in actions:
        obs, _, terminated, truncated, _ = env.step(action)
        seen.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
            seen.append(obs)
    return seen


@pytest.mark.parametrize("env_id", COINRUN_IDS)
def test_neighbors_markov_is_the_neighbors_view_and_the_hidden_bits(env_id):
    plain, markov = gym.make(env_id), gym.make(env_id, obs_mode="neighbors_markov")
    n = plain.observation_space.n
    a, _ = plain.reset(seed=0)
    b, _ = markov.reset(seed=0)
    for action in np.random.default_rng(1).integers(0, eng.N_ACTIONS, 150).tolist():
        np.testing.assert_array_equal(b[:n], a)
        x = markov.unwrapped.engine.corner()[0]
        assert int("".join(str(v) for v in b[n : n + 3]), 2) == math.floor(8 * (x - math.floor(x)))
        assert b[n + 3] == (markov.unwrapped.engine.vy > 0)
        a, _, terminated, truncated, _ = plain.step(action)
        b, *_ = markov.step(action)
        if terminated or truncated:
            a, _ = plain.reset()
            b, _ = markov.reset()


def test_an_unknown_obs_mode_lists_the_accepted_ones():
    with pytest.raises(ValueError, match="rgb_chw"):
        CoinRun(obs_mode="chw")


# ------------------------------------------------------------------------------------------ reward space
@pytest.mark.parametrize("env_id", ["CoinRun-Env1-v0", "CoinRun-Env5-v0"])
def test_a_scalar_id_has_a_shape_0_reward_space_that_contains_its_float_rewards(env_id):
    env = gym.make(env_id)
    base = env.unwrapped
    assert base.reward_space == gym.spaces.Box(0.0, 1000.0, (), np.float32) and base.reward_dim == 1
    env.reset(seed=0)
    path = base.search(horizon=10, stop=lambda found: bool(found))
    rewards = [env.step(a)[1] for a in next(iter(path.values()))]
    assert all(type(r) is float for r in rewards) and rewards[-1] == 1000.0
    assert all(base.reward_space.contains(np.asarray(r, np.float32)) for r in rewards)
    assert not base.reward_space.contains(np.asarray(1000.5, np.float32))


@pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version")  # check_env on a wrapper
@pytest.mark.filterwarnings("ignore:.*Casting input x to numpy array")  # Box.contains of a float reward
@pytest.mark.parametrize("env_id", COINRUN_IDS)
def test_mo_gymnasiums_own_env_api_check_passes(env_id):
    """MO-Gymnasium's ``tests/test_envs.py::test_all_env_api`` (1.3.3), step for step: ``LinearReward``
    with its default weights, Gymnasium's ``check_env``, the reward bounds over 50 random steps and a
    pickle round trip."""
    env = mo_gymnasium.wrappers.LinearReward(mo_gymnasium.make(env_id))
    check_env(env, skip_render_check=True)
    base = env.unwrapped  # its _test_reward_bounds steps the unwrapped env: the env's own rewards
    assert base.reward_dim is not None and base.reward_space is not None
    base.reset()
    for _ in range(50):
        _, reward, terminated, truncated, _ = base.step(env.action_space.sample())
        assert base.reward_space.contains(reward), (reward, base.reward_space)
        if terminated or truncated:
            base.reset()
    copy = pickle.loads(pickle.dumps(env))
    data_equivalence(env.reset(), copy.reset())
    action = env.action_space.sample()
    data_equivalence(env.step(action), copy.step(action))
