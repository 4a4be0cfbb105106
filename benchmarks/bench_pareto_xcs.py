"""THV curves of ParetoXCS (thesis ch 3, MO-XCS) on Maze4 for the 8 combinations of distance and selection.

Thesis Fig 3.5: ``{A1, A2} x {single, complete, core, jaccard}`` on the bi-objective Maze4. Here
``MOMaze4-v0`` with its final rewards (30, 100), gamma 0.9, the preset ``ParetoXCSConfig.thesis_maze()``,
evaluated every ``--eval-every`` problems with ``mo_lcs_envs.evaluation.evaluate`` (11 weights, every
open cell). Printed per combination: the mean THV / THV* over the seeds at each checkpoint, then
%OP (mean over the 11 weights) and %OP of the weight (0.1, 0.9) at the last one, and the learning check
of ``tests/test_pareto_xcs_slow.py`` for A2-core (THV >= 0.99 THV*, %OP(0.1, 0.9) = 100 %, mean
%OP >= 98 % by problem 450 and at every checkpoint after it)::

    .venv/bin/python benchmarks/bench_pareto_xcs.py                       # 8 combinations x 10 seeds
    .venv/bin/python benchmarks/bench_pareto_xcs.py --combos A2-core --seeds 10 --problems 3000
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor

SELECTIONS = ("A1", "A2")
DISTANCES = ("single", "complete", "core", "jaccard")
ENV_ID = "MOMaze4-v0"
GAMMA = 0.9
REACH_BY = 450


def run(combo: str, seed: int, problems: int, eval_every: int) -> dict:
    """One seed of one combination: the metrics at every checkpoint."""
    import gymnasium as gym

    import mo_lcs_envs  # noqa: F401  (registers the ids)
    from agents import ParetoXCS, ParetoXCSConfig
    from mo_lcs_envs.evaluation import evaluate

    selection, distance = combo.split("-")
    env = gym.make(ENV_ID)
    config = ParetoXCSConfig.thesis_maze(distance=distance, selection=selection)
    agent = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    curve = []
    start = time.perf_counter()
    for done in range(eval_every, problems + 1, eval_every):
        agent.learn(env, eval_every)
        r = evaluate(agent, env, gamma=GAMMA)
        curve.append(
            {
                "problems": done,
                "thv_ratio": r["thv_ratio"],
                "op": r["op"],
                "op_01": r["op_per_weight"][1],
                "macro": agent.core.pop.macro_size(),
            }
        )
    return {"combo": combo, "seed": seed, "seconds": time.perf_counter() - start, "curve": curve}


def meets(point: dict) -> bool:
    """The slow learning check's bar at one checkpoint (docs/agents/pareto_xcs.md)."""
    return point["thv_ratio"] >= 0.99 and point["op_01"] >= 1.0 - 1e-12 and point["op"] >= 0.98


def accepted(curve: list[dict]) -> tuple[bool, int | None]:
    """Reached the bar by problem 450 and held it at every later checkpoint; the first problem it held."""
    for i, point in enumerate(curve):
        if point["problems"] > REACH_BY:
            return False, None
        if all(meets(p) for p in curve[i:]):
            return True, point["problems"]
    return False, None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--combos", nargs="*", default=[f"{s}-{d}" for s in SELECTIONS for d in DISTANCES])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--problems", type=int, default=3000)
    parser.add_argument("--eval-every", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", help="also write every run's curve to this file")
    args = parser.parse_args(argv)

    jobs = [(c, s, args.problems, args.eval_every) for c in args.combos for s in range(args.seeds)]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(run, *zip(*jobs, strict=True)))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f)
    checkpoints = [p["problems"] for p in results[0]["curve"]]
    shown = [i for i, c in enumerate(checkpoints) if c in (50, 100, 200, 300, 450, 600, 1000, 1500, 2000,
                                                           2500, 3000) or i == len(checkpoints) - 1]  # fmt: skip
    print(f"{ENV_ID} (final rewards (30, 100)), gamma {GAMMA}, {args.seeds} seeds: mean THV / THV*")
    print(
        "combo        " + " ".join(f"{checkpoints[i]:>6}" for i in shown) + "   %OP   %OP(0.1,0.9)  accepted"
    )
    for combo in args.combos:
        runs = [r for r in results if r["combo"] == combo]
        means = [sum(r["curve"][i]["thv_ratio"] for r in runs) / len(runs) for i in shown]
        op = sum(r["curve"][-1]["op"] for r in runs) / len(runs)
        op01 = sum(r["curve"][-1]["op_01"] for r in runs) / len(runs)
        ok = [accepted(r["curve"]) for r in runs]
        n_ok = sum(a for a, _ in ok)
        print(
            f"{combo:<12} " + " ".join(f"{m:6.3f}" for m in means)
            + f"  {100 * op:5.1f}  {100 * op01:8.1f}      {n_ok}/{len(runs)}"
        )  # fmt: skip
    for combo in args.combos:
        runs = [r for r in results if r["combo"] == combo]
        firsts = [accepted(r["curve"])[1] for r in runs]
        seconds = sum(r["seconds"] for r in runs) / len(runs)
        print(f"{combo}: first problem holding the bar per seed {firsts}; {seconds:.1f} s per run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
