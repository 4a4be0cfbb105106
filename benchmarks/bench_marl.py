"""Multi-agent speed: PettingZoo's ``performance_benchmark`` on ours and on MOMAland's item gathering.

``pettingzoo.test.performance_benchmark`` steps an AEC env with random actions for 5 seconds and prints
turns (agent steps) per second. It is run here on the AEC forms of ``multi_maze_v0`` and
``deep_sea_treasure_v0`` and, in the same run, on MOMAland's ``moitem_gathering_v0`` (the anchor MOMAland
ships for grid navigation), in interleaved rounds; the best round of each is kept. Target: ours >= MOMAland.

Where MOMAland comes from, in this order:
1. this interpreter, if ``import momaland`` works (e.g. ``pip install --no-deps momaland``: its own
   dependencies pull in ``pygame-ce``, which replaces ``pygame``'s files, and wandb);
2. ``--momaland-python PATH`` or the ``MOMALAND_PYTHON`` environment variable: a Python that has it;
3. otherwise a venv is made once at ``/tmp/momaland-venv`` (``python -m venv`` and
   ``pip install momaland``) and MOMAland is measured in a subprocess of it.

    python benchmarks/bench_marl.py [--rounds 3] [--momaland-python PATH]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import subprocess
import sys
import warnings
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from pettingzoo.test.performance_benchmark import performance_benchmark

from mo_lcs_envs.marl import deep_sea_treasure_v0, multi_maze_v0

MOMALAND_VENV = Path("/tmp/momaland-venv")
ANCHOR = "momaland moitem_gathering_v0"
TURNS = re.compile(r"([0-9.e+]+) turns per second")
# What the subprocess runs when MOMAland lives in another interpreter: the same benchmark, same env.
MOMALAND_SNIPPET = """
import os, warnings
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
warnings.filterwarnings("ignore")
from momaland.envs.item_gathering import moitem_gathering_v0
from pettingzoo.test.performance_benchmark import performance_benchmark
performance_benchmark(moitem_gathering_v0.env())
"""


def turns_per_second(make_env: Callable[[], object]) -> float:
    """Run ``performance_benchmark`` and read back the turns/s it prints."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        performance_benchmark(make_env())
    return float(TURNS.search(out.getvalue()).group(1))  # type: ignore[union-attr]


def momaland_runner(python: str | None) -> tuple[Callable[[], float], str]:
    """A function measuring MOMAland's item gathering, and a note saying where MOMAland came from."""
    if python is None:
        try:
            from momaland.envs.item_gathering import moitem_gathering_v0

            return (lambda: turns_per_second(moitem_gathering_v0.env)), "in this interpreter"
        except ImportError:
            python = str(MOMALAND_VENV / "bin" / "python")
            if not Path(python).exists():
                print(f"MOMAland is not installed here: making {MOMALAND_VENV} (once)", file=sys.stderr)
                subprocess.run([sys.executable, "-m", "venv", str(MOMALAND_VENV)], check=True)
                subprocess.run([python, "-m", "pip", "install", "--quiet", "momaland"], check=True)

    def measure() -> float:
        result = subprocess.run([python, "-c", MOMALAND_SNIPPET], capture_output=True, text=True, check=True)
        return float(TURNS.search(result.stdout).group(1))  # type: ignore[union-attr]

    return measure, f"in a subprocess of {python}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds of 5 s per env")
    parser.add_argument("--momaland-python", default=os.environ.get("MOMALAND_PYTHON"))
    args = parser.parse_args()

    anchor, where = momaland_runner(args.momaland_python)
    runners: dict[str, Callable[[], float]] = {
        "multi_maze_v0 (3 agents)": lambda: turns_per_second(multi_maze_v0.env),
        "deep_sea_treasure_v0 (2 submarines)": lambda: turns_per_second(deep_sea_treasure_v0.env),
        ANCHOR: anchor,
    }
    best = dict.fromkeys(runners, 0.0)
    for round_ in range(args.rounds):
        for name, run in runners.items():
            figure = run()
            best[name] = max(best[name], figure)
            print(f"round {round_ + 1}: {name:38s} {figure:10.0f} turns/s", file=sys.stderr)
    print(f"PettingZoo performance_benchmark, best of {args.rounds} rounds (MOMAland {where})")
    print(f"{'env':38s} {'turns/s':>10s} {'/ MOMAland':>11s}")
    for name, figure in best.items():
        print(f"{name:38s} {figure:10.0f} {figure / best[ANCHOR]:10.2f}x")
    ours = min(best[name] for name in runners if name != ANCHOR)
    verdict = "met" if ours >= best[ANCHOR] else "NOT met"
    print(f"target ours >= MOMAland: {verdict}")


if __name__ == "__main__":
    main()
