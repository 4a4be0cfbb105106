"""The runner: learn each seed, evaluate every ``eval_every`` problems, keep every finished seed.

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
import math
import os
import signal
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mo_lcs_envs._files import check_writable, remove_leftovers, write_atomically
from mo_lcs_envs.benchmark import agents_registry
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.threads import (
    DEFAULT_THREADS,
    check_threads,
    pin_torch,
    thread_variables,
    worker_environment,
)
from mo_lcs_envs.evaluation.protocol import check_weights, evaluate

RESULTS_VERSION = 1
# Metrics summarised over seeds (whichever the env reports).
SUMMARY_METRICS = (
    "thv",
    "thv_star",
    "thv_ratio",
    "op",
    "front_recall",
    "front_precision",
    "hv_start",
    "hv_start_star",
    "cardinality",
    "expected_utility",
    "igd",
    "sparsity",
)
# Front recall against the full front and against the convex coverage set, side by side: of the greedy
# returns for the evaluation weights, and of the agent's own set (``predict_front`` / ``track``), over
# every open cell and from the start cell. (row label, full-front key, CCS key)
RECALL_ROWS = (
    ("act(obs, w), every cell", "front_recall", "ccs_recall"),
    ("act(obs, w), start cell", "front_recall_start", "ccs_recall_start"),
    ("agent's set, every cell", "set_recall", "set_ccs_recall"),
    ("agent's set, start cell", "set_recall_start", "set_ccs_recall_start"),
)
RECALL_METRICS = (
    *(key for _, *keys in RECALL_ROWS for key in keys if key != "front_recall"),
    "set_precision",
)
# What ``summarise`` averages from each curve row, and what the plots read: a stored seed must hold
# numbers (or arrays of them) there. ``env_steps`` and ``episodes`` are what the learning env counted,
# so a curve reads against either, whichever the budget was.
SUMMARISED = (*SUMMARY_METRICS, *RECALL_METRICS, "env_steps", "episodes", "op_per_weight", "steps_per_weight")
PLOTTED = ("returns_start", "front_start", "start", "set_start")
# What a seed result says of the media drawn from its agent (the policy map, the rollout video files).
MEDIA_FIELDS = ("policy_map", "rollout_video")
# Printed as 0 in the table: the rounding noise of sums and differences (a std of 1.1e-16), not a value.
NOISE = 1e-12


class ExperimentMismatch(ValueError):
    """The output folder holds the results of a different experiment."""


# ------------------------------------------------------------------ files
def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as JSON so that ``path`` is either the old file or the whole new one, never half."""
    write_atomically(path, lambda handle: json.dump(data, handle, indent=1, default=_json_default), text=True)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


class _Unreadable(Exception):
    """A stored file that is there but is not what it should be; the message says why."""


def read_json(path: Path) -> Any:
    """The JSON in ``path`` (which may be ``null``): ``FileNotFoundError`` if there is no such file,
    ``_Unreadable`` if it is not whole JSON (cut short by a full disk or a run killed by an older version,
    or edited by hand), a ``ValueError`` for the CLI if it cannot be read at all (permissions, a folder)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise
    except OSError as error:
        raise ValueError(f"cannot read {path}: {error.strerror or error}") from None
    except ValueError as error:  # not UTF-8
        raise _Unreadable(f"not text: {error}") from None
    try:
        return json.loads(text)
    except ValueError as error:
        raise _Unreadable(f"not whole JSON: {error}") from None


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
    except _Unreadable as error:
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
    """The experiment in ``path`` (an ``experiment.json``), ``None`` if there is none, else ``_Unreadable``."""
    try:
        stored = read_json(path)
    except FileNotFoundError:
        return None
    if not isinstance(stored, dict) or not isinstance(stored.get("experiment"), dict):
        raise _Unreadable(f"{_json_type(stored)}, not an object with an 'experiment'")
    try:
        return Experiment.from_dict(stored["experiment"])
    except (TypeError, ValueError) as error:
        raise _Unreadable(f"its experiment is not valid: {error}") from None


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
    except _Unreadable as error:
        log(f"{path} is unreadable ({error}): recomputing it")
        return None
    return data


def _check_result(data: Any, experiment: Experiment, seed: int, path: Path) -> None:
    """Raise ``_Unreadable`` if ``data`` is not a whole result of ``seed`` of ``experiment`` that
    ``summarise`` and the plots can read (``ExperimentMismatch`` if it is another experiment's)."""
    if not isinstance(data, dict):
        raise _Unreadable(f"{_json_type(data)}, not a result object")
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
        raise _Unreadable(f"results version {version!r}, this mo-lcs-envs reads {RESULTS_VERSION}")
    if fingerprint is None:
        raise _Unreadable("no experiment fingerprint")
    if data.get("seed") != seed:
        raise _Unreadable(f"it holds seed {data.get('seed')!r}")
    if data.get("complete") is not True:
        raise _Unreadable("not marked complete")
    curve, checkpoints = data.get("curve"), experiment.checkpoints
    if not isinstance(curve, list) or len(curve) != len(checkpoints):
        rows = f"{len(curve)} row(s)" if isinstance(curve, list) else f"a {type(curve).__name__}"
        raise _Unreadable(f"its curve has {rows}, the experiment {len(checkpoints)} checkpoints")
    key_name = experiment.checkpoint_key
    for row, point in zip(curve, checkpoints, strict=True):
        if not isinstance(row, dict) or row.get(key_name) != point:
            raise _Unreadable(f"its curve has no row for {key_name} {point} where one is due")
        for key in (*SUMMARISED, *PLOTTED):
            if key in row and not _is_numbers(row[key]):
                raise _Unreadable(f"{key} at {key_name} {point} is {_short(row[key])}, not a number")
    for key in ("learn_seconds", "eval_seconds"):
        if key in data and not _is_number(data[key]):
            raise _Unreadable(f"{key} is {_short(data[key])}, not a number")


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


# ------------------------------------------------------------------ one seed
class StepCounter(gym.Wrapper):
    """Counts the env steps an agent takes while learning, whatever the agent reports."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.steps = 0
        self.episodes = 0

    def step(self, action):
        result = self.env.step(action)
        self.steps += 1
        if result[2] or result[3]:
            self.episodes += 1
        return result


def make_learning_env(experiment: Experiment) -> tuple[gym.Env, dict[str, Any]]:
    """The env the agent learns in and the agent's own config: ``agent_config["scalarize_weights"]``
    (required by agents that learn scalar rewards, such as XCS) wraps the env in MO-Gymnasium's
    ``LinearReward``."""
    env = experiment.make_env()
    config = dict(experiment.agent_config)
    weights = config.pop("scalarize_weights", None)
    vector = getattr(env.unwrapped, "reward_dim", 1) > 1
    if vector and (weights is not None or agents_registry.needs_scalar_reward(experiment.agent)):
        from mo_gymnasium.wrappers import LinearReward  # pyright: ignore[reportPrivateImportUsage]

        if weights is None:
            raise ValueError(
                f"agent {experiment.agent!r} learns a scalar reward: give agent_config['scalarize_weights'] "
                "(on the command line: --config '{\"scalarize_weights\": [0.5, 0.5]}') "
                f"for the {env.unwrapped.reward_dim} objectives of {experiment.env_id}"
            )
        env = LinearReward(env, weight=np.asarray(weights, dtype=np.float32))
    return StepCounter(env), config


def check_eval_env(experiment: Experiment, env: gym.Env, eval_env: gym.Env) -> None:
    """An agent learned in ``env`` must be able to act in ``eval_env``: the same observation and action
    spaces and reward dimension, else a ``ValueError`` naming what differs. Checked once before any seed
    learns: otherwise a learner fails at its first evaluation, after seed 0 has learned, and an agent
    that ignores its observations (``random``) is scored on the other env without a word."""
    if experiment.eval_env_id is None:
        return
    differences = [
        f"{what} {ours} in {experiment.env_id}, {theirs} in {experiment.eval_env_id}"
        for what, ours, theirs in (
            ("observation space", env.observation_space, eval_env.observation_space),
            ("action space", env.action_space, eval_env.action_space),
            (
                "reward dimension",
                getattr(env.unwrapped, "reward_dim", 1),
                getattr(eval_env.unwrapped, "reward_dim", 1),
            ),
        )
        if ours != theirs
    ]
    if differences:
        # one line, however a space prints its bounds
        differences = [" ".join(d.split()) for d in differences]
        raise ValueError(
            f"cannot score on the eval env {experiment.eval_env_id} an agent that learns in "
            f"{experiment.env_id}: {'; '.join(differences)}"
        )


def learn_until(agent: Any, env: StepCounter, experiment: Experiment, checkpoint: int, done: int) -> None:
    """Train ``agent`` in ``env`` from ``done`` to ``checkpoint`` (problems or steps, by the budget).

    A step budget goes to ``learn(env, n_steps=n)`` when the agent takes one (the steps still missing,
    so an earlier overshoot is made up); an agent that counts problems only learns one problem at a
    time until ``env`` has counted the steps, passing the checkpoint by less than one episode (the
    curve records the steps it took)."""
    if experiment.steps is None:
        agent.learn(env, checkpoint - done)
        return
    if agents_registry.learns_steps(agent):
        if checkpoint > env.steps:
            agent.learn(env, n_steps=checkpoint - env.steps)
        return
    while env.steps < checkpoint:
        before = env.steps
        agent.learn(env, 1)
        if env.steps == before:
            raise ValueError(
                f"agent {experiment.agent!r}: learn(env, 1) took no env step, so a step budget cannot be "
                "met (give it a problem budget, or a learn(env, n_problems, *, n_steps) that takes one)"
            )


def run_seed(
    experiment_data: Mapping[str, Any],
    seed: int,
    media_dir: str | None = None,
    report: Callable[[str, int], None] | None = None,
    threads: int | None = DEFAULT_THREADS,
) -> dict[str, Any]:
    """Learn and evaluate one seed; returns the seed's results (the caller writes them).

    ``report(kind, n)`` is told of progress: ``("learn", problems or steps)`` and ``("eval", 1)``.
    ``media_dir``: also record the policy map and write the rollout video there (done for one seed).
    ``threads``: torch's thread count while the seed runs (:mod:`mo_lcs_envs.benchmark.threads`;
    ``None`` leaves it). An agent's ``close()``, if it has one, is called at the end.
    """
    experiment = Experiment.from_dict(experiment_data)
    env, config = make_learning_env(experiment)
    eval_env = experiment.make_env(evaluation=True)
    reward_dim = getattr(eval_env.unwrapped, "reward_dim", 1)
    weights = check_weights(experiment.weights, reward_dim)  # a scalar env: its one weight [[1.0]]
    agent = agents_registry.make_agent(experiment.agent, env, seed, config)
    restore_threads = pin_torch(threads)  # after the agent is built: it imports torch, if it uses it
    try:
        return _learn_and_score(experiment, seed, agent, env, eval_env, weights, media_dir, report)
    finally:
        restore_threads()
        if callable(getattr(agent, "close", None)):
            agent.close()


def _learn_and_score(
    experiment: Experiment,
    seed: int,
    agent: Any,
    env: StepCounter,
    eval_env: gym.Env,
    weights: np.ndarray,
    media_dir: str | None,
    report: Callable[[str, int], None] | None,
) -> dict[str, Any]:
    env.reset(seed=seed)
    can_learn = agents_registry.learns(agent) and experiment.budget > 0
    curve = []
    learned = 0
    learn_seconds = eval_seconds = 0.0
    for checkpoint in experiment.checkpoints:
        if checkpoint > learned and can_learn:
            start = time.perf_counter()
            learn_until(agent, env, experiment, checkpoint, learned)
            learn_seconds += time.perf_counter() - start
            if report:
                report("learn", checkpoint - learned)
        learned = checkpoint
        start = time.perf_counter()
        # an agent's own set from every open cell at the final snapshot, from the start cell before
        last = checkpoint == experiment.checkpoints[-1]
        metrics = evaluate(agent, eval_env, weights, experiment.gamma, set_every_cell=last)
        eval_seconds += time.perf_counter() - start
        if report:
            report("eval", 1)
        row = {experiment.checkpoint_key: checkpoint, "env_steps": env.steps, "episodes": env.episodes}
        curve.append({**row, **metrics})
    result: dict[str, Any] = {
        "version": RESULTS_VERSION,
        "fingerprint": experiment.fingerprint(),
        "seed": seed,
        "complete": True,
        "learned": can_learn,
        "curve": curve,
        "learn_seconds": learn_seconds,
        "eval_seconds": eval_seconds,
    }
    if media_dir is not None:
        from mo_lcs_envs.benchmark import media

        # the map reads the env's own observations, so it needs an env without observation wrappers
        result["policy_map"] = None if experiment.wrappers else media.policy_map(agent, eval_env, weights)
        result["rollout_video"] = media.rollout_video(agent, experiment, weights, Path(media_dir))
    return result


# ------------------------------------------------------------------ backends
def _run_local(
    experiment: Experiment,
    seeds: Sequence[int],
    media_seed: int | None,
    out: Path,
    workers: int,
    on_done,
    progress,
    threads: int | None = DEFAULT_THREADS,
):
    data = experiment.to_dict()
    failure: BaseException | None = None  # the first seed that raised; the others still run and are kept
    if workers <= 1 or len(seeds) == 1:
        for seed in seeds:
            media = str(out) if seed == media_seed else None
            # the lambda is called at once, inside this iteration
            failure = _deliver(
                lambda: run_seed(data, seed, media, progress.update, threads),  # noqa: B023
                on_done,
                failure,
            )
        if failure is not None:
            raise failure
        return
    import multiprocessing

    context = multiprocessing.get_context("spawn")  # fork and pygame/threads do not mix
    # the workers inherit the thread-count variables: their libraries read them when they load
    with worker_environment(threads), context.Manager() as manager:
        queue = manager.Queue()
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_signals)
        try:
            pending = {
                pool.submit(_queued_run, data, seed, str(out) if seed == media_seed else None, queue, threads)
                for seed in seeds
            }
            while pending:
                _drain(queue, progress)
                done = {f for f in pending if f.done()}
                for future in done:
                    failure = _deliver(future.result, on_done, failure)
                pending -= done
                if pending:
                    time.sleep(0.05)
            _drain(queue, progress)
        except BaseException:
            _stop(pool)  # interrupted: queued seeds are dropped, running ones stopped, finished ones kept
            raise
        pool.shutdown()
    if failure is not None:
        raise failure


def _deliver(fetch: Callable[[], dict[str, Any]], on_done, failure: BaseException | None):
    """``on_done(fetch())``; if the seed raised, keep the first such error instead, so that the other
    seeds still finish and are saved (the backends raise it after the last one)."""
    try:
        result = fetch()
    except Exception as error:
        return failure or error
    on_done(result)
    return failure


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued seeds and terminate the workers, so an interrupt returns at once and leaves no
    process writing into the run's folder."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own workers
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()  # the worker unwinds its seed (``_worker_signals``) and exits
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():  # stuck in native code that does not return to Python: stop it hard
            process.kill()
            process.join(timeout=5)


def _worker_signals() -> None:
    """A pool worker leaves Ctrl-C (sent to the whole process group) to the main process, which stops
    it with SIGTERM (``_stop``); SIGTERM then unwinds the seed, so the file being written (the video:
    its temporary, its ffmpeg) is cleaned up rather than left behind, and the worker exits."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_worker)


def _exit_worker(signum, frame) -> None:
    raise SystemExit(128 + signum)  # between seeds, multiprocessing exits on it without a traceback


def _queued_run(data, seed, media, queue, threads):
    try:
        return run_seed(data, seed, media, lambda kind, n: queue.put((kind, n)), threads)
    except SystemExit as stop:
        # the pool would report it as the seed's error and wait for the next seed: exit, unwound
        os._exit(stop.code if isinstance(stop.code, int) else 1)


def _drain(queue, progress) -> None:
    while True:
        try:
            kind, n = queue.get_nowait()
        except Exception:  # queue.Empty from the manager proxy
            return
        progress.update(kind, n)


def _run_ray(
    experiment: Experiment,
    seeds: Sequence[int],
    media_seed: int | None,
    out: Path,
    workers: int,
    on_done,
    progress,
    threads: int | None = DEFAULT_THREADS,
):
    try:
        import ray
    except ImportError:
        raise ValueError("--backend ray needs Ray: pip install 'mo-lcs-envs[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
    try:
        remote: Any = ray.remote(run_seed)  # pyright cannot see through Ray's decorator overloads
        variables = thread_variables(threads)
        if variables:  # Ray's workers load their libraries with these set
            remote = remote.options(runtime_env={"env_vars": variables})
        data = experiment.to_dict()
        refs = {
            remote.remote(data, seed, str(out) if seed == media_seed else None, None, threads): seed
            for seed in seeds
        }
        pending = list(refs)
        failure: BaseException | None = None  # as in the local backend: the other seeds are kept
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                progress.update("learn", experiment.budget)
                progress.update("eval", len(experiment.checkpoints))
                failure = _deliver(lambda: ray.get(ref), on_done, failure)  # noqa: B023  (called at once)
        if failure is not None:
            raise failure
    finally:
        if started_here:
            ray.shutdown()


BACKENDS = {"local": _run_local, "ray": _run_ray}


# ------------------------------------------------------------------ the whole run
class _Progress:
    """Two bars, learning problems and evaluation snapshots, over all pending seeds (tqdm if installed)."""

    def __init__(self, total_learning: int, total_evals: int, enabled: bool, unit: str = "problems") -> None:
        self.bars: dict[str, Any] = {}
        if not enabled:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return
        short = "pb" if unit == "problems" else "st"
        self.bars["learn"] = tqdm(total=total_learning, desc=f"learning  ({unit})", unit=short, position=0)
        self.bars["eval"] = tqdm(total=total_evals, desc="evaluation (snapshots)", unit="ev", position=1)

    def update(self, kind: str, n: int) -> None:
        if kind in self.bars:
            self.bars[kind].update(n)

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()


def run(
    experiment: Experiment,
    out: str | Path,
    *,
    backend: str = "local",
    workers: int | None = None,
    progress: bool = True,
    log: Callable[[str], None] = print,
    plots: bool = True,
    threads: int | None = DEFAULT_THREADS,
) -> dict[str, Any]:
    """Run every seed of ``experiment`` into ``out`` (reusing finished seeds) and summarise it.

    Each worker runs torch, OpenMP and BLAS with ``threads`` threads (one by default; ``None``: the
    libraries' own defaults, usually one per core); a thread-count variable the user has set wins
    (:mod:`mo_lcs_envs.benchmark.threads`)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
    check_threads(threads)
    agents_registry.check_agent(experiment.agent)
    for env_id in (experiment.env_id, experiment.eval_env_id):
        if env_id is not None and env_id not in gym.registry:
            raise ValueError(f"unknown env id {env_id!r}; `mo-lcs list` shows the registered ids")
    try:  # fail on bad kwargs, wrappers or weights before anything is written
        probe = experiment.make_env(evaluation=True)
    except TypeError as error:  # an unknown env keyword or a wrapper that does not fit: the error names it
        raise ValueError(
            f"cannot make {experiment.eval_env_id or experiment.env_id} with env_kwargs="
            f"{dict(experiment.env_kwargs)} and wrappers={list(experiment.wrappers)}: {error}"
        ) from None
    if experiment.weights is not None:
        check_weights(experiment.weights, getattr(probe.unwrapped, "reward_dim", 1))
    learning_env, config = make_learning_env(experiment)
    check_eval_env(experiment, learning_env, probe)
    probe.close()
    # build the agent once, so a bad agent_config fails here, before experiment.json is written
    probe_agent = agents_registry.make_agent(experiment.agent, learning_env, experiment.seeds[0], config)
    if callable(getattr(probe_agent, "close", None)):
        probe_agent.close()
    learning_env.close()
    out_dir = prepare_out_dir(experiment, out)
    results: dict[int, dict[str, Any]] = {}
    for seed in experiment.seeds:
        data = finished_seed(out_dir, experiment, seed, log)
        if data is not None:
            results[seed] = data
    if results:
        log(f"reusing the finished results of seed(s) {', '.join(map(str, sorted(results)))} in {out_dir}")
    new = [s for s in experiment.seeds if s not in results]
    pending = list(new)
    media_seed = experiment.seeds[0] if experiment.seeds[0] in new or _video_missing(out_dir) else None
    if media_seed is not None and media_seed not in new:
        pending.insert(0, media_seed)  # the video needs the learned agent: relearn that seed once
    workers = workers or min(len(pending), os.cpu_count() or 1) or 1

    def on_done(result: dict[str, Any]) -> None:
        stored = results.get(result["seed"])
        if stored is not None:
            # relearned only to draw the video: the stored numbers are what the summary was made of (an
            # agent that is not deterministic would give others), so they stay; only the media fields,
            # which describe the files just drawn, are taken from the new run
            media = {key: result[key] for key in MEDIA_FIELDS if key in result}
            if any(stored.get(key) != value for key, value in media.items()):
                stored.update(media)
                write_json_atomic(seed_path(out_dir, result["seed"]), stored)
            return
        write_json_atomic(seed_path(out_dir, result["seed"]), result)
        results[result["seed"]] = result

    if new:
        log(
            f"running seed(s) {', '.join(map(str, new))} of {experiment.name or experiment.env_id} "
            f"({experiment.agent}, {experiment.budget} {experiment.budget_unit}, backend {backend}, "
            f"{workers} worker(s))"
        )
    if media_seed is not None and media_seed not in new:
        log(f"relearning seed {media_seed} for the rollout video (its stored result is kept)")
    if pending:
        bars = _Progress(
            len(pending) * experiment.budget,
            len(pending) * len(experiment.checkpoints),
            progress,
            experiment.budget_unit,
        )
        try:
            BACKENDS[backend](experiment, pending, media_seed, out_dir, workers, on_done, bars, threads)
        finally:
            bars.close()
    summary = summarise(experiment, [results[s] for s in experiment.seeds])
    write_json_atomic(out_dir / "summary.json", summary)
    if plots:
        from mo_lcs_envs.benchmark import plots as plotting

        summary["plots"] = plotting.write_all(
            experiment, summary, [results[s] for s in experiment.seeds], out_dir
        )
        write_json_atomic(out_dir / "summary.json", summary)
    return summary


def _video_missing(out_dir: Path) -> bool:
    """Whether the rollout video could be written but is not there (then seed 0 is relearned for it);
    without Pillow or an MP4 encoder it never can be, and the seed is not relearned at every rerun."""
    from importlib.util import find_spec

    from mo_lcs_envs.rendering import mp4_available

    if (out_dir / "rollout.gif").exists() or (out_dir / "rollout.mp4").exists():
        return False
    return find_spec("PIL") is not None or mp4_available()


def summarise(experiment: Experiment, seed_results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Mean, standard deviation, min and max over seeds of every metric at every checkpoint."""
    curves = [r["curve"] for r in seed_results]
    checkpoints = []
    for i, point in enumerate(experiment.checkpoints):
        row: dict[str, Any] = {experiment.checkpoint_key: point}
        for metric in SUMMARISED:
            values = [c[i][metric] for c in curves if metric in c[i]]
            if not values:
                continue
            array = np.asarray(values, dtype=np.float64)
            row[metric] = {
                "mean": np.mean(array, axis=0).tolist(),
                "std": np.std(array, axis=0).tolist(),
                "min": np.min(array, axis=0).tolist(),
                "max": np.max(array, axis=0).tolist(),
            }
        checkpoints.append(row)
    learn = sum(r.get("learn_seconds", 0.0) for r in seed_results)
    evaluation = sum(r.get("eval_seconds", 0.0) for r in seed_results)
    return {
        "experiment": experiment.to_dict(),
        "seeds": [r["seed"] for r in seed_results],
        "checkpoints": checkpoints,
        "final": checkpoints[-1],
        "learn_seconds": learn,
        "eval_seconds": evaluation,
        "eval_share": evaluation / (learn + evaluation) if learn + evaluation > 0 else math.nan,
    }


def format_table(summary: Mapping[str, Any], thesis: Mapping[str, str] | None = None) -> str:
    """The final table: each metric's mean ± std over seeds, with the thesis' figure where there is one.
    %OP is printed in percent, as the thesis gives it ("100 %"); ``summary.json`` keeps the fraction."""
    final = summary["final"]
    thesis = dict(thesis or summary["experiment"].get("thesis") or {})
    n = len(summary["seeds"])
    rows = [("metric", "ours", "thesis")]
    for metric in SUMMARY_METRICS:
        if metric not in final:
            continue
        scale, label = (100, "op (%)") if metric == "op" else (1, metric)
        mean, std, low, high = (_fmt(scale * final[metric][k]) for k in ("mean", "std", "min", "max"))
        rows.append((label, f"{mean} ± {std} ({low} .. {high})", thesis.get(metric, "")))
    if "op_per_weight" in final:
        per = final["op_per_weight"]["mean"]
        rows.append(("op per weight (%)", " ".join(_fmt(100 * v) for v in per), ""))
    if "steps_per_weight" in final:  # the greedy episode from the start: CoinRun's decisions to the coin
        per = final["steps_per_weight"]["mean"]
        rows.append(("steps per weight", " ".join(_fmt(v) for v in per), thesis.get("steps", "")))
    width = [max(len(row[i]) for row in rows) for i in range(2)]
    table = [f"{name:<{width[0]}}  {ours:<{width[1]}}  {figure}".rstrip() for name, ours, figure in rows]
    lines = [f"{_when(final)}, {n} seed(s): mean ± std (min .. max)", table[0]]
    lines += ["-" * max(map(len, table)), *table[1:]]
    lines += _recall_table(final)
    lines.append(
        f"time: learning {summary['learn_seconds']:.1f} s, evaluation {summary['eval_seconds']:.1f} s "
        f"({100 * summary['eval_share']:.0f} % evaluation)"
    )
    return "\n".join(lines)


def _when(final: Mapping[str, Any]) -> str:
    """What the agent had learned at the final snapshot: "after 1000 problems", "after 20,000 env steps
    (312 problems)", or "pre-trained" for an agent scored without learning."""
    if "step" in final:
        episodes = final.get("episodes", {}).get("mean")
        problems = "" if episodes is None else f" ({episodes:,.0f} problems on average)"
        return f"after {final['step']:,} env steps{problems}"
    if final["problem"] == 0:
        return "pre-trained (scored without learning)"
    return f"after {final['problem']} problems"


def _recall_table(final: Mapping[str, Any]) -> list[str]:
    """The rows of :data:`RECALL_ROWS` that were measured, full front and CCS side by side."""
    rows = [
        (label, *(_mean_std(final[key]) if key in final else "-" for key in keys))
        for label, *keys in RECALL_ROWS
        if any(key in final for key in keys)
    ]
    if not rows:
        return []
    rows.insert(0, ("front recall", "full front", "convex coverage set"))
    width = [max(len(row[i]) for row in rows) for i in range(2)]
    table = [f"{label:<{width[0]}}  {full:<{width[1]}}  {ccs}".rstrip() for label, full, ccs in rows]
    return ["", table[0], "-" * max(map(len, table)), *table[1:]]


def _mean_std(stats: Mapping[str, Any]) -> str:
    return f"{_fmt(stats['mean'])} ± {_fmt(stats['std'])}"


def _fmt(value: Any) -> str:
    value = float(value)
    if value != value:
        return "nan"
    if abs(value) < NOISE:
        return "0"
    if abs(value) >= 1000:
        return f"{value:,.0f}"
    return f"{value:.3g}" if abs(value) < 10 else f"{value:.1f}"
