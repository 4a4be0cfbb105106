"""Agents that show how the harness calls them (its budgets, its constructor, its worker processes), for
tests/test_benchmark.py (known to the harness as module:Class; the tests put this folder on the path)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from mo_lcs_envs.benchmark.threads import THREAD_VARIABLES


class EpisodeLearner:
    """Counts problems only: ``learn(env, n_problems)`` plays random episodes."""

    def __init__(self, action_space, seed=0):
        self.action_space, self.rng = action_space, np.random.default_rng(seed)
        self.calls: list[int] = []

    def learn(self, env, n_problems):
        self.calls.append(n_problems)
        for _ in range(n_problems):
            env.reset(seed=int(self.rng.integers(2**31)))
            while True:
                *_, terminated, truncated, _ = env.step(int(self.rng.integers(self.action_space.n)))
                if terminated or truncated:
                    break

    def act(self, obs, weights):
        return 0


class StepLearner(EpisodeLearner):
    """Takes a step budget too, ``learn(env, n_problems=None, *, n_steps=None)``, and stops mid-episode."""

    def __init__(self, action_space, seed=0):
        super().__init__(action_space, seed)
        self.obs = None

    def learn(self, env, n_problems=None, *, n_steps=None):
        if n_steps is None:
            return super().learn(env, n_problems)
        for _ in range(n_steps):
            if self.obs is None:
                self.obs, _ = env.reset(seed=int(self.rng.integers(2**31)))
            self.obs, _, terminated, truncated, _ = env.step(int(self.rng.integers(self.action_space.n)))
            if terminated or truncated:
                self.obs = None


class Idle(EpisodeLearner):
    """A learner whose ``learn`` takes no step: a step budget can never be met."""

    def learn(self, env, n_problems):
        pass


class EnvTaker:
    """Asks for the env itself (an ``env`` parameter), as a deep agent that reads its spaces does."""

    def __init__(self, env, seed=0):
        self.env, self.n = env, env.action_space.n

    def act(self, obs, weights):
        return 1 % self.n


class Pretrained:
    """Loads what it knows in its constructor (its ``path``): learns nothing, so ``problems=0`` scores it."""

    def __init__(self, path, seed=0):
        self.action = int(json.loads(Path(path).read_text())["action"])

    def act(self, obs, weights):
        return self.action


class Recorder(EpisodeLearner):
    """Writes what its process was given (the thread-count variables) to ``record/seed_<k>.json``."""

    def __init__(self, action_space, record, seed=0):
        super().__init__(action_space, seed)
        self.record, self.seed = Path(record), seed

    def learn(self, env, n_problems):
        values = {name: os.environ.get(name) for name in THREAD_VARIABLES}
        (self.record / f"seed_{self.seed}.json").write_text(json.dumps({"pid": os.getpid(), **values}))
        super().learn(env, n_problems)


class Closing(EpisodeLearner):
    """Counts its ``close()`` calls in a file (the harness closes an agent after its last snapshot)."""

    def __init__(self, action_space, record, seed=0):
        super().__init__(action_space, seed)
        self.record = Path(record)

    def close(self):
        with open(self.record, "a") as handle:
            handle.write("closed\n")
