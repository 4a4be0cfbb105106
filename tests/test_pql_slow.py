"""Slow acceptance check of Pareto Q-learning on MO-Gymnasium's own Deep Sea Treasure (docs/agents/pql.md)."""

from __future__ import annotations

import mo_gymnasium as mo_gym
import numpy as np
import pytest

from agents._pareto import hypervolume
from agents.pql import ParetoQLearning, ParetoQLearningConfig

EPISODES = 5000
CHUNK = 100
REF = np.array([0.0, -25.0])  # MO-Gymnasium's reference point, in its [treasure, time] order


@pytest.mark.slow
def test_exact_deep_sea_treasure_front_within_5000_episodes_in_10_of_10_seeds():
    env = mo_gym.make("deep-sea-treasure-v0")
    true = np.array(env.unwrapped.pareto_front(gamma=0.99))
    true = true[np.argsort(true[:, 0])]
    assert hypervolume(true, REF) == pytest.approx(360.40, abs=0.005)
    found = {}
    for seed in range(10):
        agent = ParetoQLearning(
            env.observation_space,
            env.action_space,
            reward_dim=2,
            config=ParetoQLearningConfig(gamma=0.99),
            seed=seed,
        )
        start, _ = env.reset(seed=seed)
        for done in range(CHUNK, EPISODES + 1, CHUNK):
            agent.learn(env, CHUNK)
            front = agent.predict_front(start)
            if front.shape == true.shape and np.allclose(front, true, rtol=1e-6, atol=0):  # float32 rewards
                found[seed] = done
                assert hypervolume(front, REF) == pytest.approx(360.40, abs=0.005)
                break
    print(f"episodes to the exact front per seed: {found}")
    assert len(found) == 10, found
