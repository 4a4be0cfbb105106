"""Env steps/s of morl-baselines' Envelope Q-learning in harness workers, with and without the thread pinning.

The harness runs one worker process per core, and each worker pins torch, OpenMP and BLAS to one thread
(``mo_lcs_envs.benchmark.threads``). This script starts ``--workers`` processes at once (default: one per
core, as ``mo-lcs bench`` does), each building ``morl-baselines:envelope`` on ``MOMaze4-v0`` with
``obs_mode="position"`` through the harness' registry and learning ``--steps`` env steps after its
``learning_starts`` random steps, once with the harness' pinning and once with the libraries' defaults
(a thread per core in every worker), and prints the steps/s of each worker and their sum for both, and
the ratio. Envelope's default settings (four layers of 256 units, a batch of 256 per gradient step, one
step per env step) are used unless ``--config`` says otherwise.

It needs a venv with morl-baselines (torch first, as its CPU wheel)::

    python3 -m venv /tmp/mbvenv
    /tmp/mbvenv/bin/pip install torch==2.13.0
    /tmp/mbvenv/bin/pip install gymnasium==1.4.0 mo-gymnasium==1.3.3 morl-baselines
    /tmp/mbvenv/bin/pip install -e .
    WANDB_MODE=disabled /tmp/mbvenv/bin/python benchmarks/bench_morl_baselines.py --steps 300
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ENV_ID = "MOMaze4-v0"
AGENT = "morl-baselines:envelope"


def child(steps: int, pinned: bool, config: dict) -> None:
    """One worker: build the agent as the harness does, learn past learning_starts, time ``steps``."""
    import gymnasium as gym

    import mo_lcs_envs  # noqa: F401
    from mo_lcs_envs.benchmark.agents_registry import make_agent
    from mo_lcs_envs.benchmark.runner import StepCounter
    from mo_lcs_envs.benchmark.threads import pin_torch

    env = StepCounter(gym.make(ENV_ID, obs_mode="position"))
    agent = make_agent(AGENT, env, 0, config)
    if pinned:
        pin_torch(1)
    import torch

    agent.learn(env, n_steps=int(agent.agent.learning_starts) + 10)  # random steps, no gradient yet
    start = time.perf_counter()
    agent.learn(env, n_steps=steps)
    seconds = time.perf_counter() - start
    agent.close()
    print(json.dumps({"steps_per_s": steps / seconds, "torch_threads": torch.get_num_threads()}))


def run_workers(workers: int, steps: int, pinned: bool, config: dict) -> list[dict]:
    from mo_lcs_envs.benchmark.threads import THREAD_VARIABLES, thread_variables

    environ = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    environ.setdefault("WANDB_MODE", "disabled")
    if pinned:
        environ.update(thread_variables(1, environ={}))
    command = [sys.executable, __file__, "--child", "pinned" if pinned else "unpinned"]
    command += ["--steps", str(steps), "--config", json.dumps(config)]
    processes = [
        subprocess.Popen(command, env=environ, stdout=subprocess.PIPE, text=True) for _ in range(workers)
    ]
    results = []
    for process in processes:
        out, _ = process.communicate()
        if process.returncode != 0:
            raise SystemExit(f"a worker failed (exit {process.returncode})")
        results.append(json.loads(out.strip().splitlines()[-1]))
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="timed env steps per worker")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="concurrent workers")
    parser.add_argument("--config", default="{}", help="Envelope's keyword arguments as JSON")
    parser.add_argument("--child", choices=("pinned", "unpinned"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    config = json.loads(args.config)
    if args.child:
        child(args.steps, args.child == "pinned", config)
        return
    print(
        f"{AGENT} on {ENV_ID} (obs_mode='position'), {args.workers} worker(s) at once, {args.steps} steps each"
    )
    totals = {}
    for pinned in (False, True):
        results = run_workers(args.workers, args.steps, pinned, config)
        label = "pinned (1 thread)" if pinned else "unpinned (library defaults)"
        rates = [r["steps_per_s"] for r in results]
        threads = sorted({r["torch_threads"] for r in results})
        totals[pinned] = sum(rates)
        print(
            f"{label:<28} torch threads {threads}: "
            + ", ".join(f"{r:.1f}" for r in rates)
            + f" steps/s per worker, {sum(rates):.1f} in all"
        )
    print(f"pinned / unpinned: {totals[True] / totals[False]:.2f}x")


if __name__ == "__main__":
    main()
