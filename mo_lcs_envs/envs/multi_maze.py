"""Multi-Maze and Multi-Maze Connection (thesis §4.6): the generalisation benchmarks of chapter 4."""

from __future__ import annotations

from collections.abc import Sequence

from mo_lcs_envs.core.cells import Cell
from mo_lcs_envs.core.grid_world import GridWorld, check_values
from mo_lcs_envs.maps import grids

LAYOUTS = ("multi", "single", "connection")


def multi_maze_layout(copies: int, connections: Sequence[tuple[int, int]] = ()) -> tuple[str, ...]:
    """``copies`` small mazes side by side sharing their border columns, with ``connections`` opened."""
    # neighbouring copies share one border column: every copy after the first drops its left column
    rows = [list(row[0] + row[1:] * copies) for row in grids.SMALL_MAZE]
    for r, c in connections:
        rows[r][c] = Cell.OPEN
    return tuple("".join(row) for row in rows)


class MOMultiMaze(GridWorld):
    """Multi-Maze: three copies of one small bi-objective maze, for testing generalisation.

    ## Description
    Thesis §4.6.1 (Fig 4.18): three copies of a small maze (14 open cells, `F` top-right worth 20, `G`
    bottom-left worth 60) side by side, sharing their border columns (6 rows x 19 columns; copy `k`
    occupies columns `6k .. 6k+6`). An agent trained in one copy (`MOMultiMaze-Single-v0`) is tested in
    all three (`MOMultiMaze-v0`): an LCS reading its 8 neighbors sees the same observations in every
    copy, so its rules transfer.

    `MOMultiMazeConnection-v0` (§4.6.2, Fig 4.20) opens the shared wall cells `(2, 6)` and `(2, 12)`
    (the thesis' S43 and S44). The thesis reports that this env is **not a sound generalisation
    benchmark**: the same local view needs different actions in the single maze and in the connected
    one (from S14 the single maze's best move for 20 is up, the connected maze's best move is down to
    the 60 of F4), so a policy learned on one copy cannot be right on the connected map.

    | id | layout | open cells |
    |---|---|---|
    | `MOMultiMaze-v0` | three copies | 42 |
    | `MOMultiMaze-Single-v0` | one copy (the training maze) | 14 |
    | `MOMultiMazeConnection-v0` | three copies joined by 2 cells | 44 |

    ## Observation Space
    `obs_mode="neighbors"` (default): the 8 surrounding cells, 2 bits each (`.`=0 `T`=1 `F`=2 `G`=3):
    `MultiBinary(16)`. `"position"` (`MultiDiscrete([6, cols])`) and `"index"` (`Discrete(6 * cols)`)
    are available. `info["cell"]` and `info["neighbors"]` are always set.

    ## Action Space
    `Discrete(4)`: 0 = north, 1 = east, 2 = south, 3 = west; moving into a wall leaves the agent in place.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 every step | -1 | -1 |
    | 1 | treasure: the value of the final cell entered, 0 otherwise | 0 | max(final_rewards) |

    ## Starting State
    Uniform over all open cells (42, 14 or 44); `reset(options={"start": (row, col)})` starts in a
    chosen open cell.

    ## Episode End
    Terminates when the agent enters a final cell; truncated after 50 steps (`max_episode_steps`).

    ## Arguments
    ```python
    import gymnasium as gym
    import mo_lcs_envs

    env = gym.make("MOMultiMaze-v0", final_rewards=(20, 60), obs_mode="neighbors")
    ```
    `layout`: `"multi"`, `"single"` or `"connection"` (set by the id); `final_rewards`: the values of F
    and G in every copy.

    ## Pareto Front
    Computed from the map for every open cell and any `gamma` in (0, 1]. In the separate copies each
    cell's front is that of the same cell of the single maze; the connection cells make the other copies'
    treasures reachable.

    ## Version History
    - v0: initial release
    """

    def __init__(
        self,
        layout: str = "multi",
        final_rewards: Sequence[float] = (20, 60),
        *,
        obs_mode: str = "neighbors",
        start: str | tuple[int, int] = "random",
        render_mode: str | None = None,
    ) -> None:
        if layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
        copies = 1 if layout == "single" else grids.MULTI_MAZE_COPIES
        connections = grids.MULTI_MAZE_CONNECTIONS if layout == "connection" else ()
        grid = multi_maze_layout(copies, connections)
        f_value, g_value = check_values(final_rewards, 2, "final_rewards")
        self.final_rewards = (f_value, g_value)
        values = {"F": f_value, "G": g_value}
        super().__init__(
            grid,
            {(r, c): values[ch] for r, row in enumerate(grid) for c, ch in enumerate(row) if ch in values},
            obs_mode=obs_mode,
            start=start,
            render_mode=render_mode,
        )
        self.layout_name = layout
