"""The sequential operators of the core as plain module-level functions: one source, loaded twice.

:mod:`agents.lcs.steps` explains what the operators do. This file is the single source of both paths:
imported normally (``agents.lcs._operators``) it is the Python path over the vectorised numpy primitives
of :mod:`agents.lcs.kernels`; loaded a second time by :mod:`agents.lcs.steps` as
``agents.lcs._operators_numba`` with ``COMPILE = True`` injected into its globals before the code runs,
every ``@jit`` below is ``numba.njit(cache=True)`` and the primitives are the compiled ones. Each compiled
operator is then a top-level function of a real file, which numba's on-disk cache keys by file, name and
line (closures made inside a function are keyed by their pickled cell contents, which change with every
process, so they never hit and add a cache entry per process).

numba's cache is invalidated only by changes to this file: after editing a compiled primitive in
:mod:`agents.lcs.kernels` that the operators call, clear ``agents/lcs/__pycache__/_operators.*`` (or
touch this file).
"""

from __future__ import annotations

import math

import numpy as np

from agents.lcs import backend, kernels

HASH = 2  # the gene of a don't-care bit '#'

# Indices of the parameter vector.
(BETA, ALPHA, EPS0, NU, THETA_GA, CHI, MU, THETA_DEL, DELTA, THETA_SUB, P_HASH, P_I, EPS_I, F_I, TAU,
 S_0, N_MAX, GA_SUB, AS_SUB, TOURNAMENT, NEIGHBOUR, THETA_MNA, NORM_ERR, TCHEBY, ACCRUED,
 CHILD_INIT) = range(26)  # fmt: skip
N_PARAMS = 26

# Values of ``prm[CHILD_INIT]`` (the config's ``child_initial``, ``steps.CHILD_CODES``): what a GA child
# starts from.
CHILD_AVERAGED = 0  # Butz & Wilson: the parents' error, and a tenth of their fitness (averaged on crossover)
CHILD_CROSSOVER = 1  # thesis §5.4.1's ch_a: a child of crossover gets eps_I and F_I
CHILD_ERROR = 2  # thesis §6.4: every child gets the initial error eps_I

RHO = 0.01
"""Weight of the augmentation term of the Tchebycheff scalarisation (``scalarise``): it breaks the
ties of the max between weakly dominated vectors (Steuer & Choo's augmented Tchebycheff)."""

COMPILE = bool(globals().get("COMPILE", False))
"""True in the copy :mod:`agents.lcs.steps` loads for numba (it sets the name before this code runs)."""


def _identity(function):
    return function


if COMPILE:
    jit = backend.jit
    uniform = kernels._uniform_nb
    match_ternary, match_interval = kernels._match_ternary_nb, kernels._match_interval_nb
    deletion_slot, update_set, identical = (
        kernels._deletion_slot_nb,
        kernels._update_set_nb,
        kernels._identical_nb,
    )
    free_slot, micro_size, prediction_array = (
        kernels._free_slot_nb,
        kernels._micro_size_nb,
        kernels._prediction_array_nb,
    )
else:
    jit = _identity
    uniform = kernels._uniform_py
    match_ternary, match_interval = kernels._match_ternary_np, kernels._match_interval_np
    deletion_slot, update_set, identical = (
        kernels._deletion_slot_np,
        kernels._update_set_np,
        kernels._identical_np,
    )
    free_slot, micro_size, prediction_array = (
        kernels._free_slot_np,
        kernels._micro_size_np,
        kernels._prediction_array_np,
    )


@jit
def below(rng, n):
    """A uniform integer in ``[0, n)`` from one uniform draw."""
    j = int(uniform(rng) * n)
    return j if j < n else n - 1


@jit
def genes_of(P, slot, R):
    """The condition of ``slot`` as genes: 0/1/``HASH`` per bit, or ``l_0, u_0, l_1, ...``."""
    cond_a, cond_b = P[0], P[1]
    ternary, n_genes = R[0], R[1]
    out = np.empty(n_genes, dtype=np.int64)
    if ternary:
        for i in range(n_genes):
            w, b = i // 64, i % 64
            if (cond_a[slot, w] >> b) & 1:
                out[i] = (cond_b[slot, w] >> b) & 1
            else:
                out[i] = HASH
    else:
        for i in range(n_genes // 2):
            out[2 * i] = cond_a[slot, i]
            out[2 * i + 1] = cond_b[slot, i]
    return out


@jit
def planes_of(genes, R, width):
    """The inverse of :func:`genes_of`: the two condition rows."""
    ternary, n_genes = R[0], R[1]
    a = np.zeros(width, dtype=np.int64)
    b = np.zeros(width, dtype=np.int64)
    if ternary:
        one = np.int64(1)
        for i in range(n_genes):
            if genes[i] != HASH:
                w, s = i // 64, i % 64
                a[w] |= one << s
                if genes[i] == 1:
                    b[w] |= one << s
    else:
        for i in range(n_genes // 2):
            a[i] = genes[2 * i]
            b[i] = genes[2 * i + 1]
    return a, b


@jit
def specified(a, n_bits):
    """The number of specified (non-'#') bits of a care plane."""
    c = 0
    for i in range(n_bits):
        c += (a[i // 64] >> (i % 64)) & 1
    return c


@jit
def is_more_general(a_gen, b_gen, a_spec, b_spec, R):
    """Ternary: ``gen`` specifies only bits ``spec`` specifies alike, and fewer of them. Interval
    (thesis §4.2.2 (4)): ``gen`` contains ``spec`` and differs from it."""
    if R[0]:
        for w in range(a_gen.shape[0]):
            if (a_gen[w] & ~a_spec[w]) != 0 or ((b_gen[w] ^ b_spec[w]) & a_gen[w]) != 0:
                return False
        return specified(a_gen, R[1]) < specified(a_spec, R[1])
    differs = False
    for i in range(a_gen.shape[0]):
        if a_gen[i] > a_spec[i] or b_gen[i] < b_spec[i]:
            return False
        if a_gen[i] != a_spec[i] or b_gen[i] != b_spec[i]:
            differs = True
    return differs


@jit
def generality(a, b, R):
    """Ternary: the number of '#'. Interval: the share of the space covered, summed over attributes."""
    if R[0]:
        return float(R[1] - specified(a, R[1]))
    low, high = R[2], R[3]
    g = 0.0
    for i in range(a.shape[0]):
        g += (b[i] - a[i] + 1) / (high[i] - low[i] + 1)
    return g


@jit
def could_subsume(P, slot, scale, prm):
    """COULD SUBSUME: experienced (``exp > theta_sub``) and accurate in every objective."""
    exp, eps = P[5], P[9]
    if exp[slot] <= prm[THETA_SUB]:
        return False
    for o in range(eps.shape[1]):  # noqa: SIM110 - numba compiles the loop, not all(generator)
        if not eps[slot, o] / scale[o] < prm[EPS0]:
            return False
    return True


@jit
def does_subsume(P, slot, a, b, act, w, scale, prm, R):
    """DOES SUBSUME: same action and weight, could subsume, and more general."""
    return (
        P[2][slot] == act
        and P[3][slot] == w
        and could_subsume(P, slot, scale, prm)
        and is_more_general(P[0][slot], P[1][slot], a, b, R)
    )


@jit
def add(P, a, b, act, w, p, eps, fit, ts, asz):
    """Write a new macro-classifier into the lowest free slot; -1 when there is none."""
    cond_a, cond_b, action, weight, num, exp, tss, aszs, ps, epss, fits, uid, counter = P
    slot = free_slot(num)
    if slot < 0:
        return slot
    cond_a[slot] = a
    cond_b[slot] = b
    action[slot] = act
    weight[slot] = w
    num[slot] = 1
    exp[slot] = 0
    tss[slot] = ts
    aszs[slot] = asz
    ps[slot] = p
    epss[slot] = eps
    fits[slot] = fit
    uid[slot] = counter[0]
    counter[0] += 1
    counter[1] = max(counter[1], slot + 1)
    return slot


@jit
def delete(P, prm, rng):
    """DELETE FROM POPULATION: above N micro-classifiers, one loses numerosity by roulette on the
    deletion vote (``kernels.deletion_slot``)."""
    num, hw = P[4], P[12][1]
    if micro_size(num[:hw]) <= prm[N_MAX]:
        return
    slot = deletion_slot(num[:hw], P[7][:hw], P[5][:hw], P[10][:hw], int(prm[THETA_DEL]), prm[DELTA],
                         uniform(rng))  # fmt: skip
    if num[slot] > 1:
        num[slot] -= 1
    else:
        num[slot] = 0
        P[11][slot] = 0


@jit
def insert(P, a, b, act, w, p, eps, fit, asz, t):
    """INSERT IN POPULATION: an identical classifier gains numerosity, else the child is added."""
    hw = P[12][1]
    same = identical(P[0][:hw], P[1][:hw], P[2][:hw], P[3][:hw], P[4][:hw], a, b, act, w)
    if same >= 0:
        P[4][same] += 1
        return same
    return add(P, a, b, act, w, p, eps, fit, t, asz)


@jit
def cover_genes(raw, R, prm, rng):
    """GENERATE COVERING CLASSIFIER's condition: each bit '#' with probability ``P_#``, else the input
    bit; or (§4.2.2 (1)) ``l_i = x_i - R[0, s_0]``, ``u_i = x_i + R[0, s_0]`` clipped to the space."""
    ternary, n_genes, low, high = R
    genes = np.empty(n_genes, dtype=np.int64)
    if ternary:
        for i in range(n_genes):
            genes[i] = HASH if uniform(rng) < prm[P_HASH] else raw[i]
    else:
        s0 = int(prm[S_0])
        for i in range(n_genes // 2):
            genes[2 * i] = max(raw[i] - below(rng, s0 + 1), low[i])
            genes[2 * i + 1] = min(raw[i] + below(rng, s0 + 1), high[i])
    return genes


@jit
def match(P, x, R):
    hw = P[12][1]
    if R[0]:
        return match_ternary(P[0][:hw], P[1][:hw], P[4][:hw], x)
    return match_interval(P[0][:hw], P[1][:hw], P[4][:hw], x)


@jit
def initial_values(prm, k):
    """``p_I``, ``epsilon_I`` and ``F_I`` of a new classifier, as three vectors of ``k`` objectives: each
    one value for every objective, or, when the parameter vector carries ``3 k`` more entries after the
    named ones (``steps.params``: the ``k`` values of ``p_I``, then of ``epsilon_I``, then of ``F_I``),
    one value per objective (thesis §5.6.2 sets them per objective)."""
    out = np.empty((3, k))
    out[0] = prm[P_I]
    out[1] = prm[EPS_I]
    out[2] = prm[F_I]
    if prm.shape[0] == N_PARAMS + 3 * k:
        for j in range(3):
            for o in range(k):
                out[j, o] = prm[N_PARAMS + j * k + o]
    return out


@jit
def match_cover(P, raw, x, t, n_weights, n_actions, prm, rng, R):
    """GENERATE MATCH SET with covering: until every weight's match set advocates ``theta_mna``
    actions, cover one missing action of the first short weight, then delete. Returns the match set
    and False if it stopped for want of a free slot (the caller grows the arrays and calls again)."""
    width = P[0].shape[1]
    k = P[8].shape[1]
    idx = match(P, x, R)
    present = np.zeros((n_weights, n_actions), dtype=np.bool_)
    missing = np.empty(n_actions, dtype=np.int64)
    while True:
        present[:, :] = False
        for j in range(idx.shape[0]):
            present[P[3][idx[j]], P[2][idx[j]]] = True
        short = -1
        for w in range(n_weights):
            c = 0
            for a in range(n_actions):
                c += present[w, a]
            if c < prm[THETA_MNA]:
                short = w
                break
        if short < 0:
            return idx, True
        if free_slot(P[4]) < 0:
            return idx, False
        m = 0
        for a in range(n_actions):
            if not present[short, a]:
                missing[m] = a
                m += 1
        act = missing[below(rng, m)]
        ca, cb = planes_of(cover_genes(raw, R, prm, rng), R, width)
        init = initial_values(prm, k)
        add(P, ca, cb, act, short, init[0], init[1], init[2], t, 1.0)
        delete(P, prm, rng)
        idx = match(P, x, R)


@jit
def mean_fitness(fit, slot):
    f = fit[slot, 0]
    for o in range(1, fit.shape[1]):
        f = f + fit[slot, o]
    return f / fit.shape[1]


@jit
def select_offspring(P, pool, prm, rng):
    """SELECT OFFSPRING by roulette wheel on (mean) fitness, or by tournament on micro-fitness (each
    micro-classifier enters with probability ``tau``; Butz, Sastry & Goldberg 2003)."""
    num, fit = P[4], P[10]
    n = pool.shape[0]
    if not prm[TOURNAMENT]:
        acc = np.empty(n)
        total = 0.0
        for j in range(n):
            total += mean_fitness(fit, pool[j])
            acc[j] = total
        choice = uniform(rng) * total
        for j in range(n):
            if acc[j] > choice:
                return pool[j]
        return pool[n - 1]
    keep = 1.0 - prm[TAU]
    while True:
        best = -1
        best_micro = 0.0
        for j in range(n):
            s = pool[j]
            entered = uniform(rng) < 1.0 - math.pow(keep, num[s])
            micro = mean_fitness(fit, s) / num[s]
            if entered and (best < 0 or micro > best_micro):
                best, best_micro = s, micro
        if best >= 0:
            return best


@jit
def crossover(g0, g1, x, y):
    """APPLY CROSSOVER (two-point), in place: genes ``min(x, y)`` to ``max(x, y)`` (exclusive) swap."""
    if x > y:
        x, y = y, x
    for i in range(x, y):
        g0[i], g1[i] = g1[i], g0[i]


@jit
def repair(genes, R):
    """Interval genes after crossover: a lower bound above its upper one is swapped back."""
    if not R[0]:
        for i in range(R[1] // 2):
            if genes[2 * i] > genes[2 * i + 1]:
                genes[2 * i], genes[2 * i + 1] = genes[2 * i + 1], genes[2 * i]


@jit
def mutate(genes, raw, prm, rng, R):
    """Niche mutation, in place. Ternary: with probability ``mu`` a bit flips between '#' and the
    niche's input bit. Interval (§4.2.2 (2)): with probability ``mu`` a bound moves by a step in
    ``[-s_0, s_0]``; the niche's input stays inside and the bounds inside the space."""
    ternary, n_genes, low, high = R
    mu = prm[MU]
    if ternary:
        for i in range(n_genes):
            if uniform(rng) < mu:
                genes[i] = raw[i] if genes[i] == HASH else HASH
        return
    s0 = int(prm[S_0])
    for i in range(n_genes):
        if uniform(rng) < mu:
            genes[i] += below(rng, 2 * s0 + 1) - s0
    for i in range(n_genes // 2):
        genes[2 * i] = min(max(min(genes[2 * i], raw[i]), low[i]), high[i])
        genes[2 * i + 1] = min(max(max(genes[2 * i + 1], raw[i]), low[i]), high[i])


@jit
def neighbour_update(P, pool, pool_uid, children, weights, z_star, span):
    """§4.2.1 steps (3)-(4): raise ``z*`` to the children's predictions, then give each living member
    ``l`` of the pool a child's prediction vector when that is nearer to ``z*`` in the Tchebycheff
    metric ``g(p | lambda_l, z*) = max_o lambda_lo |z*_o - p_o| / range_o``."""
    num, weight, p, uid = P[4], P[3], P[8], P[11]
    k = z_star.shape[0]
    for c in range(children.shape[0]):
        for o in range(k):
            z_star[o] = max(z_star[o], children[c, o])
    for j in range(pool.shape[0]):
        s = pool[j]
        if num[s] == 0 or uid[s] != pool_uid[j]:
            continue
        lam = weights[weight[s]]
        current = -np.inf
        for o in range(k):
            current = max(current, lam[o] * abs(z_star[o] - p[s, o]) / span[o])
        for c in range(children.shape[0]):
            g = -np.inf
            for o in range(k):
                g = max(g, lam[o] * abs(z_star[o] - children[c, o]) / span[o])
            if g < current:
                p[s] = children[c]
                current = g


@jit
def reproduce(P, pool, raw, w, t, prm, rng, R, n_actions, weights, z_star, span, scale):
    """The GA's offspring: two parents, crossover with probability ``chi`` (p, eps, F averaged),
    mutation of condition and action, GA subsumption or insertion, deletion after each child. A child's
    error and fitness start from ``prm[CHILD_INIT]``'s rule (``CHILD_AVERAGED`` and the others above)."""
    uid, ps, epss, fits, aszs, actions = P[11], P[8], P[9], P[10], P[7], P[2]
    width, k = P[0].shape[1], ps.shape[1]
    parents = np.empty(2, dtype=np.int64)
    parent_uid = np.empty(2, dtype=np.int64)
    for c in range(2):
        parents[c] = select_offspring(P, pool, prm, rng)
    for c in range(2):
        parent_uid[c] = uid[parents[c]]
    g0, g1 = genes_of(P, parents[0], R), genes_of(P, parents[1], R)
    p = np.empty((2, k))
    eps = np.empty((2, k))
    fit = np.empty((2, k))
    for c in range(2):
        p[c] = ps[parents[c]]
        eps[c] = epss[parents[c]]
        fit[c] = fits[parents[c]]
    crossed = uniform(rng) < prm[CHI]
    if crossed:
        n_genes = R[1]
        x = int(uniform(rng) * (n_genes + 1))
        y = int(uniform(rng) * (n_genes + 1))
        crossover(g0, g1, x, y)
        repair(g0, R)
        repair(g1, R)
        for o in range(k):
            p[0, o] = p[1, o] = (p[0, o] + p[1, o]) / 2
            eps[0, o] = eps[1, o] = (eps[0, o] + eps[1, o]) / 2
            fit[0, o] = fit[1, o] = (fit[0, o] + fit[1, o]) / 2
    for c in range(2):
        genes = g0 if c == 0 else g1
        child_fit = fit[c] * 0.1
        if prm[CHILD_INIT] == CHILD_CROSSOVER and crossed:
            init = initial_values(prm, k)
            eps[c] = init[1]
            child_fit = init[2].copy()
        elif prm[CHILD_INIT] == CHILD_ERROR:
            eps[c] = initial_values(prm, k)[1]
        mutate(genes, raw, prm, rng, R)
        act = actions[parents[c]]
        if n_actions > 1 and uniform(rng) < prm[MU]:
            other = below(rng, n_actions - 1)
            act = other if other < act else other + 1
        a, b = planes_of(genes, R, width)
        absorbed = False
        if prm[GA_SUB]:
            for q in range(2):
                s = parents[q]
                if uid[s] == parent_uid[q] and does_subsume(P, s, a, b, act, w, scale, prm, R):
                    P[4][s] += 1
                    absorbed = True
                    break
        if not absorbed:
            insert(P, a, b, act, w, p[c], eps[c], child_fit, aszs[parents[c]], t)
        delete(P, prm, rng)
    if prm[NEIGHBOUR]:
        pool_uid = np.empty(pool.shape[0], dtype=np.int64)
        for j in range(pool.shape[0]):
            pool_uid[j] = uid[pool[j]]
        neighbour_update(P, pool, pool_uid, p, weights, z_star, span)


@jit
def run_ga(P, idx, raw, t, prm, rng, R, n_actions, weights, neighbours, z_star, span, scale):
    """RUN GA in the action set ``idx`` for every weight (ascending) whose niche's numerosity-weighted
    mean time since its last GA exceeds ``theta_GA``; parents come from the weight's neighbourhood."""
    weight, num, ts, uid = P[3], P[4], P[6], P[11]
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
    for w in range(weights.shape[0]):
        # The GA of an earlier weight may have deleted members of this set: keep the living ones.
        stamp, count, members = 0, 0, 0
        for j in range(n):
            s = live[j]
            alive[j] = alive[j] and uid[s] == uids[j]
            if alive[j] and weight[s] == w:
                stamp += ts[s] * num[s]
                count += num[s]
                members += 1
        if members == 0 or t - stamp / count <= prm[THETA_GA]:
            continue
        m = 0
        pool = np.empty(n, dtype=np.int64)
        for j in range(n):
            s = live[j]
            if not alive[j]:
                continue
            if weight[s] == w:
                ts[s] = t
            for q in range(neighbours.shape[1]):
                if weight[s] == neighbours[w, q]:
                    pool[m] = s
                    m += 1
                    break
        reproduce(P, pool[:m], raw, w, t, prm, rng, R, n_actions, weights, z_star, span, scale)


@jit
def as_subsumption(P, idx, scale, prm, rng, R):
    """DO ACTION SET SUBSUMPTION within each weight's action set: its most general accurate,
    experienced classifier (ties broken at random) absorbs every classifier it is more general than."""
    cond_a, cond_b, weight, num, uid = P[0], P[1], P[3], P[4], P[11]
    n_w = 0
    for j in range(idx.shape[0]):
        n_w = max(n_w, weight[idx[j]] + 1)
    for w in range(n_w):
        best, best_gen = -1, -np.inf
        for j in range(idx.shape[0]):
            s = idx[j]
            if weight[s] != w or not could_subsume(P, s, scale, prm):
                continue
            gen = generality(cond_a[s], cond_b[s], R)
            if best < 0 or gen > best_gen or (gen == best_gen and uniform(rng) < 0.5):
                best, best_gen = s, gen
        if best < 0:
            continue
        for j in range(idx.shape[0]):
            s = idx[j]
            if (
                weight[s] == w
                and s != best
                and num[s] > 0
                and is_more_general(cond_a[best], cond_b[best], cond_a[s], cond_b[s], R)
            ):
                num[best] += num[s]
                num[s] = 0
                uid[s] = 0


@jit
def payoff_range(lo, hi):
    span = np.empty(lo.shape[0])
    for o in range(lo.shape[0]):
        d = hi[o] - lo[o]
        span[o] = d if (math.isfinite(d) and d > 0) else 1.0
    return span


@jit
def learn_set(P, idx, uids, targets, raw, t, prm, rng, R, n_actions, weights, neighbours, lo, hi,
              z_star):  # fmt: skip
    """One explore step's learning on an action set: the living members are updated towards
    ``targets`` (one row per weight), action-set subsumption if enabled, then the GA."""
    keep = np.empty(idx.shape[0], dtype=np.int64)
    n = 0
    for j in range(idx.shape[0]):
        if P[11][idx[j]] == uids[j]:
            keep[n] = idx[j]
            n += 1
    if n == 0:
        return
    live = keep[:n]
    for w in range(targets.shape[0]):
        for o in range(targets.shape[1]):
            lo[o] = min(lo[o], targets[w, o])
            hi[o] = max(hi[o], targets[w, o])
    span = payoff_range(lo, hi)
    scale = span.copy() if prm[NORM_ERR] else np.ones(lo.shape[0])
    update_set(live, targets, P[3], P[4], P[5], P[8], P[9], P[7], P[10], scale, prm[BETA],
               prm[ALPHA], prm[EPS0], prm[NU])  # fmt: skip
    if prm[AS_SUB]:
        as_subsumption(P, live, scale, prm, rng, R)
    run_ga(P, live, raw, t, prm, rng, R, n_actions, weights, neighbours, z_star, span, scale)


@jit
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


@jit
def best(row):
    """Argmax ignoring NaN (no classifier); ties go to the lowest action."""
    b, bv = 0, -np.inf
    for a in range(row.shape[0]):
        v = row[a] if not math.isnan(row[a]) else -np.inf
        if v > bv:
            b, bv = a, v
    return b


@jit
def step(P, R, prm, rng, raw, x, t, explore, weight, p_explore, gamma, normalise, n_actions, weights,
         neighbours, lo, hi, z_star, prev_set, prev_uid, prev_reward, prev_raw, has_prev, acc, disc):  # fmt: skip
    """One step of a problem up to the env: GENERATE MATCH SET (covering when exploring), GENERATE
    PREDICTION ARRAY, SELECT ACTION, the action set; when exploring, the previous action set learns
    towards ``r + gamma PA_w[a*_w]`` (eq 4.2; ``learn_set``). With ``accrued`` on, weights rank
    ``acc + disc PA`` (``acc`` the problem's discounted return so far, ``disc = gamma^t``) instead of
    ``PA``, in the selection and in ``a*``. Returns ``(action, action set, its uids, done)``; ``done``
    False means covering needs free slots (grow, then call again)."""
    n_w = weights.shape[0]
    if explore:
        idx, done = match_cover(P, raw, x, t, n_w, n_actions, prm, rng, R)
        if not done:
            return -1, idx, idx, False
    else:
        idx = match(P, x, R)
    pa = prediction_array(idx, P[2], P[3], P[8], P[10], n_w, n_actions)
    # SELECT ACTION: explore -> a random advocated action with probability p_explr, else greedy.
    present = np.zeros(n_actions, dtype=np.bool_)
    n_present = 0
    for a in range(n_actions):
        for w in range(n_w):
            if not math.isnan(pa[w, a, 0]):
                present[a] = True
                n_present += 1
                break
    ranked = acc + disc * pa if prm[ACCRUED] > 0.0 else pa
    scores = scalarise(ranked, weights, lo, hi, normalise, prm[TCHEBY] > 0.0)
    if n_present == 0:
        action = below(rng, n_actions)
    elif explore and uniform(rng) < p_explore:
        j = below(rng, n_present)
        action = -1
        for a in range(n_actions):
            if present[a]:
                if j == 0:
                    action = a
                    break
                j -= 1
    else:
        action = best(scores[weight])
    m = 0
    a_set = np.empty(idx.shape[0], dtype=np.int64)
    for j in range(idx.shape[0]):
        if P[2][idx[j]] == action:
            a_set[m] = idx[j]
            m += 1
    a_set = a_set[:m]
    a_uid = a_set.copy()
    for j in range(m):
        a_uid[j] = P[11][a_set[j]]
    if explore and has_prev:
        k = pa.shape[2]
        targets = np.empty((n_w, k))
        for w in range(n_w):
            a_star = best(scores[w])
            for o in range(k):
                nxt = pa[w, a_star, o]
                targets[w, o] = prev_reward[o] + gamma * (0.0 if math.isnan(nxt) else nxt)
        learn_set(P, prev_set, prev_uid, targets, prev_raw, t, prm, rng, R, n_actions, weights,
                  neighbours, lo, hi, z_star)  # fmt: skip
    return action, a_set, a_uid, True
