"""The runner: learn each seed, evaluate every ``eval_every`` problems, keep every finished seed.

A run checks everything it can before any seed learns (the env, its kwargs and wrappers, the weights,
the agent and its config), locks the output folder and checks it, then runs the seeds that have no
result yet (:mod:`mo_lcs_envs.benchmark.backends`, each seed by :mod:`mo_lcs_envs.benchmark.learning`),
keeping each one's result as it finishes (:mod:`mo_lcs_envs.benchmark.store`, which describes the
folder), and last summarises them and draws the plots (:mod:`mo_lcs_envs.benchmark.report`,
:mod:`mo_lcs_envs.benchmark.plots`). A write that fails (a full disk) stops the run with a
``StorageError``; the seeds written are kept and a rerun continues from them.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mo_lcs_envs._files import remove_leftovers
from mo_lcs_envs.benchmark.backends import BACKENDS, Plan, Progress
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.learning import StepCounter, check_experiment, make_learning_env, run_seed
from mo_lcs_envs.benchmark.media import video_to_draw
from mo_lcs_envs.benchmark.report import format_table, summarise
from mo_lcs_envs.benchmark.store import (
    MEDIA_FIELDS,
    UNSTORED,
    ExperimentMismatch,
    StorageError,
    finished_seed,
    prepare_out_dir,
    run_lock,
    write_json_atomic,
    write_result,
)
from mo_lcs_envs.benchmark.threads import DEFAULT_THREADS, check_threads
from mo_lcs_envs.evaluation.protocol import raised_in_agent

__all__ = [
    "ExperimentMismatch", "StepCounter", "StorageError", "format_table", "make_learning_env", "run",
    "run_seed", "summarise", "write_json_atomic",
]  # fmt: skip


def run(
    experiment: Experiment,
    out: str | Path,
    *,
    backend: str = "local",
    workers: int | None = None,
    progress: bool = True,
    log: Callable[[str], None] = print,
    plots: bool = True,
    threads: int | None = DEFAULT_THREADS,
) -> dict[str, Any]:
    """Run every seed of ``experiment`` into ``out`` (reusing finished seeds) and summarise it.

    Each worker runs torch, OpenMP and BLAS with ``threads`` threads (one by default; ``None``: the
    libraries' own defaults, usually one per core); a thread-count variable the user has set wins
    (:mod:`mo_lcs_envs.benchmark.threads`)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
    check_threads(threads)
    check_experiment(experiment)
    with run_lock(out) as out_dir:
        prepare_out_dir(experiment, out_dir)
        results = _finished_results(experiment, out_dir, log)
        try:
            plan = _plan(experiment, out_dir, results, workers, threads)
            if plan.seeds:
                _log_plan(plan, results, backend, log)
                _run_plan(plan, backend, progress, results)
            return _summarise(experiment, out_dir, [results[s] for s in experiment.seeds], plots)
        except OSError as error:
            if raised_in_agent(error) is not None:
                raise
            raise _storage_error(error, experiment, out_dir) from error


def _finished_results(experiment: Experiment, out: Path, log: Callable[[str], None]) -> dict[int, dict]:
    """The stored results of the seeds of ``experiment`` that finished in an earlier run."""
    results = {}
    for seed in experiment.seeds:
        data = finished_seed(out, experiment, seed, log)
        if data is not None:
            results[seed] = data
    if results:
        log(f"reusing the finished results of seed(s) {', '.join(map(str, sorted(results)))} in {out}")
    return results


def _plan(
    experiment: Experiment, out: Path, results: dict[int, dict], workers: int | None, threads: int | None
) -> Plan:
    """The seeds without a result, and seed 0 again, if only its video is to be drawn (once)."""
    pending = [s for s in experiment.seeds if s not in results]
    first = experiment.seeds[0]
    media_seed = first if first in pending or video_to_draw(out) else None
    relearned = media_seed if media_seed is not None and media_seed not in pending else None
    if relearned is not None:
        pending.insert(0, relearned)  # the video needs the learned agent: relearn that seed once
    workers = workers or min(len(pending), os.cpu_count() or 1) or 1
    return Plan(experiment, tuple(pending), out, media_seed, relearned, workers, threads)


def _log_plan(plan: Plan, results: dict[int, dict], backend: str, log: Callable[[str], None]) -> None:
    experiment = plan.experiment
    new = [s for s in plan.seeds if s not in results]
    if new:
        log(
            f"running seed(s) {', '.join(map(str, new))} of {experiment.name or experiment.env_id} "
            f"({experiment.agent}, {experiment.budget} {experiment.budget_unit}, backend {backend}, "
            f"{plan.workers} worker(s))"
        )
    if plan.relearned is not None:
        log(f"relearning seed {plan.relearned} for the rollout video (its stored result is kept)")


def _run_plan(plan: Plan, backend: str, progress: bool, results: dict[int, dict[str, Any]]) -> None:
    """Run the plan's seeds, taking each result in as it finishes. A result the run could not write (the
    disk filled while a video was being drawn) is written again once the seeds have stopped, when the
    room a failed video took is back; if it still does not fit, its ``OSError`` is raised."""
    experiment, n = plan.experiment, len(plan.seeds)
    bars = Progress(n * experiment.budget, n * len(experiment.checkpoints), progress, experiment.budget_unit)
    unwritten: dict[int, OSError] = {}
    try:
        BACKENDS[backend](plan, lambda result: _record(plan.out, results, result, unwritten), bars)
    finally:
        bars.close()
        for seed in list(unwritten):
            with contextlib.suppress(OSError):
                write_result(plan.out, results[seed])
                del unwritten[seed]
    if unwritten:
        raise next(iter(unwritten.values()))


def _record(
    out: Path, results: dict[int, dict[str, Any]], result: dict[str, Any], unwritten: dict[int, OSError]
) -> None:
    """Take a finished seed's ``result`` into ``results``. Its file was written when its numbers were
    complete (``keep``), so it is written again only with the media fields of the video just drawn, or
    when the seed could not write it; a write that fails is left in ``unwritten``, to be tried again."""
    unstored = result.pop(UNSTORED, None)
    media = {key: result[key] for key in MEDIA_FIELDS if key in result}
    stored = results.get(result["seed"])
    if stored is None:
        results[result["seed"]] = stored = result
        if not (media or unstored):
            return
    elif all(stored.get(key) == value for key, value in media.items()):
        return
    # relearned only to draw the video: the stored numbers are what the summary was made of (an agent
    # that is not deterministic would give others), so they stay; only the media fields, which describe
    # the files just drawn, are taken from the new run
    stored.update(media)
    try:
        write_result(out, stored)
    except OSError as error:
        unwritten[result["seed"]] = error


def _summarise(experiment: Experiment, out: Path, seed_results: list[dict], plots: bool) -> dict[str, Any]:
    summary = summarise(experiment, seed_results)
    write_json_atomic(out / "summary.json", summary)
    if plots:
        from mo_lcs_envs.benchmark import plots as plotting

        summary["plots"] = plotting.write_all(experiment, summary, seed_results, out)
        write_json_atomic(out / "summary.json", summary)
    return summary


def _storage_error(error: OSError, experiment: Experiment, out: Path) -> StorageError:
    """The one-line error of a run stopped by a write that failed; the temporaries its stopped workers
    left are removed (they are stopped by now)."""
    for folder in (out, out / "seeds"):
        remove_leftovers(folder)
    kept = [s for s in experiment.seeds if finished_seed(out, experiment, s, lambda _: None) is not None]
    said = f"{', '.join(map(str, kept))} are kept in {out}" if kept else f"none is finished in {out}"
    return StorageError(
        f"{error.strerror or error}; the run stopped: of its seeds {said}, and a rerun continues from them"
    )
