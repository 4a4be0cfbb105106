"""The cell symbols of every grid map and the fixed observation codes of the grid family."""

from __future__ import annotations

from types import MappingProxyType


class Cell:
    """The characters a grid-world layout is drawn with."""

    OPEN = "."
    WALL = "T"
    MARKER = "N"  # a wall with its own symbol, used to break aliasing (DSTC)
    ROCK = "#"  # Deep Sea Treasure's sea floor: impassable, reads as a wall
    FINALS = ("F", "G", "H")  # treasure cells, in the order their values are given

    PASSABLE = (OPEN, *FINALS)
    BLOCKED = (WALL, MARKER, ROCK)
    ALL = (*PASSABLE, *BLOCKED)


# "neighbors" codes, fixed for the whole grid family so that two maps stay comparable for generalisation.
SYMBOL_CODES = MappingProxyType({".": 0, "T": 1, "F": 2, "G": 3, "H": 4, "N": 5})

# What an agent perceives of each layout char (rock reads as wall; cells off the map too).
PERCEIVED = MappingProxyType({c: (Cell.WALL if c == Cell.ROCK else c) for c in Cell.ALL})
OUTSIDE = Cell.WALL
