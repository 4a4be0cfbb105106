"""One step of a problem, everything between two env steps: the operator the agents call once a step.

``step`` is GENERATE MATCH SET (covering when exploring), GENERATE PREDICTION ARRAY, SELECT ACTION and
the action set; when exploring, the previous step's action set learns (``learn_set``: UPDATE SET, action
set subsumption, RUN GA) towards ``r + gamma PA_w[a*_w]`` (eq 4.2). So a problem costs one compiled
call per step. Both are :func:`~agents.lcs.backend.kernel` functions over the named records of
:mod:`agents.lcs.records`.
"""

from __future__ import annotations

import math

import numpy as np

from agents.lcs import backend
from agents.lcs.classifiers import as_subsumption, match, match_cover
from agents.lcs.ga import error_scale, payoff_range, run_ga
from agents.lcs.kernels import below, prediction_array, uniform, update_set
from agents.lcs.records import Classifiers, Draws, Objectives, Params, Previous, Representation, Situation

RHO = 0.01
"""Weight of the augmentation term of the Tchebycheff scalarisation (``scalarise``): it breaks the
ties of the max between weakly dominated vectors (Steuer & Choo's augmented Tchebycheff)."""


@backend.kernel
def learn_set(pop, rep, prm, draws, obj, learner, targets, t):
    """One explore step's learning on the action set ``learner`` (a :class:`Previous`): the members still
    living are updated towards ``targets`` (one row per weight), action-set subsumption if enabled, then
    the GA."""
    keep = np.empty(learner.slots.shape[0], dtype=np.int64)
    n = 0
    for j in range(learner.slots.shape[0]):
        if pop.uid[learner.slots[j]] == learner.uids[j]:
            keep[n] = learner.slots[j]
            n += 1
    if n == 0:
        return
    live = keep[:n]
    for w in range(targets.shape[0]):
        for o in range(targets.shape[1]):
            obj.lo[o] = min(obj.lo[o], targets[w, o])
            obj.hi[o] = max(obj.hi[o], targets[w, o])
    scale = error_scale(obj, prm)
    update_set(pop, live, targets, scale, prm)
    if prm.do_action_set_subsumption:
        as_subsumption(pop, live, scale, prm, draws, rep)
    run_ga(pop, rep, prm, draws, obj, live, learner.raw, t)


@backend.kernel
def scalarise(pa, weights, lo, hi, normalise, tcheby):
    """``PA_lambda[w, a]``: each objective normalised by the payoff range seen so far (when
    ``normalise``), then scalarised by ``lambda^w``; NaN where no classifier advocates ``a``.

    Linear (eq 4.1): ``sum_o lambda_o x_o``. Tchebycheff (MOEA/D's other decomposition, ``tcheby``):
    ``-(max_o lambda_o d_o + RHO sum_o d_o)`` with ``d_o = z_o - x_o`` the shortfall from the best
    payoff seen (``z = 1`` after normalisation, else ``hi``); it can prefer points of a concave front,
    which no linear weight does."""
    n_w, n_a, k = pa.shape
    span = payoff_range(lo, hi)
    out = np.empty((n_w, n_a))
    for w in range(n_w):
        for a in range(n_a):
            v = 0.0
            worst = -np.inf
            total = 0.0
            for o in range(k):
                x = pa[w, a, o]
                if normalise:
                    x = (x - (lo[o] if math.isfinite(lo[o]) else 0.0)) / span[o]
                if tcheby:
                    d = (1.0 if normalise else (hi[o] if math.isfinite(hi[o]) else 0.0)) - x
                    worst = max(worst, weights[w, o] * d)
                    total += d
                else:
                    v = weights[w, o] * x if o == 0 else v + weights[w, o] * x
            out[w, a] = -(worst + RHO * total) if tcheby else v
    return out


@backend.kernel
def best(row):
    """Argmax ignoring NaN (no classifier); ties go to the lowest action."""
    b, bv = 0, -np.inf
    for a in range(row.shape[0]):
        v = row[a] if not math.isnan(row[a]) else -np.inf
        if v > bv:
            b, bv = a, v
    return b


@backend.kernel
def select_action(pa, scores, now, prm, draws):
    """SELECT ACTION: a random action when no classifier matches; when exploring, a random advocated
    action with probability ``p_explr``; else the best of the acting weight's scores."""
    n_actions, n_w = prm.n_actions, pa.shape[0]
    present = np.zeros(n_actions, dtype=np.bool_)
    n_present = 0
    for a in range(n_actions):
        for w in range(n_w):
            if not math.isnan(pa[w, a, 0]):
                present[a] = True
                n_present += 1
                break
    if n_present == 0:
        return below(draws, n_actions)
    if now.explore and uniform(draws) < prm.p_explore:
        j = below(draws, n_present)
        for a in range(n_actions):
            if present[a]:
                if j == 0:
                    return a
                j -= 1
    return best(scores[now.weight])


@backend.kernel
def step(pop, rep, prm, draws, obj, prev, now):
    """One step up to the env. With ``accrued`` on, weights rank ``acc + disc PA`` (``acc`` the problem's
    discounted return so far, ``disc = gamma^t``) instead of ``PA``, in the selection and in ``a*``.
    Returns ``(action, action set, its uids, done)``; ``done`` False means covering needs free slots
    (grow, then call again)."""
    n_w = obj.weights.shape[0]
    if now.explore:
        idx, done = match_cover(pop, rep, prm, draws, now, n_w)
        if not done:
            return -1, idx, idx, False
    else:
        idx = match(pop, now.x, rep)
    pa = prediction_array(pop, idx, n_w, prm.n_actions)
    ranked = now.accrued + now.discount * pa if prm.accrued else pa
    scores = scalarise(ranked, obj.weights, obj.lo, obj.hi, prm.normalise, prm.tchebycheff)
    action = select_action(pa, scores, now, prm, draws)
    m = 0
    a_set = np.empty(idx.shape[0], dtype=np.int64)
    for j in range(idx.shape[0]):
        if pop.action[idx[j]] == action:
            a_set[m] = idx[j]
            m += 1
    a_set = a_set[:m]
    a_uid = a_set.copy()
    for j in range(m):
        a_uid[j] = pop.uid[a_set[j]]
    if now.explore and prev.exists:
        k = pa.shape[2]
        targets = np.empty((n_w, k))
        for w in range(n_w):
            a_star = best(scores[w])
            for o in range(k):
                nxt = pa[w, a_star, o]
                targets[w, o] = prev.reward[o] + prm.gamma * (0.0 if math.isnan(nxt) else nxt)
        learn_set(pop, rep, prm, draws, obj, prev, targets, now.t)
    return action, a_set, a_uid, True


# ------------------------------------------------------------------------------ called from Python
# numba types a plain tuple argument in C, but a named tuple in Python, about a microsecond per record
# per call: more than the rest of a step's overhead. So the core passes its records to these two as
# plain tuples, in the records' field order, and they name them before calling the operators above.
@backend.kernel
def step_from_python(pop, rep, prm, draws, obj, prev, now):
    """:func:`step` of records passed as plain tuples."""
    return step(
        Classifiers(*pop), Representation(*rep), Params(*prm), Draws(*draws), Objectives(*obj),
        Previous(*prev), Situation(*now),
    )  # fmt: skip


@backend.kernel
def learn_set_from_python(pop, rep, prm, draws, obj, learner, targets, t):
    """:func:`learn_set` of records passed as plain tuples."""
    learn_set(
        Classifiers(*pop), Representation(*rep), Params(*prm), Draws(*draws), Objectives(*obj),
        Previous(*learner), targets, t,
    )  # fmt: skip
