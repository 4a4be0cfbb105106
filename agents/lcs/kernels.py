"""The hot loops of the classifier-system core, each twice: compiled with numba and vectorised numpy.

Every kernel is deterministic (random numbers are drawn by the caller from the agent's one
``np.random.Generator``) and adds in slot order on both paths: the numpy versions use ``bincount`` and
``cumsum``, which accumulate sequentially, never the pairwise ``sum``. So both paths give bit-identical
results and the same seed gives the same learning curve on either (``tests/test_lcs_backend.py``).

Population arrays (``agents/lcs/population.py``): ``num`` is the numerosity of each slot (0 = free),
``p``/``eps``/``fit`` have one column per objective, ``weight`` is the MOXCS weight index (0 for XCS).
"""

from __future__ import annotations

import math

import numpy as np

from agents.lcs import backend

# The smallest normal float: the divisor of a deletion vote whose fitness has underflowed to zero.
TINY = float(np.finfo(np.float64).tiny)

# ---------------------------------------------------------------------------------------------- matching


@backend.jit
def _match_ternary_nb(care, value, num, x):  # pragma: no cover - compiled
    n, w = care.shape
    out = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(n):
        if num[i] == 0:
            continue
        ok = True
        for j in range(w):
            if ((value[i, j] ^ x[j]) & care[i, j]) != 0:
                ok = False
                break
        if ok:
            out[k] = i
            k += 1
    return out[:k]


def _match_ternary_np(care, value, num, x):
    return np.flatnonzero((num > 0) & np.all(((value ^ x) & care) == 0, axis=1))


@backend.jit
def _match_interval_nb(lo, hi, num, x):  # pragma: no cover - compiled
    n, m = lo.shape
    out = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(n):
        if num[i] == 0:
            continue
        ok = True
        for j in range(m):
            if x[j] < lo[i, j] or x[j] > hi[i, j]:
                ok = False
                break
        if ok:
            out[k] = i
            k += 1
    return out[:k]


def _match_interval_np(lo, hi, num, x):
    return np.flatnonzero((num > 0) & np.all((lo <= x) & (x <= hi), axis=1))


def match_ternary(care, value, num, x):
    """Slots whose ternary condition matches the packed observation ``x``: ``(x ^ value) & care == 0``."""
    if backend.numba_enabled():
        return _match_ternary_nb(care, value, num, x)
    return _match_ternary_np(care, value, num, x)


def match_interval(lo, hi, num, x):
    """Slots whose interval condition contains the integer observation ``x``: ``lo <= x <= hi``."""
    if backend.numba_enabled():
        return _match_interval_nb(lo, hi, num, x)
    return _match_interval_np(lo, hi, num, x)


# ------------------------------------------------------------------------------------- prediction array


@backend.jit
def _prediction_array_nb(idx, action, weight, p, fit, n_weights, n_actions):  # pragma: no cover
    k_obj = p.shape[1]
    num = np.zeros((n_weights, n_actions, k_obj))
    den = np.zeros((n_weights, n_actions, k_obj))
    count = np.zeros((n_weights, n_actions), dtype=np.int64)
    for j in range(idx.shape[0]):
        i = idx[j]
        w = weight[i]
        a = action[i]
        count[w, a] += 1
        for o in range(k_obj):
            num[w, a, o] += p[i, o] * fit[i, o]
            den[w, a, o] += fit[i, o]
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


def _prediction_array_np(idx, action, weight, p, fit, n_weights, n_actions):
    k_obj = p.shape[1]
    size = n_weights * n_actions
    key = weight[idx] * n_actions + action[idx]
    count = np.bincount(key, minlength=size)
    pa = np.empty((size, k_obj))
    for o in range(k_obj):
        f = fit[idx, o]
        num = np.bincount(key, weights=p[idx, o] * f, minlength=size)
        den = np.bincount(key, weights=f, minlength=size)
        safe = np.where(den != 0.0, den, 1.0)
        pa[:, o] = np.where(den != 0.0, num / safe, num)
    pa[count == 0] = np.nan
    return pa.reshape(n_weights, n_actions, k_obj)


def prediction_array(idx, action, weight, p, fit, n_weights, n_actions):
    """The fitness-weighted prediction array ``PA[w, a, o]`` of a match set (NaN: no classifier).

    Butz & Wilson's GENERATE PREDICTION ARRAY, per weight and per objective (thesis eq 2.24; §4.2.1:
    the prediction array of each objective is computed separately, the same way as in XCS).
    """
    if backend.numba_enabled():
        return _prediction_array_nb(idx, action, weight, p, fit, n_weights, n_actions)
    return _prediction_array_np(idx, action, weight, p, fit, n_weights, n_actions)


# ------------------------------------------------------------------------------------------- update set


@backend.jit
def _update_set_nb(
    idx, targets, weight, num, exp, p, eps, asz, fit, scale, beta, alpha, eps0, nu
):  # pragma: no cover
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
                kappa[j, o] = alpha * (err / eps0) ** (-nu)
            acc_sum[weight[i], o] += kappa[j, o] * num[i]
    for j in range(idx.shape[0]):
        i = idx[j]
        for o in range(k_obj):
            fit[i, o] = fit[i, o] + beta * (kappa[j, o] * num[i] / acc_sum[weight[i], o] - fit[i, o])


def _update_set_np(idx, targets, weight, num, exp, p, eps, asz, fit, scale, beta, alpha, eps0, nu):
    n_weights, k_obj = targets.shape
    w = weight[idx]
    n = num[idx]
    set_size = np.bincount(w, weights=n.astype(np.float64), minlength=n_weights)
    exp[idx] += 1
    e = exp[idx].astype(np.float64)
    young = e < 1.0 / beta
    target = targets[w]  # one row of targets per classifier: the target of its weight
    pi = p[idx]
    pi = pi + np.where(young[:, None], (target - pi) / e[:, None], beta * (target - pi))
    p[idx] = pi
    ei = eps[idx]
    dev = np.abs(target - pi) - ei
    eps[idx] = ei + np.where(young[:, None], dev / e[:, None], beta * dev)
    ai = asz[idx]
    size = set_size[w]
    asz[idx] = ai + np.where(young, (size - ai) / e, beta * (size - ai))
    err = eps[idx] / scale
    kappa = np.ones_like(err)
    low = err >= eps0
    if low.any():
        # libm's pow, as the compiled path uses: numpy's own SIMD power differs in the last bit.
        ratio = (err[low] / eps0).tolist()
        kappa[low] = alpha * np.array([math.pow(r, -nu) for r in ratio])
    nf = n.astype(np.float64)
    fi = fit[idx]
    for o in range(k_obj):
        weighted = kappa[:, o] * nf
        acc_sum = np.bincount(w, weights=weighted, minlength=n_weights)
        fi[:, o] = fi[:, o] + beta * (weighted / acc_sum[w] - fi[:, o])
    fit[idx] = fi


def update_set(idx, targets, weight, num, exp, p, eps, asz, fit, scale, beta, alpha, eps0, nu):
    """Butz & Wilson's UPDATE SET and UPDATE FITNESS on the action set ``idx``, in place.

    ``targets[w]`` is the payoff vector ``P = r + gamma * PA_w[a*]`` of weight ``w`` (thesis eq
    2.21-2.22); experience, then prediction, prediction error and action-set size with the MAM rule
    (``1 / exp`` while ``exp < 1 / beta``), then accuracy ``kappa = alpha (eps / eps0) ** -nu`` (1 below
    ``eps0``), relative accuracy within the niche of each weight, and fitness. ``scale[o]`` divides the
    error of objective ``o`` before it is compared with ``eps0`` (1 for XCS; the payoff range for MOXCS,
    whose errors the thesis normalises to [0, 1], §4.2.1).
    """
    args = (idx, targets, weight, num, exp, p, eps, asz, fit, scale, float(beta), float(alpha))
    if backend.numba_enabled():
        _update_set_nb(*args, float(eps0), float(nu))
    else:
        _update_set_np(*args, float(eps0), float(nu))


# --------------------------------------------------------------------------------------------- deletion


@backend.jit
def _deletion_slot_nb(num, asz, exp, fit, theta_del, delta, u):  # pragma: no cover
    # Deletion runs after every GA child, so on a large population it dominates the run time. Hence
    # two passes and a binary search of the wheel (the numpy path's cumsum/searchsorted, summed in the
    # same order), and the two tests of a "low fitness" vote joined into one rarely taken branch (the
    # experience test alone is a coin flip the CPU mispredicts). Both sides of "F/n < delta <F>" are
    # summed over the k objectives (k times the means): exact when k is a power of two, as it is for
    # XCS and the bi-objective MOXCS, so the textbook formula picks the same slots.
    n, k_obj = fit.shape
    fit_sum = 0.0
    num_sum = 0
    for i in range(n):
        if num[i] > 0:
            f = fit[i, 0]
            for o in range(1, k_obj):
                f = f + fit[i, o]
            fit_sum += f
            num_sum += num[i]
    av_fit = fit_sum / num_sum
    bar = delta * av_fit
    wheel = np.empty(n)  # the running vote sum; free slots repeat it, so the search never lands on one
    last = -1
    vote_sum = 0.0
    for i in range(n):
        if num[i] > 0:
            f = fit[i, 0]
            for o in range(1, k_obj):
                f = f + fit[i, o]
            vote = asz[i] * num[i]
            if (exp[i] > theta_del) & (f < bar * num[i]):  # one branch, rarely taken
                vote = vote * av_fit * num[i] / max(f, TINY)
            vote_sum += vote
            last = i
        wheel[i] = vote_sum
    j = np.searchsorted(wheel, u * vote_sum, side="right")
    return j if j < n else last


def _deletion_slot_np(num, asz, exp, fit, theta_del, delta, u):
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


def deletion_slot(num, asz, exp, fit, theta_del, delta, u):
    """The slot Butz & Wilson's DELETE FROM POPULATION picks by roulette on the deletion vote.

    vote = as * n, multiplied by ``<F> / (F / n)`` when the classifier is experienced (``exp >
    theta_del``) and its micro-fitness is below ``delta`` times the population's mean ``<F>``; ``u`` is
    the uniform draw of the wheel. MOXCS classifiers use the mean of their fitness vector.
    """
    args = (num, asz, exp, fit, int(theta_del), float(delta), float(u))
    if backend.numba_enabled():
        return int(_deletion_slot_nb(*args))
    return _deletion_slot_np(*args)


# ------------------------------------------------------------------------------------- population scans


@backend.jit
def _identical_nb(cond_a, cond_b, action, weight, num, a, b, act, w):  # pragma: no cover - compiled
    # Runs for every GA child over the whole population: blocks of 16 slots are first tested without a
    # branch (almost none has the child's action and weight), and only a hit block is searched.
    n, width = cond_a.shape
    for start in range(0, n, 16):
        end = min(start + 16, n)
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


def _identical_np(cond_a, cond_b, action, weight, num, a, b, act, w):
    same = (
        (num > 0)
        & (action == act)
        & (weight == w)
        & np.all(cond_a == a, axis=1)
        & np.all(cond_b == b, axis=1)
    )
    hits = np.flatnonzero(same)
    return int(hits[0]) if hits.size else -1


def identical(cond_a, cond_b, action, weight, num, a, b, act, w):
    """The lowest slot holding a classifier with condition ``(a, b)``, action ``act`` and weight ``w``,
    or -1 (INSERT IN POPULATION's identical-classifier check)."""
    if backend.numba_enabled():
        return int(_identical_nb(cond_a, cond_b, action, weight, num, a, b, act, w))
    return _identical_np(cond_a, cond_b, action, weight, num, a, b, act, w)


@backend.jit
def _free_slot_nb(num):  # pragma: no cover - compiled
    for i in range(num.shape[0]):
        if num[i] == 0:
            return i
    return -1


def _free_slot_np(num):
    free = np.flatnonzero(num == 0)
    return int(free[0]) if free.size else -1


@backend.jit
def _micro_size_nb(num):  # pragma: no cover - compiled
    total = 0
    for i in range(num.shape[0]):
        total += num[i]
    return total


def _micro_size_np(num):
    return int(num.sum())


# ---------------------------------------------------------------------------------------- uniform draws


@backend.jit
def _uniform_nb(stream):  # pragma: no cover - compiled
    """The next draw of a ``steps.UniformStream`` block, passed as ``(buf, pos)``."""
    buf, pos = stream
    i = pos[0]
    pos[0] = i + 1
    return buf[i % buf.shape[0]]


def _uniform_py(stream):
    """The next draw of a ``steps.UniformStream``."""
    return stream.random()
