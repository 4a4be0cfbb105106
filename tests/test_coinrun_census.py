"""The aliasing census (``env.unwrapped.aliasing``, ``mo_lcs_envs/envs/coinrun/census.py``): its bounds
are sound, its routes are the shortest routes and replay, and ``neighbors_markov`` removes every
conflict of actions on and next to the optimal routes (``docs/coinrun.md``)."""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs  # noqa: F401  (registers the ids)
from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.envs.coinrun import census
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.env import CoinRun
from mo_lcs_envs.envs.coinrun.observations import View
from mo_lcs_envs.envs.coinrun.search import decide
from mo_lcs_envs.registration import COINRUN_IDS

ROOT = Path(__file__).resolve().parents[1]
RIGHT, JUMP = eng.RIGHT, eng.JUMP
#: The ids whose census takes up to minutes (Multi-Coin and Action Bias): slow; the others take a second
#: or two.
SLOW_IDS = [
    "MOCoinRunMultiCoin-Env1-v0",
    "MOCoinRunMultiCoin-Env5-v0",
    "MOCoinRun-Env1-v0",
    "MOCoinRun-Env5-v0",
]
FAST_IDS = sorted(COINRUN_IDS - set(SLOW_IDS))


@functools.cache
def census_of(env_id: str, obs_mode: str = "neighbors") -> census.Aliasing:
    """The default census of an id (an immutable record: shared by the tests that read it)."""
    return gym.make(env_id).unwrapped.aliasing(0.9, stored_horizon(env_id), obs_mode=obs_mode)


def stored_horizon(env_id: str) -> int | None:
    """The census' default horizon from the front stored for the docs (Jump Block's takes a minute to
    search again); None for the ids without a front."""
    fronts = json.loads((ROOT / "docs" / "envs" / "coinrun_fronts.json").read_text())["fronts"]
    if env_id not in fronts:
        return None
    return census.horizon_from_front(np.array(fronts[env_id]["front"]), 0.9, discounted=True)


def coin_sequences(env_id: str, decisions: int) -> list[int]:
    """How many action sequences of each length up to ``decisions`` end on the coin, counted on the
    layered decision graph (paths added where states merge): an enumeration independent of the census."""
    env = gym.make(env_id).unwrapped
    engine = env.engine
    engine.reset(*env.start)
    layer = {engine.key(): (engine.get_state(), 1)}
    counts = []
    for _ in range(decisions):
        nxt: dict[tuple, tuple[tuple, int]] = {}
        wins = 0
        for state, paths in layer.values():
            for action in range(eng.N_ACTIONS):
                engine.set_state(state)
                collected, _ = decide(engine, action, env.sub_actions, sum(env.sub_actions))
                if engine.done:
                    wins += paths if collected and not engine.dead else 0
                    continue
                old = nxt.get(engine.key())
                nxt[engine.key()] = (engine.get_state(), paths + (old[1] if old else 0))
        counts.append(wins)
        layer = nxt
    return counts


def memoryless_table(env_id: str, route: tuple[int, ...]) -> dict[bytes, int] | None:
    """The table observation -> action that the route's observations define from the start (None if
    the route meets an observation twice with different actions)."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    table: dict[bytes, int] = {}
    for action in route:
        if table.setdefault(obs.tobytes(), action) != action:
            return None
        obs, *_ = env.step(action)
    return table


def decisions_to_coin(env_id: str, table: dict[bytes, int]) -> int | None:
    """Run the memoryless policy ``table`` from a fresh env: its decisions to the coin (None: none)."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    for n in range(1, len(table) + 2):
        action = table.get(obs.tobytes())
        if action is None:
            return None
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return n if info["coins_collected"] and terminated else None
    return None


# ------------------------------------------------------------------------------------ memoryless routes
@pytest.mark.parametrize(
    ("env_id", "shortest", "example"),
    [
        ("CoinRun-Env1-v0", 7, (RIGHT, RIGHT, JUMP, RIGHT, RIGHT, RIGHT, RIGHT)),
        ("CoinRun-Env5-v0", 6, (RIGHT, RIGHT, JUMP, RIGHT, RIGHT, RIGHT)),
    ],
)
def test_a_memoryless_policy_reaches_the_coin_on_every_shortest_route(env_id, shortest, example):
    """With the markers and the floored cell, each of the six shortest routes meets no observation twice
    with different actions, so one action per observation follows it; right, right, jump, right, ...
    is one of them."""
    counts = coin_sequences(env_id, shortest)
    assert counts[:-1] == [0] * (shortest - 1) and counts[-1] == 6  # six sequences, none shorter
    a = census_of(env_id)
    assert [len(r.actions) for r in a.routes] == [shortest] * 6
    assert len(a.memoryless_routes()) == 6
    assert example in {r.actions for r in a.memoryless_routes()}
    for route in a.routes:
        table = memoryless_table(env_id, route.actions)
        assert table is not None and decisions_to_coin(env_id, table) == shortest


@pytest.mark.slow
def test_the_census_tells_the_memoryless_routes_from_the_others():
    """Multi-Coin Env1 has hundreds of optimal routes (per weight) of which few are memoryless: the
    census' flag agrees with a replay of each route through the env."""
    env_id = "MOCoinRunMultiCoin-Env1-v0"
    a = gym.make(env_id).unwrapped.aliasing(0.9)
    flags = [memoryless_table(env_id, r.actions) is not None for r in a.routes]
    assert flags == [r.memoryless for r in a.routes]
    assert any(flags) and not all(flags)


# ------------------------------------------------------------------------------------------- soundness
def test_the_start_value_of_the_coin_task_is_its_discounted_shortest_route():
    env = gym.make("CoinRun-Env1-v0").unwrapped
    census_of("CoinRun-Env1-v0")
    graph = census.search_graph(env, 0.9, 7)  # kept from the census: the same search
    assert graph.settled[0, 0]
    assert graph.lower[0, 0] == pytest.approx(1000 * 0.9 ** (env.shortest_decisions() - 1), rel=1e-12)
    assert np.all(graph.lower <= graph.upper + 1e-9)
    assert bin(int(graph.certain[0, 0])) == bin(1 << RIGHT)  # the only first move of the six routes


def test_a_corridor_aliases_values_but_never_actions():
    """On a bare floor every cell reads the same; every state needs `right` but is a different number of
    decisions from the coin: value conflicts, no action conflict, every state settled."""
    env = CoinRun(["AAAAAAAAAA", "A........A", "A.......1A", "AAAAAAAAAA"], start=(2, 1), markers=False)
    a = env.aliasing(0.9, horizon=2, obs_mode="neighbors", lookahead=4)
    assert a.unsettled == 0 and a.near_route_unsettled == 0
    assert a.value_conflicts and not a.action_conflicts and a.markov_near_routes
    assert all(set(r.actions) <= {RIGHT, eng.RIGHT_JUMP} for r in a.routes)


@pytest.mark.parametrize("env_id", ["CoinRun-Env5-v0", "MOCoinRunStepVsReward-Env1-v0"])
def test_every_settled_value_is_the_best_return_of_a_replayed_route(env_id):
    """The census' value of the start, per weight, is the discounted return of its best route, replayed
    through the env's own step: the bounds and the rewards agree."""
    env = gym.make(env_id).unwrapped
    a = env.aliasing(0.9)
    weights = np.array(a.weights)
    graph = census.search_graph(env, 0.9)  # the census' own graph, kept from the call above
    for w, weight in enumerate(weights):
        returns = []
        for route in a.routes:
            if w not in route.weights:
                continue
            replay = gym.make(env_id)
            replay.reset(seed=0)
            total = 0.0
            for t, action in enumerate(route.actions):
                reward = replay.step(action)[1]
                total += 0.9**t * float(np.dot(weight, np.atleast_1d(reward)))
            returns.append(total)
        assert returns, f"no route for weight {weight}"
        assert max(returns) == pytest.approx(graph.lower[0, w], rel=1e-9) == pytest.approx(graph.upper[0, w])


# ---------------------------------------------------------------------------------- neighbors_markov
def view_of(env) -> View:
    """The env's neighbor view, rebuilt from its public description."""
    return View(env.observed_layout, {cell for cell, _ in env.markers}, env.coin_cells, env.goal)


def describe(view):
    return lambda engine: view.neighbors(engine, engine.cell())


def without_bits(view, *dropped: int):
    """``neighbors_markov`` with the given extra bits (0-based after the neighbor bits) always 0."""

    def observe(engine):
        obs = view.observe(engine, "neighbors_markov").copy()
        obs[[8 * view.bits + b for b in dropped]] = 0
        return obs

    return observe


@pytest.mark.parametrize("env_id", FAST_IDS)
def test_neighbors_markov_needs_one_action_per_observation_near_the_routes(env_id):
    a = census_of(env_id, "neighbors_markov")
    assert a.near_route_unsettled == 0
    assert a.near_route_action_conflicts == ()
    assert a.markov_near_routes


def test_the_thesis_view_needs_two_actions_for_one_observation_next_to_the_env5_route():
    """The Env5 route's `.T......` (thesis Fig 5.9) is also read next to the route by a state that must
    not go right: `neighbors_markov` tells the two apart."""
    plain = census_of("CoinRun-Env5-v0")
    assert plain.near_route_unsettled == 0
    assert [c.neighbors for c in plain.near_route_action_conflicts] == [".T......"]
    assert not plain.markov_near_routes
    assert census_of("CoinRun-Env5-v0", "neighbors_markov").markov_near_routes


@pytest.mark.slow
def test_every_extra_bit_is_needed_in_multi_coin():
    """Multi-Coin Env1 needs the rising bit and the coins collected, Multi-Coin Env5 the eighth of the
    cell (a quarter leaves conflicts): without any of them two states on or next to the routes share an
    observation but need different actions."""
    for env_id, needed in [
        ("MOCoinRunMultiCoin-Env1-v0", [(3,), (4, 5, 6)]),
        ("MOCoinRunMultiCoin-Env5-v0", [(2,)]),
    ]:
        env = gym.make(env_id).unwrapped
        view = view_of(env)
        full = env.aliasing(0.9, obs_mode="neighbors_markov")
        assert full.near_route_action_conflicts == ()
        graph = census.search_graph(env, 0.9)
        for dropped in needed:
            fewer = census.census(graph, without_bits(view, *dropped), describe(view), "neighbors_markov")
            assert fewer.near_route_action_conflicts, (env_id, dropped)


@pytest.mark.slow
@pytest.mark.parametrize("env_id", SLOW_IDS)
def test_neighbors_markov_near_the_routes_of_the_slow_ids(env_id):
    """Multi-Coin and Action Bias: no two states on or next to the routes are proven to need different
    actions; Multi-Coin Env1 settles them all, Multi-Coin Env5 and Action Bias keep some unsettled within
    the default budget (Action Bias' return grows with every right-jump decision)."""
    a = gym.make(env_id).unwrapped.aliasing(0.9, obs_mode="neighbors_markov")
    assert a.near_route_action_conflicts == ()
    assert a.markov_near_routes == (env_id == "MOCoinRunMultiCoin-Env1-v0")


# ---------------------------------------------------------------------------------------------- the API
def test_the_census_is_a_record_with_the_documented_counts():
    a = census_of("CoinRun-Env1-v0")
    assert isinstance(a, census.Aliasing)
    assert (a.obs_mode, a.gamma, a.horizon, a.weights) == ("neighbors", 0.9, 7, ((1.0,),))
    assert 0 <= a.unsettled <= a.states and a.observations <= a.states
    assert a.route_states == 7 and a.near_route_states >= a.route_states
    assert {c.neighbors for c in a.route_conflicts} <= {c.neighbors for c in a.conflicts}
    for c in a.conflicts:
        assert c.states >= 2 and (c.action_conflict or c.value_conflict)
        assert len(c.neighbors) == 8 and len(c.observation) == 24


def test_the_census_leaves_the_episode_alone():
    env, twin = gym.make("CoinRun-Env1-v0"), gym.make("CoinRun-Env1-v0")
    for e in (env, twin):
        e.reset(seed=0)
        e.step(RIGHT)
    env.unwrapped.aliasing(0.9, horizon=2)
    for action in (RIGHT, JUMP, RIGHT):
        a, b = env.step(action), twin.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"gamma": 1.0}, ValueError),
        ({"gamma": 0.0}, ValueError),
        ({"obs_mode": "rgb"}, ValueError),
        ({"obs_mode": "pixels"}, ValueError),
        ({"max_states": 50}, SearchBudgetExceeded),
        ({"lookahead": 3, "route_lookahead": 2}, ValueError),
    ],
)
def test_bad_census_arguments_raise(kwargs, error):
    with pytest.raises(error):
        gym.make("CoinRun-Env1-v0").unwrapped.aliasing(**{"gamma": 0.9, **kwargs})


def test_jump_noise_has_no_census():
    with pytest.raises(ValueError, match="deterministic"):
        gym.make("CoinRun-Env1-v0", jump_noise="thesis").unwrapped.aliasing(0.9)


# ------------------------------------------------------------------------------------------------ docs
@pytest.mark.parametrize("env_id", ["CoinRun-Env1-v0", "CoinRun-Env5-v0", "MOCoinRunStepVsReward-Env5-v0"])
def test_the_stored_census_of_the_docs_is_a_fresh_census(env_id):
    """docs/envs/coinrun_census.json keeps the census so that the docs check stays fast; its fingerprints
    cannot see a change to the census' code, so the quick ids are computed again here."""
    import sys

    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import generate
    finally:
        sys.path.remove(str(ROOT / "docs"))
    stored = json.loads((ROOT / "docs" / "envs" / "coinrun_census.json").read_text())["census"][env_id]
    env = gym.make(env_id).unwrapped
    for mode in generate.CENSUS_MODES:
        fresh = generate.census_entry(env.aliasing(generate.CENSUS_GAMMA, obs_mode=mode), env)
        assert stored[mode] == fresh, mode


def test_the_extra_bits_read_the_eighth_of_the_cell_and_whether_the_agent_rises():
    env = gym.make("CoinRun-Env1-v0", obs_mode="neighbors_markov").unwrapped
    obs, _ = env.reset(seed=0)
    assert env.observation_space == gym.spaces.MultiBinary(28) and obs[24:].tolist() == [0, 0, 0, 0]
    engine = env.engine
    for x, vy, bits in [(1.0, 0.0, [0, 0, 0, 0]), (1.99, 0.5, [1, 1, 1, 1]), (2.375, -0.2, [0, 1, 1, 0])]:
        engine.x, engine.vy = x, vy
        assert view_of(env).hidden_bits(engine).tolist() == bits
        assert math.floor(x) == engine.cell()[1]
    multi = gym.make("MOCoinRunMultiCoin-Env1-v0", obs_mode="neighbors_markov").unwrapped
    multi.reset(seed=0)
    assert multi.observation_space == gym.spaces.MultiBinary(24 + 4 + 3)  # 4 coins besides the goal
    engine, view = multi.engine, view_of(multi)
    for k, (r, c) in enumerate(view.optional_coins):
        state = engine.get_state()
        coins = bytearray(state[-1])
        coins[engine.index(c, multi.n_rows - 1 - r)] = 0  # collected
        engine.set_state((*state[:-1], bytes(coins)))
        assert view.hidden_bits(engine)[4:].tolist() == [int(b) for b in f"{k + 1:03b}"]
