"""How long the learning checks of XCS and MOXCS take: one seed of each, learning and evaluation apart.

The checks themselves (CoinRun in <= 7 decisions, the Step vs Reward coins, Mountain Car's three
weights and steps to the goal, the Deep Sea Treasure treasures, MOXCS on the mazes) are experiments of
the harness, run by ``mo-lcs reproduce NAME`` and asserted by the slow tests; their verdicts are on
the results page (``docs/results.md``). This script times a seed of each through the harness::

    python benchmarks/bench_lcs_tasks.py                       # every checked experiment, seed 0
    python benchmarks/bench_lcs_tasks.py ch6-mountaincar-xcs --problems 50

It also keeps the CoinRun presets and greedy scoring that ``bench_coinrun_routes.py`` compares its
learners with (``XCS_PRESETS``, ``MOXCS_PRESETS``, ``coin_decisions``, ``score_coins``).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCSConfig, XCSConfig

XCS_PRESETS = {"Env1": XCSConfig.thesis_coinrun, "Env5": XCSConfig.thesis_coinrun_env5}
"""The §5.4.1 preset of each CoinRun level."""
MOXCS_PRESETS = {"Env1": MOXCSConfig.thesis_step_vs_reward, "Env5": MOXCSConfig.thesis_step_vs_reward_env5}
"""The §5.6.2 preset of each Step vs Reward level."""
EVAL_WEIGHTS = np.stack([np.linspace(0, 1, 11), 1 - np.linspace(0, 1, 11)], axis=1)  # (w_coin, w_time)
NEAR_COIN, FAR_COIN = 30.0, 60.0


def coin_decisions(env: gym.Env, agent: Any, seed: int) -> int | None:
    """One greedy episode of a scalar agent from ``reset(seed=seed)``: its decisions to the coin (None: no coin)."""
    obs, info = env.reset(seed=seed)
    n, done = 0, False
    while not done:
        obs, _r, term, trunc, info = env.step(agent.act(obs))
        n += 1
        done = term or trunc
    return n if info["coins_collected"] > 0 else None


def coin_for_weight(front: np.ndarray, w: np.ndarray) -> float | None:
    """The coin value of the front point that is best for ``w`` (None on an exact tie)."""
    scores = front @ w
    if np.isclose(scores[0], scores[1]):
        return None
    best = front[int(np.argmax(scores))]
    return FAR_COIN if best[0] == front[:, 0].max() else NEAR_COIN


def score_coins(test_env: gym.Env, agent: Any, gamma: float) -> tuple[int, int, list[tuple]]:
    """One greedy episode per evaluation weight: ``(reached their coin, weights counted, per-weight rows
    (w_coin, wanted coin, coin reached, decisions))``; the wanted coin is the one of
    ``pareto_front(gamma)`` best for the weight; exact ties are not counted."""
    front = test_env.unwrapped.pareto_front(gamma)
    rows, solved, counted = [], 0, 0
    for w in EVAL_WEIGHTS:
        want = coin_for_weight(front, w)
        obs, _ = test_env.reset(seed=10_000)
        n, done, coin = 0, False, 0.0
        while not done:
            obs, r, term, trunc, _info = test_env.step(agent.act(obs, w))
            n += 1
            coin = max(coin, float(r[0]))
            done = term or trunc
        if want is not None:
            counted += 1
            solved += coin == want
        rows.append((round(float(w[0]), 1), want, coin, n))
    return solved, counted, rows


def main() -> None:
    from mo_lcs_envs.benchmark.learning import run_seed
    from mo_lcs_envs.benchmark.results import reduced
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS
    from mo_lcs_envs.benchmark.thesis_tasks import CHECKS

    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("names", nargs="*", help="experiments (default: every one with a check)")
    parser.add_argument("--problems", type=int, default=None, help="at most this many problems")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for name in args.names or list(CHECKS):
        experiment = reduced(EXPERIMENTS[name], None, args.problems)
        start = time.perf_counter()
        result = run_seed(experiment.to_dict(), args.seed)
        print(
            f"{name}: {experiment.budget} {experiment.budget_unit}, {len(experiment.checkpoints)} snapshots: "
            f"learning {result['learn_seconds']:.1f} s, evaluation {result['eval_seconds']:.1f} s, "
            f"wall {time.perf_counter() - start:.1f} s"
        )


if __name__ == "__main__":
    main()
