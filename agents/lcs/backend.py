"""Choice of the compiled (numba) or pure-numpy path for the hot loops of the classifier-system core.

The numba path is used when numba imports and ``MO_LCS_NO_NUMBA`` is not set to a true value
(``1``, ``true``, ``yes``, ``on``). Without numba the numpy path is used and one warning says so. Both paths
compute every quantity in the same order, so the same seed gives the same learning curve on either.
:func:`use_numba` switches at run time (the tests compare the two paths in one process).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

ENV_VAR = "MO_LCS_NO_NUMBA"

try:
    import numba as _numba
except ImportError:  # pragma: no cover - exercised only where numba is absent
    _numba = None

NUMBA_AVAILABLE = _numba is not None
_disabled = os.environ.get(ENV_VAR, "").strip().lower() in {"1", "true", "yes", "on"}
_state = {"numba": NUMBA_AVAILABLE and not _disabled}

if not NUMBA_AVAILABLE and not _disabled:  # pragma: no cover
    warnings.warn(
        "numba is not installed: the classifier-system agents use their pure-numpy path "
        "(install mo-lcs-envs[fast] for the compiled one)",
        RuntimeWarning,
        stacklevel=2,
    )


def jit(function: Callable[..., Any]) -> Callable[..., Any]:
    """``numba.njit(cache=True)`` when numba is importable, else the function unchanged (never called)."""
    if _numba is None:  # pragma: no cover
        return function
    return _numba.njit(cache=True, nogil=True)(function)


def numba_enabled() -> bool:
    """True when the compiled path is the one in use."""
    return _state["numba"]


def name() -> str:
    """``"numba"`` or ``"numpy"``: the path in use."""
    return "numba" if _state["numba"] else "numpy"


@contextmanager
def use_numba(flag: bool) -> Iterator[None]:
    """Run a block on the compiled (``True``) or the numpy (``False``) path, then restore the choice."""
    if flag and not NUMBA_AVAILABLE:
        raise RuntimeError("numba is not installed, so its path cannot be selected")
    previous = _state["numba"]
    _state["numba"] = bool(flag)
    try:
        yield
    finally:
        _state["numba"] = previous
