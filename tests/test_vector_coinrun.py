"""The native CoinRun vector env: the batched engine step is the scalar engine bit for bit, compiled or
not; copy i of ``gym.make_vec`` is the single env seeded ``seed + i``, step for step, across autoresets;
``CoinRunRenderer.agent_views`` is ``agent_view`` pixel for pixel."""

from __future__ import annotations

import copy
import struct
from functools import cache

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mo_lcs_envs  # noqa: F401  (registers the ids)
from mo_lcs_envs.envs.coinrun import batch
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.search import DEAD, Dynamics, coin_reached
from mo_lcs_envs.maps.coinrun_levels import LEVELS
from mo_lcs_envs.registration import COINRUN_IDS, SCALAR_REWARD_IDS
from mo_lcs_envs.rendering.coinrun import CoinRunRenderer
from mo_lcs_envs.vector.coinrun import OBS_MODES, CoinRunVectorEnv

IDS = sorted(COINRUN_IDS)
SUB_ACTIONS = [(4, 5), (1, 0)]

try:
    import numba  # noqa: F401

    PATHS = [True, False]
except ImportError:  # a plain install: the numpy path only
    PATHS = [False]

# A level with lava on the way right: walking right from the start dies; the coin is above the start.
LAVA = (
    "A.........A",
    "A.........A",
    "A.........A",
    "A1........A",
    "A.........A",
    "A.........A",
    "A.........A",
    "A...^^SSSSA",
    "ASSSSSSSSSA",
)
LAVA_START = (7, 1)


@pytest.fixture(params=PATHS, ids=lambda compiled: "numba" if compiled else "numpy")
def compiled(request, monkeypatch):
    """Both paths of the batched engine: the numpy one forced by ``MO_LCS_NO_NUMBA``."""
    if not request.param:
        monkeypatch.setenv(batch.NO_NUMBA_VAR, "1")
    else:
        monkeypatch.delenv(batch.NO_NUMBA_VAR, raising=False)
    return request.param


def _bits(values) -> tuple:
    """Floats by their float32 bit patterns (so that -0.0 and 0.0 differ), the rest as they are."""
    return tuple(struct.pack("<f", v) if isinstance(v, float) else v for v in values)


# ------------------------------------------------------------------------------ the batched kernel
@pytest.mark.parametrize("noise", [None, "thesis"])
@pytest.mark.parametrize("level", sorted(LEVELS))
def test_the_batched_step_is_the_scalar_engine_bit_for_bit(level, noise, compiled):
    spec = LEVELS[level]
    dynamics = Dynamics(spec.rows, spec.goal, jump_noise=noise)
    n, rng = 5, np.random.default_rng(len(level))
    draws = [np.random.default_rng(100 + i) for i in range(n)]  # one stream per agent, used twice
    engines = [dynamics.engine(np.random.default_rng(100 + i).random) for i in range(n)]
    agents = batch.AgentBatch(dynamics, n, [g.random for g in draws], compiled=compiled)
    assert agents.compiled == compiled
    everyone = np.arange(n)
    agents.reset(everyone, *spec.start)
    for e in engines:
        e.reset(*spec.start)
    for _ in range(600):
        # held actions, so that jumps charge and fire; a budget of 1: one engine step per decision
        actions = rng.integers(0, eng.N_ACTIONS, n) if rng.random() < 0.3 else np.full(n, rng.integers(7))
        agents.decide(actions, np.ones(n, dtype=bool), np.ones(n, dtype=np.int64))
        for i, e in enumerate(engines):
            e.step(int(actions[i]))
            assert _bits(agents.engine_state(i)) == _bits(e.get_state())
            assert agents.collected_coins(i) == e.collected
            if e.done:
                e.reset(*spec.start)
                agents.reset(np.array([i]), *spec.start)
    assert [g.random() for g in draws] == [e.uniform() for e in engines]  # the same draws were taken


def test_the_batched_step_dies_on_lava_and_lands_on_crates(compiled):
    dynamics = Dynamics(LAVA)
    agents = batch.AgentBatch(dynamics, 2, compiled=compiled)
    agents.reset(np.arange(2), *LAVA_START)
    engines = [dynamics.engine(), dynamics.engine()]
    for e in engines:
        e.reset(*LAVA_START)
    for t in range(30):
        actions = np.array([eng.RIGHT, eng.RIGHT_JUMP if t % 3 else eng.NOTHING])
        agents.decide(actions, ~agents.done, np.ones(2, dtype=np.int64))
        for i, e in enumerate(engines):
            if not e.done:
                e.step(int(actions[i]))
            assert _bits(agents.engine_state(i)) == _bits(e.get_state())
    assert agents.dead[0] and engines[0].dead


@pytest.mark.skipif(PATHS == [False], reason="numba is not installed")
def test_the_compiled_kernel_computes_in_float32_only():
    """numba types every local of the kernel: none may be a float64 (a float64 intermediate rounded
    once at the end is not the scalar engine's arithmetic)."""
    import numba
    from numba import types

    fresh = numba.njit(batch.step_2018)  # not the cached one: its types are read from this compile
    arrays = (types.uint8[:, ::1], types.int64, types.float32[:, ::1], types.bool_[:, ::1])
    fresh.compile(
        (*arrays, types.uint8[:, ::1], types.int64[:, ::1], types.int64[::1], types.float32[:, ::1])
    )
    typemap = fresh.overloads[fresh.signatures[0]].type_annotation.typemap
    assert "float32" in {str(t) for t in typemap.values()}
    assert not {name: t for name, t in typemap.items() if "float64" in str(t)}


# ------------------------------------------------------------------------------ the batched view
@pytest.mark.parametrize("physics", eng.PHYSICS)
@pytest.mark.parametrize("level", ["env1", "multi_coin_env5", "jump_left_env1"])
def test_agent_views_is_agent_view_pixel_for_pixel(level, physics):
    """Agents anywhere, off the level too (the crop then stops at the image's edge and the agent's
    rectangle is clipped), on whole pixels and between them, with any coins left."""
    spec = LEVELS[level]
    rng = np.random.default_rng(3)
    e = eng.CoinRunEngine(spec.rows, physics=physics)
    e.reset(*spec.start)
    renderer = CoinRunRenderer(spec.rows, spec.markers)
    n, full = 160, e.get_state()
    xs, ys = rng.uniform(-10, e.width + 10, n), rng.uniform(-10, e.height + 10, n)
    xs[:60], ys[:60] = np.round(xs[:60] * 16) / 16, np.round(ys[:60] * 16) / 16
    left = rng.random((n, len(renderer.coins))) < 0.6
    corners, expected = np.zeros((n, 2)), []
    for i in range(n):
        coins = bytearray(full[-1])
        for k, (r, c, _) in enumerate(renderer.coins):
            if not left[i, k]:
                coins[e.index(c, e.height - 1 - r)] = 0
        ox, oy = batch.CORNER_OFFSETS[physics]
        e.set_state(
            (
                eng.f32(xs[i] + ox),
                eng.f32(ys[i] + oy),
                0.0,
                0.0,
                0.0,
                False,
                False,
                False,
                False,
                bytes(coins),
            )
        )
        corners[i] = e.corner()
        expected.append(renderer.agent_view(e))
    views = renderer.agent_views(corners, left, physics)
    assert views.shape == (n, 64, 64, 3) and views.dtype == np.uint8
    for i in range(n):
        np.testing.assert_array_equal(views[i], expected[i], err_msg=f"agent {i} at {corners[i]}")
    assert len({v.tobytes() for v in views}) > n // 2  # the views differ: the test can fail


# ------------------------------------------------------------------------------ the vector env
@cache
def coin_path(env_id: str) -> tuple[int, ...]:
    """The fewest decisions (default sub-actions) from the start to an episode-ending coin."""
    found = gym.make(env_id).unwrapped.search(stop=coin_reached)
    return tuple(min((p for o, p in found.items() if DEAD not in o), key=len))


def action_columns(env_id: str, n: int, steps: int, sub_actions, rng) -> np.ndarray:
    """``steps`` rows of ``n`` actions: copy 0 replays the coin path (and the autoreset step after it),
    copy 1 the path with one action changed per episode, the last of four or more does nothing (its
    episodes end by the time limit), the others act at random."""
    path = list(coin_path(env_id))
    if sub_actions != (4, 5):  # the path in raw engine steps: each decision is 4 steps of a, 5 of nothing
        path = [a for d in path for a in [d] * 4 + [eng.NOTHING] * 5]
    columns = rng.integers(0, eng.N_ACTIONS, (steps, n))
    if n >= 4:
        columns[:, -1] = eng.NOTHING
    for i in range(min(n, 2)):
        column: list[int] = []
        while len(column) < steps:
            episode = list(path)
            if i == 1:
                episode[rng.integers(len(episode))] = rng.integers(eng.N_ACTIONS)
            column += [*episode, eng.NOTHING]
        columns[:, i] = column[:steps]
    return columns


def replay(env_id: str, n: int, seed: int, actions: np.ndarray, kwargs: dict, start=None) -> dict:
    """Step ``gym.make_vec`` and ``n`` single envs side by side, compare everything they return, and
    count the events seen (so that a test can check that its episodes ended in every way it meant)."""
    envs = gym.make_vec(env_id, num_envs=n, **kwargs)
    assert isinstance(envs, CoinRunVectorEnv)
    template = gym.make(env_id, **kwargs)
    singles = [copy.deepcopy(template) for _ in range(n)]
    zero = 0.0 if env_id in SCALAR_REWARD_IDS else np.zeros(envs.reward_dim, dtype=np.float32)
    events = {"terminated": 0, "truncated": 0, "both": 0, "autoresets": 0, "dead": 0}
    obs, infos = envs.reset(seed=seed, options=None if start is None else {"start": start})
    starts = start if isinstance(start, list) else [start] * n
    outs = [
        s.reset(seed=seed + i, options=None if starts[i] is None else {"start": starts[i]})
        for i, s in enumerate(singles)
    ]
    _compare(obs, infos, [(o, None, False, False, info) for o, info in outs], envs)
    ended = np.zeros(n, dtype=bool)
    for row in actions:
        obs, rewards, terminated, truncated, infos = envs.step(row)
        outs = []
        for i, single in enumerate(singles):
            if ended[i]:  # next-step autoreset: the single env resets without a seed, as SyncVectorEnv does
                o, info = single.reset()
                outs.append((o, zero, False, False, info))
                events["autoresets"] += 1
            else:
                outs.append(single.step(int(row[i])))
        _compare(obs, infos, outs, envs, rewards, terminated, truncated)
        events["terminated"] += int(terminated.sum())
        events["truncated"] += int(truncated.sum())
        events["both"] += int((terminated & truncated).sum())
        events["dead"] += sum(
            bool(out[2]) and s.unwrapped.engine.dead for out, s in zip(outs, singles, strict=True)
        )
        ended = terminated | truncated
    envs.close()
    return events


def _compare(obs, infos, outs, envs, rewards=None, terminated=None, truncated=None) -> None:
    assert envs.observation_space.contains(obs)
    for i, (o, r, te, tr, info) in enumerate(outs):
        np.testing.assert_array_equal(obs[i], o)
        assert obs[i].dtype == o.dtype
        for key, value in info.items():
            assert infos[f"_{key}"][i] and infos[key][i] == value, (key, i, infos[key][i], value)
        assert set(infos) == set(info) | {f"_{key}" for key in info}
        if rewards is not None:
            np.testing.assert_array_equal(rewards[i], r)
            assert (bool(terminated[i]), bool(truncated[i])) == (te, tr)
    if rewards is not None:
        scalar = envs.reward_space.shape == ()
        assert rewards.shape == ((len(outs),) if scalar else (len(outs), envs.reward_dim))
        assert rewards.dtype == (np.float64 if scalar else np.float32)


def _mode_of(env_id: str, k: int = 0) -> str:
    return OBS_MODES[(IDS.index(env_id) + k) % len(OBS_MODES)]


@pytest.mark.parametrize("sub_actions", SUB_ACTIONS, ids=str)
@pytest.mark.parametrize("env_id", IDS)
def test_every_copy_follows_the_single_env_through_autoresets(env_id, sub_actions, compiled):
    """Every id, both sub-action splits, both engine paths; the obs modes turn with the id (the slow
    test below runs each with each)."""
    rng = np.random.default_rng(IDS.index(env_id))
    steps = 70 if sub_actions == (4, 5) else 260
    actions = action_columns(env_id, 4, steps, sub_actions, rng)
    limit = 12 if sub_actions == (4, 5) else 100
    kwargs = {"sub_actions": sub_actions, "max_episode_steps": limit, "obs_mode": _mode_of(env_id)}
    events = replay(env_id, 4, seed=7, actions=actions, kwargs=kwargs)
    assert events["terminated"] >= 2 and events["truncated"] >= 1 and events["autoresets"] >= 3


@pytest.mark.slow
@pytest.mark.parametrize("obs_mode", OBS_MODES)
@pytest.mark.parametrize("sub_actions", SUB_ACTIONS, ids=str)
@pytest.mark.parametrize("env_id", IDS)
def test_every_obs_mode_of_every_id_follows_the_single_env(env_id, sub_actions, obs_mode, compiled):
    rng = np.random.default_rng(5)
    steps = 50 if sub_actions == (4, 5) else 200
    kwargs = {
        "sub_actions": sub_actions,
        "max_episode_steps": 10 if sub_actions == (4, 5) else 90,
        "obs_mode": obs_mode,
    }
    events = replay(env_id, 4, 11, action_columns(env_id, 4, steps, sub_actions, rng), kwargs)
    assert events["terminated"] >= 1 and events["truncated"] >= 1


def test_the_time_limit_and_a_coin_on_the_same_step_both_count(compiled):
    """A decision limit equal to the coin path's length: the coin decision terminates and truncates."""
    env_id = "MOCoinRun-Env1-v0"
    path = coin_path(env_id)
    actions = action_columns(env_id, 2, 3 * (len(path) + 1), (4, 5), np.random.default_rng(0))
    events = replay(env_id, 2, 0, actions, {"max_episode_steps": len(path)})
    assert events["both"] >= 3


@pytest.mark.parametrize("obs_mode", ["neighbors", "rgb"])
def test_the_engine_step_limit_truncates_inside_a_decision(obs_mode, compiled):
    actions = np.random.default_rng(2).integers(0, eng.N_ACTIONS, (40, 3))
    events = replay(
        "MOCoinRunMultiCoin-Env5-v0", 3, 1, actions, {"max_engine_steps": 31, "obs_mode": obs_mode}
    )
    assert events["truncated"] >= 6


@pytest.mark.parametrize("env_id", ["CoinRun-Env1-v0", "MOCoinRunStepVsReward-Env1-v0"])
def test_death_on_lava_ends_the_copy_as_the_single_env(env_id, compiled):
    rng = np.random.default_rng(6)
    actions = rng.choice([eng.RIGHT, eng.RIGHT, eng.JUMP, eng.NOTHING], (40, 4))
    kwargs = {"level": list(LAVA), "start": LAVA_START, "obs_mode": "chars"}
    events = replay(env_id, 4, 3, actions, kwargs)
    assert events["dead"] >= 4 and events["terminated"] > events["dead"]  # deaths and coins


@pytest.mark.parametrize(
    "physics,noise", [("coinrun2018", "thesis"), ("procgen", None), ("procgen", "thesis")]
)
def test_jump_noise_and_procgen_physics_follow_the_single_env(physics, noise, compiled):
    """Jump noise draws from each copy's own generator as the single env draws from its np_random;
    procgen's physics steps one scalar engine per copy."""
    env_id = "MOCoinRunStepVsReward-Env5-v0"
    rng = np.random.default_rng(4)
    actions = np.where(rng.random((90, 4)) < 0.5, eng.RIGHT_JUMP, rng.integers(0, eng.N_ACTIONS, (90, 4)))
    kwargs = {"physics": physics, "jump_noise": noise, "obs_mode": "state", "max_episode_steps": 15}
    events = replay(env_id, 4, 21, actions, kwargs)
    assert events["autoresets"] >= 4


def test_start_cells_broadcast_or_one_per_copy(compiled):
    actions = np.random.default_rng(0).integers(0, eng.N_ACTIONS, (30, 3))
    replay("MOCoinRun-Env5-v0", 3, 0, actions, {"obs_mode": "neighbors"}, start=(9, 3))
    replay("MOCoinRun-Env5-v0", 3, 0, actions, {"obs_mode": "rgb"}, start=[(9, 3), None, (3, 5)])
    envs = gym.make_vec("MOCoinRun-Env5-v0", num_envs=2)
    with pytest.raises(ValueError, match=r"not a free '\.' cell"):
        envs.reset(options={"start": (10, 0)})
    with pytest.raises(ValueError, match="outside"):
        envs.reset(options={"start": [(9, 3), (40, 3)]})
    with pytest.raises(ValueError, match="unknown reset option"):
        envs.reset(options={"strat": (9, 3)})


@settings(max_examples=20, deadline=None)
@given(
    env_id=st.sampled_from(IDS),
    n=st.integers(1, 5),
    seed=st.integers(0, 2**31 - 1),
    sub_actions=st.sampled_from(SUB_ACTIONS),
    steps=st.integers(1, 60),
    limit=st.integers(1, 40),
    obs_mode=st.sampled_from(OBS_MODES),
    numpy_path=st.booleans(),
    data=st.data(),
)
def test_random_actions_and_seeds_match_the_single_envs(env_id, n, seed, sub_actions, steps, limit, obs_mode,
                                                        numpy_path, data):  # fmt: skip
    actions = np.array(data.draw(st.lists(st.lists(st.integers(0, eng.N_ACTIONS - 1), min_size=n, max_size=n),
                                          min_size=steps, max_size=steps)))  # fmt: skip
    kwargs = {"sub_actions": sub_actions, "max_episode_steps": limit, "obs_mode": obs_mode}
    with pytest.MonkeyPatch.context() as mp:
        if numpy_path or PATHS == [False]:
            mp.setenv(batch.NO_NUMBA_VAR, "1")
        else:
            mp.delenv(batch.NO_NUMBA_VAR, raising=False)
        replay(env_id, n, seed, actions, kwargs)


def test_the_vector_api(compiled):
    envs = gym.make_vec("MOCoinRunJumpLeft-Env1-v0", num_envs=3, obs_mode="rgb_chw", render_mode="rgb_array")
    single = gym.make("MOCoinRunJumpLeft-Env1-v0", obs_mode="rgb_chw", render_mode="rgb_array")
    assert envs.compiled == compiled
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert envs.single_observation_space == single.observation_space
    assert envs.observation_space.shape == (3, 3, 64, 64) and envs.action_space.shape == (3,)
    assert envs.reward_space == single.unwrapped.reward_space and envs.reward_dim == 2
    with pytest.raises(gym.error.ResetNeeded):
        envs.step(np.zeros(3, dtype=np.int64))
    envs.reset(seed=0)
    single.reset(seed=0)
    frames = envs.render()
    assert len(frames) == 3 and all(np.array_equal(f, single.render()) for f in frames)
    for bad in (np.array([0, 1, 7]), np.array([0, 1]), np.array([0.0, 1.0, 2.0]), [-1, 0, 0]):
        with pytest.raises(gym.error.InvalidAction):
            envs.step(bad)
    envs.step([eng.RIGHT, eng.RIGHT, eng.NOTHING])
    single.step(eng.RIGHT)
    assert np.array_equal(envs.render()[0], single.render())
    assert not np.array_equal(envs.render()[0], envs.render()[2])
    envs.close()
    envs.close()  # idempotent


def test_native_is_the_default_and_the_modes_it_lacks_say_so(monkeypatch):
    assert type(gym.make_vec("MOCoinRun-Env1-v0", 2)).__name__ == "CoinRunVectorEnv"
    assert type(gym.make_vec("CoinRun-Env5-v0", 2, obs_mode="rgb")).__name__ == "CoinRunVectorEnv"
    assert type(gym.make_vec("MOCoinRun-Env1-v0", 2, vector_mode="sync")).__name__ == "MOSyncVectorEnv"
    assert type(gym.make_vec("CoinRun-Env1-v0", 2, vector_mode="sync")).__name__ == "SyncVectorEnv"
    with pytest.raises(
        ValueError, match=r"for MOCoinRun-Env1-v0 with obs_mode='pixels' \(the native CoinRun env computes"
    ):
        gym.make_vec("MOCoinRun-Env1-v0", 2, vector_mode="native", obs_mode="pixels")
    # an obs_mode of the single env that the native one does not compute runs MOSyncVectorEnv
    monkeypatch.setattr("mo_lcs_envs.vector.coinrun.OBS_MODES", ("neighbors",))
    assert type(gym.make_vec("MOCoinRun-Env1-v0", 2, obs_mode="state")).__name__ == "MOSyncVectorEnv"
    with pytest.raises(ValueError, match="has no native vector env"):
        CoinRunVectorEnv("MOCoinRun-Env1-v0", 2, obs_mode="state")


def test_mo_gymnasium_episode_statistics_wrap_the_native_env():
    from mo_gymnasium.wrappers.vector import MORecordEpisodeStatistics

    envs = MORecordEpisodeStatistics(
        gym.make_vec("MOCoinRun-Env1-v0", num_envs=4, max_episode_steps=5), gamma=0.9
    )
    envs.reset(seed=0)
    for _ in range(12):
        *_, infos = envs.step(np.full(4, eng.RIGHT_JUMP))
        if "episode" in infos:
            returns = infos["episode"]["r"][infos["_episode"]]
            assert returns.shape == (4, 2) and (returns[:, 0] > 0).all()  # the right-jump bonus
            break
    else:
        pytest.fail("no episode ended in 12 steps")
