"""Results on disk: one folder per experiment, in which every file is whole and belongs to it.

Layout of an output folder::

    DIR/experiment.json     the experiment (a different one pointed at DIR is an error)
    DIR/seeds/seed_<k>.json one file per finished seed, written atomically (temp file, then rename)
    DIR/summary.json        mean and spread over seeds of every metric at every checkpoint
    DIR/*.png, rollout.gif  the plots and the rollout video (see ``mo_lcs_envs.benchmark.plots``)
    DIR/.mo-lcs.lock        held by the run writing into DIR: a second run into it is refused

A killed run leaves only whole files behind; rerunning it skips the seeds whose file is there. A seed file
that is not a whole result of this experiment (cut short, edited, from an older results version, a
metric of the wrong type or shape, NaN or infinite) is said to be unreadable, named and recomputed; one
of another experiment, or of a newer version, is an error. Each seed's result is written the moment its
numbers are complete, before its media, so a full disk costs no seed that could be written.
"""

from __future__ import annotations

import json
import math
import os
import socket
import stat
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from mo_lcs_envs._files import FILE_MODE, check_writable, remove_leftovers, write_atomically
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.report import PLOTTED, SUMMARISED
from mo_lcs_envs.evaluation.protocol import check_weights

RESULTS_VERSION = 1
# In a result handed back by a seed whose worker could not store it: why (it is never written).
UNSTORED = "unstored"
# What a seed result says of the media drawn from its agent (the policy map, the rollout video files).
MEDIA_FIELDS = ("policy_map", "rollout_video")


LOCK_NAME = ".mo-lcs.lock"


class ExperimentMismatch(ValueError):
    """The output folder holds the results of a different experiment."""


class StorageError(Exception):
    """The run could not write into its folder (a full disk, a quota): it stopped, keeping every seed
    result written so far, and a rerun continues from them."""


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as JSON so that ``path`` is either the old file or the whole new one, never half."""
    write_atomically(path, lambda handle: json.dump(data, handle, indent=1, default=_json_default), text=True)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


class Unreadable(Exception):
    """A stored file that is there but is not what it should be; the message says why."""


def read_json(path: Path) -> Any:
    """The JSON in ``path`` (which may be ``null``): ``FileNotFoundError`` if there is no such file,
    ``Unreadable`` if it is not whole JSON (cut short by a full disk or a run killed by an older version,
    or edited by hand), a ``ValueError`` for the CLI if it cannot be read at all (permissions, a folder)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise
    except OSError as error:
        raise ValueError(f"cannot read {path}: {error.strerror or error}") from None
    except ValueError as error:  # not UTF-8
        raise Unreadable(f"not text: {error}") from None
    try:
        return json.loads(text)
    except ValueError as error:
        raise Unreadable(f"not whole JSON: {error}") from None


@contextmanager
def run_lock(out: str | Path) -> Iterator[Path]:
    """Create the folder ``out`` and hold its lock (``.mo-lcs.lock``) while the block runs: a second run
    into the same folder is refused, naming the process that holds it. The lock is an ``flock``, which
    the system releases when its holder ends, however it ends, so the file a killed run left is taken
    over. (Without ``fcntl``, on Windows, the folder is not locked.)"""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f"--out {out}: cannot create the folder ({error.strerror or error})") from None
    try:
        import fcntl
    except ImportError:
        yield out
        return
    path = out / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, FILE_MODE)
    except OSError as error:
        raise ValueError(f"--out {out}: cannot open its lock {path} ({error.strerror or error})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ValueError(f"--out {out}: its lock {path} is not a regular file")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(
                f"--out {out} is in use by another run ({_holder(fd)}); wait for it to end or choose "
                "another --out"
            ) from None
        _claim(fd)
        yield out
    finally:
        os.close(fd)  # releases the lock


def _claim(fd: int) -> None:
    """Say in the lock file which process holds it (for the error of a run refused)."""
    holder = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": time.strftime("%Y-%m-%d %H:%M:%S"),
        "command": " ".join(["mo-lcs", *sys.argv[1:]]) if sys.argv else "",
    }
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(holder).encode(), 0)
    except OSError:  # a full disk: the lock holds all the same, and the write check says why next
        pass


def _holder(fd: int) -> str:
    try:
        holder = json.loads(os.pread(fd, 4096, 0).decode())
        return f"pid {holder['pid']} on {holder['host']}, started {holder['started']}: {holder['command']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that has not said which yet"


def prepare_out_dir(experiment: Experiment, out: str | Path) -> Path:
    """Claim the folder ``out`` (made and locked by :func:`run_lock`) for ``experiment``, or check that it
    already belongs to it; check that it can be written; remove the temporaries of writes a kill cut
    short."""
    out = Path(out)
    stored_path = out / "experiment.json"
    try:
        previous = _stored_experiment(stored_path)
    except Unreadable as error:
        # taking it for missing would let this run overwrite the seeds it describes
        raise ExperimentMismatch(
            f"{stored_path} is not a readable experiment file ({error}), so the results in {out} cannot "
            "be checked against this experiment; restore it or choose another --out"
        ) from None
    # seed files are only written after experiment.json: without it they cannot be told apart from
    # another experiment's, which this run would overwrite
    if previous is None and any((out / "seeds").glob("seed_*.json")):
        raise ExperimentMismatch(
            f"{out} holds seed results but no experiment.json to tell which experiment they belong to; "
            "choose another --out"
        )
    if previous is not None and previous.fingerprint() != experiment.fingerprint():
        changed = [
            k for k, v in experiment.to_dict().items() if k != "seeds" and previous.to_dict().get(k) != v
        ]
        raise ExperimentMismatch(
            f"{out} holds results of a different experiment (differs in {', '.join(changed)}); "
            "choose another --out"
        )
    try:
        # before any seed learns: a folder it could not be saved in would cost its whole learning
        for folder in (out, out / "seeds"):
            if folder.exists():  # seeds/ is made by the first seed's write (out/ is writable then)
                check_writable(folder)
                remove_leftovers(folder)
        write_json_atomic(
            stored_path, {"experiment": experiment.to_dict(), "fingerprint": experiment.fingerprint()}
        )
    except OSError as error:
        raise ValueError(f"--out {out}: {error.strerror or error}") from None
    return out


def _stored_experiment(path: Path) -> Experiment | None:
    """The experiment in ``path`` (an ``experiment.json``), ``None`` if there is none, else ``Unreadable``."""
    try:
        stored = read_json(path)
    except FileNotFoundError:
        return None
    if not isinstance(stored, dict) or not isinstance(stored.get("experiment"), dict):
        raise Unreadable(f"{_json_type(stored)}, not an object with an 'experiment'")
    try:
        return Experiment.from_dict(stored["experiment"])
    except (TypeError, ValueError) as error:
        raise Unreadable(f"its experiment is not valid: {error}") from None


def seed_path(out: Path, seed: int) -> Path:
    return out / "seeds" / f"seed_{seed}.json"


def write_result(out: Path, result: Mapping[str, Any]) -> None:
    """Store a seed's ``result`` in ``out`` (atomically): what a seed does the moment its numbers are
    complete, before its media are drawn, so that nothing after can cost them."""
    write_json_atomic(seed_path(Path(out), result["seed"]), result)


def finished_seed(
    out: Path, experiment: Experiment, seed: int, log: Callable[[str], None] = print
) -> dict[str, Any] | None:
    """The stored result of ``seed`` to reuse, or ``None`` to compute it: there is none, or it is
    unreadable (``log`` says why; the file belongs to this experiment, so recomputing it loses nothing).
    A result of another experiment, or written by a newer version of this package, is an
    ``ExperimentMismatch``, never overwritten."""
    path = seed_path(out, seed)
    try:
        data = read_json(path)
        _check_result(data, experiment, seed, path)
    except FileNotFoundError:
        return None
    except Unreadable as error:
        log(f"{path} is unreadable ({error}): recomputing it")
        return None
    return data


def _check_result(data: Any, experiment: Experiment, seed: int, path: Path) -> None:
    """Raise ``Unreadable`` if ``data`` is not a whole result of ``seed`` of ``experiment`` that
    ``summarise`` and the plots can read (``ExperimentMismatch`` if it is another experiment's)."""
    if not isinstance(data, dict):
        raise Unreadable(f"{_json_type(data)}, not a result object")
    fingerprint = data.get("fingerprint")
    if isinstance(fingerprint, str) and fingerprint != experiment.fingerprint():
        raise ExperimentMismatch(
            f"{path} holds a result of a different experiment (fingerprint {fingerprint}, this one "
            f"{experiment.fingerprint()}); choose another --out"
        )
    version = data.get("version")
    if isinstance(version, int) and not isinstance(version, bool) and version > RESULTS_VERSION:
        raise ExperimentMismatch(
            f"{path} was written by a newer mo-lcs-envs (results version {version}, this one reads "
            f"{RESULTS_VERSION}); upgrade it or choose another --out"
        )
    if version != RESULTS_VERSION:
        raise Unreadable(f"results version {version!r}, this mo-lcs-envs reads {RESULTS_VERSION}")
    if fingerprint is None:
        raise Unreadable("no experiment fingerprint")
    if data.get("seed") != seed:
        raise Unreadable(f"it holds seed {data.get('seed')!r}")
    if data.get("complete") is not True:
        raise Unreadable("not marked complete")
    curve, checkpoints = data.get("curve"), experiment.checkpoints
    if not isinstance(curve, list) or len(curve) != len(checkpoints):
        rows = f"{len(curve)} row(s)" if isinstance(curve, list) else f"a {type(curve).__name__}"
        raise Unreadable(f"its curve has {rows}, the experiment {len(checkpoints)} checkpoints")
    key_name = experiment.checkpoint_key
    for row, point in zip(curve, checkpoints, strict=True):
        if not isinstance(row, dict) or row.get(key_name) != point:
            raise Unreadable(f"its curve has no row for {key_name} {point} where one is due")
        _check_row(row, f"at {key_name} {point}", experiment)
    for key in ("learn_seconds", "eval_seconds"):
        if key in data and not (_is_number(data[key]) and math.isfinite(data[key])):
            raise Unreadable(f"{key} is {_short(data[key])}, not a number")
    if not isinstance(data.get("policy_map"), dict | None) or not isinstance(
        data.get("rollout_video"), str | None
    ):
        raise Unreadable("its policy_map or rollout_video is not what the run wrote")


# The shape of what a curve row holds besides its scalar metrics: one value per evaluation weight (k),
# a return per weight (k, d objectives), a set of returns (any number, d) or a cell (2).
SHAPES = {
    "op_per_weight": "k",
    "steps_per_weight": "k",
    "returns_start": "kd",
    "front_start": "*d",
    "set_start": "*d",
    "start": "2",
}


def _check_row(row: dict[str, Any], where: str, experiment: Experiment) -> None:
    """Raise ``Unreadable`` unless every metric of ``row`` is a finite number, or an array of the shape the
    evaluation gives it for the experiment's weights (which the row holds, as evaluated)."""
    weights = _array(row, "weights", where)
    if weights is None or weights.ndim != 2 or 0 in weights.shape:
        raise Unreadable(f"its weights {where} are {_short(row.get('weights'))}, not a table of weights")
    k, d = weights.shape
    try:
        expected = check_weights(experiment.weights, d)
    except ValueError:
        expected = None
    if expected is None or expected.shape != weights.shape or not np.allclose(expected, weights):
        raise Unreadable(f"its weights {where} are not the experiment's")
    sizes = {"k": k, "d": d, "2": 2}
    for key in (*SUMMARISED, *PLOTTED):
        if key not in row:
            continue
        value = _array(row, key, where)
        if value is None:
            raise Unreadable(f"{key} {where} is {_short(row[key])}, not a number")
        if not np.all(np.isfinite(value)):
            raise Unreadable(f"{key} {where} is {_short(row[key])}, not a finite number")
        shape = SHAPES.get(key, "")
        if shape.startswith("*") and value.size == 0:
            continue  # an empty set of returns
        if value.ndim != len(shape) or any(
            c != "*" and n != sizes[c] for c, n in zip(shape, value.shape, strict=True)
        ):
            wanted = "a number" if not shape else f"({', '.join(str(sizes.get(c, 'any')) for c in shape)})"
            raise Unreadable(f"{key} {where} has shape {value.shape}, the evaluation gives it {wanted}")


def _array(row: dict[str, Any], key: str, where: str) -> np.ndarray | None:
    """``row[key]`` as a float array, or ``None`` if it is not numbers (or a ragged list of them)."""
    value = row.get(key)
    if not _is_numbers(value):
        return None
    try:
        return np.asarray(value, dtype=np.float64)
    except ValueError:  # ragged
        return None


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_numbers(value: Any) -> bool:
    """A number or a (nested) list of them: what ``np.asarray(value, dtype=float)`` takes."""
    return _is_number(value) or (isinstance(value, list) and all(_is_numbers(v) for v in value))


def _json_type(value: Any) -> str:
    names = {dict: "a JSON object", list: "a JSON array", str: "a JSON string", bool: "a JSON boolean"}
    return "JSON null" if value is None else names.get(type(value), "a JSON number")


def _short(value: Any) -> str:
    text = json.dumps(value, default=str)
    return text if len(text) <= 40 else text[:37] + "..."
