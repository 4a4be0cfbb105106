"""Results on disk: one folder per experiment, in which every file is whole and belongs to it.

Layout of an output folder::

    DIR/experiment.json     the experiment (a different one pointed at DIR is an error)
    DIR/seeds/seed_<k>.json one file per finished seed, written atomically (temp file, then rename)
    DIR/summary.json        mean and spread over seeds of every metric at every checkpoint
    DIR/*.png, rollout.gif  the plots and the rollout video (see ``mo_lcs_envs.benchmark.plots``)

A killed run leaves only whole files behind; rerunning it skips the seeds whose file is there. A seed file
that is not a whole result of this experiment (cut short, edited, from an older results version) is said
to be unreadable and recomputed; one of another experiment, or of a newer version, is an error.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from mo_lcs_envs._files import check_writable, remove_leftovers, write_atomically
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.report import PLOTTED, SUMMARISED

RESULTS_VERSION = 1
# What a seed result says of the media drawn from its agent (the policy map, the rollout video files).
MEDIA_FIELDS = ("policy_map", "rollout_video")


class ExperimentMismatch(ValueError):
    """The output folder holds the results of a different experiment."""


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


def prepare_out_dir(experiment: Experiment, out: str | Path) -> Path:
    """Create ``out`` for ``experiment``, or check that it already belongs to it; check that it can be
    written; remove the temporaries of writes a kill cut short."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f"--out {out}: cannot create the folder ({error.strerror or error})") from None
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
        for key in (*SUMMARISED, *PLOTTED):
            if key in row and not _is_numbers(row[key]):
                raise Unreadable(f"{key} at {key_name} {point} is {_short(row[key])}, not a number")
    for key in ("learn_seconds", "eval_seconds"):
        if key in data and not _is_number(data[key]):
            raise Unreadable(f"{key} is {_short(data[key])}, not a number")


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
