"""Where the seeds run: in this process, in worker processes (``local``) or on Ray (``ray``).

Every backend runs the same loop (:func:`_collect`): it hands each seed's result to ``on_done`` as the
seed finishes, and a seed that fails does not stop the others, whose results are kept; the first
failure is raised after the last seed. An interrupt stops every worker at once, so that none is left
writing into the run's folder.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Collection, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.learning import run_seed
from mo_lcs_envs.benchmark.threads import DEFAULT_THREADS, thread_variables, worker_environment

# How often the local backend's loop moves the progress bars while it waits for a seed to finish.
PROGRESS_SECONDS = 0.05

OnDone = Callable[[dict[str, Any]], None]


@dataclass(frozen=True)
class Plan:
    """The seeds a backend runs, and how: ``media_seed`` also draws the policy map and the rollout video
    into ``out``; ``threads`` is each worker's thread count (:mod:`mo_lcs_envs.benchmark.threads`)."""

    experiment: Experiment
    seeds: tuple[int, ...]
    out: Path
    media_seed: int | None = None
    workers: int = 1
    threads: int | None = DEFAULT_THREADS

    def media_dir(self, seed: int) -> str | None:
        return str(self.out) if seed == self.media_seed else None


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
) -> None:
    """``on_done`` each seed's result as it finishes: ``finished(pending)`` waits for some of the pending
    ``handles`` to finish, ``result_of(handle)`` is the result (or raises the seed's error). The first
    error is kept and raised after the last seed, so that the other seeds still finish and are saved."""
    pending = list(handles)
    failure: BaseException | None = None
    while pending:
        for handle in list(finished(pending)):
            pending.remove(handle)
            try:
                result = result_of(handle)
            except Exception as error:
                failure = failure or error
                continue
            on_done(result)
    if failure is not None:
        raise failure


# ------------------------------------------------------------------ local
def _run_local(plan: Plan, on_done: OnDone, progress: Progress) -> None:
    data = plan.experiment.to_dict()
    if plan.workers <= 1 or len(plan.seeds) == 1:

        def result_of(seed: int) -> dict[str, Any]:
            return run_seed(data, seed, plan.media_dir(seed), progress.update, plan.threads)

        _collect(plan.seeds, lambda pending: pending[:1], result_of, on_done)
        return
    import multiprocessing

    context = multiprocessing.get_context("spawn")  # fork and pygame/threads do not mix
    # the workers inherit the thread-count variables: their libraries read them when they load
    with worker_environment(plan.threads), context.Manager() as manager:
        queue = manager.Queue()
        pool = ProcessPoolExecutor(max_workers=plan.workers, mp_context=context, initializer=_worker_signals)
        try:
            futures = [
                pool.submit(_queued_run, data, seed, plan.media_dir(seed), queue, plan.threads)
                for seed in plan.seeds
            ]

            def finished(pending):
                done, _ = wait_futures(pending, timeout=PROGRESS_SECONDS, return_when=FIRST_COMPLETED)
                _drain(queue, progress)
                return done

            _collect(futures, finished, lambda future: future.result(), on_done)
        except BaseException:
            _stop(pool)  # interrupted: queued seeds are dropped, running ones stopped, finished ones kept
            raise
        pool.shutdown()


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued seeds and terminate the workers, so an interrupt returns at once and leaves no
    process writing into the run's folder."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own workers
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()  # the worker unwinds its seed (``_worker_signals``) and exits
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():  # stuck in native code that does not return to Python: stop it hard
            process.kill()
            process.join(timeout=5)


def _worker_signals() -> None:
    """A pool worker leaves Ctrl-C (sent to the whole process group) to the main process, which stops
    it with SIGTERM (``_stop``); SIGTERM then unwinds the seed, so the file being written (the video:
    its temporary, its ffmpeg) is cleaned up rather than left behind, and the worker exits."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_worker)


def _exit_worker(signum, frame) -> None:
    raise SystemExit(128 + signum)  # between seeds, multiprocessing exits on it without a traceback


def _queued_run(data, seed, media, queue, threads):
    try:
        return run_seed(data, seed, media, lambda kind, n: queue.put((kind, n)), threads)
    except SystemExit as stop:
        # the pool would report it as the seed's error and wait for the next seed: exit, unwound
        os._exit(stop.code if isinstance(stop.code, int) else 1)


def _drain(queue, progress: Progress) -> None:
    while True:
        try:
            kind, n = queue.get_nowait()
        except Exception:  # queue.Empty from the manager proxy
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
        refs = [remote.remote(data, seed, plan.media_dir(seed), None, plan.threads) for seed in plan.seeds]

        def finished(pending):
            done, _ = ray.wait(list(pending), num_returns=1)
            progress.update("learn", plan.experiment.budget)
            progress.update("eval", len(plan.experiment.checkpoints))
            return done

        _collect(refs, finished, ray.get, on_done)
    finally:
        if started_here:
            ray.shutdown()


BACKENDS: dict[str, Callable[[Plan, OnDone, Progress], None]] = {"local": _run_local, "ray": _run_ray}
