"""What every native vector env shares: its spaces from one single env, per-copy generators seeded as
``seed + i``, the reset options per copy or broadcast, and the checks of a batch of actions."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.error import InvalidAction
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space


class NativeVectorEnv(VectorEnv):
    """``num_envs`` copies of ``gym.make(env_id, **kwargs)`` (one is made, ``self._single``, for its
    spaces, its limits and its checks); subclasses step the copies."""

    metadata: ClassVar[dict[str, Any]] = {
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": ["rgb_array"],
    }

    def __init__(self, env_id: str, num_envs: int, render_mode: str | None, kwargs: dict[str, Any]) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array' for a vector env, got {render_mode!r}")
        self._single = gym.make(env_id, **kwargs)
        env = self._single.unwrapped
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.single_observation_space = self._single.observation_space
        self.single_action_space = self._single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.reward_space = env.reward_space
        self.reward_dim = env.reward_dim
        self.max_episode_steps = int(self._single.spec.max_episode_steps or env.max_episode_steps)
        self._n_actions = int(self.single_action_space.n)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._ended = np.zeros(num_envs, dtype=bool)  # reset on the next step
        self._any_ended = False
        self._started = False
        self._everyone = np.ones(num_envs, dtype=bool)

    def close_extras(self, **kwargs: Any) -> None:
        self._single.close()

    def _seed(self, seed: int | Sequence[int | None] | None) -> None:
        """Copy ``i``'s generator: seeded ``seed + i`` (or ``seed[i]``), kept when None, as the single
        env's ``np_random``; every copy's episode restarts (the subclass sets ``_started``)."""
        super().reset(seed=seed if isinstance(seed, int) else None)
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or {self.num_envs} seeds, got {len(seeds)}")
        for i, s in enumerate(seeds):
            if s is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(s)[0]
        self._elapsed[:] = 0
        self._ended[:] = False
        self._any_ended = False

    def _start_options(self, options: dict[str, Any] | None) -> list[Any]:
        """``options["start"]`` for each copy: one cell for all, or a list of one cell (or None) per copy."""
        options = dict(options or {})
        unknown = sorted(set(options) - {"start"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; this vector env takes ['start']")
        start = options.get("start")
        per_copy = isinstance(start, list | tuple) and len(start) == self.num_envs and (
            all(c is None or isinstance(c, list | tuple | np.ndarray) for c in start)
        )  # fmt: skip
        return list(start) if per_copy else [start] * self.num_envs

    def _checked(self, actions: Any) -> np.ndarray:
        """``actions`` as ``num_envs`` int64 actions of the single env's ``Discrete`` space."""
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        a = np.asarray(actions)
        if a.dtype != np.int64:
            if a.dtype.kind not in "iu":
                raise InvalidAction(f"actions must be {self.num_envs} integers, got {actions!r}")
            a = a.astype(np.int64)
        if a.shape != (self.num_envs,):
            raise InvalidAction(f"actions must be {self.num_envs} integers, got {actions!r}")
        if np.count_nonzero(a.view(np.uint64) >= self._n_actions):  # a negative action wraps to a huge one
            raise InvalidAction(f"actions must lie in [0, {self._n_actions}), got {actions!r}")
        return a
