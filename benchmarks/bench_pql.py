"""Speed of our Pareto Q-learning against morl-baselines' ``PQL`` on MO-Gymnasium's deep-sea-treasure-v0.

Both learn the same number of episodes with the same settings (gamma 0.99, epsilon 1 -> 0.1 linearly over
100,000 steps, hypervolume action scoring with the reference point [0, -25], untried actions not
preferred, the morl-baselines defaults otherwise), and the script prints both wall times, the steps taken,
the time per step, the front each found from the start and the ratio. Target: ours >= 3x faster.

morl-baselines (which pulls torch) runs in its own venv, through a subprocess of this same file::

    python3 -m venv /tmp/venv-morlb
    /tmp/venv-morlb/bin/pip install torch==2.13.0     # first: the CPU wheel (a bare torch pulls CUDA)
    /tmp/venv-morlb/bin/pip install morl-baselines    # its pql.py imports wandb, so wandb comes too
    .venv/bin/python benchmarks/bench_pql.py --episodes 5000 --seeds 3

``--morlb-python`` points elsewhere; without that venv only our side is timed. Numba compilation and
imports are outside the timed region on both sides.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

GAMMA = 0.99
REF_POINT = (0.0, -25.0)  # MO-Gymnasium's DST reference point, in its [treasure, time] order
EPSILON = (1.0, 0.1, 100_000)  # morl-baselines PQL defaults: initial, final, decay steps
ENV_ID = "deep-sea-treasure-v0"
DEFAULT_MORLB_PYTHON = "/tmp/venv-morlb/bin/python"


def run_ours(episodes: int, seed: int) -> dict:
    import mo_gymnasium as mo_gym
    import numpy as np

    from agents._pareto import hypervolume
    from agents.pql import ParetoQLearning, ParetoQLearningConfig

    config = ParetoQLearningConfig(
        gamma=GAMMA,
        epsilon=EPSILON[0],
        epsilon_final=EPSILON[1],
        epsilon_decay_steps=EPSILON[2],
        ref_point=REF_POINT,
        try_untried=False,
    )
    env = mo_gym.make(ENV_ID)
    warm = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    warm.learn(env, 2)  # compiles (or loads the cached) kernels outside the timed region
    agent = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    start = time.perf_counter()
    history = agent.learn(env, episodes)
    seconds = time.perf_counter() - start
    front = agent.predict_front(np.zeros(2, dtype=np.int32))
    return {
        "seconds": seconds,
        "episodes": len(history.steps),
        "steps": history.total_steps,
        "front_size": len(front),
        "hypervolume": hypervolume(front, REF_POINT),
    }


def run_anchor(episodes: int, seed: int) -> dict:
    """morl-baselines' own ``PQL.train``, stopped after exactly ``episodes`` episodes (run in its venv)."""
    import gymnasium as gym
    import mo_gymnasium as mo_gym
    import numpy as np
    from morl_baselines.common.performance_indicators import hypervolume
    from morl_baselines.multi_policy.pareto_q_learning.pql import PQL

    class StopAfter(gym.Wrapper):
        # train() loops on a step budget; ending the budget at the (episodes + 1)-th reset makes its
        # unmodified loop run exactly `episodes` episodes.
        def __init__(self, env):
            super().__init__(env)
            self.resets = 0
            self.steps = 0
            self.agent = None

        def reset(self, **kwargs):
            self.resets += 1
            if self.resets > episodes:
                self.agent.global_step = 10**12
            return self.env.reset(**kwargs)

        def step(self, action):
            self.steps += 1
            return self.env.step(action)

    env = StopAfter(mo_gym.make(ENV_ID))
    agent = PQL(
        env,
        ref_point=np.array(REF_POINT),
        gamma=GAMMA,
        initial_epsilon=EPSILON[0],
        final_epsilon=EPSILON[1],
        epsilon_decay_steps=EPSILON[2],
        seed=seed,
        log=False,
    )
    env.agent = agent
    start = time.perf_counter()
    front = agent.train(total_timesteps=10**11, eval_env=mo_gym.make(ENV_ID), ref_point=np.array(REF_POINT))
    seconds = time.perf_counter() - start
    points = [np.array(p) for p in front]
    return {
        "seconds": seconds,
        "episodes": env.resets - 1,
        "steps": env.steps,
        "front_size": len(points),
        "hypervolume": float(hypervolume(np.array(REF_POINT), points)),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5000)
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..n-1, timed one after the other")
    parser.add_argument("--morlb-python", default=os.environ.get("MORLB_PYTHON", DEFAULT_MORLB_PYTHON))
    parser.add_argument("--anchor", action="store_true", help=argparse.SUPPRESS)  # the subprocess side
    parser.add_argument("--seed", type=int, default=0, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.anchor:
        print(json.dumps(run_anchor(args.episodes, args.seed)))
        return 0

    have_anchor = Path(args.morlb_python).exists()
    if not have_anchor:
        print(f"no morl-baselines venv at {args.morlb_python}: timing ours only (see this file's docstring)")
    print(f"{ENV_ID}, gamma {GAMMA}, {args.episodes} episodes per run, seeds 0..{args.seeds - 1}\n")
    columns = ("seconds", "episodes", "steps", "us/step")
    print(f"{'seed':>4} {'agent':<15} " + " ".join(f"{c:>8}" for c in columns) + f" {'front':>5} {'HV':>8}")
    totals = {"ours": [0.0, 0], "morl-baselines": [0.0, 0]}
    for seed in range(args.seeds):
        rows = [("ours", run_ours(args.episodes, seed))]
        if have_anchor:
            done = subprocess.run(
                [
                    args.morlb_python,
                    __file__,
                    "--anchor",
                    "--episodes",
                    str(args.episodes),
                    "--seed",
                    str(seed),
                ],
                check=True,
                capture_output=True,
                text=True,
            )
            rows.append(("morl-baselines", json.loads(done.stdout.strip().splitlines()[-1])))
        for name, r in rows:
            totals[name][0] += r["seconds"]
            totals[name][1] += r["steps"]
            print(
                f"{seed:>4} {name:<15} {r['seconds']:>8.2f} {r['episodes']:>8} {r['steps']:>8} "
                f"{1e6 * r['seconds'] / r['steps']:>8.1f} {r['front_size']:>5} {r['hypervolume']:>8.2f}"
            )
    ours_s, ours_steps = totals["ours"]
    print(f"\nours: {ours_s:.2f} s in total, {1e6 * ours_s / ours_steps:.1f} us per step")
    if have_anchor:
        theirs_s, theirs_steps = totals["morl-baselines"]
        print(f"morl-baselines: {theirs_s:.2f} s in total, {1e6 * theirs_s / theirs_steps:.1f} us per step")
        print(f"ratio (morl-baselines / ours), wall time for the same episodes: {theirs_s / ours_s:.1f}x")
        per_step = (theirs_s / theirs_steps) / (ours_s / ours_steps)
        print(f"ratio per env step: {per_step:.1f}x (target: >= 3x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
