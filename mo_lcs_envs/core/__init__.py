"""The grid-world core, the observation encoders and the Pareto helpers (no pygame here)."""

from mo_lcs_envs.core.cells import SYMBOL_CODES, Cell
from mo_lcs_envs.core.grid_world import COMPASS_MOVES, COMPASS_NAMES, GridWorld
from mo_lcs_envs.core.pareto import convex_coverage_set, discounted_return, non_dominated

__all__ = [
    "COMPASS_MOVES",
    "COMPASS_NAMES",
    "SYMBOL_CODES",
    "Cell",
    "GridWorld",
    "convex_coverage_set",
    "discounted_return",
    "non_dominated",
]
