"""The registration table: every id importable, its row honoured, no clash with MO-Gymnasium."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import mo_gymnasium
import pytest

import mo_lcs_envs
from mo_lcs_envs.registration import ENV_TABLE, register_envs

REGISTERED_IDS = {
    "MOMaze4-v0",
    "MOMaze5-v0",
    "MOMaze6-v0",
    "MOMazeExample-v0",
    "MOCorridor-v0",
    "MOTriFinalMaze-v0",
    "MODeepSeaTreasure-v0",
    "MODeepSeaTreasureCorridor-v0",
    "MOMultiMaze-v0",
    "MOMultiMaze-Single-v0",
    "MOMultiMazeConnection-v0",
    "MOMountainCarZeroThrottle-v0",
    "CoinRun-Env1-v0",
    "CoinRun-Env5-v0",
    "MOCoinRun-Env1-v0",
    "MOCoinRun-Env5-v0",
    "MOCoinRunStepVsReward-Env1-v0",
    "MOCoinRunStepVsReward-Env5-v0",
    "MOCoinRunJumpBlock-Block4-v0",
    "MOCoinRunJumpBlock-Block7-v0",
    "MOCoinRunJumpLeft-Env1-v0",
    "MOCoinRunJumpLeft-Env5-v0",
    "MOCoinRunMultiCoin-Env1-v0",
    "MOCoinRunMultiCoin-Env5-v0",
}
# These return a Python float reward (docs/envs/coinrun.md).
SCALAR_REWARD_IDS = {"CoinRun-Env1-v0", "CoinRun-Env5-v0"}


def test_table_has_every_registered_id_once():
    ids = [row.id for row in ENV_TABLE]
    assert len(ids) == len(set(ids))
    assert set(ids) >= REGISTERED_IDS
    assert tuple(ids) == mo_lcs_envs.ENV_IDS


@pytest.mark.parametrize("row", ENV_TABLE, ids=lambda row: row.id)
def test_row_is_what_gym_make_builds(row):
    spec = gym.spec(row.id)
    assert spec.entry_point == row.entry_point
    assert spec.max_episode_steps == row.max_episode_steps
    assert spec.kwargs == row.kwargs
    env = gym.make(row.id)
    assert env.spec.max_episode_steps == row.max_episode_steps
    # the env's own default limit agrees with the table, so helpers work on envs built without make
    unwrapped = env.unwrapped
    if hasattr(unwrapped, "default_max_episode_steps"):
        assert type(unwrapped).default_max_episode_steps == row.max_episode_steps
    assert row.id.split("-v")[-1].isdigit()


def test_register_is_idempotent():
    register_envs()
    register_envs()
    assert {i for i in gym.registry if i in REGISTERED_IDS} == REGISTERED_IDS


def test_no_id_collides_with_mo_gymnasium():
    ours = {i.lower() for i in mo_lcs_envs.ENV_IDS}
    code = "import gymnasium as gym, mo_gymnasium; print('\\n'.join(gym.registry))"
    theirs = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    theirs = {line.strip().lower() for line in theirs.splitlines() if line.strip()}
    assert len(theirs) > 20
    assert not ours & theirs


@pytest.mark.parametrize(("env_id", "cls"), [("MOMaze4-v0", "MOMaze"), ("MOCoinRun-Env1-v0", "MOCoinRun")])
def test_make_with_module_prefix_needs_no_import(env_id, cls):
    code = (
        "import sys, gymnasium as gym\n"
        "assert 'mo_lcs_envs' not in sys.modules\n"
        f"env = gym.make('mo_lcs_envs:{env_id}'); env.reset(seed=0)\n"
        "print(type(env.unwrapped).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == cls


@pytest.mark.parametrize("env_id", sorted(REGISTERED_IDS))
def test_mo_gymnasium_make(env_id):
    env = mo_gymnasium.make(env_id)
    env.reset(seed=0)
    _, reward, *_ = env.step(0)
    if env_id in SCALAR_REWARD_IDS:
        assert type(reward) is float
    else:
        assert reward.shape == (env.unwrapped.reward_dim,)


def test_importing_the_envs_does_not_import_pygame_or_agents():
    code = "import sys, mo_lcs_envs; print('pygame' in sys.modules, 'agents' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
