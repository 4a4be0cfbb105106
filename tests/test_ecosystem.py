"""Installing the project where MORL researchers work downgrades nothing and adds no second pygame.

Two venvs are built as a user builds them, then a clean clone of this repository is installed into each:
the newest Farama stack (gymnasium 1.4.0, mo-gymnasium 1.3.3), and the same with torch's CPU wheel and
morl-baselines, which asks for `pygame` while mo-gymnasium asks for `pygame-ce` (such a venv already
holds both). The second venv then runs the morl-baselines adapter tests. These tests download packages
and take minutes: they are marked ``ecosystem`` and run by ``make test-ecosystem``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from packaging.version import Version

pytestmark = pytest.mark.ecosystem

ROOT = Path(__file__).resolve().parents[1]
FARAMA = ["gymnasium==1.4.0", "mo-gymnasium==1.3.3"]
TORCH = "torch==2.13.0"  # the CPU wheel; a bare `torch` would pull a multi-GB CUDA build
PYGAMES = {"pygame", "pygame-ce"}


def _run(args: list[str], **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run(args, capture_output=True, text=True, timeout=3600, **kwargs)
    assert result.returncode == 0, f"{' '.join(args)}\n{result.stdout}\n{result.stderr}"
    return result


def _venv(path: Path) -> Path:
    _run([sys.executable, "-m", "venv", str(path)])
    python = path / "bin" / "python"
    _run([str(python), "-m", "pip", "install", "--quiet", "--upgrade", "pip"])
    return python


def _pip(python: Path, *args: str) -> None:
    _run([str(python), "-m", "pip", "install", "--quiet", *args])


def _distributions(python: Path) -> dict[str, Version]:
    listed = _run([str(python), "-m", "pip", "list", "--format", "json"]).stdout
    return {d["name"].lower().replace("_", "-"): Version(d["version"]) for d in json.loads(listed)}


def _assert_nothing_downgraded_or_removed(before: dict[str, Version], after: dict[str, Version]) -> None:
    removed = sorted(set(before) - set(after))
    downgraded = {
        name: (str(v), str(after[name])) for name, v in before.items() if name in after and after[name] < v
    }
    assert not removed, f"installing the project removed {removed}"
    assert not downgraded, f"installing the project downgraded {downgraded}"


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """A clean clone of this repository's committed HEAD: what a user installs."""
    path = tmp_path_factory.mktemp("clone") / "mo-lcs-envs"
    _run(["git", "clone", "--quiet", str(ROOT), str(path)])
    return path


def test_installing_beside_the_newest_farama_stack(tmp_path, clone):
    python = _venv(tmp_path / "farama")
    _pip(python, *FARAMA)
    before = _distributions(python)
    _pip(python, str(clone))
    after = _distributions(python)
    _assert_nothing_downgraded_or_removed(before, after)
    _run([str(python), "-m", "pip", "check"])
    assert PYGAMES & set(after) == {"pygame-ce"}, sorted(PYGAMES & set(after))
    assert {"mo-lcs-envs", "pettingzoo"} <= set(after) - set(before)
    _run([str(python), "-c", "import gymnasium as gym, mo_lcs_envs; gym.make('MOCoinRun-Env1-v0').reset()"])


@pytest.fixture(scope="module")
def morl_venv(tmp_path_factory, clone) -> Path:
    """torch's CPU wheel, the newest Farama stack and morl-baselines, then the clone on top."""
    python = _venv(tmp_path_factory.mktemp("morl") / "venv")
    _pip(python, TORCH)
    _pip(python, *FARAMA, "morl-baselines")
    before = _distributions(python)
    _pip(python, str(clone))
    after = _distributions(python)
    return python, before, after


def test_installing_beside_morl_baselines(morl_venv):
    python, before, after = morl_venv
    _assert_nothing_downgraded_or_removed(before, after)
    _run([str(python), "-m", "pip", "check"])
    assert PYGAMES & set(after) == PYGAMES & set(before), "the pygame distributions changed"
    assert after["torch"].base_version == "2.13.0"  # the CPU build ("2.13.0+cpu"), untouched


def test_morl_baselines_adapters_in_their_venv(morl_venv, clone):
    python, _, _ = morl_venv
    _pip(python, "pytest", "hypothesis")
    env = {**os.environ, "WANDB_MODE": "disabled", "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    # From tests/, so that the installed package is imported, not the clone's source tree.
    result = subprocess.run(
        [
            str(python),
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-c",
            "../pyproject.toml",
            "test_adapters.py",
        ],
        capture_output=True,
        text=True,
        cwd=clone / "tests",
        env=env,
        timeout=3600,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    # every test that needs morl-baselines ran; the one skipped is the check of the error without it
    skips = [line for line in result.stdout.splitlines() if line.startswith("SKIPPED")]
    assert " passed" in result.stdout, result.stdout[-2000:]
    assert len(skips) == 1 and skips[0].endswith(": morl-baselines is installed"), result.stdout[-2000:]
