"""Operators on one condition: its genes, covering's condition, crossover, mutation, generality.

A condition is stored as two rows of the population (``cond_a``, ``cond_b``: the care and value planes of
a ternary condition, or the lower and upper bounds of intervals) and worked on as genes: one per bit, 0,
1 or ``HASH``, or ``l_0, u_0, l_1, u_1, ...`` (:class:`~agents.lcs.records.Representation`). Every
function here is a :func:`~agents.lcs.backend.kernel`: Python runs it, numba compiles it into the
operators that call it.
"""

from __future__ import annotations

import numpy as np

from agents.lcs import backend
from agents.lcs.kernels import below, uniform

HASH = 2  # the gene of a don't-care bit '#'


@backend.kernel
def genes_of(pop, slot, rep):
    """The condition of ``slot`` as genes."""
    out = np.empty(rep.n_genes, dtype=np.int64)
    if rep.ternary:
        for i in range(rep.n_genes):
            w, b = i // 64, i % 64
            if (pop.cond_a[slot, w] >> b) & 1:
                out[i] = (pop.cond_b[slot, w] >> b) & 1
            else:
                out[i] = HASH
    else:
        for i in range(rep.n_genes // 2):
            out[2 * i] = pop.cond_a[slot, i]
            out[2 * i + 1] = pop.cond_b[slot, i]
    return out


@backend.kernel
def planes_of(genes, rep, width):
    """The inverse of :func:`genes_of`: the two condition rows."""
    a = np.zeros(width, dtype=np.int64)
    b = np.zeros(width, dtype=np.int64)
    if rep.ternary:
        one = np.int64(1)
        for i in range(rep.n_genes):
            if genes[i] != HASH:
                w, s = i // 64, i % 64
                a[w] |= one << s
                if genes[i] == 1:
                    b[w] |= one << s
    else:
        for i in range(rep.n_genes // 2):
            a[i] = genes[2 * i]
            b[i] = genes[2 * i + 1]
    return a, b


@backend.kernel
def specified(a, n_bits):
    """The number of specified (non-'#') bits of a care plane."""
    c = 0
    for i in range(n_bits):
        c += (a[i // 64] >> (i % 64)) & 1
    return c


@backend.kernel
def is_more_general(a_gen, b_gen, a_spec, b_spec, rep):
    """Ternary: ``gen`` specifies only bits ``spec`` specifies alike, and fewer of them. Interval
    (thesis §4.2.2 (4)): ``gen`` contains ``spec`` and differs from it."""
    if rep.ternary:
        for w in range(a_gen.shape[0]):
            if (a_gen[w] & ~a_spec[w]) != 0 or ((b_gen[w] ^ b_spec[w]) & a_gen[w]) != 0:
                return False
        return specified(a_gen, rep.n_genes) < specified(a_spec, rep.n_genes)
    differs = False
    for i in range(a_gen.shape[0]):
        if a_gen[i] > a_spec[i] or b_gen[i] < b_spec[i]:
            return False
        if a_gen[i] != a_spec[i] or b_gen[i] != b_spec[i]:
            differs = True
    return differs


@backend.kernel
def generality(a, b, rep):
    """Ternary: the number of '#'. Interval: the share of the space covered, summed over attributes."""
    if rep.ternary:
        return float(rep.n_genes - specified(a, rep.n_genes))
    g = 0.0
    for i in range(a.shape[0]):
        g += (b[i] - a[i] + 1) / (rep.high[i] - rep.low[i] + 1)
    return g


@backend.kernel
def cover_genes(raw, rep, prm, draws):
    """GENERATE COVERING CLASSIFIER's condition: each bit '#' with probability ``P_#``, else the input
    bit; or (§4.2.2 (1)) ``l_i = x_i - R[0, s_0]``, ``u_i = x_i + R[0, s_0]`` clipped to the space (per
    attribute, the lower spread is drawn first)."""
    genes = np.empty(rep.n_genes, dtype=np.int64)
    if rep.ternary:
        for i in range(rep.n_genes):
            genes[i] = HASH if uniform(draws) < prm.p_hash else raw[i]
    else:
        for i in range(rep.n_genes // 2):
            genes[2 * i] = max(raw[i] - below(draws, prm.s_0 + 1), rep.low[i])
            genes[2 * i + 1] = min(raw[i] + below(draws, prm.s_0 + 1), rep.high[i])
    return genes


@backend.kernel
def crossover(g0, g1, x, y):
    """APPLY CROSSOVER (two-point), in place: genes ``min(x, y)`` to ``max(x, y)`` (exclusive) swap."""
    if x > y:
        x, y = y, x
    for i in range(x, y):
        g0[i], g1[i] = g1[i], g0[i]


@backend.kernel
def repair(genes, rep):
    """Interval genes after crossover: a lower bound above its upper one is swapped back."""
    if not rep.ternary:
        for i in range(rep.n_genes // 2):
            if genes[2 * i] > genes[2 * i + 1]:
                genes[2 * i], genes[2 * i + 1] = genes[2 * i + 1], genes[2 * i]


@backend.kernel
def mutate(genes, raw, prm, draws, rep):
    """Niche mutation, in place. Ternary: with probability ``mu`` a bit flips between '#' and the
    niche's input bit. Interval (§4.2.2 (2)): with probability ``mu`` a bound moves by a step in
    ``[-s_0, s_0]``, drawn right after its own mutation draw; the niche's input stays inside and the
    bounds inside the space."""
    if rep.ternary:
        for i in range(rep.n_genes):
            if uniform(draws) < prm.mu:
                genes[i] = raw[i] if genes[i] == HASH else HASH
        return
    s0 = prm.s_0
    for i in range(rep.n_genes):
        if uniform(draws) < prm.mu:
            genes[i] += below(draws, 2 * s0 + 1) - s0
    for i in range(rep.n_genes // 2):
        genes[2 * i] = min(max(min(genes[2 * i], raw[i]), rep.low[i]), rep.high[i])
        genes[2 * i + 1] = min(max(max(genes[2 * i + 1], raw[i]), rep.low[i]), rep.high[i])
