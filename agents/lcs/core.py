"""The one classifier-system core: Butz & Wilson's multi-step XCS, over one or more weight vectors.

:class:`ClassifierSystem` is XCS exactly as in "An algorithmic description of XCS" (Butz & Wilson 2001)
when it has one weight and one objective (``agents.XCS``), and MOXCS (thesis §4.2.1) when it has
``n_weights`` weights over ``k`` objectives (``agents.MOXCS``): every classifier then carries its weight
index and vector prediction, error and fitness; the prediction array of each objective is computed per
weight, normalised and scalarised (eq 4.1-4.2); every weight's action set is updated from the same
transition towards its own target; the GA of a weight draws its parents from the classifiers of the
weight and its neighbours.

The procedure names in the docstrings are Butz & Wilson's. All random numbers come from ``self.rng``
(the operators' through blocks of uniform draws, ``steps.UniformStream``)
in a fixed order, so a seed fixes the run on either kernel path (``agents.lcs.backend``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.lcs import backend, kernels, steps
from agents.lcs.conditions import Interval, Ternary
from agents.lcs.population import Population


def two_point_crossover(g0: np.ndarray, g1: np.ndarray, x: int, y: int) -> tuple[np.ndarray, np.ndarray]:
    """APPLY CROSSOVER (two-point): the genes from ``min(x, y)`` up to ``max(x, y)`` (exclusive) swap."""
    c0, c1 = np.array(g0, dtype=np.int64), np.array(g1, dtype=np.int64)
    steps.PYTHON.crossover(c0, c1, int(x), int(y))
    return c0, c1


class ClassifierSystem:
    """Population, operators and the explore/exploit loop; see the module docstring.

    Args:
        rep: the condition representation of the observation space.
        n_actions: the size of the ``Discrete`` action space.
        weights: ``(n_weights, k)`` weight vectors (``[[1.0]]`` for XCS).
        neighbours: ``(n_weights, T)`` indices of each weight's neighbourhood, itself included.
        config: an ``XCSConfig`` or ``MOXCSConfig``.
        rng: the agent's generator.
        normalise: normalise the prediction arrays before scalarising (MOXCS, eq 4.1) and the errors
            before the accuracy test (§4.2.1); XCS uses raw payoffs.
    """

    def __init__(
        self,
        rep: Ternary | Interval,
        n_actions: int,
        weights: np.ndarray,
        neighbours: np.ndarray,
        config: Any,
        rng: np.random.Generator,
        normalise: bool,
        normalise_errors: bool,
    ) -> None:
        self.rep = rep
        self.n_actions = int(n_actions)
        self.weights = np.asarray(weights, dtype=np.float64)
        self.neighbours = np.asarray(neighbours, dtype=np.int64)
        self.n_weights, self.k = self.weights.shape
        self.cfg = config
        self.rng = rng
        self.stream = steps.UniformStream()  # the operators' uniform draws, in blocks of ``rng``'s
        self.normalise = bool(normalise)
        self.normalise_errors = bool(normalise_errors)
        self.theta_mna = min(self.n_actions, config.theta_mna or self.n_actions)
        self.pop = Population(rep.width, rep.dtype, self.k, config.n)
        self._prm = steps.params(config, self.theta_mna, normalise_errors)
        self.t = 0  # Butz & Wilson's actual time: the number of explore steps so far
        # Payoff range of each objective seen in the targets: normalises PA and errors (§4.2.1).
        self.lo = np.full(self.k, np.inf)
        self.hi = np.full(self.k, -np.inf)
        # The MOEA/D reference point z* (§4.2.1 step 3): the best prediction seen per objective.
        self.z_star = np.full(self.k, -np.inf)
        self._encoded: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self.action_start = 0  # the env's first action (``Discrete.start``); set by the agent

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
        span = self.hi - self.lo
        return np.where(np.isfinite(span) & (span > 0), span, 1.0)

    def error_scale(self) -> np.ndarray:
        return self.payoff_range() if self.normalise_errors else np.ones(self.k)

    # ------------------------------------------------------------------------------ kernels
    def ops(self) -> Any:
        """The sequential operators in use: compiled (numba path, a real ``np.random.Generator``) or the
        Python twin (numpy path, or a scripted generator in the operator tests)."""
        if backend.numba_enabled() and isinstance(self.rng, np.random.Generator):
            return steps.COMPILED
        return steps.PYTHON

    def draws(self) -> Any:
        """The uniform draws the operators read: the generator's current block (refilled when low) as
        the compiled path reads it or as the Python one does; a scripted generator is read directly."""
        if not isinstance(self.rng, np.random.Generator):
            return self.rng
        self.stream.refill(self.rng)
        return self.stream.view() if self.ops() is steps.COMPILED else self.stream

    def _rep(self) -> tuple[Any, ...]:
        return self.rep.kernel_rep()

    def _x(self, x: np.ndarray) -> np.ndarray:
        return x.view(np.int64) if x.dtype == np.uint64 else x

    def _scales(self) -> tuple[np.ndarray, np.ndarray]:
        return self.payoff_range(), self.error_scale()

    # ------------------------------------------------------------------------------ match set
    def match(self, x: np.ndarray) -> np.ndarray:
        pop = self.pop
        return self.rep.match(pop.cond_a, pop.cond_b, pop.num, x)

    def match_set(self, raw: np.ndarray, x: np.ndarray, cover: bool) -> np.ndarray:
        """GENERATE MATCH SET: the matching slots; with ``cover``, cover until every weight's match set
        advocates ``theta_mna`` actions, one covering classifier at a time, deleting after each."""
        if not cover:
            return self.match(x)
        ops, rep, xv = self.ops(), self._rep(), self._x(x)
        while True:
            self.pop.ensure_room(self.n_weights * self.n_actions + 1)
            idx, done = ops.match_cover(
                self.pop.kernel_view(), raw, xv, self.t, self.n_weights, self.n_actions, self._prm,
                self.draws(), rep,
            )  # fmt: skip
            if done:
                return idx

    # ------------------------------------------------------------------------------ prediction
    def prediction_array(self, idx: np.ndarray) -> np.ndarray:
        """``PA[w, a, o]``: fitness-weighted predictions of the match set (NaN: no classifier)."""
        pop = self.pop
        return kernels.prediction_array(
            idx, pop.action, pop.weight, pop.p, pop.fit, self.n_weights, self.n_actions
        )

    def scalarise(self, pa: np.ndarray) -> np.ndarray:
        """``PA_lambda[w, a]``: each objective's array normalised to [0, 1] by the payoff range seen so far
        (when ``normalise``), then scalarised by ``lambda^w``, linearly (eq 4.1) or by the augmented
        Tchebycheff function (``scalarisation="tchebycheff"``): the operators' ``scalarise``."""
        return self._scalarised(pa, self.weights)

    def score(self, vectors: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """``scalarise`` of return ``vectors`` (``(n, k)``) under one weight vector (``MOXCS.act``)."""
        return self._scalarised(np.asarray(vectors)[None], np.reshape(weights, (1, self.k)))[0]

    def _scalarised(self, pa: np.ndarray, weights: np.ndarray) -> np.ndarray:
        pa = np.ascontiguousarray(pa, dtype=np.float64)
        w = np.ascontiguousarray(weights, dtype=np.float64)
        tcheby = bool(self._prm[steps.TCHEBY] > 0.0)
        return self.ops().scalarise(pa, w, self.lo, self.hi, self.normalise, tcheby)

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
        pop, cfg = self.pop, self.cfg
        kernels.update_set(
            idx, targets, pop.weight, pop.num, pop.exp, pop.p, pop.eps, pop.asz, pop.fit,
            self.error_scale(), cfg.beta, cfg.alpha, cfg.epsilon_0, cfg.nu,
        )  # fmt: skip
        if cfg.do_action_set_subsumption:
            self.action_set_subsumption(idx)

    def learn_set(self, idx: np.ndarray, uids: np.ndarray, targets: np.ndarray, raw: np.ndarray) -> None:
        """One explore step's learning on the action set ``idx`` (its members still holding ``uids``):
        UPDATE SET towards ``targets``, action-set subsumption if enabled, RUN GA; in one kernel call."""
        self.pop.ensure_room(2 * self.n_weights + 2)
        self.ops().learn_set(
            self.pop.kernel_view(), idx, uids, targets, raw, self.t, self._prm, self.draws(), self._rep(),
            self.n_actions, self.weights, self.neighbours, self.lo, self.hi, self.z_star,
        )  # fmt: skip

    # ------------------------------------------------------------------------------ subsumption
    def could_subsume(self, slot: int) -> bool:
        """COULD SUBSUME: experienced (``exp > theta_sub``) and accurate in every objective."""
        return bool(self.ops().could_subsume(self.pop.kernel_view(), slot, self.error_scale(), self._prm))

    def does_subsume(self, slot: int, cond_a, cond_b, action: int, weight: int) -> bool:
        """DOES SUBSUME: same action (and weight), could subsume, and more general."""
        a, b, scale = self._x(cond_a), self._x(cond_b), self.error_scale()
        ops, view = self.ops(), self.pop.kernel_view()
        return bool(ops.does_subsume(view, slot, a, b, action, weight, scale, self._prm, self._rep()))

    def action_set_subsumption(self, idx: np.ndarray) -> None:
        """DO ACTION SET SUBSUMPTION within each weight's action set."""
        self.ops().as_subsumption(
            self.pop.kernel_view(), idx, self.error_scale(), self._prm, self.draws(), self._rep()
        )

    # ------------------------------------------------------------------------------ GA
    def select_offspring(self, pool: np.ndarray) -> int:
        """SELECT OFFSPRING by roulette wheel on fitness, or by tournament on micro-fitness."""
        return int(self.ops().select_offspring(self.pop.kernel_view(), pool, self._prm, self.draws()))

    def run_ga(self, idx: np.ndarray, raw: np.ndarray) -> None:
        """RUN GA in the action set ``idx`` (of the situation ``raw``), for every weight whose niche's mean
        time since its last GA exceeds ``theta_GA``."""
        if idx.size == 0:
            return
        self.pop.ensure_room(2 * self.n_weights + 2)
        span, scale = self._scales()
        self.ops().run_ga(
            self.pop.kernel_view(), idx, raw, self.t, self._prm, self.draws(), self._rep(), self.n_actions,
            self.weights, self.neighbours, self.z_star, span, scale,
        )  # fmt: skip

    def insert(self, a, b, action, weight, p, eps, fit, asz) -> None:
        """INSERT IN POPULATION: an identical classifier gains numerosity, else the child is added."""
        self.pop.ensure_room(1)
        self.ops().insert(
            self.pop.kernel_view(), self._x(a), self._x(b), action, weight, np.asarray(p, dtype=float),
            np.asarray(eps, dtype=float), np.asarray(fit, dtype=float), float(asz), self.t,
        )  # fmt: skip

    def delete_from_population(self) -> None:
        """DELETE FROM POPULATION: while above N micro-classifiers, one loses numerosity by roulette on
        the deletion vote."""
        self.ops().delete(self.pop.kernel_view(), self._prm, self.draws())

    # ------------------------------------------------------------------------------ problems
    def run_problem(
        self, env: Any, explore: bool, weight: int, seed: int | None = None
    ) -> tuple[int, np.ndarray]:
        """One problem (episode): explore (learning: covering, updates, GA) or exploit (greedy for the
        weight ``weight``, no learning). Returns the steps taken and the discounted return vector.

        Everything between two env steps is one kernel call (``steps.step``); the last action set of an
        explore problem learns from the final reward in a second one (``learn_set``)."""
        cfg, pop = self.cfg, self.pop
        backend.refresh()  # a problem runs on one path: the compiled one once its helper has finished
        ops, rep, prm = self.ops(), self._rep(), self._prm
        room = max(self.n_weights * self.n_actions + 1, 2 * self.n_weights + 2)
        gamma, p_explore, normalise = float(cfg.gamma), float(cfg.p_explore), self.normalise
        obs, _ = env.reset(seed=seed)
        empty = np.zeros(0, dtype=np.int64)
        p_set, p_uid, p_reward, p_raw, has_prev = empty, empty, np.zeros(self.k), empty, False
        ret = np.zeros(self.k)
        discount = 1.0
        steps_taken = 0
        while True:
            raw, x = self.encode(obs)
            xv = self._x(x)
            while True:
                pop.ensure_room(room)
                action, a_set, a_uid, done = ops.step(
                    pop.kernel_view(), rep, prm, self.draws(), raw, xv, self.t, explore, weight, p_explore,
                    gamma, normalise, self.n_actions, self.weights, self.neighbours, self.lo, self.hi,
                    self.z_star, p_set, p_uid, p_reward, p_raw, has_prev, ret, discount,
                )  # fmt: skip
                if done:
                    break
            obs, reward, terminated, truncated, _ = env.step(int(action) + self.action_start)
            r = self.reward_vector(reward)
            steps_taken += 1
            ret = ret + discount * r
            discount *= gamma
            if explore:
                if terminated:
                    self.learn_set(a_set, a_uid, np.tile(r, (self.n_weights, 1)), raw)
                self.t += 1
            if terminated or truncated:
                return steps_taken, ret
            p_set, p_uid, p_reward, p_raw, has_prev = a_set, a_uid, r, raw, True

    def reward_vector(self, reward: Any) -> np.ndarray:
        r = np.asarray(reward, dtype=np.float64).reshape(-1)
        if r.size != self.k:
            raise ValueError(
                f"expected a reward with {self.k} objective(s), got {reward!r}"
                + (" (wrap the env in mo_gymnasium.wrappers.LinearReward for XCS)" if self.k == 1 else "")
            )
        return r
