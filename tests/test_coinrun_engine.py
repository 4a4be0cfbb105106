"""CoinRun engine fidelity, written from the description of the 2018 engine in docs/coinrun.md, with hand
traces."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from helpers import count_front_searches

import mo_lcs_envs
from mo_lcs_envs.envs.coinrun import SearchBudgetExceeded
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.env import CoinRun, CoinRunBase, MOCoinRun

FLAT = (
    "A........A",
    "A........A",
    "A........A",
    "A........A",
    "A........A",
    "A........A",
    "A........A",
    "A.......1A",
    "AAAAAAAAAA",
)


def engine(rows=FLAT, start=(7, 1), **kwargs) -> eng.CoinRunEngine:
    e = eng.CoinRunEngine(rows, **kwargs)
    e.reset(*start)
    return e


def f32(v: float) -> float:
    return float(np.float32(v))


def test_holding_jump_never_leaves_the_ground():
    e = engine()
    for _ in range(200):
        e.step(eng.JUMP)
        assert e.y == 1.0 and e.vy == 0.0
    assert e.spring == eng.MAX_JUMP


def test_jump_then_release_rises_1_5_then_1_3_and_6_4_in_all():
    e = engine()
    e.step(eng.JUMP)
    assert e.spring == 0.375
    e.step(eng.NOTHING)  # released: the jump fires
    assert e.y == 2.5 and e.vy == 1.5
    e.step(eng.NOTHING)
    assert e.y == pytest.approx(3.8, abs=1e-6) and e.vy == f32(f32(1.5) - f32(0.2))
    top = max(_heights(e, 20))
    assert top == pytest.approx(1.0 + 6.4, abs=1e-5)


def _heights(e, n):
    out = []
    for _ in range(n):
        e.step(eng.NOTHING)
        out.append(e.y)
    return out


def test_walking_right_from_rest_gives_vx_0_1_0_18_0_244():
    e = engine()
    e.step(eng.NOTHING)  # settle
    speeds = []
    for _ in range(3):
        e.step(eng.RIGHT)
        speeds.append(e.vx)
    assert speeds == [f32(0.1), f32(f32(f32(0.8) * f32(0.1)) + f32(0.1)), speeds[2]]
    assert speeds[2] == pytest.approx(0.244, abs=1e-6)
    assert all(v == f32(v) for v in speeds)  # float32 state


def test_right_jump_from_standstill_rises_vertically():
    e = engine()
    for _ in range(4):
        e.step(eng.RIGHT_JUMP)
        assert e.vx == 0.0  # charging blocks acceleration
    e.step(eng.NOTHING)
    assert e.x == 1.0 and e.y == 2.5


CRATES = (
    "A.......A",
    "A.......A",
    "A.......A",
    "A...#...A",
    "A1.....1A",
    "AAAAAAAAA",
)


def test_crates_never_block_sideways():
    e = engine(CRATES, start=(3, 1))
    e.y = 2.0  # feet in the crate row, as after a drop
    e.x = 2.0
    for _ in range(20):
        e.step(eng.RIGHT)
        if e.x > 5:
            break
    assert e.x > 5


def test_crates_hold_from_above_and_down_drops_through():
    rows = ("A.......A", "A.......A", "A...#...A", "A.......A", "A.......A", "A1......A", "AAAAAAAAA")
    e = engine(rows, start=(1, 4))
    for _ in range(10):
        e.step(eng.NOTHING)
    assert e.y == 5.0 and e.vy == 0.0  # standing on the crate (row 2 is y = 4)
    e.step(eng.DOWN)
    assert e.y < 5.0
    for _ in range(10):
        e.step(eng.NOTHING)
    assert e.y == 1.0  # fell through to the ground


def test_lava_kills():
    rows = ("A.....A", "A.....A", "A..^..A", "AAAAA1A")
    e = engine(rows, start=(1, 1))
    for _ in range(30):
        e.step(eng.RIGHT)
        if e.done:
            break
    assert e.dead and e.done


def test_timeout_truncates_at_exactly_max_engine_steps():
    env = CoinRun(FLAT, start=(7, 1), sub_actions=(1, 0), max_engine_steps=37)
    env.reset(seed=0)
    decisions = 0
    while True:
        _, _, terminated, truncated, info = env.step(eng.NOTHING)
        decisions += 1
        assert not terminated and decisions <= 37
        if truncated:
            break
    assert decisions == 37 and info["engine_steps"] == 37
    env = CoinRun(FLAT, start=(7, 1), sub_actions=(4, 5), max_engine_steps=40)
    env.reset(seed=0)
    steps = [env.step(0)[-1]["engine_steps"] for _ in range(5)]
    assert steps == [9, 18, 27, 36, 40]


def test_procgen_jumps_immediately_and_rejumps_while_held():
    e = engine(physics="procgen")
    y0 = e.y
    e.step(eng.JUMP)
    assert e.y > y0 and e.vy > 0
    landed_and_left = 0
    was_low = False
    for _ in range(60):
        e.step(eng.JUMP)
        if abs(e.y - y0) < 1e-4:
            was_low = True
        elif was_low and e.y > y0:
            landed_and_left += 1
            was_low = False
    assert landed_and_left >= 2


def test_jump_noise_uses_np_random_only():
    a = CoinRun("env1", jump_noise="thesis")
    b = CoinRun("env1", jump_noise="thesis")
    a.reset(seed=5)
    b.reset(seed=5)
    ra = [a.step(3)[-1]["agent_state"] for _ in range(5)]
    rb = [b.step(3)[-1]["agent_state"] for _ in range(5)]
    assert ra == rb
    plain = CoinRun("env1")
    plain.reset(seed=5)
    assert ra != [plain.step(3)[-1]["agent_state"] for _ in range(5)]


@pytest.mark.parametrize(("level", "expected"), [("env1", 7), ("env5", 6)])
def test_default_sub_actions_give_6_or_7_decisions(level, expected):
    """Thesis §5.4.2: the shortest solution is 6-7 main steps; BFS over decisions finds it."""
    assert CoinRun(level).sub_actions == (4, 5)
    assert CoinRun(level).shortest_decisions(horizon=12) == expected


def test_4_5_is_the_only_split_of_9_giving_6_or_7_in_both():
    good = []
    for n1 in range(1, 9):
        counts = [
            CoinRun(lvl, sub_actions=(n1, 9 - n1)).shortest_decisions(horizon=10) for lvl in ("env1", "env5")
        ]
        if all(c in (6, 7) for c in counts):
            good.append(n1)
    assert good == [4]


@pytest.mark.parametrize("env_id", ["MOCoinRunStepVsReward-Env1-v0", "MOCoinRunStepVsReward-Env5-v0"])
def test_step_vs_reward_front_is_the_thesis_two_points(env_id):
    front = gym.make(env_id).unwrapped.pareto_front(1.0)
    assert front.shape == (2, 2)
    (v0, t0), (v1, t1) = front
    assert (v0, t0) == (30.0, -1.0)  # coin 2 in 1 decision
    assert v1 == 60.0 and -t1 in (6, 7)  # coin 1 in "about 6" decisions


def test_front_with_discount():
    env = gym.make("MOCoinRunStepVsReward-Env5-v0").unwrapped
    front = env.pareto_front(0.9)
    assert front[0].tolist() == pytest.approx([30.0, -1.0])
    assert front[1].tolist() == pytest.approx([60.0 * 0.9**5, -(1 - 0.9**6) / 0.1])


@pytest.mark.parametrize("env_id", ["MOCoinRunJumpLeft-Env1-v0", "MOCoinRunJumpLeft-Env5-v0"])
def test_jump_left_front(env_id):
    """Jump Left (values swapped): the near coin 1 (30) in 8 decisions, coin 2 (60) on the left in 11."""
    front = gym.make(env_id).unwrapped.pareto_front(1.0)
    assert front.tolist() == [[30.0, -8.0], [60.0, -11.0]]


def test_multi_coin_env5_front():
    """Multi-Coin Env5 at gamma 1: 3 coins in 8 decisions, 4 in 10, all 5 in 12 (the goal ends it)."""
    front = gym.make("MOCoinRunMultiCoin-Env5-v0").unwrapped.pareto_front(1.0)
    assert front.tolist() == [[3.0, -8.0], [4.0, -10.0], [5.0, -12.0]]


# Multi-Coin Env1 (Fig 5.51 with the ceiling cell (5, 4) a crate): the three routes of its front, as
# decisions. Up through the crate and along the ceiling: coins (4, 4), (4, 7) and the goal (6, 9).
UP_AND_ALONG = [eng.RIGHT, eng.RIGHT, eng.JUMP, eng.NOTHING, eng.RIGHT, eng.RIGHT, eng.RIGHT]
# first a jump at the start for coin (7, 1)
FIRST_7_1 = [eng.JUMP, eng.NOTHING, *UP_AND_ALONG]
# and on the ceiling a walk left to coin (4, 1) and back
ALL_FIVE = [*FIRST_7_1[:5], eng.LEFT, eng.LEFT, *[eng.RIGHT] * 4, eng.NOTHING]


def test_multi_coin_env1_front_trades_coins_against_decisions():
    """Every coin is reachable with the default decisions, and the front has Fig 5.53's three points."""
    env = gym.make("MOCoinRunMultiCoin-Env1-v0").unwrapped
    assert env.sub_actions == (4, 5) and env.layout[5] == "ASSS%SSS..A"
    assert env.pareto_front(1.0).tolist() == [[3.0, -7.0], [4.0, -9.0], [5.0, -12.0]]


@pytest.mark.parametrize(
    ("actions", "coins"),
    [
        (UP_AND_ALONG, {(4, 4), (4, 7), (6, 9)}),
        (FIRST_7_1, {(7, 1), (4, 4), (4, 7), (6, 9)}),
        (ALL_FIVE, {(7, 1), (4, 1), (4, 4), (4, 7), (6, 9)}),
    ],
)
def test_a_scripted_decision_sequence_reaches_each_multi_coin_env1_front_point(actions, coins):
    env = gym.make("MOCoinRunMultiCoin-Env1-v0")
    env.reset(seed=0)
    total = np.zeros(2)
    for t, action in enumerate(actions):
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        assert not truncated and terminated == (t == len(actions) - 1)
    left = {(r, c) for r, c, _ in env.unwrapped.engine.coins_left()}
    assert info["coins_collected"] == len(coins) and left == set(env.unwrapped.coin_cells) - coins
    assert total.tolist() in env.unwrapped.pareto_front(1.0).tolist()
    assert total.tolist() == [len(coins), -len(actions)]


def test_search_refuses_to_answer_over_budget():
    env = gym.make("MOCoinRunJumpBlock-Block4-v0").unwrapped
    with pytest.raises(RuntimeError, match="more than 1,000 states"):
        env.pareto_front(1.0, max_states=1000)
    with pytest.raises(ValueError, match="max_states"):
        env.search(max_states=0)


def test_action_bias_has_no_front():
    env = gym.make("MOCoinRun-Env1-v0").unwrapped
    with pytest.raises(ValueError, match="pareto_front"):
        env.pareto_front()
    assert not env.has_pareto_front(0.9)
    assert not gym.make("CoinRun-Env1-v0").unwrapped.has_pareto_front()
    multi = gym.make("MOCoinRunMultiCoin-Env5-v0").unwrapped
    assert multi.has_pareto_front(1.0) and not multi.has_pareto_front(0.9)
    assert gym.make("MOCoinRunStepVsReward-Env1-v0").unwrapped.has_pareto_front(0.9)


def test_pareto_front_is_searched_once_per_env(monkeypatch):
    env = gym.make("MOCoinRunStepVsReward-Env5-v0").unwrapped
    first = env.pareto_front(0.9)
    calls = count_front_searches(monkeypatch, env)
    again = env.pareto_front(0.9)
    np.testing.assert_array_equal(again, first)
    assert calls == []  # answered from the memo
    again[0, 0] = -1.0  # a copy: the caller cannot corrupt the memo
    np.testing.assert_array_equal(env.pareto_front(0.9), first)
    env.pareto_front(1.0)
    assert len(calls) == 1  # another gamma is another search


def test_a_front_over_budget_is_refused_again_without_a_search(monkeypatch):
    env = gym.make("MOCoinRunStepVsReward-Env1-v0").unwrapped
    with pytest.raises(SearchBudgetExceeded, match="more than 10 states"):
        env.pareto_front(0.9, max_states=10)
    monkeypatch.setattr(env, "search", lambda *a, **k: pytest.fail("searched again"))
    with pytest.raises(SearchBudgetExceeded, match="more than 10 states"):
        env.pareto_front(0.9, max_states=10)


def test_neighbors_is_24_bits_in_env1_env5_and_shared_by_pairs():
    import mo_lcs_envs

    for a, b in mo_lcs_envs.GENERALIZATION_PAIRS:
        assert gym.make(a).observation_space == gym.make(b).observation_space
    assert gym.make("CoinRun-Env1-v0").observation_space.n == 24
    assert gym.make("MOCoinRunStepVsReward-Env1-v0").observation_space.n == 32


def test_markers_change_only_the_view():
    with_m, without = CoinRun("env1"), CoinRun("env1", markers=False)
    with_m.reset(seed=0)
    without.reset(seed=0)
    for a in [1, 4, 0, 4, 1, 4, 1, 0]:
        sa, sb = with_m.step(a), without.step(a)
        assert sa[-1] == sb[-1]
    assert with_m.observed_layout[6][6] == "N" and with_m.layout[6][6] == "%"


def test_info_keys_and_start_option():
    env = gym.make("MOCoinRun-Env1-v0")
    _, info = env.reset(seed=0, options={"start": (5, 3)})
    assert set(info) >= {"agent_state", "engine_steps", "cell", "coins_collected"}
    assert info["cell"] == (5, 3) and info["agent_state"] == (3.0, 5.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="free"):
        env.reset(options={"start": (10, 1)})


@pytest.mark.parametrize(
    ("level", "start", "match"),
    [
        (["A..A", "A.1AA", "AAAA"], (0, 1), "ragged"),
        (["A..A", "A.1X", "AAAA"], (0, 1), "unknown"),
        (["...A", "A.1A", "AAAA"], (0, 1), "border"),
        (["A..A", "A.1A", "AAAA"], (2, 1), "free"),
        (["A..A", "A..A", "AAAA"], (0, 1), "no coin"),
        (["A.AA1A", "A.AA.A", "AAAAAA"], (1, 1), "walls enclose every coin"),
        # open to the start, but 8 cells above it: higher than a jump, proved by the exhaustive search
        (["A1A", *["A.A"] * 8, "AAA"], (8, 1), "every reachable state was searched"),
        # walled off in a 40-wide level: the flood fill proves it without searching the dynamics
        (
            ["A" + "." * 38 + "A"] * 2
            + ["A" * 30 + ".AAA" + "." * 5 + "A", "A" * 30 + ".A1A" + "." * 5 + "A"]
            + ["A" * 30 + ".AAA" + "." * 5 + "A"]
            + ["A" + "." * 38 + "A"] * 5
            + ["A" * 40],
            (9, 1),
            "walls enclose every coin",
        ),
    ],
)
def test_bad_levels_raise_value_error(level, start, match):
    with pytest.raises(ValueError, match=match):
        CoinRun(level, start=start)


@pytest.mark.parametrize("env_id", ["MOCoinRunJumpLeft-Env1-v0", "MOCoinRunJumpLeft-Env5-v0"])
def test_a_thesis_level_its_changed_dynamics_cannot_solve_is_a_value_error(env_id):
    """procgen's 1 x 1.157 box cannot leave Jump Left's one-cell tunnel: the episode could never end on a
    coin, so making the env says so (the level's own dynamics are fine, and other levels take procgen)."""
    with pytest.raises(ValueError, match=r"no coin reachable .* physics='procgen'"):
        gym.make(env_id, physics="procgen")
    gym.make(env_id)
    gym.make("MOCoinRunJumpBlock-Block4-v0", physics="procgen")


def test_the_reachability_search_runs_only_when_a_thesis_level_changes_start_or_dynamics(monkeypatch):
    calls = []
    monkeypatch.setattr(CoinRunBase, "_check_reachable", lambda self, budget: calls.append(budget))
    for env_id in mo_lcs_envs.ENV_IDS:
        if "CoinRun" in env_id:
            gym.make(env_id)
    gym.make("CoinRun-Env1-v0", start=(9, 1))  # the level's own start
    gym.make("CoinRun-Env1-v0", max_engine_steps=20)  # a time limit, not a change of dynamics
    gym.make("CoinRun-Env1-v0", jump_noise="thesis")  # a noisy search proves nothing
    assert calls == []
    gym.make("CoinRun-Env1-v0", sub_actions=(2, 3))
    gym.make("CoinRun-Env1-v0", physics="procgen")
    assert len(calls) == 2


@pytest.mark.parametrize(
    "kwargs",
    [
        {"sub_actions": (0, 9)},
        {"sub_actions": (4,)},
        {"max_engine_steps": 0},
        {"physics": "box2d"},
        {"jump_noise": "gaussian"},
        {"obs_mode": "pixels"},
        {"level": "env9"},
        {"markers": "yes"},
    ],
)
def test_bad_kwargs_raise_value_error(kwargs):
    with pytest.raises(ValueError):
        CoinRun(**kwargs)
    with pytest.raises(ValueError):
        MOCoinRun(task="nope")


def test_invalid_actions_raise():
    env = gym.make("CoinRun-Env1-v0")
    env.reset(seed=0)
    for bad in (7, -1, 2.5, True, "1"):
        with pytest.raises(gym.error.InvalidAction):
            env.step(bad)
    env.step(np.int64(3))


@pytest.mark.parametrize("mode", ["chars", "state", "rgb"])
def test_other_observation_modes(mode):
    env = gym.make("MOCoinRun-Env5-v0", obs_mode=mode)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    for a in [4, 1, 4, 4, 1]:
        obs = env.step(a)[0]
        assert env.observation_space.contains(obs)
    if mode == "rgb":
        assert obs.shape == (64, 64, 3)


# --- physics="procgen": traces checked bit for bit against procgen 0.10.7's compiled CoinRun -------------
# (its agent state read with get_state() after each step, on procgen level 0, whose start is open ground
# with a wall at column 5; the constants are those of coinrun.cpp / basic-abstract-game.cpp, docs/coinrun.md)
PG_FLAT = tuple(["A" + "." * 12 + "A"] * 9 + ["A" + "." * 4 + "A" + "." * 7 + "A", "A" * 14])


def pg_engine() -> eng.CoinRunEngine:
    e = eng.CoinRunEngine(PG_FLAT, physics="procgen")
    e.reset(len(PG_FLAT) - 2, 1)
    return e


def pg_trace(actions) -> list[tuple[float, float, float, float]]:
    e = pg_engine()
    out = []
    for a in actions:
        e.step(a)
        out.append((e.x, e.y, e.vx, e.vy))
    return out


def test_procgen_spawn_is_the_box_centre_on_the_floor():
    e = pg_engine()
    assert (e.x, e.y) == (1.5, f32(1.0 + f32(0.5787)))  # agent->rx = 0.5, agent->ry = 0.5787
    assert f32(2 * f32(0.5787)) == eng.PROCGEN_HEIGHT


def test_procgen_walking_mixes_velocity_and_stops_flush_at_a_wall():
    t = pg_trace([eng.RIGHT] * 8 + [eng.NOTHING] * 4)
    vx = [v for _, _, v, _ in t]
    # on support: vx = 0.8 vx + 0.1 dx, zeroed below 0.1 (mixrate 0.2, maxspeed 0.5)
    assert vx[:4] == [f32(0.1), f32(0.18000000715255737), f32(0.24400001764297485), f32(0.29520002007484436)]
    assert [x for x, *_ in t[:3]] == [
        f32(1.5999999046325684),
        f32(1.7799997329711914),
        f32(2.0239996910095215),
    ]
    # the wall at column 5: the blocked sub-step snaps the box flush (x = 4.5), and vx is scaled by the
    # share of unblocked sub-steps (1 of 4 here), then friction zeroes it
    assert t[9][0] == f32(4.434749126434326) and t[10][0] == 4.5
    assert t[10][2] == f32(0.05326258763670921) and t[11][2] == 0.0
    assert all(y == f32(1.578700065612793) for _, y, _, _ in t)


def test_procgen_jump_fires_at_once_rises_6_4_and_lands_exactly():
    t = pg_trace([eng.JUMP] + [eng.NOTHING] * 16)
    vy = [v for *_, v in t]
    assert vy[0] == 1.5 and vy[1] == f32(1.2999999523162842) and vy[7] == f32(0.09999994933605194)
    assert max(y for _, y, _, _ in t) == f32(7.978700637817383)
    assert t[14][1] == f32(3.078700065612793)
    assert t[15][1:] == (f32(1.578700065612793), 0.0, -1.5)  # lands on the floor exactly at full speed
    assert t[16][3] == 0.0  # the next step is blocked in every sub-step: vy * 0
    assert pg_trace([eng.JUMP] * 17) == t  # holding jump in the air is no jump


def test_procgen_air_control_is_0_97_vx_plus_0_015_dx():
    t = pg_trace([eng.RIGHT_JUMP] * 3 + [eng.RIGHT] * 2)
    assert [v for _, _, v, _ in t] == [
        f32(0.1),  # take-off step: ground mixing
        f32(0.1120000034570694),
        f32(0.12364000827074051),
        f32(0.134930819272995),
        f32(0.14588290452957153),
    ]
    assert t[2][0] == f32(1.8356400728225708)


def test_procgen_down_on_the_ground_stays():
    assert pg_trace([eng.DOWN] * 3) == [(1.5, f32(1.578700065612793), 0.0, 0.0)] * 3


def test_procgen_crates_are_one_way_platforms():
    rows = ("A......A", "A......A", "A......A", "A..%...A", "A......A", "AAAAAAAA")
    e = eng.CoinRunEngine(rows, physics="procgen")
    e.reset(4, 3)  # under the crate: a jump goes through it and lands on it
    e.step(eng.JUMP)
    for _ in range(40):
        e.step(eng.NOTHING)
    assert e.y == f32(2.5 + eng.PG_CRATE_RSUM_Y) and e.vy == 0.0 and e.on_crate
    e.step(eng.NOTHING)
    assert e.supported
    for _ in range(10):  # down drops through it
        e.step(eng.DOWN)
    assert e.y == f32(1.0 + eng.PG_RY)


def test_procgen_trace_regression():
    """20 000 random steps per level gave this trace when the fast path was written (docs/coinrun.md);
    a shorter run keeps the test fast."""
    import hashlib
    import struct

    from mo_lcs_envs.maps.coinrun_levels import LEVELS

    h = hashlib.sha256()
    for level in LEVELS.values():
        e = eng.CoinRunEngine(level.rows, physics="procgen")
        e.reset(*level.start)
        for a in np.random.default_rng(1).integers(0, 7, 2000).tolist():
            e.step(a)
            h.update(struct.pack("<4f??", e.x, e.y, e.vx, e.vy, e.done, e.on_crate))
            if e.done:
                e.reset(*level.start)
    assert h.hexdigest() == PG_TRACE_SHA256


PG_TRACE_SHA256 = "cf8e9ccf6d5241ad136a9861a9a3030c911c67b2843a2771c048e9e662cd6dc1"


@pytest.mark.parametrize("env_id", ["MOCoinRunMultiCoin-Env1-v0", "MOCoinRunMultiCoin-Env5-v0"])
def test_observation_reads_the_coins_left_whatever_earlier_episodes_collected(env_id):
    # Two episodes can collect the same number of coins but different ones: a cache of the view keyed
    # by the count alone would return an earlier episode's view of a cell.
    env = gym.make(env_id, obs_mode="chars")
    game = env.unwrapped
    rng = np.random.default_rng(0)
    free = [(r, c) for r, line in enumerate(game.observed_layout) for c, ch in enumerate(line) if ch == "."]
    checked = 0
    for _ in range(80):
        obs, _ = env.reset(options={"start": free[rng.integers(len(free))]})
        for _ in range(10):
            assert list(obs) == [game.symbol_codes[ch] for ch in game.neighbors()]
            checked += 1
            obs, _, terminated, truncated, _ = env.step(int(rng.integers(game.action_space.n)))
            if terminated or truncated:
                break
    assert checked > 200


def test_a_coin_touched_diagonally_counts_as_reachable():
    # the engine touches the 2 x 2 cells from the box's corner: the up-right diagonal cell is collected
    env = CoinRun(["AAAAA", "AAA1A", "A..AA", "AAAAA"], start=(2, 2))
    env.reset(seed=0)
    _, reward, terminated, _, _ = env.step(0)
    assert terminated and reward > 0


def test_the_front_cache_follows_a_changed_time_limit():
    env = gym.make("MOCoinRunStepVsReward-Env1-v0").unwrapped
    assert len(env.pareto_front(1.0)) == 2  # near coin in 1 decision, far coin in 7
    env.max_episode_steps = 1
    np.testing.assert_array_equal(env.pareto_front(1.0), [[30.0, -1.0]])


def test_envs_with_the_same_dynamics_share_one_front_search(monkeypatch):
    """A benchmark makes a fresh env for every seed: the front is searched once per process."""
    first = gym.make("MOCoinRunStepVsReward-Env5-v0").unwrapped
    calls = count_front_searches(monkeypatch, first)
    front = first.pareto_front(0.9)
    np.testing.assert_array_equal(
        gym.make("MOCoinRunStepVsReward-Env5-v0").unwrapped.pareto_front(0.9), front
    )
    assert len(calls) == 1
    # other dynamics, another search: another level, other coin values, other sub-actions, jump noise
    gym.make("MOCoinRunStepVsReward-Env1-v0").unwrapped.pareto_front(0.9)
    gym.make("MOCoinRunStepVsReward-Env5-v0", coin_values={"1": 60.0, "2": 10.0}).unwrapped.pareto_front(0.9)
    gym.make("MOCoinRunStepVsReward-Env5-v0", sub_actions=(3, 5)).unwrapped.pareto_front(0.9)
    noisy = gym.make("MOCoinRunStepVsReward-Env5-v0", jump_noise="thesis").unwrapped
    noisy.reset(seed=0)
    noisy.pareto_front(0.9)
    assert len(calls) == 5


def test_a_search_that_reaches_its_horizon_is_complete_whatever_it_visited():
    """The budget is checked only while depths are left: the 3-decision search visits more than 10
    states in its last depth and is still complete; the 4-decision one would go on, so it raises."""
    env = gym.make("MOCoinRun-Env1-v0").unwrapped
    assert env.search(horizon=3, max_states=10) == env.search(horizon=3)
    with pytest.raises(SearchBudgetExceeded) as error:
        env.search(horizon=4, max_states=10)
    # what it had searched completely goes with the error, for a caller that can use a partial answer
    assert error.value.depth == 3 and error.value.found == env.search(horizon=3)


# Raw engine steps walking right along Env1's platform into the coin (6, 9), from (6, 5): info["agent_state"]
# after each step. The coin is touched in the first half-step of the last step, and the step goes on.
COIN_STEP_TRACE = [
    (5.0, 4.0, 0.10000000149011612, 0.0),
    (5.100000381469727, 4.0, 0.18000000715255737, 0.0),
    (5.280000686645508, 4.0, 0.24400001764297485, 0.0),
    (5.524001121520996, 4.0, 0.29520002007484436, 0.0),
    (5.819201469421387, 4.0, 0.3361600339412689, 0.0),
    (6.155361175537109, 4.0, 0.3689280152320862, 0.0),
    (6.524289131164551, 4.0, 0.39514240622520447, 0.0),
    (6.919431686401367, 4.0, 0.4161139130592346, 0.0),
    (7.335545539855957, 4.0, 0.4328911304473877, 0.0),
    (7.768436431884766, 4.0, 0.44631290435791016, 0.0),
    (8.214749336242676, 4.0, 0.4570503234863281, 0.0),
    (8.671799659729004, 4.0, 0.46564024686813354, 0.0),
]


def test_the_coin_step_completes_the_move():
    """coinrun.cpp's half-step loop stops only at zero velocity: a coin touched in the first half-step
    ends the episode, not the step, so the agent moves the previous step's whole vx, not half of it."""
    env = gym.make("CoinRun-Env1-v0", sub_actions=(1, 0), markers=False, max_episode_steps=1000)
    env.reset(seed=0, options={"start": (6, 5)})
    trace, rewards = [], []
    terminated = False
    while not terminated:
        _, reward, terminated, truncated, info = env.step(eng.RIGHT)
        assert not truncated
        trace.append(info["agent_state"])
        rewards.append(reward)
    assert trace == COIN_STEP_TRACE and rewards == [0.0] * 11 + [1000.0]
    (x0, _, vx0, _), (x1, *_) = trace[-2:]
    assert int(x0) + 1 == 9  # the first half-step's 2x2 touch already reaches the coin's column
    assert x1 == f32(f32(x0 + vx0 / 2) + vx0 / 2) == pytest.approx(x0 + vx0, abs=1e-6)


def test_a_lethal_cell_ends_the_episode_not_the_step():
    """The same rule for death: lava touched in the first half-step, the second still moves the agent."""
    rows = ("A......A", "A......A", "A..^...A", "AAAAAAAA")
    e = engine(rows, start=(1, 1))
    e.x, e.vx = f32(2.9), 0.5  # falling past the lava's row: the first half-step touches columns 2-3
    e.step(eng.NOTHING)
    assert e.dead and e.done
    # both half-steps of (vx / 2, vy / 2) = (0.25, -0.1), the second after the lava was touched
    assert (e.x, e.y) == (f32(f32(f32(2.9) + 0.25) + 0.25), f32(f32(2.0 - 0.1) - 0.1))
