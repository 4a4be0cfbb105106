"""Shared machinery of the tabular agents (Pareto Q-learning, Q-learning).

Observation hashing into dense state indices, the compile switch (``jit``), the epsilon schedule and the
progress bar; the Pareto kernels are :mod:`agents._pareto`, the learning curve is
:class:`agents.History` and the ``.npz`` persistence :mod:`agents._persistence`.
This module imports only numpy, gymnasium and (optionally) numba: the agents never see an env class.

The numba path is used when numba imports and ``MO_LCS_NO_NUMBA`` is not set to a true value, as for the
classifier systems; the kernels are plain loops, so without numba the very same functions run in Python
(slower, same results).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces

from agents._persistence import load_npz, save_npz, space_from_spec, space_spec  # noqa: F401  (re-exported)
from agents.lcs import backend

ENV_VAR = backend.ENV_VAR
# Chosen once at import, from the same switch as the classifier systems (numba installed and
# ``MO_LCS_NO_NUMBA`` unset); unlike theirs, these kernels are not switched at run time, and being
# small they compile in the process on first use (a few seconds) rather than in a helper.
NUMBA_ENABLED = backend.numba_selected()


def jit(function: Callable[..., Any]) -> Callable[..., Any]:
    """``numba.njit(cache=True)`` when numba is enabled, else the function unchanged.

    The plain function stays reachable as ``.py_func`` either way, so tests can compare both paths.
    """
    if not NUMBA_ENABLED:
        function.py_func = function  # type: ignore[attr-defined]
        return function
    return backend.jit(function)


def backend_name() -> str:
    """``"numba"`` or ``"numpy"``: the path the kernels run on, named as every agent names it."""
    return backend.name()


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


# ------------------------------------------------------------------------------------------ history
# ------------------------------------------------------------------------------------------ configs
def epsilon_rules(config: Any) -> list[tuple[str, bool]]:
    """The rules every tabular config shares: its bool fields, `gamma` and the linear epsilon schedule
    (`epsilon`, `epsilon_final`, decay steps), each of the right type and in range."""
    from agents.config import bool_rules, integer_field, real_field

    return [
        *bool_rules(config),
        ("gamma", real_field(config.gamma, 0.0, 1.0)),
        ("epsilon", real_field(config.epsilon, 0.0, 1.0)),
        ("epsilon_final", real_field(config.epsilon_final, 0.0, 1.0)),
        ("epsilon_decay_steps", integer_field(config, "epsilon_decay_steps", 0)),
    ]


def finite_or_none(value: float) -> float | None:
    return None if math.isinf(value) else float(value)
