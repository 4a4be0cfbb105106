"""What each ``mo-lcs`` command does (:mod:`mo_lcs_envs.benchmark.cli` parses the command line and
reports errors): list the envs, benchmark an agent, score a trained one, render a rollout, reproduce
the thesis and write its results page."""

from __future__ import annotations

import json
import time
from pathlib import Path


class UsageError(Exception):
    """A mistake in what the user asked for: reported in one line, exit code 2."""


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
    from mo_lcs_envs.benchmark import report, runner

    summary = runner.run(
        experiment, out, backend=backend, workers=workers, progress=progress, threads=threads or None
    )
    print()
    print(report.format_table(summary))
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
    from mo_lcs_envs.benchmark.experiment import check_env_kwargs

    if env_id not in gym.registry:
        raise UsageError(f"unknown env id {env_id!r}; `mo-lcs list` shows the registered ids")
    values = check_env_kwargs(_json_arg(env_kwargs, "--env-kwargs"))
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
    from mo_lcs_envs.benchmark import report, store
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
    summary = report.summarise(experiment, [{"seed": args.seed, "curve": [row], "eval_seconds": seconds}])
    print(report.format_table(summary))
    if args.out:
        try:
            store.write_json_atomic(Path(args.out), {"agent": args.agent, "env": args.env, **metrics})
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
        try:
            agents_registry.check_agent(experiment.agent)
            ready = ""
        except agents_registry.UnknownAgent:
            ready = f"  [needs agent {experiment.agent!r}]"
        print(f"{name:<{width}}  {experiment.cite}{ready}")


def _check_available(name: str, agent: str) -> None:
    """A ``UsageError`` if the agent of experiment ``name`` cannot be built in this installation."""
    from mo_lcs_envs.benchmark import agents_registry

    try:
        agents_registry.check_agent(agent)
    except agents_registry.UnknownAgent as error:
        raise UsageError(
            f"experiment {name!r} needs agent {agent!r}, which is not available yet: {error}"
        ) from None


def cmd_reproduce(args) -> None:
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS

    if args.all:
        if args.name:
            raise UsageError("give an experiment NAME or --all, not both")
        _reproduce_all(args)
        return
    if not args.name:
        raise UsageError("give an experiment NAME (`mo-lcs experiments` lists them) or --all")
    if args.max_problems is not None or args.limit or args.page:
        raise UsageError(
            "--max-problems, --limit and --page are for --all (one experiment runs at its own budget)"
        )
    if args.name not in EXPERIMENTS:
        raise UsageError(f"unknown experiment {args.name!r}; `mo-lcs experiments` lists them")
    experiment = EXPERIMENTS[args.name]
    _check_available(args.name, experiment.agent)
    if args.seeds:
        experiment = experiment.with_seeds(range(args.seeds))
    print(f"{args.name}: {experiment.cite}")
    out = args.out or f"runs/{args.name}"
    _run(experiment, out, args.backend, args.workers, not args.no_progress, args.threads)


def _reproduce_all(args) -> None:
    """Every experiment, one after the other, into ``--out``/NAME, then the results page if ``--page``."""
    from mo_lcs_envs.benchmark import report, results, runner
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS

    names = []
    for name, experiment in EXPERIMENTS.items():
        try:
            _check_available(name, experiment.agent)
            names.append(name)
        except UsageError as error:  # the others run; the page says it did not
            print(f"skipped: {error}")
    out = Path(args.out or "runs")
    seeds = args.seeds or results.ALL_SEEDS

    def run(experiment, folder):
        summary = runner.run(
            experiment, folder, backend=args.backend, workers=args.workers, progress=not args.no_progress,
            threads=args.threads or None,
        )  # fmt: skip
        print(report.format_table(summary))

    start = time.perf_counter()
    plan = results.run_all(
        out, seeds=seeds, max_problems=args.max_problems, limits=args.limit or (), names=names, run=run
    )
    failed = [n for n, e in plan["experiments"].items() if e["status"] != "done"]
    print(f"\n{len(plan['experiments']) - len(failed)} experiment(s) done, {len(failed)} failed, in "
          f"{time.perf_counter() - start:.0f} s; results in {out}")  # fmt: skip
    if args.page:
        for path in results.write_pages(out, args.page):
            print(f"  {path}")


def cmd_results(args) -> None:
    from mo_lcs_envs.benchmark import results

    if not Path(args.runs).is_dir():
        raise UsageError(
            f"{args.runs} is not a folder of runs (`mo-lcs reproduce --all --out DIR` makes one)"
        )
    try:
        written = results.write_pages(args.runs, args.out, args.agents_dir)
    except OSError as error:
        raise UsageError(f"cannot write {args.out}: {error.strerror or error}") from None
    for path in written:
        print(f"wrote {path}")
