"""The grid-world maps of the thesis, row 0 on top, as the env docs pages draw them.

Legend: ``T`` wall, ``.`` open, ``F``/``G``/``H`` final cells, ``N`` marker wall, ``#`` sea-floor rock.
The thesis figures are partly garbled; these are cleaned reconstructions (docs/design.md, "Maps").
"""

from __future__ import annotations

# Bi-objective Maze4 (thesis Fig 3.2), 8x8, 25 open cells.
MAZE4: tuple[str, ...] = (
    "TTTTTTTT",
    "T..T..FT",
    "TT..T..T",
    "TT.T..TT",
    "T......T",
    "TT.T...T",
    "TG...T.T",
    "TTTTTTTT",
)

# Bi-objective Maze5 (thesis Fig 3.3), 9x9, 35 open cells.
MAZE5: tuple[str, ...] = (
    "TTTTTTTTT",
    "T......FT",
    "T..T.TT.T",
    "T.T.....T",
    "T...TT..T",
    "T.T.T..TT",
    "T.T..T..T",
    "TG....T.T",
    "TTTTTTTTT",
)

# Bi-objective Maze6 (thesis Fig 3.4), 9x9, 35 open cells.
MAZE6: tuple[str, ...] = (
    "TTTTTTTTT",
    "T.....TFT",
    "T..T.TT.T",
    "T.T.....T",
    "T...TT..T",
    "T.T.T..TT",
    "T.T.....T",
    "TG....T.T",
    "TTTTTTTTT",
)

# The worked example of thesis Fig 3.1, 7 columns x 5 rows.
MAZE_EXAMPLE: tuple[str, ...] = (
    "TTTTTTT",
    "T..T.FT",
    "T..T.TT",
    "TG...TT",
    "TTTTTTT",
)

# The bi-objective corridor of thesis Fig 4.1 (§4.2), 8 columns x 3 rows; its actions are west/east only.
CORRIDOR: tuple[str, ...] = (
    "TTTTTTTT",
    "TF....GT",
    "TTTTTTTT",
)

# The three-final maze of thesis Fig 4.17, 5 columns x 6 rows.
TRI_FINAL_MAZE: tuple[str, ...] = (
    "TTTTT",
    "T...T",
    "TF..T",
    "TTG.T",
    "TTTHT",
    "TTTTT",
)

# Deep Sea Treasure (thesis §4.5.2; Vamplew et al. 2011), 11 rows x 10 columns, row 0 the surface.
# Every treasure is an ``F``; its value comes from ``DST_TREASURES`` in the order of DST_TREASURE_CELLS.
DEEP_SEA_TREASURE: tuple[str, ...] = (
    "..........",
    "F.........",
    "#F........",
    "##F.......",
    "###FFF....",
    "######....",
    "######....",
    "######FF..",
    "########..",
    "########F.",
    "#########F",
)

# Treasure cells in order of depth; DST_TREASURES values are given in this order.
DST_TREASURE_CELLS: tuple[tuple[int, int], ...] = (
    (1, 0),
    (2, 1),
    (3, 2),
    (4, 3),
    (4, 4),
    (4, 5),
    (7, 6),
    (7, 7),
    (9, 8),
    (10, 9),
)

DST_TREASURES: dict[str, tuple[float, ...]] = {
    # thesis §4.5.1
    "thesis": (20, 100, 130, 200, 320, 400, 800, 1200, 2000, 3000),
    # Vamplew et al. (2011): the concave front
    "original": (1, 2, 3, 5, 8, 16, 24, 50, 74, 124),
    # Yang et al. (2019): the convex front, MO-Gymnasium's deep-sea-treasure-v0 default
    "convex": (0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7),
}

# The Deep Sea Treasure Corridor (thesis §4.5.1, reconstructed): DST with every open cell farther
# than one cell (Chebyshev) from all treasures walled up, plus two marker walls ``N`` that make the
# "neighbors" view Markov. 19 open cells.
DEEP_SEA_TREASURE_CORRIDOR: tuple[str, ...] = (
    "..NTTTTTTT",
    "F..TTTTTTT",
    "#F..TNTTTT",
    "##F....TTT",
    "###FFF.TTT",
    "######.TTT",
    "######...T",
    "######FF.T",
    "########..",
    "########F.",
    "#########F",
)

# The small maze of the Multi-Maze problems (thesis §4.6.1, Fig 4.18; the connected variant is Fig 4.20): 14 open cells, F top-right, G
# bottom-left.
SMALL_MAZE: tuple[str, ...] = (
    "TTTTTTT",
    "T..T.FT",
    "T.T...T",
    "T...T.T",
    "TG.T..T",
    "TTTTTTT",
)

# Multi-Maze places this many copies of SMALL_MAZE side by side, sharing their border columns.
MULTI_MAZE_COPIES = 3

# The shared wall cells that Multi-Maze Connection opens (the thesis' S43 and S44, §4.6.2).
MULTI_MAZE_CONNECTIONS: tuple[tuple[int, int], ...] = ((2, 6), (2, 12))
