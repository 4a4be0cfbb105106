"""Atomic file writes: every file the package writes (results, plots, videos) goes through here.

A file is written to a temporary sibling in the target directory and ``os.replace``d onto the target,
so a reader (a resumed benchmark, a docs build, a browser) sees the old file or the whole new one, never
half of one, and a run killed mid-write leaves no corrupt result behind. The temporary file is created
with the usual permissions (``0o666`` minus the umask), unlike ``tempfile``'s owner-only ``0o600``, so
the files come out as any other the user writes. (``agents/_persistence.py`` does the same for saved
agents: the agents package does not import the envs package.)
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

FILE_MODE = 0o666


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = ".tmp") -> Iterator[Path]:
    """A fresh temporary path beside ``path`` (created empty) to write to; on a clean exit it replaces
    ``path``, on an error it is removed. ``suffix`` keeps a format-picking extension (ffmpeg, savefig)."""
    target = Path(path)
    temporary = target.with_name(f".{target.name}.{secrets.token_hex(6)}{suffix}")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        os.close(os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, FILE_MODE))
    except OSError as error:  # name the user's path, not the hidden temporary one
        raise type(error)(error.errno, f"cannot write {target}: {error.strerror}") from None
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


def write_atomically(
    path: str | os.PathLike[str], write: Callable[[IO[Any]], Any], text: bool = False
) -> Path:
    """Write ``path`` with ``write(handle)`` (binary, or text when ``text``), flushed to disk, atomically."""
    with atomic_path(path) as temporary, open(temporary, "w" if text else "wb") as handle:
        write(handle)
        handle.flush()
        os.fsync(handle.fileno())
    return Path(path)
