"""ParetoXCS's learning check (slow): the defaults (A2 with the core distance) on Maze4, 10 seeds.

On ``MOMaze4-v0`` (final rewards (30, 100)), gamma 0.9: THV >= 0.99 THV*, %OP = 100 % for the weight
(0.1, 0.9) and >= 98 % averaged over the 11 weights, reached within 450 problems and held at every
checkpoint (every 50 problems) up to 3,000 problems, in at least 8 of 10 seeds. Two worker processes.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import pytest

SEEDS = range(10)
PROBLEMS, EVAL_EVERY, REACH_BY = 3000, 50, 450


def _curve(seed: int) -> list[tuple[int, float, float, float]]:
    import gymnasium as gym

    import mo_lcs_envs  # noqa: F401  (registers the ids)
    from agents import ParetoXCS, ParetoXCSConfig
    from mo_lcs_envs.evaluation import evaluate

    env = gym.make("MOMaze4-v0")
    config = ParetoXCSConfig()  # the defaults: thesis_maze() with the core distance and A2
    agent = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    out = []
    for done in range(EVAL_EVERY, PROBLEMS + 1, EVAL_EVERY):
        agent.learn(env, EVAL_EVERY)
        r = evaluate(agent, env, gamma=0.9)
        out.append((done, r["thv_ratio"], r["op_per_weight"][1], r["op"]))
    return out


def _holds(point: tuple[int, float, float, float]) -> bool:
    _, thv_ratio, op_01, op = point
    return thv_ratio >= 0.99 and op_01 >= 1.0 - 1e-12 and op >= 0.98


def _accepted(curve: list[tuple[int, float, float, float]]) -> bool:
    return any(p[0] <= REACH_BY and all(_holds(q) for q in curve[i:]) for i, p in enumerate(curve))


@pytest.mark.slow
def test_a2_core_learns_maze4_within_450_problems_and_holds_to_3000():
    with ProcessPoolExecutor(max_workers=2) as pool:
        curves = list(pool.map(_curve, SEEDS))
    passed = [seed for seed, curve in zip(SEEDS, curves, strict=True) if _accepted(curve)]
    report = {
        seed: [p for p in curve if not _holds(p)][:3] for seed, curve in zip(SEEDS, curves, strict=True)
    }
    assert len(passed) >= 8, f"{len(passed)}/10 seeds passed; first failing checkpoints per seed: {report}"
