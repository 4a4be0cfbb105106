"""Speed of agents.XCS on Maze4 (steps per second), numba and numpy paths, and xcsf for comparison.

Both learners run the same Maze4 (LinearReward (0.5, 0.5), gamma 0.71) for the same number of explore
problems with canonical settings and N = 2000 on one thread; each prints its environment steps per
second (env stepping included). xcsf (the C library on PyPI) is run with the Python given by
``--xcsf-python`` (a venv with ``pip install xcsf gymnasium numpy``), with this checkout on its path.
``--against DIR`` runs another checkout of this project too (a ``git worktree`` of an older commit),
in the same go, so that a change's effect on speed reads off one table.

    .venv/bin/python benchmarks/bench_xcs.py --problems 2000 --xcsf-python /tmp/xcsf-venv/bin/python
    git worktree add /tmp/before HEAD~3
    .venv/bin/python benchmarks/bench_xcs.py --xcsf-python /tmp/xcsf-venv/bin/python --against /tmp/before
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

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
start = time.perf_counter()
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
elapsed = time.perf_counter() - start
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
        "start = time.perf_counter()\n"
        f"h = agent.learn(env, {problems})\n"
        "print(json.dumps({'steps': h.total_steps, 'seconds': time.perf_counter() - start}))\n"
    )
    env = dict(os.environ)
    env.pop("MO_LCS_NO_NUMBA", None)
    if not numba:
        env["MO_LCS_NO_NUMBA"] = "1"
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_xcsf(python: str, problems: int, seed: int) -> dict[str, float] | str:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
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
    parser.add_argument("--xcsf-python", default=None, help="a Python with xcsf installed")
    parser.add_argument("--against", type=Path, default=None, help="another checkout to time as well")
    args = parser.parse_args()
    trees = [("", ROOT)] + ([(f" [{args.against.name}]", args.against.resolve())] if args.against else [])
    rates = {}
    for label, root in trees:
        for path, numba in (("numba", True), ("numpy", False)):
            name = f"agents.XCS ({path}){label}"
            r = run_ours(args.problems, args.seed, numba, root)
            rates[name] = r["steps"] / r["seconds"]
            print(f"{name:34s} {r['steps']:8d} steps in {r['seconds']:7.2f} s: {rates[name]:9.0f} steps/s")
    if args.xcsf_python:
        r = run_xcsf(args.xcsf_python, args.problems, args.seed)
        if isinstance(r, str):
            print(f"xcsf: could not run ({r})")
        else:
            rate = r["steps"] / r["seconds"]
            print(f"{'xcsf':34s} {r['steps']:8d} steps in {r['seconds']:7.2f} s: {rate:9.0f} steps/s")
            for name, ours in rates.items():
                print(f"ratio {name} / xcsf: {ours / rate:.2f}x")
    for label, _ in trees:
        ratio = rates[f"agents.XCS (numpy){label}"] / rates[f"agents.XCS (numba){label}"]
        print(f"ratio numpy / numba path{label}: {ratio:.2f}x")


if __name__ == "__main__":
    main()
