"""The frozen configurations of the five agents, with the thesis' parameter presets.

Every field's docstring starts with its symbol: Butz & Wilson's algorithmic description of XCS (2001)
and the thesis for the classifier systems (the symbols coincide), Van Moffaert & Nowé (2014) and Sutton
& Barto (2018) for the tabular agents. A field shared by several configs is documented once, in the
base class that declares it (:class:`_ClassifierFields`, :class:`_EpsilonGreedyFields`); a config
that only changes its default redeclares it, with the reason when the default is this package's
choice. Defaults are the best settings known; the presets, classmethods named ``thesis_*`` (or after
the source they copy), reproduce the settings of one experiment each and cite its section: this module
is the one place they are defined. ``config.replace(...)`` derives a variant.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from agents._checks import check_vector, first_failure

SELECTIONS = ("roulette", "tournament")
SCALARISATIONS = ("linear", "tchebycheff")
CHILD_INITIALS: tuple[str, ...] = ("averaged", "crossover", "error")
DISTANCES = ("single", "complete", "core", "jaccard")
ACTION_SELECTIONS = ("A1", "A2")
SCORINGS = ("hypervolume", "cardinality")
Q_INIT_BOUND = 1e15
"""The largest ``|q_init|``: a float64 of that size still resolves a reward of 1."""


# ------------------------------------------------------------------------------------------ checks
def _values(value: Any) -> tuple[Any, ...]:
    """A per-objective field's values: the tuple itself, or the one number."""
    return value if isinstance(value, tuple) else (value,)


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_) and math.isfinite(value)


def _check_initial_values(config: Any, per_objective: bool) -> None:
    """``p_i``, ``epsilon_i`` and ``f_i``: a finite number each, or (``per_objective``, MOXCS) a non-empty
    tuple of them, one per objective; a list (from a saved file's JSON) becomes a tuple."""
    for name in ("p_i", "epsilon_i", "f_i"):
        value = getattr(config, name)
        if per_objective and isinstance(value, list | tuple):
            if not (value and all(_is_number(v) for v in value)):
                raise ValueError(
                    f"{type(config).__name__}.{name} must be a number or a tuple of numbers, got {value!r}"
                )
            object.__setattr__(config, name, tuple(float(v) for v in value))
        elif not _is_number(value):
            kind = "a finite number or a tuple of them" if per_objective else "a finite number"
            raise ValueError(f"{type(config).__name__}.{name} must be {kind}, got {value!r}")


def integer_field(config: Any, name: str, low: int) -> bool:
    """Whether ``config.name`` is an int ``>= low``; a numpy integer or an integral float (``500.0``, as
    JSON may give) is stored back as a Python int, a fractional one (``2.5``) is refused, never
    truncated."""
    value = getattr(config, name)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) or value < low:
        return False
    object.__setattr__(config, name, int(value))
    return True


def bool_rules(config: Any) -> list[tuple[str, bool]]:
    """One rule per field annotated ``bool``: the value must be a real bool (a numpy bool is stored back
    as one). A string such as ``"False"`` is refused: it would be truthy."""
    rules = []
    for f in dataclasses.fields(config):
        if f.type in ("bool", bool):
            value = getattr(config, f.name)
            ok = isinstance(value, bool | np.bool_)
            if ok:
                object.__setattr__(config, f.name, bool(value))
            rules.append((f.name, ok))
    return rules


def real_field(value: Any, low: float, high: float = math.inf, *, open_low: bool = False) -> bool:
    """Whether ``value`` is a finite real in ``[low, high]`` (``(low, high]`` with ``open_low``); the type
    is tested first, so that ``"x"`` is refused rather than raising from the comparison."""
    return _is_number(value) and (low < value if open_low else low <= value) and value <= high


def _classifier_rules(c: Any, ga_selection: str) -> list[tuple[str, bool]]:
    """The rules of the shared classifier-system fields; ``ga_selection`` names the field holding the
    GA's parent selection (ParetoXCS's ``selection`` is its action selection)."""
    return [
        *bool_rules(c),
        ("n", integer_field(c, "n", 1)),
        ("beta", real_field(c.beta, 0.0, 1.0, open_low=True)),
        ("alpha", real_field(c.alpha, 0.0, 1.0, open_low=True)),
        ("epsilon_0", real_field(c.epsilon_0, 0.0, open_low=True)),
        ("nu", real_field(c.nu, 0.0, open_low=True)),
        ("gamma", real_field(c.gamma, 0.0, 1.0)),
        ("theta_ga", integer_field(c, "theta_ga", 0)),
        ("chi", real_field(c.chi, 0.0, 1.0)),
        ("mu", real_field(c.mu, 0.0, 1.0)),
        ("theta_del", integer_field(c, "theta_del", 0)),
        ("delta", real_field(c.delta, 0.0, 1.0)),
        ("theta_sub", integer_field(c, "theta_sub", 0)),
        ("p_hash", real_field(c.p_hash, 0.0, 1.0)),
        # _check_initial_values has made these numbers (or tuples of them) already
        ("epsilon_i", all(v >= 0.0 for v in _values(c.epsilon_i))),
        ("f_i", all(v > 0.0 for v in _values(c.f_i))),
        ("p_explore", real_field(c.p_explore, 0.0, 1.0)),
        ("theta_mna", c.theta_mna is None or integer_field(c, "theta_mna", 1)),
        (ga_selection, getattr(c, ga_selection) in SELECTIONS),
        ("tau", real_field(c.tau, 0.0, 1.0, open_low=True)),
        ("s_0", integer_field(c, "s_0", 0)),
        ("child_initial", c.child_initial in CHILD_INITIALS),
    ]


def _epsilon_rules(config: Any) -> list[tuple[str, bool]]:
    """The rules every tabular config shares: its bool fields, `gamma` and the linear epsilon schedule."""
    return [
        *bool_rules(config),
        ("gamma", real_field(config.gamma, 0.0, 1.0)),
        ("epsilon", real_field(config.epsilon, 0.0, 1.0)),
        ("epsilon_final", real_field(config.epsilon_final, 0.0, 1.0)),
        ("epsilon_decay_steps", integer_field(config, "epsilon_decay_steps", 0)),
    ]


def _is_vector(value: Any) -> bool:
    """A ``ref_point`` or ``weights`` before its entries are checked: None, or a non-empty list or tuple."""
    return value is None or (isinstance(value, list | tuple) and len(value) >= 1)


def _store_vector(config: Any, name: str) -> None:
    """Store a checked tuple field as a tuple of finite floats (a ``ValueError`` naming it otherwise)."""
    value = getattr(config, name)
    if value is not None:
        vector = check_vector(value, len(value), f"{type(config).__name__}.{name}")
        object.__setattr__(config, name, tuple(float(v) for v in vector))


_Config = TypeVar("_Config")


class _Replace:
    def replace(self: _Config, **changes: Any) -> _Config:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]


# ------------------------------------------------------------------------------------------ classifier systems
@dataclass(frozen=True)
class _ClassifierFields(_Replace):
    """The parameters of Butz & Wilson's XCS that every classifier-system config has, with XCS's
    defaults (thesis §2.6.4). ``MOXCSConfig`` and ``ParetoXCSConfig`` redeclare the defaults they change."""

    n: int = 2000
    """`N`: the bound on the population's sum of numerosities (micro-classifiers)."""
    beta: float = 0.2
    """`beta`: learning rate of the prediction, error, action-set size and fitness (each a vector for
    MOXCS), after the MAM rule's running mean while `exp < 1 / beta`."""
    alpha: float = 0.1
    """`alpha`: accuracy fall-off, `kappa = alpha (eps / eps_0) ** -nu` above `eps_0`."""
    epsilon_0: float = 0.5
    """`epsilon_0`: error below which a classifier is accurate, in payoff units (about 1 % of the
    largest payoff, here 49.5 for the mazes scalarised with weights (0.5, 0.5))."""
    nu: float = 5.0
    """`nu`: exponent of the accuracy function."""
    gamma: float = 0.71
    """`gamma`: discount of the multi-step payoff `P = r + gamma max PA` (thesis eq 2.21)."""
    theta_ga: int = 25
    """`theta_GA`: the GA runs in an action set whose mean time since its last GA exceeds this."""
    chi: float = 0.8
    """`chi`: probability of two-point crossover in the GA (the child's prediction, error and fitness
    are then the parents' means)."""
    mu: float = 0.01
    """`mu`: probability of mutating each condition gene, and the action, of a child (Butz & Wilson's
    maze value; the thesis used 0.001)."""
    theta_del: int = 20
    """`theta_del`: experience after which a low fitness raises a classifier's deletion vote."""
    delta: float = 0.1
    """`delta`: fraction of the mean fitness below which an experienced classifier's vote is raised."""
    theta_sub: int = 20
    """`theta_sub`: experience a classifier needs before it may subsume others."""
    p_hash: float = 0.1
    """`P_#`: probability of a don't-care '#' per bit when covering (0.1: specific covering rules that
    the GA generalises; with 0.33 and mu 0.04, 4 of 10 XCS seeds stayed one cell short of optimal on
    Maze5 after 2000 problems, and MOXCS stayed below 80 % %OP there at 400 problems)."""
    p_i: float | tuple[float, ...] = 0.0
    """`p_I`: initial prediction of a covering classifier: one value for every objective, or (MOXCS) a
    tuple with one per objective (e.g. optimistic on a reward objective and pessimistic on a time
    cost, so that untried actions attract the weights that value the reward and not those that value
    time)."""
    epsilon_i: float | tuple[float, ...] = 0.0
    """`epsilon_I`: initial prediction error of a covering classifier, one value or (MOXCS) one per
    objective (thesis §5.6.2 sets them per objective)."""
    f_i: float | tuple[float, ...] = 0.01
    """`F_I`: initial fitness of a covering classifier, one value or (MOXCS) one per objective."""
    p_explore: float = 1.0
    """`p_explr`: probability of a random action at each step of an explore problem (else greedy)."""
    theta_mna: int | None = None
    """`theta_mna`: minimum number of actions in a (weight's) match set before covering; None = every
    action."""
    do_ga_subsumption: bool = True
    """`doGASubsumption`: a child is absorbed by an accurate, experienced, more general parent (of its
    weight)."""
    do_action_set_subsumption: bool = False
    """`doActionSetSubsumption`: the most general accurate classifier of a (weight's) action set absorbs
    the more specific ones (off by default: it overgeneralises in multi-step problems)."""
    selection: str = "tournament"
    """(no thesis symbol) Parent selection of the GA: `"roulette"` (Butz & Wilson) or `"tournament"` (Butz et
    al. 2003), on the mean of a fitness vector."""
    tau: float = 0.4
    """`tau`: tournament size as a fraction of the niche's micro-classifiers."""
    s_0: int = 1
    """`s_0`: for interval conditions (thesis §4.2.2), the largest spread of a covering interval around
    the input and the largest step of a mutated bound."""
    child_initial: str = "averaged"
    """(`ch_a` of thesis §5.4.1 and §6.4's rule) What a GA child's error and fitness start from: `"averaged"`
    (Butz & Wilson: the parents' error and a tenth of their fitness, averaged over both parents after
    crossover), `"crossover"` (thesis §5.4.1's `ch_a`: a child of crossover gets `epsilon_I` and `F_I`), or
    `"error"` (thesis §6.4: "all the child initial error equals epsilon", every child gets `epsilon_I`)."""
    explore_exploit: bool = True
    """(no thesis symbol) Alternate each explore problem with an exploit (test) problem (for one weight,
    cycling), recorded in the history; its steps are not in ``history.steps`` (the env takes about twice
    those steps)."""


@dataclass(frozen=True)
class _TraceFields(_ClassifierFields):
    """The fields XCS and MOXCS add to :class:`_ClassifierFields`: what an explore problem learns from."""

    trace_lambda: float = 0.0
    """(`lambda` of Sutton & Barto 2018, ch 12; no thesis symbol) 0: every action set learns at the next
    step from the one-step target `r + gamma PA(a*)` (eq 2.21, 4.2), the canonical XCS. In (0, 1]: an
    explore problem learns at its end, each action set from the lambda-return `G_t = r_t + gamma ((1 -
    lambda) PA(a*)(s_t+1) + lambda G_t+1)` (1: the Monte-Carlo return), which the values of aliased
    successor states mix less (:mod:`agents.lcs.traces`)."""
    trace_cut: bool = False
    """(no thesis symbol) With `trace_lambda > 0`, cut a weight's return after an action that is not its
    greedy one (Watkins' Q(lambda)): the return then bootstraps from `PA(a*)` there."""


def _trace_rules(c: Any) -> list[tuple[str, bool]]:
    return [("trace_lambda", real_field(c.trace_lambda, 0.0, 1.0))]


_COINRUN = {"theta_ga": 2000, "gamma": 0.9, "p_hash": 0.18, "mu": 0.04, "p_explore": 0.5, "alpha": 0.1,
            "nu": 5.0, "beta": 0.2, "theta_del": 200, "delta": 0.1, "theta_sub": 20, "chi": 0.8,
            "selection": "roulette", "child_initial": "crossover"}  # fmt: skip
"""Thesis §5.4.1's settings, which every chapter 5 preset (XCS and MOXCS) starts from: "the number of
actions and the minimum number of elements in the match set ... is 7, the probability of the system
exploring the environment is 0.5, alpha and nu ... 0.1 and 5, ... beta is 0.2, theta_del = 200, delta
0.1, theta_sub = 20, crossover rate ... 0.8", theta_GA 2000, gamma 0.9, P_# 0.18, mu 0.04 and `ch_a`
(``child_initial="crossover"``); roulette selection as in Butz & Wilson."""

_THREE_WEIGHTS = {"n_weights": 3, "n_neighbours": 2, "neighbour_update": True}
"""MOXCS in chapter 5: three weights, [0, 1], [0.5, 0.5] and [1, 0] (§5.6.1: "trained and tested by
MOXCS with three different weights"; §5.6.2 and after inherit "the parameters of MOXCS" of §5.6.1). The
thesis names no neighbourhood: T = 2, each weight and its nearest, as for Mountain Car. The Tchebycheff
neighbour update of §4.2.1 is on, as in every MOXCS preset."""


@dataclass(frozen=True)
class XCSConfig(_TraceFields):
    """Parameters of :class:`agents.XCS` (Butz & Wilson 2001; thesis §2.6.4): the fields of
    :class:`_ClassifierFields`, with its defaults."""

    def __post_init__(self) -> None:
        _check_initial_values(self, per_objective=False)  # one objective: MOXCSConfig takes tuples
        first_failure(self, [*_classifier_rules(self, "selection"), *_trace_rules(self)])

    @classmethod
    def literature_maze(cls) -> XCSConfig:
        """Butz & Wilson's multi-step maze settings (Maze4/5/6 with gamma 0.71), N = 2000."""
        return cls(n=2000, beta=0.2, gamma=0.71, theta_ga=25, chi=0.8, mu=0.01, p_hash=0.33,
                   selection="roulette", do_action_set_subsumption=False, p_explore=1.0)  # fmt: skip

    @classmethod
    def thesis_coinrun(cls) -> XCSConfig:
        """Thesis §5.4.1 (single-objective CoinRun, Env1): theta_GA = 2000, gamma = 0.9, P_# = 0.18,
        mu = 0.04, p_I = 20, eps_I = 0.001, F_I = 10, `ch_a` on (``child_initial="crossover"``),
        p_explr = 0.5, alpha 0.1, nu 5, beta 0.2, theta_del 200, delta 0.1, theta_sub 20, chi 0.8,
        N = 8,000,000 (the arrays grow only as classifiers arrive). The thesis' `ifG` = false (in Env1,
        deletion spares the last classifier of an action) is not implemented: deletion is always the
        canonical one, its `ifG` = true."""
        return cls(**_COINRUN, n=8_000_000, p_i=20.0, epsilon_i=0.001, f_i=10.0)

    @classmethod
    def thesis_coinrun_env5(cls) -> XCSConfig:
        """Thesis §5.4.1 in Env5: :meth:`thesis_coinrun` with N = 800,000 (and `ifG` = true)."""
        return dataclasses.replace(cls.thesis_coinrun(), n=800_000)

    @classmethod
    def thesis_coinrun_generalisation_env1(cls) -> XCSConfig:
        """Thesis §5.5.1 (trained in Env1, tested in Env5): the §5.4.1 values with N = 8000,
        theta_GA = 200,000, gamma = 0.93, F_I = 0.0005, mu = 0.05, P_# = 0.7."""
        return dataclasses.replace(cls.thesis_coinrun(), n=8000, theta_ga=200_000, gamma=0.93,
                                   f_i=0.0005, mu=0.05, p_hash=0.7)  # fmt: skip

    @classmethod
    def thesis_coinrun_generalisation_env5(cls) -> XCSConfig:
        """Thesis §5.5.1 (trained in Env5, tested in Env1): as trained in Env1, with mu = 0.04 and
        P_# = 0.79."""
        return dataclasses.replace(cls.thesis_coinrun_generalisation_env1(), mu=0.04, p_hash=0.79)

    @classmethod
    def thesis_mountain_car(cls) -> XCSConfig:
        """Thesis §6.4 (single-objective Mountain Car, 10-bit conditions): P_# = 0.00001, theta_mna = 3,
        theta_GA = 8,000,000, gamma = 0.99, N = 4,000,000, eps_I = p_I = F_I = 0.01, mu = 0.04,
        theta_del = 25, theta_sub = 20, and "all the child initial error equals epsilon"
        (``child_initial="error"``). §6.4 names no exploration rate: p_explr = 0.5, as in the thesis'
        CoinRun set-up (§5.4.1)."""
        return cls(n=4_000_000, p_hash=0.00001, theta_mna=3, theta_ga=8_000_000, gamma=0.99,
                   epsilon_i=0.01, p_i=0.01, f_i=0.01, mu=0.04, theta_del=25, theta_sub=20,
                   selection="roulette", p_explore=0.5, child_initial="error")  # fmt: skip

    @classmethod
    def thesis_dstc(cls) -> XCSConfig:
        """Thesis §4.5.3 (XCS on the Deep Sea Treasure Corridor, compared with MOXCS): the §4.3 settings
        chi = 0.8, mu = 0.001, eps_0 = 0.05, theta_del = 200, theta_sub = 20, no GA subsumption,
        theta_GA = 500, N = 6000, and as :meth:`MOXCSConfig.thesis_dstc` gamma 0.9, roulette selection
        and the unstated p_explr = 1 and P_# = 0.1."""
        return cls(n=6000, chi=0.8, mu=0.001, epsilon_0=0.05, theta_del=200, theta_sub=20,
                   do_ga_subsumption=False, theta_ga=500, gamma=0.9, beta=0.2, alpha=0.1, nu=5.0,
                   delta=0.1, selection="roulette", p_explore=1.0, p_hash=0.1)  # fmt: skip


@dataclass(frozen=True)
class MOXCSConfig(_TraceFields):
    """Parameters of :class:`agents.MOXCS` (thesis chapter 4, §4.2.1-4.2.2): the fields of
    :class:`_ClassifierFields` and the decomposition's."""

    n: int = 20000
    """The default gives each of the 11 weights about the room XCS needs alone on Maze4 (the thesis'
    6000 is `thesis_maze()`)."""
    epsilon_0: float = 0.01
    """On the normalised error: each objective's error divided by the range of its payoffs (§4.2.1: "the
    error ... needs to be normalized between 0 and 1")."""
    gamma: float = 0.9
    """The discount of the vector payoff `P = r + gamma PA(a*)` (§4.2.1, eq 4.2)."""
    theta_ga: int = 100
    """100: every weight learns from every transition, so its niches fill four times faster than XCS's;
    with Butz & Wilson's 25 the mazes needed more problems (the thesis used 500)."""
    n_weights: int = 11
    """`N` of §4.2.1 (after MOEA/D; not the population bound `n`): the number of evenly spread weight
    vectors `lambda^i`."""
    n_neighbours: int = 3
    """`T` of §4.2.1: each weight's neighbourhood, its `T` nearest weights (Euclidean, itself included)."""
    normalise: bool = True
    """(no thesis symbol) §4.2.1: normalise each objective's prediction array to [0, 1] before the weighted
    sum (eq 4.1)."""
    scalarisation: str = "linear"
    """(no thesis symbol) How a weight ranks the (normalised) predicted return vectors of its actions, in
    action selection, in the payoff target ``a*`` (eq 4.2) and in ``act``: `"linear"`, the weighted sum of eq
    4.1 (the thesis), or `"tchebycheff"`, MOEA/D's other decomposition, ``-(max_o lambda_o (1 - x_o) + 0.01
    sum_o (1 - x_o))`` (augmented Tchebycheff towards the best payoff seen); it reaches points of a concave
    front (Deep Sea Treasure), which no linear weight prefers."""
    accrued: bool = False
    """(no thesis symbol) Rank actions by the whole episode's return, ``accrued + gamma^t v`` with ``accrued``
    the reward collected so far (discounted), rather than by the predicted return ``v`` alone: in action
    selection, in ``a*`` (eq 4.2) and in ``act(..., accrued=, discount=)``. Not in the thesis. A Tchebycheff
    preference over returns is not additive over steps, so ranking only ``v`` changes the target as the
    episode goes on (on Deep Sea Treasure the agent switches treasure or loops); with the accrued reward each
    step keeps the choice made for the episode (the "expected scalarised return" setting of Roijers et al.
    2018). A linear preference ranks the same either way."""
    neighbour_update: bool = False
    """(no thesis symbol) §4.2.1 steps (3)-(4): after the GA, update the reference point `z*` and give a
    neighbour the child's prediction vector when the child is closer to `z*` in the Tchebycheff metric."""

    def __post_init__(self) -> None:
        _check_initial_values(self, per_objective=True)
        first_failure(self, [*_classifier_rules(self, "selection"), *_trace_rules(self)])
        first_failure(self, [("n_weights", integer_field(self, "n_weights", 1))])
        if self.scalarisation not in SCALARISATIONS:
            raise ValueError(
                f"MOXCSConfig.scalarisation must be one of {SCALARISATIONS}, got {self.scalarisation!r}"
            )
        if not (integer_field(self, "n_neighbours", 1) and self.n_neighbours <= self.n_weights):
            raise ValueError(f"MOXCSConfig.n_neighbours must be in [1, n_weights], got {self.n_neighbours!r}")

    @classmethod
    def thesis_maze(cls) -> MOXCSConfig:
        """Thesis §4.3 (bi-objective Maze4/5/6): N = 6000, chi = 0.8, mu = 0.001, eps_0 = 0.05,
        theta_del = 200, theta_sub = 20, GA subsumption off, theta_GA = 500, 11 weights; the rest "as
        recommended in [14]" (Butz & Wilson: beta 0.2, alpha 0.1, nu 5, delta 0.1, roulette selection),
        gamma 0.9 as in §4.2.1, and the Tchebycheff neighbour update of §4.2.1 on. Unstated, chosen here:
        T = 3 (§4.2.1's worked example), p_explr = 1 (pure random exploration, the classic maze
        setting) and P_# = 0.1 (with Butz & Wilson's 0.33 the median %OP(0.1, 0.9) over 4 seeds on Maze4
        was 60 % at 600 problems, against 76 %; docs/agents/moxcs.md "Presets")."""
        return cls(n=6000, chi=0.8, mu=0.001, epsilon_0=0.05, theta_del=200, theta_sub=20,
                   do_ga_subsumption=False, theta_ga=500, n_weights=11, n_neighbours=3, gamma=0.9,
                   beta=0.2, alpha=0.1, nu=5.0, delta=0.1, selection="roulette", neighbour_update=True,
                   p_explore=1.0, p_hash=0.1)  # fmt: skip

    @classmethod
    def thesis_dst(cls) -> MOXCSConfig:
        """Thesis §4.5.2 (Deep Sea Treasure with integer inputs, min-max intervals): the §4.3 settings with
        gamma = 0.85 ("the discount rate in the experiment is 0.85", §4.5.3)."""
        return dataclasses.replace(cls.thesis_maze(), gamma=0.85)

    @classmethod
    def thesis_dstc(cls) -> MOXCSConfig:
        """Thesis §4.5.1 (Deep Sea Treasure Corridor, binary inputs): the §4.3 settings."""
        return cls.thesis_maze()

    @classmethod
    def thesis_action_bias(cls) -> MOXCSConfig:
        """Thesis §5.6.1 (CoinRun Action Bias, Env1 and Env5): three weights, the §5.4.1 values (gamma
        0.9, P_# 0.18, mu 0.04, p_explr 0.5, theta_del 200, `ch_a` on) with N = 80,000, theta_GA =
        20,000 and p_I, eps_I, F_I = 20, 0.001, 10 for both objectives. (The thesis lists "the error,
        fitness, prediction ... 20, 0.001 and 10"; read in §5.4.1's order, prediction, error, fitness,
        as an initial error of 20 would make every new classifier inaccurate.)"""
        return cls(**{**_COINRUN, "theta_ga": 20_000}, **_THREE_WEIGHTS, n=80_000, p_i=20.0,
                   epsilon_i=0.001, f_i=10.0)  # fmt: skip

    @classmethod
    def thesis_action_bias_generalisation_env1(cls) -> MOXCSConfig:
        """Thesis §5.7 (Action Bias, trained in Env1, tested in Env5): §5.6.1 with P_# = 0.6."""
        return dataclasses.replace(cls.thesis_action_bias(), p_hash=0.6)

    @classmethod
    def thesis_action_bias_generalisation_env5(cls) -> MOXCSConfig:
        """Thesis §5.7 (Action Bias, trained in Env5, tested in Env1): §5.6.1 with P_# = 0.7."""
        return dataclasses.replace(cls.thesis_action_bias(), p_hash=0.7)

    @classmethod
    def thesis_step_vs_reward(cls) -> MOXCSConfig:
        """Thesis §5.6.2 (CoinRun Step vs Reward, Env1): three weights, theta_GA = 2000, gamma = 0.9,
        P_# = 0.18, mu = 0.04, `ch_a` on, N = 8,000,000; (p_I, eps_I, F_I) = (0.2, 0.0001, 10) for the
        thesis' first objective and (20, 0.001, 10) for its second; the other values as §5.6.1.

        The thesis' first objective is time: §5.6.2's design ("the two objectives are to minimize the
        steps ... and to maximize the long-term payoff") and the chapter summary name steps first (only
        §5.2.2 names the coin first). The tuples here are in the envs' reward order, [coin, time]:
        ``p_i=(20, 0.2)``, optimistic on the coin."""
        return cls(**_COINRUN, **_THREE_WEIGHTS, n=8_000_000, p_i=(20.0, 0.2), epsilon_i=(0.001, 0.0001),
                   f_i=(10.0, 10.0))  # fmt: skip

    @classmethod
    def thesis_step_vs_reward_env5(cls) -> MOXCSConfig:
        """Thesis §5.6.2 in Env5: N = 800,000 and (p_I, eps_I, F_I) = (0.3, 0.000001, 10) for the time
        objective; the rest as :meth:`thesis_step_vs_reward`."""
        return dataclasses.replace(cls.thesis_step_vs_reward(), n=800_000, p_i=(20.0, 0.3),
                                   epsilon_i=(0.001, 0.000001))  # fmt: skip

    @classmethod
    def thesis_step_vs_reward_generalisation_env1(cls) -> MOXCSConfig:
        """Thesis §5.7 (Step vs Reward, trained in Env1, tested in Env5): (p_I, eps_I, F_I) =
        (0.2, 0.00000001, 10) for time and (20, 0.0005, 10) for the coin, gamma = 0.93, N = 8000,
        theta_GA = 200,000, P_# = 0.7, mu = 0.05."""
        return dataclasses.replace(cls.thesis_step_vs_reward(), epsilon_i=(0.0005, 0.00000001),
                                   gamma=0.93, n=8000, theta_ga=200_000, p_hash=0.7,
                                   mu=0.05)  # fmt: skip

    @classmethod
    def thesis_step_vs_reward_generalisation_env5(cls) -> MOXCSConfig:
        """Thesis §5.7 (Step vs Reward, trained in Env5, tested in Env1): as trained in Env1, with
        N = 8,000,000, theta_GA = 2000, P_# = 0.74, mu = 0.04."""
        return dataclasses.replace(cls.thesis_step_vs_reward_generalisation_env1(), n=8_000_000,
                                   theta_ga=2000, p_hash=0.74, mu=0.04)  # fmt: skip

    @classmethod
    def thesis_jump_block(cls) -> MOXCSConfig:
        """Thesis §5.8.3 (Jump Block4 and Block7): Step vs Reward's Env1 settings with N = 8000 and
        theta_GA = 200,000, "the best parameter settings for Environment 1" of §5.8.2."""
        return dataclasses.replace(cls.thesis_step_vs_reward(), n=8000, theta_ga=200_000)

    @classmethod
    def thesis_jump_left(cls) -> MOXCSConfig:
        """Thesis §5.8.3 (Jump Left, trained and tested in the same level): Step vs Reward's Env5
        settings with N = 80,000, theta_GA = 20,000, gamma = 0.93, mu = 0.05, and "the fitness f for
        the first objective and second objective is 0.00000001 and 0.0005" (time, coin). The words are
        read as written, though §5.7 gives the same two numbers as initial errors."""
        return dataclasses.replace(cls.thesis_step_vs_reward_env5(), n=80_000, theta_ga=20_000,
                                   gamma=0.93, mu=0.05, f_i=(0.0005, 0.00000001))  # fmt: skip

    @classmethod
    def thesis_jump_left_generalisation(cls) -> MOXCSConfig:
        """Thesis §5.8.3 (Jump Left, trained in one level and tested in the other): the differences the
        thesis lists from Step vs Reward's Env5 settings, N = 8000, theta_GA = 20,000, P_# = 0.6, and
        eps_I = 0.2, F_I = 0.0001 for the first objective (time)."""
        return dataclasses.replace(cls.thesis_step_vs_reward_env5(), n=8000, theta_ga=20_000, p_hash=0.6,
                                   epsilon_i=(0.001, 0.2), f_i=(10.0, 0.0001))  # fmt: skip

    @classmethod
    def thesis_mountain_car(cls) -> MOXCSConfig:
        """Thesis §6.4/§6.6 (multi-objective Mountain Car, weights [1, 0], [0.5, 0.5], [0, 1]): the
        §6.4 values with N = 80,000,000 and eps_I = p_I = F_I = 0.01 per objective. Not in the thesis:
        p_explr = 0.5 (as for XCS) and T = 2 neighbours (with three weights, each weight and its nearest).
        Every child starts from eps_I, as in §6.4 (``child_initial="error"``)."""
        return cls(n=80_000_000, n_weights=3, n_neighbours=2, p_hash=0.00001, theta_mna=3,
                   theta_ga=8_000_000, gamma=0.99, epsilon_i=0.01, p_i=0.01, f_i=0.01, mu=0.04,
                   theta_del=25, theta_sub=20, selection="roulette", p_explore=0.5,
                   neighbour_update=True, child_initial="error")  # fmt: skip


@dataclass(frozen=True)
class ParetoXCSConfig(_ClassifierFields):
    """Parameters of :class:`agents.ParetoXCS` (thesis chapter 3): the fields of
    :class:`_ClassifierFields`, with thesis §3.4's maze values as defaults, and the Pareto sets'."""

    n: int = 6000
    epsilon_0: float = 0.05
    """On the set distance of normalised payoffs (each objective divided by the range of the payoffs
    seen)."""
    gamma: float = 0.9
    """The discount of eq 3.1 and 3.4."""
    theta_ga: int = 500
    mu: float = 0.001
    theta_del: int = 200
    p_hash: float = 0.0
    """0 (specific covering): with `mu` 0.001 and `theta_GA` 500 nothing would specialise an over-general
    covering classifier, and Butz & Wilson's 0.33 leaves the THV ratio on Maze4 near 0.8
    (docs/agents/pareto_xcs.md)."""
    p_explore: float = 0.5
    """`epsilon` of §3.2.2's epsilon-greedy exploration: the probability of a random action at each step
    of an explore problem, else the A1/A2 choice."""
    do_ga_subsumption: bool = False
    explore_exploit: bool = False
    selection: str = "A2"
    """(A1/A2 in the thesis) Not the GA's (that is `ga_selection`): §3.2.2's most promising action, `"A1"`
    most non-dominated vectors, `"A2"` largest hypervolume."""
    ga_selection: str = "roulette"
    """(no thesis symbol) Parent selection of the GA: `"roulette"` (Butz & Wilson) or `"tournament"`."""
    distance: str = "core"
    """`||cl.P, cl.OP||` of eq 3.5: `"single"`-link, `"complete"`-link, `"core"` or `"jaccard"` (§3.2.1)."""
    history_size: int | None = 32
    """`|cl.H|`: the most next-step sets a classifier's history keeps (§3.2.1 keeps all: None); a full
    history drops its least accurate set."""
    tolerance: float = 1e-6
    """(no thesis symbol) Two payoff vectors are the same (history, Jaccard) when each objective differs by at
    most this share of its payoff range."""

    def __post_init__(self) -> None:
        _check_initial_values(self, per_objective=False)
        first_failure(self, [
            *_classifier_rules(self, "ga_selection"),
            ("distance", self.distance in DISTANCES),
            ("selection", self.selection in ACTION_SELECTIONS),
            ("history_size", self.history_size is None or integer_field(self, "history_size", 1)),
            ("tolerance", real_field(self.tolerance, 0.0)),
        ])  # fmt: skip

    @classmethod
    def thesis_maze(cls, **changes: Any) -> ParetoXCSConfig:
        """Thesis §3.4 (bi-objective Maze4/5/6): N = 6000, chi = 0.8, mu = 0.001, eps_0 = 0.05,
        theta_del = 200, theta_sub = 20, GA subsumption off, theta_GA = 500; the rest "as recommended in
        [14]" (Butz & Wilson: beta 0.2, alpha 0.1, nu 5, delta 0.1, roulette selection), gamma 0.9.
        Unstated, chosen here: the exploration rate 0.5 (the thesis' XCS value, §5.4.1) and P_# = 0
        (covering specific conditions: §4.1 notes that MO-XCS's tracing "removed the generalization
        capability of XCS", and with mu = 0.001 and theta_GA = 500 nothing could specialise an
        over-general covering classifier; see docs/agents/pareto_xcs.md). ``changes`` sets the distance
        and selection, e.g. ``thesis_maze(distance="core", selection="A2")``."""
        base = cls(n=6000, chi=0.8, mu=0.001, epsilon_0=0.05, theta_del=200, theta_sub=20,
                   do_ga_subsumption=False, theta_ga=500, beta=0.2, alpha=0.1, nu=5.0, p_hash=0.0,
                   delta=0.1, ga_selection="roulette", gamma=0.9, p_explore=0.5)  # fmt: skip
        return base.replace(**changes) if changes else base


# ------------------------------------------------------------------------------------------ tabular agents
@dataclass(frozen=True)
class _EpsilonGreedyFields(_Replace):
    """The discount and the linear epsilon schedule every tabular config has, with Pareto Q-learning's
    defaults (morl-baselines' schedule); ``QLearningConfig`` redeclares the defaults it changes."""

    gamma: float = 0.9
    """`gamma`: discount factor of the returns learned (PQL: `Q_set(s, a) = R(s, a) + gamma ND(s, a)`,
    paper eq 9; Q-learning: `r + gamma max Q(s', .)`)."""
    epsilon: float = 1.0
    """`epsilon_0`: exploration rate of the epsilon-greedy choice at the first step."""
    epsilon_final: float = 0.1
    """`epsilon_min`: the exploration rate after `epsilon_decay_steps` steps (linear decay)."""
    epsilon_decay_steps: int = 100_000
    """`T_epsilon`: env steps over which `epsilon` falls linearly from `epsilon_0` to `epsilon_min` (0 =
    `epsilon_min` from the start)."""


@dataclass(frozen=True)
class ParetoQLearningConfig(_EpsilonGreedyFields):
    """Parameters of :class:`agents.ParetoQLearning` (symbols of Van Moffaert & Nowe 2014).

    No thesis preset: chapter 4 compares MOXCS with PQL (§4.5) but gives none of PQL's settings;
    :meth:`morl_baselines` is the reference implementation's."""

    scoring: str = "hypervolume"
    """(no symbol in the paper) The set evaluation mechanism (paper §4.2): `"hypervolume"` of each
    action's Q-set, or `"cardinality"`, the number of its vectors that are non-dominated among all
    actions' Q-sets in the state."""
    ref_point: tuple[float, ...] | None = None
    """`ref`: reference point of the hypervolume scoring. None: adaptive, `min(0, r_min) H - 1` per
    objective, `r_min` the smallest reward seen and `H = 1 / (1 - gamma)` (the longest episode seen when
    gamma = 1), so every reachable return dominates it."""
    try_untried: bool = True
    """(no symbol in the paper) Greedy choices take an action never tried in the state first (its
    Q-set is unknown; the paper's empty set scores 0 and would never be chosen greedily). False:
    untried actions score 0."""

    def __post_init__(self) -> None:
        first_failure(self, [
            *_epsilon_rules(self),
            ("scoring", self.scoring in SCORINGS),
            ("ref_point", _is_vector(self.ref_point)),
        ])  # fmt: skip
        _store_vector(self, "ref_point")

    @classmethod
    def morl_baselines(cls) -> ParetoQLearningConfig:
        """morl-baselines' ``PQL`` defaults (gamma 0.8, epsilon 1 -> 0.1 over 100,000 steps, hypervolume
        scoring, no first try of untried actions), for like-for-like comparisons."""
        return cls(gamma=0.8, epsilon=1.0, epsilon_final=0.1, epsilon_decay_steps=100_000, try_untried=False)


@dataclass(frozen=True)
class QLearningConfig(_EpsilonGreedyFields):
    """Parameters of :class:`agents.QLearning` (symbols of Sutton & Barto 2018, §6.5).

    No thesis preset: chapter 6 runs Q-learning as its Mountain Car baseline (§6.5) but gives none of
    its settings."""

    gamma: float = 0.99
    epsilon: float = 0.1
    epsilon_final: float = 0.0
    epsilon_decay_steps: int = 60_000
    alpha: float = 0.1
    """`alpha`: step size of the update `Q += alpha (r + gamma max Q(s', .) - Q)`."""
    q_init: float = 0.0
    """`Q_0`: initial value of every `Q(s, a)`; 0 is optimistic for step-cost rewards such as Mountain
    Car's, so untried actions get tried."""
    weights: tuple[float, ...] | None = None
    """`w`: scalarisation weights of a vector reward, `r = w . reward`. None: the reward must be scalar
    (for example from MO-Gymnasium's ``LinearReward`` wrapper, as the benchmark harness does)."""

    def __post_init__(self) -> None:
        first_failure(self, [
            ("alpha", real_field(self.alpha, 0.0, 1.0, open_low=True)),
            *_epsilon_rules(self),
            # beyond 1e15 a step reward of 1 is lost in float64 rounding: Q would never move
            ("q_init", real_field(self.q_init, -Q_INIT_BOUND, Q_INIT_BOUND)),
            ("weights", _is_vector(self.weights)),
        ])  # fmt: skip
        _store_vector(self, "weights")
