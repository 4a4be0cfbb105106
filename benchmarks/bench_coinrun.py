"""CoinRun speed: raw engine steps/s (no rendering) and full-level ``rgb_array`` frames/s.

    python benchmarks/bench_coinrun.py

Prints (1) the bare engine (``CoinRunEngine.step``), (2) the env at ``sub_actions=(1, 0)`` (one engine
step per ``env.step``, observation and info included), (3) ``rgb_array`` frames/s and the ratio of
(step + render) to step cost, for a raw engine step and for the env's default step (one decision of
9 engine steps). Targets (issue 3): >= 100k engine steps/s; rendering adds no more than 2x to the step
cost. procgen's compiled CoinRun does 12-16k steps/s with its rendering on the same 2-core machine.
"""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import time

import numpy as np

from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.env import CoinRun
from mo_lcs_envs.maps.coinrun_levels import LEVELS

N = 200_000
SEED = 0


def rate(n: int, seconds: float) -> float:
    return n / seconds


def main() -> None:
    actions = np.random.default_rng(SEED).integers(0, eng.N_ACTIONS, N).tolist()
    level = LEVELS["env1"]
    for physics in eng.PHYSICS:
        e = eng.CoinRunEngine(level.rows, physics=physics)
        e.reset(*level.start)
        t = time.perf_counter()
        for a in actions:
            e.step(a)
            if e.done:
                e.reset(*level.start)
        print(f"engine {physics:12s}: {rate(N, time.perf_counter() - t):10,.0f} engine steps/s")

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

    # The env's own step is one decision: sub_actions (4, 5) = 9 engine steps (SPEC §3).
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
