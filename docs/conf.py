"""Sphinx configuration of the mo-lcs-envs documentation (``make docs`` builds it into docs/_build/html).

The pages are MyST Markdown; the env reference pages are generated from the env docstrings by
``docs/generate.py`` (run first by ``make docs``); the API reference is autodoc over the docstrings
(Google style, through napoleon); the CLI reference is rendered from the ``mo-lcs`` argument parser by
``_ext/cli_reference.py``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import mo_lcs_envs  # noqa: E402  (the version, and the registry the pages read)

project = "mo-lcs-envs"
author = "mo-lcs-envs developers"
release = version = mo_lcs_envs.__version__
copyright = "mo-lcs-envs developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx_copybutton",
    "cli_reference",
]
source_suffix = {".md": "markdown"}
root_doc = "index"
# agents/results holds the fragments of `mo-lcs results`, included in the agent pages, not pages themselves
exclude_patterns = ["_build", "_ext", "examples", "agents/results", "Thumbs.db", ".DS_Store"]
myst_heading_anchors = 3  # links to "page.md#a-heading" resolve, as on a code host
myst_enable_extensions = ["colon_fence"]
suppress_warnings = ["myst.header"]  # env docstrings start their sections at level 2 inside a page

autodoc_default_options = {"show-inheritance": True}  # each page names its members
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = False

html_theme = "furo"
html_title = f"mo-lcs-envs {release}"
html_static_path: list[str] = []
