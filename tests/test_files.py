"""Atomic writes (``mo_lcs_envs._files``, ``agents._persistence``): whole files with the user's usual
permissions, never a half-written one or a leftover temporary."""

from __future__ import annotations

import os
import stat

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import XCS, XCSConfig
from mo_lcs_envs._files import atomic_path, write_atomically
from mo_lcs_envs.benchmark.store import write_json_atomic


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    try:
        yield 0o644
    finally:
        os.umask(old)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_files_get_the_usual_permissions(tmp_path, umask_022):
    write_json_atomic(tmp_path / "r.json", {"a": 1})
    write_atomically(tmp_path / "b.bin", lambda fh: fh.write(b"xy"))
    scalar = LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
    XCS(scalar.observation_space, scalar.action_space, XCSConfig(n=50), seed=0).save(tmp_path / "a.npz")
    for name in ("r.json", "b.bin", "a.npz"):
        assert _mode(tmp_path / name) == umask_022, name


def test_an_error_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.json"
    write_json_atomic(target, {"old": True})
    with pytest.raises(TypeError):
        write_json_atomic(target, {"bad": object()})
    assert target.read_text().replace(" ", "").replace("\n", "") == '{"old":true}'
    with pytest.raises(RuntimeError), atomic_path(target, suffix=".png") as temporary:
        temporary.write_bytes(b"half")
        raise RuntimeError("killed mid-write")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
