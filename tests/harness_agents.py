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


def tell_the_test(message: str) -> None:
    """Send ``message`` to the datagram socket the test listens on (``MO_LCS_TEST_SOCKET``)."""
    import socket

    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as sender:
        sender.sendto(message.encode(), os.environ["MO_LCS_TEST_SOCKET"])


class HeldInLearn(EpisodeLearner):
    """At its first ``learn``, tells the test it is learning (``learning <pid>``), then waits until the
    test opens the FIFO ``MO_LCS_TEST_RELEASE`` for writing before it learns on: a worker released after
    its run was stopped would finish its seed and write the result."""

    def learn(self, env, n_problems):
        import select

        if self.calls:
            return super().learn(env, n_problems)
        self.calls.append(n_problems)

        # open to read first, so that the test finds it waiting once told; select returns when the test
        # has opened the FIFO to write and closed it again (a new reader sees no end before a writer)
        release = os.open(os.environ["MO_LCS_TEST_RELEASE"], os.O_RDONLY | os.O_NONBLOCK)
        try:
            tell_the_test(f"learning {os.getpid()}")
            select.select([release], [], [])
        finally:
            os.close(release)
        super().learn(env, n_problems)


class VideoHeld(EpisodeLearner):
    """Holds the rollout video's writer at a known point: its process's MP4 writer (imageio's
    ``mimwrite``, which ``save_mp4`` calls with the temporary beside ``rollout.mp4``) writes a first
    chunk into the temporary, tells the test ``writing <pid> <temporary>``, and waits for a signal.
    Installed when the agent is built, so in the worker that draws the video."""

    def __init__(self, action_space, seed=0):
        super().__init__(action_space, seed)
        import imageio.v2

        imageio.v2.mimwrite = _held_mimwrite


def _held_mimwrite(path, frames, **kwargs):
    import signal

    Path(path).write_bytes(b"\x00\x00\x00\x18ftypmp42")  # what an encoder has written by then
    tell_the_test(f"writing {os.getpid()} {path}")
    while True:
        signal.pause()  # until the signal the test sends (a worker stops on SIGTERM)


class RaisesInside(EpisodeLearner):
    """Raises a ``ValueError`` of its own inside ``act`` or ``learn`` (``where``): the agent's error, not a
    mistake of the command line."""

    def __init__(self, action_space, where="act", seed=0):
        super().__init__(action_space, seed)
        self.where = where

    def learn(self, env, n_problems):
        if self.where == "learn":
            raise ValueError("a bug inside the agent's learn")
        super().learn(env, n_problems)

    def act(self, obs, weights):
        if self.where == "act":
            raise ValueError("a bug inside the agent's act")
        return 0
