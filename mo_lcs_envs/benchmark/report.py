"""What a run reports: the summary over seeds of every metric at every checkpoint (``summary.json``) and
the final table ``mo-lcs`` prints, with the thesis' figure beside ours where there is one."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mo_lcs_envs.benchmark.experiment import Experiment

# Metrics summarised over seeds (whichever the env reports).
SUMMARY_METRICS = (
    "thv",
    "thv_star",
    "thv_ratio",
    "op",
    "front_recall",
    "front_precision",
    "hv_start",
    "hv_start_star",
    "cardinality",
    "expected_utility",
    "igd",
    "sparsity",
)
# Front recall against the full front and against the convex coverage set, side by side: of the greedy
# returns for the evaluation weights, and of the agent's own set (``predict_front`` / ``track``), over
# every open cell and from the start cell. (row label, full-front key, CCS key)
RECALL_ROWS = (
    ("act(obs, w), every cell", "front_recall", "ccs_recall"),
    ("act(obs, w), start cell", "front_recall_start", "ccs_recall_start"),
    ("agent's set, every cell", "set_recall", "set_ccs_recall"),
    ("agent's set, start cell", "set_recall_start", "set_ccs_recall_start"),
)
RECALL_METRICS = (
    *(key for _, *keys in RECALL_ROWS for key in keys if key != "front_recall"),
    "set_precision",
)
# What ``summarise`` averages from each curve row, and what the plots read: a stored seed must hold
# numbers (or arrays of them) there. ``env_steps`` and ``episodes`` are what the learning env counted,
# so a curve reads against either, whichever the budget was.
SUMMARISED = (*SUMMARY_METRICS, *RECALL_METRICS, "env_steps", "episodes", "op_per_weight", "steps_per_weight")
PLOTTED = ("returns_start", "front_start", "start", "set_start")
# Printed as 0 in the table: the rounding noise of sums and differences (a std of 1.1e-16), not a value.
NOISE = 1e-12


def summarise(experiment: Experiment, seed_results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Mean, standard deviation, min and max over seeds of every metric at every checkpoint."""
    curves = [r["curve"] for r in seed_results]
    checkpoints = []
    for i, point in enumerate(experiment.checkpoints):
        row: dict[str, Any] = {experiment.checkpoint_key: point}
        for metric in SUMMARISED:
            values = [c[i][metric] for c in curves if metric in c[i]]
            if not values:
                continue
            array = np.asarray(values, dtype=np.float64)
            row[metric] = {
                "mean": np.mean(array, axis=0).tolist(),
                "std": np.std(array, axis=0).tolist(),
                "min": np.min(array, axis=0).tolist(),
                "max": np.max(array, axis=0).tolist(),
            }
        checkpoints.append(row)
    learn = sum(r.get("learn_seconds", 0.0) for r in seed_results)
    evaluation = sum(r.get("eval_seconds", 0.0) for r in seed_results)
    return {
        "experiment": experiment.to_dict(),
        "seeds": [r["seed"] for r in seed_results],
        "checkpoints": checkpoints,
        "final": checkpoints[-1],
        "learn_seconds": learn,
        "eval_seconds": evaluation,
        "eval_share": evaluation / (learn + evaluation) if learn + evaluation > 0 else math.nan,
    }


def format_table(summary: Mapping[str, Any], thesis: Mapping[str, str] | None = None) -> str:
    """The final table: each metric's mean ± std over seeds, with the thesis' figure where there is one.
    %OP is printed in percent, as the thesis gives it ("100 %"); ``summary.json`` keeps the fraction."""
    final = summary["final"]
    thesis = dict(thesis or summary["experiment"].get("thesis") or {})
    n = len(summary["seeds"])
    rows = [("metric", "ours", "thesis")]
    for metric in SUMMARY_METRICS:
        if metric not in final:
            continue
        scale, label = (100, "op (%)") if metric == "op" else (1, metric)
        mean, std, low, high = (_fmt(scale * final[metric][k]) for k in ("mean", "std", "min", "max"))
        rows.append((label, f"{mean} ± {std} ({low} .. {high})", thesis.get(metric, "")))
    if "op_per_weight" in final:
        per = final["op_per_weight"]["mean"]
        rows.append(("op per weight (%)", " ".join(_fmt(100 * v) for v in per), ""))
    if "steps_per_weight" in final:  # the greedy episode from the start: CoinRun's decisions to the coin
        per = final["steps_per_weight"]["mean"]
        rows.append(("steps per weight", " ".join(_fmt(v) for v in per), thesis.get("steps", "")))
    width = [max(len(row[i]) for row in rows) for i in range(2)]
    table = [f"{name:<{width[0]}}  {ours:<{width[1]}}  {figure}".rstrip() for name, ours, figure in rows]
    lines = [f"{_when(final)}, {n} seed(s): mean ± std (min .. max)", table[0]]
    lines += ["-" * max(map(len, table)), *table[1:]]
    lines += _recall_table(final)
    lines.append(
        f"time: learning {summary['learn_seconds']:.1f} s, evaluation {summary['eval_seconds']:.1f} s "
        f"({100 * summary['eval_share']:.0f} % evaluation)"
    )
    return "\n".join(lines)


def _when(final: Mapping[str, Any]) -> str:
    """What the agent had learned at the final snapshot: "after 1000 problems", "after 20,000 env steps
    (312 problems)", or "pre-trained" for an agent scored without learning."""
    if "step" in final:
        episodes = final.get("episodes", {}).get("mean")
        problems = "" if episodes is None else f" ({episodes:,.0f} problems on average)"
        return f"after {final['step']:,} env steps{problems}"
    if final["problem"] == 0:
        return "pre-trained (scored without learning)"
    return f"after {final['problem']} problems"


def _recall_table(final: Mapping[str, Any]) -> list[str]:
    """The rows of :data:`RECALL_ROWS` that were measured, full front and CCS side by side."""
    rows = [
        (label, *(_mean_std(final[key]) if key in final else "-" for key in keys))
        for label, *keys in RECALL_ROWS
        if any(key in final for key in keys)
    ]
    if not rows:
        return []
    rows.insert(0, ("front recall", "full front", "convex coverage set"))
    width = [max(len(row[i]) for row in rows) for i in range(2)]
    table = [f"{label:<{width[0]}}  {full:<{width[1]}}  {ccs}".rstrip() for label, full, ccs in rows]
    return ["", table[0], "-" * max(map(len, table)), *table[1:]]


def _mean_std(stats: Mapping[str, Any]) -> str:
    return f"{_fmt(stats['mean'])} ± {_fmt(stats['std'])}"


def _fmt(value: Any) -> str:
    value = float(value)
    if value != value:
        return "nan"
    if abs(value) < NOISE:
        return "0"
    if abs(value) >= 1000:
        return f"{value:,.0f}"
    return f"{value:.3g}" if abs(value) < 10 else f"{value:.1f}"
