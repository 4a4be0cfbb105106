"""ONE table of every id this package registers; ``tests/test_registration.py`` checks it.

Variants are rows with ``kwargs``. Any change to dynamics, rewards, observations, maps or limits bumps
the ``-vN`` suffix. Like MO-Gymnasium, the ids are registered with Gymnasium's passive env checker
disabled: it warns on every vector reward, and ``gymnasium.utils.env_checker.check_env`` is run over
every id by the test suite instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Any

import gymnasium as gym


@dataclass(frozen=True)
class EnvRow:
    """One registered id: where it comes from, its kwargs, its time limit and the family doc page."""

    id: str
    entry_point: str
    max_episode_steps: int
    family: str
    kwargs: dict[str, Any] = field(default_factory=dict)


_MAZE = "mo_lcs_envs.envs.mazes:MOMaze"
_DST = "mo_lcs_envs.envs.deep_sea_treasure:MODeepSeaTreasure"
_DSTC = "mo_lcs_envs.envs.deep_sea_treasure:MODeepSeaTreasureCorridor"
_MULTI = "mo_lcs_envs.envs.multi_maze:MOMultiMaze"
_CAR = "mo_lcs_envs.envs.mountain_car:MOMountainCarZeroThrottle"
_COINRUN = "mo_lcs_envs.envs.coinrun.env:CoinRun"
_MOCOINRUN = "mo_lcs_envs.envs.coinrun.env:MOCoinRun"
# CoinRun limits: 100 decisions (thesis §5.4.2); the env itself also truncates at 1000 engine steps.
_SVR = "step_vs_reward"
_SWAPPED = {"1": 30.0, "2": 60.0}  # Jump Left: the far coin 2 is worth 60 (thesis §5.8.3)

ENV_TABLE: tuple[EnvRow, ...] = (
    EnvRow("MOMaze4-v0", _MAZE, 50, "mazes", {"maze": "maze4"}),
    EnvRow("MOMaze5-v0", _MAZE, 50, "mazes", {"maze": "maze5"}),
    EnvRow("MOMaze6-v0", _MAZE, 50, "mazes", {"maze": "maze6"}),
    EnvRow("MOMazeExample-v0", _MAZE, 50, "mazes", {"maze": "example"}),
    EnvRow("MOCorridor-v0", _MAZE, 50, "mazes", {"maze": "corridor"}),
    EnvRow("MOTriFinalMaze-v0", _MAZE, 50, "mazes", {"maze": "tri_final"}),
    EnvRow("MODeepSeaTreasure-v0", _DST, 100, "deep_sea_treasure"),
    EnvRow("MODeepSeaTreasureCorridor-v0", _DSTC, 100, "deep_sea_treasure"),
    EnvRow("MOMultiMaze-v0", _MULTI, 50, "multi_maze", {"layout": "multi"}),
    EnvRow("MOMultiMaze-Single-v0", _MULTI, 50, "multi_maze", {"layout": "single"}),
    EnvRow("MOMultiMazeConnection-v0", _MULTI, 50, "multi_maze", {"layout": "connection"}),
    EnvRow("MOMountainCarZeroThrottle-v0", _CAR, 1000, "mountain_car"),
    EnvRow("CoinRun-Env1-v0", _COINRUN, 100, "coinrun", {"level": "env1"}),
    EnvRow("CoinRun-Env5-v0", _COINRUN, 100, "coinrun", {"level": "env5"}),
    EnvRow("MOCoinRun-Env1-v0", _MOCOINRUN, 100, "coinrun", {"level": "env1", "task": "action_bias"}),
    EnvRow("MOCoinRun-Env5-v0", _MOCOINRUN, 100, "coinrun", {"level": "env5", "task": "action_bias"}),
    EnvRow(
        "MOCoinRunStepVsReward-Env1-v0", _MOCOINRUN, 100, "coinrun", {"level": "env1_two_coins", "task": _SVR}
    ),
    EnvRow(
        "MOCoinRunStepVsReward-Env5-v0", _MOCOINRUN, 100, "coinrun", {"level": "env5_two_coins", "task": _SVR}
    ),
    EnvRow(
        "MOCoinRunJumpBlock-Block4-v0", _MOCOINRUN, 100, "coinrun", {"level": "jump_block4", "task": _SVR}
    ),
    EnvRow(
        "MOCoinRunJumpBlock-Block7-v0", _MOCOINRUN, 100, "coinrun", {"level": "jump_block7", "task": _SVR}
    ),
    EnvRow(
        "MOCoinRunJumpLeft-Env1-v0",
        _MOCOINRUN,
        100,
        "coinrun",
        {"level": "jump_left_env1", "task": _SVR, "coin_values": _SWAPPED},
    ),
    EnvRow(
        "MOCoinRunJumpLeft-Env5-v0",
        _MOCOINRUN,
        100,
        "coinrun",
        {"level": "jump_left_env5", "task": _SVR, "coin_values": _SWAPPED},
    ),
    EnvRow(
        "MOCoinRunMultiCoin-Env1-v0",
        _MOCOINRUN,
        100,
        "coinrun",
        {"level": "multi_coin_env1", "task": "multi_coin"},
    ),
    EnvRow(
        "MOCoinRunMultiCoin-Env5-v0",
        _MOCOINRUN,
        100,
        "coinrun",
        {"level": "multi_coin_env5", "task": "multi_coin"},
    ),
)

#: Train/test pairs of ids for generalisation (thesis §5.5, §5.7, §5.8.3).
GENERALIZATION_PAIRS: tuple[tuple[str, str], ...] = (
    ("CoinRun-Env1-v0", "CoinRun-Env5-v0"),
    ("MOCoinRun-Env1-v0", "MOCoinRun-Env5-v0"),
    ("MOCoinRunStepVsReward-Env1-v0", "MOCoinRunStepVsReward-Env5-v0"),
    ("MOCoinRunJumpBlock-Block4-v0", "MOCoinRunJumpBlock-Block7-v0"),
    ("MOCoinRunJumpLeft-Env1-v0", "MOCoinRunJumpLeft-Env5-v0"),
)

ENV_IDS: tuple[str, ...] = tuple(row.id for row in ENV_TABLE)

#: The ids whose reward is a Python float (single-objective CoinRun); every other id's is a vector.
SCALAR_REWARD_IDS: frozenset[str] = frozenset(row.id for row in ENV_TABLE if row.entry_point == _COINRUN)
#: The grid-world ids (one tabulated core), which step many copies at once natively.
GRID_IDS: frozenset[str] = frozenset(
    row.id for row in ENV_TABLE if row.entry_point in (_MAZE, _DST, _DSTC, _MULTI)
)
#: The CoinRun ids (one engine), which step many copies at once natively too.
COINRUN_IDS: frozenset[str] = frozenset(
    row.id for row in ENV_TABLE if row.entry_point in (_COINRUN, _MOCOINRUN)
)


def register_envs() -> None:
    """Register every row of ``ENV_TABLE`` with Gymnasium (idempotent), each with the vector entry point
    of :mod:`mo_lcs_envs.vector` that ``gym.make_vec`` uses by default."""
    from mo_lcs_envs.vector import make_vector_env

    for row in ENV_TABLE:
        if row.id in gym.registry:
            continue
        gym.register(
            id=row.id,
            entry_point=row.entry_point,
            vector_entry_point=partial(make_vector_env, row.id),
            max_episode_steps=row.max_episode_steps,
            kwargs=dict(row.kwargs),
            disable_env_checker=True,
        )
