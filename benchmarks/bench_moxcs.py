"""MOXCS learning on the bi-objective mazes: %OP per weight and THV / THV* against problems.

Each seed runs through the benchmark harness (``mo_lcs_envs.benchmark.runner.run_seed``: the agent is
built from the registry, learns in chunks, and ``mo_lcs_envs.evaluation.evaluate`` scores a snapshot
every ``--eval-every`` problems, gamma 0.9). Prints, per checkpoint, the median over seeds of %OP(0.1, 0.9),
of the mean %OP over the 11 weights and of THV / THV*, the per-weight median %OP, and the targets:

    .venv/bin/python benchmarks/bench_moxcs.py --env MOMaze4-v0 --problems 600 --seeds 10 --workers 2
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

import mo_lcs_envs  # noqa: F401  (registers the ids)
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.runner import run_seed

REPORTING = 1  # index of the thesis' reporting weight (0.1, 0.9) among the 11 evaluation weights
TARGETS = {"MOMaze4-v0": 300, "MOMaze5-v0": 400, "MOMaze6-v0": 400}  # problems for %OP (docs/agents/moxcs.md)
THV_TARGET = ("MOMaze4-v0", 600)  # THV >= 0.99 THV* within 600 problems on Maze4


def experiment(env_id: str, problems: int, seeds: int, config: dict[str, Any] | None = None) -> Experiment:
    return Experiment(
        env_id=env_id, agent="moxcs", agent_config=dict(config or {}), problems=problems, eval_every=50,
        seeds=tuple(range(seeds)), gamma=0.9,
    )  # fmt: skip


def run_seeds(exp: Experiment, workers: int = 2) -> list[dict[str, Any]]:
    """Every seed's harness result (its curve of ``evaluate`` snapshots), in seed order."""
    data = exp.to_dict()
    if workers <= 1:
        return [run_seed(data, s) for s in exp.seeds]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(run_seed, [data] * len(exp.seeds), exp.seeds))


def table(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Medians over seeds at each checkpoint: %OP(0.1, 0.9), mean %OP, THV ratio, %OP per weight."""
    rows = []
    for i, point in enumerate(results[0]["curve"]):
        per_weight = np.array([r["curve"][i]["op_per_weight"] for r in results]) * 100
        rows.append(
            {
                "problem": point["problem"],
                "op_reporting": float(np.median(per_weight[:, REPORTING])),
                "op_mean": float(np.median(per_weight.mean(axis=1))),
                "thv_ratio": float(np.median([r["curve"][i]["thv_ratio"] for r in results])),
                "op_per_weight": np.median(per_weight, axis=0).round(1).tolist(),
                "seeds_reporting_100": int(np.sum(per_weight[:, REPORTING] == 100.0)),
            }
        )
    return {"rows": rows}


def at(summary: dict[str, Any], problem: int) -> dict[str, Any]:
    return next(r for r in summary["rows"] if r["problem"] == problem)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="MOMaze4-v0")
    parser.add_argument("--problems", type=int, default=None)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--config", default="{}", help="MOXCSConfig fields as JSON, or {'preset': ...}")
    args = parser.parse_args()
    problems = args.problems or max(TARGETS.get(args.env, 400), 600 if args.env == THV_TARGET[0] else 0)
    exp = experiment(args.env, problems, args.seeds, json.loads(args.config))
    start = time.perf_counter()
    results = run_seeds(exp, args.workers)
    seconds = time.perf_counter() - start
    summary = table(results)
    print(f"{args.env}: MOXCS {json.loads(args.config)}, {args.seeds} seeds, {seconds:.0f} s wall")
    print(" problem  %OP(0.1,0.9)  mean %OP  THV/THV*  seeds@100  median %OP per weight (0,1)..(1,0)")
    for r in summary["rows"]:
        print(
            f"{r['problem']:8d}  {r['op_reporting']:12.1f}  {r['op_mean']:8.1f}  {r['thv_ratio']:8.4f}"
            f"  {r['seeds_reporting_100']:9d}  {r['op_per_weight']}"
        )
    if args.env in TARGETS and TARGETS[args.env] <= problems:
        r = at(summary, TARGETS[args.env])
        ok = r["op_reporting"] == 100.0 and r["op_mean"] >= 98.0
        print(
            f"target at {TARGETS[args.env]}: median %OP(0.1,0.9) = 100 and mean >= 98: {'met' if ok else 'MISSED'}"
        )
    if args.env == THV_TARGET[0] and THV_TARGET[1] <= problems:
        r = at(summary, THV_TARGET[1])
        print(
            f"target at 600: THV >= 0.99 THV*: {r['thv_ratio']:.4f} {'met' if r['thv_ratio'] >= 0.99 else 'MISSED'}"
        )


if __name__ == "__main__":
    main()
