"""Tabular epsilon-greedy Q-learning on a linearly scalarised reward, the baseline of thesis chapter 6.

``Q(s, a) <- Q(s, a) + alpha (r + gamma max_b Q(s', b) - Q(s, a))`` (Watkins 1989; Sutton & Barto 2018,
eq 6.8), with ``r = w . reward`` for a vector reward (weights ``w`` in the config) or the reward itself
when it is a scalar. A terminal transition bootstraps from 0; a truncated one (time limit) from ``s'``.
Observations are hashed into dense state indices at first sight, as for Pareto Q-learning.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents import _loading as loading
from agents._tabular import TabularAgent, argmax_random
from agents.config import QLearningConfig
from agents.lcs.backend import jit

__all__ = ["QLearning", "QLearningConfig"]

_INITIAL_STATES = 64


@jit
def _q_update(q, s, a, r, s_next, terminal, alpha, gamma):
    target = r
    if not terminal:
        best = q[s_next, 0]
        for b in range(1, q.shape[1]):
            if q[s_next, b] > best:
                best = q[s_next, b]
        target += gamma * best
    q[s, a] += alpha * (target - q[s, a])


class QLearning(TabularAgent):
    """Tabular epsilon-greedy Q-learning on a scalar (or linearly scalarised) reward.

    A scalar agent: it takes no ``reward_dim``. ``act(obs, weights)`` ignores ``weights`` (the
    scalarisation is fixed by the config) and returns the greedy action.
    """

    config_class = QLearningConfig
    VERSION = 1

    def __init__(self, observation_space: Any, action_space: Any, *, config: QLearningConfig | None = None,
                 seed: int | None = None) -> None:  # fmt: skip
        super().__init__(observation_space, action_space, config, seed)
        self._weights = (
            None if self.config.weights is None else np.asarray(self.config.weights, dtype=np.float64)
        )
        self.q = np.full((_INITIAL_STATES, self.n_actions), float(self.config.q_init))

    def _state(self, obs: Any) -> int:
        s = self.states.add(obs)
        if s >= len(self.q):
            grown = np.full((2 * len(self.q), self.n_actions), float(self.config.q_init))
            grown[: len(self.q)] = self.q
            self.q = grown
        return s

    def scalarise(self, reward: Any) -> float:
        """The scalar reward: ``weights . reward`` for a vector, the reward itself for a scalar."""
        r = np.asarray(reward, dtype=np.float64)
        if r.ndim == 0 or (r.size == 1 and self._weights is None):
            return float(r.reshape(-1)[0])
        if self._weights is None:
            raise ValueError(
                f"QLearning got a vector reward of {r.size} objectives: set QLearningConfig(weights=...) "
                "or scalarise the env (mo_gymnasium.wrappers.LinearReward)"
            )
        if r.size != self._weights.size:
            raise ValueError(f"the reward {reward!r} does not fit the weights {self.config.weights}")
        return float(self._weights @ r.reshape(-1))

    # ------------------------------------------------------------------------------ learning
    def _begin_episode(self) -> float:
        return 0.0

    def _greedy(self, s: int, u: float) -> int:
        return argmax_random(self.q[s], u)

    def _reward(self, reward: Any) -> float:
        return self.scalarise(reward)

    def _update(self, s: int, a: int, r: float, s_next: int, terminal: bool) -> None:
        _q_update(self.q, s, a, r, s_next, terminal, self.config.alpha, self.config.gamma)

    # ------------------------------------------------------------------------------ queries
    def q_values(self, obs: Any) -> np.ndarray:
        """``Q(s, .)`` for ``obs`` (``q_init`` everywhere for an observation never seen)."""
        s = self.states.get(obs)
        if s < 0:
            return np.full(self.n_actions, float(self.config.q_init))
        return self.q[s].copy()

    def act(self, obs: Any, weights: Any = None) -> int:
        """The greedy action (the first of equal values; ``weights`` is ignored: the agent is scalar)."""
        s = self.states.get(obs)
        if s < 0:
            return self.action_start
        return self.action_start + int(np.argmax(self.q[s]))

    # ------------------------------------------------------------------------------ persistence
    @classmethod
    def _rebuild(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> QLearning:
        observation_space, action_space = cls._spaces(meta)
        return cls(
            observation_space, action_space, config=QLearningConfig(**meta["config"]), seed=meta["seed"]
        )

    def _save_tables(self) -> dict[str, np.ndarray]:
        return {"q": self.q[: self.n_states]}

    def _load_tables(self, meta: dict[str, Any], arrays: dict[str, np.ndarray], n: int) -> None:
        q = loading.array(arrays, "q", "float", (n, self.n_actions))
        self.q = np.full((max(n, _INITIAL_STATES), self.n_actions), float(self.config.q_init))
        self.q[:n] = q
