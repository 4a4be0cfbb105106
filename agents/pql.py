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

import dataclasses
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from agents import _loading as loading
from agents import _tabular as tab
from agents._checks import (
    check_action_space,
    check_env_spaces,
    check_problems,
    check_reward_dim,
    check_seed,
    check_vector,
    first_failure,
    preference,
)
from agents._pareto import DOMINATES, compare, hypervolume_2d, nd_filter, non_dominated
from agents._tabular import jit
from agents.history import History, after_problem

__all__ = ["ParetoQLearning", "ParetoQLearningConfig"]

VERSION = 1
SCORINGS = ("hypervolume", "cardinality")
_SCORE_CODE = {"hypervolume": 0, "cardinality": 1}
_INITIAL_STATES = 64
_INITIAL_SET_CAPACITY = 8


@dataclass(frozen=True)
class ParetoQLearningConfig:
    """Parameters of :class:`agents.ParetoQLearning` (symbols of Van Moffaert & Nowe 2014).

    No thesis preset: chapter 4 compares MOXCS with PQL (§4.5) but gives none of PQL's settings;
    :meth:`morl_baselines` is the reference implementation's."""

    gamma: float = 0.9
    """`gamma`: discount factor of the Q-sets, `Q_set(s, a) = R(s, a) + gamma ND(s, a)` (paper eq 9)."""
    epsilon: float = 1.0
    """`epsilon_0`: exploration rate of the epsilon-greedy choice at the first step."""
    epsilon_final: float = 0.1
    """`epsilon_min`: the exploration rate after `epsilon_decay_steps` steps (linear decay)."""
    epsilon_decay_steps: int = 100_000
    """`T_epsilon`: env steps over which `epsilon` falls linearly from `epsilon_0` to `epsilon_min`
    (morl-baselines' schedule; 0 = `epsilon_min` from the start)."""
    scoring: str = "hypervolume"
    """(no symbol in the paper) The set evaluation mechanism (paper §4.2): `"hypervolume"` of each
    action's Q-set, or `"cardinality"`, the number of its vectors that are non-dominated among all
    actions' Q-sets in the state."""
    ref_point: tuple[float, ...] | None = None
    """`ref`: reference point of the hypervolume scoring. None: adaptive, `min(0, r_min) H - 1` per
    objective, `r_min` the smallest reward seen and `H = 1 / (1 - gamma)` (the longest episode seen when
    gamma = 1), so every reachable return dominates it."""
    try_untried: bool = True
    """(no symbol in the paper) Greedy choices take an action never tried in the state first (its
    Q-set is unknown; the paper's empty set scores 0 and would never be chosen greedily). False:
    untried actions score 0."""

    def __post_init__(self) -> None:
        first_failure(
            self,
            [
                *tab.epsilon_rules(self),
                ("scoring", self.scoring in SCORINGS),
                ("ref_point", self.ref_point is None or (isinstance(self.ref_point, list | tuple) and len(self.ref_point) >= 1)),
            ],
        )
        if self.ref_point is not None:
            ref_point = check_vector(self.ref_point, len(self.ref_point), "ParetoQLearningConfig.ref_point")
            object.__setattr__(self, "ref_point", tuple(float(v) for v in ref_point))

    def replace(self, **changes: Any) -> ParetoQLearningConfig:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def morl_baselines(cls) -> ParetoQLearningConfig:
        """morl-baselines' ``PQL`` defaults (gamma 0.8, epsilon 1 -> 0.1 over 100,000 steps, hypervolume
        scoring, no first try of untried actions), for like-for-like comparisons."""
        return cls(gamma=0.8, epsilon=1.0, epsilon_final=0.1, epsilon_decay_steps=100_000, try_untried=False)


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
def _choose(scores, u):
    """The best-scoring action, ties broken by the uniform draw ``u``."""
    best = scores.max()
    ties = 0
    for b in range(scores.shape[0]):
        if scores[b] == best:
            ties += 1
    pick = min(int(u * ties), ties - 1)
    for b in range(scores.shape[0]):
        if scores[b] == best:
            if pick == 0:
                return b
            pick -= 1
    return 0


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
class ParetoQLearning:
    """Pareto Q-learning: learns every Pareto-optimal deterministic stationary policy's return at once.

    ``learn`` runs explore episodes; ``predict_front(obs)`` is the learned non-dominated set of returns
    in any observed state, ``act(obs, weights)`` the greedy action for a linear preference, and
    ``track(obs, target)`` the action that follows the policy whose return is ``target``.
    """

    config_class = ParetoQLearningConfig

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        *,
        reward_dim: int,
        config: ParetoQLearningConfig | None = None,
        seed: int | None = None,
    ) -> None:
        if config is None:
            config = ParetoQLearningConfig()
        if not isinstance(config, ParetoQLearningConfig):
            raise TypeError(f"config must be a ParetoQLearningConfig, got {type(config).__name__}")
        name = type(self).__name__
        self.n_actions = check_action_space(name, action_space)
        self.states = tab.StateIndex(name, observation_space)
        self.reward_dim = check_reward_dim(reward_dim)
        if config.scoring == "hypervolume" and self.reward_dim != 2:
            raise NotImplementedError(
                f"hypervolume scoring is implemented for 2 objectives, not {self.reward_dim}: use "
                "ParetoQLearningConfig(scoring='cardinality')"
            )
        if config.ref_point is not None and len(config.ref_point) != self.reward_dim:
            raise ValueError(f"ref_point must have {self.reward_dim} entries, got {config.ref_point!r}")
        self.observation_space = observation_space
        self.action_space = action_space
        self.action_start = int(action_space.start)
        self.config = config
        self.seed = check_seed(seed)
        self.rng = np.random.default_rng(self.seed)
        self.t = 0  # env steps learned so far, over all learn calls (drives the epsilon schedule)
        self.episodes = 0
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

    @property
    def n_states(self) -> int:
        """The number of distinct observations seen."""
        return len(self.states)

    def epsilon(self) -> float:
        """The exploration rate at the current step of the schedule."""
        c = self.config
        return tab.linear_epsilon(c.epsilon, c.epsilon_final, c.epsilon_decay_steps, self.t)

    def reference_point(self) -> np.ndarray:
        """The reference point of the hypervolume scoring (the config's, else the adaptive one)."""
        if self.config.ref_point is not None:
            return np.asarray(self.config.ref_point, dtype=np.float64)
        gamma = self.config.gamma
        horizon = 1.0 / (1.0 - gamma) if gamma < 1.0 else float(max(self.longest_episode, 1))
        low = np.where(np.isfinite(self.reward_min), np.minimum(self.reward_min, 0.0), 0.0)
        return low * horizon - 1.0

    # ------------------------------------------------------------------------------ learning
    def learn(self, env: Any, n_problems: int, callback: Any = None, progress: bool = False) -> History:
        """Run ``n_problems`` explore episodes in ``env``, continuing from where the last call stopped.

        The first reset of each call is seeded from the agent's generator, so the agent's seed (and
        state, after ``load``) fixes the run. ``callback(agent, problem, history)`` runs after every
        episode; returning ``False`` stops. ``progress`` prints a bar to stderr. Returns the
        :class:`~agents.History` of this call.
        """
        n_problems = check_problems(n_problems)  # before any draw: a refused call changes nothing
        check_env_spaces(self, env)
        c = self.config
        gamma = c.gamma
        mode = _SCORE_CODE[c.scoring]
        history = History()
        if n_problems == 0:
            return history
        seed: int | None = int(self.rng.integers(2**31 - 1))
        rng = self.rng
        for problem in range(n_problems):
            obs, _ = env.reset(seed=seed)
            seed = None
            s = self._state(obs)
            ret = np.zeros(self.reward_dim)
            discount = 1.0
            steps = 0
            ref = self.reference_point()
            while True:
                eps = tab.linear_epsilon(c.epsilon, c.epsilon_final, c.epsilon_decay_steps, self.t)
                u_explore, u_pick = rng.random(2)
                if u_explore < eps:
                    a = min(int(u_pick * self.n_actions), self.n_actions - 1)
                else:
                    _scores(
                        self.counts, self.rmean, self.nd, self.nd_len, s, gamma, ref, mode,
                        c.try_untried, self._buf, self._owner, self._score,
                    )  # fmt: skip
                    a = _choose(self._score, u_pick)
                obs, reward, terminated, truncated, _ = env.step(a + self.action_start)
                r = np.asarray(reward, dtype=np.float64).reshape(-1)
                if r.shape[0] != self.reward_dim:
                    raise ValueError(f"the env's reward {reward!r} has not {self.reward_dim} objectives")
                s_next = self._state(obs)
                size = _update(
                    self.counts, self.rmean, self.nd, self.nd_len, s, a, r, s_next, bool(terminated),
                    gamma, self._buf, self._out,
                )  # fmt: skip
                if size > self.nd.shape[2]:
                    out = self._out[:size].copy()
                    self._grow_sets(size)
                    self.nd[s, a, :size] = out
                    self.nd_len[s, a] = size
                np.minimum(self.reward_min, r, out=self.reward_min)
                ret += discount * r
                discount *= gamma
                steps += 1
                self.t += 1
                s = s_next
                if terminated or truncated:
                    break
            self.episodes += 1
            self.longest_episode = max(self.longest_episode, steps)
            history.steps.append(steps)
            history.returns.append(ret)
            history.epsilon.append(self.epsilon())
            if not after_problem(self, problem, n_problems, history, callback, progress):
                break
        return history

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
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the agent to one ``.npz`` (atomically): config, spaces, tables, the observations' index,
        the step count and the generator's state, so ``load`` continues learning exactly as this would."""
        n = self.n_states
        meta = {
            "agent": type(self).__name__,
            "version": VERSION,
            "config": dataclasses.asdict(self.config),
            "observation_space": tab.space_spec(self.observation_space),
            "action_space": tab.space_spec(self.action_space),
            "reward_dim": self.reward_dim,
            "seed": self.seed,
            "t": self.t,
            "episodes": self.episodes,
            "longest_episode": self.longest_episode,
            "reward_min": [tab.finite_or_none(v) for v in self.reward_min],
            "rng": self.rng.bit_generator.state,
        }
        arrays = {
            "observations": self.states.observations(),
            "counts": self.counts[:n],
            "rmean": self.rmean[:n],
            "nd": self.nd[:n],
            "nd_len": self.nd_len[:n],
        }
        tab.save_npz(path, meta, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ParetoQLearning:
        """Read an agent written by ``save``; a truncated, foreign or other-agent file is a ``ValueError``."""
        meta, arrays = tab.load_npz(path, cls.__name__, VERSION)
        try:
            config = ParetoQLearningConfig(**meta["config"])
            reward_dim = loading.number(meta, "reward_dim", 1)
            loading.array(arrays, "rmean", "float", (None, None, reward_dim))  # the objectives saved
            agent = cls(
                tab.space_from_spec(meta["observation_space"]),
                tab.space_from_spec(meta["action_space"]),
                reward_dim=reward_dim,
                config=config,
                seed=meta["seed"],
            )
            observations = loading.observations(arrays, agent.observation_space)
            n = len(observations)
            a, d = agent.n_actions, agent.reward_dim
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
            agent.states.restore(observations)
            agent._allocate(max(n, _INITIAL_STATES), capacity)
            agent.counts[:n] = counts
            agent.rmean[:n] = rmean
            agent.nd[:n] = nd
            agent.nd_len[:n] = nd_len
            agent.t = loading.number(meta, "t", 0)
            agent.episodes = loading.number(meta, "episodes", 0)
            agent.longest_episode = loading.number(meta, "longest_episode", 0)
            agent.reward_min = np.array([np.inf if v is None else v for v in reward_min], dtype=float)
            loading.generator_state(agent.rng, meta["rng"])
        except (KeyError, TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{path} is missing or has malformed agent data: {exc}") from exc
        return agent

    def __repr__(self) -> str:
        return (
            f"ParetoQLearning(observation_space={self.observation_space}, action_space={self.action_space}, "
            f"reward_dim={self.reward_dim}, states={self.n_states}, steps={self.t}, "
            f"backend={tab.backend_name()})"
        )


def _extend(array: np.ndarray, n: int) -> np.ndarray:
    grown = np.zeros((n, *array.shape[1:]), dtype=array.dtype)
    grown[: len(array)] = array
    return grown
