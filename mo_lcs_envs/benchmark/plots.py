"""Plots of a run (matplotlib, the ``bench`` extra): learning curves, the front from the start, the
policy map. Each is written atomically next to ``summary.json``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mo_lcs_envs._files import atomic_path
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.evaluation.protocol import sync_time_limit

ARROWS = {"north": (0, -1), "east": (1, 0), "south": (0, 1), "west": (-1, 0)}
SPREAD_ALPHA = 0.25


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        return None
    matplotlib.use("Agg")  # files only, never a window
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> str:
    with atomic_path(path, suffix=".png") as temporary:  # savefig picks the format from the suffix
        fig.savefig(temporary, dpi=110, bbox_inches="tight")
    return str(path)


def write_all(
    experiment: Experiment, summary: Mapping[str, Any], seed_results: Sequence[Mapping[str, Any]], out: Path
) -> list[str]:
    """Every plot that applies to the run; an empty list when matplotlib is not installed."""
    plt = _pyplot()
    if plt is None:
        return []
    written = [learning_curves(plt, experiment, summary, out / "learning_curves.png")]
    front = front_plot(plt, experiment, seed_results[0], out / "front.png")
    if front:
        written.append(front)
    policy = policy_map_plot(plt, experiment, seed_results[0], out / "policy_map.png")
    if policy:
        written.append(policy)
    plt.close("all")
    return written


def _band(ax, x, stats, label, color):
    mean, low, high = (np.asarray(stats[k], dtype=float) for k in ("mean", "min", "max"))
    std = np.asarray(stats["std"], dtype=float)
    ax.plot(x, mean, color=color, label=f"{label} (mean)")
    ax.fill_between(
        x, np.maximum(low, mean - std), np.minimum(high, mean + std), color=color, alpha=SPREAD_ALPHA
    )


def _axes_of(experiment: Experiment, rows: Sequence[Mapping[str, Any]]) -> list[tuple[str, list[float]]]:
    """The x values the curves are drawn against: the learning problems and the env steps (the budget's
    own checkpoints, and the other as the mean the learning env counted, when the seeds recorded it)."""
    key = experiment.checkpoint_key
    budget = [float(r[key]) for r in rows]
    other = "env_steps" if key == "problem" else "episodes"
    counted = [float(r[other]["mean"]) for r in rows] if all(other in r for r in rows) else None
    problems, steps = (budget, counted) if key == "problem" else (counted, budget)
    return [(label, x) for label, x in (("learning problems", problems), ("environment steps", steps)) if x]


def learning_curves(plt, experiment: Experiment, summary: Mapping[str, Any], path: Path) -> str:
    """THV against THV* and %OP against 100 % (the start-state hypervolume and the env steps for envs
    without per-cell fronts), against the learning problems and, below, against the env steps."""
    rows = summary["checkpoints"]
    has_thv = "thv" in rows[0]
    x_axes = _axes_of(experiment, rows)
    fig, grid = plt.subplots(len(x_axes), 2, figsize=(11, 4 * len(x_axes)), squeeze=False)
    title = (
        f"{experiment.agent} on {experiment.env_id}"
        + (f", scored on {experiment.eval_env_id}" if experiment.eval_env_id else "")
        + f" ({len(summary['seeds'])} seeds, gamma {experiment.gamma})"
    )
    fig.suptitle(title)
    for axes, (x_label, x) in zip(grid, x_axes, strict=True):
        if has_thv:
            thv = {k: [r["thv"][k] for r in rows] for k in ("mean", "std", "min", "max")}
            _band(axes[0], x, thv, "THV", "C0")
            axes[0].axhline(rows[0]["thv_star"]["mean"], color="k", linestyle="--", label="THV*")
            axes[0].set_ylabel("THV (sum over open cells)")
            op = {k: [100 * np.asarray(r["op"][k]) for r in rows] for k in ("mean", "std", "min", "max")}
            _band(axes[1], x, op, "%OP", "C1")
            axes[1].axhline(100, color="k", linestyle="--", label="100 %")
            axes[1].set_ylabel("%OP (mean over weights)")
        else:
            key = "hv_start" if "hv_start" in rows[0] else "expected_utility"
            _band(
                axes[0], x, {k: [r[key][k] for r in rows] for k in ("mean", "std", "min", "max")}, key, "C0"
            )
            axes[0].set_ylabel(key)
            steps = {k: [np.asarray(r["env_steps"][k]) for r in rows] for k in ("mean", "std", "min", "max")}
            _band(axes[1], x, steps, "env steps", "C1")
            axes[1].set_ylabel("environment steps so far")
        for ax in axes:
            ax.set_xlabel(x_label)
            ax.legend(loc="lower right")
            ax.grid(alpha=0.3)
    return _save(fig, path)


def front_plot(plt, experiment: Experiment, result: Mapping[str, Any], path: Path) -> str | None:

    last = result["curve"][-1]
    if "returns_start" not in last:
        return None
    env = sync_time_limit(experiment.make_env(evaluation=True))
    base = env.unwrapped
    learned = np.asarray(last["returns_start"], dtype=float)
    if learned.ndim != 2 or learned.shape[1] != 2:
        return None
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    if "front_start" in last:  # searched by the evaluation (CoinRun): not again here
        true = np.asarray(last["front_start"], dtype=float)
    elif "front_unavailable" in last or not hasattr(base, "pareto_front"):
        true = None
    else:
        start = tuple(last["start"]) if "start" in last else None
        true = base.pareto_front(experiment.gamma, start) if start else base.pareto_front(experiment.gamma)
    if true is not None and len(true):
        ax.plot(true[:, 0], true[:, 1], "o--", color="k", label="true front", markersize=8, fillstyle="none")
    ax.scatter(learned[:, 0], learned[:, 1], color="C3", label="learned (one per weight)", zorder=3)
    own = np.asarray(last.get("set_start", []), dtype=float)
    if own.ndim == 2 and own.shape[0] and own.shape[1] == 2:  # predict_front / track: the agent's own set
        ax.scatter(own[:, 0], own[:, 1], marker="x", color="C2", label="agent's set", zorder=4)
    where = f" from {tuple(last['start'])}" if "start" in last else " from the start"
    ax.set_title(f"{experiment.eval_env_id or experiment.env_id}: learned vs true front{where}")
    # every grid world's reward is [time, treasure] (docs/conventions.md); the other families order theirs otherwise
    grid = hasattr(base, "open_cells")
    ax.set_xlabel("objective 0 (time)" if grid else "objective 0")
    ax.set_ylabel("objective 1 (treasure)" if grid else "objective 1")
    ax.legend()
    ax.grid(alpha=0.3)
    env.close()
    return _save(fig, path)


def policy_map_plot(plt, experiment: Experiment, result: Mapping[str, Any], path: Path) -> str | None:
    """Arrows of the greedy action per open cell over the map, for the weight nearest (0.1, 0.9)."""

    data = result.get("policy_map")
    if not data:
        return None
    weights = np.asarray(data["weights"])
    index = int(np.argmin(np.abs(weights - np.array([0.1, 0.9])).sum(axis=1))) if weights.shape[1] == 2 else 0
    env = experiment.make_env(evaluation=True, render_mode="rgb_array")
    env.reset(seed=0)
    base = env.unwrapped
    frame = base.draw()  # the map without the agent
    cell = frame.shape[0] / base.n_rows
    fig, ax = plt.subplots(figsize=(frame.shape[1] / 80, frame.shape[0] / 80))
    ax.imshow(frame)
    for (r, c), action in zip(data["cells"], data["actions"][index], strict=True):
        name = data["action_names"][action] if data["action_names"] else str(action)
        dx, dy = ARROWS.get(name, (0, 0))
        x, y = (c + 0.5) * cell, (r + 0.5) * cell
        ax.arrow(
            x - dx * cell * 0.25,
            y - dy * cell * 0.25,
            dx * cell * 0.4,
            dy * cell * 0.4,
            width=cell * 0.04,
            head_width=cell * 0.18,
            length_includes_head=True,
            color="C3",
        )
    ax.set_axis_off()
    label = ", ".join(f"{w:g}" for w in np.round(weights[index], 2))
    ax.set_title(f"{experiment.agent}: greedy action per cell, weight ({label})")
    env.close()
    return _save(fig, path)
