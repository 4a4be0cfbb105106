"""Tabular epsilon-greedy Q-learning on a linearly scalarised reward, the baseline of thesis chapter 6.

``Q(s, a) <- Q(s, a) + alpha (r + gamma max_b Q(s', b) - Q(s, a))`` (Watkins 1989; Sutton & Barto 2018,
eq 6.8), with ``r = w . reward`` for a vector reward (weights ``w`` in the config) or the reward itself
when it is a scalar. A terminal transition bootstraps from 0; a truncated one (time limit) from ``s'``.
Observations are hashed into dense state indices at first sight, as for Pareto Q-learning.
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
    check_seed,
    check_vector,
    first_failure,
)
from agents._tabular import jit
from agents.config import real_field
from agents.history import History, after_problem

__all__ = ["QLearning", "QLearningConfig"]

VERSION = 1
_INITIAL_STATES = 64


Q_INIT_BOUND = 1e15
"""The largest ``|q_init|``: a float64 of that size still resolves a reward of 1."""


@dataclass(frozen=True)
class QLearningConfig:
    """Parameters of :class:`agents.QLearning` (symbols of Sutton & Barto 2018, §6.5).

    No thesis preset: chapter 6 runs Q-learning as its Mountain Car baseline (§6.5) but gives none of
    its settings."""

    alpha: float = 0.1
    """`alpha`: step size of the update `Q += alpha (r + gamma max Q(s', .) - Q)`."""
    gamma: float = 0.99
    """`gamma`: discount factor."""
    epsilon: float = 0.1
    """`epsilon_0`: exploration rate of the epsilon-greedy choice at the first step."""
    epsilon_final: float = 0.0
    """`epsilon_min`: exploration rate after `epsilon_decay_steps` steps (linear decay)."""
    epsilon_decay_steps: int = 60_000
    """`T_epsilon`: env steps over which `epsilon` falls linearly from `epsilon_0` to `epsilon_min` (0 =
    `epsilon_min` from the start)."""
    q_init: float = 0.0
    """`Q_0`: initial value of every `Q(s, a)`; 0 is optimistic for step-cost rewards such as Mountain
    Car's, so untried actions get tried."""
    weights: tuple[float, ...] | None = None
    """`w`: scalarisation weights of a vector reward, `r = w . reward`. None: the reward must be scalar
    (for example from MO-Gymnasium's ``LinearReward`` wrapper, as the benchmark harness does)."""

    def __post_init__(self) -> None:
        first_failure(
            self,
            [
                ("alpha", real_field(self.alpha, 0.0, 1.0, open_low=True)),
                *tab.epsilon_rules(self),
                # beyond 1e15 a step reward of 1 is lost in float64 rounding: Q would never move
                ("q_init", real_field(self.q_init, -Q_INIT_BOUND, Q_INIT_BOUND)),
                ("weights", self.weights is None or (isinstance(self.weights, list | tuple) and len(self.weights) >= 1)),
            ],
        )
        if self.weights is not None:
            weights = check_vector(self.weights, len(self.weights), "QLearningConfig.weights")
            object.__setattr__(self, "weights", tuple(float(v) for v in weights))

    def replace(self, **changes: Any) -> QLearningConfig:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)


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


@jit
def _argmax_random(row, u):
    """The index of the largest entry of ``row``, ties broken by the uniform draw ``u``."""
    best = row.max()
    ties = 0
    for b in range(row.shape[0]):
        if row[b] == best:
            ties += 1
    pick = min(int(u * ties), ties - 1)
    for b in range(row.shape[0]):
        if row[b] == best:
            if pick == 0:
                return b
            pick -= 1
    return 0


class QLearning:
    """Tabular epsilon-greedy Q-learning on a scalar (or linearly scalarised) reward.

    A scalar agent: it takes no ``reward_dim``. ``act(obs, weights)`` ignores ``weights`` (the
    scalarisation is fixed by the config) and returns the greedy action.
    """

    config_class = QLearningConfig

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        *,
        config: QLearningConfig | None = None,
        seed: int | None = None,
    ) -> None:
        if config is None:
            config = QLearningConfig()
        if not isinstance(config, QLearningConfig):
            raise TypeError(f"config must be a QLearningConfig, got {type(config).__name__}")
        name = type(self).__name__
        self.n_actions = check_action_space(name, action_space)
        self.states = tab.StateIndex(name, observation_space)
        self.observation_space = observation_space
        self.action_space = action_space
        self.action_start = int(action_space.start)
        self.config = config
        self.seed = check_seed(seed)
        self.rng = np.random.default_rng(self.seed)
        self.t = 0
        self.episodes = 0
        self._weights = None if config.weights is None else np.asarray(config.weights, dtype=np.float64)
        self.q = np.full((_INITIAL_STATES, self.n_actions), float(config.q_init))

    @property
    def n_states(self) -> int:
        """The number of distinct observations seen."""
        return len(self.states)

    def epsilon(self) -> float:
        """The exploration rate at the current step of the schedule."""
        c = self.config
        return tab.linear_epsilon(c.epsilon, c.epsilon_final, c.epsilon_decay_steps, self.t)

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

    def learn(self, env: Any, n_problems: int, callback: Any = None, progress: bool = False) -> History:
        """Run ``n_problems`` explore episodes in ``env``, continuing from where the last call stopped.

        The first reset of each call is seeded from the agent's generator. ``callback(agent, problem,
        history)`` runs after every episode; returning ``False`` stops. ``history.returns`` holds the
        discounted scalarised return of each episode.
        """
        n_problems = check_problems(n_problems)  # before any draw: a refused call changes nothing
        check_env_spaces(self, env)
        c = self.config
        history = History()
        if n_problems == 0:
            return history
        seed: int | None = int(self.rng.integers(2**31 - 1))
        rng = self.rng
        for problem in range(n_problems):
            obs, _ = env.reset(seed=seed)
            seed = None
            s = self._state(obs)
            ret, discount, steps = 0.0, 1.0, 0
            while True:
                eps = tab.linear_epsilon(c.epsilon, c.epsilon_final, c.epsilon_decay_steps, self.t)
                u_explore, u_pick = rng.random(2)
                if u_explore < eps:
                    a = min(int(u_pick * self.n_actions), self.n_actions - 1)
                else:
                    a = _argmax_random(self.q[s], u_pick)
                obs, reward, terminated, truncated, _ = env.step(a + self.action_start)
                r = self.scalarise(reward)
                s_next = self._state(obs)
                _q_update(self.q, s, a, r, s_next, bool(terminated), c.alpha, c.gamma)
                ret += discount * r
                discount *= c.gamma
                steps += 1
                self.t += 1
                s = s_next
                if terminated or truncated:
                    break
            self.episodes += 1
            history.steps.append(steps)
            history.returns.append(ret)
            history.epsilon.append(self.epsilon())
            if not after_problem(self, problem, n_problems, history, callback, progress):
                break
        return history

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
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the agent to one ``.npz`` (atomically), generator state included: ``load`` continues
        learning exactly as this agent would."""
        meta = {
            "agent": type(self).__name__,
            "version": VERSION,
            "config": dataclasses.asdict(self.config),
            "observation_space": tab.space_spec(self.observation_space),
            "action_space": tab.space_spec(self.action_space),
            "seed": self.seed,
            "t": self.t,
            "episodes": self.episodes,
            "rng": self.rng.bit_generator.state,
        }
        arrays = {"observations": self.states.observations(), "q": self.q[: self.n_states]}
        tab.save_npz(path, meta, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> QLearning:
        """Read an agent written by ``save``; a truncated, foreign or other-agent file is a ``ValueError``."""
        meta, arrays = tab.load_npz(path, cls.__name__, VERSION)
        try:
            agent = cls(
                tab.space_from_spec(meta["observation_space"]),
                tab.space_from_spec(meta["action_space"]),
                config=QLearningConfig(**meta["config"]),
                seed=meta["seed"],
            )
            observations = loading.observations(arrays, agent.observation_space)
            q = loading.array(arrays, "q", "float", (len(observations), agent.n_actions))
            agent.states.restore(observations)
            agent.q = np.full((max(len(q), _INITIAL_STATES), agent.n_actions), float(agent.config.q_init))
            agent.q[: len(q)] = q
            agent.t = loading.number(meta, "t", 0)
            agent.episodes = loading.number(meta, "episodes", 0)
            loading.generator_state(agent.rng, meta["rng"])
        except (KeyError, TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{path} is missing or has malformed agent data: {exc}") from exc
        return agent

    def __repr__(self) -> str:
        return (
            f"QLearning(observation_space={self.observation_space}, action_space={self.action_space}, "
            f"states={self.n_states}, steps={self.t}, backend={tab.backend_name()})"
        )
