"""`pip install .` gives a working package: the wheel holds both packages and imports on its own."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    (path,) = out.glob("mo_lcs_envs-*.whl")
    return path


def test_wheel_contents(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert "mo_lcs_envs/__init__.py" in names and "agents/__init__.py" in names
    assert not any(n.startswith(("tests/", "docs/", "benchmarks/")) for n in names)
    metadata = next(n for n in names if n.endswith("METADATA"))
    text = zipfile.ZipFile(wheel).read(metadata).decode()
    for dependency in ("gymnasium", "mo-gymnasium", "pettingzoo", "numpy", "pygame-ce"):
        assert f"Requires-Dist: {dependency}" in text
    requires = [line for line in text.splitlines() if line.startswith("Requires-Dist:")]
    # The `pygame` module comes from pygame-ce only; the other distribution writes the same folder.
    assert not [line for line in requires if line.split()[1].startswith("pygame") and "pygame-ce" not in line]
    # No core dependency is capped: the newest Farama releases must install beside us.
    core = [line for line in requires if "extra ==" not in line]
    assert core and not [line for line in core if "<" in line], core


def test_installed_wheel_imports_and_makes_an_env(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--quiet", "--target", str(target), str(wheel)],
        check=True,
        timeout=300,
    )
    code = (
        "import gymnasium as gym, mo_lcs_envs, agents\n"
        f"assert mo_lcs_envs.__file__.startswith({str(target)!r}), mo_lcs_envs.__file__\n"
        "env = gym.make('MOMaze4-v0'); env.reset(seed=0); print(env.step(0)[1])\n"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[-1.  0.]"


def test_the_installed_environment_has_one_pygame():
    """pygame and pygame-ce both write `pygame/`; with the two installed its files come from two builds.
    The project's own environment holds pygame-ce only, as the current Farama packages ship it."""
    from importlib import metadata

    metadata.distribution("pygame-ce")
    with pytest.raises(metadata.PackageNotFoundError):
        metadata.distribution("pygame")
