"""The niche genetic algorithm: RUN GA, SELECT OFFSPRING, the children, and MOXCS's neighbour update.

Butz & Wilson's RUN GA in an action set, for every weight whose niche is due (thesis §4.2.1: the parents
of a weight come from its neighbourhood), with GA subsumption or insertion and a deletion after each
child; then, for MOXCS, the reference point and Tchebycheff neighbour update of §4.2.1 steps (3)-(4).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from agents.lcs import backend
from agents.lcs.classifiers import Newcomer, delete, does_subsume, insert
from agents.lcs.genes import crossover, genes_of, mutate, planes_of, repair
from agents.lcs.kernels import below, uniform
from agents.lcs.records import CHILD_CROSSOVER, CHILD_ERROR


class Niche(NamedTuple):
    """Where a GA breeds: the slots its parents come from, the situation it runs in, the weight its
    children serve and the time."""

    pool: np.ndarray
    raw: np.ndarray
    weight: int
    t: int


@backend.kernel
def payoff_range(lo, hi):
    """``hi - lo`` of each objective's payoffs, 1 where none is known yet."""
    span = np.empty(lo.shape[0])
    for o in range(lo.shape[0]):
        d = hi[o] - lo[o]
        span[o] = d if (math.isfinite(d) and d > 0) else 1.0
    return span


@backend.kernel
def error_scale(obj, prm):
    """What each objective's error is divided by before the accuracy test: its payoff range (MOXCS,
    §4.2.1) or 1."""
    return payoff_range(obj.lo, obj.hi) if prm.normalise_errors else np.ones(obj.lo.shape[0])


@backend.kernel
def mean_fitness(fit, slot):
    """A classifier's fitness, or the mean of its fitness vector (MOXCS)."""
    f = fit[slot, 0]
    for o in range(1, fit.shape[1]):
        f = f + fit[slot, o]
    return f / fit.shape[1]


@backend.kernel
def select_offspring(pop, pool, prm, draws):
    """SELECT OFFSPRING by roulette wheel on (mean) fitness, or by tournament on micro-fitness (each
    micro-classifier enters with probability ``tau``; Butz, Sastry & Goldberg 2003)."""
    n = pool.shape[0]
    if not prm.tournament:
        acc = np.empty(n)
        total = 0.0
        for j in range(n):
            total += mean_fitness(pop.fit, pool[j])
            acc[j] = total
        choice = uniform(draws) * total
        for j in range(n):
            if acc[j] > choice:
                return pool[j]
        return pool[n - 1]
    keep = 1.0 - prm.tau
    while True:
        best = -1
        best_micro = 0.0
        for j in range(n):
            s = pool[j]
            entered = uniform(draws) < 1.0 - math.pow(keep, pop.num[s])
            micro = mean_fitness(pop.fit, s) / pop.num[s]
            if entered and (best < 0 or micro > best_micro):
                best, best_micro = s, micro
        if best >= 0:
            return best


@backend.kernel
def neighbour_update(pop, pool, pool_uid, children, obj):
    """§4.2.1 steps (3)-(4): raise ``z*`` to the children's predictions, then give each living member
    ``l`` of the pool a child's prediction vector when that is nearer to ``z*`` in the Tchebycheff
    metric ``g(p | lambda_l, z*) = max_o lambda_lo |z*_o - p_o| / range_o``."""
    z_star, span = obj.z_star, payoff_range(obj.lo, obj.hi)
    k = z_star.shape[0]
    for c in range(children.shape[0]):
        for o in range(k):
            z_star[o] = max(z_star[o], children[c, o])
    for j in range(pool.shape[0]):
        s = pool[j]
        if pop.num[s] == 0 or pop.uid[s] != pool_uid[j]:
            continue
        lam = obj.weights[pop.weight[s]]
        current = -np.inf
        for o in range(k):
            current = max(current, lam[o] * abs(z_star[o] - pop.p[s, o]) / span[o])
        for c in range(children.shape[0]):
            g = -np.inf
            for o in range(k):
                g = max(g, lam[o] * abs(z_star[o] - children[c, o]) / span[o])
            if g < current:
                pop.p[s] = children[c]
                current = g


@backend.kernel
def reproduce(pop, rep, prm, draws, obj, niche):
    """The GA's offspring: two parents, crossover with probability ``chi`` (p, eps, F averaged),
    mutation of condition and action, GA subsumption or insertion, deletion after each child. A child's
    error and fitness start from ``prm.child_initial``'s rule (``records.CHILD_INITIAL_CODES``)."""
    pool, w = niche.pool, niche.weight
    width, k = pop.cond_a.shape[1], pop.p.shape[1]
    parents = np.empty(2, dtype=np.int64)
    parent_uid = np.empty(2, dtype=np.int64)
    for c in range(2):
        parents[c] = select_offspring(pop, pool, prm, draws)
    for c in range(2):
        parent_uid[c] = pop.uid[parents[c]]
    g0, g1 = genes_of(pop, parents[0], rep), genes_of(pop, parents[1], rep)
    p = np.empty((2, k))
    eps = np.empty((2, k))
    fit = np.empty((2, k))
    for c in range(2):
        p[c] = pop.p[parents[c]]
        eps[c] = pop.eps[parents[c]]
        fit[c] = pop.fit[parents[c]]
    crossed = uniform(draws) < prm.chi
    if crossed:
        x = int(uniform(draws) * (rep.n_genes + 1))
        y = int(uniform(draws) * (rep.n_genes + 1))
        crossover(g0, g1, x, y)
        repair(g0, rep)
        repair(g1, rep)
        for o in range(k):
            p[0, o] = p[1, o] = (p[0, o] + p[1, o]) / 2
            eps[0, o] = eps[1, o] = (eps[0, o] + eps[1, o]) / 2
            fit[0, o] = fit[1, o] = (fit[0, o] + fit[1, o]) / 2
    scale = error_scale(obj, prm)
    for c in range(2):
        genes = g0 if c == 0 else g1
        child_fit = fit[c] * 0.1
        if prm.child_initial == CHILD_CROSSOVER and crossed:
            eps[c] = prm.epsilon_i
            child_fit = prm.f_i.copy()
        elif prm.child_initial == CHILD_ERROR:
            eps[c] = prm.epsilon_i
        mutate(genes, niche.raw, prm, draws, rep)
        act = pop.action[parents[c]]
        if prm.n_actions > 1 and uniform(draws) < prm.mu:
            other = below(draws, prm.n_actions - 1)
            act = other if other < act else other + 1
        a, b = planes_of(genes, rep, width)
        child = Newcomer(a, b, act, w, p[c], eps[c], child_fit, pop.asz[parents[c]])
        absorbed = False
        if prm.do_ga_subsumption:
            for q in range(2):
                s = parents[q]
                if pop.uid[s] == parent_uid[q] and does_subsume(pop, s, child, scale, prm, rep):
                    pop.num[s] += 1
                    absorbed = True
                    break
        if not absorbed:
            insert(pop, child, niche.t)
        delete(pop, prm, draws)
    if prm.neighbour_update:
        pool_uid = np.empty(pool.shape[0], dtype=np.int64)
        for j in range(pool.shape[0]):
            pool_uid[j] = pop.uid[pool[j]]
        neighbour_update(pop, pool, pool_uid, p, obj)


@backend.kernel
def run_ga(pop, rep, prm, draws, obj, idx, raw, t):
    """RUN GA in the action set ``idx`` for every weight (ascending) whose niche's numerosity-weighted
    mean time since its last GA exceeds ``theta_GA``; parents come from the weight's neighbourhood."""
    weight, num, ts, uid = pop.weight, pop.num, pop.ts, pop.uid
    n = 0
    live = np.empty(idx.shape[0], dtype=np.int64)
    for j in range(idx.shape[0]):
        if num[idx[j]] > 0:  # action-set subsumption may have just removed some
            live[n] = idx[j]
            n += 1
    live = live[:n]
    uids = np.empty(n, dtype=np.int64)
    for j in range(n):
        uids[j] = uid[live[j]]
    alive = np.ones(n, dtype=np.bool_)
    for w in range(obj.weights.shape[0]):
        # The GA of an earlier weight may have deleted members of this set: keep the living ones.
        stamp, count, members = 0, 0, 0
        for j in range(n):
            s = live[j]
            alive[j] = alive[j] and uid[s] == uids[j]
            if alive[j] and weight[s] == w:
                stamp += ts[s] * num[s]
                count += num[s]
                members += 1
        if members == 0 or t - stamp / count <= prm.theta_ga:
            continue
        m = 0
        pool = np.empty(n, dtype=np.int64)
        for j in range(n):
            s = live[j]
            if not alive[j]:
                continue
            if weight[s] == w:
                ts[s] = t
            for q in range(obj.neighbours.shape[1]):
                if weight[s] == obj.neighbours[w, q]:
                    pool[m] = s
                    m += 1
                    break
        reproduce(pop, rep, prm, draws, obj, Niche(pool[:m], raw, w, t))
