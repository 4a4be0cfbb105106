"""Input checks every env shares: a discrete action, a ``(row, col)`` cell, the render mode and positive
counts, with clear errors.

An action outside the space raises ``gymnasium.error.InvalidAction`` (never ``assert``, which
``python -O`` strips); a bad cell raises ``ValueError`` naming the argument.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.error import InvalidAction

# Rewards and reward spaces are float32: a reward value above this would be inf there.
FLOAT32_MAX = float(np.finfo(np.float32).max)


def check_action(action: Any, space: spaces.Space, names: Sequence[str] = (), who: str = "") -> int:
    """``action`` as a Python int if ``space`` contains it (bools excluded), else ``InvalidAction``."""
    assert isinstance(space, spaces.Discrete)  # every env of this package has Discrete actions
    n = int(space.n)
    if isinstance(action, np.integer) and 0 <= action < n:  # what argmax returns: the common case
        return int(action)
    if isinstance(action, (bool, np.bool_)) or not _contains(space, action):
        named = f" ({', '.join(names)})" if names else ""
        raise InvalidAction(
            f"action {action!r} of type {type(action).__name__}{' for ' + who if who else ''} is not in "
            f"{space}: pass an integer in [0, {n}){named}"
        )
    return int(action)


def _contains(space: spaces.Discrete, action: Any) -> bool:
    # gymnasium 1.1 casts a Python int to int64 inside contains(): an OverflowError past its range
    try:
        return bool(space.contains(action))
    except OverflowError:
        return False


def check_cell(cell: Any, shape: tuple[int, int], name: str, what: str = "map") -> tuple[int, int]:
    """``cell`` as a ``(row, col)`` tuple of ints inside a grid of ``shape``, else ``ValueError``."""
    try:
        r, c = (int(v) for v in np.asarray(cell, dtype=np.int64).reshape(2))
        if not np.array_equal(np.asarray(cell, dtype=np.float64).reshape(2), [r, c]):
            raise ValueError
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (row, col) pair of integers, got {cell!r}") from None
    rows, cols = shape
    if not (0 <= r < rows and 0 <= c < cols):
        raise ValueError(f"{name} {(r, c)} is outside the {rows}x{cols} {what}")
    return (r, c)


def check_render_mode(render_mode: Any, metadata: dict[str, Any]) -> str | None:
    """``render_mode`` if it is None or one of ``metadata["render_modes"]``, else a ``ValueError``."""
    if render_mode is not None and render_mode not in metadata["render_modes"]:
        raise ValueError(
            f"render_mode must be None or one of {metadata['render_modes']}, got {render_mode!r}"
        )
    return render_mode


def check_positive_int(value: Any, name: str) -> int:
    """``value`` as a Python int >= 1 (a numpy integer too; a bool, a float or a string is refused)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name} must be a positive int, got {value!r}")
    return int(value)


def check_reset_options(options: Any, accepted: Sequence[str]) -> Mapping[str, Any]:
    """``options`` (``{}`` for None) after checking it is a dict whose keys are all in ``accepted``.

    Gymnasium's envs ignore keys they do not know; here a misspelt key (``"strat"``) would silently start
    the episode somewhere else, so it is a ``ValueError``."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict or None, got {options!r}")
    unknown = sorted(str(key) for key in options if key not in accepted)
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; this env takes {sorted(accepted)}")
    return options
