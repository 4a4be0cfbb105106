"""Slow check of Q-learning on the thesis' Mountain Car (chapter 6), weights (1, 0): reach the goal."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents.q_learning import QLearning, QLearningConfig
from mo_lcs_envs.wrappers import DiscretizeObservation

PROBLEMS = 200
LIMIT = 1000  # the registered time limit: an episode of fewer steps reached the goal


@pytest.mark.slow
def test_mountain_car_reaches_the_goal_in_9_of_10_seeds_within_200_problems():
    reached, medians, greedy = [], [], []
    for seed in range(10):
        env = DiscretizeObservation(gym.make("MOMountainCarZeroThrottle-v0"))
        agent = QLearning(
            env.observation_space, env.action_space, config=QLearningConfig(weights=(1.0, 0.0)), seed=seed
        )
        steps = np.array(agent.learn(env, PROBLEMS).steps)
        reached.append(bool((steps < LIMIT).any()))
        medians.append(float(np.median(steps[-50:])))
        obs, _ = env.reset(seed=10_000 + seed)
        n, terminated, truncated = 0, False, False
        while not (terminated or truncated):
            obs, _, terminated, truncated, _ = env.step(agent.act(obs))
            n += 1
        greedy.append(n if terminated else None)
    print(f"goal reached: {sum(reached)}/10; median steps of the last 50 problems per seed: {medians}; "
          f"greedy episode after {PROBLEMS} problems: {greedy}")  # fmt: skip
    assert sum(reached) >= 9
    assert sum(g is not None for g in greedy) >= 9
