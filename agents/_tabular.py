"""Shared machinery of the tabular agents (Pareto Q-learning, Q-learning).

:class:`TabularAgent` holds what the two share: the config check, the observation hashing into dense
state indices (:class:`StateIndex`), the generator, the epsilon-greedy learning loop with its linear
schedule, and the frame of their ``.npz`` files (:mod:`agents._persistence`). Each agent supplies its
tables and their update. The kernels are plain loops compiled by :func:`agents.lcs.backend.jit` on the
numba path, run as Python on the numpy path: the same switch, and the same results, as the classifier
systems. This module imports only numpy, gymnasium and the package: the agents never see an env class.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents import _loading as loading
from agents._checks import check_action_space, check_env_spaces, check_problems, check_seed
from agents._persistence import load_npz, save_npz, space_from_spec, space_spec
from agents.history import History, after_problem
from agents.lcs import backend


# ------------------------------------------------------------------------------------------ spaces
class StateIndex:
    """Observations -> dense state indices ``0, 1, 2, ...`` in order of first sight.

    ``Discrete`` observations hash as one integer; ``MultiDiscrete``, ``MultiBinary`` and integer ``Box``
    observations as the bytes of their int64 values (flattened). Any other space is a ``TypeError``
    naming it (a continuous ``Box`` needs a discretising wrapper first). No state is special: the start
    state is whatever ``reset`` returned.
    """

    def __init__(self, agent: str, observation_space: Any) -> None:
        space = observation_space
        if isinstance(space, spaces.Discrete):
            self.scalar = True
            self.obs_size = 1
            low, high = np.array([int(space.start)]), np.array([int(space.start) + int(space.n) - 1])
        elif isinstance(space, (spaces.MultiDiscrete, spaces.MultiBinary)) or (
            isinstance(space, spaces.Box)
            and (np.issubdtype(space.dtype, np.integer) or np.issubdtype(space.dtype, np.bool_))
        ):
            self.scalar = False
            self.obs_size = int(np.prod(space.shape))
            if isinstance(space, spaces.MultiDiscrete):
                low = np.asarray(getattr(space, "start", np.zeros_like(space.nvec))).reshape(-1)
                high = low + np.asarray(space.nvec).reshape(-1) - 1
            elif isinstance(space, spaces.MultiBinary):
                low, high = np.zeros(self.obs_size, dtype=np.int64), np.ones(self.obs_size, dtype=np.int64)
            else:
                low, high = space.low.reshape(-1), space.high.reshape(-1)
        else:
            raise TypeError(
                f"{agent} is tabular and hashes its observations: it needs a Discrete, MultiDiscrete, "
                f"MultiBinary or integer Box observation space, not {type(space).__name__} {space!r} "
                "(wrap a continuous Box with a discretising wrapper first)"
            )
        self.low, self.high = low, high  # checked at an observation's first sight
        self._index: dict[Any, int] = {}
        self._observations: list[Any] = []

    def __len__(self) -> int:
        return len(self._observations)

    def key(self, obs: Any) -> Any:
        return self._key_and_values(obs)[0]

    def _check_new(self, obs: Any, key: Any, ints: np.ndarray | None) -> None:
        """An observation seen for the first time must lie in the space (else it is a ``ValueError``)."""
        values = np.array([key]) if ints is None else ints
        if np.any(values < self.low) or np.any(values > self.high):
            raise ValueError(
                f"observation {obs!r} is outside the agent's observation space (bounds "
                f"{self.low.tolist()} to {self.high.tolist()})"
            )

    def _key_and_values(self, obs: Any) -> tuple[Any, np.ndarray | None]:
        if self.scalar and isinstance(obs, int | np.integer) and not isinstance(obs, bool):
            return int(obs), None  # the hot path of Discrete observations
        value = np.asarray(obs)
        if value.size != self.obs_size:
            raise ValueError(f"observation {obs!r} has {value.size} entries, the space {self.obs_size}")
        # a float that is not an integer (1.5) would otherwise hash as its truncation, merging states
        if value.dtype.kind not in "iubf":
            raise ValueError(f"observation {obs!r} is not a number")
        if value.dtype.kind == "f" and not np.all(np.isfinite(value) & (value == np.round(value))):
            raise ValueError(f"observation {obs!r} is not integer-valued")
        ints = value.astype(np.int64).reshape(-1)
        return (int(ints[0]) if self.scalar else ints.tobytes()), ints

    def get(self, obs: Any) -> int:
        """The index of ``obs``, or -1 if it was never seen."""
        key, ints = self._key_and_values(obs)
        index = self._index.get(key, -1)
        if index < 0:
            self._check_new(obs, key, ints)
        return index

    def add(self, obs: Any) -> int:
        """The index of ``obs``, giving it the next free index at its first sight."""
        key, ints = self._key_and_values(obs)
        index = self._index.get(key)
        if index is None:
            self._check_new(obs, key, ints)
            index = len(self._observations)
            self._index[key] = index
            self._observations.append(key if ints is None or self.scalar else ints.copy())
        return index

    def observations(self) -> np.ndarray:
        """Every observation seen, in index order: ``(n,)`` for Discrete, else ``(n, obs_size)`` int64."""
        if self.scalar:
            return np.asarray(self._observations, dtype=np.int64)
        if not self._observations:
            return np.zeros((0, self.obs_size), dtype=np.int64)
        return np.stack(self._observations)

    def restore(self, observations: np.ndarray) -> None:
        self._index.clear()
        self._observations.clear()
        for obs in observations:
            self.add(obs)
        if len(self) != len(observations):
            raise ValueError("the saved observations are not distinct")


# ------------------------------------------------------------------------------------------ schedule
def linear_epsilon(start: float, final: float, decay_steps: int, t: int) -> float:
    """``epsilon`` after ``t`` steps: linear from ``start`` to ``final`` over ``decay_steps``, then flat."""
    if decay_steps <= 0 or t >= decay_steps:
        return final
    return start + (final - start) * (t / decay_steps)


def finite_or_none(value: float) -> float | None:
    return None if math.isinf(value) else float(value)


@backend.jit
def argmax_random(values, u):
    """The index of the largest entry of ``values``, ties broken by the uniform draw ``u``."""
    best = values.max()
    ties = 0
    for b in range(values.shape[0]):
        if values[b] == best:
            ties += 1
    pick = min(int(u * ties), ties - 1)
    for b in range(values.shape[0]):
        if values[b] == best:
            if pick == 0:
                return b
            pick -= 1
    return 0


# ------------------------------------------------------------------------------------------ agent
class TabularAgent:
    """The frame of a tabular agent; see the module docstring. A subclass sets ``config_class`` and
    ``VERSION`` (its file format) and supplies the hooks of :meth:`learn` and of the files."""

    config_class: ClassVar[type]
    VERSION: ClassVar[int]

    def __init__(self, observation_space: Any, action_space: Any, config: Any, seed: int | None) -> None:
        if config is None:
            config = self.config_class()
        if not isinstance(config, self.config_class):
            raise TypeError(f"config must be a {self.config_class.__name__}, got {type(config).__name__}")
        name = type(self).__name__
        self.n_actions = check_action_space(name, action_space)
        self.states = StateIndex(name, observation_space)
        self.observation_space = observation_space
        self.action_space = action_space
        self.action_start = int(action_space.start)
        self.config = config
        self.seed = check_seed(seed)
        self.rng = np.random.default_rng(self.seed)
        self.t = 0  # env steps learned so far, over all learn calls (drives the epsilon schedule)
        self.episodes = 0

    @property
    def n_states(self) -> int:
        """The number of distinct observations seen."""
        return len(self.states)

    def epsilon(self) -> float:
        """The exploration rate at the current step of the schedule."""
        c = self.config
        return linear_epsilon(c.epsilon, c.epsilon_final, c.epsilon_decay_steps, self.t)

    # ------------------------------------------------------------------------------ learning
    def learn(self, env: Any, n_problems: int, callback: Any = None, progress: bool = False) -> History:
        """Run ``n_problems`` explore episodes in ``env``, continuing from where the last call stopped.

        The first reset of each call is seeded from the agent's generator, so the agent's seed (and
        state, after ``load``) fixes the run. At each step two uniform draws decide: the first against
        ``epsilon`` whether to explore, the second which action (uniformly when exploring, among the
        greedy ties otherwise). ``callback(agent, problem, history)`` runs after every episode; returning
        ``False`` stops. ``progress`` prints a bar to stderr. Returns the :class:`~agents.History` of this
        call, with the discounted return of each episode.
        """
        n_problems = check_problems(n_problems)  # before any draw: a refused call changes nothing
        check_env_spaces(self, env)
        history = History()
        if n_problems == 0:
            return history
        gamma = self.config.gamma
        seed: int | None = int(self.rng.integers(2**31 - 1))
        for problem in range(n_problems):
            obs, _ = env.reset(seed=seed)
            seed = None
            s = self._state(obs)
            ret, discount, steps = self._begin_episode(), 1.0, 0
            while True:
                u_explore, u_pick = self.rng.random(2)
                if u_explore < self.epsilon():
                    a = min(int(u_pick * self.n_actions), self.n_actions - 1)
                else:
                    a = self._greedy(s, u_pick)
                obs, reward, terminated, truncated, _ = env.step(a + self.action_start)
                r = self._reward(reward)
                s_next = self._state(obs)
                self._update(s, a, r, s_next, bool(terminated))
                ret += discount * r
                discount *= gamma
                steps += 1
                self.t += 1
                s = s_next
                if terminated or truncated:
                    break
            self.episodes += 1
            self._end_episode(steps)
            history.steps.append(steps)
            history.returns.append(ret)
            history.epsilon.append(self.epsilon())
            if not after_problem(self, problem, n_problems, history, callback, progress):
                break
        return history

    def _state(self, obs: Any) -> int:
        """The index of ``obs``, new at its first sight (the subclass grows its tables to fit it)."""
        raise NotImplementedError

    def _begin_episode(self) -> Any:
        """Called at the start of each episode; returns the zero of the episode's return."""
        raise NotImplementedError

    def _greedy(self, s: int, u: float) -> int:
        """The greedy action in state ``s``, ties broken by the uniform draw ``u``."""
        raise NotImplementedError

    def _reward(self, reward: Any) -> Any:
        """The env's reward as the agent learns it (checked)."""
        raise NotImplementedError

    def _update(self, s: int, a: int, r: Any, s_next: int, terminal: bool) -> None:
        raise NotImplementedError

    def _end_episode(self, steps: int) -> None:
        """Called after each episode of ``steps`` steps."""

    # ------------------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the agent to one ``.npz`` (atomically): config, spaces, tables, the observations' index,
        the step count and the generator's state, so ``load`` continues learning exactly as this would."""
        meta = {
            "agent": type(self).__name__,
            "version": self.VERSION,
            "config": dataclasses.asdict(self.config),
            "observation_space": space_spec(self.observation_space),
            "action_space": space_spec(self.action_space),
            **self._save_meta(),
            "seed": self.seed,
            "t": self.t,
            "episodes": self.episodes,
            **self._save_counters(),
            "rng": self.rng.bit_generator.state,
        }
        save_npz(path, meta, {"observations": self.states.observations(), **self._save_tables()})

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Any:
        """Read an agent written by ``save``; a truncated, foreign or other-agent file is a ``ValueError``."""
        meta, arrays = load_npz(path, cls.__name__, cls.VERSION)
        try:
            agent = cls._rebuild(meta, arrays)
            observations = loading.observations(arrays, agent.observation_space)
            agent._load_tables(meta, arrays, len(observations))  # checks every table before it is used
            agent.states.restore(observations)
            agent.t = loading.number(meta, "t", 0)
            agent.episodes = loading.number(meta, "episodes", 0)
            loading.generator_state(agent.rng, meta["rng"])
        except (KeyError, TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{path} is missing or has malformed agent data: {exc}") from exc
        return agent

    @classmethod
    def _rebuild(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> Any:
        """The agent a file describes, before its tables are read."""
        raise NotImplementedError

    def _save_meta(self) -> dict[str, Any]:
        """What the file's header holds besides the common fields; nothing here."""
        return {}

    def _save_counters(self) -> dict[str, Any]:
        """The agent's counters besides ``t`` and ``episodes``; none here."""
        return {}

    def _save_tables(self) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def _load_tables(self, meta: dict[str, Any], arrays: dict[str, np.ndarray], n: int) -> None:
        """Check and take the tables of ``n`` states (and the counters)."""
        raise NotImplementedError

    @staticmethod
    def _spaces(meta: dict[str, Any]) -> tuple[Any, Any]:
        """The observation and action spaces a file's header describes."""
        return space_from_spec(meta["observation_space"]), space_from_spec(meta["action_space"])

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(observation_space={self.observation_space}, action_space={self.action_space}, "
            f"{self._repr_extra()}states={self.n_states}, steps={self.t}, backend={backend.name()})"
        )

    def _repr_extra(self) -> str:
        return ""
