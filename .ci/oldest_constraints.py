"""Print pip constraints pinning every core dependency of pyproject.toml to its declared lower bound.

`make test-oldest` installs the project with these, so the bounds the package declares are the ones CI
tests (a bound nobody installs is a guess).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import tomllib

project = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())["project"]
for requirement in project["dependencies"]:
    match = re.fullmatch(r"([A-Za-z0-9_.\-]+)\s*>=\s*([0-9][0-9A-Za-z.]*)", requirement.strip())
    if match is None:
        sys.exit(f"oldest_constraints: {requirement!r} is not of the form 'name>=version'")
    print(f"{match[1]}=={match[2]}")
