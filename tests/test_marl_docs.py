"""docs/marl.md stays true: its random-policy example prints what the page says, its pictures are current."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np
from PIL import Image

DOC = Path(__file__).resolve().parents[1] / "docs" / "marl.md"


def _blocks(language: str) -> list[str]:
    """The fenced blocks of ``language`` (fences start a line; closing fences are bare)."""
    text = DOC.read_text(encoding="utf-8")
    blocks, language_of = [], None
    for line in text.splitlines(keepends=True):
        if line.startswith("```"):
            if language_of is None:
                language_of, body = line[3:].strip(), []
            else:
                if language_of == language:
                    blocks.append("".join(body))
                language_of = None
        elif language_of is not None:
            body.append(line)
    return blocks


def test_random_policy_example_prints_what_the_page_shows():
    example = next(code for code in _blocks("python") if "agent_iter" in code)
    shown = _blocks("")[0]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example, str(DOC), "exec"), {})
    assert out.getvalue() == shown


def test_pictures_are_what_the_page_code_draws(tmp_path):
    code = next(code for code in _blocks("python") if "save_png" in code)
    exec(compile(code.replace("docs/img/", f"{tmp_path}/"), str(DOC), "exec"), {})
    for name in ("marl_multi_maze_v0.png", "marl_deep_sea_treasure_v0.png"):
        fresh = np.asarray(Image.open(tmp_path / name))
        committed = np.asarray(Image.open(DOC.parent / "img" / name))
        assert np.array_equal(fresh, committed), f"docs/img/{name} is stale: rerun the code in docs/marl.md"
