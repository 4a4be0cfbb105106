"""The bi-objective mazes of thesis chapters 3 and 4: Maze4/5/6, the Fig 3.1 example, the corridor and
the three-final maze."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from mo_lcs_envs.core.cells import Cell
from mo_lcs_envs.core.grid_world import COMPASS_MOVES, COMPASS_NAMES, EAST, WEST, GridWorld, check_values
from mo_lcs_envs.maps import grids


@dataclass(frozen=True)
class MazeMap:
    """A maze of this family: its layout, default final rewards, moves and thesis figure."""

    layout: tuple[str, ...]
    default_rewards: tuple[float, ...]
    figure: str
    moves: tuple[tuple[int, int], ...] = COMPASS_MOVES
    action_names: tuple[str, ...] = COMPASS_NAMES


MAZES: dict[str, MazeMap] = {
    "maze4": MazeMap(grids.MAZE4, (30, 100), "thesis Fig 3.2"),
    "maze5": MazeMap(grids.MAZE5, (30, 100), "thesis Fig 3.3"),
    "maze6": MazeMap(grids.MAZE6, (30, 100), "thesis Fig 3.4"),
    "example": MazeMap(grids.MAZE_EXAMPLE, (1, 10), "thesis Fig 3.1"),
    # The corridor of §4.2 has two actions only: 0 = west, 1 = east.
    "corridor": MazeMap(grids.CORRIDOR, (100, 900), "thesis Fig 4.1", (WEST, EAST), ("west", "east")),
    "tri_final": MazeMap(grids.TRI_FINAL_MAZE, (20, 100, 130), "thesis Fig 4.17"),
}


class MOMaze(GridWorld):
    """Bi-objective mazes: reach food far away for a large reward, or near by for a small one.

    ## Description
    The bi-objective maze problems of thesis chapter 3 (§3.3.1, Figs 3.1-3.4) and chapter 4 (the
    corridor of §4.2, Fig 4.1, and the three-final maze of §4.5.3, Fig 4.17). The agent walks a maze of
    walls `T` from a random open cell `.` to one of the final cells `F`, `G` (and `H`): a near final cell
    with a small treasure against a far one with a large treasure, so the two objectives (steps and
    treasure) conflict. The maps are cleaned reconstructions of the thesis figures.

    Map sizes are rows x columns.

    | id | map | final rewards (F, G[, H]) |
    |---|---|---|
    | `MOMaze4-v0` | Maze4, Fig 3.2 (8x8, 25 open cells) | (30, 100) |
    | `MOMaze5-v0` | Maze5, Fig 3.3 (9x9, 35 open cells) | (30, 100) |
    | `MOMaze6-v0` | Maze6, Fig 3.4 (9x9, 35 open cells) | (30, 100) |
    | `MOMazeExample-v0` | Fig 3.1 (5x7) | (1, 10) |
    | `MOCorridor-v0` | Fig 4.1 (3x8), actions west/east only | (100, 900) |
    | `MOTriFinalMaze-v0` | Fig 4.17 (6x5) | (20, 100, 130) |

    The chapter 3 reward setting is `final_rewards=(1, 10)`; chapter 4 sweeps `(R1, 130 - R1)` for
    `R1` in 20..110.

    ## Observation Space
    `obs_mode="neighbors"` (default): the 8 cells around the agent read top-to-bottom, left-to-right
    (NW, N, NE, W, E, SW, S, SE), each as a fixed code (`.`=0 `T`=1 `F`=2 `G`=3 `H`=4) in the fewest
    bits covering the largest code in the map, most significant bit first: `MultiBinary(16)` (2 bits per
    cell) for the mazes with F and G, `MultiBinary(24)` for the three-final maze. `info["neighbors"]`
    holds the 8 chars and `info["cell"]` the agent's `(row, col)`. `obs_mode="position"` gives
    `MultiDiscrete([rows, cols])`, `obs_mode="index"` gives `Discrete(rows * cols)` (`row * cols + col`).

    ## Action Space
    `Discrete(4)`: 0 = north, 1 = east, 2 = south, 3 = west. `MOCorridor-v0`: `Discrete(2)`, 0 = west,
    1 = east. A move into a wall leaves the agent in place.

    ## Reward Space
    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 every step | -1 | -1 |
    | 1 | treasure: the value of the final cell entered, 0 otherwise | 0 | max(final_rewards) |

    ## Starting State
    Uniform over the open cells; `reset(options={"start": (row, col)})` starts in a chosen open cell,
    and `start=(row, col)` fixes the start of every episode.

    ## Episode End
    Terminates when the agent enters a final cell; truncated after 50 steps (`max_episode_steps`).

    ## Arguments
    ```python
    import gymnasium as gym
    import mo_lcs_envs

    env = gym.make("MOMaze4-v0", final_rewards=(1, 10), obs_mode="neighbors", render_mode="rgb_array")
    ```
    `maze`: one of `maze4`, `maze5`, `maze6`, `example`, `corridor`, `tri_final` (set by the id);
    `final_rewards`: one positive value per final letter, in the order F, G, H; `obs_mode`;
    `start`: `"random"` (default) or a `(row, col)` open cell; `render_mode`: `rgb_array`, `ansi`,
    `human`.

    ## Pareto Front
    Computed from the map for every open cell and any `gamma` in (0, 1]: the shortest path of `d` steps
    to each final cell of value `v` returns `[-(1 - gamma**d) / (1 - gamma), v * gamma**(d - 1)]`
    (`[-d, v]` for `gamma = 1`); the non-dominated ones form `env.unwrapped.pareto_front(gamma, start)`.
    Where the small treasure is the nearer one, the front has two points (near and small, far and large);
    from cells nearer to the large treasure it dominates alone and the front is one point.

    ## Version History
    - v0: initial release
    """

    def __init__(
        self,
        maze: str = "maze4",
        final_rewards: Sequence[float] | None = None,
        *,
        obs_mode: str = "neighbors",
        start: str | tuple[int, int] = "random",
        render_mode: str | None = None,
    ) -> None:
        if maze not in MAZES:
            raise ValueError(f"maze must be one of {sorted(MAZES)}, got {maze!r}")
        spec = MAZES[maze]
        letters = sorted({c for row in spec.layout for c in row if c in Cell.FINALS}, key=Cell.FINALS.index)
        rewards = spec.default_rewards if final_rewards is None else final_rewards
        values = dict(zip(letters, check_values(rewards, len(letters), "final_rewards"), strict=True))
        self.maze = maze
        self.final_rewards = tuple(values.values())
        super().__init__(
            spec.layout,
            {
                (r, c): values[ch]
                for r, row in enumerate(spec.layout)
                for c, ch in enumerate(row)
                if ch in values
            },
            obs_mode=obs_mode,
            start=start,
            moves=spec.moves,
            action_names=spec.action_names,
            render_mode=render_mode,
        )
