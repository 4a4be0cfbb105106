"""CoinRun levels of thesis chapter 5 as plain data, in the 2018 engine's character codes.

Rows are drawn top-first; each level carries the 4 rows of sky that the thesis figures crop (Fig 5.20
shows them). Outside a level reads as wall. Codes: ``.`` sky, ``A`` wall, ``S`` wall surface, ``a``/``b``
wall variants, ``#`` ``$`` ``&`` ``%`` crates (one-way platforms), ``1`` ``2`` coins, ``^`` ``|`` lava,
``P`` spikes.
"""

from __future__ import annotations

from dataclasses import dataclass

Cell = tuple[int, int]

# The de-aliasing markers of thesis §5.3.2 (Figs 5.8-5.9): the same cells in Env1 and Env5.
ENV_MARKERS: tuple[tuple[Cell, str], ...] = (
    ((6, 4), "T"),
    ((6, 6), "N"),
    ((7, 1), "T"),
    ((7, 7), "T"),
    ((10, 3), "T"),
)

SKY11 = ("A.........A",) * 4

ENV1: tuple[str, ...] = (
    *SKY11,
    "A.........A",
    "A.........A",
    "A.....%..1A",
    "A....SSSSSA",
    "A....AAAAAA",
    "A....AAAAAA",
    "ASSSSAAAAAA",
)

ENV5: tuple[str, ...] = (
    *SKY11,
    "A.........A",
    "A.........A",
    "A.......%.A",
    "A.......$.A",
    "A.......%1A",
    "A....SSSSSA",
    "ASSSSAAAAAA",
)


def _with_coin2(rows: tuple[str, ...], cell: Cell = (4, 1)) -> tuple[str, ...]:
    r, c = cell
    out = list(rows)
    out[r] = out[r][:c] + "2" + out[r][c + 1 :]
    return tuple(out)


SKY20 = ("A..................A",) * 4

JUMP_BLOCK4: tuple[str, ...] = (
    *SKY20,
    "A2.................A",
    "A..................A",
    "A..............#..1A",
    "A.............SSSSSA",
    "A.............AAAAAA",
    "A...A.........AAAAAA",
    "ASSSSSSSSSSSSSAAAAAA",
)

JUMP_BLOCK7: tuple[str, ...] = (
    *JUMP_BLOCK4[:9],
    "A.......A.....AAAAAA",
    JUMP_BLOCK4[10],
)

SKY15 = ("A.............A",) * 4

JUMP_LEFT_ENV1: tuple[str, ...] = (
    *SKY15,
    "A2............A",
    "A.............A",
    "A.............A",
    "A.........1...A",
    "A........SSSSSA",
    "AAAAAAAA.AAAAAA",
    "A........AAAAAA",
    "ASSSSSSSSAAAAAA",
)

JUMP_LEFT_ENV5: tuple[str, ...] = (
    *SKY15,
    "A.............A",
    "A2............A",
    "A...........%.A",
    "A...........$.A",
    "AAAAAAAA..1.%.A",
    "A........SSSSSA",
    "ASSSSSSSSAAAAAA",
)

# Fig 5.51 with the ceiling cell (5, 4) a crate: as drawn, a decision's jump from rest rises straight up
# and the ceiling one cell above the goal platform keeps the agent from ever getting onto it; through
# the crate (a one-way platform) it jumps onto the ceiling, walks along it and drops through the gap
# onto the platform (docs/coinrun.md, "Multi-Coin Env1", gives the changes tried).
MULTI_COIN_ENV1: tuple[str, ...] = (
    *SKY11,
    "A1..1..1..A",
    "ASSS%SSS..A",
    "A.....%..1A",
    "A1...SSSSSA",
    "A....AAAAAA",
    "A....AAAAAA",
    "ASSSSAAAAAA",
)

MULTI_COIN_ENV5: tuple[str, ...] = (
    *SKY11,
    "A......1..A",
    "A.....SS..A",
    "A...1..1..A",
    "A1..SSSS$.A",
    "A.......%1A",
    "A....SSSSSA",
    "ASSSSAAAAAA",
)


@dataclass(frozen=True)
class CoinRunLevel:
    """A named level: its rows, start cell, markers, goal coin (Multi-Coin only) and thesis figure."""

    rows: tuple[str, ...]
    start: Cell
    figure: str
    markers: tuple[tuple[Cell, str], ...] = ()
    goal: Cell | None = None


LEVELS: dict[str, CoinRunLevel] = {
    "env1": CoinRunLevel(ENV1, (9, 1), "thesis Figs 5.2, 5.4, 5.20", ENV_MARKERS),
    "env5": CoinRunLevel(ENV5, (9, 1), "thesis Figs 5.3, 5.5, 5.21", ENV_MARKERS),
    "env1_two_coins": CoinRunLevel(_with_coin2(ENV1), (9, 1), "thesis Fig 5.25 (§5.6.2)", ENV_MARKERS),
    "env5_two_coins": CoinRunLevel(_with_coin2(ENV5), (9, 1), "thesis Fig 5.24 (§5.6.2)", ENV_MARKERS),
    "jump_block4": CoinRunLevel(JUMP_BLOCK4, (9, 1), "thesis Fig 5.58 (§5.8.3)"),
    "jump_block7": CoinRunLevel(JUMP_BLOCK7, (9, 1), "thesis Fig 5.59 (§5.8.3)"),
    "jump_left_env1": CoinRunLevel(JUMP_LEFT_ENV1, (10, 1), "thesis Fig 5.60 (§5.8.3)"),
    "jump_left_env5": CoinRunLevel(JUMP_LEFT_ENV5, (9, 1), "thesis Fig 5.61 (§5.8.3)"),
    "multi_coin_env1": CoinRunLevel(
        MULTI_COIN_ENV1, (9, 1), "thesis Fig 5.51 (§5.8.1), ceiling cell (5, 4) a crate", goal=(6, 9)
    ),
    "multi_coin_env5": CoinRunLevel(MULTI_COIN_ENV5, (9, 1), "thesis Fig 5.52 (§5.8.1)", goal=(8, 9)),
}
