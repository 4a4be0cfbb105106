"""MOXCS: XCS with MOEA/D's decomposition into weighted sub-problems (thesis chapter 4, §4.2.1).

A thin layer over :mod:`agents.lcs`: ``n_weights`` evenly spread weight vectors over ``reward_dim``
objectives, each with its own classifiers (vector prediction, error and fitness), all learning from
every transition. See ``docs/agents/moxcs.md``.
"""

from __future__ import annotations

import math
from itertools import combinations
from typing import Any

import numpy as np

from agents._checks import preference
from agents._pareto import non_dominated
from agents.config import MOXCSConfig
from agents.lcs.agent import VectorLCSAgent
from agents.lcs.core import Weighting

__all__ = ["MOXCS", "evenly_spread_weights", "neighbourhoods"]


def evenly_spread_weights(n_weights: int, n_objectives: int) -> np.ndarray:
    """``n_weights`` weight vectors evenly spread on the simplex (Das & Dennis' lattice, as MOEA/D).

    Two objectives: ``(i / (n - 1), 1 - i / (n - 1))`` for ``i = 0 .. n - 1``, from ``(0, 1)`` to
    ``(1, 0)`` as in thesis §4.2.1. More objectives: the lattice with ``H`` divisions, which has
    ``C(H + m - 1, m - 1)`` points; ``n_weights`` must be one of those counts.
    """
    m = int(n_objectives)
    if m < 1:
        raise ValueError(f"need at least one objective, got {n_objectives}")
    if m == 1:
        if n_weights != 1:
            raise ValueError("a single objective has exactly one weight vector")
        return np.ones((1, 1))
    if m == 2:
        if n_weights == 1:
            return np.full((1, 2), 0.5)
        first = np.arange(n_weights) / (n_weights - 1)
        return np.stack([first, 1.0 - first], axis=1)
    counts = {}
    for h in range(1, 200):
        points = [
            np.diff(np.concatenate([[-1], np.array(c), [h + m - 1]])) - 1
            for c in combinations(range(h + m - 1), m - 1)
        ]
        counts[len(points)] = h
        if len(points) == n_weights:
            return np.array(points, dtype=np.float64)[::-1] / h
        if len(points) > n_weights:
            break
    raise ValueError(
        f"{n_objectives} objectives admit evenly spread weight sets of {sorted(counts)} vectors, "
        f"not {n_weights}"
    )


def neighbourhoods(weights: np.ndarray, n_neighbours: int) -> np.ndarray:
    """Each weight's ``n_neighbours`` nearest weights by Euclidean distance, itself first (§4.2.1)."""
    dist = np.linalg.norm(weights[:, None, :] - weights[None, :, :], axis=2)
    return np.argsort(dist, axis=1, kind="stable")[:, :n_neighbours]


class MOXCS(VectorLCSAgent):
    """Multi-objective XCS for a vector-reward Gymnasium env with a ``Discrete`` action space, configured
    by a :class:`~agents.config.MOXCSConfig` (the arguments are :class:`~agents.lcs.agent.LCSAgent`'s).

    ``act(obs, weights)`` serves any preference: every weight's classifiers predict the return vector of
    each action under that weight's policy, and the action whose predicted vector is best for
    ``weights`` (``weights @ PA``, or its Tchebycheff value with ``scalarisation="tchebycheff"``) is
    taken.
    """

    config_class = MOXCSConfig
    kind = "moxcs"

    def _weighting(self) -> Weighting:
        w = evenly_spread_weights(self.config.n_weights, self.reward_dim)
        neighbours = neighbourhoods(w, min(self.config.n_neighbours, len(w)))
        return Weighting(w, neighbours, normalise=self.config.normalise, normalise_errors=True)

    # ------------------------------------------------------------------------------ acting
    def _candidates(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(actions, vectors)``: every advocated (weight, action) pair's predicted return vector."""
        pa = self.prediction_array(obs)
        flat = pa.reshape(-1, self.reward_dim)
        ok = ~np.isnan(flat).any(axis=1)
        actions = np.tile(np.arange(self.action_space.n), pa.shape[0])
        return actions[ok], flat[ok]

    def act(self, obs: Any, weights: Any = None, accrued: Any = None, discount: float = 1.0) -> int:
        """The greedy action for the preference ``weights`` (default: equal weights): the advocated action
        whose predicted return vector scores best: the largest ``weights @ v`` (linear; the raw returns, as
        the evaluation protocol weighs them) or the best Tchebycheff value of the normalised vector
        (``scalarisation="tchebycheff"``, as the weights learn).

        ``accrued`` is the return collected so far in the episode, discounted as the agent learns
        (``sum_k gamma^k r_k``), and ``discount`` is ``gamma^t`` after ``t`` steps: the action is then
        chosen for the whole episode's return ``accrued + discount * v``, as ``MOXCSConfig.accrued``
        learns. (A linear preference is unchanged by it; a Tchebycheff one is not.) Without them the
        episode is taken to start here.
        """
        w = preference(weights, self.reward_dim)
        past = np.zeros(self.reward_dim)
        if accrued is not None:
            past = np.asarray(accrued, dtype=np.float64).reshape(-1)
            if past.size != self.reward_dim or not np.all(np.isfinite(past)):
                raise ValueError(f"accrued must be {self.reward_dim} finite numbers, got {accrued!r}")
        if not (math.isfinite(discount) and 0.0 < discount <= 1.0):
            raise ValueError(f"discount must be gamma^t, in (0, 1], got {discount!r}")
        actions, vectors = self._candidates(obs)
        if actions.size == 0:
            return self._env_action(0)
        if self.config.scalarisation == "linear":
            # A preference over the raw returns, as the evaluation protocol scores it (%OP); a constant
            # accrued reward does not change it.
            return self._env_action(actions[int(np.argmax(vectors @ w))])
        return self._env_action(actions[int(np.argmax(self.core.score(past + discount * vectors, w)))])

    def predict_front(self, obs: Any) -> np.ndarray:
        """The non-dominated predicted return vectors in ``obs``, ``(k, reward_dim)``, sorted by the first
        objective (every objective maximised)."""
        _, vectors = self._candidates(obs)
        return non_dominated(vectors)

    def _explained_action(self, obs: Any, pa: np.ndarray, weights: Any) -> tuple[int, str]:
        w = preference(weights, self.reward_dim)
        return self.act(obs, w), f"best predicted return for weights {np.round(w, 4).tolist()}"
