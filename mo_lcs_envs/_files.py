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
import re
import secrets
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

FILE_MODE = 0o666
TOKEN_BYTES = 6
# The names _temporary_name gives: ".<target>.<12 lowercase hex digits><suffix>", where the suffix is
# ".tmp", ".tmp" plus the target's extension, or the target's extension (see remove_leftovers).
_TEMPORARY = re.compile(rf"\.(?P<target>.+)\.[0-9a-f]{{{2 * TOKEN_BYTES}}}(?P<suffix>(?:\.tmp)?(?:\.\w+)?)")


def _temporary_name(target: str, suffix: str) -> str:
    return f".{target}.{secrets.token_hex(TOKEN_BYTES)}{suffix}"


def _create(path: Path) -> None:
    os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, FILE_MODE))


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = ".tmp") -> Iterator[Path]:
    """A fresh temporary path beside ``path`` (created empty) to write to; on a clean exit it replaces
    ``path``, on an error it is removed. ``suffix`` keeps a format-picking extension (ffmpeg, savefig)."""
    target = Path(path)
    temporary = target.with_name(_temporary_name(target.name, suffix))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _create(temporary)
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


def check_writable(directory: str | os.PathLike[str]) -> None:
    """Create and delete a file in ``directory``, else an ``OSError`` naming it: checked before hours of
    work go into results that could not be kept. (The probe has a temporary's name, so one left by a
    kill in between is removed by ``remove_leftovers``.)"""
    folder = Path(directory)
    probe = folder / _temporary_name("write-check", ".tmp")
    try:
        _create(probe)
        probe.unlink()
    except OSError as error:
        raise type(error)(error.errno, f"cannot write in {folder}: {error.strerror}") from None


def remove_leftovers(directory: str | os.PathLike[str]) -> list[Path]:
    """Delete the temporaries that a process killed mid-write (SIGKILL, a pool worker stopped hard) left
    in ``directory``; returns them. Only names ``atomic_path`` gives are touched, never another hidden
    file. A process still writing into ``directory`` would lose its file: call it before writing."""
    removed = []
    folder = Path(directory)
    if not folder.is_dir():
        return removed
    for entry in folder.iterdir():
        match = _TEMPORARY.fullmatch(entry.name)
        if match is None or not entry.is_file():
            continue
        extension = Path(match["target"]).suffix
        if match["suffix"] in {".tmp", ".tmp" + extension, extension} - {""}:
            entry.unlink(missing_ok=True)
            removed.append(entry)
    return removed
