"""Map and level data as plain data, each with its thesis figure cited."""

from mo_lcs_envs.maps.grids import (
    CORRIDOR,
    DEEP_SEA_TREASURE,
    DEEP_SEA_TREASURE_CORRIDOR,
    DST_TREASURE_CELLS,
    DST_TREASURES,
    MAZE4,
    MAZE5,
    MAZE6,
    MAZE_EXAMPLE,
    MULTI_MAZE_CONNECTIONS,
    MULTI_MAZE_COPIES,
    SMALL_MAZE,
    TRI_FINAL_MAZE,
)

__all__ = [
    "CORRIDOR",
    "DEEP_SEA_TREASURE",
    "DEEP_SEA_TREASURE_CORRIDOR",
    "DST_TREASURES",
    "DST_TREASURE_CELLS",
    "MAZE4",
    "MAZE5",
    "MAZE6",
    "MAZE_EXAMPLE",
    "MULTI_MAZE_CONNECTIONS",
    "MULTI_MAZE_COPIES",
    "SMALL_MAZE",
    "TRI_FINAL_MAZE",
]
