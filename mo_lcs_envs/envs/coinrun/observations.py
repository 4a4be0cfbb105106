"""What a CoinRun agent sees (``obs_mode``): the 8-neighbor view of the thesis (§5.3.1-§5.3.2), its
Markov extension, the codes, the engine state and the spaces of each mode.

``"neighbors"`` reads the 8 cells around the agent's cell (the thesis' floored cell, ``engine.cell()``)
in the level as marked (thesis §5.3.2), outside the level reading ``A``, each char as a fixed CoinRun
code in ``bits`` bits (``mo_lcs_envs.core.observations.pack_codes``). ``"neighbors_markov"``, an
extension beyond the thesis, appends ``View.markov_bits`` bits of what that view hides (``View.hidden_bits``):
where the box sits inside its cell, whether it rises and, where coins do not all end the episode, how
many have been collected. ``"rgb"`` and ``"rgb_chw"`` are drawn by the env's renderer; this module
gives their spaces.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from gymnasium import spaces

from mo_lcs_envs.core.observations import NEIGHBOR_OFFSETS, code_bits, pack_codes
from mo_lcs_envs.envs.coinrun import engine as eng

Position = tuple[int, int]

OBS_MODES = ("neighbors", "neighbors_markov", "chars", "state", "rgb", "rgb_chw")
#: ``"neighbors_markov"`` reads the box corner's offset inside its cell along x in ``2**OFFSET_BITS``
#: parts. With the rising bit and the count of optional coins collected, these are the fewest extra
#: bits, of the quantisations of offset, velocity signs and coins that
#: ``benchmarks/bench_coinrun_aliasing.py`` tries, after which the aliasing census (``census.py``) finds
#: in no CoinRun id two states on or next to the optimal routes that share an observation but need
#: different actions (``docs/coinrun.md``).
OFFSET_BITS = 3
#: The modes whose observations are functions of the engine state alone (no renderer).
STATE_MODES = ("neighbors", "neighbors_markov", "chars", "state")
RGB_VIEW = 64

# The fixed "neighbors" code table of the whole CoinRun family, so train/test pairs share it.
SYMBOL_CODES: Mapping[str, int] = {
    ch: i
    for i, ch in enumerate((".", "A", "S", "%", "$", "1", "T", "N", "2", "#", "&", "^", "|", "P", "a", "b"))
}


def check_obs_mode(obs_mode: str) -> str:
    if obs_mode not in OBS_MODES:
        raise ValueError(f"obs_mode must be one of {OBS_MODES}, got {obs_mode!r}")
    return obs_mode


class View:
    """The neighbor view of one level: the level as marked, its coins and its code width.

    ``view`` is the level with the markers overlaid (top row first), ``marked`` the marker cells (a coin
    under a marker keeps reading as the marker), ``coin_cells`` the level's coins."""

    #: The modes whose observation depends only on the agent's cell and the coins left.
    cached_modes = ("neighbors", "chars")

    def __init__(
        self,
        view: Sequence[str],
        marked: set[Position],
        coin_cells: Mapping[Position, str],
        goal: Position | None,
    ) -> None:
        self.rows = tuple(view)
        self.n_rows, self.n_cols = len(self.rows), len(self.rows[0])
        self.marked = frozenset(marked)
        self.coin_cells = dict(coin_cells)
        self.bits = code_bits(max(SYMBOL_CODES[ch] for line in (*self.rows, eng.OUTSIDE) for ch in line))
        #: The coins that do not end the episode (every coin but the goal, if there is one), row by row.
        self.optional_coins = tuple(sorted(c for c in self.coin_cells if goal is not None and c != goal))
        #: Bits of the optional coins collected (``"neighbors_markov"``): 0 where every coin ends the episode.
        self.coin_bits = code_bits(len(self.optional_coins)) if self.optional_coins else 0
        #: The bits ``"neighbors_markov"`` appends to the ``"neighbors"`` view.
        self.markov_bits = OFFSET_BITS + 1 + self.coin_bits

    def neighbors(self, engine: eng.CoinRunEngine, cell: Position) -> str:
        """The 8 chars around ``cell`` (NW, N, NE, W, E, SW, S, SE), a collected coin reading as sky."""
        row, col = cell
        chars = []
        for dr, dc in NEIGHBOR_OFFSETS:
            r, c = row + dr, col + dc
            if not (0 <= r < self.n_rows and 0 <= c < self.n_cols):
                chars.append(eng.OUTSIDE)
                continue
            ch = self.rows[r][c]
            if (r, c) in self.coin_cells and (r, c) not in self.marked and not engine.coin_present(r, c):
                ch = eng.SKY  # a collected coin is gone
            chars.append(ch)
        return "".join(chars)

    def codes(self, engine: eng.CoinRunEngine) -> list[int]:
        """The codes of the 8 chars around the agent's cell."""
        return [SYMBOL_CODES[ch] for ch in self.neighbors(engine, engine.cell())]

    def space(self, obs_mode: str, level_shape: tuple[int, int]) -> spaces.Space:
        """The observation space of ``obs_mode`` on this level (``level_shape`` = rows, columns)."""
        n = len(NEIGHBOR_OFFSETS)
        if obs_mode == "neighbors":
            return spaces.MultiBinary(n * self.bits)
        if obs_mode == "neighbors_markov":
            return spaces.MultiBinary(n * self.bits + self.markov_bits)
        if obs_mode == "chars":
            return spaces.MultiDiscrete([len(SYMBOL_CODES)] * n)
        if obs_mode == "state":
            n_rows, n_cols = level_shape
            limit = max(eng.MAX_JUMP, eng.MAX_SPEED)
            return spaces.Box(
                low=np.array([0.0, 0.0, -eng.MAX_SPEED, -eng.MAX_JUMP], dtype=np.float32),
                high=np.array([n_cols, n_rows, eng.MAX_SPEED, limit], dtype=np.float32),
                dtype=np.float32,
            )
        shape = (3, RGB_VIEW, RGB_VIEW) if obs_mode == "rgb_chw" else (RGB_VIEW, RGB_VIEW, 3)
        return spaces.Box(0, 255, shape, dtype=np.uint8)

    def observe(self, engine: eng.CoinRunEngine, obs_mode: str) -> np.ndarray:
        """The observation of ``engine``'s state under one of :data:`STATE_MODES`."""
        if obs_mode == "state":
            return np.array([engine.x, engine.y, engine.vx, engine.vy], dtype=np.float32)
        codes = self.codes(engine)
        if obs_mode == "chars":
            return np.array(codes, dtype=np.int64)
        packed = pack_codes(codes, self.bits)
        if obs_mode == "neighbors":
            return packed
        return np.concatenate([packed, self.hidden_bits(engine)])

    def hidden_bits(self, engine: eng.CoinRunEngine) -> np.ndarray:
        """The ``markov_bits`` of ``"neighbors_markov"``, most significant first: the part of the cell,
        in ``2**OFFSET_BITS`` equal parts along x, that the box's bottom-left corner lies in; 1 if the
        agent rises (``vy > 0``); and in a level whose coins do not all end the episode, how many of its
        optional coins have been collected, in ``coin_bits`` bits."""
        x, _ = engine.corner()
        part = int((x - math.floor(x)) * (1 << OFFSET_BITS))
        codes = [part, int(engine.vy > 0)]
        widths = [OFFSET_BITS, 1]
        if self.coin_bits:
            codes.append(sum(not engine.coin_present(r, c) for r, c in self.optional_coins))
            widths.append(self.coin_bits)
        return np.concatenate([pack_codes([code], width) for code, width in zip(codes, widths, strict=True)])
