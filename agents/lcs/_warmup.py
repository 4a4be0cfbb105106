"""The helper process that compiles an LCS agent's kernels into numba's cache (see :mod:`.backend`).

Run as ``python -m agents.lcs._warmup`` with a pickled request on stdin: the agent's class and the
arguments that rebuild it (spaces, reward dimension, config). It builds that agent, runs it on a
synthetic env of the same spaces (random observations and rewards: the kernels' argument types are all
that matters, not what is learned), then writes the marker file that tells later processes the cache is
warm. Helpers take turns on one lock in the cache folder, so a second one finds the work done.
"""

from __future__ import annotations

import importlib
import os
import pickle
import sys
from typing import Any

import gymnasium as gym
import numpy as np


class SyntheticEnv(gym.Env):
    """Random observations from ``observation_space``, random rewards, episodes of at most 20 steps."""

    def __init__(self, observation_space: Any, action_space: Any, reward_dim: int | None) -> None:
        self.observation_space, self.action_space = observation_space, action_space
        self.reward_dim = reward_dim
        self.rng = np.random.default_rng(0)
        self.observation_space.seed(0)
        self.t = 0

    def reset(self, *, seed: int | None = None, options: Any = None) -> tuple[Any, dict]:
        self.t = 0
        return self.observation_space.sample(), {}

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict]:
        self.t += 1
        if self.reward_dim is None:
            reward: Any = float(self.rng.uniform(-1.0, 1.0))
        else:
            reward = self.rng.uniform(-1.0, 1.0, self.reward_dim).astype(np.float32)
        terminated = bool(self.rng.random() < 0.2)
        return self.observation_space.sample(), reward, terminated, self.t >= 20, {}


def exercise(agent: Any, reward_dim: int | None) -> None:
    """Call everything of ``agent`` that runs compiled: explore and exploit problems, act, explain."""
    env = SyntheticEnv(agent.observation_space, agent.action_space, reward_dim)
    agent.learn(env, 3)
    obs, _ = env.reset()
    if reward_dim is None:
        agent.act(obs)
    else:
        agent.act(obs, np.full(reward_dim, 1.0 / reward_dim))
        if hasattr(agent, "predict_front"):
            agent.predict_front(obs)
    agent.explain(obs)


def main() -> int:
    from agents.lcs import backend

    request = pickle.loads(sys.stdin.buffer.read())
    marker = backend.marker_path(request["key"])
    if marker is None:
        print("numba reports no cache folder for the operators", file=sys.stderr)
        return 3
    marker.parent.mkdir(parents=True, exist_ok=True)
    # One lock for the whole cache folder: helpers for other agents compile mostly the same operators,
    # so the second finds them cached instead of compiling them again beside the first.
    with open(marker.parent / "mo-lcs-compile.lock", "a") as lock:
        try:
            import fcntl

            fcntl.flock(lock, fcntl.LOCK_EX)  # a second helper waits here, then finds the marker
        except ImportError:  # pragma: no cover - no flock (Windows): helpers may compile twice
            pass
        if marker.exists():
            return 0
        module, qualname = request["class"]
        cls = importlib.import_module(module)
        for part in qualname.split("."):
            cls = getattr(cls, part)
        agent = cls(request["observation_space"], request["action_space"], seed=0, **request["kwargs"])
        exercise(agent, request["kwargs"].get("reward_dim"))
        temporary = marker.with_name(f"{marker.name}.{os.getpid()}.tmp")
        temporary.write_text("compiled\n")
        os.replace(temporary, marker)
    return 0


if __name__ == "__main__":
    sys.exit(main())
