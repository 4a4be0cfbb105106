"""The multi-agent grid worlds: PettingZoo's and MOMAland's own tests, and our checks beyond them."""

from __future__ import annotations

import copy
import pickle
import random
import re
import types
import warnings

import numpy as np
import pytest
from gymnasium.error import InvalidAction, ResetNeeded
from gymnasium.utils.env_checker import data_equivalence
from helpers import assert_doc_sections, doc_section
from hypothesis import given, settings
from hypothesis import strategies as st
from pettingzoo.test import max_cycles_test, parallel_api_test, parallel_seed_test, render_test, seed_test
from pettingzoo.utils.conversions import parallel_to_aec

from mo_lcs_envs.envs.deep_sea_treasure import MODeepSeaTreasure
from mo_lcs_envs.envs.multi_maze import MOMultiMaze
from mo_lcs_envs.maps import grids
from mo_lcs_envs.marl import deep_sea_treasure_v0, mo_parallel_to_aec, multi_maze_v0
from mo_lcs_envs.rendering.grid import AGENT_COLOURS

MODULES = [multi_maze_v0, deep_sea_treasure_v0]
# Variants beyond the defaults that the generic checks also run on.
CONFIGS = [
    pytest.param(multi_maze_v0, {}, id="multi_maze"),
    pytest.param(multi_maze_v0, {"obs_mode": "position", "final_rewards": (5, 90)}, id="multi_maze-position"),
    pytest.param(multi_maze_v0, {"obs_mode": "index"}, id="multi_maze-index"),
    pytest.param(deep_sea_treasure_v0, {}, id="dst"),
    pytest.param(deep_sea_treasure_v0, {"n_submarines": 4, "start": "random"}, id="dst-4-random"),
    pytest.param(deep_sea_treasure_v0, {"n_submarines": 8, "treasures": "convex"}, id="dst-8-convex"),
]
NORTH, EAST, SOUTH, WEST = range(4)


def random_rollout(par, seed: int, steps: int):
    """``steps`` parallel steps of a seeded random policy (resetting after each episode), as a list."""
    rng = np.random.default_rng(seed)
    obs, infos = par.reset(seed=seed)
    records = [("reset", obs, infos)]
    for _ in range(steps):
        if not par.agents:
            obs, infos = par.reset()
            records.append(("reset", obs, infos))
            continue
        actions = {agent: int(rng.integers(4)) for agent in par.agents}
        records.append(("step", actions, *par.step(actions)))
    return records


# --------------------------------------------------------------------------- the stock tests
@pytest.mark.parametrize(("module", "kwargs"), CONFIGS)
def test_parallel_api_test(module, kwargs):
    parallel_api_test(module.parallel_env(**kwargs), num_cycles=1000)


@pytest.mark.parametrize("module", MODULES)
def test_pettingzoo_seed_tests(module):
    seed_test(module.env, num_cycles=500)
    parallel_seed_test(module.parallel_env, num_cycles=500)


@pytest.mark.parametrize("module", MODULES)
def test_pettingzoo_render_test(module):
    render_test(module.env)


def _seeded(module, seed: int):
    """``module`` whose factories seed the env and the action spaces (``max_cycles_test`` seeds neither)."""

    def seeded(factory):
        def build(**kwargs):
            env = factory(**kwargs)
            env.reset(seed=seed)  # the test's later reset() continues this seeded stream
            for i, agent in enumerate(env.possible_agents):
                env.action_space(agent).seed(seed + i)
            return env

        return build

    return types.SimpleNamespace(parallel_env=seeded(module.parallel_env), env=seeded(module.env))


# ``max_cycles_test`` assumes no agent finishes within its 4 cycles. Multi-Maze agents stay until the
# team is done, which never happens in 4 random steps for these seeds; a random submarine often takes the
# 1-step treasure, so DST runs with a seed where none does. test_max_cycles_truncates_exactly covers the rest.
@pytest.mark.parametrize(
    ("module", "seed"), [(multi_maze_v0, 0), (multi_maze_v0, 1), (deep_sea_treasure_v0, 2)]
)
def test_pettingzoo_max_cycles_test(module, seed):
    max_cycles_test(_seeded(module, seed))


@pytest.mark.parametrize("module", MODULES)
def test_momaland_api_test_on_the_aec_form(module):
    api_test = pytest.importorskip("momaland.test.api_test").api_test
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # advice only, e.g. "should be Box or Discrete" for MultiBinary
        api_test(module.env(), num_cycles=1000)


# --------------------------------------------------------------------------- determinism
@pytest.mark.parametrize(("module", "kwargs"), CONFIGS)
def test_200_seeded_steps_are_identical(module, kwargs):
    """PettingZoo 1.27's parallel seed test compares one step; this compares 200, across episodes."""
    first = random_rollout(module.parallel_env(**kwargs), seed=7, steps=200)
    second = random_rollout(module.parallel_env(**kwargs), seed=7, steps=200)
    assert len(first) == len(second) == 201
    for a, b in zip(first, second, strict=True):
        assert data_equivalence(a, b), (a, b)
    episodes = sum(record[0] == "reset" for record in first)
    assert episodes >= 2, "the rollout should cross episode boundaries"


def test_seeds_change_the_starts():
    par = multi_maze_v0.parallel_env()
    starts = {tuple(par.reset(seed=seed)[1]["agent_0"]["cell"]) for seed in range(30)}
    assert len(starts) > 5


@pytest.mark.parametrize(("module", "kwargs"), CONFIGS)
def test_global_random_state_is_untouched(module, kwargs):
    # the legacy global generators are what is checked here, so they are used on purpose
    random.seed(123)
    np.random.seed(123)  # noqa: NPY002
    python_state, numpy_state = random.getstate(), np.random.get_state()  # noqa: NPY002
    par = module.parallel_env(**kwargs)
    random_rollout(par, seed=None, steps=300)
    aec = module.env(**kwargs)
    aec.reset()
    for agent in aec.agent_iter(200):
        done = aec.terminations[agent] or aec.truncations[agent]
        aec.step(None if done else 1)
    assert random.getstate() == python_state
    assert data_equivalence(np.random.get_state(), numpy_state)  # noqa: NPY002


@pytest.mark.parametrize(("module", "kwargs"), CONFIGS)
@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_mid_episode_copy_continues_identically(module, kwargs, how):
    par = module.parallel_env(render_mode="rgb_array", **kwargs)
    par.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        par.step({agent: int(rng.integers(4)) for agent in par.agents})
        if not par.agents:
            par.reset()
    par.render()  # a renderer exists: the copy must not share it
    clone = copy.deepcopy(par) if how == "deepcopy" else pickle.loads(pickle.dumps(par))
    assert clone.agents == par.agents
    assert clone.agent_cells == par.agent_cells
    for step in range(120):
        if not par.agents:
            assert data_equivalence(par.reset(), clone.reset())
            continue
        actions = {agent: int(rng.integers(4)) for agent in par.agents}
        assert data_equivalence(par.step(actions), clone.step(actions)), step
        assert par.agents == clone.agents
    assert np.array_equal(par.render(), clone.render())


# --------------------------------------------------------------------------- rewards, spaces, flags
def _check_step(par, result):
    obs, rewards, terminations, truncations, infos = result
    for agent, reward in rewards.items():
        space = par.reward_space(agent)
        assert isinstance(reward, np.ndarray) and reward.dtype == np.float32
        assert reward.shape == (par.reward_dim,) == space.shape
        assert space.contains(reward), (agent, reward, space)
    for agent, ob in obs.items():
        assert par.observation_space(agent).contains(ob), (agent, ob)
    for flags in (terminations, truncations):
        assert all(type(flag) is bool for flag in flags.values())
    assert set(obs) == set(rewards) == set(terminations) == set(truncations) == set(infos)


@pytest.mark.parametrize(("module", "kwargs"), CONFIGS)
def test_rewards_and_observations_stay_in_their_spaces(module, kwargs):
    par = module.parallel_env(**kwargs)
    assert par.reward_spaces == {agent: par.reward_space(agent) for agent in par.possible_agents}
    for agent in par.possible_agents:
        assert par.reward_space(agent).dtype == np.float32
        assert par.reward_space(agent) is par.reward_space(agent)
    obs, _ = par.reset(seed=0)
    for agent, ob in obs.items():
        assert par.observation_space(agent).contains(ob)
    assert par.state_space.contains(par.state())
    rng = np.random.default_rng(1)
    for _ in range(2000):
        if not par.agents:
            obs, _ = par.reset()
            assert all(par.observation_space(agent).contains(ob) for agent, ob in obs.items())
            continue
        _check_step(par, par.step({agent: int(rng.integers(4)) for agent in par.agents}))
        assert par.state_space.contains(par.state())


@settings(max_examples=40, deadline=None)
@given(
    module=st.sampled_from(MODULES),
    seed=st.integers(0, 2**31 - 1),
    actions=st.lists(st.lists(st.integers(0, 3), min_size=8, max_size=8), max_size=120),
)
def test_any_action_sequence_keeps_the_invariants(module, seed, actions):
    par = module.parallel_env(max_cycles=60)
    par.reset(seed=seed)
    finished: set[str] = set()
    returns = {agent: np.zeros(par.reward_dim) for agent in par.possible_agents}
    for joint in actions:
        if not par.agents:
            break
        before = list(par.agents)
        result = par.step({agent: joint[par.possible_agents.index(agent)] for agent in before})
        _check_step(par, result)
        _, rewards, terminations, truncations, _ = result
        assert set(rewards) == set(before)
        assert not finished & set(par.agents), "an agent came back"
        assert par.agents == [a for a in before if not (terminations[a] or truncations[a])]
        assert not any(terminations[a] and truncations[a] for a in before)
        finished |= set(before) - set(par.agents)
        for agent, reward in rewards.items():
            returns[agent] += reward
    assert par.cycles <= 60
    if module is deep_sea_treasure_v0:
        # every treasure is taken at most once, and only by a submarine that terminated
        taken = sum(1 for value in returns.values() if value[1] > 0)
        assert taken == int(10 - par._present.sum())


def test_aec_form_keeps_vector_rewards_where_pettingzoo_leaves_scalar_zero():
    stock = parallel_to_aec(multi_maze_v0.parallel_env())
    stock.reset(seed=0)
    assert stock.last()[1] == 0 and not isinstance(stock.last()[1], np.ndarray)  # the flaw we fix

    for module in MODULES:
        aec = module.env()
        aec.reset(seed=0)
        par = aec.unwrapped
        for agent in aec.agent_iter(400):
            _, reward, terminated, truncated, _ = aec.last()
            assert isinstance(reward, np.ndarray) and reward.dtype == np.float32
            assert reward.shape == (par.reward_dim,)
            assert par.reward_space(agent).contains(reward) or not reward.any()
            for other, vector in aec.rewards.items():
                assert isinstance(vector, np.ndarray) and vector.shape == (par.reward_dim,), other
            aec.step(None if terminated or truncated else 2)
        assert aec.reward_space(aec.possible_agents[0]) is par.reward_space(aec.possible_agents[0])


def test_aec_rewards_match_the_parallel_rewards():
    par = multi_maze_v0.parallel_env()
    aec = mo_parallel_to_aec(multi_maze_v0.parallel_env())
    starts = {"start": {"agent_0": (1, 4), "agent_1": (2, 9), "agent_2": (4, 17)}}
    par.reset(seed=0, options=starts)
    aec.reset(seed=0, options=starts)
    moves = [EAST, SOUTH, WEST]
    for _ in range(6):
        if not par.agents:
            break
        _, rewards, *_ = par.step({agent: moves[i] for i, agent in enumerate(par.agents)})
        for agent in list(aec.agents):
            aec.step(moves[aec.possible_agents.index(agent)])
        for agent, reward in rewards.items():
            assert np.array_equal(aec.rewards[agent], reward)
            assert np.array_equal(aec._cumulative_rewards[agent], reward)
            assert aec.rewards[agent] is not aec._cumulative_rewards[agent]


# --------------------------------------------------------------------------- scripted episodes
def _run(par, script):
    """Step ``script(agent, t)`` until the episode ends; the per-agent returns and last flags."""
    returns = {agent: np.zeros(par.reward_dim, dtype=np.float64) for agent in par.possible_agents}
    ends: dict[str, tuple[int, bool, bool]] = {}
    t = 0
    while par.agents:
        _, rewards, terminations, truncations, _ = par.step({agent: script(agent, t) for agent in par.agents})
        t += 1
        for agent, reward in rewards.items():
            returns[agent] += reward
            if terminations[agent] or truncations[agent]:
                ends[agent] = (t, terminations[agent], truncations[agent])
    return returns, ends


def test_multi_maze_treasure_then_out_of_cycles():
    """agent_0 enters F on step 1 and waits; the others bump into walls until max_cycles: all truncated."""
    par = multi_maze_v0.parallel_env(max_cycles=12)
    starts = {"agent_0": (1, 4), "agent_1": (1, 7), "agent_2": (1, 13)}
    par.reset(seed=0, options={"start": starts})

    def script(agent, t):
        return EAST if agent == "agent_0" else NORTH  # (1, 4) -> F at (1, 5); north of row 1 is wall

    _, rewards, terminations, truncations, infos = par.step({agent: script(agent, 0) for agent in par.agents})
    assert rewards["agent_0"].tolist() == [-1, 20, -1]
    assert infos["agent_0"] == {"cell": (1, 5), "searching": False}
    assert rewards["agent_1"].tolist() == [-1, 0, -1]
    assert not any(terminations.values()) and not any(truncations.values())
    assert par.agents == par.possible_agents, "a finished agent waits for the team"
    returns, ends = _run(par, script)
    assert ends == dict.fromkeys(par.possible_agents, (11, False, True))  # 11 more steps: 12 in all
    assert returns["agent_0"].tolist() == [0, 0, -11]  # waiting: no time cost, the team cost
    assert returns["agent_1"].tolist() == [-11, 0, -11]
    assert par.agents == []
    with pytest.raises(ResetNeeded):
        par.step({})


def test_multi_maze_everyone_finds_a_treasure_then_all_terminate():
    par = multi_maze_v0.parallel_env(max_cycles=50)
    # agent_0 one step from F; agent_1 one step from G at (4, 7); agent_2 three steps from G at (4, 13).
    starts = {"agent_0": (1, 4), "agent_1": (4, 8), "agent_2": (1, 13)}
    par.reset(seed=0, options={"start": starts})
    paths = {"agent_0": [EAST], "agent_1": [WEST], "agent_2": [SOUTH, SOUTH, SOUTH]}

    def script(agent, t):
        return paths[agent][t] if t < len(paths[agent]) else NORTH  # after arriving: ignored

    returns, ends = _run(par, script)
    assert ends == dict.fromkeys(par.possible_agents, (3, True, False))
    assert returns["agent_0"].tolist() == [-1, 20, -3]
    assert returns["agent_1"].tolist() == [-1, 60, -3]
    assert returns["agent_2"].tolist() == [-3, 60, -3]
    # the single-agent front of each start cell, from the core
    front = par.world.pareto_front(start=(1, 13)).tolist()
    assert [-3.0, 60.0] in front


def test_dst_treasure_then_out_of_cycles():
    """submarine_0 takes the 1-step treasure and leaves; submarine_1 stays at the surface until truncated."""
    par = deep_sea_treasure_v0.parallel_env(max_cycles=9)
    par.reset(seed=0)
    _, rewards, terminations, truncations, infos = par.step({"submarine_0": SOUTH, "submarine_1": NORTH})
    assert rewards["submarine_0"].tolist() == [-1, 20]
    assert (terminations["submarine_0"], truncations["submarine_0"]) == (True, False)
    assert infos["submarine_0"]["cell"] == (1, 0)
    assert par.agents == ["submarine_1"], "a finished submarine leaves env.agents"
    returns, ends = _run(par, lambda agent, t: NORTH)
    assert ends == {"submarine_1": (8, False, True)}  # 8 more steps: truncated after 9 cycles in all
    assert returns["submarine_1"].tolist() == [-8, 0]


def test_dst_simultaneous_arrival_is_a_seeded_draw_and_the_treasure_vanishes():
    winners = []
    for seed in range(40):
        par = deep_sea_treasure_v0.parallel_env(n_submarines=3)
        par.reset(seed=seed)
        obs, rewards, terminations, _, _ = par.step(dict.fromkeys(par.agents, SOUTH))
        (winner,) = [agent for agent in par.possible_agents if terminations[agent]]
        winners.append(winner)
        for agent in par.possible_agents:
            assert rewards[agent].tolist() == ([-1, 20] if agent == winner else [-1, 0])
            assert obs[agent].tolist() == [1, 0, 0] + [1] * 9  # the first treasure bit is cleared
        assert (1, 0) not in par.remaining_treasures
        # a loser swims out and back in: open water, nothing to take
        loser = par.agents[0]
        par.step(dict.fromkeys(par.agents, NORTH))
        _, rewards, terminations, _, _ = par.step(dict.fromkeys(par.agents, SOUTH))
        assert rewards[loser].tolist() == [-1, 0] and not terminations[loser]
        # the same seed gives the same winner
        again = deep_sea_treasure_v0.parallel_env(n_submarines=3)
        again.reset(seed=seed)
        assert again.step(dict.fromkeys(again.agents, SOUTH))[2][winner]
    assert set(winners) == {"submarine_0", "submarine_1", "submarine_2"}


def test_dst_no_draw_without_contest():
    par = deep_sea_treasure_v0.parallel_env()
    par.reset(seed=5)
    before = copy.deepcopy(par.np_random.bit_generator.state)
    for _ in range(3):
        par.step({"submarine_0": EAST, "submarine_1": NORTH})
    assert par.np_random.bit_generator.state == before


@pytest.mark.parametrize("module", MODULES)
@pytest.mark.parametrize("max_cycles", [1, 4, 17])
def test_max_cycles_truncates_exactly(module, max_cycles):
    """Agents that never finish are truncated on step ``max_cycles``, in the parallel and the AEC form."""
    par = module.parallel_env(max_cycles=max_cycles)
    par.reset(seed=0, options={"start": _far_starts(par)})
    _, ends = _run(par, lambda agent, t: NORTH)
    assert ends == dict.fromkeys(par.possible_agents, (max_cycles, False, True))

    aec = module.env(max_cycles=max_cycles)
    aec.reset(seed=0, options={"start": _far_starts(aec.unwrapped)})
    turns = dict.fromkeys(aec.possible_agents, 0)
    for agent in aec.agent_iter():
        turns[agent] += 1
        _, _, terminated, truncated, _ = aec.last()
        aec.step(None if terminated or truncated else NORTH)
    assert turns == dict.fromkeys(aec.possible_agents, max_cycles + 1)  # + the step that removes it


def _far_starts(par):
    """Cells whose north move bumps into a wall or the surface, away from every treasure."""
    if isinstance(par, multi_maze_v0.MultiMazeParallelEnv):
        return {"agent_0": (2, 1), "agent_1": (2, 7), "agent_2": (2, 13)}
    return {agent: (0, 4 + k) for k, agent in enumerate(par.possible_agents)}


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("module", MODULES)
@pytest.mark.parametrize(
    "bad", [4, -1, 1.0, 2.5, True, np.bool_(False), "north", None, [1], np.array([1, 2])]
)
def test_illegal_action_raises_invalid_action(module, bad):
    par = module.parallel_env()
    par.reset(seed=0)
    actions = dict.fromkeys(par.agents, 0)
    actions[par.agents[-1]] = bad
    with pytest.raises(InvalidAction, match="not in Discrete"):
        par.step(actions)

    aec = module.env()
    aec.reset(seed=0)
    with pytest.raises(InvalidAction):
        aec.step(bad)  # at once, not when the cycle completes


@pytest.mark.parametrize("module", MODULES)
def test_numpy_and_zero_d_actions_are_accepted(module):
    par = module.parallel_env()
    par.reset(seed=0)
    kinds = [np.int64(1), np.int32(2), np.array(3), np.uint8(0), 1, 2, 3, 0]
    par.step({agent: kinds[i] for i, agent in enumerate(par.agents)})


@pytest.mark.parametrize("module", MODULES)
def test_wrong_action_dicts_raise_invalid_action(module):
    par = module.parallel_env()
    with pytest.raises(ResetNeeded):
        par.step({})
    par.reset(seed=0)
    agents = list(par.agents)
    with pytest.raises(InvalidAction, match="missing"):
        par.step(dict.fromkeys(agents[1:], 0))
    with pytest.raises(InvalidAction, match="not active"):
        par.step({**dict.fromkeys(agents, 0), "stranger_9": 0})
    with pytest.raises(InvalidAction):
        par.step([0] * len(agents))


def test_a_finished_agent_accepts_only_none_in_the_aec_form():
    aec = deep_sea_treasure_v0.env()
    aec.reset(seed=0)
    aec.step(SOUTH)  # submarine_0 takes the first treasure...
    aec.step(NORTH)  # ...when the cycle completes
    assert aec.agent_selection == "submarine_0" and aec.terminations["submarine_0"]
    with pytest.raises(InvalidAction, match="None"):
        aec.step(0)
    aec.step(None)
    assert aec.agents == ["submarine_1"]


@pytest.mark.parametrize(
    ("factory", "kwargs", "message"),
    [
        (multi_maze_v0.parallel_env, {"obs_mode": "pixels"}, "obs_mode"),
        (multi_maze_v0.parallel_env, {"final_rewards": (20,)}, "final_rewards"),
        (multi_maze_v0.parallel_env, {"max_cycles": 0}, "max_cycles"),
        (multi_maze_v0.parallel_env, {"render_mode": "rgb"}, "render_mode"),
        (deep_sea_treasure_v0.parallel_env, {"n_submarines": 1}, "n_submarines"),
        (deep_sea_treasure_v0.parallel_env, {"n_submarines": 9}, "n_submarines"),
        (deep_sea_treasure_v0.parallel_env, {"n_submarines": True}, "n_submarines"),
        (deep_sea_treasure_v0.parallel_env, {"treasures": "gold"}, "treasures"),
        (deep_sea_treasure_v0.parallel_env, {"start": "middle"}, "start"),
        (deep_sea_treasure_v0.parallel_env, {"max_cycles": 2.5}, "max_cycles"),
    ],
)
def test_bad_constructor_arguments_raise_value_error(factory, kwargs, message):
    with pytest.raises(ValueError, match=message):
        factory(**kwargs)


@pytest.mark.parametrize(
    ("module", "start", "message"),
    [
        (multi_maze_v0, {"agent_0": (1, 8)}, "copy"),  # an open cell of copy 1, not of copy 0
        (multi_maze_v0, {"agent_0": (0, 0)}, "not an open cell"),
        (multi_maze_v0, {"agent_7": (1, 1)}, "unknown agents"),
        (multi_maze_v0, [(1, 1)], "dict"),
        (deep_sea_treasure_v0, {"submarine_0": (1, 0)}, "not an open cell"),  # a treasure
        (deep_sea_treasure_v0, {"submarine_1": (20, 0)}, "outside"),
    ],
)
def test_bad_start_options_raise_value_error(module, start, message):
    with pytest.raises(ValueError, match=message):
        module.parallel_env().reset(options={"start": start})


def test_the_start_cell_error_points_to_cells_that_exist():
    """The message says "choose one of env.unwrapped.open_cells": the multi-agent envs have them too."""
    env = deep_sea_treasure_v0.parallel_env()
    with pytest.raises(ValueError, match=r"env\.unwrapped\.open_cells"):
        env.reset(options={"start": {"submarine_0": (1, 0)}})
    assert env.unwrapped.open_cells == env.world.open_cells
    assert (0, 0) in env.unwrapped.open_cells and (1, 0) not in env.unwrapped.open_cells


# --------------------------------------------------------------------------- the grid-world core
@pytest.mark.parametrize(
    ("module", "world"),
    [(multi_maze_v0, MOMultiMaze("multi")), (deep_sea_treasure_v0, MODeepSeaTreasure())],
)
def test_moves_are_the_single_agent_cores(module, world):
    tables = module.parallel_env().tables
    for cell in world.open_cells:
        for action in range(4):
            world.reset(options={"start": cell})
            _, _, _, _, info = world.step(action)
            assert tables.cells[tables.next_state[tables.state_of[cell]][action]] == info["cell"]
            assert np.array_equal(
                np.asarray(tables.obs[tables.state_of[info["cell"]]]),
                np.asarray(world.observation_of(info["cell"])),
            )


def test_multi_maze_agents_stay_in_their_copy():
    par = multi_maze_v0.parallel_env(max_cycles=200)
    random_rollout(par, seed=11, steps=0)
    rng = np.random.default_rng(2)
    for _ in range(600):
        if not par.agents:
            par.reset()
        par.step({agent: int(rng.integers(4)) for agent in par.agents})
        for k, (_, col) in enumerate(par.agent_cells.values()):
            assert 6 * k < col < 6 * (k + 1)
    assert sum(len(cells) for cells in par.copy_open_cells.values()) == 42


# --------------------------------------------------------------------------- rendering and docs
@pytest.mark.parametrize("module", MODULES)
def test_render_modes_draw_every_agent_in_its_colour(module):
    par = module.parallel_env(render_mode="rgb_array")
    assert par.render_mode == "rgb_array"
    par.reset(seed=0, options={"start": _far_starts(par)})
    frame = par.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    size = frame.shape[0] // par.world.n_rows
    colours = list(AGENT_COLOURS.values())
    for k, (row, col) in enumerate(par.agent_cells.values()):
        centre = frame[row * size + size // 2, col * size + size // 2]
        assert np.abs(centre.astype(int) - colours[k]).max() <= 2, (k, centre)
    par.close()
    par.close()  # idempotent

    text = module.parallel_env(render_mode="ansi")
    text.reset(seed=0, options={"start": _far_starts(text)})
    grid = text.render().splitlines()
    for k, (row, col) in enumerate(text.agent_cells.values()):
        assert grid[row][col] == "@1234567"[k]

    with pytest.warns(UserWarning, match="render_mode"):
        assert module.parallel_env().render() is None


def test_a_taken_treasure_disappears_from_the_picture():
    par = deep_sea_treasure_v0.parallel_env(render_mode="rgb_array")
    par.reset(seed=0, options={"start": {"submarine_0": (0, 0), "submarine_1": (2, 2)}})
    size = par.render().shape[0] // par.world.n_rows

    def beside_the_disc(frame, row, col):  # a pixel of the cell that no agent disc covers
        return frame[row * size + size // 2, col * size + size // 8].tolist()

    treasure_colour = beside_the_disc(par.render(), 3, 2)
    par.step({"submarine_0": SOUTH, "submarine_1": SOUTH})  # submarine_1 takes (3, 2), submarine_0 (1, 0)
    assert par.agents == []
    frame = par.render()
    assert beside_the_disc(frame, 3, 2) != treasure_colour
    assert beside_the_disc(frame, 3, 2) == beside_the_disc(frame, 0, 5), "drawn as open water"
    assert beside_the_disc(frame, 4, 3) == treasure_colour, "the others stay"
    everything = dict(zip(grids.DST_TREASURE_CELLS, par.treasures, strict=True))
    assert par.remaining_treasures == {
        cell: v for cell, v in everything.items() if cell not in {(1, 0), (3, 2)}
    }
    ansi = deep_sea_treasure_v0.parallel_env(render_mode="ansi")
    ansi.reset(seed=0, options={"start": {"submarine_0": (0, 1), "submarine_1": (0, 0)}})
    ansi.step({"submarine_0": WEST, "submarine_1": SOUTH})  # submarine_1 takes (1, 0)
    ansi.step({"submarine_0": SOUTH})  # submarine_0 swims into the empty cell
    assert ansi.render().splitlines()[1][0] == "1"  # both there; the later agent is drawn on top
    assert ansi._renderer().layout[1][0] == "."


@pytest.mark.parametrize("module", MODULES)
def test_docstring_sections(module):
    doc = module.raw_env.__doc__
    assert_doc_sections(doc)
    rows = re.findall(r"^\s*\| (\d) \|", doc_section(doc, "Reward Space"), flags=re.MULTILINE)
    assert len(rows) == module.parallel_env().reward_dim


@pytest.mark.parametrize("module", MODULES)
def test_momaland_style_module_api(module):
    assert module.raw_env is type(module.parallel_env())
    aec = module.env(max_cycles=7)
    assert aec.unwrapped.max_cycles == 7
    assert aec.metadata["is_parallelizable"] and aec.metadata["name"] == module.__name__.rsplit(".", 1)[1]
    with pytest.raises(AttributeError, match="before reset"):
        aec.agents


def test_the_aec_form_has_max_cycles_and_float32_overflowing_values_are_refused():
    from mo_lcs_envs.marl import deep_sea_treasure_v0, multi_maze_v0

    assert deep_sea_treasure_v0.env(max_cycles=7).max_cycles == 7
    assert multi_maze_v0.env().max_cycles == multi_maze_v0.parallel_env().max_cycles
    with pytest.raises(ValueError, match="float32"):
        deep_sea_treasure_v0.parallel_env(treasures=[1.0] * 9 + [1e39])
    with pytest.raises(ValueError, match="float32"):
        multi_maze_v0.parallel_env(final_rewards=(20, 1e39))


def test_state_before_reset_needs_a_reset_as_step_does():
    from mo_lcs_envs.marl import deep_sea_treasure_v0, multi_maze_v0

    for module in (deep_sea_treasure_v0, multi_maze_v0):
        with pytest.raises(ResetNeeded, match="reset"):
            module.parallel_env().state()
