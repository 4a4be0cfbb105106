"""Evaluation cost against learning cost on the default demo: evaluation must stay < 20 %.

Runs the demo's experiment (the best available baseline on MOMaze4-v0, its problems and eval_every) for
one seed in-process and prints the learning time, the evaluation time (every snapshot: 25 open cells x
11 weights of greedy rollouts), their share, and the time of one snapshot.

    python benchmarks/bench_evaluation.py [--agent NAME] [--problems N]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

from mo_lcs_envs.benchmark import Experiment, is_available, run
from mo_lcs_envs.demo import DEMO_AGENTS, DEMO_GAMMA, ROLLOUT_ID

TARGET_SHARE = 0.20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default=None)
    parser.add_argument("--problems", type=int, default=None)
    args = parser.parse_args()
    agent, config, problems, every = next(
        a for a in DEMO_AGENTS if (a[0] == args.agent if args.agent else is_available(a[0]))
    )
    experiment = Experiment(
        env_id=ROLLOUT_ID,
        env_kwargs={"final_rewards": (30, 100)},
        agent=agent,
        agent_config=config,
        problems=args.problems or problems,
        eval_every=every,
        seeds=(0,),
        gamma=DEMO_GAMMA,
    )
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        summary = run(experiment, out, progress=False, plots=False, workers=1, log=lambda _: None)
        wall = time.perf_counter() - start
    snapshots = len(experiment.checkpoints)
    learn, evaluation = summary["learn_seconds"], summary["eval_seconds"]
    share = evaluation / (learn + evaluation)
    print(
        f"{agent} on {ROLLOUT_ID}: {experiment.problems} problems, {snapshots} snapshots, wall {wall:.1f} s"
    )
    print(
        f"learning {learn:.2f} s, evaluation {evaluation:.2f} s ({evaluation / snapshots * 1e3:.0f} ms per snapshot)"
    )
    verdict = "PASS" if share < TARGET_SHARE else "FAIL"
    print(f"EVALUATION SHARE = {100 * share:.1f} % of learning + evaluation (target < 20 %: {verdict})")


if __name__ == "__main__":
    main()
