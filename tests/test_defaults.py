"""Every agent's default config learns its first thesis benchmark as its docs page reports.

A user who takes the defaults (a config built with no arguments, or only ``gamma``) must get the
baseline the docs describe, not a preset-only figure. One seeded run per agent, with the budget and the
figure of its docs page; the ten-seed versions are the slow tests named in each docstring.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import (
    MOXCS,
    XCS,
    MOXCSConfig,
    ParetoQLearning,
    ParetoQLearningConfig,
    ParetoXCS,
    ParetoXCSConfig,
    QLearning,
    QLearningConfig,
    XCSConfig,
)
from mo_lcs_envs.evaluation import evaluate, op_rate
from mo_lcs_envs.wrappers import DiscretizeObservation


def test_pareto_xcs_defaults_learn_maze4():
    """benchmarks/RESULTS.md (Mazes, ParetoXCS): THV / THV* 0.989 (median of 10 seeds) at 200 problems,
    1.000 from 600 (slow: tests/test_pareto_xcs_slow.py)."""
    env = gym.make("MOMaze4-v0")
    agent = ParetoXCS(
        env.observation_space, env.action_space, reward_dim=2, config=ParetoXCSConfig(gamma=0.9), seed=1
    )
    agent.learn(env, 200)
    result = evaluate(agent, env, gamma=0.9)
    assert result["thv_ratio"] >= 0.99 and result["op_per_weight"][1] == 1.0, result


def test_moxcs_defaults_learn_maze4():
    """benchmarks/RESULTS.md (Mazes, MOXCS): median %OP(0.1, 0.9) 100 % from 150 problems, every weight
    from 200 (slow: tests/test_moxcs.py::test_moxcs_op_on_the_mazes)."""
    env = gym.make("MOMaze4-v0")
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=MOXCSConfig(), seed=0)
    for _ in range(4):  # in chunks of 50, as the harness evaluates (each call draws its own env seed)
        agent.learn(env, 50)
    result = evaluate(agent, env, gamma=0.9)
    assert result["op_per_weight"][1] == 1.0 and result["thv_ratio"] >= 0.99, result


def test_xcs_defaults_learn_maze4():
    """benchmarks/RESULTS.md (Mazes, XCS): optimal from every open cell within 200 problems in most seeds
    (LinearReward (0.5, 0.5), gamma 0.71; slow:
    tests/test_xcs.py::test_xcs_learns_the_optimal_scalar_policy)."""
    weight = np.array([0.5, 0.5])
    env = LinearReward(gym.make("MOMaze4-v0"), weight=weight)
    agent = XCS(env.observation_space, env.action_space, config=XCSConfig(), seed=0)
    agent.learn(env, 200)
    assert op_rate(agent, gym.make("MOMaze4-v0"), weight[None, :], 0.71)[0] == 1.0


def test_pql_defaults_find_the_deep_sea_treasure_front():
    """benchmarks/RESULTS.md (Deep Sea Treasure, Pareto Q-learning): the exact front of MO-Gymnasium's
    deep-sea-treasure-v0 from the start, gamma 0.99, after 1,500-3,600 episodes (slow:
    tests/test_pql_slow.py, 10 seeds)."""
    import mo_gymnasium as mo_gym

    env = mo_gym.make("deep-sea-treasure-v0")
    agent = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2,
                            config=ParetoQLearningConfig(gamma=0.99), seed=0)  # fmt: skip
    start, _ = env.reset(seed=0)
    for _ in range(15):  # in chunks of 100, as the slow test checks (each call draws its own env seed)
        agent.learn(env, 100)
    true = np.array(env.unwrapped.pareto_front(gamma=0.99))
    true = true[np.argsort(true[:, 0])]
    found = agent.predict_front(start)
    assert found.shape == true.shape and np.allclose(found, true, rtol=1e-6, atol=0), found


def test_q_learning_defaults_reach_the_mountain_car_goal():
    """benchmarks/RESULTS.md (Mountain Car, Q-learning): the goal within 200 problems in 10 of 10 seeds,
    and a greedy episode reaches it (weights (1, 0) on the 12 x 20 bins; slow:
    tests/test_q_learning_slow.py)."""
    env = LinearReward(
        DiscretizeObservation(gym.make("MOMountainCarZeroThrottle-v0")), weight=np.array([1.0, 0.0])
    )
    agent = QLearning(env.observation_space, env.action_space, config=QLearningConfig(), seed=0)
    steps = np.array(agent.learn(env, 200).steps)
    assert (steps < 1000).any()
    obs, _ = env.reset(seed=10_000)
    for n in range(1, 1001):  # noqa: B007 - the assert below names the last step
        obs, _, terminated, truncated, _ = env.step(agent.act(obs))
        if terminated or truncated:
            break
    assert terminated, f"the greedy episode did not reach the goal in {n} steps"
