"""Choice of the compiled (numba) or pure-numpy path for the hot loops of the classifier-system core.

The numba path is selected when numba imports and ``MO_LCS_NO_NUMBA`` is not set to a true value
(``1``, ``true``, ``yes``, ``on``). Without numba the numpy path is used and one warning says so. Both paths
compute every quantity in the same order, so the same seed gives the same learning curve on either, and
an agent may move from one to the other between two problems without changing its results.

**Compiling in the background.** numba needs about a minute on two cores to compile the core's operators
the first time (afterwards they load from numba's on-disk cache in a second or two). So that a first
``learn()`` does not wait for it, the first LCS agent of a process whose compiled kernels are not cached
yet starts one helper process (:mod:`agents.lcs._warmup`) that builds the same agent on a synthetic env
of the same spaces, compiles everything it calls into numba's cache, and leaves a marker beside that
cache. Until the helper is done the agents run on the numpy path; an agent checks at the start of each
problem and moves to the compiled path once it is (:func:`refresh`). The helper writes nothing but
numba's cache and its marker; it finishes its compile even if the process that started it ends first, so
the next run starts compiled. Concurrent helpers (parallel benchmark workers) take turns on a lock, and
the second finds the cache warm. numba caches beside the package when that folder is writable and in
the user's cache folder otherwise (``NUMBA_CACHE_DIR`` overrides both). :func:`wait_compiled` blocks
until the compiled path is in use (timing benchmarks call it first); :func:`use_numba` switches at run
time, compiling in the process if need be (the tests compare the two paths in one process).
"""

from __future__ import annotations

import hashlib
import os
import pickle
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

ENV_VAR = "MO_LCS_NO_NUMBA"
CHILD_VAR = "MO_LCS_WARMUP_CHILD"
"""Set in the helper process: it compiles in place instead of starting a helper of its own."""

try:
    import numba as _numba
except ImportError:  # pragma: no cover - exercised only where numba is absent
    _numba = None

NUMBA_AVAILABLE = _numba is not None
_disabled = os.environ.get(ENV_VAR, "").strip().lower() in {"1", "true", "yes", "on"}
_in_child = os.environ.get(CHILD_VAR) == "1"
_state = {
    "numba": NUMBA_AVAILABLE and not _disabled,  # the path selected
    "forced": _in_child,  # compile in this process on first use (use_numba(True), the helper)
    "ready": False,  # every helper started by this process has filled the cache
}
_helpers: dict[str, Any] = {}  # key -> "ready" | "failed" | subprocess.Popen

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


def numba_selected() -> bool:
    """True when the compiled path is the one chosen (numba installed, not switched off)."""
    return _state["numba"]


def numba_enabled() -> bool:
    """True when the kernels run compiled right now: selected, and compiled (or compiling on demand)."""
    return _state["numba"] and (_state["forced"] or _state["ready"])


def name() -> str:
    """``"numba"`` or ``"numpy"``: the path selected (the numba path runs on numpy while it compiles)."""
    return "numba" if _state["numba"] else "numpy"


@contextmanager
def use_numba(flag: bool) -> Iterator[None]:
    """Run a block on the compiled (``True``, compiled in this process if not cached) or the numpy
    (``False``) path, then restore the choice."""
    if flag and not NUMBA_AVAILABLE:
        raise RuntimeError("numba is not installed, so its path cannot be selected")
    previous = dict(_state)
    _state["numba"] = bool(flag)
    _state["forced"] = bool(flag) or previous["forced"]
    try:
        yield
    finally:
        _state.update(previous)


# ---------------------------------------------------------------------------------- background compile
def _fingerprint(key: str) -> str:
    """What the compiled code depends on: the key, the interpreter, numba and every agents source file."""
    digest = hashlib.sha256(key.encode())
    digest.update(f"{sys.version}|{getattr(_numba, '__version__', '')}|{sys.platform}".encode())
    root = Path(__file__).resolve().parents[1]
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:24]


def _cache_folder() -> Path | None:
    """The folder numba caches the operators in (its own choice of locator), or None if it has none."""
    from agents.lcs import steps

    try:
        return Path(steps.COMPILED.step._cache._cache_path)
    except AttributeError:  # pragma: no cover - a numba without that attribute: no marker, always compile
        return None


def marker_path(key: str) -> Path | None:
    """The file the helper writes once the compiled kernels for ``key`` are in numba's cache."""
    folder = _cache_folder()
    return None if folder is None else folder / f"mo-lcs-compiled-{_fingerprint(key)}.ok"


def prepare(agent: Any) -> None:
    """Make sure the compiled kernels ``agent`` needs are, or are being, compiled into numba's cache.

    Called by every LCS agent when it is built. Starts at most one helper per kind of agent and
    observation space in a process; does nothing on the numpy path or when compiling in place."""
    if not _state["numba"] or _state["forced"]:
        return
    space = agent.observation_space
    key = f"{type(agent).__module__}.{type(agent).__qualname__}|{type(space).__name__}|{space.dtype}"
    if key in _helpers:
        refresh()
        return
    marker = marker_path(key)
    if marker is not None and marker.exists():
        _helpers[key] = "ready"
    else:
        _helpers[key] = _start_helper(agent, key)
    refresh()


def _start_helper(agent: Any, key: str) -> Any:
    request = {"key": key, "class": (type(agent).__module__, type(agent).__qualname__), **agent._rebuild_args()}
    log = tempfile.TemporaryFile()
    helper = subprocess.Popen(
        [sys.executable, "-m", "agents.lcs._warmup"],
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=log,
        env={**os.environ, CHILD_VAR: "1"},
        cwd=Path(__file__).resolve().parents[2],  # import this very package, wherever the caller runs
    )
    assert helper.stdin is not None
    try:
        helper.stdin.write(pickle.dumps(request))
        helper.stdin.close()
    except BrokenPipeError:  # pragma: no cover - the helper died at once; poll() reports it
        pass
    helper.log = log  # type: ignore[attr-defined]
    return helper


def refresh() -> None:
    """Move to the compiled path once every helper this process started has filled the cache. A helper
    that failed leaves the process on the numpy path, with one warning carrying its last error line."""
    if _state["ready"] or not _helpers:
        return
    for key, helper in list(_helpers.items()):
        if isinstance(helper, str):
            continue
        code = helper.poll()
        if code is None:
            return
        helper.log.seek(0)
        lines = helper.log.read().decode(errors="replace").strip().splitlines()
        helper.log.close()
        _helpers[key] = "ready" if code == 0 else "failed"
        if code != 0:
            reason = lines[-1] if lines else f"exit status {code}"
            warnings.warn(
                f"compiling the classifier-system kernels with numba failed ({reason}); the agents keep "
                "their numpy path (same results, slower)",
                RuntimeWarning,
                stacklevel=3,
            )
    _state["ready"] = all(helper == "ready" for helper in _helpers.values())


def wait_compiled(timeout: float | None = None) -> bool:
    """Wait for the helpers to finish (at most ``timeout`` seconds); True once the compiled path is in
    use, False on the numpy path (selected, or after a failed compile)."""
    deadline = None if timeout is None else time.monotonic() + timeout
    for helper in list(_helpers.values()):
        if not isinstance(helper, str):
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            try:
                helper.wait(remaining)
            except subprocess.TimeoutExpired:
                break
    refresh()
    return numba_enabled()
