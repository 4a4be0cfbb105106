"""The shared grid renderer and the GIF/PNG writers, all headless."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mo_lcs_envs.rendering import GridRenderer, save_gif, save_png
from mo_lcs_envs.rendering.grid import (
    AGENT_COLOURS,
    MAX_AGENTS,
    ROCK_COLOUR,
    WALL_COLOUR,
    format_value,
)

CELL = 48

DST_LAYOUT = (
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
DST_TREASURES = dict(
    zip(
        [(1, 0), (2, 1), (3, 2), (4, 3), (4, 4), (4, 5), (7, 6), (7, 7), (9, 8), (10, 9)],
        [20, 100, 130, 200, 320, 400, 800, 1200, 2000, 3000],
        strict=True,
    )
)
MAZE4_LAYOUT = (
    "TTTTTTTT",
    "T..T..FT",
    "TT..T..T",
    "TT.T..TT",
    "T......T",
    "TT.T...T",
    "TG...T.T",
    "TTTTTTTT",
)
MAZE4_FINALS = {(1, 6): 30.0, (6, 1): 100.0}
# A tiny map with one cell of every kind, for colour comparisons.
MIXED_LAYOUT = ("TTTTT", "T.N#T", "TF.GT", "TTTTT")
MIXED_FINALS = {(2, 1): 1.0, (2, 3): 10.0}


@pytest.fixture
def dst() -> GridRenderer:
    return GridRenderer(DST_LAYOUT, DST_TREASURES, cell_size=CELL)


@pytest.fixture
def maze4() -> GridRenderer:
    return GridRenderer(MAZE4_LAYOUT, MAZE4_FINALS, cell_size=CELL)


@pytest.fixture
def mixed() -> GridRenderer:
    return GridRenderer(MIXED_LAYOUT, MIXED_FINALS, cell_size=CELL)


def cell_pixels(frame: np.ndarray, cell: tuple[int, int], size: int = CELL) -> np.ndarray:
    row, col = cell
    return frame[row * size : (row + 1) * size, col * size : (col + 1) * size]


def centre(frame: np.ndarray, cell: tuple[int, int], size: int = CELL) -> np.ndarray:
    row, col = cell
    return frame[row * size + size // 2, col * size + size // 2].astype(int)


def interior(frame: np.ndarray, cell: tuple[int, int], margin: int = 8) -> np.ndarray:
    """The cell without its frame and grid lines, as a (pixels, 3) int array."""
    return cell_pixels(frame, cell)[margin:-margin, margin:-margin].reshape(-1, 3).astype(int)


def is_reddish(rgb: np.ndarray) -> bool:
    r, g, b = (int(x) for x in rgb)
    return r > 150 and g < 100 and b < 100


# --- rgb_array ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("layout", "finals"), [(DST_LAYOUT, DST_TREASURES), (MAZE4_LAYOUT, MAZE4_FINALS)], ids=["dst", "maze4"]
)
@pytest.mark.parametrize("cell_size", [16, 48, 37])
def test_shape_and_dtype(layout: tuple[str, ...], finals: dict, cell_size: int) -> None:
    renderer = GridRenderer(layout, finals, cell_size=cell_size)
    frame = renderer.rgb_array([(0, 0)])
    expected = (len(layout) * cell_size, len(layout[0]) * cell_size, 3)
    assert frame.shape == expected == renderer.shape
    assert frame.dtype == np.uint8
    assert frame.flags.c_contiguous and frame.flags.writeable


def test_agent_is_red_in_its_cell_centre(maze4: GridRenderer) -> None:
    cell = (4, 3)
    with_agent = maze4.rgb_array([cell])
    without = maze4.rgb_array([])
    assert is_reddish(centre(with_agent, cell))
    assert not is_reddish(centre(without, cell))
    # The agent changes its own cell only.
    diff = np.any(with_agent != without, axis=2)
    rows, cols = np.nonzero(diff)
    assert rows.min() >= cell[0] * CELL and rows.max() < (cell[0] + 1) * CELL
    assert cols.min() >= cell[1] * CELL and cols.max() < (cell[1] + 1) * CELL


def test_agent_has_dark_outline(maze4: GridRenderer) -> None:
    cell = (4, 3)
    patch = cell_pixels(maze4.rgb_array([cell]), cell).astype(int)
    # Along the horizontal through the centre: background, dark ring, red, dark ring, background.
    line = patch[CELL // 2]
    brightness = line.sum(axis=1)
    assert brightness.min() < 150  # the outline is darker than the red fill (sum 281) and the floor
    assert is_reddish(line[CELL // 2])


@pytest.mark.parametrize("cell", [(1, 0), (10, 9), (4, 4)], ids=["F-20", "F-3000", "F-320"])
def test_agent_visible_on_final_cell(dst: GridRenderer, cell: tuple[int, int]) -> None:
    assert is_reddish(centre(dst.rgb_array([cell]), cell))
    assert not is_reddish(centre(dst.rgb_array([]), cell))


def test_agent_visible_on_wall_and_rock(mixed: GridRenderer) -> None:
    for cell in [(0, 0), (1, 3), (1, 2)]:  # wall, rock, marker: drawn even where no agent can stand
        assert is_reddish(centre(mixed.rgb_array([cell]), cell))


def test_cell_types_have_distinct_colours(mixed: GridRenderer) -> None:
    frame = mixed.rgb_array([])
    wall = np.median(interior(frame, (0, 0)), axis=0)
    open_ = np.median(interior(frame, (2, 2)), axis=0)
    marker = np.median(interior(frame, (1, 2), margin=2)[:8], axis=0)  # top rows: clear of the 'N'
    rock = np.median(interior(frame, (1, 3)), axis=0)
    f_cell = np.median(interior(frame, (2, 1), margin=6)[:8], axis=0)  # top rows: clear of the value
    g_cell = np.median(interior(frame, (2, 3), margin=6)[:8], axis=0)
    colours = {"wall": wall, "open": open_, "marker": marker, "rock": rock, "F": f_cell, "G": g_cell}
    names = list(colours)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            distance = np.abs(colours[a] - colours[b]).sum()
            assert distance > 60, f"{a} {colours[a]} and {b} {colours[b]} look alike"
    assert tuple(wall) == WALL_COLOUR
    assert tuple(rock) == ROCK_COLOUR


def test_marker_shows_its_letter(mixed: GridRenderer) -> None:
    pixels = interior(mixed.rgb_array([]), (1, 2), margin=4)
    assert len(np.unique(pixels, axis=0)) > 2  # fill plus anti-aliased 'N'


def test_dst_rock_and_open_water(dst: GridRenderer) -> None:
    frame = dst.rgb_array([])
    for rock in [(2, 0), (10, 0), (10, 8), (5, 5)]:
        assert tuple(np.median(interior(frame, rock), axis=0)) == ROCK_COLOUR
    open_colours = {tuple(np.median(interior(frame, cell), axis=0)) for cell in [(0, 0), (5, 9), (8, 9)]}
    assert len(open_colours) == 1 and ROCK_COLOUR not in open_colours


def test_two_agents_distinct_colours(maze4: GridRenderer) -> None:
    cells = [(4, 1), (4, 5)]
    frame = maze4.rgb_array(cells)
    first, second = centre(frame, cells[0]), centre(frame, cells[1])
    assert is_reddish(first)
    assert np.abs(first - second).sum() > 100
    palette = list(AGENT_COLOURS.values())
    assert np.abs(second - np.asarray(palette[1])).sum() <= 3


def test_every_agent_colour_is_distinct(dst: GridRenderer) -> None:
    cells = [(0, col) for col in range(MAX_AGENTS)]
    frame = dst.rgb_array(cells)
    centres = [tuple(centre(frame, cell)) for cell in cells]
    assert len(set(centres)) == MAX_AGENTS


def test_final_cells_show_their_value(dst: GridRenderer, maze4: GridRenderer) -> None:
    for renderer, cells in [(dst, DST_TREASURES), (maze4, MAZE4_FINALS)]:
        frame = renderer.rgb_array([])
        for cell in cells:
            pixels = interior(frame, cell)
            dark = pixels.sum(axis=1) < 300  # text pixels are dark on the light treasure colour
            assert 10 < dark.sum() < 0.5 * len(pixels), cell
            assert len(np.unique(pixels, axis=0)) > 5, cell


def test_different_values_render_differently() -> None:
    frames = [GridRenderer(MAZE4_LAYOUT, {(1, 6): v, (6, 1): 100}).rgb_array([]) for v in (30, 31)]
    assert not np.array_equal(cell_pixels(frames[0], (1, 6)), cell_pixels(frames[1], (1, 6)))
    assert np.array_equal(cell_pixels(frames[0], (6, 1)), cell_pixels(frames[1], (6, 1)))


@pytest.mark.parametrize(
    ("value", "label"),
    [
        (3000, "3000"),
        (30.0, "30"),
        (0.7, "0.7"),
        (23.7, "23.7"),
        (8.2, "8.2"),
        (-5.5, "-5.5"),
        (1.5e6, "1.5e6"),
    ],
)
def test_format_value(value: float, label: str) -> None:
    assert format_value(value) == label


def test_static_layer_is_cached_and_frames_are_copies(dst: GridRenderer) -> None:
    assert dst._static is None  # nothing drawn before the first call
    first = dst.rgb_array([(0, 0)])
    cached = dst._static
    assert cached is not None and not cached.flags.writeable
    second = dst.rgb_array([(0, 0)])
    assert dst._static is cached
    assert np.array_equal(first, second)
    assert not np.shares_memory(first, second) and not np.shares_memory(first, cached)
    first[...] = 0  # a caller scribbling on its frame changes neither the cache nor later frames
    assert np.array_equal(dst.rgb_array([(0, 0)]), second)


def test_no_pygame_at_import_or_construction() -> None:
    code = (
        "import sys\n"
        "from mo_lcs_envs.rendering import GridRenderer\n"
        "r = GridRenderer(['T.F'], {(0, 2): 1.0})\n"
        "print(r.ansi([(0, 1)]))\n"
        "r.close()\n"
        "assert 'pygame' not in sys.modules and 'PIL' not in sys.modules, sorted(sys.modules)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "T@F"


def test_rgb_array_opens_no_window(dst: GridRenderer) -> None:
    import pygame

    was_init = pygame.display.get_init()
    dst.rgb_array([(0, 0)])
    assert pygame.display.get_init() == was_init
    assert dst._window is None


# --- ansi ---------------------------------------------------------------------------------------
def test_ansi_matches_layout(dst: GridRenderer, maze4: GridRenderer) -> None:
    assert dst.ansi([]) == "\n".join(DST_LAYOUT)
    text = maze4.ansi([(4, 3)])
    lines = text.split("\n")
    assert len(lines) == len(MAZE4_LAYOUT)
    assert lines[4] == "T..@...T"
    assert [line for i, line in enumerate(lines) if i != 4] == [
        line for i, line in enumerate(MAZE4_LAYOUT) if i != 4
    ]


def test_ansi_several_agents_and_rock(dst: GridRenderer) -> None:
    lines = dst.ansi([(0, 0), (4, 4), (8, 9)]).split("\n")
    assert lines[0] == "@........."
    assert lines[4] == "###F1F...."
    assert lines[8] == "########.2"
    assert lines[10] == "#########F"


# --- human --------------------------------------------------------------------------------------
def test_human_headless_and_close_twice(maze4: GridRenderer) -> None:
    import pygame

    maze4.close()  # nothing opened yet: a no-op
    maze4.human([(4, 3)], fps=240)
    assert pygame.display.get_init()
    surface = pygame.display.get_surface()
    assert surface is not None and surface.get_size() == (maze4.shape[1], maze4.shape[0])
    assert pygame.display.get_caption()[0] == maze4.title
    # The window shows exactly the rgb frame.
    shown = pygame.surfarray.array3d(surface).swapaxes(0, 1)
    assert np.array_equal(shown, maze4.rgb_array([(4, 3)]))
    maze4.human([(4, 4)], fps=240)
    maze4.close()
    assert not pygame.display.get_init()
    maze4.close()
    # Usable again after close: the window reopens.
    maze4.human([(4, 4)], fps=240)
    maze4.close()


def test_human_title(dst: GridRenderer) -> None:
    import pygame

    renderer = GridRenderer(MAZE4_LAYOUT, MAZE4_FINALS, title="MOMaze4-v0")
    renderer.human([], fps=240)
    try:
        assert pygame.display.get_caption()[0] == "MOMaze4-v0"
    finally:
        renderer.close()


@pytest.mark.parametrize("fps", [0, -1, 2.5, True])
def test_human_bad_fps(maze4: GridRenderer, fps: object) -> None:
    with pytest.raises(ValueError, match="fps"):
        maze4.human([], fps=fps)  # type: ignore[arg-type]
    assert maze4._window is None


# --- validation ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("layout", "match"),
    [
        (("TTT", "T.", "TTT"), "ragged"),
        ((), "non-empty"),
        (("",), "non-empty"),
        ("T.F", "sequence of row strings"),
        (("T.X",), "unknown characters"),
    ],
)
def test_bad_layout(layout: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        GridRenderer(layout, {})  # type: ignore[arg-type]


def test_final_values_must_match_final_cells() -> None:
    with pytest.raises(ValueError, match=r"missing \[\(6, 1\)\]"):
        GridRenderer(MAZE4_LAYOUT, {(1, 6): 30})
    with pytest.raises(ValueError, match=r"not final cells \[\(0, 0\)\]"):
        GridRenderer(MAZE4_LAYOUT, {**MAZE4_FINALS, (0, 0): 5})


@pytest.mark.parametrize("cell_size", [0, 4, -48, 48.0, True])
def test_bad_cell_size(cell_size: object) -> None:
    with pytest.raises(ValueError, match="cell_size"):
        GridRenderer(MAZE4_LAYOUT, MAZE4_FINALS, cell_size=cell_size)  # type: ignore[arg-type]


@pytest.mark.parametrize("agent", [(8, 0), (0, 8), (-1, 2), (2, -1), (100, 100)])
@pytest.mark.parametrize("method", ["rgb_array", "ansi"])
def test_agent_outside_grid(maze4: GridRenderer, agent: tuple[int, int], method: str) -> None:
    with pytest.raises(ValueError, match="outside the 8x8 grid"):
        getattr(maze4, method)([agent])


@pytest.mark.parametrize("agent", [(1.5, 2), (1,), (1, 2, 3), "ab"])
def test_agent_not_a_cell(maze4: GridRenderer, agent: object) -> None:
    with pytest.raises(ValueError, match="pairs of ints"):
        maze4.rgb_array([agent])  # type: ignore[list-item]


def test_numpy_agent_cells_accepted(maze4: GridRenderer) -> None:
    position = np.array([4, 3], dtype=np.int64)  # the "position" observation of a grid world
    assert np.array_equal(maze4.rgb_array([position]), maze4.rgb_array([(4, 3)]))  # type: ignore[list-item]


def test_too_many_agents(dst: GridRenderer) -> None:
    with pytest.raises(ValueError, match=f"at most {MAX_AGENTS}"):
        dst.rgb_array([(0, 0)] * (MAX_AGENTS + 1))


# --- save_gif / save_png ------------------------------------------------------------------------
def test_save_gif_round_trip(maze4: GridRenderer, tmp_path: Path) -> None:
    from PIL import Image

    frames = [maze4.rgb_array([cell]) for cell in [(4, 1), (4, 2), (4, 3), (3, 2), (2, 2)]]
    path = save_gif(frames, tmp_path / "rollout.gif", fps=5)
    assert path == tmp_path / "rollout.gif"
    with Image.open(path) as image:
        assert image.format == "GIF"
        assert image.n_frames == len(frames)
        assert image.size == (maze4.shape[1], maze4.shape[0])
        assert image.info["loop"] == 0
        assert image.info["duration"] == 200
        image.seek(2)
        # GIF is palette-based, but this palette has few enough colours to come back close.
        back = np.asarray(image.convert("RGB")).astype(int)
        assert np.abs(back - frames[2]).mean() < 3
    assert [p.name for p in tmp_path.iterdir()] == ["rollout.gif"]  # no temporary file left


def test_save_gif_accepts_str_path_and_creates_dirs(maze4: GridRenderer, tmp_path: Path) -> None:
    path = save_gif([maze4.rgb_array([])], str(tmp_path / "sub" / "one.gif"), fps=10)
    assert isinstance(path, Path) and path.is_file()


def test_save_png_round_trip(dst: GridRenderer, tmp_path: Path) -> None:
    from PIL import Image

    frame = dst.rgb_array([(0, 0)])
    path = save_png(frame, tmp_path / "dst.png")
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert image.size == (dst.shape[1], dst.shape[0])
        assert np.array_equal(np.asarray(image.convert("RGB")), frame)  # PNG is lossless
    assert [p.name for p in tmp_path.iterdir()] == ["dst.png"]


def test_save_overwrites_atomically(maze4: GridRenderer, tmp_path: Path) -> None:
    from PIL import Image

    path = tmp_path / "frame.png"
    save_png(maze4.rgb_array([(4, 1)]), path)
    save_png(maze4.rgb_array([(4, 5)]), path)
    with Image.open(path) as image:
        assert np.array_equal(np.asarray(image.convert("RGB")), maze4.rgb_array([(4, 5)]))
    assert [p.name for p in tmp_path.iterdir()] == ["frame.png"]


def test_failed_write_leaves_no_temporary_file(tmp_path: Path) -> None:
    # A directory in the way makes os.replace fail after the temporary file was written.
    (tmp_path / "taken.png").mkdir()
    with pytest.raises(OSError):
        save_png(np.zeros((4, 4, 3), dtype=np.uint8), tmp_path / "taken.png")
    assert [p.name for p in tmp_path.iterdir()] == ["taken.png"]


@pytest.mark.parametrize(
    ("frames", "match"),
    [
        ([], "empty"),
        ([np.zeros((4, 4, 3), dtype=np.float32)], "uint8"),
        ([np.zeros((4, 4), dtype=np.uint8)], "shape"),
        ([np.zeros((4, 4, 4), dtype=np.uint8)], "shape"),
        ([np.zeros((4, 4, 3), dtype=np.uint8), np.zeros((4, 5, 3), dtype=np.uint8)], "same shape"),
    ],
)
def test_save_gif_bad_frames(frames: list[np.ndarray], match: str, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=match):
        save_gif(frames, tmp_path / "bad.gif", fps=10)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("fps", [0, -3, 1000, 2.5])
def test_save_gif_bad_fps(fps: object, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="fps"):
        save_gif([np.zeros((4, 4, 3), dtype=np.uint8)], tmp_path / "x.gif", fps=fps)  # type: ignore[arg-type]


def test_save_png_bad_frame(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="uint8"):
        save_png(np.zeros((4, 4, 3)), tmp_path / "x.png")


def test_missing_pillow_message(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    # A None entry in sys.modules makes the import fail as if Pillow were not installed.
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(ImportError, match=r'pip install "mo-lcs-envs\[media\]"'):
        save_png(np.zeros((4, 4, 3), dtype=np.uint8), tmp_path / "x.png")


def test_save_mp4_refuses_what_it_cannot_encode_and_keeps_the_old_file(tmp_path, monkeypatch) -> None:
    from mo_lcs_envs.rendering import mp4_available, save_mp4

    if not mp4_available():
        pytest.skip("no MP4 encoder (the video extra)")
    import imageio.v2 as imageio

    frame = np.zeros((16, 16, 3), dtype=np.uint8)
    good = save_mp4([frame] * 3, tmp_path / "x.mp4", fps=5)
    size = good.stat().st_size
    assert size > 0
    for frames, fps, match in (
        ([np.zeros((0, 0, 3), np.uint8)], 5, "H, W > 0"),
        ([np.zeros((11, 13, 3), np.uint8)], 5, "even sides"),
        ([frame], 10**12, "fps"),
    ):
        with pytest.raises(ValueError, match=match):
            save_mp4(frames, tmp_path / "x.mp4", fps=fps)
    monkeypatch.setattr(imageio, "mimwrite", lambda *args, **kwargs: None)  # an encoder failing silently
    with pytest.raises(OSError, match="wrote nothing"):
        save_mp4([frame] * 3, tmp_path / "x.mp4", fps=5)
    assert (tmp_path / "x.mp4").stat().st_size == size
    assert not list(tmp_path.glob(".*"))


def test_a_path_that_cannot_be_written_is_named_in_the_error(tmp_path) -> None:
    from mo_lcs_envs.rendering import save_png

    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(OSError, match=re.escape(f"cannot write {tmp_path / 'file' / 'x.png'}")):
        save_png(np.zeros((4, 4, 3), dtype=np.uint8), tmp_path / "file" / "x.png")
