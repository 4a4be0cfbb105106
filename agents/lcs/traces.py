"""Explore problems learned from lambda-returns at the end of the episode (``trace_lambda > 0``).

The canonical core updates the previous action set at every step towards the one-step target
``r + gamma PA_w[a*_w]`` (eq 2.21, 4.2). Where the observation aliases states (several engine states
share one input), that target averages the values of every state the next input stands for, and the
mix flows back through every earlier set. The lambda-return (Sutton & Barto 2018, ch 12, the "forward
view" of eligibility traces) replaces it by

    G_t = r_t + gamma ((1 - lambda) PA_w[a*_w](s_{t+1}) + lambda G_{t+1}),   G_T = r_T,

a mix of the one-step target and the return the episode really collected: with ``lambda = 1`` it is
the Monte-Carlo return, which no aliased successor touches. Loch & Singh (1998) found such long traces
what lets Sarsa(lambda) learn good memoryless policies in partially observable problems; Drugowitsch &
Barry (2005) gave XCS eligibility traces. Here the episode is run with learning deferred: each step
records its action set, its reward, its time and, for every weight, the prediction ``PA_w[a*_w]`` of
the state reached (read when the state is met, as the one-step target reads it); the targets are then
computed backwards and every action set learns (UPDATE SET, subsumption, GA) in the order of the
episode. With ``trace_cut`` a weight's return is cut (Watkins' Q(lambda)) after a step whose action is
not that weight's greedy one. A truncated episode's last set does not learn, as in the core, and the
set before it bootstraps from the state where the episode was cut.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.lcs.records import Previous, Situation


def successor_values(core: Any, x: np.ndarray, now: Situation) -> tuple[np.ndarray, np.ndarray]:
    """``(PA_w[a*_w], a*_w)`` of the state whose input is ``x``: per weight the predicted vector of its
    best action (0 where no classifier advocates it) and that action, chosen as ``steps.step`` does (on
    ``accrued + discount PA`` with ``accrued`` on)."""
    pa = core.prediction_array(core.match(x))
    ranked = now.accrued + now.discount * pa if core.prm.accrued else pa
    best = core.best(core.scalarise(ranked))
    values = pa[np.arange(core.n_weights), best]
    return np.where(np.isnan(values), 0.0, values), best


def lambda_targets(
    rewards: np.ndarray, values: np.ndarray, greedy: np.ndarray, lam: float, gamma: float, terminated: bool
) -> np.ndarray:
    """The lambda-return of every step that learns, ``(steps, n_weights, k)``.

    ``rewards`` is ``(T, k)``; ``values[t]`` is ``(n_weights, k)``, the successor values of step ``t``
    (for ``t < T - 1``: the state of step ``t + 1``); ``greedy[t, w]`` says whether the action of step
    ``t + 1`` is weight ``w``'s greedy one (all True without the cut). Terminated: ``T`` targets, the
    last ``r_T``. Truncated: ``T - 1`` targets, the last bootstrapping from ``values[T - 2]``."""
    n = rewards.shape[0] if terminated else rewards.shape[0] - 1
    out = np.empty((max(n, 0), values.shape[1], rewards.shape[1]))
    if n <= 0:
        return out
    out[n - 1] = rewards[n - 1][None, :] + (0.0 if terminated else gamma * values[n - 1])
    for t in range(n - 2, -1, -1):
        follow = np.where(greedy[t][:, None], out[t + 1], values[t])
        out[t] = rewards[t][None, :] + gamma * ((1.0 - lam) * values[t] + lam * follow)
    return out


def run_traced_problem(core: Any, env: Any, weight: int, seed: int | None) -> tuple[int, np.ndarray]:
    """One explore problem of ``core`` (a ``ClassifierSystem``) learned from lambda-returns; returns
    the steps taken and the discounted return vector, as ``run_problem``."""
    cfg, k = core.cfg, core.k
    core.begin_problem()
    gamma = core.prm.gamma
    obs, _ = env.reset(seed=seed)
    no_prev = Previous(
        np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(k), np.zeros(0, np.int64), False
    )
    ret, discount = np.zeros(k), 1.0
    sets: list[tuple[Previous, int]] = []
    rewards: list[np.ndarray] = []
    values: list[np.ndarray] = []
    greedy: list[np.ndarray] = []
    while True:
        raw, x = core.encode(obs)
        now = Situation(raw, x, core.t, True, weight, ret, discount)
        action, a_set, a_uid = core.decide(now, no_prev)
        if sets:  # this state is the successor of the previous step
            v, best = successor_values(core, x, now)
            values.append(v)
            greedy.append(best == action if cfg.trace_cut else np.ones(core.n_weights, dtype=bool))
        obs, reward, terminated, truncated, _ = env.step(int(action) + core.action_start)
        r = core.reward_vector(reward)
        ret = ret + discount * r
        discount *= gamma
        sets.append((Previous(a_set, a_uid, r, raw, True), core.t))
        rewards.append(r)
        core.t += 1
        if terminated or truncated:
            break
    n_w = core.n_weights
    targets = lambda_targets(
        np.array(rewards), np.array(values).reshape(-1, n_w, k), np.array(greedy).reshape(-1, n_w),
        cfg.trace_lambda, gamma, bool(terminated),
    )  # fmt: skip
    for (learner, t), target in zip(sets, targets, strict=False):
        core.learn_set(learner, np.ascontiguousarray(target), t)
    return len(sets), ret
