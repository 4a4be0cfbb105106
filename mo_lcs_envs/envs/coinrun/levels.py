"""CoinRun levels for the env (``env.py``): the named thesis levels (``mo_lcs_envs.maps.coinrun_levels``),
the validation of a custom level, and the check that a coin is reachable from the start, by a flood
fill and then a short search over decisions (``search.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.search import Dynamics, coin_reached, search
from mo_lcs_envs.maps.coinrun_levels import LEVELS, CoinRunLevel

Position = tuple[int, int]

#: States a custom level's reachability check visits at most (about a second of search).
REACHABILITY_BUDGET = 20_000
#: States the same check visits on a thesis level whose start or dynamics were changed (under a second).
CHANGED_DYNAMICS_BUDGET = 2_000


def named_level(name: str) -> CoinRunLevel:
    """The thesis level called ``name`` (a key of ``LEVELS``)."""
    if name not in LEVELS:
        raise ValueError(f"level must be one of {sorted(LEVELS)} or a list of strings, got {name!r}")
    return LEVELS[name]


def check_level(rows: Any, name: str = "level") -> tuple[str, ...]:
    """Validate a level: equal-length strings of the 2018 codes, walls down both sides and along the
    bottom, at least one coin. Raises ``ValueError`` naming ``name``."""
    if isinstance(rows, str) or not isinstance(rows, Sequence) or not rows:
        raise ValueError(f"{name} must be a non-empty list of equal-length strings, got {rows!r}")
    if not all(isinstance(r, str) and r for r in rows):
        raise ValueError(f"{name} must contain non-empty strings only, got {rows!r}")
    rows = tuple(rows)
    if len({len(r) for r in rows}) != 1:
        raise ValueError(f"{name} rows must have equal lengths (ragged rows), got {[len(r) for r in rows]}")
    unknown = sorted({c for r in rows for c in r} - eng.LEVEL_CHARS)
    if unknown:
        raise ValueError(
            f"{name} has unknown chars {unknown}; accepted are {''.join(sorted(eng.LEVEL_CHARS))}"
        )
    if len(rows) < 3 or len(rows[0]) < 3:
        raise ValueError(f"{name} must be at least 3x3 (border walls around free cells)")
    border = [rows[-1], "".join(r[0] for r in rows), "".join(r[-1] for r in rows)]
    if any(c not in eng.WALL_CHARS for side in border for c in side):
        raise ValueError(
            f"{name} needs a border of walls ({''.join(sorted(eng.WALL_CHARS))}) down the first and last "
            "columns and along the bottom row"
        )
    if not any(c in eng.COIN_CHARS for r in rows for c in r):
        raise ValueError(f"{name} has no coin (1 or 2)")
    return rows


def coins_within_touch(rows: Sequence[str], start: Position) -> set[Position]:
    """The coins an agent starting at ``start`` could touch at all: the 1 x 1 box only ever overlaps
    cells of the 4-connected non-wall region of its start, and the engine touches the 2 x 2 cells from
    its corner, so only coins within one cell (diagonals included) of that region."""
    n_rows, n_cols = len(rows), len(rows[0])
    region = {start}
    frontier = [start]
    while frontier:
        r, c = frontier.pop()
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            inside = 0 <= nr < n_rows and 0 <= nc < n_cols
            if inside and (nr, nc) not in region and rows[nr][nc] not in eng.WALL_CHARS:
                region.add((nr, nc))
                frontier.append((nr, nc))
    near = {(r + dr, c + dc) for r, c in region for dr in (-1, 0, 1) for dc in (-1, 0, 1)}
    return {(r, c) for r, c in near if 0 <= r < n_rows and 0 <= c < n_cols and rows[r][c] in eng.COIN_CHARS}


def check_reachable(dynamics: Dynamics, start: Position, horizon: int, budget: int) -> None:
    """Raise ``ValueError`` if no coin is reachable from ``start``. First the flood fill of
    :func:`coins_within_touch`, which proves a walled-off coin unreachable; then a bounded search of the
    decisions, which raises only when it has provably visited every state reachable from the start: a
    large level whose coins the search cannot settle within ``budget`` states is accepted (never
    rejected on a hunch). With jump noise only the flood fill runs: a search draws one outcome per jump,
    so it proves nothing."""
    rows = dynamics.rows
    if not coins_within_touch(rows, start):
        coins = sorted(
            (r, c) for r, line in enumerate(rows) for c, ch in enumerate(line) if ch in eng.COIN_CHARS
        )
        raise ValueError(
            f"level has no coin reachable from start {start}: walls enclose every coin (coins at {coins})"
        )
    if dynamics.jump_noise is not None:
        return
    result = search(dynamics, start, horizon, coin_reached, budget)
    if not coin_reached(result.found) and result.exhausted:
        raise ValueError(
            f"level has no coin reachable from start {start} with sub_actions={dynamics.sub_actions}, "
            f"physics={dynamics.physics!r}, max_engine_steps={dynamics.max_engine_steps} (every reachable "
            "state was searched)"
        )
