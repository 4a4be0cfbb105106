"""Saving agents: one ``.npz`` per agent, written atomically, read back with clear errors.

Every agent of this package writes the same container (a JSON ``meta`` plus named arrays, nothing
pickled), so a file from the wrong agent, another version or another program is named as such.
"""

from __future__ import annotations

import json
import os
import secrets
import stat
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

FORMAT = "mo-lcs-agents"  # the tag every agent's file carries
_KINDS = ((stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"), (stat.S_ISFIFO, "FIFO"),
          (stat.S_ISSOCK, "socket"), (lambda mode: True, "special file"))  # fmt: skip


def space_spec(space: Any) -> dict[str, Any]:
    """A JSON description of a space, inverted by :func:`space_from_spec`."""
    if isinstance(space, spaces.MultiBinary):
        return {"type": "MultiBinary", "n": np.asarray(space.n).tolist()}
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.MultiDiscrete):
        return {
            "type": "MultiDiscrete",
            "nvec": space.nvec.tolist(),
            "start": np.asarray(getattr(space, "start", np.zeros_like(space.nvec))).tolist(),
            "dtype": str(space.dtype),
        }
    if isinstance(space, spaces.Box):
        return {
            "type": "Box",
            "low": space.low.tolist(),
            "high": space.high.tolist(),
            "shape": list(space.shape),
            "dtype": str(space.dtype),
        }
    raise TypeError(f"cannot save the space {space!r}")


def space_from_spec(spec: dict[str, Any]) -> Any:
    """The space ``spec`` describes; a bad description is a ``ValueError`` (older gymnasium releases
    check a space's arguments with ``assert``, which is turned into one here)."""
    try:
        return _space(spec)
    except AssertionError as error:
        raise ValueError(f"the saved space {spec!r} is not a valid space: {error}") from None


def _space(spec: dict[str, Any]) -> Any:
    kind = spec["type"]
    if kind == "MultiBinary":
        return spaces.MultiBinary(spec["n"])
    if kind == "Discrete":
        return spaces.Discrete(spec["n"], start=spec["start"])
    if kind == "MultiDiscrete":
        return spaces.MultiDiscrete(spec["nvec"], dtype=spec["dtype"], start=spec["start"])
    if kind == "Box":
        return spaces.Box(
            np.array(spec["low"]), np.array(spec["high"]), shape=tuple(spec["shape"]), dtype=spec["dtype"]
        )
    raise ValueError(f"unknown space type {kind!r}")


def save_npz(path: str | os.PathLike[str], meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
    """Write ``meta`` (as JSON) and ``arrays`` to one ``.npz`` atomically (temp file, then ``os.replace``).

    Nothing is pickled: ``load_npz`` reads the file with ``allow_pickle=False``. Saving over a symlink
    writes the file it points to (beside it), an existing file keeps its permissions, and anything but a
    regular file (a device, FIFO or socket) is a ``ValueError`` naming it. Missing parent folders are
    created (``agent.save("run/moxcs.npz")``, as the agent pages of the docs do).
    """
    target = Path(os.path.realpath(path))
    if target.is_dir():
        raise IsADirectoryError(f"cannot save an agent to {path}: it is a directory")
    # Only a regular file is ever replaced: the rename below would turn a device (/dev/null), a FIFO or
    # a socket into a regular file.
    if target.exists() and not target.is_file():
        kind = next(name for test, name in _KINDS if test(target.stat().st_mode))
        shown = f"{path} (a link to {target})" if target != Path(path).absolute() else str(path)
        raise ValueError(f"cannot save an agent to {shown}: it is a {kind}, not a regular file")
    # The rename below would replace a read-only file that a plain write refuses (root included, whom
    # os.access lets through): refuse it as a write would.
    if target.exists() and (not os.access(target, os.W_OK) or not target.stat().st_mode & 0o222):
        raise PermissionError(f"cannot save an agent to {path}: the file is read-only")
    tmp = target.with_name(f".{target.name}.{secrets.token_hex(6)}.tmp")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        # 0o666 minus the umask, as any file the user writes (tempfile's mkstemp would make it owner-only);
        # the same rule as mo_lcs_envs/_files.py, which this package does not import.
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as error:  # name the user's path, not the hidden temporary one
        raise type(error)(error.errno, f"cannot save an agent to {path}: {error.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            text = json.dumps({"format": FORMAT, **meta}, default=_json_scalar)
            np.savez(f, meta=np.array(text), **arrays)  # pyright: ignore[reportArgumentType]  (numpy's stub reads **arrays as allow_pickle)
            f.flush()
            os.fsync(f.fileno())
        if target.exists():
            os.chmod(tmp, stat.S_IMODE(target.stat().st_mode))
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _json_scalar(value: Any) -> Any:
    """numpy scalars in a config or seed (``np.int64(3)`` from ``np.arange``) as Python numbers."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot save {type(value).__name__} {value!r} in an agent file")


def load_npz(
    path: str | os.PathLike[str], agent: str, version: int
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a file written by :func:`save_npz` for ``agent``; anything else is a ``ValueError``."""
    # An .npz archive is a zip file. Check its signature first: np.load would read anything else as a
    # .npy array or a pickle, and its error for a pickle suggests loading it unsafely.
    with open(path, "rb") as handle:
        if handle.read(4) != b"PK\x03\x04":
            raise ValueError(f"{path} is not a saved agent: it is not an .npz archive")
    try:
        data = np.load(path, allow_pickle=False)
        with data:
            meta = json.loads(str(data["meta"][()]))
            arrays = {name: np.array(data[name]) for name in data.files if name != "meta"}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is not a readable saved agent (truncated or foreign file): {exc}") from exc
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ValueError(f"{path} is not a file written by an mo-lcs-envs agent's save()")
    if meta.get("agent") != agent:
        raise ValueError(f"{path} holds a {meta.get('agent')} agent, not a {agent}")
    if meta.get("version") != version:
        raise ValueError(f"{path} has format version {meta.get('version')!r}; this code reads {version}")
    return meta, arrays
