"""The three observation encoders of the grid worlds (``obs_mode``, thesis §3, §4.5.1), and the one bit
packer of every ``"neighbors"`` view (grid worlds and CoinRun): each code in a fixed number of bits, most
significant first.

Every encoder is evaluated once per cell when an env is built; ``step`` only looks the result up.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium import spaces

from mo_lcs_envs.core.cells import OUTSIDE, PERCEIVED, SYMBOL_CODES

OBS_MODES = ("neighbors", "position", "index")

# The 8 neighbors read top-to-bottom, left-to-right: NW, N, NE, W, E, SW, S, SE (thesis §3, §4.5.1).
NEIGHBOR_OFFSETS: tuple[tuple[int, int], ...] = (
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
)


def check_obs_mode(obs_mode: str) -> str:
    if obs_mode not in OBS_MODES:
        raise ValueError(f"obs_mode must be one of {OBS_MODES}, got {obs_mode!r}")
    return obs_mode


def neighbor_chars(layout: Sequence[str], cell: tuple[int, int]) -> str:
    """The 8 perceived chars around ``cell``; cells outside the map read as wall."""
    rows, cols = len(layout), len(layout[0])
    row, col = cell
    chars = []
    for dr, dc in NEIGHBOR_OFFSETS:
        r, c = row + dr, col + dc
        chars.append(PERCEIVED[layout[r][c]] if 0 <= r < rows and 0 <= c < cols else OUTSIDE)
    return "".join(chars)


def code_bits(largest: int) -> int:
    """The fewest bits (at least 1) that hold every code up to ``largest``."""
    return max(1, int(largest).bit_length())


def bits_per_cell(layout: Sequence[str]) -> int:
    """The fewest bits covering the largest code present in the map (2 for the mazes)."""
    return code_bits(max(SYMBOL_CODES[PERCEIVED[c]] for row in layout for c in row))


def pack_codes(codes: Sequence[int], bits: int) -> np.ndarray:
    """Concatenate each code in ``bits`` bits, most significant bit first, as ``int8``."""
    out = np.zeros(len(codes) * bits, dtype=np.int8)
    for i, code in enumerate(codes):
        for b in range(bits):
            out[i * bits + b] = (code >> (bits - 1 - b)) & 1
    return out


def encode_neighbors(chars: str, bits: int) -> np.ndarray:
    """The grid-world codes of ``chars``, packed by :func:`pack_codes`."""
    return pack_codes([SYMBOL_CODES[char] for char in chars], bits)


def observation_space(obs_mode: str, shape: tuple[int, int], bits: int) -> spaces.Space:
    rows, cols = shape
    if obs_mode == "neighbors":
        return spaces.MultiBinary(len(NEIGHBOR_OFFSETS) * bits)
    if obs_mode == "position":
        return spaces.MultiDiscrete([rows, cols])
    return spaces.Discrete(rows * cols)


def encode(obs_mode: str, layout: Sequence[str], cell: tuple[int, int], bits: int) -> np.ndarray | int:
    """The observation of ``cell`` under ``obs_mode``."""
    if obs_mode == "neighbors":
        return encode_neighbors(neighbor_chars(layout, cell), bits)
    if obs_mode == "position":
        return np.array(cell, dtype=np.int64)
    return cell[0] * len(layout[0]) + cell[1]
