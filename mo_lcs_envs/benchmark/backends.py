"""Where the seeds run: in this process, in worker processes (``local``) or on Ray (``ray``).

Every backend runs the same loop (:func:`_collect`): each seed stores its result the moment its numbers
are complete (``keep``), and the loop hands it to ``on_done`` as the seed finishes. A seed that fails
does not stop the others, whose results are kept; the first failure is raised after the last seed. After
a write that failed (a full disk) the seeds not started are dropped. An interrupt stops every worker at
once, so that none is left writing into the run's folder.

A local worker dies with the process that started it, however that ends (``kill -9`` included): on
Linux the kernel sends it SIGTERM when its parent dies (``prctl(PR_SET_PDEATHSIG)``), and everywhere a
thread of the worker watches its parent and stops it (:func:`_die_with_parent`). SIGTERM unwinds the
seed, removing the temporary of a file being written, and the worker exits without writing more.
"""

from __future__ import annotations

import functools
import os
import queue as queues
import signal
import sys
import threading
from collections.abc import Callable, Collection, Iterable
from concurrent.futures import FIRST_COMPLETED, CancelledError, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.learning import run_seed
from mo_lcs_envs.benchmark.store import write_result
from mo_lcs_envs.benchmark.threads import DEFAULT_THREADS, thread_variables, worker_environment
from mo_lcs_envs.evaluation.protocol import raised_in_agent

# How often the local backend's loop moves the progress bars while it waits for a seed to finish.
PROGRESS_SECONDS = 0.05
# How long a worker whose parent died may take to unwind its seed after SIGTERM before it is killed.
UNWIND_SECONDS = 2.0
PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>

OnDone = Callable[[dict[str, Any]], None]


@dataclass(frozen=True)
class Plan:
    """The seeds a backend runs, and how: ``media_seed`` also draws the policy map and the rollout video
    into ``out``; ``threads`` is each worker's thread count (:mod:`mo_lcs_envs.benchmark.threads`)."""

    experiment: Experiment
    seeds: tuple[int, ...]
    out: Path
    media_seed: int | None = None
    #: the seed relearned only to draw the video: its stored result is kept, not written again
    relearned: int | None = None
    workers: int = 1
    threads: int | None = DEFAULT_THREADS

    def media_dir(self, seed: int) -> str | None:
        return str(self.out) if seed == self.media_seed else None

    def keep(self, seed: int) -> Callable[[dict[str, Any]], None] | None:
        """What stores ``seed``'s result as soon as its numbers are complete (picklable, for workers)."""
        return None if seed == self.relearned else functools.partial(write_result, self.out)


class Progress:
    """Two bars, learning problems and evaluation snapshots, over all pending seeds (tqdm if installed)."""

    def __init__(self, total_learning: int, total_evals: int, enabled: bool, unit: str = "problems") -> None:
        self.bars: dict[str, Any] = {}
        if not enabled:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return
        short = "pb" if unit == "problems" else "st"
        self.bars["learn"] = tqdm(total=total_learning, desc=f"learning  ({unit})", unit=short, position=0)
        self.bars["eval"] = tqdm(total=total_evals, desc="evaluation (snapshots)", unit="ev", position=1)

    def update(self, kind: str, n: int) -> None:
        if kind in self.bars:
            self.bars[kind].update(n)

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()


# ------------------------------------------------------------------ the loop every backend runs
def _collect(
    handles: Iterable[Any],
    finished: Callable[[Collection[Any]], Iterable[Any]],
    result_of: Callable[[Any], dict[str, Any]],
    on_done: OnDone,
    cancel: Callable[[Any], bool],
) -> None:
    """``on_done`` each seed's result as it finishes: ``finished(pending)`` waits for some of the pending
    ``handles`` to finish, ``result_of(handle)`` is the result (or raises the seed's error). The first
    error is kept and raised after the last seed, so that the other seeds still finish and are saved.
    After a write that failed (an ``OSError`` not raised inside the agent: a full disk), the seeds not
    started yet are cancelled (``cancel(handle)`` says whether it was), as they could not be kept; those
    running finish, and are kept if there is room."""
    pending = list(handles)
    failure: BaseException | None = None
    while pending:
        for handle in list(finished(pending)):
            pending.remove(handle)
            try:
                result = result_of(handle)
            except CancelledError:
                continue
            except Exception as error:
                failure = failure or error
                if isinstance(error, OSError) and raised_in_agent(error) is None:
                    pending = [h for h in pending if not cancel(h)]
                continue
            on_done(result)
    if failure is not None:
        raise failure


# ------------------------------------------------------------------ local
def _run_local(plan: Plan, on_done: OnDone, progress: Progress) -> None:
    data = plan.experiment.to_dict()
    if plan.workers <= 1 or len(plan.seeds) == 1:

        def result_of(seed: int) -> dict[str, Any]:
            return run_seed(data, seed, plan.media_dir(seed), progress.update, plan.threads, plan.keep(seed))

        _collect(plan.seeds, lambda pending: pending[:1], result_of, on_done, lambda seed: True)
        return
    import multiprocessing

    context = multiprocessing.get_context("spawn")  # fork and pygame/threads do not mix
    reports = context.Queue()  # the workers' progress; given them as they start (an initializer argument)
    # the workers inherit the thread-count variables: their libraries read them when they load
    with worker_environment(plan.threads):
        pool = ProcessPoolExecutor(
            max_workers=plan.workers, mp_context=context, initializer=_start_worker, initargs=(reports,)
        )
        try:
            futures = [
                pool.submit(_worker_seed, data, seed, plan.media_dir(seed), plan.threads, plan.keep(seed))
                for seed in plan.seeds
            ]

            def finished(pending):
                done, _ = wait_futures(pending, timeout=PROGRESS_SECONDS, return_when=FIRST_COMPLETED)
                _drain(reports, progress)
                return done

            _collect(
                futures, finished, lambda future: future.result(), on_done, lambda future: future.cancel()
            )
        except BaseException:
            _stop(pool)  # interrupted: queued seeds are dropped, running ones stopped, finished ones kept
            raise
        finally:
            reports.close()
        pool.shutdown()


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued seeds and terminate the workers, so an interrupt returns at once and leaves no
    process writing into the run's folder."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own workers
    for process in processes:
        process.terminate()  # the worker unwinds its seed (``_start_worker``) and exits
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():  # stuck in native code that does not return to Python: stop it hard
            process.kill()
            process.join(timeout=5)
    # after the workers: one reading its next seed when the pool closes its queue would print the error
    pool.shutdown(wait=False, cancel_futures=True)


# The progress queue of this worker process (set by its initializer).
_reports: Any = None


def _start_worker(reports) -> None:
    """A pool worker leaves Ctrl-C (sent to the whole process group) to the main process, which stops
    it with SIGTERM (``_stop``); SIGTERM then unwinds the seed, so the file being written (the video:
    its temporary, its ffmpeg) is cleaned up rather than left behind, and the worker exits. It dies with
    its parent (:func:`_die_with_parent`)."""
    global _reports
    _reports = reports
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_worker)
    _die_with_parent()


def _die_with_parent() -> None:
    """Stop this worker when the process that started it ends, however it ends: SIGTERM from the kernel
    on Linux (``prctl``), and on every system a thread that waits for the parent's end, then sends
    SIGTERM and, should the seed not unwind within ``UNWIND_SECONDS``, ends the process."""
    import multiprocessing

    parent = multiprocessing.parent_process()
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if parent is None:
        return
    if sys.platform.startswith("linux") and os.getppid() != parent.pid:
        os._exit(128 + signal.SIGTERM)  # the parent died before prctl was in place
    threading.Thread(target=_watch_parent, args=(parent.sentinel,), name="parent-watch", daemon=True).start()


def _watch_parent(sentinel: int) -> None:
    from multiprocessing.connection import wait

    wait([sentinel])
    os.kill(os.getpid(), signal.SIGTERM)
    threading.Event().wait(UNWIND_SECONDS)
    os._exit(128 + signal.SIGKILL)


def _exit_worker(signum, frame) -> None:
    raise SystemExit(128 + signum)  # between seeds, multiprocessing exits on it without a traceback


def _worker_seed(data, seed, media, threads, keep):
    try:
        return run_seed(data, seed, media, _report, threads, keep)
    except SystemExit as stop:
        # the pool would report it as the seed's error and wait for the next seed: exit, unwound
        os._exit(stop.code if isinstance(stop.code, int) else 1)


def _report(kind: str, n: int) -> None:
    _reports.put((kind, n))


def _drain(reports, progress: Progress) -> None:
    while True:
        try:
            kind, n = reports.get_nowait()
        except (queues.Empty, OSError, ValueError):  # empty, or closed
            return
        progress.update(kind, n)


# ------------------------------------------------------------------ Ray
def _run_ray(plan: Plan, on_done: OnDone, progress: Progress) -> None:
    try:
        import ray
    except ImportError:
        raise ValueError("--backend ray needs Ray: pip install 'mo-lcs-envs[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(num_cpus=max(1, plan.workers), include_dashboard=False, log_to_driver=False)
    try:
        remote: Any = ray.remote(run_seed)  # pyright cannot see through Ray's decorator overloads
        variables = thread_variables(plan.threads)
        if variables:  # Ray's workers load their libraries with these set
            remote = remote.options(runtime_env={"env_vars": variables})
        data = plan.experiment.to_dict()
        refs = [
            remote.remote(data, seed, plan.media_dir(seed), None, plan.threads, plan.keep(seed))
            for seed in plan.seeds
        ]

        def finished(pending):
            done, _ = ray.wait(list(pending), num_returns=1)
            progress.update("learn", plan.experiment.budget)
            progress.update("eval", len(plan.experiment.checkpoints))
            return done

        _collect(refs, finished, ray.get, on_done, lambda ref: False)
    finally:
        if started_here:
            ray.shutdown()


BACKENDS: dict[str, Callable[[Plan, OnDone, Progress], None]] = {"local": _run_local, "ray": _run_ray}
