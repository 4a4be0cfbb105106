"""Helpers of the agent tests: greedy rollouts and %OP computed from the env's exact fronts.

Until ``mo_lcs_envs.evaluation`` ships ``op_rate``/``rollout`` these are computed here, from
``env.unwrapped.pareto_front(gamma, start=cell)`` and ``reset(options={"start": cell})``.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def rollout(agent: Any, env: Any, weights: np.ndarray | None, start: Any, gamma: float, limit: int = 100):
    """Discounted return (vector or scalar) of the greedy policy for ``weights`` from ``start``."""
    obs, _ = env.reset(options={"start": start})
    total, discount = 0.0, 1.0
    for _ in range(limit):
        obs, reward, terminated, truncated, _ = env.step(agent.act(obs, weights))
        total = total + discount * np.asarray(reward, dtype=np.float64)
        discount *= gamma
        if terminated or truncated:
            break
    return total


def op_rate(agent: Any, env: Any, weights: np.ndarray, gamma: float, scalar_env: Any = None) -> float:
    """Share of open cells where the greedy ``weights``-policy attains the optimal scalarised value.

    ``scalar_env`` (a ``LinearReward``-wrapped copy) is rolled out for a scalar agent, whose return is
    then compared with ``max weights . J`` over the cell's Pareto front.
    """
    base = env.unwrapped
    hits = 0
    cells = base.open_cells
    for cell in cells:
        best = float(np.max(base.pareto_front(gamma, start=cell) @ weights))
        if scalar_env is None:
            got = float(np.dot(rollout(agent, env, weights, cell, gamma), weights))
        else:
            got = float(rollout(agent, scalar_env, None, cell, gamma))
        hits += bool(np.isclose(got, best, rtol=1e-6, atol=1e-9))
    return hits / len(cells)


EVAL_WEIGHTS = np.stack([np.linspace(0, 1, 11), 1 - np.linspace(0, 1, 11)], axis=1)
