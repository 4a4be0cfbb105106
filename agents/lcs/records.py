"""The named records the operators of the core read and write, on both paths.

Each record is a ``NamedTuple`` of numbers and numpy arrays, which numba compiles as a struct: code reads
``pop.action[i]`` or ``prm.beta`` on either path. The arrays are shared, not copied: an operator that
writes ``pop.num[slot]`` changes the population.

- :class:`Classifiers`: the population, one slot (row) per macro-classifier (made by ``Population``).
- :class:`Representation`: the condition encoding (made by ``Ternary``/``Interval``).
- :class:`Params`: the configuration, built from the agent's config by :func:`params`.
- :class:`Draws`: the uniform random numbers the operators consume (held by :class:`UniformStream`).
- :class:`Objectives`: the weight vectors and what is learned about the payoffs (the run's state).
- :class:`Situation` and :class:`Previous`: one step, and the action set waiting for its payoff.
"""

from __future__ import annotations

from typing import Any, NamedTuple, get_type_hints

import numpy as np

from agents.config import CHILD_INITIALS

CHILD_INITIAL_CODES = {name: code for code, name in enumerate(CHILD_INITIALS)}
"""The config's ``child_initial`` names and the codes ``ga.reproduce`` reads: Butz & Wilson's averaged
parents (0), thesis §5.4.1's ``ch_a`` (1: a child of crossover gets eps_I and F_I) and §6.4's rule (2:
every child gets eps_I)."""
CHILD_AVERAGED, CHILD_CROSSOVER, CHILD_ERROR = CHILD_INITIAL_CODES.values()


class Classifiers(NamedTuple):
    """The population's arrays; ``num[slot] == 0`` marks a free slot (see ``agents.lcs.population``)."""

    cond_a: np.ndarray  # (slots, width) int64: the care plane (ternary bits) or the lower bounds
    cond_b: np.ndarray  # (slots, width) int64: the value plane or the upper bounds
    action: np.ndarray
    weight: np.ndarray  # the MOXCS weight index (0 for XCS)
    num: np.ndarray  # numerosity n
    exp: np.ndarray  # experience
    ts: np.ndarray  # time stamp of the last GA in a set the classifier was in
    asz: np.ndarray  # action-set size estimate as
    p: np.ndarray  # (slots, k) prediction
    eps: np.ndarray  # (slots, k) prediction error
    fit: np.ndarray  # (slots, k) fitness
    uid: np.ndarray  # identity of the classifier in the slot (0: free)
    counter: np.ndarray  # [the next uid, one past the highest slot ever filled]


class Representation(NamedTuple):
    """Ternary: ``n_genes`` bits, each 0, 1 or ``HASH``. Interval: ``l_0, u_0, l_1, ...`` within
    ``low``/``high`` (unused by ternary conditions)."""

    ternary: bool
    n_genes: int
    low: np.ndarray
    high: np.ndarray


class Params(NamedTuple):
    """The configuration as the operators read it; the names are the config's (Butz & Wilson's symbols)."""

    n: int
    beta: float
    alpha: float
    epsilon_0: float
    nu: float
    gamma: float
    theta_ga: float
    chi: float
    mu: float
    theta_del: int
    delta: float
    theta_sub: int
    p_hash: float
    p_explore: float
    tau: float
    s_0: int
    do_ga_subsumption: bool
    do_action_set_subsumption: bool
    tournament: bool  # selection == "tournament" (else roulette)
    child_initial: int  # CHILD_AVERAGED, CHILD_CROSSOVER or CHILD_ERROR
    theta_mna: int  # resolved: every action when the config says None
    n_actions: int
    neighbour_update: bool  # MOXCS (§4.2.1 steps 3-4)
    tchebycheff: bool  # MOXCS scalarisation == "tchebycheff" (else linear)
    accrued: bool  # MOXCS: rank by the episode's return
    normalise: bool  # normalise the prediction arrays before scalarising (eq 4.1)
    normalise_errors: bool  # divide errors by the payoff range before the accuracy test (§4.2.1)
    p_i: np.ndarray  # (k,) initial prediction, error and fitness of a new classifier, per objective
    epsilon_i: np.ndarray
    f_i: np.ndarray


_CAST = {
    name: {int: int, float: float, bool: bool}.get(kind, np.asarray)
    for name, kind in get_type_hints(Params).items()
}


def params(config: Any, n_actions: int, k: int, normalise: bool, normalise_errors: bool) -> Params:
    """The :class:`Params` of ``config`` (an ``XCSConfig`` or ``MOXCSConfig``) for ``n_actions`` actions and
    ``k`` objectives: its fields of the same name, each as the type the record names (so every config
    compiles to the same code), and the few the operators read in another form."""
    values = {name: getattr(config, name) for name in Params._fields if hasattr(config, name)}
    values.update(
        tournament=config.selection == "tournament",
        child_initial=CHILD_INITIAL_CODES[config.child_initial],
        theta_mna=min(n_actions, config.theta_mna or n_actions),
        n_actions=n_actions,
        neighbour_update=getattr(config, "neighbour_update", False),
        tchebycheff=getattr(config, "scalarisation", "linear") == "tchebycheff",
        accrued=getattr(config, "accrued", False),
        normalise=normalise,
        normalise_errors=normalise_errors,
    )
    for name in ("p_i", "epsilon_i", "f_i"):  # one number for every objective, or a tuple of k
        values[name] = np.broadcast_to(np.asarray(values[name], dtype=np.float64), (k,)).copy()
    return Params(**{name: _CAST[name](values[name]) for name in Params._fields})


class Draws(NamedTuple):
    """A block of uniform draws in [0, 1) and, in ``pos[0]``, how many of them were used."""

    buf: np.ndarray
    pos: np.ndarray


UNIFORMS = 1 << 16
"""The operators' uniform draws come from the agent's generator in blocks of this many."""
RESERVE = 1 << 15
"""A block is refilled before a call when fewer than this many draws remain (no call uses that many)."""


class UniformStream:
    """The one way randomness enters the operators: blocks of ``rng.random(UNIFORMS)``, read in order.

    :meth:`ready` runs before every operator call, on both paths, so they consume the same numbers (a
    generator itself costs numba more to receive than a whole step). A test may stand in a subclass that
    serves scripted draws."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.record = Draws(np.zeros(UNIFORMS), np.array([UNIFORMS], dtype=np.int64))
        self.plain = tuple(self.record)  # the record as ``steps.step_from_python`` takes it

    def ready(self) -> Draws:
        """The record, refilled first when fewer than ``RESERVE`` draws are left."""
        if self.record.pos[0] > UNIFORMS - RESERVE:
            self.record.buf[:] = self.rng.random(UNIFORMS)
            self.record.pos[0] = 0
        return self.record


class Objectives(NamedTuple):
    """The weight vectors (MOEA/D's decomposition, §4.2.1) and what the run has learned of the payoffs."""

    weights: np.ndarray  # (n_weights, k) lambda vectors ([[1.0]] for XCS)
    neighbours: np.ndarray  # (n_weights, T) each weight's neighbourhood, itself included
    lo: np.ndarray  # (k,) the lowest payoff target seen per objective (+inf before the first)
    hi: np.ndarray  # (k,) the highest (-inf before the first)
    z_star: np.ndarray  # (k,) the reference point z*: the best prediction seen per objective


class Situation(NamedTuple):
    """One step of a problem: the observation (genes' alphabet and matching form), the time, the mode,
    the weight whose policy acts, and the return so far with the discount ``gamma^t`` reached."""

    raw: np.ndarray
    x: np.ndarray
    t: int
    explore: bool
    weight: int
    accrued: np.ndarray
    discount: float


class Previous(NamedTuple):
    """An action set waiting to learn: its slots and their uids when formed, the reward that followed
    and the observation it was formed in; ``exists`` is False before the first step of a problem."""

    slots: np.ndarray
    uids: np.ndarray
    reward: np.ndarray
    raw: np.ndarray
    exists: bool
