"""The ``mo-lcs`` command: list the envs, benchmark an agent, score a trained one, render a rollout,
reproduce the thesis.

Every user error (an unknown agent or env, ``--problems -1``, bad weights, an out dir that is a file)
is one line on stderr and exit code 2, never a traceback. A run that cannot go on exits 1: an error
raised inside the agent is printed with its traceback, as the agent's; a full disk is one line, and the
seeds already finished are kept. Ctrl-C exits 130, SIGTERM 143.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import traceback
from collections.abc import Sequence

from mo_lcs_envs.benchmark.commands import (
    UsageError,
    cmd_bench,
    cmd_experiments,
    cmd_list,
    cmd_render,
    cmd_reproduce,
    cmd_results,
    cmd_score,
)

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

USAGE_ERROR = 2
RUN_ERROR = 1  # the run could not go on: the agent raised, or the disk is full
DESCRIPTION = (
    "The mo-lcs command: list the envs, benchmark an agent, score a trained one, render a rollout, "
    "reproduce the thesis and write its results page."
)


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


def _limit(text: str) -> tuple[str, int, int]:
    """``"ch5-jumpblock-*:1:100"`` -> ("ch5-jumpblock-*", 1, 100)."""
    pattern, _, rest = text.rpartition(":")
    pattern, _, seeds = pattern.rpartition(":")
    try:
        values = (int(seeds), int(rest))
    except ValueError:
        values = (0, 0)
    if not pattern or min(values) < 1:
        raise argparse.ArgumentTypeError(f"expected PATTERN:SEEDS:PROBLEMS, positive counts, got {text!r}")
    return pattern, *values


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

    reproduce = sub.add_parser("reproduce", help="run one of the thesis' experiments, or all of them (--all)")
    reproduce.add_argument("name", nargs="?", default=None, help="an experiment of `mo-lcs experiments`")
    reproduce.add_argument(
        "--all", action="store_true", help="run every experiment, one after the other, into --out/NAME"
    )
    reproduce.add_argument(
        "--out", default=None, help="output folder (default: runs/NAME; with --all: runs, one folder each)"
    )
    reproduce.add_argument(
        "--seeds",
        type=_positive_int,
        default=None,
        help="seeds 0 .. K-1 (default: the experiment's, the thesis' 30; with --all: 3)",
    )
    reproduce.add_argument(
        "--max-problems",
        type=_positive_int,
        default=None,
        help="with --all: at most this many learning problems per experiment (default: each one's own)",
    )
    reproduce.add_argument(
        "--limit",
        type=_limit,
        action="append",
        default=None,
        metavar="PATTERN:SEEDS:PROBLEMS",
        help="with --all: the experiments matching the shell PATTERN at fewer seeds and problems "
        "(repeatable; the first match wins), e.g. 'ch5-jumpblock-*:1:100'",
    )
    reproduce.add_argument(
        "--page", default=None, help="with --all: then write the results page here (as `mo-lcs results`)"
    )
    reproduce.add_argument("--backend", choices=("local", "ray"), default="local")
    reproduce.add_argument("--workers", type=_positive_int, default=None)
    _threads_argument(reproduce)
    reproduce.add_argument("--no-progress", action="store_true")

    results = sub.add_parser(
        "results", help="write the results page and the agents' fragments from `reproduce --all` runs"
    )
    results.add_argument("runs", help="the --out folder of `mo-lcs reproduce --all`")
    results.add_argument(
        "--out", default="docs/results.md", help="the page to write (default: docs/results.md)"
    )
    results.add_argument(
        "--agents-dir",
        default=None,
        help="the folder of the per-agent fragments (default: agents/results beside --out)",
    )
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
        elif args.command == "results":
            cmd_results(args)
        else:
            cmd_reproduce(args)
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
    except Exception as error:
        return _report(args.command, error)
    return 0


def _report(command: str, error: Exception) -> int:
    """The exit code of ``error``, said on stderr: an error raised inside the agent with its traceback
    (whatever its type: a ``ValueError`` there is no mistake of the command line); a full disk and the
    user's mistakes in one line. Anything else is a bug of the harness: raised, with its traceback."""
    from mo_lcs_envs.benchmark.agents_registry import UnknownAgent
    from mo_lcs_envs.benchmark.store import ExperimentMismatch, StorageError
    from mo_lcs_envs.evaluation.protocol import raised_in_agent

    method = raised_in_agent(error)
    if method is not None:
        traceback.print_exception(type(error), error, error.__traceback__)
        print(
            f"mo-lcs {command}: error: the agent raised {type(error).__name__} in {method}: {error} "
            "(traceback above)",
            file=sys.stderr,
        )
        return RUN_ERROR
    if isinstance(error, StorageError):
        print(f"mo-lcs {command}: error: {error}", file=sys.stderr)
        return RUN_ERROR
    if isinstance(error, UsageError | UnknownAgent | ExperimentMismatch | ValueError):
        print(f"mo-lcs {command}: error: {error}", file=sys.stderr)
        return USAGE_ERROR
    raise error


if __name__ == "__main__":
    sys.exit(main())
