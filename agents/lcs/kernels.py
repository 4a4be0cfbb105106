"""The primitives of the core that scan the population, each in its two fast forms.

A vectorised numpy expression (what Python runs) and a loop (what numba compiles, marked
``@backend.loop_of`` the expression). Both add in slot order: the numpy forms use ``bincount`` and
``cumsum``, which accumulate sequentially, never the pairwise ``sum``; so both give bit-identical results
and a seed gives the same learning curve on either path. Every primitive is deterministic: the random
numbers come from the caller's :class:`~agents.lcs.records.Draws` (``uniform``, ``below``).

Arrays are the :class:`~agents.lcs.records.Classifiers` fields: ``num`` is each slot's numerosity (0 =
free), ``p``/``eps``/``fit`` have one column per objective, ``weight`` is the MOXCS weight index.
"""

from __future__ import annotations

import math

import numpy as np

from agents.lcs import backend

# The smallest normal float: the divisor of a deletion vote whose fitness has underflowed to zero.
TINY = float(np.finfo(np.float64).tiny)


# ------------------------------------------------------------------------------------------ draws
@backend.kernel
def uniform(draws):
    """The next uniform draw of the block (``Draws``)."""
    i = draws.pos[0]
    draws.pos[0] = i + 1
    return draws.buf[i % draws.buf.shape[0]]


@backend.kernel
def below(draws, n):
    """A uniform integer in ``[0, n)`` from one uniform draw."""
    j = int(uniform(draws) * n)
    return j if j < n else n - 1


# ------------------------------------------------------------------------------------------ matching
def match_slots(cond_a, cond_b, num, x, ternary):
    """The occupied slots whose condition matches ``x``. Ternary (``x`` the packed bits): ``(x ^ value) &
    care == 0`` in every word. Interval (``x`` the integers): ``lo <= x <= hi`` for every attribute."""
    if ternary:
        return np.flatnonzero((num > 0) & np.all(((cond_b ^ x) & cond_a) == 0, axis=1))
    return np.flatnonzero((num > 0) & np.all((cond_a <= x) & (x <= cond_b), axis=1))


@backend.loop_of(match_slots)
def _match_slots_loop(cond_a, cond_b, num, x, ternary):  # pragma: no cover - compiled
    # One loop per representation, so that the test of every slot carries no branch on it; each stops
    # at the first word or attribute that fails, as most classifiers do.
    n, width = cond_a.shape
    out = np.empty(n, dtype=np.int64)
    k = 0
    if ternary:
        for i in range(n):
            j = 0
            while j < width and ((cond_b[i, j] ^ x[j]) & cond_a[i, j]) == 0:
                j += 1
            if num[i] != 0 and j == width:
                out[k] = i
                k += 1
        return out[:k]
    for i in range(n):
        if num[i] == 0:
            continue
        for j in range(width):
            if x[j] < cond_a[i, j] or x[j] > cond_b[i, j]:
                break
        else:
            out[k] = i
            k += 1
    return out[:k]


# ------------------------------------------------------------------------------------------ prediction
def prediction_array(pop, idx, n_weights, n_actions):
    """The fitness-weighted prediction array ``PA[w, a, o]`` of the match set ``idx`` (NaN: no classifier).

    Butz & Wilson's GENERATE PREDICTION ARRAY, per weight and per objective (thesis eq 2.24; §4.2.1:
    the prediction array of each objective is computed separately, the same way as in XCS)."""
    k_obj = pop.p.shape[1]
    size = n_weights * n_actions
    key = pop.weight[idx] * n_actions + pop.action[idx]
    count = np.bincount(key, minlength=size)
    pa = np.empty((size, k_obj))
    for o in range(k_obj):
        f = pop.fit[idx, o]
        num = np.bincount(key, weights=pop.p[idx, o] * f, minlength=size)
        den = np.bincount(key, weights=f, minlength=size)
        safe = np.where(den != 0.0, den, 1.0)
        pa[:, o] = np.where(den != 0.0, num / safe, num)
    pa[count == 0] = np.nan
    return pa.reshape(n_weights, n_actions, k_obj)


@backend.loop_of(prediction_array)
def _prediction_array_loop(pop, idx, n_weights, n_actions):  # pragma: no cover - compiled
    k_obj = pop.p.shape[1]
    num = np.zeros((n_weights, n_actions, k_obj))
    den = np.zeros((n_weights, n_actions, k_obj))
    count = np.zeros((n_weights, n_actions), dtype=np.int64)
    for j in range(idx.shape[0]):
        i = idx[j]
        w = pop.weight[i]
        a = pop.action[i]
        count[w, a] += 1
        for o in range(k_obj):
            num[w, a, o] += pop.p[i, o] * pop.fit[i, o]
            den[w, a, o] += pop.fit[i, o]
    pa = np.empty((n_weights, n_actions, k_obj))
    for w in range(n_weights):
        for a in range(n_actions):
            for o in range(k_obj):
                if count[w, a] == 0:
                    pa[w, a, o] = np.nan
                elif den[w, a, o] != 0.0:
                    pa[w, a, o] = num[w, a, o] / den[w, a, o]
                else:
                    pa[w, a, o] = num[w, a, o]
    return pa


# ------------------------------------------------------------------------------------------ update set
def update_set(pop, idx, targets, scale, prm):
    """Butz & Wilson's UPDATE SET and UPDATE FITNESS on the action set ``idx``, in place.

    ``targets[w]`` is the payoff vector ``P = r + gamma * PA_w[a*]`` of weight ``w`` (thesis eq
    2.21-2.22); experience, then prediction, prediction error and action-set size with the MAM rule
    (``1 / exp`` while ``exp < 1 / beta``), then accuracy ``kappa = alpha (eps / eps0) ** -nu`` (1 below
    ``eps0``), relative accuracy within the niche of each weight, and fitness. ``scale[o]`` divides the
    error of objective ``o`` before it is compared with ``eps0`` (1 for XCS; the payoff range for MOXCS,
    whose errors the thesis normalises to [0, 1], §4.2.1)."""
    beta, eps0, nu = prm.beta, prm.epsilon_0, prm.nu
    n_weights, k_obj = targets.shape
    w = pop.weight[idx]
    n = pop.num[idx]
    set_size = np.bincount(w, weights=n.astype(np.float64), minlength=n_weights)
    pop.exp[idx] += 1
    e = pop.exp[idx].astype(np.float64)
    young = e < 1.0 / beta
    target = targets[w]  # one row of targets per classifier: the target of its weight
    pi = pop.p[idx]
    pi = pi + np.where(young[:, None], (target - pi) / e[:, None], beta * (target - pi))
    pop.p[idx] = pi
    ei = pop.eps[idx]
    dev = np.abs(target - pi) - ei
    pop.eps[idx] = ei + np.where(young[:, None], dev / e[:, None], beta * dev)
    ai = pop.asz[idx]
    size = set_size[w]
    pop.asz[idx] = ai + np.where(young, (size - ai) / e, beta * (size - ai))
    err = pop.eps[idx] / scale
    kappa = np.ones_like(err)
    low = err >= eps0
    if low.any():
        # libm's pow, as the compiled path uses: numpy's own SIMD power differs in the last bit.
        ratio = (err[low] / eps0).tolist()
        kappa[low] = prm.alpha * np.array([math.pow(r, -nu) for r in ratio])
    nf = n.astype(np.float64)
    fi = pop.fit[idx]
    for o in range(k_obj):
        weighted = kappa[:, o] * nf
        acc_sum = np.bincount(w, weights=weighted, minlength=n_weights)
        fi[:, o] = fi[:, o] + beta * (weighted / acc_sum[w] - fi[:, o])
    pop.fit[idx] = fi


@backend.loop_of(update_set)
def _update_set_loop(pop, idx, targets, scale, prm):  # pragma: no cover - compiled
    beta, eps0 = prm.beta, prm.epsilon_0
    num, exp, p, eps, asz, fit, weight = pop.num, pop.exp, pop.p, pop.eps, pop.asz, pop.fit, pop.weight
    n_weights, k_obj = targets.shape
    set_size = np.zeros(n_weights, dtype=np.int64)
    for j in range(idx.shape[0]):
        set_size[weight[idx[j]]] += num[idx[j]]
    mam = 1.0 / beta
    for j in range(idx.shape[0]):
        i = idx[j]
        w = weight[i]
        exp[i] += 1
        e = float(exp[i])
        for o in range(k_obj):
            target = targets[w, o]
            if e < mam:
                p[i, o] = p[i, o] + (target - p[i, o]) / e
            else:
                p[i, o] = p[i, o] + beta * (target - p[i, o])
            if e < mam:
                eps[i, o] = eps[i, o] + (abs(target - p[i, o]) - eps[i, o]) / e
            else:
                eps[i, o] = eps[i, o] + beta * (abs(target - p[i, o]) - eps[i, o])
        if e < mam:
            asz[i] = asz[i] + (set_size[w] - asz[i]) / e
        else:
            asz[i] = asz[i] + beta * (set_size[w] - asz[i])
    kappa = np.empty((idx.shape[0], k_obj))
    acc_sum = np.zeros((n_weights, k_obj))
    for j in range(idx.shape[0]):
        i = idx[j]
        for o in range(k_obj):
            err = eps[i, o] / scale[o]
            if err < eps0:
                kappa[j, o] = 1.0
            else:
                kappa[j, o] = prm.alpha * (err / eps0) ** (-prm.nu)
            acc_sum[weight[i], o] += kappa[j, o] * num[i]
    for j in range(idx.shape[0]):
        i = idx[j]
        for o in range(k_obj):
            fit[i, o] = fit[i, o] + beta * (kappa[j, o] * num[i] / acc_sum[weight[i], o] - fit[i, o])


# ------------------------------------------------------------------------------------------ deletion
def deletion_slot(num, asz, exp, fit, theta_del, delta, u):
    """The slot Butz & Wilson's DELETE FROM POPULATION picks by roulette on the deletion vote.

    vote = as * n, multiplied by ``<F> / (F / n)`` when the classifier is experienced (``exp >
    theta_del``) and its micro-fitness is below ``delta`` times the population's mean ``<F>``; ``u`` is
    the uniform draw of the wheel. MOXCS classifiers use the mean of their fitness vector. Both sides of
    ``F / n < delta <F>`` are summed over the k objectives (k times the means): exact when k is a power
    of two, as it is for XCS and the bi-objective MOXCS, so the textbook formula picks the same slots."""
    active = np.flatnonzero(num > 0)
    k_obj = fit.shape[1]
    f = fit[active, 0]
    for o in range(1, k_obj):
        f = f + fit[active, o]
    n = num[active]
    av_fit = np.cumsum(f)[-1] / n.sum()
    vote = asz[active] * n
    low = (exp[active] > theta_del) & (f < delta * av_fit * n)
    vote = np.where(low, vote * av_fit * n / np.maximum(f, TINY), vote)
    acc = np.cumsum(vote)
    j = int(np.searchsorted(acc, u * acc[-1], side="right"))
    return int(active[min(j, active.size - 1)])


@backend.loop_of(deletion_slot)
def _deletion_slot_loop(num, asz, exp, fit, theta_del, delta, u):  # pragma: no cover - compiled
    # Deletion runs after every GA child, so on a large population it dominates the run time. Hence
    # two passes and a binary search of the wheel (the numpy form's cumsum/searchsorted, summed in the
    # same order), and the two tests of a "low fitness" vote joined into one rarely taken branch (the
    # experience test alone is a coin flip the CPU mispredicts).
    n, k_obj = fit.shape
    fit_sum = 0.0
    num_sum = 0
    # The wheel: first each classifier's fitness (summed over the objectives), then, in the second pass,
    # the running vote sum in its place; free slots repeat the sum, so the search never lands on one.
    wheel = np.empty(n)
    for i in range(n):
        if num[i] > 0:
            f = fit[i, 0]
            for o in range(1, k_obj):
                f = f + fit[i, o]
            wheel[i] = f
            fit_sum += f
            num_sum += num[i]
    av_fit = fit_sum / num_sum
    bar = delta * av_fit
    last = -1
    vote_sum = 0.0
    for i in range(n):
        if num[i] > 0:
            f = wheel[i]
            vote = asz[i] * num[i]
            if (exp[i] > theta_del) & (f < bar * num[i]):  # one branch, rarely taken
                vote = vote * av_fit * num[i] / max(f, TINY)
            vote_sum += vote
            last = i
        wheel[i] = vote_sum
    j = np.searchsorted(wheel, u * vote_sum, side="right")
    return j if j < n else last


# ------------------------------------------------------------------------------------------ scans
def identical(pop, high_water, a, b, act, w):
    """The lowest slot below ``high_water`` holding a classifier with condition ``(a, b)``, action
    ``act`` and weight ``w``, or -1 (INSERT IN POPULATION's identical-classifier check)."""
    hw = high_water
    same = (
        (pop.num[:hw] > 0)
        & (pop.action[:hw] == act)
        & (pop.weight[:hw] == w)
        & np.all(pop.cond_a[:hw] == a, axis=1)
        & np.all(pop.cond_b[:hw] == b, axis=1)
    )
    hits = np.flatnonzero(same)
    return int(hits[0]) if hits.size else -1


@backend.loop_of(identical)
def _identical_loop(pop, high_water, a, b, act, w):  # pragma: no cover - compiled
    # Runs for every GA child over the whole population: blocks of 16 slots are first tested without a
    # branch (almost none has the child's action and weight), and only a hit block is searched.
    num, action, weight, cond_a, cond_b = pop.num, pop.action, pop.weight, pop.cond_a, pop.cond_b
    width = cond_a.shape[1]
    for start in range(0, high_water, 16):
        end = min(start + 16, high_water)
        hit = False
        for i in range(start, end):
            hit |= (num[i] != 0) & (action[i] == act) & (weight[i] == w)
        if not hit:
            continue
        for i in range(start, end):
            if num[i] == 0 or action[i] != act or weight[i] != w:
                continue
            same = True
            for j in range(width):
                if cond_a[i, j] != a[j] or cond_b[i, j] != b[j]:
                    same = False
                    break
            if same:
                return i
    return -1


def free_slot(num):
    """The lowest free slot, or -1."""
    free = np.flatnonzero(num == 0)
    return int(free[0]) if free.size else -1


@backend.loop_of(free_slot)
def _free_slot_loop(num):  # pragma: no cover - compiled
    for i in range(num.shape[0]):
        if num[i] == 0:
            return i
    return -1


def micro_size(num):
    """The sum of numerosities."""
    return int(num.sum())


@backend.loop_of(micro_size)
def _micro_size_loop(num):  # pragma: no cover - compiled
    total = 0
    for i in range(num.shape[0]):
        total += num[i]
    return total
