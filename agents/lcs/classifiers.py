"""Operators on the population: matching and covering, insertion, deletion and subsumption.

Butz & Wilson's GENERATE MATCH SET (with covering), INSERT IN POPULATION, DELETE FROM POPULATION, and
the subsumption tests, as :func:`~agents.lcs.backend.kernel` functions over the named records of
:mod:`agents.lcs.records`. The caller guarantees free slots for every classifier a call may add
(``Population.ensure_room``; covering, whose count is open, returns ``done = False`` when it runs out):
numba cannot grow the arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from agents.lcs import backend
from agents.lcs.genes import cover_genes, generality, is_more_general, planes_of
from agents.lcs.kernels import below, deletion_slot, free_slot, identical, match_slots, micro_size, uniform


class Newcomer(NamedTuple):
    """A classifier about to enter the population: a covering classifier or a GA child."""

    cond_a: np.ndarray
    cond_b: np.ndarray
    action: int
    weight: int
    p: np.ndarray  # (k,) prediction, error and fitness
    eps: np.ndarray
    fit: np.ndarray
    asz: float


@backend.kernel
def add(pop, new, ts):
    """Write ``new`` into the lowest free slot with numerosity 1, experience 0 and time stamp ``ts``;
    returns the slot, or -1 when there is none."""
    slot = free_slot(pop.num)
    if slot < 0:
        return slot
    pop.cond_a[slot] = new.cond_a
    pop.cond_b[slot] = new.cond_b
    pop.action[slot] = new.action
    pop.weight[slot] = new.weight
    pop.num[slot] = 1
    pop.exp[slot] = 0
    pop.ts[slot] = ts
    pop.asz[slot] = new.asz
    pop.p[slot] = new.p
    pop.eps[slot] = new.eps
    pop.fit[slot] = new.fit
    pop.uid[slot] = pop.counter[0]
    pop.counter[0] += 1
    pop.counter[1] = max(pop.counter[1], slot + 1)
    return slot


@backend.kernel
def delete(pop, prm, draws):
    """DELETE FROM POPULATION: above N micro-classifiers, one loses numerosity by roulette on the
    deletion vote (``kernels.deletion_slot``)."""
    hw = pop.counter[1]
    if micro_size(pop.num[:hw]) <= prm.n:
        return
    u = uniform(draws)
    slot = deletion_slot(pop.num[:hw], pop.asz[:hw], pop.exp[:hw], pop.fit[:hw], prm.theta_del, prm.delta, u)
    if pop.num[slot] > 1:
        pop.num[slot] -= 1
    else:
        pop.num[slot] = 0
        pop.uid[slot] = 0


@backend.kernel
def insert(pop, new, ts):
    """INSERT IN POPULATION: an identical classifier gains numerosity, else ``new`` is added."""
    same = identical(pop, pop.counter[1], new.cond_a, new.cond_b, new.action, new.weight)
    if same >= 0:
        pop.num[same] += 1
        return same
    return add(pop, new, ts)


@backend.kernel
def match(pop, x, rep):
    """The occupied slots whose condition matches the observation ``x`` (packed bits or integers)."""
    hw = pop.counter[1]
    return match_slots(pop.cond_a[:hw], pop.cond_b[:hw], pop.num[:hw], x, rep.ternary)


@backend.kernel
def match_cover(pop, rep, prm, draws, now, n_weights):
    """GENERATE MATCH SET with covering: until every weight's match set advocates ``theta_mna``
    actions, cover one missing action of the first short weight, then delete. Returns the match set
    and False if it stopped for want of a free slot (the caller grows the arrays and calls again)."""
    width = pop.cond_a.shape[1]
    idx = match(pop, now.x, rep)
    present = np.zeros((n_weights, prm.n_actions), dtype=np.bool_)
    missing = np.empty(prm.n_actions, dtype=np.int64)
    while True:
        present[:, :] = False
        for j in range(idx.shape[0]):
            present[pop.weight[idx[j]], pop.action[idx[j]]] = True
        short = -1
        for w in range(n_weights):
            c = 0
            for a in range(prm.n_actions):
                c += present[w, a]
            if c < prm.theta_mna:
                short = w
                break
        if short < 0:
            return idx, True
        if free_slot(pop.num) < 0:
            return idx, False
        m = 0
        for a in range(prm.n_actions):
            if not present[short, a]:
                missing[m] = a
                m += 1
        act = missing[below(draws, m)]
        ca, cb = planes_of(cover_genes(now.raw, rep, prm, draws), rep, width)
        add(pop, Newcomer(ca, cb, act, short, prm.p_i, prm.epsilon_i, prm.f_i, 1.0), now.t)
        delete(pop, prm, draws)
        idx = match(pop, now.x, rep)


@backend.kernel
def could_subsume(pop, slot, scale, prm):
    """COULD SUBSUME: experienced (``exp > theta_sub``) and accurate in every objective."""
    if pop.exp[slot] <= prm.theta_sub:
        return False
    for o in range(pop.eps.shape[1]):  # noqa: SIM110 - numba compiles the loop, not all(generator)
        if not pop.eps[slot, o] / scale[o] < prm.epsilon_0:
            return False
    return True


@backend.kernel
def does_subsume(pop, slot, new, scale, prm, rep):
    """DOES SUBSUME: same action and weight, could subsume, and more general."""
    return (
        pop.action[slot] == new.action
        and pop.weight[slot] == new.weight
        and could_subsume(pop, slot, scale, prm)
        and is_more_general(pop.cond_a[slot], pop.cond_b[slot], new.cond_a, new.cond_b, rep)
    )


@backend.kernel
def as_subsumption(pop, idx, scale, prm, draws, rep):
    """DO ACTION SET SUBSUMPTION within each weight's action set: its most general accurate,
    experienced classifier (ties broken at random) absorbs every classifier it is more general than."""
    cond_a, cond_b, weight, num, uid = pop.cond_a, pop.cond_b, pop.weight, pop.num, pop.uid
    n_w = 0
    for j in range(idx.shape[0]):
        n_w = max(n_w, weight[idx[j]] + 1)
    for w in range(n_w):
        best, best_gen = -1, -np.inf
        for j in range(idx.shape[0]):
            s = idx[j]
            if weight[s] != w or not could_subsume(pop, s, scale, prm):
                continue
            gen = generality(cond_a[s], cond_b[s], rep)
            if best < 0 or gen > best_gen or (gen == best_gen and uniform(draws) < 0.5):
                best, best_gen = s, gen
        if best < 0:
            continue
        for j in range(idx.shape[0]):
            s = idx[j]
            if (
                weight[s] == w
                and s != best
                and num[s] > 0
                and is_more_general(cond_a[best], cond_b[best], cond_a[s], cond_b[s], rep)
            ):
                num[best] += num[s]
                num[s] = 0
                uid[s] = 0
