"""The main job, what ``make demo`` runs: a tour of the suite and a real benchmark.

    python -m mo_lcs_envs.demo [--out DIR] [--agent NAME] [--problems N] [--seeds K]

1. Prints every registered id with its reward space and the summary line of its class docstring.
2. Prints the Pareto front of ``MODeepSeaTreasure-v0`` (gamma 1, from the surface cell) and its
   hypervolume with respect to ``env.unwrapped.hv_reference_point()``.
3. Benchmarks the best available baseline (MOXCS once it has landed, else the random agent) on
   ``MOMaze4-v0`` over a few seeds with the protocol of ``mo_lcs_envs.evaluation``, prints the table
   (THV, THV*, %OP per weight, front recall and precision ...) and writes the learning curves, the front,
   the policy map and a rollout video into ``DIR`` (default ``runs/demo``).
"""

from __future__ import annotations

import os

# Headless: no window opens and no sound device is needed (pygame is imported lazily by the renderers).
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import argparse
import importlib
import inspect
import sys
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np

from mo_lcs_envs.evaluation import hypervolume
from mo_lcs_envs.registration import ENV_TABLE

FRONT_ID = "MODeepSeaTreasure-v0"
FRONT_START = (0, 0)
ROLLOUT_ID = "MOMaze4-v0"
DEFAULT_OUT = "runs/demo"


def summary_line(entry_point: str) -> str:
    """The first line of the docstring of the class an entry point ``"module:Class"`` names."""
    module_name, _, attribute = entry_point.partition(":")
    doc = inspect.getdoc(getattr(importlib.import_module(module_name), attribute)) or ""
    return doc.splitlines()[0] if doc else ""


def number(value: float) -> str:
    value = float(value)
    return str(int(value)) if value.is_integer() else f"{value:.6g}"


def vector(values: Sequence[float] | np.ndarray) -> str:
    """``[a, b]`` for a vector, the number alone for a scalar (a shape-``()`` reward space's bound)."""
    if isinstance(values, np.ndarray) and values.ndim == 0:
        return number(values)
    return "[" + ", ".join(number(v) for v in values) + "]"


def print_table(header: Sequence[str], rows: Sequence[Sequence[str]], right: Sequence[bool] = ()) -> None:
    """Print ``rows`` under ``header`` in aligned columns (columns flagged in ``right`` right-aligned)."""
    widths = [max(len(str(cell)) for cell in column) for column in zip(header, *rows, strict=True)]
    flags = list(right) + [False] * (len(header) - len(right))

    def line(cells: Sequence[str]) -> str:
        parts = [
            str(c).rjust(w) if r else str(c).ljust(w) for c, w, r in zip(cells, widths, flags, strict=True)
        ]
        return "  ".join(parts).rstrip()

    print(line(header))
    print("  ".join("-" * w for w in widths))
    for row in rows:
        print(line(row))


def list_ids() -> None:
    print(f"Registered ids ({len(ENV_TABLE)}):\n")
    rows = []
    for row in ENV_TABLE:
        env = gym.make(row.id)
        try:
            space = env.unwrapped.reward_space  # type: ignore[attr-defined]
            rows.append((row.id, vector(space.low), vector(space.high), summary_line(row.entry_point)))
        finally:
            env.close()
    print_table(("id", "reward low", "reward high", "summary"), rows)


def show_front() -> None:
    env = gym.make(FRONT_ID)
    try:
        unwrapped = env.unwrapped
        front = unwrapped.pareto_front(1.0, start=FRONT_START)  # type: ignore[attr-defined]
        ref = unwrapped.hv_reference_point(1.0)  # type: ignore[attr-defined]
    finally:
        env.close()
    print(f"\nPareto front of {FRONT_ID} (gamma 1, from {FRONT_START}), {len(front)} points:\n")
    print_table(("time", "treasure"), [(number(t), number(v)) for t, v in front], right=(True, True))
    print(f"\nhypervolume {number(hypervolume(front, ref))} (reference point {vector(ref)})")


# The best available baseline first: the demo runs the first one whose agent has landed.
DEMO_AGENTS: tuple[tuple[str, dict, int, int], ...] = (
    # (agent, config, problems, eval_every)
    ("moxcs", {}, 300, 25),  # the defaults, better than the thesis preset: 100 % OP on Maze4 by ~150
    ("pql", {}, 600, 50),
    ("random", {}, 100, 25),
)
DEMO_SEEDS = 3
DEMO_GAMMA = 0.9


def benchmark(
    out_dir: Path, agent: str | None, problems: int | None, seeds: int, eval_every: int | None
) -> int:
    """A real benchmark: the best available baseline on MOMaze4-v0, plots and a rollout video in out_dir."""
    from mo_lcs_envs.benchmark import Experiment, format_table, is_available, run

    if agent is None:
        agent, config, default_problems, default_every = next(a for a in DEMO_AGENTS if is_available(a[0]))
    else:
        config, default_problems, default_every = next(
            ((c, p, e) for a, c, p, e in DEMO_AGENTS if a == agent), ({}, 100, 25)
        )
    experiment = Experiment(
        env_id=ROLLOUT_ID,
        env_kwargs={"final_rewards": (30, 100)},
        agent=agent,
        agent_config=config,
        problems=problems or default_problems,
        eval_every=eval_every or default_every,
        seeds=tuple(range(seeds)),
        gamma=DEMO_GAMMA,
        name=f"demo-{agent}",
        cite="thesis §4.4 set-up (Maze4, final rewards (30, 100), gamma 0.9, 11 weights)",
        # MOXCS on Maze4 with R1 = 30 (thesis Table 4.1), shown beside any agent's numbers
        thesis={"op": "MOXCS: 100 % after 400 problems", "thv_ratio": "MOXCS: optimal after 800 problems"},
    )
    print(
        f"\nBenchmark: {agent} on {ROLLOUT_ID}, {experiment.problems} problems x {seeds} seeds -> {out_dir}\n"
    )
    summary = run(experiment, out_dir, progress=sys.stderr.isatty())
    print()
    print(format_table(summary))
    print(f"\nwrote to {out_dir}:")
    videos = [out_dir / name for name in ("rollout.gif", "rollout.mp4") if (out_dir / name).exists()]
    for path in [*summary.get("plots", []), *map(str, videos), str(out_dir / "summary.json")]:
        print(f"  {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mo_lcs_envs.demo",
        description=(
            "List every registered id, print the Pareto front and hypervolume of Deep Sea Treasure, and "
            f"benchmark the best available baseline on {ROLLOUT_ID} (results, plots and a rollout video)."
        ),
    )
    parser.add_argument(
        "--out", metavar="DIR", default=DEFAULT_OUT, help=f"output folder (default: {DEFAULT_OUT})"
    )
    parser.add_argument("--agent", default=None, help="an agent name (default: the best available baseline)")
    parser.add_argument("--problems", type=int, default=None, help="learning problems per seed")
    parser.add_argument("--eval-every", type=int, default=None, help="problems between evaluations")
    parser.add_argument("--seeds", type=int, default=DEMO_SEEDS, help=f"seeds (default: {DEMO_SEEDS})")
    args = parser.parse_args(argv)
    list_ids()
    show_front()
    try:
        return benchmark(Path(args.out), args.agent, args.problems, args.seeds, args.eval_every)
    except (ImportError, OSError, ValueError) as error:
        print(f"\ndemo: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
