"""A third party's agents, known to the harness only as module:Class (tests put this folder on the path)."""

from __future__ import annotations

import os
import time

import numpy as np


class AlwaysEast:
    """Only ``act``: the protocol needs nothing else."""

    def act(self, obs, weights):
        return 1


class SlowLearner:
    """A learner that records how much it learned; dies on one seed when asked (to test resuming), raises
    on one (to test that the other seeds are kept), or sleeps first (to test interrupts)."""

    def __init__(
        self,
        observation_space,
        action_space,
        reward_dim,
        seed=0,
        die_on_seed=None,
        raise_on_seed=None,
        sleep=0.0,
    ):
        self.action_space, self.seed = action_space, seed
        self.rng = np.random.default_rng(seed)
        self.die_on_seed, self.raise_on_seed, self.sleep = die_on_seed, raise_on_seed, sleep

    def learn(self, env, n_problems):
        if self.die_on_seed == self.seed and os.environ.get("MO_LCS_TEST_DIE") == "1":
            os._exit(3)  # a hard kill: no cleanup, no exception
        if self.raise_on_seed == self.seed:
            raise RuntimeError(f"seed {self.seed} failed on purpose")
        time.sleep(self.sleep)
        for _ in range(n_problems):
            env.reset(seed=int(self.rng.integers(2**31)))
            for _ in range(5):
                *_, terminated, truncated, _ = env.step(int(self.rng.integers(self.action_space.n)))
                if terminated or truncated:
                    break

    def act(self, obs, weights):
        return int(self.rng.integers(self.action_space.n))
