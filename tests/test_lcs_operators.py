"""Operator unit tests of the classifier-system core against hand-computed values (Butz & Wilson 2001).

Every test runs on both kernel paths (numba and numpy) where a kernel is involved; scripted random draws
enter the operators as the agents' do, through a uniform stream.
"""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

from agents import XCSConfig
from agents.config import MOXCSConfig
from agents.lcs import backend, genes, kernels, steps
from agents.lcs.classifiers import Newcomer
from agents.lcs.conditions import HASH, Interval, Ternary, representation_for
from agents.lcs.core import ClassifierSystem, Weighting
from agents.lcs.records import Draws, Previous, Situation, UniformStream, params

PATHS = [pytest.param(True, id="numba"), pytest.param(False, id="numpy")]
if not backend.NUMBA_AVAILABLE:  # pragma: no cover
    PATHS = [pytest.param(False, id="numpy")]


@pytest.fixture(params=PATHS)
def path(request):
    with backend.use_numba(request.param):
        yield request.param


class ScriptedDraws(UniformStream):
    """The agents' uniform stream serving scripted draws, so that operators can be checked by hand;
    :meth:`used` says how many an operator consumed."""

    def __init__(self, *values):
        super().__init__(np.random.default_rng(0))
        self.record = Draws(np.array(values, dtype=np.float64), np.zeros(1, dtype=np.int64))
        self.plain = tuple(self.record)

    def ready(self):
        return self.record  # never refilled

    def used(self):
        return int(self.record.pos[0])


def make_core(space=None, n_actions=2, config=None, weights=None, neighbours=None, normalise=False):
    space = spaces.MultiBinary(3) if space is None else space
    weights = np.ones((1, 1)) if weights is None else weights
    neighbours = np.zeros((1, 1), dtype=np.int64) if neighbours is None else neighbours
    weighting = Weighting(weights, neighbours, normalise=normalise, normalise_errors=normalise)
    return ClassifierSystem(
        representation_for(space), n_actions, config or XCSConfig(n=100), np.random.default_rng(0), weighting
    )


def script(core, *values):
    """Make ``core``'s operators read ``values`` as their next uniform draws."""
    core.draws = ScriptedDraws(*values)
    return core.draws


def newcomer(core, condition, action=0, weight=0, p=0.0, eps=0.0, fit=0.01, asz=1.0):
    """A classifier whose condition is given as text: '01#' (ternary) or [(l, u), ...] (interval)."""
    rep = core.rep
    if isinstance(rep, Ternary):
        genes_ = np.array([HASH if c == "#" else int(c) for c in condition])
    else:
        genes_ = np.array([v for pair in condition for v in pair])
    a, b = rep.from_genes(genes_)
    k = core.k
    return Newcomer(a, b, action, weight, np.full(k, p, dtype=float), np.full(k, eps, dtype=float),
                    np.full(k, fit, dtype=float), asz)  # fmt: skip


def add(core, condition, action=0, weight=0, p=0.0, eps=0.0, fit=0.01, num=1, exp=0, asz=1.0, ts=0):
    """Add a classifier (see :func:`newcomer`) with numerosity ``num``, experience ``exp``, stamp ``ts``."""
    new = newcomer(core, condition, action, weight, p, eps, fit, asz)
    return core.pop.add(new, ts=ts, num=num, exp=exp)


# ---------------------------------------------------------------------------------------------- matching
def test_ternary_matching_hand_values(path):
    core = make_core(spaces.MultiBinary(3))
    s0 = add(core, "1#0")
    s1 = add(core, "###")
    s2 = add(core, "0##")
    _, x = core.encode(np.array([1, 0, 0]))
    assert core.match(x).tolist() == [s0, s1]
    _, x = core.encode(np.array([1, 1, 1]))
    assert core.match(x).tolist() == [s1]
    _, x = core.encode(np.array([0, 1, 0]))
    assert core.match(x).tolist() == [s1, s2]


def test_ternary_matching_across_words(path):
    """A 70-bit observation spans two packed words; a condition specifying bit 69 only matches on it."""
    core = make_core(spaces.MultiBinary(70))
    s = add(core, "#" * 69 + "1")
    obs = np.zeros(70, dtype=np.int64)
    assert core.match(core.encode(obs)[1]).tolist() == []
    obs[69] = 1
    assert core.match(core.encode(obs)[1]).tolist() == [s]
    assert core.rep.text(core.pop.cond_a[s], core.pop.cond_b[s]) == "#" * 69 + "1"


def test_interval_matching_hand_values(path):
    core = make_core(spaces.MultiDiscrete([11, 10]))
    s0 = add(core, [(0, 2), (3, 5)])
    s1 = add(core, [(2, 2), (0, 9)])
    assert core.match(core.encode(np.array([2, 3]))[1]).tolist() == [s0, s1]
    assert core.match(core.encode(np.array([3, 3]))[1]).tolist() == []
    assert core.match(core.encode(np.array([2, 9]))[1]).tolist() == [s1]
    assert core.rep.text(core.pop.cond_a[s1], core.pop.cond_b[s1]) == "[2,2] #"


def test_discrete_is_one_integer_interval(path):
    core = make_core(spaces.Discrete(5, start=1))
    s = add(core, [(2, 4)])
    assert core.match(core.encode(3)[1]).tolist() == [s]
    assert core.match(core.encode(5)[1]).tolist() == []


@pytest.mark.parametrize(
    "space",
    [
        spaces.Box(-1.0, 1.0, (2,)),
        spaces.Tuple((spaces.Discrete(2),)),
        spaces.Dict({"a": spaces.Discrete(2)}),
    ],
    ids=["float-box", "tuple", "dict"],
)
def test_unsupported_spaces_raise_type_error_naming_them(space):
    with pytest.raises(TypeError, match=type(space).__name__):
        representation_for(space)


def test_integer_box_representations():
    assert isinstance(representation_for(spaces.Box(0, 1, (4,), dtype=np.int8)), Ternary)
    rep = representation_for(spaces.Box(0, 7, (2,), dtype=np.int64))
    assert isinstance(rep, Interval) and rep.high.tolist() == [7, 7]


# ---------------------------------------------------------------------------------------------- covering
def test_covering_creates_one_classifier_per_missing_action(path):
    cfg = XCSConfig(n=100, p_hash=0.0, p_i=1.5, epsilon_i=0.25, f_i=0.05)
    core = make_core(spaces.MultiBinary(3), n_actions=4, config=cfg)
    raw, x = core.encode(np.array([1, 0, 1]))
    idx = core.match_set(raw, x, cover=True)
    pop = core.pop
    assert len(idx) == 4 and sorted(pop.action[idx].tolist()) == [0, 1, 2, 3]
    assert {core.rep.text(pop.cond_a[s], pop.cond_b[s]) for s in idx} == {"101"}  # P# = 0: the input
    assert np.all(pop.p[idx] == 1.5) and np.all(pop.eps[idx] == 0.25) and np.all(pop.fit[idx] == 0.05)
    assert np.all(pop.num[idx] == 1) and np.all(pop.exp[idx] == 0) and np.all(pop.asz[idx] == 1.0)
    # Covered already: no new classifier.
    assert core.match_set(raw, x, cover=True).tolist() == idx.tolist()


def test_covering_respects_theta_mna_and_p_hash(path):
    core = make_core(spaces.MultiBinary(3), n_actions=4, config=XCSConfig(n=100, p_hash=1.0, theta_mna=2))
    raw, x = core.encode(np.array([0, 0, 0]))
    idx = core.match_set(raw, x, cover=True)
    assert len(set(core.pop.action[idx].tolist())) == 2
    assert all(core.rep.text(core.pop.cond_a[s], core.pop.cond_b[s]) == "###" for s in idx)


def test_covering_picks_a_missing_action_and_hash_per_bit(path):
    """Scripted draws: first the action, int(0.75 * 2) = 1: the 2nd missing one; then bits 0 and 2 get
    '#' (draws below P# = 0.5)."""
    core = make_core(spaces.MultiBinary(3), n_actions=3, config=XCSConfig(n=100, p_hash=0.5, theta_mna=2))
    draws = script(core, 0.75, 0.1, 0.9, 0.2)
    add(core, "###", action=0)
    raw, x = core.encode(np.array([1, 1, 0]))
    idx = core.match_set(raw, x, cover=True)
    new = idx[-1]
    assert core.pop.action[new] == 2  # missing actions [1, 2], integers -> 1
    assert core.rep.text(core.pop.cond_a[new], core.pop.cond_b[new]) == "#1#"
    assert draws.used() == 4


def test_interval_covering_spread_and_clipping(path):
    """§4.2.2: l = x - R[0, s0], u = x + R[0, s0], clipped to the space; scripted spreads."""
    # Per attribute the lower then the upper spread, int(u * (s0 + 1)): lower (2, 0), upper (1, 3).
    core = make_core(spaces.MultiDiscrete([11, 10]), config=XCSConfig(n=100, s_0=3))
    draws = script(core, 0.5, 0.25, 0.0, 0.99)
    cover = backend.pick(genes.cover_genes)(np.array([1, 8]), core.rep.record, core.prm, draws.ready())
    a, b = core.rep.from_genes(cover)
    assert a.tolist() == [0, 8] and b.tolist() == [2, 9]  # 1-2 clipped to 0, 8+3 clipped to 9
    assert draws.used() == 4


# ---------------------------------------------------------------------------------------------- prediction
def test_prediction_array_is_fitness_weighted(path):
    core = make_core(spaces.MultiBinary(3), n_actions=3)
    add(core, "###", action=0, p=10.0, fit=0.5)
    add(core, "1##", action=0, p=20.0, fit=0.25)
    add(core, "###", action=2, p=-4.0, fit=0.1)
    add(core, "0##", action=1, p=99.0, fit=1.0)  # does not match
    _raw, x = core.encode(np.array([1, 0, 0]))
    pa = core.prediction_array(core.match(x))[0, :, 0]
    assert pa[0] == pytest.approx((10 * 0.5 + 20 * 0.25) / 0.75)
    assert np.isnan(pa[1])
    assert pa[2] == pytest.approx(-4.0)


def test_moxcs_prediction_array_per_weight_and_objective(path):
    w = np.array([[0.0, 1.0], [1.0, 0.0]])
    core = make_core(spaces.MultiBinary(2), weights=w, neighbours=np.array([[0, 1], [1, 0]]), normalise=False)
    s0 = add(core, "##", action=1, weight=1)
    core.pop.p[s0] = [-2.0, 30.0]
    core.pop.fit[s0] = [0.5, 0.2]
    s1 = add(core, "#1", action=1, weight=1)
    core.pop.p[s1] = [-4.0, 60.0]
    core.pop.fit[s1] = [0.5, 0.1]
    pa = core.prediction_array(core.match(core.encode(np.array([0, 1]))[1]))
    assert np.isnan(pa[0]).all() and np.isnan(pa[1, 0]).all()
    assert pa[1, 1].tolist() == pytest.approx([-3.0, (30 * 0.2 + 60 * 0.1) / 0.3])
    # Thesis §4.2.1 worked example: PA1 = (4, 1), PA2 = (65, 810) for lambda = (0, 1) picks action 2.
    example = np.array([[[4.0, 65.0], [1.0, 810.0]]])
    single = make_core(spaces.MultiBinary(2), weights=np.array([[0.0, 1.0]]))
    assert single.scalarise(example)[0].tolist() == [65.0, 810.0]
    assert int(single.best(single.scalarise(example))[0]) == 1


def test_normalised_scalarisation_eq_4_1():
    core = make_core(spaces.MultiBinary(2), weights=np.array([[0.5, 0.5]]), normalise=True)
    core.lo[:], core.hi[:] = [-10.0, 0.0], [0.0, 100.0]
    pa = np.array([[[-5.0, 50.0], [0.0, 0.0]]])
    assert core.scalarise(pa)[0].tolist() == pytest.approx([0.5 * 0.5 + 0.5 * 0.5, 0.5 * 1.0 + 0.0])


def test_tchebycheff_scalarisation_prefers_a_concave_point(path):
    """Augmented Tchebycheff (``scalarisation="tchebycheff"``): -(max_o w_o (1 - x_o) + 0.01 sum_o (1 - x_o))
    on the normalised vectors. On the concave front A = (10, 0), B = (4, 4), C = (0, 10) (range [0, 10]),
    no linear weight prefers B; (0.5, 0.5) in Tchebycheff does."""
    scalarise, best = backend.pick(steps.scalarise), backend.pick(steps.best)
    pa = np.array([[[10.0, 0.0], [4.0, 4.0], [0.0, 10.0]]] * 2)
    weights = np.array([[0.5, 0.5], [0.9, 0.1]])
    lo, hi = np.array([0.0, 0.0]), np.array([10.0, 10.0])
    linear = scalarise(pa, weights, lo, hi, True, False)
    assert linear[0].tolist() == pytest.approx([0.5, 0.4, 0.5])
    tch = scalarise(pa, weights, lo, hi, True, True)
    assert tch[0].tolist() == pytest.approx([-(0.5 + 0.01), -(0.3 + 0.012), -(0.5 + 0.01)])
    assert tch[1].tolist() == pytest.approx([-(0.1 + 0.01), -(0.54 + 0.012), -(0.9 + 0.01)])
    assert int(best(tch[0])) == 1 and int(best(tch[1])) == 0
    # The core's helper (explain, targets, act) agrees with the kernel.
    core = make_core(
        spaces.MultiBinary(2), n_actions=3, config=MOXCSConfig(n=100, scalarisation="tchebycheff"),
        weights=weights, neighbours=np.array([[0, 1], [1, 0]]), normalise=True,
    )  # fmt: skip
    core.lo[:], core.hi[:] = lo, hi
    np.testing.assert_allclose(core.scalarise(pa), tch)


def test_accrued_reward_steers_the_tchebycheff_choice(path):
    """``accrued``: the kernel ranks ``acc + gamma^t v``. On the concave front A = (10, 0), B = (4, 4),
    C = (0, 10) (range [0, 10]) weight (0.5, 0.5) takes B from the start; with (6, 0) already collected
    the episode's returns are A (16, 0), B (10, 4), C (6, 10), whose shortfalls (-0.6, 1), (0, 0.6),
    (0.4, 0) make C the Tchebycheff choice. Without the flag the accrued reward is ignored."""
    weights, neighbours = np.array([[0.5, 0.5]]), np.zeros((1, 1), dtype=np.int64)
    chosen = {}
    for accrued in (False, True):
        cfg = MOXCSConfig(n=100, n_weights=1, n_neighbours=1, scalarisation="tchebycheff", accrued=accrued)
        core = make_core(spaces.MultiBinary(2), n_actions=3, config=cfg, weights=weights,
                         neighbours=neighbours, normalise=True)  # fmt: skip
        core.lo[:], core.hi[:] = [0.0, 0.0], [10.0, 10.0]
        for action, p in enumerate([(10.0, 0.0), (4.0, 4.0), (0.0, 10.0)]):
            add(core, "##", action=action, p=p, eps=0.0, fit=0.5, exp=5)
        raw, x = core.encode(np.array([0, 1]))
        empty = np.zeros(0, dtype=np.int64)
        none = Previous(empty, empty, np.zeros(2), empty, False)
        core.begin_problem()
        for acc, disc in ((np.zeros(2), 1.0), (np.array([6.0, 0.0]), 1.0), (np.array([3.0, 0.0]), 0.5)):
            action, a_set, _ = core.decide(Situation(raw, x, 0, False, 0, acc, disc), none)
            assert core.pop.action[a_set].tolist() == [action]
            chosen[accrued, float(acc[0]), disc] = int(action)
    assert chosen[False, 0.0, 1.0] == chosen[False, 6.0, 1.0] == chosen[False, 3.0, 0.5] == 1
    # (3, 0) + 0.5 v: A (8, 0), B (5, 2), C (3, 5): shortfalls (0.2, 1), (0.5, 0.8), (0.7, 0.5) -> C.
    assert chosen[True, 0.0, 1.0] == 1 and chosen[True, 6.0, 1.0] == 2 and chosen[True, 3.0, 0.5] == 2


def test_per_objective_initial_prediction(path):
    """A tuple ``p_I`` gives covering classifiers one initial prediction per objective."""
    cfg = MOXCSConfig(n=100, n_weights=2, n_neighbours=1, p_hash=0.0, p_i=(20.0, -10.0))
    w = np.array([[0.0, 1.0], [1.0, 0.0]])
    core = make_core(
        spaces.MultiBinary(2), n_actions=2, config=cfg, weights=w, neighbours=np.array([[0], [1]])
    )
    raw, x = core.encode(np.array([0, 1]))
    idx = core.match_set(raw, x, cover=True)
    assert len(idx) == 4 and core.pop.p[idx].tolist() == [[20.0, -10.0]] * 4
    assert MOXCSConfig(p_i=[1, 2]).p_i == (1.0, 2.0)  # a list (a saved file's JSON) becomes a tuple
    with pytest.raises(ValueError, match="p_i"):
        MOXCSConfig(p_i=())
    with pytest.raises(ValueError, match="p_i"):
        MOXCSConfig(p_i=(1.0, float("nan")))
    with pytest.raises(ValueError, match="scalarisation"):
        MOXCSConfig(scalarisation="chebyshev")


def test_per_objective_initial_error_and_fitness(path):
    """Tuples ``epsilon_I`` and ``F_I`` (thesis §5.6.2) set each objective's initial error and fitness,
    and a single number beside them still applies to every objective."""
    cfg = MOXCSConfig(n=100, n_weights=1, n_neighbours=1, p_hash=0.0, p_i=3.0, epsilon_i=(0.5, 0.25),
                      f_i=(1.0, 2.0))  # fmt: skip
    core = make_core(spaces.MultiBinary(2), n_actions=2, config=cfg, weights=np.array([[0.5, 0.5]]))
    raw, x = core.encode(np.array([1, 1]))
    idx = core.match_set(raw, x, cover=True)
    assert len(idx) == 2
    assert core.pop.p[idx].tolist() == [[3.0, 3.0]] * 2
    assert core.pop.eps[idx].tolist() == [[0.5, 0.25]] * 2
    assert core.pop.fit[idx].tolist() == [[1.0, 2.0]] * 2
    assert MOXCSConfig(epsilon_i=[0, 1], f_i=[1, 2]).f_i == (1.0, 2.0)
    with pytest.raises(ValueError, match="epsilon_i"):
        MOXCSConfig(epsilon_i=(0.1, -0.1))
    with pytest.raises(ValueError, match="f_i"):
        MOXCSConfig(f_i=(1.0, 0.0))
    with pytest.raises(ValueError, match="f_i"):
        MOXCSConfig(f_i=())


# ---------------------------------------------------------------------------------------------- update
def test_update_set_hand_values(path):
    """MAM updates then fitness, beta = 0.2, eps0 = 0.5, alpha = 0.1, nu = 5."""
    cfg = XCSConfig(n=100, beta=0.2, epsilon_0=0.5, alpha=0.1, nu=5.0)
    core = make_core(config=cfg)
    s = add(core, "###", fit=0.01)
    idx = np.array([s])
    core.update_set(idx, np.array([[10.0]]))
    pop = core.pop
    assert pop.exp[s] == 1 and pop.p[s, 0] == 10.0 and pop.eps[s, 0] == 0.0 and pop.asz[s] == 1.0
    assert pop.fit[s, 0] == pytest.approx(0.01 + 0.2 * (1.0 - 0.01))  # kappa = 1, relative accuracy 1
    core.update_set(idx, np.array([[20.0]]))
    assert pop.p[s, 0] == pytest.approx(15.0)  # 10 + (20 - 10) / 2
    assert pop.eps[s, 0] == pytest.approx(2.5)  # 0 + (|20 - 15| - 0) / 2
    assert pop.fit[s, 0] == pytest.approx(0.208 + 0.2 * (1.0 - 0.208))
    pop.exp[s] = 9  # beyond 1 / beta: plain Widrow-Hoff
    core.update_set(idx, np.array([[25.0]]))
    assert pop.p[s, 0] == pytest.approx(15.0 + 0.2 * 10.0)
    assert pop.eps[s, 0] == pytest.approx(2.5 + 0.2 * (abs(25.0 - 17.0) - 2.5))


def test_update_fitness_relative_accuracy(path):
    cfg = XCSConfig(n=100, beta=0.2, epsilon_0=0.5, alpha=0.1, nu=5.0)
    core = make_core(config=cfg)
    a = add(core, "###", p=10.0, eps=0.0, fit=0.5, num=1, exp=10, asz=3.0)
    b = add(core, "1##", p=10.0, eps=1.0, fit=0.5, num=2, exp=10, asz=3.0)
    core.update_set(np.array([a, b]), np.array([[10.0]]))
    pop = core.pop
    eps_b = 1.0 + 0.2 * (0.0 - 1.0)  # 0.8
    kappa_b = 0.1 * (eps_b / 0.5) ** -5
    total = 1.0 * 1 + kappa_b * 2
    assert pop.eps[b, 0] == pytest.approx(eps_b)
    assert pop.fit[a, 0] == pytest.approx(0.5 + 0.2 * (1.0 / total - 0.5))
    assert pop.fit[b, 0] == pytest.approx(0.5 + 0.2 * (kappa_b * 2 / total - 0.5))
    assert pop.asz[a] == pytest.approx(3.0 + 0.2 * (3 - 3.0))  # set size = 1 + 2 micro-classifiers


def test_moxcs_update_uses_each_weights_target_and_normalised_error(path):
    w = np.array([[0.0, 1.0], [1.0, 0.0]])
    cfg = MOXCSConfig(n=100, epsilon_0=0.1)
    core = make_core(
        spaces.MultiBinary(2), weights=w, neighbours=np.array([[0, 1], [1, 0]]), config=cfg, normalise=True
    )
    s0 = add(core, "##", weight=0)
    s1 = add(core, "##", weight=1)
    targets = np.array([[-1.0, 100.0], [-3.0, 30.0]])
    core.update_set(np.array([s0, s1]), targets)
    assert core.pop.p[s0].tolist() == [-1.0, 100.0] and core.pop.p[s1].tolist() == [-3.0, 30.0]
    assert core.lo.tolist() == [-3.0, 30.0] and core.hi.tolist() == [-1.0, 100.0]
    assert core.error_scale().tolist() == [2.0, 70.0]
    # Each weight's niche has one classifier: relative accuracy 1 in both objectives.
    assert core.pop.fit[s0] == pytest.approx([0.01 + 0.2 * 0.99] * 2)


# ---------------------------------------------------------------------------------------------- GA
def test_roulette_selection_hand_values(path):
    core = make_core(config=XCSConfig(n=100, selection="roulette"))
    script(core, 0.5, 0.2)
    a = add(core, "###", fit=1.0)
    b = add(core, "1##", fit=3.0)
    pool = np.array([a, b])
    assert core.select_offspring(pool) == b  # 0.5 * 4 = 2 > 1: the second slice
    assert core.select_offspring(pool) == a  # 0.2 * 4 = 0.8 < 1


def test_tournament_selection_hand_values(path):
    """tau = 0.5: a classifier of numerosity n enters with 1 - 0.5 ** n; best micro-fitness wins."""
    core = make_core(config=XCSConfig(n=100, selection="tournament", tau=0.5))
    a = add(core, "###", fit=0.9, num=3)  # micro 0.3, enters with 0.875
    b = add(core, "1##", fit=0.4, num=1)  # micro 0.4, enters with 0.5
    pool = np.array([a, b])
    script(core, 0.8, 0.4)
    assert core.select_offspring(pool) == b
    script(core, 0.8, 0.6)
    assert core.select_offspring(pool) == a
    draws = script(core, 0.9, 0.6, 0.1, 0.9)  # nobody enters, then only a
    assert core.select_offspring(pool) == a and draws.used() == 4


def test_two_point_crossover_hand_values(path):
    g0, g1 = np.array([0, 0, 0, 0, 0]), np.array([1, 1, 1, 1, 1])
    backend.pick(genes.crossover)(g0, g1, 4, 1)  # in place
    assert g0.tolist() == [0, 1, 1, 1, 0] and g1.tolist() == [1, 0, 0, 0, 1]


def test_interval_crossover_repairs_bounds(path):
    rep = Interval(np.array([0, 0]), np.array([9, 9]), (2,), scalar=False)
    g0 = rep.genes(np.array([1, 2]), np.array([3, 4]))  # [1, 3, 2, 4]
    g1 = rep.genes(np.array([5, 0]), np.array([8, 9]))  # [5, 8, 0, 9]
    backend.pick(genes.crossover)(g0, g1, 1, 2)  # swap u_0
    for g in (g0, g1):
        backend.pick(genes.repair)(g, rep.record)
    assert g0.tolist() == [1, 8, 2, 4]
    assert g1.tolist() == [3, 5, 0, 9]  # l_0 = 5 > u_0 = 3: swapped back


def mutated(rep, condition, raw, draws, **config):
    """``condition`` (genes) after niche mutation with the scripted ``draws``, in the path in use."""
    out = np.array(condition, dtype=np.int64)
    prm = params(XCSConfig(**config), 2, 1, False, False)
    backend.pick(genes.mutate)(out, np.array(raw), prm, draws.ready(), rep.record)
    return out.tolist()


def test_niche_mutation_ternary(path):
    draws = ScriptedDraws(0.0, 0.0, 0.9, 0.9)
    out = mutated(Ternary(4, (4,)), [1, HASH, 0, HASH], [1, 0, 0, 1], draws, mu=0.5)
    assert out == [HASH, 0, 0, HASH] and draws.used() == 4  # specified -> '#', '#' -> the niche's bit


def test_interval_mutation_keeps_niche_and_bounds(path):
    rep = Interval(np.array([0, 0]), np.array([9, 9]), (2,), scalar=False)
    # Per gene: the mutation draw, then (if below mu) the step int(u * 9) - 4: +2, -3, -4; gene 3 stays.
    draws = ScriptedDraws(0.0, 0.7, 0.0, 0.15, 0.0, 0.0, 0.9)
    out = mutated(rep, [2, 4, 5, 6], [3, 5], draws, mu=0.5, s_0=4)
    # l0 = 2 + 2 = 4 > x0 = 3 -> 3; u0 = 4 - 3 = 1 < x0 -> 3; l1 = 5 - 4 = 1; u1 unchanged 6
    assert out == [3, 3, 1, 6] and draws.used() == 7


def test_ga_children_hand_values(path):
    """RUN GA: crossover averages p/eps/F of the parents, children get F * 0.1, n = 1, exp = 0."""
    cfg = XCSConfig(n=100, theta_ga=10, chi=1.0, mu=0.0, do_ga_subsumption=False, selection="roulette")
    core = make_core(spaces.MultiBinary(4), n_actions=2, config=cfg)
    a = add(core, "1###", p=10.0, eps=1.0, fit=0.4, asz=2.0)
    b = add(core, "#0##", p=20.0, eps=3.0, fit=0.6, asz=2.0)
    core.t = 11
    # roulette: 0.1 -> a, 0.9 -> b; crossover draw 0.5 < chi; points x = int(0.2 * 5) = 1, y = int(0.99 * 5) = 4;
    # mutation draws (4 + action) per child.
    draws = script(core, 0.1, 0.9, 0.5, 0.2, 0.99, *[0.9] * 5, *[0.9] * 5)
    core.run_ga(np.array([a, b]), np.array([1, 0, 1, 1]))
    pop = core.pop
    kids = [s for s in pop.active() if s not in (a, b)]
    texts = sorted(core.rep.text(pop.cond_a[s], pop.cond_b[s]) for s in kids)
    assert texts == ["####", "10##"]  # genes 1..3 swapped: "1" + "0##" and "#" + "###"
    assert kids and all(pop.p[s, 0] == 15.0 and pop.eps[s, 0] == 2.0 for s in kids)
    assert all(pop.fit[s, 0] == pytest.approx(0.05) and pop.num[s] == 1 and pop.exp[s] == 0 for s in kids)
    assert pop.ts[a] == 11 and pop.ts[b] == 11 and draws.used() == 15


@pytest.mark.parametrize(
    ("child_initial", "chi", "p", "eps", "fit"),
    [
        ("averaged", 1.0, [15.0, 15.0], [2.0, 2.0], [0.05, 0.05]),
        ("crossover", 1.0, [15.0, 15.0], [0.25, 0.25], [7.0, 7.0]),
        ("error", 1.0, [15.0, 15.0], [0.25, 0.25], [0.05, 0.05]),
        # no crossover: ch_a leaves each child its parent's values, §6.4's rule still resets the error
        ("averaged", 0.0, [10.0, 20.0], [1.0, 3.0], [0.04, 0.06]),
        ("crossover", 0.0, [10.0, 20.0], [1.0, 3.0], [0.04, 0.06]),
        ("error", 0.0, [10.0, 20.0], [0.25, 0.25], [0.04, 0.06]),
    ],
)
def test_ga_child_initial_values(child_initial, chi, p, eps, fit, path):
    """``child_initial``: the parents' averages (Butz & Wilson), thesis §5.4.1's ``ch_a`` (a child of
    crossover starts from eps_I and F_I), or §6.4's (every child starts from eps_I)."""
    cfg = XCSConfig(n=100, theta_ga=10, chi=chi, mu=1.0, do_ga_subsumption=False, selection="roulette",
                    epsilon_i=0.25, f_i=7.0, child_initial=child_initial)  # fmt: skip
    core = make_core(spaces.MultiBinary(4), n_actions=2, config=cfg)
    a = add(core, "1###", p=10.0, eps=1.0, fit=0.4, asz=2.0)
    b = add(core, "#0##", p=20.0, eps=3.0, fit=0.6, asz=2.0)
    core.t = 11
    # roulette 0.1 -> a, 0.9 -> b; the crossover draw 0.5 (< chi 1, not < chi 0) and, after a crossover,
    # its two points; then each child's draws for mutation (mu = 1: the action always changes, so a
    # child never equals its parent and is inserted as a new classifier).
    script(core, 0.1, 0.9, 0.5, *([0.2, 0.99] if chi else []), *[0.9] * 40)
    core.run_ga(np.array([a, b]), np.array([1, 0, 1, 1]))
    kids = [s for s in core.pop.active() if s not in (a, b)]
    assert len(kids) == 2
    assert [core.pop.p[s, 0] for s in kids] == p
    assert [core.pop.eps[s, 0] for s in kids] == eps
    assert [core.pop.fit[s, 0] for s in kids] == pytest.approx(fit)
    with pytest.raises(ValueError, match="child_initial"):
        XCSConfig(child_initial="reset")


def test_ga_waits_for_theta_ga(path):
    cfg = XCSConfig(n=100, theta_ga=10)
    core = make_core(config=cfg)
    a = add(core, "###", ts=5, num=2)
    b = add(core, "1##", ts=8, num=1)
    core.t = 16  # mean time stamp (5*2 + 8) / 3 = 6: 16 - 6 = 10, not above theta_GA
    core.run_ga(np.array([a, b]), np.array([1, 0, 0]))
    assert core.pop.macro_size() == 2 and core.pop.ts[a] == 5


# ---------------------------------------------------------------------------------------------- deletion
def test_deletion_vote_hand_values(path):
    """votes: as*n, times <F>/(F/n) when exp > theta_del and F/n < delta <F>."""
    num = np.array([1, 2, 0, 1], dtype=np.int64)
    asz = np.array([10.0, 5.0, 99.0, 4.0])
    exp = np.array([30, 30, 0, 5], dtype=np.int64)
    fit = np.array([[0.01], [0.8], [0.0], [0.01]])
    # <F> = (0.01 + 0.8 + 0.01) / 4 = 0.205; slot 0 is experienced and below 0.1 * 0.205: vote
    # 10 * 0.205 / 0.01 = 205; slot 1: 10; slot 3 (inexperienced): 4. Total 219.
    for u, expected in [(0.0, 0), (205 / 219 - 1e-9, 0), (205.5 / 219, 1), (215.5 / 219, 3), (0.999999, 3)]:
        assert backend.pick(kernels.deletion_slot)(num, asz, exp, fit, 20, 0.1, u) == expected


def test_deletion_vote_of_a_vector_fitness_uses_its_mean(path):
    """MOXCS: F is the mean of the fitness vector. <F> = ((0.02 + 0) / 2 + (1.6 + 0) / 2) / 3 = 0.27;
    slot 0 (F = 0.01, experienced) is below 0.1 <F>: vote 10 * 0.27 / 0.01 = 270; slot 1: 2 * 5 = 10."""
    num = np.array([1, 2], dtype=np.int64)
    asz = np.array([10.0, 5.0])
    exp = np.array([30, 30], dtype=np.int64)
    fit = np.array([[0.02, 0.0], [1.6, 0.0]])
    for u, expected in [(269.9 / 280, 0), (270.1 / 280, 1)]:
        assert backend.pick(kernels.deletion_slot)(num, asz, exp, fit, 20, 0.1, u) == expected


def test_deletion_of_an_underflowed_fitness_does_not_divide_by_zero(path):
    """A fitness of exactly 0 (underflow) gets the largest finite vote instead of a ZeroDivisionError."""
    num = np.array([1, 1], dtype=np.int64)
    exp = np.array([30, 30], dtype=np.int64)
    fit = np.array([[0.5], [0.0]])
    assert backend.pick(kernels.deletion_slot)(num, np.ones(2), exp, fit, 20, 0.1, 0.5) == 1


def test_high_water_mark_bounds_every_occupied_slot():
    core = make_core(spaces.MultiBinary(3))
    assert core.pop.high_water == 0
    slots = [add(core, c) for c in ("1##", "0##", "#1#")]
    assert core.pop.high_water == max(slots) + 1
    core.pop.remove(slots[-1])  # freeing a slot never lowers the mark
    assert core.pop.high_water == max(slots) + 1
    assert add(core, "##1") == slots[-1]  # the lowest free slot is reused


def test_delete_from_population_decrements_numerosity_first(path):
    core = make_core(config=XCSConfig(n=3))
    draws = script(core, 0.0, 0.0)
    a = add(core, "###", num=2, asz=1.0)
    add(core, "1##", num=2, asz=1.0)
    core.delete_from_population()  # 4 > 3: the first slice of the wheel is slot a
    assert core.pop.num[a] == 1 and core.pop.micro_size() == 3
    core.delete_from_population()  # at the bound: nothing happens, no draw taken
    assert core.pop.micro_size() == 3 and draws.used() == 1
    core.pop.num[a] = 2
    script(core, 0.0)
    core.delete_from_population()
    script(core, 0.0)
    core.pop.num[a] = 1
    add(core, "0##", num=1)
    core.delete_from_population()
    assert core.pop.num[a] == 0 and core.pop.uid[a] == 0  # numerosity 1: the classifier goes


# ---------------------------------------------------------------------------------------------- subsumption
def test_ga_subsumption_absorbs_child_into_parent(path):
    cfg = XCSConfig(
        n=100, theta_ga=0, chi=0.0, mu=0.0, do_ga_subsumption=True, theta_sub=20, epsilon_0=0.5,
        selection="roulette",
    )  # fmt: skip
    core = make_core(spaces.MultiBinary(3), config=cfg)
    general = add(core, "1##", eps=0.1, exp=25, fit=0.5)
    specific = add(core, "10#", eps=0.1, exp=25, fit=0.5)
    core.t = 10
    # roulette picks `general` twice; chi = 0: no crossover; no mutation: the children are copies of the
    # general parent, which subsumes neither (not more general than itself) -> identical: numerosity +1.
    script(core, 0.1, 0.1, 0.9, *[0.9] * 4, *[0.9] * 4)
    core.run_ga(np.array([general, specific]), np.array([1, 0, 0]))
    assert core.pop.num[general] == 3 and core.pop.macro_size() == 2
    # Parents (specific, general): child 1 "10#" is absorbed by parent 2 "1##" (experienced, accurate,
    # more general); child 2 "1##" is subsumed by neither and is identical to parent 2: numerosity + 1.
    script(core, 0.99, 0.1, 0.9, *[0.9] * 4, *[0.9] * 4)
    core.t = 100
    before = core.pop.num[general]
    core.run_ga(np.array([general, specific]), np.array([1, 0, 0]))
    assert core.pop.num[general] == before + 2
    assert core.pop.num[specific] == 1 and core.pop.macro_size() == 2


def test_subsumption_needs_experience_and_accuracy(path):
    core = make_core(config=XCSConfig(n=100, theta_sub=20, epsilon_0=0.5))
    s = add(core, "1##", eps=0.1, exp=20)
    child = newcomer(core, "10#")
    assert not core.does_subsume(s, child)  # exp must exceed theta_sub
    core.pop.exp[s] = 21
    assert core.does_subsume(s, child)
    assert not core.does_subsume(s, child._replace(action=1))  # other action
    assert not core.does_subsume(s, newcomer(core, "1##"))  # not more general than itself
    core.pop.eps[s] = 0.6
    assert not core.does_subsume(s, child)  # inaccurate


def test_interval_is_more_general_is_containment(path):
    # the operator subsumption runs, thesis §4.2.2 (4): contains and differs
    rep = Interval(np.array([0, 0]), np.array([9, 9]), (2,), scalar=False).record
    more_general = backend.pick(genes.is_more_general)
    assert more_general(np.array([0, 2]), np.array([5, 6]), np.array([1, 2]), np.array([5, 6]), rep)
    assert not more_general(np.array([1, 2]), np.array([5, 6]), np.array([1, 2]), np.array([5, 6]), rep)
    assert not more_general(np.array([2, 2]), np.array([5, 6]), np.array([1, 2]), np.array([5, 6]), rep)


def test_action_set_subsumption(path):
    cfg = XCSConfig(n=100, do_action_set_subsumption=True, theta_sub=20, epsilon_0=0.5)
    core = make_core(spaces.MultiBinary(3), config=cfg)
    general = add(core, "1##", p=5.0, eps=0.0, exp=30, num=2)
    specific = add(core, "10#", p=5.0, eps=0.0, exp=30, num=3)
    other = add(core, "#0#", p=5.0, eps=0.0, exp=5, num=1)  # not contained in "1##"
    core.update_set(np.array([general, specific, other]), np.array([[5.0]]))
    pop = core.pop
    assert pop.num[general] == 5 and pop.num[specific] == 0 and pop.num[other] == 1


# ---------------------------------------------------------------------------------------------- numerosity
def test_insert_identical_increments_numerosity(path):
    core = make_core()
    s = add(core, "1#0")
    core.insert(newcomer(core, "1#0", fit=0.1))
    assert core.pop.num[s] == 2 and core.pop.macro_size() == 1
    core.insert(newcomer(core, "1#0", action=1, fit=0.1))  # other action: new
    assert core.pop.macro_size() == 2 and core.pop.micro_size() == 3


def test_population_bound_holds_while_learning(path):
    import gymnasium as gym

    from agents import XCS

    class Chain(gym.Env):
        observation_space = spaces.MultiBinary(6)
        action_space = spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.s = 0
            return self._obs(), {}

        def _obs(self):
            return np.array([(self.s >> i) & 1 for i in range(6)], dtype=np.int8)

        def step(self, action):
            self.s = min(self.s + int(action) + 1, 40)
            done = self.s >= 40
            return self._obs(), (10.0 if done else 0.0), done, False, {}

    agent = XCS(Chain.observation_space, Chain.action_space, config=XCSConfig(n=60, theta_ga=2), seed=1)
    sizes = []
    agent.learn(Chain(), 30, callback=lambda ag, i, h: sizes.append(ag.core.pop.micro_size()))
    pop = agent.core.pop
    assert max(sizes) <= 60 and pop.micro_size() == int(pop.num.sum())
    assert np.all(pop.num >= 0) and np.all((pop.num > 0) == (pop.uid > 0))
    assert len(np.unique(pop.uid[pop.num > 0])) == pop.macro_size()
