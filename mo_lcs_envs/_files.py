"""Atomic file writes: every file the package writes (results, plots, videos) goes through here.

A file is written to a temporary sibling of its target, flushed to disk (``fsync``) and ``os.replace``d
onto the target, so a reader (a resumed benchmark, a docs build, a browser) sees the old file or the
whole new one, never half of one, and a run killed mid-write leaves no corrupt result behind. The
temporary file is created with the usual permissions (``0o666`` minus the umask, unlike ``tempfile``'s
owner-only ``0o600``), and a replaced file keeps its permissions.

Only regular files are ever replaced. A path that is a symlink writes the file it points to (beside
that file, so the rename stays atomic); a directory is an ``IsADirectoryError``; a device, FIFO or
socket is a ``ValueError`` naming it (a rename would otherwise swap ``/dev/null`` for a regular file).
(``agents/_persistence.py`` applies the same rules to saved agents: the agents package does not import
the envs package.)
"""

from __future__ import annotations

import os
import re
import secrets
import stat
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


_KINDS = ((stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"), (stat.S_ISFIFO, "FIFO"),
          (stat.S_ISSOCK, "socket"))  # fmt: skip


def writable_target(path: str | os.PathLike[str]) -> Path:
    """The regular file a write to ``path`` replaces (the end of its symlinks), which may not exist yet;
    an ``IsADirectoryError`` for a directory, a ``ValueError`` naming a device, FIFO or socket."""
    target = Path(os.path.realpath(path))
    try:
        mode = os.stat(target).st_mode
    except (FileNotFoundError, NotADirectoryError):  # a new file (a bad parent is named when created)
        return target
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(f"cannot write {path}: it is a directory")
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), "special file")
        shown = f"{path} (a link to {target})" if target != Path(path).absolute() else str(path)
        raise ValueError(f"cannot write {shown}: it is a {kind}, not a regular file, and is never replaced")
    return target


def _flush(path: Path) -> None:
    """Push ``path``'s bytes to the disk before the rename makes them the target."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = ".tmp") -> Iterator[Path]:
    """A fresh temporary path beside the file ``path`` names (created empty) to write to; on a clean exit
    it is flushed and replaces that file, on an error it is removed. ``suffix`` keeps a format-picking
    extension (ffmpeg, savefig). Refuses anything but a regular file (see the module docstring)."""
    target = writable_target(path)
    temporary = target.with_name(_temporary_name(target.name, suffix))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _create(temporary)
    except OSError as error:  # name the user's path, not the hidden temporary one
        raise type(error)(error.errno, f"cannot write {path}: {error.strerror}") from None
    try:
        yield temporary
        _flush(temporary)
        if target.exists():
            os.chmod(temporary, stat.S_IMODE(target.stat().st_mode))
        os.replace(temporary, target)
    except OSError as error:
        if error.errno is None or str(path) in str(error):
            raise
        # a full disk while writing reads "No space left on device", with no file named
        raise type(error)(error.errno, f"cannot write {path}: {error.strerror}") from error
    finally:
        temporary.unlink(missing_ok=True)


def write_atomically(
    path: str | os.PathLike[str], write: Callable[[IO[Any]], Any], text: bool = False
) -> Path:
    """Write ``path`` with ``write(handle)`` (binary, or text when ``text``), flushed to disk, atomically."""
    with atomic_path(path) as temporary, open(temporary, "w" if text else "wb") as handle:
        write(handle)
    return Path(path)


PROBE_BYTES = 4096


def check_writable(directory: str | os.PathLike[str]) -> None:
    """Write (and flush) a few kilobytes to a file in ``directory`` and delete it, else an ``OSError``
    naming it: checked before hours of work go into results that could not be kept. Real bytes, not an
    empty file, which a full disk still allows. (The probe has a temporary's name, so one left by a kill
    in between is removed by ``remove_leftovers``.)"""
    folder = Path(directory)
    probe = folder / _temporary_name("write-check", ".tmp")
    try:
        _create(probe)
        try:
            with open(probe, "wb") as handle:
                handle.write(b"\0" * PROBE_BYTES)
                handle.flush()
                os.fsync(handle.fileno())
        finally:
            probe.unlink(missing_ok=True)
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
