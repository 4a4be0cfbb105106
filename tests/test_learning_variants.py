"""The opt-in learning variants of XCS and MOXCS: lambda-returns at the end of an explore problem
(``trace_lambda``, ``trace_cut``): their bounds, the targets they compute, and that they run the same
on both paths."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, XCSConfig
from agents.lcs import backend
from agents.lcs.traces import lambda_targets

needs_numba = pytest.mark.skipif(not backend.NUMBA_AVAILABLE, reason="numba is not installed")


@pytest.mark.parametrize("config_class", [XCSConfig, MOXCSConfig])
@pytest.mark.parametrize("value", [-0.1, 1.5, float("nan"), "x", True])
def test_trace_lambda_outside_its_bounds_is_refused(config_class, value):
    with pytest.raises(ValueError, match="trace_lambda"):
        config_class(trace_lambda=value)


@pytest.mark.parametrize("config_class", [XCSConfig, MOXCSConfig])
def test_trace_cut_must_be_a_bool(config_class):
    with pytest.raises(ValueError, match="trace_cut"):
        config_class(trace_cut="False")
    assert config_class(trace_lambda=1, trace_cut=np.bool_(True)).trace_cut is True


def test_defaults_keep_the_one_step_target():
    assert XCSConfig().trace_lambda == 0.0 and MOXCSConfig().trace_lambda == 0.0


REWARDS = np.array([[0.0], [0.0], [10.0]])
VALUES = np.array([[[4.0]], [[6.0]]])  # the successor of step 0 predicts 4, of step 1 6
ALL_GREEDY = np.ones((2, 1), dtype=bool)


def test_lambda_one_is_the_monte_carlo_return():
    out = lambda_targets(REWARDS, VALUES, ALL_GREEDY, 1.0, 0.5, terminated=True)
    assert out[:, 0, 0].tolist() == [2.5, 5.0, 10.0]


def test_lambda_zero_is_the_one_step_target():
    out = lambda_targets(REWARDS, VALUES, ALL_GREEDY, 0.0, 0.5, terminated=True)
    assert out[:, 0, 0].tolist() == [2.0, 3.0, 10.0]


def test_lambda_mixes_and_truncation_bootstraps():
    out = lambda_targets(REWARDS, VALUES, ALL_GREEDY, 0.5, 0.5, terminated=True)
    g1 = 0.5 * (0.5 * 6.0 + 0.5 * 10.0)
    assert out[:, 0, 0].tolist() == [0.5 * (0.5 * 4.0 + 0.5 * g1), g1, 10.0]
    truncated = lambda_targets(REWARDS, VALUES, ALL_GREEDY, 1.0, 0.5, terminated=False)
    assert truncated[:, 0, 0].tolist() == [0.5 * 0.5 * 6.0, 0.5 * 6.0]  # the last set does not learn


def test_the_cut_bootstraps_after_a_non_greedy_action():
    cut = np.array([[False], [True]])  # the action of step 1 was not the weight's greedy one
    out = lambda_targets(REWARDS, VALUES, cut, 1.0, 0.5, terminated=True)
    assert out[:, 0, 0].tolist() == [0.5 * 4.0, 5.0, 10.0]


def test_every_weight_gets_its_own_return():
    rewards = np.array([[1.0, -1.0], [5.0, -1.0]])
    values = np.array([[[2.0, -1.0], [4.0, -3.0]]])  # two weights, two objectives
    greedy = np.array([[True, False]])
    out = lambda_targets(rewards, values, greedy, 1.0, 1.0, terminated=True)
    assert out[0].tolist() == [[6.0, -2.0], [5.0, -4.0]]
    assert out[1].tolist() == [[5.0, -1.0], [5.0, -1.0]]


def _maze_xcs(config):
    env = LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
    return env, XCS(env.observation_space, env.action_space, config=config, seed=1)


def test_traced_xcs_learns_the_maze():
    env, agent = _maze_xcs(XCSConfig(n=800, trace_lambda=0.8, explore_exploit=False))
    history = agent.learn(env, 300)
    assert np.mean(history.steps[-50:]) < np.mean(history.steps[:50])
    assert agent.core.t == sum(history.steps)


def _run(kind):
    if kind == "xcs":
        env, agent = _maze_xcs(XCSConfig(n=200, theta_ga=5, trace_lambda=0.9, trace_cut=True))
    else:
        env = gym.make("MODeepSeaTreasure-v0")
        cfg = MOXCSConfig(n=400, n_weights=3, n_neighbours=2, theta_ga=5, s_0=2, trace_lambda=1.0,
                          scalarisation="tchebycheff", accrued=True, gamma=1.0)  # fmt: skip
        agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=3)
    history = agent.learn(env, 30)
    return history, agent.core.pop.arrays()


@needs_numba
@pytest.mark.parametrize("kind", ["xcs", "moxcs"])
def test_traced_problems_are_the_same_on_both_paths(kind):
    with backend.use_numba(True):
        h_nb, pop_nb = _run(kind)
    with backend.use_numba(False):
        h_np, pop_np = _run(kind)
    assert h_nb.steps == h_np.steps and h_nb.exploit_steps == h_np.exploit_steps
    for name in pop_nb:
        assert np.array_equal(pop_nb[name], pop_np[name]), name
