"""The generated docs are up to date, and the demo runs end to end (what ``make demo`` shows)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

import mo_lcs_envs

ROOT = Path(__file__).resolve().parents[1]
HEADLESS = {"SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "PYGAME_HIDE_SUPPORT_PROMPT": "1"}
TIMEOUT_S = 300


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *args],
        cwd=ROOT,
        env={**os.environ, **HEADLESS},
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )


def test_generated_docs_are_up_to_date():
    result = run("docs/generate.py", "--check")
    assert result.returncode == 0, (
        "docs/envs or docs/img are stale; run `make docs` and commit the result\n"
        f"{result.stdout}\n{result.stderr}"
    )


def test_demo_prints_every_id_the_dst_front_and_a_benchmark_with_plots_and_video(tmp_path):
    # the random agent and a short run keep this fast; `make demo` runs the best baseline for longer
    args = (
        "--out",
        str(tmp_path),
        "--agent",
        "random",
        "--problems",
        "20",
        "--eval-every",
        "10",
        "--seeds",
        "2",
    )
    result = run("-m", "mo_lcs_envs.demo", *args)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Traceback" not in result.stderr

    for env_id in mo_lcs_envs.ENV_IDS:
        assert env_id in result.stdout
    assert "Pareto front of MODeepSeaTreasure-v0" in result.stdout
    # The thesis treasures from (0, 0): every one is on the front at its Manhattan depth.
    lines = result.stdout.splitlines()
    for time, treasure in [(-1, 20), (-3, 100), (-8, 320), (-19, 3000)]:
        assert any(line.split() == [str(time), str(treasure)] for line in lines), (time, treasure)
    assert "hypervolume" in result.stdout

    assert "after 20 problems, 2 seed(s)" in result.stdout and "thv_star" in result.stdout
    gif = tmp_path / "rollout.gif"
    with Image.open(gif) as image:
        assert image.n_frames > 1
    for name in ("learning_curves.png", "front.png", "policy_map.png", "summary.json"):
        assert (tmp_path / name).is_file(), name
        assert str(tmp_path / name) in result.stdout


def test_benchmark_your_agent_example_runs(tmp_path):
    """docs/examples/my_agent.py, the example of docs/benchmark.md, runs and learns something."""
    import importlib.util
    import sys

    from mo_lcs_envs.benchmark import Experiment, run

    path = ROOT / "docs" / "examples" / "my_agent.py"
    sys.path.insert(0, str(path.parent))
    try:
        spec = importlib.util.spec_from_file_location("my_agent", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules["my_agent"] = module
        experiment = Experiment(
            env_id="MOMaze4-v0",
            agent="my_agent:GreedyQ",
            problems=200,
            eval_every=100,
            seeds=(0,),
            gamma=0.9,
            agent_config={"w": (0.5, 0.5)},
        )
        summary = run(experiment, tmp_path, progress=False, plots=False)
    finally:
        sys.path.remove(str(path.parent))
        sys.modules.pop("my_agent", None)
    op = [row["op"]["mean"] for row in summary["checkpoints"]]
    assert op[-1] > op[0]  # it learns


@pytest.mark.slow
def test_stored_coinrun_fronts_match_a_fresh_search():
    """docs/envs/coinrun_fronts.json keeps the CoinRun fronts (minutes of search) so that the docs check
    stays fast; its fingerprints cannot see a change to the engine's code, so this searches them again."""
    result = subprocess.run(
        [sys.executable, "docs/generate.py", "--check", "--recompute-fronts"],
        cwd=ROOT,
        env={**os.environ, **HEADLESS},
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert result.returncode == 0, result.stdout + result.stderr
