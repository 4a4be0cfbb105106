"""MOXCS: weights and neighbourhoods, interface, smoke runs, and the slow learning checks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, MOXCSConfig
from agents._pareto import non_dominated
from agents.lcs.classifiers import Newcomer
from agents.moxcs import evenly_spread_weights, neighbourhoods
from mo_lcs_envs.evaluation import op_rate


def test_weights_and_neighbours_of_the_thesis_example():
    """§4.2.1: N = 6 weights (0, 1), (0.2, 0.8), ..., (1, 0); T = 3 neighbours of (0, 1) are 1, 2, 3."""
    w = evenly_spread_weights(6, 2)
    assert np.allclose(w, [[0, 1], [0.2, 0.8], [0.4, 0.6], [0.6, 0.4], [0.8, 0.2], [1, 0]])
    nb = neighbourhoods(w, 3)
    assert nb[0].tolist() == [0, 1, 2]
    assert nb[3].tolist()[0] == 3 and set(nb[3].tolist()) in ({2, 3, 4},)
    assert np.linalg.norm(w[0] - w[1]) == pytest.approx(0.283, abs=1e-3)
    three = evenly_spread_weights(6, 3)
    assert three.shape == (6, 3) and np.allclose(three.sum(axis=1), 1.0)
    with pytest.raises(ValueError, match="admit"):
        evenly_spread_weights(7, 3)


def test_non_dominated():
    pts = np.array([[-1.0, 30.0], [-5.0, 50.0], [-6.0, 40.0], [-1.0, 30.0], [-2.0, 10.0]])
    assert non_dominated(pts).tolist() == [[-5.0, 50.0], [-1.0, 30.0]]


def test_config_presets_and_validation():
    cfg = MOXCSConfig.thesis_maze()
    assert (cfg.n, cfg.chi, cfg.mu, cfg.epsilon_0, cfg.theta_del, cfg.theta_sub) == (
        6000,
        0.8,
        0.001,
        0.05,
        200,
        20,
    )
    assert (cfg.do_ga_subsumption, cfg.theta_ga, cfg.n_weights) == (False, 500, 11)
    assert cfg.gamma == 0.9
    with pytest.raises(ValueError, match="n_neighbours"):
        MOXCSConfig(n_weights=2, n_neighbours=3)
    with pytest.raises(ValueError, match="beta"):
        MOXCSConfig(beta=0.0)
    with pytest.raises(Exception, match=r"frozen|cannot assign"):
        cfg.n = 3  # type: ignore[misc]


@pytest.mark.parametrize(
    "env_id,kwargs",
    [
        ("MOMaze4-v0", {}),
        ("MODeepSeaTreasure-v0", {}),
        ("MODeepSeaTreasureCorridor-v0", {}),
        ("MOTriFinalMaze-v0", {}),
        ("MODeepSeaTreasure-v0", {"scalarisation": "tchebycheff", "p_i": (0.0, -5.0)}),
    ],
    ids=["maze4", "dst-interval", "dstc", "tri-final", "dst-tchebycheff"],
)
def test_moxcs_smoke(env_id, kwargs):
    env = gym.make(env_id)
    k = env.unwrapped.reward_dim
    cfg = MOXCSConfig(n=600, **kwargs)
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=k, config=cfg, seed=0)
    history = agent.learn(env, 10)
    assert len(history.steps) == 10 and len(history.exploit_weight) == 10
    obs, _ = env.reset(seed=0)
    assert agent.act(obs, np.full(k, 1 / k)) in range(env.action_space.n)
    front = agent.predict_front(obs)
    assert front.ndim == 2 and front.shape[1] == k
    assert agent.track(obs, front[0]) in range(env.action_space.n)


def test_moxcs_learns_maze4_front_quickly():
    env, ev = gym.make("MOMaze4-v0"), gym.make("MOMaze4-v0")
    agent = MOXCS(
        env.observation_space, env.action_space, config=MOXCSConfig(n=8000, explore_exploit=False), seed=0
    )
    agent.learn(env, 100)
    assert op_rate(agent, ev, [[0.1, 0.9]], 0.9)[0] >= 0.6


def test_bad_inputs():
    with pytest.raises(TypeError, match="Box"):
        MOXCS(gym.spaces.Box(0.0, 1.0, (3,)), gym.spaces.Discrete(2))
    with pytest.raises(ValueError, match="reward_dim"):
        MOXCS(gym.spaces.MultiBinary(3), gym.spaces.Discrete(2), reward_dim=0)
    agent = MOXCS(gym.spaces.MultiBinary(3), gym.spaces.Discrete(2), config=MOXCSConfig(n=50))
    with pytest.raises(ValueError, match="weights"):
        agent.act(np.zeros(3, dtype=np.int8), np.ones(3))


# ------------------------------------------------------------------------------------------- slow
@pytest.mark.slow
@pytest.mark.parametrize("maze", ["4", "5", "6"])
def test_moxcs_op_on_the_mazes(maze, tmp_path):
    """Median of 10 seeds, %OP = 100 % for (0.1, 0.9) and >= 98 % over the 11 weights within 300/400/400
    problems (gamma 0.9); on Maze4 also THV >= 0.99 THV* within 600. The checks of the harness'
    experiment ``check-maze<N>-moxcs``; prints every seed's values."""
    from mo_lcs_envs.benchmark.thesis_tasks import run_checks

    name = f"check-maze{maze}-moxcs"
    _, _, measured = run_checks(name, tmp_path, seeds=10, workers=2)
    failures = []
    for check, got in measured:
        print(name, check.text(), "per seed:", got.values, "->", got.aggregate, got.verdict)
        if got.verdict != "reproduced":
            failures.append(f"{check.text()}: {got.aggregate}")
    assert not failures, failures


@pytest.mark.parametrize("scalarisation,expected", [("linear", {0, 2}), ("tchebycheff", {1})])
def test_act_follows_the_scalarisation(scalarisation, expected):
    """Three actions whose predicted returns form a concave front, A = (10, 0), B = (4, 4), C = (0, 10):
    no linear weight takes B, the Tchebycheff weight (0.5, 0.5) does."""
    cfg = MOXCSConfig(n=100, n_weights=1, n_neighbours=1, scalarisation=scalarisation)
    agent = MOXCS(spaces.MultiBinary(2), spaces.Discrete(3), reward_dim=2, config=cfg, seed=0)
    core = agent.core
    core.lo[:], core.hi[:] = [0.0, 0.0], [10.0, 10.0]
    for action, p in enumerate([(10.0, 0.0), (4.0, 4.0), (0.0, 10.0)]):
        a, b = core.rep.from_genes(np.array([2, 2]))  # '##'
        core.pop.add(Newcomer(a, b, action, 0, np.array(p), np.zeros(2), np.full(2, 0.5), 1.0), exp=5)
    assert agent.act(np.array([0, 1]), [0.5, 0.5]) in expected
    # With (6, 0) already collected, the episode's returns A (16, 0), B (10, 4), C (6, 10): Tchebycheff
    # now takes C; a linear preference is unchanged by a constant.
    after = agent.act(np.array([0, 1]), [0.5, 0.5], accrued=[6.0, 0.0], discount=1.0)
    assert after in ({2} if scalarisation == "tchebycheff" else expected)
    with pytest.raises(ValueError, match="accrued"):
        agent.act(np.array([0, 1]), [0.5, 0.5], accrued=[6.0])
    with pytest.raises(ValueError, match="discount"):
        agent.act(np.array([0, 1]), [0.5, 0.5], accrued=[6.0, 0.0], discount=0.0)


@pytest.mark.parametrize("name", ["p_i", "epsilon_i", "f_i"])
def test_per_objective_initial_values_need_one_value_per_objective(name):
    cfg = MOXCSConfig(n=100).replace(**{name: (1.0, 1.0, 1.0)})
    with pytest.raises(ValueError, match=f"config.{name} has 3 values for 2 objective"):
        MOXCS(spaces.MultiBinary(3), spaces.Discrete(2), reward_dim=2, config=cfg)


def test_thesis_step_vs_reward_preset_round_trips_through_a_file(tmp_path):
    """The per-objective tuples of §5.6.2 come back from the saved JSON as tuples, not lists."""
    env = gym.make("MOMaze4-v0")
    cfg = MOXCSConfig.thesis_step_vs_reward().replace(n=500)
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=1)
    agent.learn(env, 3)
    agent.save(tmp_path / "a.json")
    loaded = MOXCS.load(tmp_path / "a.json")
    assert loaded.config == cfg and loaded.config.epsilon_i == (0.001, 0.0001)
    assert loaded.config.child_initial == "crossover"


@pytest.mark.parametrize(
    ("name", "value"),
    [("p_i", float("nan")), ("p_i", "0.1"), ("epsilon_i", float("inf")), ("f_i", True), ("f_i", (True, 1.0)),
     ("epsilon_i", np.array([0.1, 0.2])), ("p_i", ())],
)  # fmt: skip
def test_initial_values_must_be_finite_numbers(name, value):
    with pytest.raises(ValueError, match=f"MOXCSConfig.{name} must be"):
        MOXCSConfig(**{name: value})
