"""Speed of agents.XCS on Maze4 (steps per second), numba and numpy paths, and xcsf for comparison.

Both learners run the same Maze4 (LinearReward (0.5, 0.5), gamma 0.71) for the same number of explore
problems with canonical settings and N = 2000 on one thread; each prints its environment steps per
second of its own CPU time (env stepping included; CPU time, so that other processes on a shared machine
do not count). xcsf (the C library on PyPI) is run with the Python given by ``--xcsf-python`` (a venv
with ``pip install xcsf gymnasium numpy``), with this checkout on its path. ``--against DIR`` runs
another checkout of this project too (a ``git worktree`` of an older commit) in the same go, so that a
change's effect on speed reads off one table. Each learner runs ``--repeats`` times, interleaved with
the others, and its fastest run is the one compared (a slower run only measures the machine's load).

    .venv/bin/python benchmarks/bench_xcs.py --problems 2000 --xcsf-python /tmp/xcsf-venv/bin/python
    git worktree add /tmp/before HEAD~3
    .venv/bin/python benchmarks/bench_xcs.py --xcsf-python /tmp/xcsf-venv/bin/python --against /tmp/before
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Every learner on one thread: numpy's BLAS pool would otherwise spin on the other cores after each small
``dot`` (the env's LinearReward), and that spinning counts as the process's CPU time."""

XCSF_RUN = r"""
import json, sys, time
import gymnasium as gym, numpy as np
import mo_lcs_envs, xcsf
problems, seed = int(sys.argv[1]), int(sys.argv[2])
env = gym.make("MOMaze4-v0")
w = np.array([0.5, 0.5])
xcs = xcsf.XCS(
    x_dim=16, y_dim=1, n_actions=4, omp_num_threads=1, random_state=seed, pop_size=2000,
    max_trials=problems, perf_trials=problems, pop_init=False, loss_func="mae", e0=0.5, beta=0.2,
    alpha=0.1, nu=5, gamma=0.71, p_explore=1.0, theta_del=20, delta=0.1, theta_sub=20,
    set_subsumption=False, init_fitness=0.01, init_error=0, teletransportation=50,
    ea={"select_type": "roulette", "theta_ea": 25, "lambda": 2, "p_crossover": 0.8,
        "err_reduc": 1.0, "fit_reduc": 0.1, "subsumption": True, "pred_reset": False},
    condition={"type": "ternary", "args": {"bits": 1, "p_dontcare": 0.33}},
    action={"type": "integer"}, prediction={"type": "constant"},
)
obs, _ = env.reset(seed=seed)
steps = 0
start = time.process_time()
for _ in range(problems):
    obs, _ = env.reset()
    xcs.init_trial()
    while True:
        xcs.init_step()
        action = xcs.decision(np.asarray(obs, dtype=np.float64), True)
        obs, r, term, trunc, _ = env.step(int(action))
        xcs.update(float(np.dot(r, w)), bool(term))
        xcs.end_step()
        steps += 1
        if term or trunc:
            break
    xcs.end_trial()
elapsed = time.process_time() - start
print(json.dumps({"steps": steps, "seconds": elapsed}))
"""


def run_ours(problems: int, seed: int, numba: bool, root: Path = ROOT) -> dict[str, float]:
    code = (
        "import json, sys, time, numpy as np, gymnasium as gym, mo_lcs_envs\n"
        "from mo_gymnasium.wrappers import LinearReward\n"
        "from agents import XCS, XCSConfig\n"
        "from agents.lcs import backend\n"
        "env = LinearReward(gym.make('MOMaze4-v0'), weight=np.array([0.5, 0.5]))\n"
        "cfg = XCSConfig(n=2000, explore_exploit=False, selection='roulette', p_hash=0.33, mu=0.04,"
        " theta_ga=25)  # the settings xcsf is given\n"
        f"agent = XCS(env.observation_space, env.action_space, config=cfg, seed={seed})\n"
        "backend.wait_compiled()  # a cold cache compiles in a helper process: wait for it\n"
        "agent.learn(env, 5)  # load the numba cache outside the timing\n"
        "start = time.process_time()\n"
        f"h = agent.learn(env, {problems})\n"
        "print(json.dumps({'steps': h.total_steps, 'seconds': time.process_time() - start}))\n"
    )
    env = {**os.environ, **ONE_THREAD}
    env.pop("MO_LCS_NO_NUMBA", None)
    if not numba:
        env["MO_LCS_NO_NUMBA"] = "1"
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_xcsf(python: str, problems: int, seed: int) -> dict[str, float] | str:
    env = {**os.environ, "PYTHONPATH": str(ROOT), **ONE_THREAD}
    out = subprocess.run(
        [python, "-c", XCSF_RUN, str(problems), str(seed)], env=env, cwd=ROOT, capture_output=True, text=True
    )
    if out.returncode != 0:
        return out.stderr.strip().splitlines()[-1] if out.stderr.strip() else "failed"
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="runs of each learner; the fastest counts")
    parser.add_argument("--xcsf-python", default=None, help="a Python with xcsf installed")
    parser.add_argument("--against", type=Path, default=None, help="another checkout to time as well")
    args = parser.parse_args()
    trees = [("", ROOT)] + ([(f" [{args.against.name}]", args.against.resolve())] if args.against else [])
    runs: dict[str, Any] = {}
    for name, numba, root in ((f"agents.XCS ({path}){label}", path == "numba", root)
                              for label, root in trees for path in ("numba", "numpy")):  # fmt: skip
        runs[name] = functools.partial(run_ours, args.problems, args.seed, numba, root)
    if args.xcsf_python:
        runs["xcsf"] = functools.partial(run_xcsf, args.xcsf_python, args.problems, args.seed)
    rates: dict[str, list[float]] = {name: [] for name in runs}
    steps: dict[str, int] = {}
    for _ in range(args.repeats):
        for name, run in runs.items():
            r = run()
            if isinstance(r, str):
                print(f"{name}: could not run ({r})")
                continue
            rates[name].append(r["steps"] / r["seconds"])
            steps[name] = r["steps"]
    best = {name: max(values) for name, values in rates.items() if values}
    for name, rate in best.items():
        spread = ", ".join(f"{v:.0f}" for v in rates[name])
        print(f"{name:34s} {steps[name]:8d} steps: {rate:9.0f} steps/s (runs: {spread})")
    if "xcsf" in best:
        for name, ours in best.items():
            if name != "xcsf":
                print(f"ratio {name} / xcsf: {ours / best['xcsf']:.2f}x")
    for label, _ in trees:
        numpy_rate, numba_rate = (
            best.get(f"agents.XCS (numpy){label}"),
            best.get(f"agents.XCS (numba){label}"),
        )
        if numpy_rate and numba_rate:
            print(f"ratio numpy / numba path{label}: {numpy_rate / numba_rate:.2f}x")


if __name__ == "__main__":
    main()
