"""The one classifier-system core: Butz & Wilson's multi-step XCS, over one or more weight vectors.

:class:`ClassifierSystem` is XCS exactly as in "An algorithmic description of XCS" (Butz & Wilson 2001)
when it has one weight and one objective (``agents.XCS``), and MOXCS (thesis §4.2.1) when it has
``n_weights`` weights over ``k`` objectives (``agents.MOXCS``): every classifier then carries its weight
index and vector prediction, error and fitness; the prediction array of each objective is computed per
weight, normalised and scalarised (eq 4.1-4.2); every weight's action set is updated from the same
transition towards its own target; the GA of a weight draws its parents from the classifiers of the
weight and its neighbours.

The procedure names in the docstrings are Butz & Wilson's. The operators run on the records of
:mod:`agents.lcs.records`, in the form :func:`agents.lcs.backend.pick` gives (compiled or Python); every
random number they use comes from ``self.draws``, blocks of ``self.rng``'s, in a fixed order, so a seed
fixes the run on either path.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from agents.lcs import backend, classifiers, ga, kernels, steps, traces
from agents.lcs.conditions import Interval, Ternary
from agents.lcs.population import Population
from agents.lcs.records import Objectives, Previous, Situation, UniformStream, params


class Weighting(NamedTuple):
    """How a classifier system serves its objectives: the weight vectors, one row each, and each
    weight's neighbourhood (itself included); whether the prediction arrays are normalised before they
    are scalarised (MOXCS, eq 4.1) and the errors before the accuracy test (§4.2.1)."""

    weights: np.ndarray
    neighbours: np.ndarray
    normalise: bool = False
    normalise_errors: bool = False

    @classmethod
    def single(cls, k: int) -> Weighting:
        """One weight, ``1 / k`` per objective, its own neighbourhood, raw payoffs (XCS, ParetoXCS)."""
        return cls(np.full((1, k), 1.0 / k), np.zeros((1, 1), dtype=np.int64))


_NO_SET = np.zeros(0, dtype=np.int64)


def _int64(plane: np.ndarray) -> np.ndarray:
    """A condition plane as the operators read it (ternary planes are uint64 bits)."""
    return plane.view(np.int64) if plane.dtype == np.uint64 else plane


class ClassifierSystem:
    """Population, operators and the explore/exploit loop; see the module docstring.

    Args:
        rep: the condition representation of the observation space.
        n_actions: the size of the ``Discrete`` action space.
        config: an ``XCSConfig`` or ``MOXCSConfig``.
        rng: the agent's generator.
        weighting: the weights and normalisation (:class:`Weighting`).
    """

    def __init__(self, rep: Ternary | Interval, n_actions: int, config: Any, rng: np.random.Generator,
                 weighting: Weighting) -> None:  # fmt: skip
        self.rep = rep
        self.n_actions = int(n_actions)
        weights = np.asarray(weighting.weights, dtype=np.float64)
        self.n_weights, self.k = weights.shape
        self.cfg = config
        self.rng = rng
        self.draws = UniformStream(rng)  # the operators' uniform draws, in blocks of ``rng``'s
        self.prm = params(config, self.n_actions, self.k, weighting.normalise, weighting.normalise_errors)
        self.pop = Population(rep.width, rep.dtype, self.k, config.n)
        self.t = 0  # Butz & Wilson's actual time: the number of explore steps so far
        # The payoff range seen in the targets (normalises PA and errors, §4.2.1), and the MOEA/D
        # reference point z* (§4.2.1 step 3): the best prediction seen per objective.
        self.objectives = Objectives(
            weights, np.asarray(weighting.neighbours, dtype=np.int64), np.full(self.k, np.inf),
            np.full(self.k, -np.inf), np.full(self.k, -np.inf),
        )  # fmt: skip
        self._plain = (tuple(rep.record), tuple(self.prm), tuple(self.objectives))
        # the free slots a step may fill: covering every action of every weight, or a GA's children
        self._room = max(self.n_weights * self.n_actions + 1, 2 * self.n_weights + 2)
        self._step = steps.step_from_python  # the form of ``step`` the problem runs (``begin_problem``)
        self._encoded: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self.action_start = 0  # the env's first action (``Discrete.start``); set by the agent

    @property
    def theta_mna(self) -> int:
        """The number of actions covering fills every weight's match set with."""
        return self.prm.theta_mna

    weights = property(lambda self: self.objectives.weights, doc="``(n_weights, k)`` weight vectors.")
    neighbours = property(lambda self: self.objectives.neighbours, doc="Each weight's neighbourhood.")
    lo = property(lambda self: self.objectives.lo, doc="The lowest payoff target seen per objective.")
    hi = property(lambda self: self.objectives.hi, doc="The highest payoff target seen per objective.")
    z_star = property(lambda self: self.objectives.z_star, doc="The MOEA/D reference point z*.")

    # ------------------------------------------------------------------------------ observations
    def encode(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(raw, x)``: the observation as genes' alphabet and in the form matching compares."""
        # The key holds dtype and shape: equal bytes of another dtype or shape are another observation,
        # which ``rep.raw`` must see (and may refuse).
        if isinstance(obs, int):
            key: tuple = ("int", int(obs))
        else:
            array = np.asarray(obs)
            key = (array.dtype.str, array.shape, array.tobytes())
        hit = self._encoded.get(key)
        if hit is None:
            raw = self.rep.raw(obs)
            hit = (raw, self.rep.encode(raw))
            if len(self._encoded) < 1 << 16:
                self._encoded[key] = hit
        return hit

    # ------------------------------------------------------------------------------ scales
    def payoff_range(self) -> np.ndarray:
        """``hi - lo`` of each objective's targets, 1 where none is known yet."""
        return ga.payoff_range(self.lo, self.hi)

    def error_scale(self) -> np.ndarray:
        """What each objective's error is divided by before the accuracy test."""
        return ga.error_scale(self.objectives, self.prm)

    # ------------------------------------------------------------------------------ match set
    def match(self, x: np.ndarray) -> np.ndarray:
        return backend.pick(classifiers.match)(self.pop.record, x, self.rep.record)

    def match_set(self, raw: np.ndarray, x: np.ndarray, cover: bool) -> np.ndarray:
        """GENERATE MATCH SET: the matching slots; with ``cover``, cover until every weight's match set
        advocates ``theta_mna`` actions, one covering classifier at a time, deleting after each."""
        if not cover:
            return self.match(x)
        now = Situation(raw, x, self.t, True, 0, np.zeros(self.k), 1.0)
        while True:
            self.pop.ensure_room(self.n_weights * self.n_actions + 1)
            idx, done = backend.pick(classifiers.match_cover)(
                self.pop.record, self.rep.record, self.prm, self.draws.ready(), now, self.n_weights
            )
            if done:
                return idx

    # ------------------------------------------------------------------------------ prediction
    def prediction_array(self, idx: np.ndarray) -> np.ndarray:
        """``PA[w, a, o]``: fitness-weighted predictions of the match set (NaN: no classifier)."""
        return backend.pick(kernels.prediction_array)(self.pop.record, idx, self.n_weights, self.n_actions)

    def scalarise(self, pa: np.ndarray) -> np.ndarray:
        """``PA_lambda[w, a]``: each objective's array normalised to [0, 1] by the payoff range seen so far
        (when normalising), then scalarised by ``lambda^w``, linearly (eq 4.1) or by the augmented
        Tchebycheff function (``scalarisation="tchebycheff"``): the operators' ``scalarise``."""
        return self._scalarised(pa, self.weights)

    def score(self, vectors: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``scalarise`` of return ``vectors`` (``(n, k)``) under one weight vector (``MOXCS.act``)."""
        return self._scalarised(np.asarray(vectors)[None], np.reshape(weights, (1, self.k)))[0]

    def _scalarised(self, pa: np.ndarray, weights: np.ndarray) -> np.ndarray:
        pa = np.ascontiguousarray(pa, dtype=np.float64)
        w = np.ascontiguousarray(weights, dtype=np.float64)
        prm = self.prm
        return backend.pick(steps.scalarise)(pa, w, self.lo, self.hi, prm.normalise, prm.tchebycheff)

    @staticmethod
    def best(values: np.ndarray) -> np.ndarray:
        """Argmax over the last axis ignoring NaN (no classifier); ties go to the lowest action."""
        return np.where(np.isnan(values), -np.inf, values).argmax(axis=-1)

    # ------------------------------------------------------------------------------ update
    def update_set(self, idx: np.ndarray, targets: np.ndarray) -> None:
        """UPDATE SET (MAM updates of p, eps, as; then UPDATE FITNESS) and, if enabled, action-set
        subsumption."""
        if idx.size == 0:
            return
        np.minimum(self.lo, targets.min(axis=0), out=self.lo)
        np.maximum(self.hi, targets.max(axis=0), out=self.hi)
        backend.pick(kernels.update_set)(self.pop.record, idx, targets, self.error_scale(), self.prm)
        if self.prm.do_action_set_subsumption:
            self.action_set_subsumption(idx)

    def learn_set(self, learner: Previous, targets: np.ndarray, t: int | None = None) -> None:
        """One explore step's learning on the action set of ``learner`` (its members still holding their
        uids): UPDATE SET towards ``targets``, action-set subsumption if enabled, RUN GA; one call. ``t``
        is the time the GA stamps (default: now)."""
        self.pop.ensure_room(2 * self.n_weights + 2)
        rep, prm, obj = self._plain
        self.draws.ready()
        backend.pick(steps.learn_set_from_python)(
            self.pop.plain, rep, prm, self.draws.plain, obj, tuple(learner), targets,
            self.t if t is None else t,
        )  # fmt: skip

    # ------------------------------------------------------------------------------ subsumption
    def could_subsume(self, slot: int) -> bool:
        """COULD SUBSUME: experienced (``exp > theta_sub``) and accurate in every objective."""
        return bool(
            backend.pick(classifiers.could_subsume)(self.pop.record, slot, self.error_scale(), self.prm)
        )

    def does_subsume(self, slot: int, new: classifiers.Newcomer) -> bool:
        """DOES SUBSUME: same action (and weight), could subsume, and more general."""
        new = new._replace(cond_a=_int64(new.cond_a), cond_b=_int64(new.cond_b))
        ok = backend.pick(classifiers.does_subsume)(
            self.pop.record, slot, new, self.error_scale(), self.prm, self.rep.record
        )
        return bool(ok)

    def action_set_subsumption(self, idx: np.ndarray) -> None:
        """DO ACTION SET SUBSUMPTION within each weight's action set."""
        backend.pick(classifiers.as_subsumption)(
            self.pop.record, idx, self.error_scale(), self.prm, self.draws.ready(), self.rep.record
        )

    # ------------------------------------------------------------------------------ GA
    def select_offspring(self, pool: np.ndarray) -> int:
        """SELECT OFFSPRING by roulette wheel on fitness, or by tournament on micro-fitness."""
        return int(backend.pick(ga.select_offspring)(self.pop.record, pool, self.prm, self.draws.ready()))

    def run_ga(self, idx: np.ndarray, raw: np.ndarray) -> None:
        """RUN GA in the action set ``idx`` (of the situation ``raw``), for every weight whose niche's mean
        time since its last GA exceeds ``theta_GA``."""
        if idx.size == 0:
            return
        self.pop.ensure_room(2 * self.n_weights + 2)
        backend.pick(ga.run_ga)(
            self.pop.record, self.rep.record, self.prm, self.draws.ready(), self.objectives, idx, raw, self.t
        )

    def insert(self, new: classifiers.Newcomer) -> None:
        """INSERT IN POPULATION: an identical classifier gains numerosity, else ``new`` is added."""
        self.pop.ensure_room(1)
        new = new._replace(cond_a=_int64(new.cond_a), cond_b=_int64(new.cond_b))
        backend.pick(classifiers.insert)(self.pop.record, new, self.t)

    def delete_from_population(self) -> None:
        """DELETE FROM POPULATION: while above N micro-classifiers, one loses numerosity by roulette on
        the deletion vote."""
        backend.pick(classifiers.delete)(self.pop.record, self.prm, self.draws.ready())

    # ------------------------------------------------------------------------------ problems
    def run_problem(
        self, env: Any, explore: bool, weight: int, seed: int | None = None
    ) -> tuple[int, np.ndarray]:
        """One problem (episode): explore (learning: covering, updates, GA) or exploit (greedy for the
        weight ``weight``, no learning). Returns the steps taken and the discounted return vector.

        Everything between two env steps is :meth:`decide`; the last action set of an explore problem
        learns from the final reward in :meth:`learn_last`. With ``trace_lambda > 0`` an explore problem
        learns from lambda-returns at its end instead (:mod:`agents.lcs.traces`)."""
        if explore and getattr(self.cfg, "trace_lambda", 0.0) > 0.0:
            return traces.run_traced_problem(self, env, weight, seed)
        self.begin_problem()
        gamma = self.prm.gamma
        obs, _ = env.reset(seed=seed)
        prev = Previous(_NO_SET, _NO_SET, np.zeros(self.k), _NO_SET, False)
        ret, discount, steps_taken = np.zeros(self.k), 1.0, 0
        while True:
            raw, x = self.encode(obs)
            action, a_set, a_uid = self.decide(
                Situation(raw, x, self.t, explore, weight, ret, discount), prev
            )
            obs, reward, terminated, truncated, _ = env.step(int(action) + self.action_start)
            r = self.reward_vector(reward)
            steps_taken += 1
            ret = ret + discount * r
            discount *= gamma
            prev = Previous(a_set, a_uid, r, raw, True)
            if explore:
                if terminated:
                    self.learn_last(prev)
                self.t += 1
            if terminated or truncated:
                return steps_taken, ret

    def begin_problem(self) -> None:
        """Fix the path the next problem runs on: the compiled one once its helper has finished."""
        backend.refresh()
        self._step = backend.pick(steps.step_from_python)

    def decide(self, now: Situation, prev: Previous) -> tuple[int, np.ndarray, np.ndarray]:
        """The action for the situation ``now``, its action set and their uids; when exploring, the
        previous action set learns first (``steps.step``, one call)."""
        rep, prm, obj = self._plain
        while True:
            self.pop.ensure_room(self._room)
            self.draws.ready()
            action, a_set, a_uid, done = self._step(
                self.pop.plain, rep, prm, self.draws.plain, obj, tuple(prev), tuple(now)
            )
            if done:
                return action, a_set, a_uid

    def learn_last(self, last: Previous) -> None:
        """The last action set of an explore problem learns from the final reward, for every weight."""
        self.learn_set(last, np.tile(last.reward, (self.n_weights, 1)))

    def reward_vector(self, reward: Any) -> np.ndarray:
        r = np.asarray(reward, dtype=np.float64).reshape(-1)
        if r.size != self.k:
            raise ValueError(
                f"expected a reward with {self.k} objective(s), got {reward!r}"
                + (" (wrap the env in mo_gymnasium.wrappers.LinearReward for XCS)" if self.k == 1 else "")
            )
        return r
