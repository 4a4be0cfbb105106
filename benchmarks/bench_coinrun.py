"""CoinRun speed: raw engine steps/s (no rendering) and full-level ``rgb_array`` frames/s.

    python benchmarks/bench_coinrun.py
    git worktree add --detach /tmp/coinrun-base <commit>    # an earlier engine to compare with
    python benchmarks/bench_coinrun.py --baseline /tmp/coinrun-base

Prints (1) the bare engine (``CoinRunEngine.step``) for both physics, ``coinrun2018`` and ``procgen``; with
``--baseline DIR`` also the engine of the source tree ``DIR`` (its ``engine.py`` is loaded on its own, it
imports only the standard library), timed in the same process on the same actions, rounds alternating
between the two so that a busy machine slows both alike, and the ratio; (2) the env at
``sub_actions=(1, 0)`` (one engine step per ``env.step``, observation and info included), (3)
``rgb_array`` frames/s and the ratio of (step + render) to step cost, for a raw engine step and for the
env's default step (one decision of 9 engine steps). Engine figures are CPU time, the best round of
``--rounds``: on shared cores the best is the least disturbed. Targets: >= 100k engine steps/s; rendering adds no
more than 2x to the step cost. procgen's compiled CoinRun does 12-16k steps/s with its rendering on the
same 2-core machine.
"""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import argparse
import importlib.util
import time
from pathlib import Path
from types import ModuleType

import numpy as np

from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.env import CoinRun
from mo_lcs_envs.maps.coinrun_levels import LEVELS

N = 200_000
SEED = 0
ENGINE_PATH = Path("mo_lcs_envs") / "envs" / "coinrun" / "engine.py"


def rate(n: int, seconds: float) -> float:
    return n / seconds


def load_engine(tree: Path) -> ModuleType:
    """The ``engine.py`` of the source tree ``tree``, as a module of its own."""
    path = tree / ENGINE_PATH
    if not path.is_file():
        raise SystemExit(f"--baseline: no {ENGINE_PATH} under {tree}")
    spec = importlib.util.spec_from_file_location("baseline_coinrun_engine", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def engine_rate(module: ModuleType, physics: str, actions: list[int]) -> float:
    """Engine steps/s of ``module``'s ``CoinRunEngine`` on Env1, restarting at every episode end."""
    level = LEVELS["env1"]
    e = module.CoinRunEngine(level.rows, physics=physics)
    e.reset(*level.start)
    t = time.process_time()  # this process's CPU time: other jobs on shared cores do not count
    for a in actions:
        e.step(a)
        if e.done:
            e.reset(*level.start)
    return rate(len(actions), time.process_time() - t)


def engines(actions: list[int], rounds: int, baseline: ModuleType | None) -> None:
    share = actions[: len(actions) // rounds]
    for physics in eng.PHYSICS:
        ours, theirs = [], []
        for _ in range(rounds):
            ours.append(engine_rate(eng, physics, share))
            if baseline is not None:
                theirs.append(engine_rate(baseline, physics, share))
        line = f"engine {physics:12s}: {max(ours):10,.0f} engine steps/s"
        if baseline is not None:
            line += f"   baseline {max(theirs):10,.0f}   ratio {max(ours) / max(theirs):.3f}"
        print(line)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--baseline", type=Path, help="a source tree whose engine to time alongside this one")
    parser.add_argument("--rounds", type=int, default=8, help="engine rounds (best kept), default 8")
    args = parser.parse_args()
    actions = np.random.default_rng(SEED).integers(0, eng.N_ACTIONS, N).tolist()
    engines(actions, args.rounds, None if args.baseline is None else load_engine(args.baseline))

    env = CoinRun("env1", sub_actions=(1, 0), max_engine_steps=10**9)
    env.reset(seed=SEED)
    n = N // 4
    t = time.perf_counter()
    for a in actions[:n]:
        if env.step(a)[2]:
            env.reset()
    step_cost = (time.perf_counter() - t) / n
    print(f"env sub_actions=(1, 0): {1 / step_cost:10,.0f} env steps/s (obs 'neighbors' + info)")

    env = CoinRun("env1", sub_actions=(1, 0), max_engine_steps=10**9, render_mode="rgb_array")
    env.reset(seed=SEED)
    env.render()
    n = N // 20
    t = time.perf_counter()
    for a in actions[:n]:
        if env.step(a)[2]:
            env.reset()
        env.render()
    both = (time.perf_counter() - t) / n
    render_cost = both - step_cost
    shape = env.render().shape
    print(f"rgb_array {shape}: {1 / render_cost:10,.0f} frames/s; step+render = {both / step_cost:.2f}x step")

    # The env's own step is one decision: sub_actions (4, 5) = 9 engine steps (thesis §5.3.3).
    decision = CoinRun("env1")
    decision.reset(seed=SEED)
    n = N // 40
    t = time.perf_counter()
    for a in actions[:n]:
        _, _, terminated, truncated, _ = decision.step(a)
        if terminated or truncated:
            decision.reset()
    decision_cost = (time.perf_counter() - t) / n
    print(
        f"env default sub_actions={decision.sub_actions}: {1 / decision_cost:10,.0f} decisions/s; "
        f"step+render = {(decision_cost + render_cost) / decision_cost:.2f}x step (target <= 2x)"
    )


if __name__ == "__main__":
    main()
