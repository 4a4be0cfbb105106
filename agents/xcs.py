"""XCS: Butz & Wilson's canonical multi-step classifier system, for scalar rewards (thesis §2.6.4).

A thin layer over :mod:`agents.lcs`: one weight, one objective. See ``docs/agents/xcs.md``.

>>> import gymnasium as gym
>>> from agents import XCS, XCSConfig
>>> obs_space, act_space = gym.spaces.MultiBinary(4), gym.spaces.Discrete(2)
>>> agent = XCS(obs_space, act_space, config=XCSConfig(n=100), seed=0)
>>> agent.act([0, 1, 1, 0]) in (0, 1)
True
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.config import XCSConfig
from agents.history import History
from agents.lcs.agent import LCSAgent
from agents.lcs.core import Weighting

__all__ = ["XCS", "History"]


class XCS(LCSAgent):
    """Canonical multi-step XCS for a scalar-reward Gymnasium env with a ``Discrete`` action space,
    configured by an :class:`~agents.config.XCSConfig`; the arguments are :class:`LCSAgent`'s, without
    ``reward_dim``. A vector-reward env must be scalarised first, e.g.
    ``mo_gymnasium.wrappers.LinearReward``.
    """

    config_class = XCSConfig
    kind = "xcs"

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        config: XCSConfig | None = None,
        seed: int | None = None,
        action_names: Any = None,
    ) -> None:
        super().__init__(
            observation_space, action_space, reward_dim=1, config=config, seed=seed, action_names=action_names
        )

    def _weighting(self) -> Weighting:
        return Weighting.single(1)

    def act(self, obs: Any, weights: Any = None) -> int:
        """The greedy action: the largest entry of the prediction array (``weights`` is ignored)."""
        pa = self.prediction_array(obs)
        return self._env_action(self.core.best(pa[0, :, 0]))

    def values(self, obs: Any) -> np.ndarray:
        """The prediction array ``PA[a]`` in ``obs`` (NaN where no classifier advocates ``a``)."""
        return self.prediction_array(obs)[0, :, 0]

    def _explained_action(self, obs: Any, pa: np.ndarray, weights: Any) -> tuple[int, str]:
        return self.act(obs), "the largest prediction"

    def learn(self, env: Any, n_problems: int, callback: Any = None, progress: bool = False) -> History:
        """Run ``n_problems`` explore problems; see :meth:`agents.lcs.agent.LCSAgent.learn`."""
        return super().learn(env, n_problems, callback=callback, progress=progress)
