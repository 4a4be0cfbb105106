"""The runner: learn each seed, evaluate every ``eval_every`` problems, keep every finished seed.

A run checks everything it can before any seed learns (the env, its kwargs and wrappers, the weights,
the agent and its config, the output folder), then runs the seeds that have no result yet
(:mod:`mo_lcs_envs.benchmark.backends`, each seed by :mod:`mo_lcs_envs.benchmark.learning`), keeping
each one's result as it finishes (:mod:`mo_lcs_envs.benchmark.store`, which describes the folder), and
last summarises them and draws the plots (:mod:`mo_lcs_envs.benchmark.report`,
:mod:`mo_lcs_envs.benchmark.plots`).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mo_lcs_envs.benchmark.backends import BACKENDS, Plan, Progress
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.learning import StepCounter, check_experiment, make_learning_env, run_seed
from mo_lcs_envs.benchmark.media import video_missing
from mo_lcs_envs.benchmark.report import format_table, summarise
from mo_lcs_envs.benchmark.store import (
    MEDIA_FIELDS,
    ExperimentMismatch,
    finished_seed,
    prepare_out_dir,
    seed_path,
    write_json_atomic,
)
from mo_lcs_envs.benchmark.threads import DEFAULT_THREADS, check_threads

__all__ = [
    "ExperimentMismatch", "StepCounter", "format_table", "make_learning_env", "run", "run_seed", "summarise",
    "write_json_atomic",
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
    out_dir = prepare_out_dir(experiment, out)
    results = _finished_results(experiment, out_dir, log)
    new = [s for s in experiment.seeds if s not in results]
    pending = list(new)
    media_seed = experiment.seeds[0] if experiment.seeds[0] in new or video_missing(out_dir) else None
    if media_seed is not None and media_seed not in new:
        pending.insert(0, media_seed)  # the video needs the learned agent: relearn that seed once
    workers = workers or min(len(pending), os.cpu_count() or 1) or 1
    if new:
        log(
            f"running seed(s) {', '.join(map(str, new))} of {experiment.name or experiment.env_id} "
            f"({experiment.agent}, {experiment.budget} {experiment.budget_unit}, backend {backend}, "
            f"{workers} worker(s))"
        )
    if media_seed is not None and media_seed not in new:
        log(f"relearning seed {media_seed} for the rollout video (its stored result is kept)")
    if pending:
        plan = Plan(experiment, tuple(pending), out_dir, media_seed, workers, threads)
        bars = Progress(
            len(pending) * experiment.budget,
            len(pending) * len(experiment.checkpoints),
            progress,
            experiment.budget_unit,
        )
        try:
            BACKENDS[backend](plan, lambda result: _keep(out_dir, results, result), bars)
        finally:
            bars.close()
    seed_results = [results[s] for s in experiment.seeds]
    summary = summarise(experiment, seed_results)
    write_json_atomic(out_dir / "summary.json", summary)
    if plots:
        from mo_lcs_envs.benchmark import plots as plotting

        summary["plots"] = plotting.write_all(experiment, summary, seed_results, out_dir)
        write_json_atomic(out_dir / "summary.json", summary)
    return summary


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


def _keep(out: Path, results: dict[int, dict[str, Any]], result: dict[str, Any]) -> None:
    """Store a seed's ``result`` in ``out`` and in ``results``, as it finishes."""
    stored = results.get(result["seed"])
    if stored is not None:
        # relearned only to draw the video: the stored numbers are what the summary was made of (an
        # agent that is not deterministic would give others), so they stay; only the media fields,
        # which describe the files just drawn, are taken from the new run
        media = {key: result[key] for key in MEDIA_FIELDS if key in result}
        if any(stored.get(key) != value for key, value in media.items()):
            stored.update(media)
            write_json_atomic(seed_path(out, result["seed"]), stored)
        return
    write_json_atomic(seed_path(out, result["seed"]), result)
    results[result["seed"]] = result
