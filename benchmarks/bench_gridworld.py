"""Grid-world speed against MO-Gymnasium's Deep Sea Treasure, measured in the same run.

Both envs are made with ``gymnasium.make`` and their default wrappers, stepped with the same pre-drawn
random actions (so action sampling is not timed), in interleaved rounds; the best round of each is kept.
Targets: steps/s ratio ours / MO-Gymnasium >= 2.0; one ``rgb_array`` render of ours <= 0.1x of theirs.

    python benchmarks/bench_gridworld.py [--steps 200000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym
import mo_gymnasium
import numpy as np

import mo_lcs_envs  # noqa: F401  (registers the ids)

OURS = "MOMaze4-v0"
ANCHOR = "deep-sea-treasure-v0"  # MO-Gymnasium's


def steps_per_second(env: gym.Env, actions: list[int]) -> float:
    env.reset(seed=0)
    step, reset = env.step, env.reset
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = step(action)
        if terminated or truncated:
            reset()
    return len(actions) / (time.perf_counter() - start)


def render_seconds(env: gym.Env, renders: int) -> float:
    env.reset(seed=0)
    env.render()  # the first call builds caches (ours) or loads images (theirs): not what is measured
    start = time.perf_counter()
    for _ in range(renders):
        env.render()
    return (time.perf_counter() - start) / renders


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--renders", type=int, default=200)
    args = parser.parse_args()
    warnings.filterwarnings("ignore")

    actions = np.random.default_rng(0).integers(0, 4, args.steps).tolist()
    ours, theirs = gym.make(OURS), mo_gymnasium.make(ANCHOR)
    print(f"ours:   {ours}\nanchor: {theirs}")
    best_ours = best_theirs = 0.0
    for r in range(args.rounds):
        a = steps_per_second(ours, actions)
        b = steps_per_second(theirs, actions)
        best_ours, best_theirs = max(best_ours, a), max(best_theirs, b)
        print(f"round {r}: {OURS} {a:,.0f} steps/s   {ANCHOR} {b:,.0f} steps/s   ratio {a / b:.2f}")
    ratio = best_ours / best_theirs
    print(f"steps/s (best of {args.rounds}): {OURS} {best_ours:,.0f}, {ANCHOR} {best_theirs:,.0f}")
    print(f"STEP RATIO ours/anchor = {ratio:.2f}  (target >= 2.0: {'PASS' if ratio >= 2.0 else 'FAIL'})")

    ours_r = gym.make(OURS, render_mode="rgb_array")
    theirs_r = mo_gymnasium.make(ANCHOR, render_mode="rgb_array")
    t_ours = min(render_seconds(ours_r, args.renders) for _ in range(3))
    t_theirs = min(render_seconds(theirs_r, args.renders) for _ in range(3))
    render_ratio = t_ours / t_theirs
    print(f"rgb_array render: {OURS} {t_ours * 1e3:.3f} ms, {ANCHOR} {t_theirs * 1e3:.3f} ms")
    print(
        f"RENDER RATIO ours/anchor = {render_ratio:.3f}  (target <= 0.1: {'PASS' if render_ratio <= 0.1 else 'FAIL'})"
    )


if __name__ == "__main__":
    main()
