"""The one switch between the compiled (numba) and the pure-numpy path, for every agent of the package.

**The choice**, made once at import: the numba path when numba imports and ``MO_LCS_NO_NUMBA`` is not set
to a true value (``1``, ``true``, ``yes``, ``on``), else the numpy path (one warning says so when numba is
missing). :func:`name` reports it as ``"numba"`` or ``"numpy"``, for the classifier systems and the
tabular agents alike. Both paths compute every quantity in the same order, so a seed gives the same
learning curve on either.

**One source, two paths.** An operator of the classifier-system core is a plain function marked
:func:`kernel`: Python runs it as it is, numba compiles it wherever compiled code calls it (numba's
``register_jitable``). A primitive whose fast form differs (a vectorised numpy expression for Python, a
loop for numba) has its loop marked :func:`loop_of` the numpy function (numba's ``overload``): compiled
code calls the loop, Python the expression. :func:`pick` gives the form of a kernel in use right now:
the function itself, or its compiled dispatcher (:func:`compiled`, cached on disk by numba). The tabular
agents' kernels are :func:`jit`: compiled at first call on the numba path, plain Python otherwise.

**A fresh cache.** numba checks a cached function against its own source file only, so an edit to a
primitive in another file would be served stale. Every cached function of this package is stamped
instead with a digest of all the package's source files (:class:`_PackageSources`): any edit recompiles.

**Compiling in the background.** numba needs about a minute on two cores to compile the core's operators
the first time (afterwards they load from its cache in a second or two). So that a first ``learn()`` does
not wait, the first LCS agent of a process whose kernels are not cached starts one helper process
(:mod:`agents.lcs._warmup`) that builds the same agent on a synthetic env of the same spaces, compiles
everything it calls into numba's cache and leaves a marker beside it. Until then the agents run on the
numpy path; an agent checks at the start of each problem and moves to the compiled path once the helper
is done (:func:`refresh`). The helper writes nothing but the cache and its marker, and finishes even if
the process that started it ends first. Concurrent helpers take turns on a lock, and the second finds
the cache warm. numba caches beside the package when that folder is writable and in the user's cache
folder otherwise (``NUMBA_CACHE_DIR`` overrides both). :func:`wait_compiled` blocks until the compiled
path is in use (timing benchmarks call it first); :func:`use_numba` switches for a block, compiling in
the process if need be (the tests compare the two paths in one process).
"""

from __future__ import annotations

import functools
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
PACKAGE = Path(__file__).resolve().parents[1]
"""The ``agents`` package folder: its sources are what the compiled code depends on."""

try:
    import numba as _numba
except ImportError:  # pragma: no cover - exercised only where numba is absent
    _numba = None

NUMBA_AVAILABLE = _numba is not None
_disabled = os.environ.get(ENV_VAR, "").strip().lower() in {"1", "true", "yes", "on"}
_state = {
    "numba": NUMBA_AVAILABLE and not _disabled,  # the path selected
    "forced": os.environ.get(CHILD_VAR) == "1",  # compile in this process on first use (use_numba, helper)
    "ready": False,  # every helper started by this process has filled the cache
}
_helpers: dict[str, Any] = {}  # key -> "ready" | "failed" | subprocess.Popen
JIT_OPTIONS = {"error_model": "numpy"}
"""How numba compiles every kernel. numpy's error model: a float division is the IEEE one, with no test
for a zero divisor around it (numba's default raises ZeroDivisionError, like Python, and pays a branch
per division). No kernel divides by zero: the results are the same, and the loops faster."""
_loops: dict[Callable[..., Any], Callable[..., Any]] = {}  # numpy form -> its compiled loop
_dispatchers: dict[Callable[..., Any], Any] = {}

if not NUMBA_AVAILABLE and not _disabled:  # pragma: no cover
    warnings.warn(
        "numba is not installed: the agents use their pure-numpy path (install mo-lcs-envs[fast] for the "
        "compiled one)",
        RuntimeWarning,
        stacklevel=2,
    )


def numba_selected() -> bool:
    """True when the compiled path is the one chosen (numba installed, not switched off)."""
    return _state["numba"]


def numba_enabled() -> bool:
    """True when the kernels run compiled right now: selected, and compiled (or compiling on demand)."""
    return _state["numba"] and (_state["forced"] or _state["ready"])


def name() -> str:
    """``"numba"`` or ``"numpy"``: the path selected (the LCS agents run on numpy while it compiles)."""
    return "numba" if _state["numba"] else "numpy"


# ------------------------------------------------------------------------------------------ one source
def kernel(function: Callable[..., Any]) -> Callable[..., Any]:
    """Mark an operator that compiled code may call: returned unchanged, so Python runs it as it is."""
    if _numba is not None:
        from numba.extending import register_jitable

        register_jitable(**JIT_OPTIONS)(function)
    return function


def loop_of(numpy_form: Callable[..., Any]) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Mark ``loop`` as the compiled form of the primitive ``numpy_form`` (same arguments, same result)."""

    def register(loop: Callable[..., Any]) -> Callable[..., Any]:
        _loops[numpy_form] = loop
        if _numba is not None:
            from numba.extending import overload

            overload(numpy_form, jit_options=JIT_OPTIONS, strict=False)(lambda *args: loop)
        return loop

    return register


def compiled(function: Callable[..., Any]) -> Any:
    """The numba dispatcher of a kernel (of its loop, for a primitive), made once and cached on disk."""
    dispatcher = _dispatchers.get(function)
    if dispatcher is None:
        if _numba is None:
            raise RuntimeError("numba is not installed, so no kernel can be compiled")
        dispatcher = _numba.njit(cache=True, nogil=True, **JIT_OPTIONS)(_loops.get(function, function))
        _dispatchers[function] = dispatcher
    return dispatcher


def pick(function: Callable[..., Any]) -> Any:
    """The form of a kernel in use right now: compiled on the numba path once compiled, else Python."""
    return compiled(function) if numba_enabled() else function


def jit(function: Callable[..., Any]) -> Callable[..., Any]:
    """A tabular agent's kernel: its numba dispatcher on the numba path (compiled at first call, in this
    process: these are small), the function unchanged on the numpy path."""
    return compiled(function) if _state["numba"] else function


@contextmanager
def use_numba(flag: bool) -> Iterator[None]:
    """Run a block on the compiled (``True``, compiled in this process if not cached) or the numpy
    (``False``) path, then restore the choice. The tabular agents keep the path chosen at import."""
    if flag and not NUMBA_AVAILABLE:
        raise RuntimeError("numba is not installed, so its path cannot be selected")
    previous = dict(_state)
    _state["numba"] = bool(flag)
    _state["forced"] = bool(flag) or previous["forced"]
    try:
        yield
    finally:
        _state.update(previous)


# ------------------------------------------------------------------------------------------ the cache
@functools.lru_cache(maxsize=1)
def sources_digest() -> str:
    """SHA-256 over the relative path and bytes of every ``.py`` file of the package, read once."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _install_cache_stamp() -> None:
    """Put :class:`_PackageSources` first among numba's cache locators (numba ships no public hook)."""
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl

    class _PackageSources(caching._CacheLocator):
        """numba's own choice of cache folder for a function of this package, with a freshness stamp over
        all the package's sources instead of the function's own file."""

        def __init__(self, inner: Any) -> None:
            self._inner = inner

        def ensure_cache_path(self) -> None:
            self._inner.ensure_cache_path()

        def get_cache_path(self) -> str:
            return self._inner.get_cache_path()

        def get_source_stamp(self) -> str:
            return sources_digest()

        def get_disambiguator(self) -> str:
            return self._inner.get_disambiguator()

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            if not Path(py_file).resolve().is_relative_to(PACKAGE):
                return None
            for other in impl._locator_classes:
                inner = None if other is cls else other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner)
            return None

    if not any(c.__name__ == "_PackageSources" for c in impl._locator_classes):
        impl._locator_classes.insert(0, _PackageSources)


if _numba is not None:
    _install_cache_stamp()


def _cache_folder() -> Path | None:
    """The folder numba caches the core's operators in, or None if it has none."""
    from agents.lcs import steps

    try:
        return Path(compiled(steps.step_from_python)._cache._cache_path)
    except AttributeError:  # pragma: no cover - a numba without that attribute: no marker, always compile
        return None


def marker_path(key: str) -> Path | None:
    """The file the helper writes once the compiled kernels for ``key`` are in numba's cache: named by
    the key, the interpreter, numba and the package's sources."""
    folder = _cache_folder()
    if folder is None:
        return None
    stamp = f"{key}|{sys.version}|{getattr(_numba, '__version__', '')}|{sys.platform}|{sources_digest()}"
    return folder / f"mo-lcs-compiled-{hashlib.sha256(stamp.encode()).hexdigest()[:24]}.ok"


# ------------------------------------------------------------------------------------ background compile
def prepare(agent: Any) -> None:
    """Make sure the compiled kernels ``agent`` needs are, or are being, compiled into numba's cache.

    Called by every LCS agent when it is built. Starts at most one helper per kind of agent and
    observation space in a process; does nothing on the numpy path or when compiling in place."""
    if not _state["numba"] or _state["forced"]:
        return
    space = agent.observation_space
    key = f"{type(agent).__module__}.{type(agent).__qualname__}|{type(space).__name__}|{space.dtype}"
    if key not in _helpers:
        marker = marker_path(key)
        _helpers[key] = "ready" if marker is not None and marker.exists() else _start_helper(agent, key)
    refresh()


def _start_helper(agent: Any, key: str) -> Any:
    request = {
        "key": key,
        "class": (type(agent).__module__, type(agent).__qualname__),
        **agent._rebuild_args(),
    }
    log = tempfile.TemporaryFile()  # noqa: SIM115 - the helper writes it until refresh() reads and closes it
    helper = subprocess.Popen(
        [sys.executable, "-m", "agents.lcs._warmup"],
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=log,
        env={**os.environ, CHILD_VAR: "1"},
        cwd=PACKAGE.parent,  # import this very package, wherever the caller runs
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
