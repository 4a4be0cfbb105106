"""Pareto Q-learning (Van Moffaert & Nowe 2014), the tabular multi-policy baseline of thesis chapter 4.

For every state-action pair the agent keeps the visit count ``n(s, a)``, the mean immediate reward vector
``R(s, a)`` and the non-dominated set of the next state ``ND(s, a) = ND(U_a' Q_set(s', a'))``; the
Q-set is ``Q_set(s, a) = R(s, a) + gamma * ND(s, a)`` (the paper's eq 9: each element shifted and
scaled). Actions are scored by the hypervolume or the Pareto cardinality of their Q-set and chosen
epsilon-greedily. ``track`` follows one return vector of the learned front step by step (the paper's
§4.3.2 tracking by Q-set).

The tables live in flat numpy arrays indexed by a dense state number given to each observation at its
first sight (no state is assumed to be the start), and the per-step work runs in one compiled kernel.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents import _loading as loading
from agents._checks import check_reward_dim, check_vector, preference
from agents._pareto import DOMINATES, compare, hypervolume_2d, nd_filter, non_dominated
from agents._tabular import TabularAgent, argmax_random, finite_or_none
from agents.config import ParetoQLearningConfig
from agents.lcs.backend import jit

__all__ = ["ParetoQLearning", "ParetoQLearningConfig"]

_SCORE_CODE = {"hypervolume": 0, "cardinality": 1}
_INITIAL_STATES = 64
_INITIAL_SET_CAPACITY = 8


# ------------------------------------------------------------------------------------------ kernels
@jit
def _update(counts, rmean, nd, nd_len, s, a, reward, s_next, terminal, gamma, buf, out):
    """One PQL update of ``(s, a)`` after the transition to ``s_next``: count, running mean of the reward
    (paper eq 8), then ``ND(s, a) = ND(U_b Q_set(s_next, b))`` over the actions tried in ``s_next``.

    The new set is written to ``out``; it is copied into the table when it fits the set capacity, and its
    size is returned either way (the caller grows the table and copies it otherwise). A terminal
    transition, or a next state with nothing tried yet, has the set ``{0}``.
    """
    n_actions = counts.shape[1]
    d = rmean.shape[2]
    counts[s, a] += 1
    n = counts[s, a]
    for k in range(d):
        rmean[s, a, k] += (reward[k] - rmean[s, a, k]) / n
    m = 0
    if not terminal:
        for b in range(n_actions):
            if counts[s_next, b] == 0:
                continue
            for j in range(nd_len[s_next, b]):
                for k in range(d):
                    buf[m, k] = rmean[s_next, b, k] + gamma * nd[s_next, b, j, k]
                m += 1
    if m == 0:
        for k in range(d):
            out[0, k] = 0.0
        size = 1
    else:
        size = nd_filter(buf, m, out)
    if size <= nd.shape[2]:
        for j in range(size):
            for k in range(d):
                nd[s, a, j, k] = out[j, k]
        nd_len[s, a] = size
    return size


@jit
def _scores(counts, rmean, nd, nd_len, s, gamma, ref, mode, try_untried, buf, owner, scores):
    """Score every action in ``s``: the hypervolume of its Q-set above ``ref`` (mode 0) or the number of
    its Q-set's vectors non-dominated among all actions' (mode 1). Untried actions score +inf with
    ``try_untried``, else 0."""
    n_actions = counts.shape[1]
    d = rmean.shape[2]
    m = 0
    for b in range(n_actions):
        if counts[s, b] == 0:
            scores[b] = np.inf if try_untried else 0.0
            continue
        start = m
        for j in range(nd_len[s, b]):
            for k in range(d):
                buf[m, k] = rmean[s, b, k] + gamma * nd[s, b, j, k]
            owner[m] = b
            m += 1
        if mode == 0:
            scores[b] = hypervolume_2d(buf[start:m], m - start, ref)
        else:
            scores[b] = 0.0
    if mode == 1:
        for i in range(m):
            dominated = False
            for j in range(m):
                if compare(buf, j, i) == DOMINATES:
                    dominated = True
                    break
            if not dominated:
                scores[owner[i]] += 1.0
    return m


@jit
def _greedy_linear(counts, rmean, nd, nd_len, s, gamma, w):
    """The tried action with the largest ``max_v w . (R + gamma v)`` in ``s`` (-1 if none was tried)."""
    n_actions = counts.shape[1]
    d = rmean.shape[2]
    best = -np.inf
    action = -1
    for b in range(n_actions):
        if counts[s, b] == 0:
            continue
        for j in range(nd_len[s, b]):
            value = 0.0
            for k in range(d):
                value += w[k] * (rmean[s, b, k] + gamma * nd[s, b, j, k])
            if value > best:
                best = value
                action = b
    return action


# ------------------------------------------------------------------------------------------ agent
class ParetoQLearning(TabularAgent):
    """Pareto Q-learning: learns every Pareto-optimal deterministic stationary policy's return at once.

    ``learn`` runs explore episodes; ``predict_front(obs)`` is the learned non-dominated set of returns
    in any observed state, ``act(obs, weights)`` the greedy action for a linear preference, and
    ``track(obs, target)`` the action that follows the policy whose return is ``target``.
    """

    config_class = ParetoQLearningConfig
    VERSION = 1

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        *,
        reward_dim: int,
        config: ParetoQLearningConfig | None = None,
        seed: int | None = None,
    ) -> None:
        super().__init__(observation_space, action_space, config, seed)
        self.reward_dim = check_reward_dim(reward_dim)
        if self.config.scoring == "hypervolume" and self.reward_dim != 2:
            raise NotImplementedError(
                f"hypervolume scoring is implemented for 2 objectives, not {self.reward_dim}: use "
                "ParetoQLearningConfig(scoring='cardinality')"
            )
        if self.config.ref_point is not None and len(self.config.ref_point) != self.reward_dim:
            raise ValueError(f"ref_point must have {self.reward_dim} entries, got {self.config.ref_point!r}")
        self.reward_min = np.full(self.reward_dim, np.inf)
        self.longest_episode = 0
        self._allocate(_INITIAL_STATES, _INITIAL_SET_CAPACITY)

    # ------------------------------------------------------------------------------ tables
    def _allocate(self, n_states: int, capacity: int) -> None:
        a, d = self.n_actions, self.reward_dim
        self.counts = np.zeros((n_states, a), dtype=np.int64)
        self.rmean = np.zeros((n_states, a, d))
        self.nd = np.zeros((n_states, a, capacity, d))
        self.nd_len = np.zeros((n_states, a), dtype=np.int64)
        self._scratch(capacity)

    def _scratch(self, capacity: int) -> None:
        size = self.n_actions * capacity
        self._buf = np.zeros((size, self.reward_dim))
        self._out = np.zeros((size, self.reward_dim))
        self._owner = np.zeros(size, dtype=np.int64)
        self._score = np.zeros(self.n_actions)

    def _grow_states(self) -> None:
        n = 2 * len(self.counts)
        self.counts = _extend(self.counts, n)
        self.rmean = _extend(self.rmean, n)
        self.nd = _extend(self.nd, n)
        self.nd_len = _extend(self.nd_len, n)

    def _grow_sets(self, needed: int) -> None:
        capacity = max(needed, 2 * self.nd.shape[2])
        grown = np.zeros((*self.nd.shape[:2], capacity, self.reward_dim))
        grown[:, :, : self.nd.shape[2]] = self.nd
        self.nd = grown
        self._scratch(capacity)

    def _state(self, obs: Any) -> int:
        s = self.states.add(obs)
        if s >= len(self.counts):
            self._grow_states()
        return s

    def reference_point(self) -> np.ndarray:
        """The reference point of the hypervolume scoring (the config's, else the adaptive one)."""
        if self.config.ref_point is not None:
            return np.asarray(self.config.ref_point, dtype=np.float64)
        gamma = self.config.gamma
        horizon = 1.0 / (1.0 - gamma) if gamma < 1.0 else float(max(self.longest_episode, 1))
        low = np.where(np.isfinite(self.reward_min), np.minimum(self.reward_min, 0.0), 0.0)
        return low * horizon - 1.0

    # ------------------------------------------------------------------------------ learning
    def _begin_episode(self) -> np.ndarray:
        self._ref = self.reference_point()  # fixed for the episode
        return np.zeros(self.reward_dim)

    def _greedy(self, s: int, u: float) -> int:
        c = self.config
        _scores(self.counts, self.rmean, self.nd, self.nd_len, s, c.gamma, self._ref, _SCORE_CODE[c.scoring],
                c.try_untried, self._buf, self._owner, self._score)  # fmt: skip
        return argmax_random(self._score, u)

    def _reward(self, reward: Any) -> np.ndarray:
        r = np.asarray(reward, dtype=np.float64).reshape(-1)
        if r.shape[0] != self.reward_dim:
            raise ValueError(f"the env's reward {reward!r} has not {self.reward_dim} objectives")
        return r

    def _update(self, s: int, a: int, r: np.ndarray, s_next: int, terminal: bool) -> None:
        size = _update(self.counts, self.rmean, self.nd, self.nd_len, s, a, r, s_next, terminal,
                       self.config.gamma, self._buf, self._out)  # fmt: skip
        if size > self.nd.shape[2]:
            out = self._out[:size].copy()
            self._grow_sets(size)
            self.nd[s, a, :size] = out
            self.nd_len[s, a] = size
        np.minimum(self.reward_min, r, out=self.reward_min)

    def _end_episode(self, steps: int) -> None:
        self.longest_episode = max(self.longest_episode, steps)

    # ------------------------------------------------------------------------------ queries
    def _known(self, obs: Any) -> int:
        return self.states.get(obs)

    def _action_index(self, action: Any) -> int:
        b = int(action) - self.action_start
        if not 0 <= b < self.n_actions:
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        return b

    def nd_set(self, obs: Any, action: Any) -> np.ndarray:
        """``ND(s, a)``: the stored non-dominated set of the next state, ``(k, reward_dim)`` (empty for an
        untried pair)."""
        s, b = self._known(obs), self._action_index(action)
        if s < 0 or self.counts[s, b] == 0:
            return np.zeros((0, self.reward_dim))
        return self.nd[s, b, : self.nd_len[s, b]].copy()

    def mean_reward(self, obs: Any, action: Any) -> np.ndarray:
        """``R(s, a)``: the mean immediate reward vector observed after taking ``action`` in ``obs``."""
        s, b = self._known(obs), self._action_index(action)
        return np.zeros(self.reward_dim) if s < 0 else self.rmean[s, b].copy()

    def count(self, obs: Any, action: Any) -> int:
        """``n(s, a)``: how often ``action`` was taken in ``obs`` while learning."""
        s, b = self._known(obs), self._action_index(action)
        return 0 if s < 0 else int(self.counts[s, b])

    def q_set(self, obs: Any, action: Any) -> np.ndarray:
        """``Q_set(s, a) = R(s, a) + gamma ND(s, a)``, ``(k, reward_dim)`` (empty for an untried pair)."""
        nd = self.nd_set(obs, action)
        return self.mean_reward(obs, action) + self.config.gamma * nd if len(nd) else nd

    def predict_front(self, obs: Any) -> np.ndarray:
        """The learned non-dominated returns in ``obs``: ``ND(U_a Q_set(s, a))``, ``(k, reward_dim)``
        sorted by the first objective (ascending); empty for an observation never seen."""
        s = self._known(obs)
        if s < 0:
            return np.zeros((0, self.reward_dim))
        sets = [self.q_set(obs, b + self.action_start) for b in range(self.n_actions)]
        return non_dominated(np.concatenate(sets))

    def act(self, obs: Any, weights: Any = None) -> int:
        """The greedy action for the linear preference ``weights`` (default: equal weights): the action
        whose Q-set holds the vector with the largest ``weights . Q``. An observation never seen, or one
        where nothing was tried, gives the first action."""
        w = preference(weights, self.reward_dim)
        s = self._known(obs)
        if s < 0:
            return self.action_start
        b = _greedy_linear(self.counts, self.rmean, self.nd, self.nd_len, s, self.config.gamma, w)
        return self.action_start + max(int(b), 0)

    def track(self, obs: Any, target: Any, *, return_next: bool = False) -> Any:
        """The action that follows the policy whose return from ``obs`` is ``target`` (paper §4.3.2).

        The action ``a`` and element ``v`` of ``ND(s, a)`` are those whose ``R(s, a) + gamma v`` is
        nearest to ``target`` (Euclidean). Follow a front point ``J`` by calling ``track(obs, J)``,
        stepping, and continuing with ``v`` as the new target: ``return_next=True`` returns
        ``(action, v)``. (``target = (target - reward) / gamma`` works too on deterministic envs.)
        An observation never seen gives the first action and the target unchanged.
        """
        goal = check_vector(target, self.reward_dim, "target")
        best, action, follow = np.inf, 0, goal
        s = self._known(obs)
        if s >= 0:
            for b in range(self.n_actions):
                if self.counts[s, b] == 0:
                    continue
                nd = self.nd[s, b, : self.nd_len[s, b]]
                distance = np.linalg.norm(self.rmean[s, b] + self.config.gamma * nd - goal, axis=1)
                j = int(np.argmin(distance))
                if distance[j] < best:
                    best, action, follow = float(distance[j]), b, nd[j].copy()
        return (self.action_start + action, follow) if return_next else self.action_start + action

    # ------------------------------------------------------------------------------ persistence
    @classmethod
    def _rebuild(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> ParetoQLearning:
        config = ParetoQLearningConfig(**meta["config"])
        reward_dim = loading.number(meta, "reward_dim", 1)
        loading.array(arrays, "rmean", "float", (None, None, reward_dim))  # the objectives saved
        observation_space, action_space = cls._spaces(meta)
        return cls(observation_space, action_space, reward_dim=reward_dim, config=config, seed=meta["seed"])

    def _save_meta(self) -> dict[str, Any]:
        return {"reward_dim": self.reward_dim}

    def _save_counters(self) -> dict[str, Any]:
        return {
            "longest_episode": self.longest_episode,
            "reward_min": [finite_or_none(v) for v in self.reward_min],
        }

    def _save_tables(self) -> dict[str, np.ndarray]:
        n = self.n_states
        return {
            "counts": self.counts[:n],
            "rmean": self.rmean[:n],
            "nd": self.nd[:n],
            "nd_len": self.nd_len[:n],
        }

    def _load_tables(self, meta: dict[str, Any], arrays: dict[str, np.ndarray], n: int) -> None:
        a, d = self.n_actions, self.reward_dim
        counts = loading.array(arrays, "counts", "int", (n, a), low=0)
        rmean = loading.array(arrays, "rmean", "float", (n, a, d))
        nd = loading.array(arrays, "nd", "float", (n, a, None, d))
        capacity = nd.shape[2]
        loading.require(capacity >= 1, "saved field 'nd' holds sets of capacity 0")
        nd_len = loading.array(arrays, "nd_len", "int", (n, a), low=0, high=capacity)
        reward_min = meta["reward_min"]
        loading.require(
            isinstance(reward_min, list) and len(reward_min) == d
            and all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)) for v in reward_min),
            f"saved value 'reward_min' must be {d} finite numbers or nulls, got {reward_min!r}",
        )  # fmt: skip
        self._allocate(max(n, _INITIAL_STATES), capacity)
        self.counts[:n] = counts
        self.rmean[:n] = rmean
        self.nd[:n] = nd
        self.nd_len[:n] = nd_len
        self.longest_episode = loading.number(meta, "longest_episode", 0)
        self.reward_min = np.array([np.inf if v is None else v for v in reward_min], dtype=float)

    def _repr_extra(self) -> str:
        return f"reward_dim={self.reward_dim}, "


def _extend(array: np.ndarray, n: int) -> np.ndarray:
    grown = np.zeros((n, *array.shape[1:]), dtype=array.dtype)
    grown[: len(array)] = array
    return grown
