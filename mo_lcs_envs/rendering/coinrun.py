"""Drawing for CoinRun: the whole level as an RGB array, a 64x64 agent-centred view, a pygame window.

As for the grid worlds (``rendering/grid.py``), the static part of a level (sky, walls and their
surfaces, crates, lava, spikes, marker badges) is drawn once into a numpy ``uint8`` array and cached;
the coins still in the level are blended in only when one is collected (a second cached array), so a
full-level frame is one array copy plus the agent: a pre-drawn ``uint8`` rectangle (cached per size) written
at its continuous position, rounded to pixels. pygame is imported lazily and only for the marker letters
and the window.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.rendering.grid import import_pygame

__all__ = ["CoinRunRenderer"]

RGB = tuple[int, int, int]

CELL_SIZE = 16  # pixels per cell of the full-level frame
VIEW_CELL_SIZE = 8  # pixels per cell of the 64x64 agent view (8 cells across, as a close-up)
VIEW_SIZE = 64

SKY_COLOUR: RGB = (190, 222, 246)
WALL_COLOUR: RGB = (112, 84, 62)  # A, a, b
SURFACE_COLOUR: RGB = (88, 160, 72)  # the grass strip on top of S cells
SURFACE_FRACTION = 0.3
CRATE_COLOUR: RGB = (205, 150, 75)
CRATE_EDGE_COLOUR: RGB = (140, 92, 40)
LAVA_COLOUR: RGB = (232, 86, 38)
LAVA_TOP_COLOUR: RGB = (250, 190, 60)
SPIKE_COLOUR: RGB = (120, 120, 130)
COIN_COLOURS: dict[str, RGB] = {"1": (250, 205, 40), "2": (200, 200, 215)}  # gold 1, silver 2
COIN_EDGE_COLOUR: RGB = (150, 110, 20)
COIN_RADIUS_FRACTION = 0.34
AGENT_COLOUR: RGB = (214, 39, 40)  # red, as the agents of the grid renderer
AGENT_OUTLINE_COLOUR: RGB = (33, 37, 41)
AGENT_INSET_FRACTION = 0.12  # the drawn body is a little narrower than the collision box
MARKER_BADGE_COLOUR: RGB = (46, 52, 64)
MARKER_TEXT_COLOUR: RGB = (236, 239, 244)
MARKER_BADGE_FRACTION = 0.55  # badge side, as a fraction of the cell, in the cell's top-left corner
VIEW_PAD = VIEW_SIZE // VIEW_CELL_SIZE  # wall cells drawn around the level for the agent view


def _disc(size: int, radius: float, colour: RGB, edge: RGB) -> tuple[np.ndarray, np.ndarray]:
    """(keep, paint) of an outlined disc in a ``size`` square: ``pixel * keep + paint`` draws it."""
    samples = (np.arange(size * 4) + 0.5) / 4 - size / 2
    dist = np.hypot(samples[:, None], samples[None, :])

    def cover(r: float) -> np.ndarray:
        return (dist <= r).reshape(size, 4, size, 4).mean(axis=(1, 3), dtype=np.float32)[..., None]

    outer, inner = cover(radius), cover(max(0.5, radius - max(1.0, size / 12)))
    paint = (outer - inner) * np.asarray(edge, np.float32) + inner * np.asarray(colour, np.float32)
    return 1.0 - outer, paint


def _windows(img: np.ndarray, h: int, w: int, writeable: bool = False) -> np.ndarray:
    """Every ``h x w`` crop of the image(s) ``img`` (``(..., H, W, 3)``, C-contiguous), as a view indexed
    by the crop's ``[..., top, left]`` (the crops overlap: write through it one crop per image at a time)."""
    *lead, height, width, channels = img.shape
    *s_lead, s_row, s_col, s_chan = img.strides
    shape = (*lead, height - h + 1, width - w + 1, h, w, channels)
    strides = (*s_lead, s_row, s_col, s_row, s_col, s_chan)
    windows = np.ndarray(shape, img.dtype, buffer=img, strides=strides)  # the buffer must be img's own
    windows.flags.writeable = writeable
    return windows


class CoinRunRenderer:
    """Renders a CoinRun level and the engine's agent and coins.

    Args:
        rows: the level in the 2018 codes, top row first.
        markers: ``((row, col), letter)`` badges drawn in the top-left corner of their cells.
        cell_size: pixels per cell of ``rgb_array``.
        title: caption of the ``human`` window.
    """

    def __init__(
        self,
        rows: Sequence[str],
        markers: Sequence[tuple[tuple[int, int], str]] = (),
        *,
        cell_size: int = CELL_SIZE,
        title: str = "CoinRun",
    ) -> None:
        if isinstance(cell_size, bool) or not isinstance(cell_size, int) or cell_size < 8:
            raise ValueError(f"cell_size must be an int >= 8, got {cell_size!r}")
        self.rows = tuple(rows)
        self.markers = tuple(markers)
        self.height, self.width = len(self.rows), len(self.rows[0])
        self.cell_size = cell_size
        self.title = title
        self.shape = (self.height * cell_size, self.width * cell_size, 3)
        self._static: np.ndarray | None = None
        self._view_static: np.ndarray | None = None
        self._view_windows: np.ndarray | None = None
        self._coin_pixels = np.zeros((0, 2), dtype=np.intp)
        self._crop_limit = np.zeros(2, dtype=np.intp)
        self._view_coins: dict[int, np.ndarray] = {}
        #: the level's coins ``(row, col, char)``, row by row: the columns of ``agent_views``' ``coins_left``
        self.coins = tuple(
            (r, c, ch)
            for r, line in enumerate(self.rows)
            for c, ch in enumerate(line)
            if ch in eng.COIN_CHARS
        )
        self._sprites: dict[tuple[int, str], tuple[np.ndarray, np.ndarray]] = {}
        self._agent_sprites: dict[int, dict[int, np.ndarray]] = {}  # height -> width -> sprite
        self._agent_rows: dict[float, tuple[int, int, dict[int, np.ndarray]]] = {}
        self._rows_physics: str | None = None
        self._with_coins: np.ndarray | None = None
        self._coins_key: bytes | None = None
        self._inset = AGENT_INSET_FRACTION * cell_size
        self._frame_width = self.shape[1]
        self._window: Any = None
        self._clock: Any = None

    # ------------------------------------------------------------------ public API
    def rgb_array(self, engine: eng.CoinRunEngine) -> np.ndarray:
        """A fresh ``uint8`` frame of the whole level, ``(H * cell_size, W * cell_size, 3)``."""
        # The per-step path. The coins change only when one is collected: the level with its coins drawn
        # is cached, so that a frame is one copy and the agent's rectangle. The agent's geometry is
        # ``_draw_agent``'s with ``pad = 0`` and ``origin = (0, 0)``, the same float arithmetic; its rows
        # are cached per ``y`` (a few dozen heights: standing, jumping), its columns computed.
        coins = engine.coin_state()
        with_coins = self._with_coins
        if with_coins is None or coins != self._coins_key:
            with_coins = self._cache_coins(engine, coins)
        frame = with_coins.copy()
        x, y = engine.corner()
        rows = self._agent_rows.get(y) if engine.physics == self._rows_physics else None
        if rows is None:
            rows = self._cache_agent_rows(engine, y)
        y0, y1, sprites = rows
        size, inset = self.cell_size, self._inset
        x0 = round(x * size + inset)
        x1 = round((x + 1) * size - inset)
        if x0 < 0:
            x0 = 0
        if x1 > self._frame_width:
            x1 = self._frame_width
        if x1 > x0 and y1 > y0:
            sprite = sprites.get(x1 - x0)
            if sprite is None:
                sprite = sprites[x1 - x0] = self._agent_sprite(y1 - y0, x1 - x0)
            frame[y0:y1, x0:x1] = sprite
        return frame

    def _cache_agent_rows(
        self, engine: eng.CoinRunEngine, y: float
    ) -> tuple[int, int, dict[int, np.ndarray]]:
        """The agent's clipped pixel rows ``y0:y1`` at ``y`` and its sprites of that height, by width."""
        if engine.physics != self._rows_physics or len(self._agent_rows) >= 4096:
            self._agent_rows, self._rows_physics = {}, engine.physics
        box_h = float(eng.PROCGEN_HEIGHT) if engine.physics == "procgen" else 1.0
        size = self.cell_size
        y0 = max(round((self.height - y - box_h) * size), 0)
        y1 = min(round((self.height - y) * size), self.shape[0])
        rows = y0, y1, self._agent_sprites.setdefault(y1 - y0, {})
        self._agent_rows[y] = rows
        return rows

    def _cache_coins(self, engine: eng.CoinRunEngine, coins: bytes) -> np.ndarray:
        if self._static is None:
            self._static = self._draw_static(self.rows, self.cell_size, self.markers)
        with_coins = self._static.copy()
        self._draw_coins(with_coins, engine, self.cell_size, 0)
        with_coins.setflags(write=False)
        self._with_coins, self._coins_key = with_coins, coins
        return with_coins

    def agent_view(self, engine: eng.CoinRunEngine) -> np.ndarray:
        """A 64x64x3 ``uint8`` view centred on the agent (8 cells across; outside the level is wall)."""
        size, pad = VIEW_CELL_SIZE, VIEW_PAD
        if self._view_static is None:
            self._view_static = self._draw_view_static()
        x, y = engine.corner()
        cx = (x + 0.5 + pad) * size
        cy = (self.height - y - 0.5 + pad) * size
        left = min(max(round(cx - VIEW_SIZE / 2), 0), self._view_static.shape[1] - VIEW_SIZE)
        top = min(max(round(cy - VIEW_SIZE / 2), 0), self._view_static.shape[0] - VIEW_SIZE)
        big = self._view_static[top : top + VIEW_SIZE, left : left + VIEW_SIZE].copy()
        self._draw_dynamic(big, engine, size, pad, origin=(top, left))
        return big

    def agent_views(
        self, corners: np.ndarray, coins_left: np.ndarray, physics: str = "coinrun2018"
    ) -> np.ndarray:
        """``agent_view`` of ``n`` agents at once, pixel for pixel: a ``(n, 64, 64, 3)`` ``uint8`` array.

        ``corners``: ``(n, 2)`` float64, each agent box's bottom-left corner as ``CoinRunEngine.corner()``
        gives it; ``coins_left``: ``(n, len(self.coins))`` bool, which coins of ``self.coins`` each agent
        still has; ``physics``: the engine's, which sets the box height. The crops are one indexing of the
        cached level image, each coin and each size of the agent's rectangle one indexing of the crops;
        as in ``agent_view``, only the coins whose cell lies wholly inside a crop are drawn, and the
        agent's rectangle is inset and clipped the same way.
        """
        size, pad = VIEW_CELL_SIZE, VIEW_PAD
        if self._view_windows is None:
            if self._view_static is None:
                self._view_static = self._draw_view_static()
            self._view_windows = _windows(self._view_static, VIEW_SIZE, VIEW_SIZE)
            self._crop_limit = np.array(self._view_windows.shape[1::-1]) - 1  # the largest (left, top)
            self._coin_pixels = np.array([((r + pad) * size, (c + pad) * size) for r, c, _ in self.coins])
        edges = self._view_edges(corners, physics)
        corner = np.minimum(np.maximum(edges[:, :2], 0), self._crop_limit)  # the crops' (left, top)
        left, top = corner[:, 0], corner[:, 1]
        views = self._view_windows[top, left]
        if len(self.coins):
            # a coin is drawn where its cell lies wholly inside the crop (a negative offset wraps to a
            # huge unsigned one, so one comparison tests both sides)
            ctop = self._coin_pixels[:, 0] - top[:, None]
            cleft = self._coin_pixels[:, 1] - left[:, None]
            last = VIEW_SIZE - size
            inside = coins_left & (ctop.view(np.uintp) <= last) & (cleft.view(np.uintp) <= last)
            if np.count_nonzero(inside):
                cells = _windows(views, size, size, writeable=True)
                for k in inside.any(axis=0).nonzero()[0].tolist():
                    who = inside[:, k].nonzero()[0]
                    cells[who, ctop[who, k], cleft[who, k]] = self._view_coin(k)
        # the agent's rectangle in each crop, clipped to it: (x0, y0) to (x1, y1)
        low = np.maximum(edges[:, 2:4] - corner, 0)
        high = np.minimum(edges[:, 4:6] - corner, VIEW_SIZE)
        self._draw_agents(views, low, high - low)
        return views

    def _view_edges(self, corners: np.ndarray, physics: str) -> np.ndarray:
        """``agent_view``'s rounded pixel edges in the padded level image, ``(n, 6)``: the crop's left and
        top (before clamping), the agent's left, top, right and bottom. ``agent_view`` computes each as
        ``round((x + a + pad) * size + b)``; for corners of float32 positions every step but the last
        addition of ``b`` (the inset) is exact in double, so the sums can be grouped as ``8 x`` plus one
        offset and then ``b``, the same doubles, in three array operations."""
        size, pad = VIEW_CELL_SIZE, VIEW_PAD
        box_h = float(eng.PROCGEN_HEIGHT) if physics == "procgen" else 1.0
        inset = AGENT_INSET_FRACTION * size
        half = VIEW_SIZE / 2
        offsets = np.array([(0.5 + pad) * size - half, (pad - 0.5) * size - half, pad * size,
                            (pad - box_h) * size, (1 + pad) * size, pad * size])  # fmt: skip
        insets = np.array([0.0, 0.0, inset, 0.0, -inset, 0.0])
        edges = np.empty((len(corners), 6))
        edges[:, 0::2] = corners[:, :1] * size  # x columns: crop left, agent left, agent right
        edges[:, 1::2] = (self.height - corners[:, 1:]) * size  # y columns: crop top, agent top, bottom
        edges += offsets
        edges += insets
        return np.rint(edges).astype(np.intp)

    def _draw_agents(self, views: np.ndarray, corner: np.ndarray, extent: np.ndarray) -> None:
        """``_draw_agent`` on each view: its sprite of ``extent`` (width, height) pixels at ``corner``
        (x0, y0), one indexing per size of rectangle (a few sizes: the sub-pixel positions round two ways)."""
        extent = np.maximum(extent, 0)
        shapes = extent[:, 1] * (VIEW_SIZE + 1) + extent[:, 0]
        first = int(shapes[0])
        if not np.count_nonzero(shapes != first):  # the usual case at small n: one size
            groups: list[tuple[int, Any]] = [(first, slice(None))]
        else:
            groups = [(shape, (shapes == shape).nonzero()[0]) for shape in set(shapes.tolist())]
        for shape, who in groups:
            sh, sw = divmod(shape, VIEW_SIZE + 1)
            if not (sh and sw):
                continue  # clipped away
            sprites = self._agent_sprites.setdefault(sh, {})
            sprite = sprites.get(sw)
            if sprite is None:
                sprite = sprites[sw] = self._agent_sprite(sh, sw)
            every = np.arange(len(views)) if isinstance(who, slice) else who
            _windows(views, sh, sw, writeable=True)[every, corner[who, 1], corner[who, 0]] = sprite

    def _view_coin(self, k: int) -> np.ndarray:
        """Coin ``k`` of ``self.coins`` blended into its cell of the agent view's level image."""
        if k not in self._view_coins:
            r, c, ch = self.coins[k]
            size, pad = VIEW_CELL_SIZE, VIEW_PAD
            assert self._view_static is not None
            patch = self._view_static[
                (r + pad) * size : (r + pad + 1) * size, (c + pad) * size : (c + pad + 1) * size
            ]
            keep, paint = self._sprite(size, ch)
            self._view_coins[k] = (patch * keep + paint + 0.5).astype(np.uint8)
        return self._view_coins[k]

    def _draw_view_static(self) -> np.ndarray:
        """The level padded with walls, drawn at the agent view's scale (markers as badges, no letters)."""
        size, pad = VIEW_CELL_SIZE, VIEW_PAD
        padded = ["A" * (self.width + 2 * pad)] * pad
        padded += ["A" * pad + line + "A" * pad for line in self.rows]
        padded += ["A" * (self.width + 2 * pad)] * pad
        shifted = tuple(((r + pad, c + pad), ch) for (r, c), ch in self.markers)
        return self._draw_static(tuple(padded), size, shifted, letters=False)

    def human(self, engine: eng.CoinRunEngine, fps: int) -> None:
        frame = self.rgb_array(engine)
        pygame = import_pygame()
        scale = 3
        if self._window is None or not pygame.display.get_init() or pygame.display.get_surface() is None:
            pygame.display.init()
            pygame.display.set_caption(self.title)
            self._window = pygame.display.set_mode((self.shape[1] * scale, self.shape[0] * scale))
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(frame.swapaxes(0, 1))
        pygame.transform.scale(surface, self._window.get_size(), self._window)
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(fps)

    def close(self) -> None:
        if self._window is None:
            return
        import_pygame().display.quit()
        self._window = None
        self._clock = None

    # ------------------------------------------------------------------ drawing
    def _sprite(self, size: int, kind: str) -> tuple[np.ndarray, np.ndarray]:
        key = (size, kind)
        if key not in self._sprites:
            self._sprites[key] = _disc(
                size, COIN_RADIUS_FRACTION * size, COIN_COLOURS[kind], COIN_EDGE_COLOUR
            )
        return self._sprites[key]

    def _agent_sprite(self, h: int, w: int) -> np.ndarray:
        """The agent's ``h x w`` rectangle: outlined, filled (no fill when it is too thin for one)."""
        sprite = np.empty((h, w, 3), dtype=np.uint8)
        sprite[...] = AGENT_OUTLINE_COLOUR
        if w > 2 and h > 2:
            sprite[1:-1, 1:-1] = AGENT_COLOUR
        sprite.setflags(write=False)
        return sprite

    def _draw_dynamic(
        self,
        frame: np.ndarray,
        engine: eng.CoinRunEngine,
        size: int,
        pad: int,
        origin: tuple[int, int] = (0, 0),
    ) -> None:
        self._draw_coins(frame, engine, size, pad, origin)
        self._draw_agent(frame, engine, size, pad, origin)

    def _draw_coins(
        self,
        frame: np.ndarray,
        engine: eng.CoinRunEngine,
        size: int,
        pad: int,
        origin: tuple[int, int] = (0, 0),
    ) -> None:
        top0, left0 = origin
        fh, fw = frame.shape[:2]
        for r, c, ch in engine.coins_left():
            top, left = (r + pad) * size - top0, (c + pad) * size - left0
            if top < 0 or left < 0 or top + size > fh or left + size > fw:
                continue
            keep, paint = self._sprite(size, ch)
            patch = frame[top : top + size, left : left + size]
            patch[...] = (patch * keep + paint + 0.5).astype(np.uint8)

    def _draw_agent(
        self,
        frame: np.ndarray,
        engine: eng.CoinRunEngine,
        size: int,
        pad: int,
        origin: tuple[int, int] = (0, 0),
    ) -> None:
        """The agent: its collision box, slightly inset, outlined."""
        top0, left0 = origin
        fh, fw = frame.shape[:2]
        x, y = engine.corner()
        box_h = float(eng.PROCGEN_HEIGHT) if engine.physics == "procgen" else 1.0
        inset = AGENT_INSET_FRACTION * size
        x0 = round((x + pad) * size + inset) - left0
        x1 = round((x + 1 + pad) * size - inset) - left0
        y0 = round((self.height - y - box_h + pad) * size) - top0
        y1 = round((self.height - y + pad) * size) - top0
        x0, x1, y0, y1 = max(x0, 0), min(x1, fw), max(y0, 0), min(y1, fh)
        if x1 > x0 and y1 > y0:
            sprites = self._agent_sprites.setdefault(y1 - y0, {})
            sprite = sprites.get(x1 - x0)
            if sprite is None:
                sprite = sprites[x1 - x0] = self._agent_sprite(y1 - y0, x1 - x0)
            frame[y0:y1, x0:x1] = sprite

    def _draw_static(
        self,
        rows: tuple[str, ...],
        size: int,
        markers: Sequence[tuple[tuple[int, int], str]],
        letters: bool = True,
    ) -> np.ndarray:
        h, w = len(rows), len(rows[0])
        img = np.empty((h * size, w * size, 3), dtype=np.uint8)
        img[...] = SKY_COLOUR
        strip = max(1, round(SURFACE_FRACTION * size))
        edge = max(1, size // 8)
        for r, line in enumerate(rows):
            for c, ch in enumerate(line):
                cell = img[r * size : (r + 1) * size, c * size : (c + 1) * size]
                if ch in eng.WALL_CHARS:
                    cell[...] = WALL_COLOUR
                    if ch == "S":
                        cell[:strip] = SURFACE_COLOUR
                elif ch in eng.CRATE_CHARS:
                    cell[...] = CRATE_EDGE_COLOUR
                    cell[edge:-edge, edge:-edge] = CRATE_COLOUR
                    diag = np.arange(size)
                    cell[diag, diag] = CRATE_EDGE_COLOUR  # the crossed planks of a crate
                    cell[diag, size - 1 - diag] = CRATE_EDGE_COLOUR
                elif ch in "^|":
                    cell[...] = LAVA_COLOUR
                    if ch == "^":
                        cell[:strip] = LAVA_TOP_COLOUR
                elif ch == "P":
                    for i in range(size // 2):  # a triangle of spikes
                        cell[size - 1 - i, i : size - i] = SPIKE_COLOUR
        badge = max(4, round(MARKER_BADGE_FRACTION * size))
        if markers:
            texts = self._letters(badge) if letters else {}
            for (r, c), letter in markers:
                top, left = r * size, c * size
                img[top : top + badge, left : left + badge] = MARKER_BADGE_COLOUR
                if letter in texts:
                    mask = texts[letter]
                    region = img[top : top + badge, left : left + badge]
                    region[mask] = MARKER_TEXT_COLOUR
        img.setflags(write=False)  # the cache is read-only: frames are copies
        return img

    def _letters(self, badge: int) -> dict[str, np.ndarray]:
        """Boolean masks of the marker letters in a ``badge`` square (pygame's default font)."""
        pygame = import_pygame()
        pygame.font.init()
        font = pygame.font.Font(None, max(8, round(badge * 1.2)))
        out = {}
        for letter in {m for _, m in self.markers}:
            text = font.render(letter, True, (255, 255, 255), (0, 0, 0))
            alpha = pygame.surfarray.array3d(text).swapaxes(0, 1)[..., 0] > 127
            mask = np.zeros((badge, badge), dtype=bool)
            th, tw = min(alpha.shape[0], badge), min(alpha.shape[1], badge)
            top, left = (badge - th) // 2, (badge - tw) // 2
            mask[top : top + th, left : left + tw] = alpha[:th, :tw]
            out[letter] = mask
        return out
