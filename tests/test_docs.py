"""The generated docs are up to date, and the demo runs end to end (what ``make demo`` shows)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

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


def test_demo_writes_a_gif_and_prints_every_id_and_the_dst_front(tmp_path):
    result = run("-m", "mo_lcs_envs.demo", "--out", str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Traceback" not in result.stderr

    gif = tmp_path / "maze4_rollout.gif"
    assert gif.is_file()
    with Image.open(gif) as image:
        assert image.n_frames > 1
    assert str(gif) in result.stdout

    for env_id in mo_lcs_envs.ENV_IDS:
        assert env_id in result.stdout
    assert "Pareto front of MODeepSeaTreasure-v0" in result.stdout
    # The thesis treasures from (0, 0): every one is on the front at its Manhattan depth.
    lines = result.stdout.splitlines()
    for time, treasure in [(-1, 20), (-3, 100), (-8, 320), (-19, 3000)]:
        assert any(line.split() == [str(time), str(treasure)] for line in lines), (time, treasure)
    assert "hypervolume" in result.stdout
