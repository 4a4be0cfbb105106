"""One renderer for every grid world of the suite (and, later, a multi-agent grid world).

The static part of a map (floor, walls, marker walls, sea-floor rock, treasure cells with their values)
never changes during an episode, so it is drawn once with pygame into a numpy ``uint8`` array and cached.
Every frame then costs one array copy plus a few small numpy blends for the agents, using a precomputed
anti-aliased disc: no pygame call happens per frame, which keeps ``rgb_array`` cheap enough to record
videos of long rollouts.

pygame is imported lazily inside the methods, so importing this module (and constructing a renderer)
never touches pygame, and ``rgb_array`` / ``ansi`` work headless: only ``pygame.Surface`` and
``pygame.font`` are used for the static layer, neither needs a display.
"""

from __future__ import annotations

import operator
import os
from collections.abc import Mapping, Sequence
from types import ModuleType
from typing import Any

import numpy as np

from mo_lcs_envs.core.cells import Cell

__all__ = ["GridRenderer"]

RGB = tuple[int, int, int]

# --- Layout characters (the maps' legend): the grid core's, so the two cannot drift apart ------------
OPEN, WALL, MARKER, ROCK = Cell.OPEN, Cell.WALL, Cell.MARKER, Cell.ROCK
FINAL_CHARS = frozenset(Cell.FINALS)
LAYOUT_CHARS = frozenset(Cell.ALL)

# --- Palette: one calm palette for all grid maps (Nord-like tones) ----------------------------------
OPEN_COLOUR: RGB = (244, 241, 234)
WALL_COLOUR: RGB = (59, 66, 82)
MARKER_COLOUR: RGB = (94, 129, 172)
MARKER_TEXT_COLOUR: RGB = (236, 239, 244)
ROCK_COLOUR: RGB = (166, 138, 108)
ROCK_PEBBLE_COLOUR: RGB = (138, 112, 86)
FINAL_COLOURS: Mapping[str, RGB] = {
    "F": (235, 203, 139),
    "G": (163, 190, 140),
    "H": (196, 160, 190),
}
VALUE_TEXT_COLOUR: RGB = (46, 52, 64)
# The treasure frame is the cell colour darkened by this factor, so it matches any final colour.
FINAL_BORDER_SHADE = 0.78

# Agent k is drawn in AGENT_COLOURS[k]: agent 0 is red, as in the thesis figures; the others are the
# Tableau-10 hues that stay distinguishable from each other and from every cell colour above.
AGENT_COLOURS: Mapping[str, RGB] = {
    "red": (214, 39, 40),
    "blue": (31, 119, 180),
    "green": (44, 160, 44),
    "purple": (148, 103, 189),
    "orange": (255, 127, 14),
    "cyan": (23, 190, 207),
    "pink": (227, 119, 194),
    "olive": (188, 189, 34),
}
AGENT_OUTLINE_COLOUR: RGB = (33, 37, 41)
# ANSI symbol of agent k: "@" for the first agent, then its index.
AGENT_SYMBOLS = "@1234567"
MAX_AGENTS = len(AGENT_COLOURS)

# --- Sizes, as fractions of the cell size so that any cell_size looks the same ----------------------
MIN_CELL_SIZE = 8
# Grid lines darken whatever lies under them by this factor rather than having one colour: visible on
# the light floor, yet they do not cut dark wall blocks into bright tiles.
GRID_LINE_SHADE = 0.86
AGENT_RADIUS_FRACTION = 0.32
AGENT_OUTLINE_FRACTION = 0.06
# Sub-pixel samples per axis when computing the disc coverage: enough for smooth edges at 48 px.
AGENT_SUPERSAMPLE = 4
FINAL_BORDER_FRACTION = 0.06
# The value font starts at this fraction of the cell and shrinks until the widest label fits, so that
# DST's "3000" (and 5-character labels such as "-23.7") fit in one cell.
VALUE_FONT_FRACTION = 0.52
VALUE_TEXT_WIDTH_FRACTION = 0.84
MIN_FONT_SIZE = 8
MARKER_FONT_FRACTION = 0.42
# Pebbles of a rock cell: (centre x, centre y, width, height) as fractions of the cell.
ROCK_PEBBLES: tuple[tuple[float, float, float, float], ...] = (
    (0.30, 0.34, 0.34, 0.22),
    (0.68, 0.58, 0.38, 0.24),
    (0.32, 0.76, 0.26, 0.16),
)
# Integer-valued treasures are written in full up to this magnitude, then in 3 significant digits.
MAX_FULL_INTEGER = 100_000


def format_value(value: float) -> str:
    """Compact label of a treasure value: ``3000``, ``0.7``, ``23.7``, ``1.5e6``."""
    value = float(value)
    if value.is_integer() and abs(value) < MAX_FULL_INTEGER:
        return str(int(value))
    mantissa, _, exponent = f"{value:.3g}".partition("e")
    # "1.5e+06" -> "1.5e6": two characters fewer in a cell that holds about five.
    return f"{mantissa}e{int(exponent)}" if exponent else mantissa


def import_pygame() -> ModuleType:
    """pygame, imported on first use (every renderer here; the envs never import it themselves)."""
    # The banner pygame prints on import would pollute the stdout of scripts using ansi/rgb renders.
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    return pygame


def _shade(colour: RGB, factor: float) -> RGB:
    r, g, b = (round(channel * factor) for channel in colour)
    return (r, g, b)


class GridRenderer:
    """Draws a character grid map with its agents as an RGB array, a text grid or a pygame window.

    Args:
        layout: the map, one string per row (row 0 on top), every row the same length. Characters:
            ``T`` wall, ``.`` open, ``F``/``G``/``H`` final cells, ``N`` marker wall, ``#`` rock.
        final_values: treasure value of every final cell, keyed by ``(row, col)``; written in the cell.
        cell_size: side of a cell in pixels.
        title: caption of the ``human`` window.

    Agents are given per call as a sequence of ``(row, col)`` cells; agent 0 is red, agent ``k`` takes
    ``list(AGENT_COLOURS)[k]`` (at most ``MAX_AGENTS``). Later agents are drawn over earlier ones
    when they share a cell. The renderer holds no pygame object until a method needs one; ``close`` is
    idempotent.
    """

    def __init__(
        self,
        layout: Sequence[str],
        final_values: Mapping[tuple[int, int], float],
        *,
        cell_size: int = 48,
        title: str = "mo-lcs-envs",
    ) -> None:
        self.layout = _validate_layout(layout)
        self.rows = len(self.layout)
        self.cols = len(self.layout[0])
        self.final_values = _validate_final_values(self.layout, final_values)
        if isinstance(cell_size, bool) or not isinstance(cell_size, int) or cell_size < MIN_CELL_SIZE:
            raise ValueError(f"cell_size must be an int >= {MIN_CELL_SIZE}, got {cell_size!r}")
        self.cell_size = cell_size
        self.title = str(title)
        self.shape = (self.rows * cell_size, self.cols * cell_size, 3)
        # Built on first use: the static layer needs pygame, the sprites are cheap but only needed then.
        self._static: np.ndarray | None = None
        self._sprites: list[tuple[np.ndarray, np.ndarray]] | None = None
        self._sprite_offset = 0
        self._window: Any = None
        self._clock: Any = None

    # --- public API -------------------------------------------------------------------------------
    def rgb_array(self, agents: Sequence[tuple[int, int]]) -> np.ndarray:
        """A fresh ``uint8`` array of shape ``(rows * cell_size, cols * cell_size, 3)``."""
        cells = self._validate_agents(agents)
        if self._static is None:
            self._static = self._draw_static()
        if self._sprites is None:
            self._sprites = self._make_sprites()
        frame = self._static.copy()
        size, offset = self.cell_size, self._sprite_offset
        for index, (row, col) in enumerate(cells):
            keep, paint = self._sprites[index]
            top, left = row * size + offset, col * size + offset
            patch = frame[top : top + keep.shape[0], left : left + keep.shape[1]]
            # Alpha blend with the precomputed coverage; + 0.5 rounds instead of truncating.
            patch[...] = (patch * keep + paint + 0.5).astype(np.uint8)
        return frame

    def ansi(self, agents: Sequence[tuple[int, int]]) -> str:
        """The layout as text, agent 0 as ``@`` and agent ``k > 0`` as the digit ``k``."""
        cells = self._validate_agents(agents)
        grid = [list(row) for row in self.layout]
        for index, (row, col) in enumerate(cells):
            grid[row][col] = AGENT_SYMBOLS[index]
        return "\n".join("".join(row) for row in grid)

    def human(self, agents: Sequence[tuple[int, int]], fps: int) -> None:
        """Shows the frame in a pygame window (opened on first call) and waits to keep ``fps``."""
        if isinstance(fps, bool) or not isinstance(fps, int) or fps <= 0:
            raise ValueError(f"fps must be a positive int, got {fps!r}")
        frame = self.rgb_array(agents)
        pygame = import_pygame()
        # Another renderer's close() may have shut the (process-wide) display down: reopen then.
        if self._window is None or not pygame.display.get_init() or pygame.display.get_surface() is None:
            pygame.display.init()
            pygame.display.set_caption(self.title)
            self._window = pygame.display.set_mode((self.shape[1], self.shape[0]))
            self._clock = pygame.time.Clock()
        # surfarray indexes (x, y), numpy frames (row, col).
        pygame.surfarray.blit_array(self._window, frame.swapaxes(0, 1))
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(fps)

    def render(self, mode: str, agents: Sequence[tuple[int, int]], fps: int) -> np.ndarray | str | None:
        """A Gymnasium ``render()`` for ``mode``: an rgb frame, an ansi string, or a window frame (None)."""
        if mode == "rgb_array":
            return self.rgb_array(agents)
        if mode == "ansi":
            return self.ansi(agents)
        if mode == "human":
            self.human(agents, fps)
            return None
        raise ValueError(f"render mode must be 'rgb_array', 'ansi' or 'human', got {mode!r}")

    def close(self) -> None:
        """Closes the window if one was opened; safe to call any number of times."""
        if self._window is None:
            return
        pygame = import_pygame()
        pygame.display.quit()
        self._window = None
        self._clock = None

    # --- validation -------------------------------------------------------------------------------
    def _validate_agents(self, agents: Sequence[tuple[int, int]]) -> list[tuple[int, int]]:
        cells = []
        for agent in agents:
            try:
                row, col = (operator.index(x) for x in agent)
            except (TypeError, ValueError) as error:
                raise ValueError(f"agents must be (row, col) pairs of ints, got {agent!r}") from error
            if not (0 <= row < self.rows and 0 <= col < self.cols):
                raise ValueError(
                    f"agent cell {(row, col)} is outside the {self.rows}x{self.cols} grid "
                    f"(rows 0..{self.rows - 1}, cols 0..{self.cols - 1})"
                )
            cells.append((row, col))
        if len(cells) > MAX_AGENTS:
            raise ValueError(f"at most {MAX_AGENTS} agents can be drawn, got {len(cells)}")
        return cells

    # --- drawing, once per renderer ---------------------------------------------------------------
    def _draw_static(self) -> np.ndarray:
        pygame = import_pygame()
        pygame.font.init()
        size = self.cell_size
        surface = pygame.Surface((self.shape[1], self.shape[0]))
        surface.fill(OPEN_COLOUR)
        value_font = pygame.font.Font(None, self._value_font_size(pygame))
        marker_font = pygame.font.Font(None, max(MIN_FONT_SIZE, round(size * MARKER_FONT_FRACTION)))
        border = max(1, round(size * FINAL_BORDER_FRACTION))
        for row, line in enumerate(self.layout):
            for col, char in enumerate(line):
                rect = pygame.Rect(col * size, row * size, size, size)
                if char == WALL:
                    surface.fill(WALL_COLOUR, rect)
                elif char == MARKER:
                    surface.fill(MARKER_COLOUR, rect)
                    _blit_centred(surface, marker_font.render(MARKER, True, MARKER_TEXT_COLOUR), rect)
                elif char == ROCK:
                    surface.fill(ROCK_COLOUR, rect)
                    for cx, cy, w, h in ROCK_PEBBLES:
                        pebble = pygame.Rect(0, 0, round(w * size), round(h * size))
                        pebble.center = (rect.x + round(cx * size), rect.y + round(cy * size))
                        pygame.draw.ellipse(surface, ROCK_PEBBLE_COLOUR, pebble)
                elif char in FINAL_CHARS:
                    colour = FINAL_COLOURS[char]
                    surface.fill(_shade(colour, FINAL_BORDER_SHADE), rect)
                    surface.fill(colour, rect.inflate(-2 * border, -2 * border))
                    label = format_value(self.final_values[(row, col)])
                    _blit_centred(surface, value_font.render(label, True, VALUE_TEXT_COLOUR), rect)
        pixels = pygame.surfarray.array3d(surface).swapaxes(0, 1).astype(np.float32)
        # One-pixel lines on every cell boundary, the outer frame included (last row and column).
        height, width = self.shape[:2]
        line_rows = np.union1d(np.arange(0, height, size), [height - 1])
        line_cols = np.union1d(np.arange(0, width, size), [width - 1])
        on_line = np.zeros((height, width), dtype=bool)
        on_line[line_rows, :] = True
        on_line[:, line_cols] = True  # a mask, so that crossings are not darkened twice
        pixels[on_line] *= GRID_LINE_SHADE
        static = np.ascontiguousarray(np.rint(pixels), dtype=np.uint8)
        # Read-only, so that no caller can corrupt the cache through an aliasing bug.
        static.setflags(write=False)
        return static

    def _value_font_size(self, pygame: ModuleType) -> int:
        """Largest font size (up to the cell fraction) at which every value label fits its cell."""
        labels = [format_value(value) for value in self.final_values.values()]
        font_size = max(MIN_FONT_SIZE, round(self.cell_size * VALUE_FONT_FRACTION))
        max_width = self.cell_size * VALUE_TEXT_WIDTH_FRACTION
        while labels and font_size > MIN_FONT_SIZE:
            font = pygame.font.Font(None, font_size)
            if max(font.size(label)[0] for label in labels) <= max_width:
                break
            font_size -= 1
        return font_size

    def _make_sprites(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per agent colour: (keep, paint) so that ``pixel * keep + paint`` draws the outlined disc."""
        size = self.cell_size
        outer = AGENT_RADIUS_FRACTION * size
        inner = outer - max(1.0, AGENT_OUTLINE_FRACTION * size)
        # Only the disc's bounding box is blended each frame.
        offset = max(0, int(np.floor(size / 2 - outer)))
        span = size - 2 * offset
        samples = (np.arange(span * AGENT_SUPERSAMPLE) + 0.5) / AGENT_SUPERSAMPLE + offset - size / 2
        dist = np.hypot(samples[:, None], samples[None, :])

        def coverage(radius: float) -> np.ndarray:
            hits = (dist <= radius).reshape(span, AGENT_SUPERSAMPLE, span, AGENT_SUPERSAMPLE)
            return hits.mean(axis=(1, 3), dtype=np.float32)[..., None]

        cover_outer, cover_inner = coverage(outer), coverage(inner)
        keep = 1.0 - cover_outer
        outline = (cover_outer - cover_inner) * np.asarray(AGENT_OUTLINE_COLOUR, dtype=np.float32)
        self._sprite_offset = offset
        return [
            (keep, outline + cover_inner * np.asarray(rgb, dtype=np.float32))
            for rgb in AGENT_COLOURS.values()
        ]


def _blit_centred(surface: Any, text: Any, rect: Any) -> None:
    surface.blit(text, text.get_rect(center=rect.center))


def _validate_layout(layout: Sequence[str]) -> tuple[str, ...]:
    # A bare string is a Sequence[str] too, but would silently render as a one-column map.
    if isinstance(layout, str) or not isinstance(layout, Sequence):
        raise ValueError(f"layout must be a sequence of row strings, got {type(layout).__name__}")
    rows = tuple(layout)
    if not rows or not all(isinstance(row, str) for row in rows) or not rows[0]:
        raise ValueError("layout must be a non-empty sequence of non-empty row strings")
    widths = {len(row) for row in rows}
    if len(widths) != 1:
        raise ValueError(f"layout is ragged: row lengths {[len(row) for row in rows]} differ")
    unknown = set("".join(rows)) - LAYOUT_CHARS
    if unknown:
        raise ValueError(
            f"layout has unknown characters {sorted(unknown)}; accepted are {sorted(LAYOUT_CHARS)}"
        )
    return rows


def _validate_final_values(
    layout: tuple[str, ...], final_values: Mapping[tuple[int, int], float]
) -> dict[tuple[int, int], float]:
    finals = {
        (row, col) for row, line in enumerate(layout) for col, char in enumerate(line) if char in FINAL_CHARS
    }
    given = {(int(row), int(col)): float(value) for (row, col), value in final_values.items()}
    if set(given) != finals:
        missing, extra = sorted(finals - set(given)), sorted(set(given) - finals)
        raise ValueError(
            "final_values must have exactly one value per final cell (F/G/H) of the layout; "
            f"missing {missing}, not final cells {extra}"
        )
    return given
