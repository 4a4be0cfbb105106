"""ONE table of every id this package registers (SPEC §2-§4); ``tests/test_registration.py`` checks it.

Variants are rows with ``kwargs``. Any change to dynamics, rewards, observations, maps or limits bumps
the ``-vN`` suffix. Like MO-Gymnasium, the ids are registered with Gymnasium's passive env checker
disabled: it warns on every vector reward, and ``gymnasium.utils.env_checker.check_env`` is run over
every id by the test suite instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field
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
)

ENV_IDS: tuple[str, ...] = tuple(row.id for row in ENV_TABLE)


def register_envs() -> None:
    """Register every row of ``ENV_TABLE`` with Gymnasium (idempotent)."""
    for row in ENV_TABLE:
        if row.id in gym.registry:
            continue
        gym.register(
            id=row.id,
            entry_point=row.entry_point,
            max_episode_steps=row.max_episode_steps,
            kwargs=dict(row.kwargs),
            disable_env_checker=True,
        )
