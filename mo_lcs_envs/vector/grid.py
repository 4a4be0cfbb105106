"""Many copies of one grid world stepped together by array indexing: the native vector env of every grid id.

A grid world's transitions are tabulated (:meth:`mo_lcs_envs.core.GridWorld.transition_tables`), so a
step of ``N`` copies is a handful of numpy lookups over their states: no Python per copy except for the
copies that start a new episode, each of which draws its start cell from its own generator exactly as a
single env would. Copy ``i`` reset with ``seed`` is the single env reset with ``seed + i``, and it then
follows that env's trajectory step for step (``tests/test_vector.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from mo_lcs_envs.vector.native import NativeVectorEnv


class GridVectorEnv(NativeVectorEnv):
    """``num_envs`` copies of ``gym.make(env_id, **kwargs)`` for a grid-world id.

    The time limit applies per copy (``truncated`` once a copy has taken ``max_episode_steps`` steps);
    a copy whose episode ended is reset on its next step (Gymnasium's next-step autoreset: that step
    returns the new episode's first observation, a zero reward and no termination). ``reset(options=...)``
    takes ``{"start": (row, col)}`` for every copy or ``{"start": [cell_0, ..., cell_{N-1}]}``, one per
    copy (None: the env's own start rule).
    """

    def __init__(self, env_id: str, num_envs: int, *, render_mode: str | None = None, **kwargs: Any) -> None:
        super().__init__(env_id, num_envs, render_mode, kwargs)
        grid = self._single.unwrapped
        self._grid = grid
        tables = grid.transition_tables()
        self._next = tables.next_state.ravel()  # [state * n_actions + action]
        self._reward = tables.reward
        self._terminal = tables.terminal
        self._obs = tables.observation
        self._cell = tables.cell
        self._neighbors = tables.neighbors
        self._n_open, self._start = tables.n_open, tables.start
        self._states = np.zeros(num_envs, dtype=np.int64)

    # ------------------------------------------------------------------------------------------ API
    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        self._seed(seed)
        for i, cell in enumerate(self._start_options(options)):
            self._states[i] = self._start_state(i, cell)
        self._started = True
        return self._obs.take(self._states, axis=0), self._info(self._states)

    def step(self, actions: Any):
        actions = self._checked(actions)
        states = self._next.take(self._states * self._n_actions + actions)
        restart = self._ended.nonzero()[0] if self._any_ended else None
        if restart is None:
            pass
        elif self._start is not None:
            states[restart] = self._start
        else:  # each restarted copy draws its start from its own generator, as the single env does
            rngs, n_open = self._rngs, self._n_open
            for i in restart.tolist():
                states[i] = rngs[i].integers(n_open)  # type: ignore[union-attr]
        self._states = states
        rewards = self._reward.take(states, axis=0)
        terminated = self._terminal.take(states)
        elapsed = self._elapsed
        elapsed += 1
        if restart is not None:
            rewards[restart] = 0.0
            terminated[restart] = False
            elapsed[restart] = 0
        truncated = elapsed >= self.max_episode_steps
        self._ended = ended = terminated | truncated
        self._any_ended = np.count_nonzero(ended) > 0
        return self._obs.take(states, axis=0), rewards, terminated, truncated, self._info(states)

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self._grid.draw([self._cell[s]]) for s in self._states)

    # ------------------------------------------------------------------------------------ internals
    def _start_state(self, i: int, cell: Any) -> int:
        """Copy ``i``'s first state: ``cell``, or the env's start rule drawn from the copy's generator."""
        if cell is not None:
            return self._grid.state_of(tuple(cell))
        if self._start is not None:
            return self._start
        return int(self._rngs[i].integers(self._n_open))  # type: ignore[union-attr]

    def _info(self, states: np.ndarray) -> dict[str, np.ndarray]:
        every = self._everyone
        return {"cell": self._cell.take(states), "_cell": every.copy(), "neighbors": self._neighbors.take(states),
                "_neighbors": every.copy()}  # fmt: skip
