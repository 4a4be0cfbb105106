"""Argument checks the baselines share: a bad preference, target or budget is a ``ValueError`` that names
it, never an action chosen from NaNs or a silently empty run."""

from __future__ import annotations

import operator
from typing import Any

import numpy as np
from gymnasium import spaces


def check_vector(vector: Any, dim: int, name: str) -> np.ndarray:
    """``vector`` as a float64 array of shape ``(dim,)`` with finite entries."""
    try:
        v = np.asarray(vector, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {dim} numbers, got {vector!r}") from None
    if v.shape != (dim,):
        raise ValueError(
            f"{name} must have {dim} entries (shape ({dim},)), got {vector!r} of shape {v.shape}"
        )
    if not np.isfinite(v).all():
        raise ValueError(f"{name} must be finite, got {vector!r}")
    return v


def check_weights(weights: Any, dim: int, name: str = "weights") -> np.ndarray:
    """A linear preference: ``dim`` finite, non-negative numbers, not all zero (any scale)."""
    w = check_vector(weights, dim, name)
    if (w < 0).any() or not w.any():
        raise ValueError(f"{name} must be non-negative and not all zero, got {weights!r}")
    return w


def preference(weights: Any, dim: int) -> np.ndarray:
    """``check_weights(weights, dim)`` scaled to sum to 1, or equal weights when ``weights`` is None
    (what ``act(obs)`` serves without a preference). A linear or Tchebycheff choice does not depend on
    the scale, but huge weights (``1e300``) would overflow the scores to ties."""
    if weights is None:
        return np.full(dim, 1.0 / dim)
    w = check_weights(weights, dim)
    w = w / w.max()  # first by the largest, so that the sum cannot overflow
    return w / w.sum()


def check_int(value: Any, name: str, minimum: int, error: type[Exception] = ValueError) -> int:
    """``value`` as a Python int ``>= minimum`` (a numpy integer too; a bool, a float or a string is
    ``error``, a value below ``minimum`` a ``ValueError``, each naming ``name``)."""
    try:
        if isinstance(value, bool):
            raise TypeError
        n = operator.index(value)
    except TypeError:
        raise error(f"{name} must be an int >= {minimum}, got {type(value).__name__} {value!r}") from None
    if n < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {n}")
    return n


def check_problems(n_problems: Any) -> int:
    """A learning budget: a non-negative int (0 learns nothing, on purpose)."""
    return check_int(n_problems, "n_problems", 0)


def check_seed(seed: Any) -> int | None:
    """An agent's seed: ``None`` or an int >= 0 (a numpy integer becomes a Python int, so ``save`` can
    write it). A ``Generator`` is refused: the agent owns its generator, and sharing the caller's would
    make the caller's draws part of the agent's run."""
    return None if seed is None else check_int(seed, "seed", 0, TypeError)


def check_reward_dim(reward_dim: Any) -> int:
    """The number of objectives: an int >= 1 (not a bool, a float or a string)."""
    return check_int(reward_dim, "reward_dim", 1)


def check_action_space(agent: str, action_space: Any) -> int:
    """The number of actions of a ``Discrete`` space; anything else is a ``TypeError`` naming it."""
    if not isinstance(action_space, spaces.Discrete):
        raise TypeError(
            f"{agent} needs a Discrete action space, not {type(action_space).__name__} {action_space!r}"
        )
    return int(action_space.n)


def check_env_spaces(agent: Any, env: Any) -> None:
    """``learn`` in an env whose spaces are the agent's (else a ``ValueError`` showing both)."""
    if env.observation_space != agent.observation_space or env.action_space != agent.action_space:
        raise ValueError(
            f"the env's spaces ({env.observation_space}, {env.action_space}) differ from the agent's "
            f"({agent.observation_space}, {agent.action_space})"
        )


def first_failure(config: Any, rules: Any) -> None:
    """Raise ``ValueError`` naming the first ``(field, ok)`` of ``rules`` whose ``ok`` is false: the
    validation loop of every agent's config."""
    for name, ok in rules:
        if not ok:
            raise ValueError(
                f"{type(config).__name__}.{name} is out of range or of the wrong type: {getattr(config, name)!r}"
            )
