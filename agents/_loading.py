"""Checks of a loaded agent file: every array and number is checked before any kernel sees it.

``load`` trusts nothing in the file. A compiled kernel indexes arrays without bounds checks, so an
out-of-range action, weight, slot or length in a crafted or damaged file would read or write outside
its arrays (a crash, or a wrong answer); these checks turn each such file into a ``ValueError`` naming
the field and what is wrong with it.
"""

from __future__ import annotations

import operator
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

KINDS = {"int": "iu", "float": "f", "bool": "b"}


class FileError(ValueError):
    """A saved field that does not fit the agent: the field's name and the problem."""


def array(
    arrays: Mapping[str, np.ndarray],
    name: str,
    kind: str,
    shape: Sequence[int | None],
    *,
    low: float | None = None,
    high: float | None = None,
    below: float | None = None,
    infinite: bool = False,
) -> np.ndarray:
    """The saved array ``name``, checked: its dtype kind (``"int"``, ``"float"``), its shape (``None``
    matches any length), its values within ``[low, high]`` (and ``< below``), finite unless ``infinite``
    (NaN never)."""
    if name not in arrays:
        raise FileError(f"saved field {name!r} is missing")
    value = arrays[name]
    if value.dtype.kind not in KINDS[kind]:
        raise FileError(f"saved field {name!r} has dtype {value.dtype}, expected {kind}")
    if value.ndim != len(shape) or any(
        e is not None and e != s for e, s in zip(shape, value.shape, strict=True)
    ):
        want = tuple("*" if e is None else e for e in shape)
        raise FileError(f"saved field {name!r} has shape {value.shape}, expected {want}")
    if value.size == 0:
        return value
    if kind == "float":
        if np.isnan(value).any():
            raise FileError(f"saved field {name!r} holds NaN")
        if not infinite and not np.isfinite(value).all():
            raise FileError(f"saved field {name!r} holds an infinite value")
    if low is not None and value.min() < low:
        raise FileError(f"saved field {name!r} holds {value.min()!r}, below its least value {low!r}")
    if high is not None and value.max() > high:
        raise FileError(f"saved field {name!r} holds {value.max()!r}, above its largest value {high!r}")
    if below is not None and value.max() >= below:
        raise FileError(f"saved field {name!r} holds {value.max()!r}, not below {below!r}")
    return value


def number(meta: Mapping[str, Any], name: str, low: int, high: int | None = None) -> int:
    """The saved integer ``meta[name]`` within ``[low, high]`` (a bool, a float or a string is refused)."""
    value = meta.get(name)
    try:
        if isinstance(value, bool):
            raise TypeError
        n = operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise FileError(f"saved value {name!r} must be an int, got {value!r}") from None
    if n < low or (high is not None and n > high):
        raise FileError(
            f"saved value {name!r} is {n}, outside [{low}, {high if high is not None else 'inf'}]"
        )
    return n


def require(ok: bool, message: str) -> None:
    """A ``FileError`` with ``message`` unless ``ok``."""
    if not ok:
        raise FileError(message)


def observations(arrays: Mapping[str, np.ndarray], space: Any) -> np.ndarray:
    """The tabular agents' saved observations: int64, one row per state (one value for ``Discrete``),
    each inside ``space``."""
    scalar = isinstance(space, spaces.Discrete)
    size = None if scalar else int(np.prod(space.shape))
    rows = array(arrays, "observations", "int", (None,) if scalar else (None, size))
    for row in rows:
        obs = np.int64(row) if scalar else row.reshape(space.shape).astype(space.dtype)
        if not space.contains(obs):
            raise FileError(f"saved field 'observations' holds {row.tolist()!r}, outside {space}")
    return rows


def generator_state(generator: np.random.Generator, state: Any) -> None:
    """Set ``generator`` to the saved ``state``, refusing one of another kind or shape."""
    expected = generator.bit_generator.state
    if not isinstance(state, dict) or state.get("bit_generator") != expected["bit_generator"]:
        raise FileError(f"saved value 'rng' is not a {expected['bit_generator']} state: {state!r}")
    try:
        generator.bit_generator.state = state
    except (TypeError, ValueError, KeyError, OverflowError) as error:
        raise FileError(f"saved value 'rng' is malformed: {error}") from None
