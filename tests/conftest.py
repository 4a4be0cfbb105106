"""Shared fixtures: headless rendering and the ids of the package."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym
import pytest

import mo_lcs_envs
from mo_lcs_envs.envs.coinrun import clear_front_cache


@pytest.fixture(autouse=True)
def _fresh_coinrun_fronts():
    """Every test starts without the process's memoised CoinRun fronts: a test that counts searches, or
    stubs one out, must not see or leave another test's answers."""
    clear_front_cache()
    yield
    clear_front_cache()


def package_ids() -> list[str]:
    """Every id registered by this package (read from Gymnasium's registry, so new envs join the suite)."""
    return sorted(
        env_id
        for env_id, spec in gym.registry.items()
        if isinstance(spec.entry_point, str) and spec.entry_point.startswith("mo_lcs_envs.")
    )


PACKAGE_IDS = package_ids()
assert set(PACKAGE_IDS) == set(mo_lcs_envs.ENV_IDS), "the registry and ENV_TABLE disagree"
