"""The ``mo-lcs`` command: list the envs, benchmark an agent, score a trained one, render a rollout,
reproduce the thesis.

Every user error (an unknown agent or env, ``--problems -1``, bad weights, an out dir that is a file)
is one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

USAGE_ERROR = 2
DESCRIPTION = (
    "The mo-lcs command: list the envs, benchmark an agent, score a trained one, render a rollout, "
    "reproduce the thesis."
)


class UsageError(Exception):
    """A mistake in what the user asked for: reported in one line, exit code 2."""


def _int_from(minimum: int):
    kind = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected {kind}, got {value}")
        return value

    return parse


_positive_int = _int_from(1)
_count = _int_from(0)


def _weights(text: str) -> tuple[tuple[float, ...], ...]:
    """``"0.1,0.9;0.5,0.5"`` -> ((0.1, 0.9), (0.5, 0.5))."""
    try:
        return tuple(tuple(float(x) for x in row.split(",")) for row in text.split(";") if row.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"weights are rows of numbers like '0.1,0.9;0.5,0.5', got {text!r}"
        ) from None


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line (the usage text stays behind ``--help``)."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(USAGE_ERROR, f"{self.prog}: error: {message} (see --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mo-lcs", description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)

    sub.add_parser("list", help="every registered id, its reward space and description line")

    bench = sub.add_parser("bench", help="learn and evaluate an agent on an env over several seeds")
    bench.add_argument("--agent", required=True, help="a registered agent name or module:Class")
    bench.add_argument("--env", required=True, help="a registered env id")
    bench.add_argument("--eval-env", default=None, help="score on this env instead (a generalisation test)")
    budget = bench.add_mutually_exclusive_group()
    budget.add_argument(
        "--problems",
        type=_count,
        default=None,
        help="learning problems per seed (default 1000; 0: score only)",
    )
    budget.add_argument("--steps", type=_positive_int, default=None, help="or a budget of env steps per seed")
    bench.add_argument("--seeds", type=_positive_int, default=3, help="number of seeds (0 .. K-1)")
    bench.add_argument(
        "--eval-every",
        type=_positive_int,
        default=None,
        help="problems (or steps) between evaluations (default 50 problems, or a tenth of --steps)",
    )
    _scoring_arguments(bench)
    bench.add_argument("--out", required=True, help="output folder (results, plots, rollout video)")
    bench.add_argument("--backend", choices=("local", "ray"), default="local")
    bench.add_argument("--workers", type=_positive_int, default=None, help="parallel seeds (default: cores)")
    _threads_argument(bench)
    bench.add_argument("--no-progress", action="store_true", help="no progress bars")

    score = sub.add_parser("score", help="score a trained agent once, without learning (pre-trained)")
    score.add_argument("--agent", required=True, help="a registered agent name or module:Class")
    score.add_argument("--env", required=True, help="a registered env id")
    score.add_argument("--agent-file", default=None, help="an agent saved with agent.save(path)")
    _scoring_arguments(score)
    score.add_argument("--seed", type=int, default=0, help="the seed the agent is built with")
    score.add_argument("--out", default=None, help="also write the scores to this JSON file")

    render = sub.add_parser("render", help="render a rollout of an env (and a saved agent) to a GIF")
    render.add_argument("--env", required=True)
    render.add_argument("--agent", default=None, help="the registered agent name of --agent-file")
    render.add_argument("--agent-file", default=None, help="an agent saved with agent.save(path)")
    render.add_argument("--weights", type=_weights, default=None, help="one or more weights")
    render.add_argument(
        "--config", default="{}", help="the agent's config as JSON (an agent built from the env)"
    )
    render.add_argument("--env-kwargs", default="{}", help="gym.make kwargs as JSON")
    render.add_argument("--seed", type=int, default=0)
    render.add_argument("--out", required=True, help="the GIF or MP4 to write (by its suffix)")

    sub.add_parser("experiments", help="the thesis' experiments, with their citations")

    reproduce = sub.add_parser("reproduce", help="run one of the thesis' experiments")
    reproduce.add_argument("name")
    reproduce.add_argument("--out", default=None, help="output folder (default: runs/NAME)")
    reproduce.add_argument(
        "--seeds", type=_positive_int, default=None, help="fewer seeds than the thesis' 30"
    )
    reproduce.add_argument("--backend", choices=("local", "ray"), default="local")
    reproduce.add_argument("--workers", type=_positive_int, default=None)
    _threads_argument(reproduce)
    reproduce.add_argument("--no-progress", action="store_true")
    return parser


def _scoring_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--gamma", type=float, default=1.0, help="discount of the evaluation returns")
    parser.add_argument(
        "--weights", type=_weights, default=None, help="evaluation weights, '0.1,0.9;0.5,0.5'"
    )
    parser.add_argument("--config", default="{}", help="the agent's config as JSON, e.g. '{\"n\": 2000}'")
    parser.add_argument("--env-kwargs", default="{}", help="gym.make kwargs as JSON")


def _threads_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--threads",
        type=_count,
        default=1,
        help="threads of torch, OpenMP and BLAS in each worker (default 1; 0: the libraries' defaults)",
    )


def _json_arg(text: str, name: str) -> dict:
    try:
        value = json.loads(text)
    except ValueError as error:
        raise UsageError(f"{name} is not valid JSON: {error}") from None
    if not isinstance(value, dict):
        raise UsageError(f"{name} must be a JSON object, got {text!r}")
    return value


def cmd_list() -> None:
    import gymnasium as gym

    import mo_lcs_envs

    rows = []
    for env_id in mo_lcs_envs.ENV_IDS:
        env = gym.make(env_id)
        space = getattr(env.unwrapped, "reward_space", None)
        reward = (
            "scalar"
            if space is None or space.shape == ()
            else f"{space.low.tolist()} .. {space.high.tolist()}"
        )
        doc = (type(env.unwrapped).__doc__ or "").strip().splitlines()
        rows.append((env_id, reward, doc[0] if doc else ""))
        env.close()
    width = [max(len(r[i]) for r in rows) for i in range(2)]
    for env_id, reward, summary in rows:
        print(f"{env_id:<{width[0]}}  {reward:<{width[1]}}  {summary}")


def _run(experiment, out, backend, workers, progress, threads) -> None:
    from mo_lcs_envs.benchmark import runner

    summary = runner.run(
        experiment, out, backend=backend, workers=workers, progress=progress, threads=threads or None
    )
    print()
    print(runner.format_table(summary))
    print(f"\nresults, plots and video in {out}:")
    for path in [*summary.get("plots", []), str(Path(out) / "summary.json")]:
        print(f"  {path}")
    for video in ("rollout.gif", "rollout.mp4"):
        if (Path(out) / video).exists():
            print(f"  {Path(out) / video}")


def cmd_bench(args) -> None:
    from mo_lcs_envs.benchmark.experiment import Experiment

    experiment = Experiment(
        env_id=args.env,
        eval_env_id=args.eval_env,
        agent=args.agent,
        problems=args.problems,
        steps=args.steps,
        seeds=tuple(range(args.seeds)),
        eval_every=args.eval_every,
        gamma=args.gamma,
        env_kwargs=_json_arg(args.env_kwargs, "--env-kwargs"),
        agent_config=_json_arg(args.config, "--config"),
        weights=args.weights,
    )
    _run(experiment, args.out, args.backend, args.workers, not args.no_progress, args.threads)


def _make_env(env_id: str, env_kwargs: str, **kwargs):
    """``gym.make(env_id, **--env-kwargs, **kwargs)``, with a one-line error for an unknown id or keyword."""
    import gymnasium as gym

    import mo_lcs_envs  # noqa: F401  (registers the ids)

    if env_id not in gym.registry:
        raise UsageError(f"unknown env id {env_id!r}; `mo-lcs list` shows the registered ids")
    values = _json_arg(env_kwargs, "--env-kwargs")
    try:
        return gym.make(env_id, **values, **kwargs)
    except TypeError as error:  # an unknown keyword: the env's own words
        raise UsageError(f"cannot make {env_id} with --env-kwargs {values}: {error}") from None


def _trained_agent(args, env):
    """The agent ``score`` and ``render`` use: loaded from ``--agent-file`` (``load_agent``), else built
    by the harness' own construction (``make_agent``). The same checks as the harness': it must act, and
    ``render`` refuses an agent that learns but was not loaded (its video would show an untrained
    policy; ``score`` scores it as built, a constructor that loads its own weights)."""
    from mo_lcs_envs.benchmark import agents_registry

    config = _json_arg(args.config, "--config")
    if args.agent_file:
        if not args.agent:
            raise UsageError("--agent-file needs --agent NAME (the agent class that saved it)")
        agents_registry.check_agent(args.agent)
        if not Path(args.agent_file).is_file():
            raise UsageError(f"--agent-file {args.agent_file} does not exist")
        return agents_registry.load_agent(args.agent, args.agent_file, env, args.seed, config)
    name = args.agent or "random"
    agent = agents_registry.make_agent(name, env, args.seed, config)
    # a registered factory's agent (random) is shown as built: it has nothing to learn from a file
    built_by_factory = agents_registry.agent_class_or_none(name) is None
    if args.command == "render" and agents_registry.learns(agent) and not built_by_factory:
        _close(agent)
        raise UsageError(f"--agent {args.agent} learns: pass --agent-file with one it saved")
    return agent


def _close(agent) -> None:
    if callable(getattr(agent, "close", None)):
        agent.close()


def cmd_score(args) -> None:
    from mo_lcs_envs.benchmark import runner
    from mo_lcs_envs.benchmark.experiment import Experiment
    from mo_lcs_envs.evaluation.protocol import check_weights, evaluate

    experiment = Experiment(
        env_id=args.env, agent=args.agent, problems=0, gamma=args.gamma, weights=args.weights
    )
    env = _make_env(args.env, args.env_kwargs)
    agent = _trained_agent(args, env)
    try:
        weights = check_weights(args.weights, getattr(env.unwrapped, "reward_dim", 1))
        start = time.perf_counter()
        metrics = evaluate(agent, env, weights, args.gamma)
        seconds = time.perf_counter() - start
    finally:
        _close(agent)
    row = {"problem": 0, "env_steps": 0, "episodes": 0, **metrics}
    summary = runner.summarise(experiment, [{"seed": args.seed, "curve": [row], "eval_seconds": seconds}])
    print(runner.format_table(summary))
    if args.out:
        try:
            runner.write_json_atomic(Path(args.out), {"agent": args.agent, "env": args.env, **metrics})
        except OSError as error:
            raise UsageError(f"cannot write --out {args.out}: {error.strerror or error}") from None
        print(f"\nscores in {args.out}")


def cmd_render(args) -> None:
    import numpy as np

    from mo_lcs_envs.evaluation.protocol import check_weights
    from mo_lcs_envs.rendering import save_gif, save_mp4

    suffix = Path(args.out).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise UsageError(f"--out {args.out} must end in .gif or .mp4 (the format is taken from the suffix)")
    env = _make_env(args.env, args.env_kwargs, render_mode="rgb_array")
    reward_dim = getattr(env.unwrapped, "reward_dim", 1)
    weights = (
        check_weights(args.weights, reward_dim) if args.weights else np.full((1, reward_dim), 1 / reward_dim)
    )
    agent = _trained_agent(args, env)
    frames = []
    try:
        for w in weights:
            obs, _ = env.reset(seed=args.seed)
            frames.append(env.render())
            while True:
                obs, _, terminated, truncated, _ = env.step(agent.act(obs, w))
                frames.append(env.render())
                if terminated or truncated:
                    break
    finally:
        _close(agent)
    fps = env.metadata.get("render_fps", 4)
    try:
        path = (save_mp4 if suffix == ".mp4" else save_gif)(frames, args.out, fps=fps)
    except ImportError as error:  # no MP4 encoder installed: say which extra brings one
        raise UsageError(str(error)) from None
    except OSError as error:
        raise UsageError(f"cannot write --out {args.out}: {error.strerror or error}") from None
    print(f"wrote {path} ({len(frames)} frames, {len(weights)} weight(s))")


def cmd_experiments() -> None:
    from mo_lcs_envs.benchmark import agents_registry
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS

    width = max(len(n) for n in EXPERIMENTS)
    for name, experiment in EXPERIMENTS.items():
        ready = (
            "" if agents_registry.is_available(experiment.agent) else f"  [needs agent {experiment.agent!r}]"
        )
        print(f"{name:<{width}}  {experiment.cite}{ready}")


def cmd_reproduce(args) -> None:
    from mo_lcs_envs.benchmark import agents_registry
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS

    if args.name not in EXPERIMENTS:
        raise UsageError(f"unknown experiment {args.name!r}; `mo-lcs experiments` lists them")
    experiment = EXPERIMENTS[args.name]
    if not agents_registry.is_available(experiment.agent):
        raise UsageError(
            f"experiment {args.name!r} needs agent {experiment.agent!r}, which is not available yet "
            "(it lands with its own issue)"
        )
    if args.seeds:
        experiment = experiment.with_seeds(range(args.seeds))
    print(f"{args.name}: {experiment.cite}")
    out = args.out or f"runs/{args.name}"
    _run(experiment, out, args.backend, args.workers, not args.no_progress, args.threads)


class Terminated(KeyboardInterrupt):
    """SIGTERM (a plain ``kill``), raised in the main thread so a run stops as on Ctrl-C: its workers
    are stopped and the finished seeds kept."""


def _on_sigterm(signum, frame) -> None:
    raise Terminated


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)  # argparse itself exits 2 with one line on bad syntax
    if threading.current_thread() is not threading.main_thread():
        return _main(args)  # signal handlers belong to the main thread
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return _main(args)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _main(args) -> int:
    from mo_lcs_envs.benchmark.agents_registry import UnknownAgent
    from mo_lcs_envs.benchmark.runner import ExperimentMismatch

    try:
        if args.command == "list":
            cmd_list()
        elif args.command == "bench":
            cmd_bench(args)
        elif args.command == "score":
            cmd_score(args)
        elif args.command == "render":
            cmd_render(args)
        elif args.command == "experiments":
            cmd_experiments()
        else:
            cmd_reproduce(args)
    except (UsageError, UnknownAgent, ExperimentMismatch, ValueError) as error:
        print(f"mo-lcs {args.command}: error: {error}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt as interrupt:
        print(
            "\nmo-lcs: interrupted; finished seeds are kept and a rerun continues from them", file=sys.stderr
        )
        return 143 if isinstance(interrupt, Terminated) else 130
    except BrokenPipeError:
        # the reader went away (`mo-lcs list | head`): stop quietly, as a shell tool does. Point stdout
        # at /dev/null so that the interpreter's final flush does not raise again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, what the shell reports for a tool killed by a closed pipe
    return 0


if __name__ == "__main__":
    sys.exit(main())
