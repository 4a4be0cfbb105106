"""Deep Sea Treasure and its Markov corridor (thesis §4.5.1)."""

from __future__ import annotations

from collections.abc import Sequence

from mo_lcs_envs.core.grid_world import GridWorld, check_values
from mo_lcs_envs.maps import grids

SURFACE_START = (0, 0)


def treasure_values(treasures: str | Sequence[float]) -> tuple[float, ...]:
    """Resolve ``treasures=`` (a named set or 10 positive numbers) to the 10 values in depth order."""
    if isinstance(treasures, str):
        if treasures not in grids.DST_TREASURES:
            raise ValueError(
                f"treasures must be one of {sorted(grids.DST_TREASURES)} or a sequence of 10 positive "
                f"numbers, got {treasures!r}"
            )
        return tuple(float(v) for v in grids.DST_TREASURES[treasures])
    return check_values(treasures, len(grids.DST_TREASURE_CELLS), "treasures")


class MODeepSeaTreasure(GridWorld):
    """Deep Sea Treasure: a submarine trades the time it dives against the value of the treasure it finds.

    ## Description
    The classic MORL benchmark of Vamplew et al. (2011), as used in thesis §4.5.2: an 11x10 sea whose
    floor (`#`, rock) descends to the right, with ten treasures `F` at the bottom of the columns. The
    deeper a treasure, the more it is worth and the longer the dive. `treasures=` selects the values:

    | name | values in depth order | front |
    |---|---|---|
    | `"thesis"` (default) | 20, 100, 130, 200, 320, 400, 800, 1200, 2000, 3000 (thesis §4.5.1) | all 10 treasures |
    | `"original"` | 1, 2, 3, 5, 8, 16, 24, 50, 74, 124 (Vamplew et al.) | concave, all 10 |
    | `"convex"` | 0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7 (Yang et al.; MO-Gymnasium's default) | convex, all 10 |

    or any sequence of 10 positive numbers. Unlike MO-Gymnasium's `deep-sea-treasure-v0` (`[treasure,
    time]`, 11 columns), the reward order is this suite's `[time, treasure]` and the map has 10
    columns; the fronts are the same.

    ## Observation Space
    `obs_mode="position"` (default): `MultiDiscrete([11, 10])`, the submarine's `[row, col]` (row 0 is
    the surface). `"neighbors"` (the 8 surrounding cells, 2 bits each; many cells look alike, which is
    why the thesis calls DST partially observable for an LCS) and `"index"` (`Discrete(110)`) are
    available. `info["cell"]` and `info["neighbors"]` are always set.

    ## Action Space
    `Discrete(4)`: 0 = north (up), 1 = east, 2 = south (down), 3 = west. Moving into rock or off the map
    leaves the submarine in place.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 every step | -1 | -1 |
    | 1 | treasure: the value of the treasure reached, 0 otherwise | 0 | max(treasures) |

    ## Starting State
    The surface cell `(0, 0)`; `start="random"` draws a uniform open cell instead, and
    `reset(options={"start": (row, col)})` starts in a chosen open cell.

    ## Episode End
    Terminates when a treasure is reached; truncated after 100 steps (`max_episode_steps`).

    ## Arguments
    ```python
    import gymnasium as gym
    import mo_lcs_envs

    env = gym.make("MODeepSeaTreasure-v0", treasures="convex", obs_mode="position", start="fixed")
    ```

    ## Pareto Front
    Computed from the map: from `(0, 0)` every treasure lies on the front at its Manhattan depth
    (1, 3, 5, 7, 8, 9, 13, 14, 17, 19 steps) for all three named sets with `gamma = 1`; the convex
    coverage set is all 10 points for `"convex"` and a subset for the concave sets.
    `env.unwrapped.pareto_front(gamma)` is exact for any `gamma` in (0, 1].

    ## Version History
    - v0: initial release
    """

    default_max_episode_steps = 100

    def __init__(
        self,
        treasures: str | Sequence[float] = "thesis",
        *,
        obs_mode: str = "position",
        start: str | tuple[int, int] = "fixed",
        render_mode: str | None = None,
    ) -> None:
        self.treasures = treasure_values(treasures)
        super().__init__(
            self.map_layout,
            dict(zip(grids.DST_TREASURE_CELLS, self.treasures, strict=True)),
            obs_mode=obs_mode,
            start=start,
            fixed_start=SURFACE_START,
            render_mode=render_mode,
        )

    map_layout = grids.DEEP_SEA_TREASURE


class MODeepSeaTreasureCorridor(MODeepSeaTreasure):
    """Deep Sea Treasure Corridor: DST cut down to the cells next to a treasure, Markov for an LCS.

    ## Description
    The corridor variant of thesis §4.5.1 (Fig 4.10), reconstructed: the DST map with
    every open cell farther than one cell (Chebyshev distance) from all treasures turned into wall, and
    two marker walls `N` at `(0, 2)` and `(2, 5)` so that no two of the 19 open cells share a
    "neighbors" observation (the problem is Markov for a classifier system reading its 8 neighbors).
    Treasure values come from `treasures=` as in `MODeepSeaTreasure-v0` (thesis values by default).

    ## Observation Space
    `obs_mode="neighbors"` (default): the 8 surrounding cells, 3 bits each (`.`=0 `T`=1 `F`=2 `N`=5,
    rock reads as `T`): `MultiBinary(24)`. `"position"` (`MultiDiscrete([11, 10])`) and `"index"`
    (`Discrete(110)`) are available. `info["cell"]` and `info["neighbors"]` are always set.

    ## Action Space
    `Discrete(4)`: 0 = north, 1 = east, 2 = south, 3 = west; moving into a wall leaves the agent in place.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 every step | -1 | -1 |
    | 1 | treasure: the value of the treasure reached, 0 otherwise | 0 | max(treasures) |

    ## Starting State
    Uniform over the 19 open cells; `start="fixed"` starts every episode at `(0, 0)`, and
    `reset(options={"start": (row, col)})` in a chosen open cell.

    ## Episode End
    Terminates when a treasure is reached; truncated after 100 steps (`max_episode_steps`).

    ## Arguments
    ```python
    import gymnasium as gym
    import mo_lcs_envs

    env = gym.make("MODeepSeaTreasureCorridor-v0", treasures="thesis", start="fixed")
    ```

    ## Pareto Front
    Computed from the map for every open cell and any `gamma` in (0, 1]; from `(0, 0)` with `gamma = 1`
    it is the same 10 points as DST's (the corridor keeps every shortest dive).

    ## Version History
    - v0: initial release
    """

    map_layout = grids.DEEP_SEA_TREASURE_CORRIDOR

    def __init__(
        self,
        treasures: str | Sequence[float] = "thesis",
        *,
        obs_mode: str = "neighbors",
        start: str | tuple[int, int] = "random",
        render_mode: str | None = None,
    ) -> None:
        super().__init__(treasures, obs_mode=obs_mode, start=start, render_mode=render_mode)
