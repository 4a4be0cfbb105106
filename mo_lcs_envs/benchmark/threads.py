"""One thread per worker: the harness pins torch, OpenMP and BLAS in the processes that learn.

Each seed is one worker process, and the local backend runs one per core. A deep-learning agent whose
libraries each start a thread per core would then run ``cores x cores`` threads on ``cores`` cores,
each worker's threads competing with the others' (``benchmarks/bench_morl_baselines.py`` measures
Envelope's env steps/s both ways). So the harness sets, for the processes it starts, the thread-count
variables that OpenMP, the BLAS libraries and torch read when they load, and sets torch's own count in
the process that learns. A variable the user has set is left as it is.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager

# Read when each library loads: OpenMP (torch's intra-op pool too), MKL, OpenBLAS (numpy's), BLIS,
# Apple Accelerate, numexpr.
THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)
DEFAULT_THREADS = 1


def check_threads(threads: int | None) -> int | None:
    """``threads`` as given: a positive int, or ``None`` (leave every library its own default)."""
    if threads is None:
        return None
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    return threads


def thread_variables(threads: int | None, environ: Mapping[str, str] | None = None) -> dict[str, str]:
    """The variables to set for a worker: each of ``THREAD_VARIABLES`` the user has not set, to
    ``threads`` (none for ``threads=None``)."""
    environ = os.environ if environ is None else environ
    if check_threads(threads) is None:
        return {}
    return {name: str(threads) for name in THREAD_VARIABLES if name not in environ}


@contextmanager
def worker_environment(threads: int | None) -> Iterator[dict[str, str]]:
    """Set :func:`thread_variables` in ``os.environ`` while worker processes are started (they inherit
    it), and restore it afterwards; yields what was set."""
    added = thread_variables(threads)
    os.environ.update(added)
    try:
        yield added
    finally:
        for name in added:
            os.environ.pop(name, None)


def pin_torch(threads: int | None) -> Callable[[], None]:
    """Set torch's intra-op thread count in this process, if torch is imported (the agent imports it) and
    the user set neither ``OMP_NUM_THREADS`` nor ``MKL_NUM_THREADS``; returns what restores it."""
    torch = sys.modules.get("torch")
    if check_threads(threads) is None or torch is None or not hasattr(torch, "set_num_threads"):
        return lambda: None
    if any(name in os.environ and os.environ[name] != str(threads) for name in THREAD_VARIABLES[:2]):
        return lambda: None  # the user's own setting
    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    return lambda: torch.set_num_threads(before)
