"""Many copies of one grid world stepped together by array indexing: the native vector env of every grid id.

A grid world's transitions are tabulated (:meth:`mo_lcs_envs.core.GridWorld.transition_tables`), so a
step of ``N`` copies is a handful of numpy lookups over their states: no Python per copy except for the
copies that start a new episode, each of which draws its start cell from its own generator exactly as a
single env would. Copy ``i`` reset with ``seed`` is the single env reset with ``seed + i``, and it then
follows that env's trajectory step for step (``tests/test_vector.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.error import InvalidAction
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space


class GridVectorEnv(VectorEnv):
    """``num_envs`` copies of ``gym.make(env_id, **kwargs)`` for a grid-world id.

    The time limit applies per copy (``truncated`` once a copy has taken ``max_episode_steps`` steps);
    a copy whose episode ended is reset on its next step (Gymnasium's next-step autoreset: that step
    returns the new episode's first observation, a zero reward and no termination). ``reset(options=...)``
    takes ``{"start": (row, col)}`` for every copy or ``{"start": [cell_0, ..., cell_{N-1}]}``, one per
    copy (None: the env's own start rule).
    """

    metadata: ClassVar[dict[str, Any]] = {
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": ["rgb_array"],
    }

    def __init__(self, env_id: str, num_envs: int, *, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array' for a vector env, got {render_mode!r}")
        self._single = gym.make(env_id, **kwargs)
        grid = self._single.unwrapped
        self._grid = grid
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.single_observation_space = self._single.observation_space
        self.single_action_space = self._single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.reward_space = grid.reward_space
        self.reward_dim = grid.reward_dim
        self.max_episode_steps = int(self._single.spec.max_episode_steps or grid.max_episode_steps)
        tables = grid.transition_tables()
        self._next = tables.next_state
        self._reward = tables.reward
        self._terminal = tables.terminal
        self._obs = tables.observation
        self._cell = tables.cell
        self._neighbors = tables.neighbors
        self._n_open, self._start = tables.n_open, tables.start
        self._n_actions = int(self.single_action_space.n)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._states = np.zeros(num_envs, dtype=np.int64)
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._ended = np.zeros(num_envs, dtype=bool)  # reset on the next step
        self._started = False
        self._everyone = np.ones(num_envs, dtype=bool)

    # ------------------------------------------------------------------------------------------ API
    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        seeds = self._seeds(seed)
        starts = self._start_cells(options)
        for i in range(self.num_envs):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
            self._states[i] = self._start_state(i, starts[i])
        self._elapsed[:] = 0
        self._ended[:] = False
        self._started = True
        return self._obs[self._states], self._info(self._states)

    def step(self, actions: Any):
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = self._checked(actions)
        states = self._next[self._states, actions]
        ended = self._ended
        for i in np.flatnonzero(ended):  # the copies that start their next episode on this step
            states[i] = self._start_state(i, None)
        self._states = states
        rewards = self._reward[states]
        terminated = self._terminal[states]
        self._elapsed += 1
        if ended.any():
            rewards[ended] = 0.0
            terminated[ended] = False
            self._elapsed[ended] = 0
        truncated = self._elapsed >= self.max_episode_steps
        self._ended = terminated | truncated
        return self._obs[states], rewards, terminated, truncated, self._info(states)

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self._grid.draw([self._cell[s]]) for s in self._states)

    def close_extras(self, **kwargs: Any) -> None:
        self._single.close()

    # ------------------------------------------------------------------------------------ internals
    def _seeds(self, seed: Any) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, int):
            return [seed + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed must be an int or {self.num_envs} seeds, got {len(seeds)}")
        return seeds

    def _start_cells(self, options: dict[str, Any] | None) -> list[Any]:
        options = dict(options or {})
        unknown = sorted(set(options) - {"start"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; this vector env takes ['start']")
        start = options.get("start")
        per_copy = isinstance(start, list | tuple) and len(start) == self.num_envs and (
            all(c is None or isinstance(c, list | tuple | np.ndarray) for c in start)
        )  # fmt: skip
        return list(start) if per_copy else [start] * self.num_envs

    def _start_state(self, i: int, cell: Any) -> int:
        """Copy ``i``'s first state: ``cell``, or the env's start rule drawn from the copy's generator."""
        if cell is not None:
            return self._grid.state_of(tuple(cell))
        if self._start is not None:
            return self._start
        return int(self._rngs[i].integers(self._n_open))  # type: ignore[union-attr]

    def _checked(self, actions: Any) -> np.ndarray:
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or a.dtype.kind not in "iu":
            raise InvalidAction(f"actions must be {self.num_envs} integers, got {actions!r}")
        if a.size and (a.min() < 0 or a.max() >= self._n_actions):
            raise InvalidAction(f"actions must lie in [0, {self._n_actions}), got {actions!r}")
        return a

    def _info(self, states: np.ndarray) -> dict[str, np.ndarray]:
        return {"cell": self._cell[states], "_cell": self._everyone.copy(), "neighbors": self._neighbors[states],
                "_neighbors": self._everyone.copy()}  # fmt: skip
