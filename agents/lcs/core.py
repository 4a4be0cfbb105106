"""The one classifier-system core: Butz & Wilson's multi-step XCS, over one or more weight vectors.

:class:`ClassifierSystem` is XCS exactly as in "An algorithmic description of XCS" (Butz & Wilson 2001)
when it has one weight and one objective (``agents.XCS``), and MOXCS (thesis §4.2.1) when it has
``n_weights`` weights over ``k`` objectives (``agents.MOXCS``): every classifier then carries its weight
index and vector prediction, error and fitness; the prediction array of each objective is computed per
weight, normalised and scalarised (eq 4.1-4.2); every weight's action set is updated from the same
transition towards its own target; the GA of a weight draws its parents from the classifiers of the
weight and its neighbours.

The procedure names in the docstrings are Butz & Wilson's. All random numbers come from ``self.rng``
in a fixed order, so a seed fixes the run on either kernel path (``agents.lcs.backend``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.lcs import kernels
from agents.lcs.conditions import Interval, Ternary
from agents.lcs.population import Population


def two_point_crossover(g0: np.ndarray, g1: np.ndarray, x: int, y: int) -> tuple[np.ndarray, np.ndarray]:
    """APPLY CROSSOVER (two-point): the genes from ``min(x, y)`` up to ``max(x, y)`` (exclusive) swap."""
    if x > y:
        x, y = y, x
    c0, c1 = g0.copy(), g1.copy()
    c0[x:y], c1[x:y] = g1[x:y], g0[x:y]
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
        self.normalise = bool(normalise)
        self.normalise_errors = bool(normalise_errors)
        self.theta_mna = min(self.n_actions, config.theta_mna or self.n_actions)
        self.pop = Population(rep.width, rep.dtype, self.k, config.n)
        self.t = 0  # Butz & Wilson's actual time: the number of explore steps so far
        # Payoff range of each objective seen in the targets: normalises PA and errors (§4.2.1).
        self.lo = np.full(self.k, np.inf)
        self.hi = np.full(self.k, -np.inf)
        # The MOEA/D reference point z* (§4.2.1 step 3): the best prediction seen per objective.
        self.z_star = np.full(self.k, -np.inf)
        self._encoded: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    # ------------------------------------------------------------------------------ observations
    def encode(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(raw, x)``: the observation as genes' alphabet and in the form matching compares."""
        key = np.asarray(obs).tobytes() if not isinstance(obs, int) else int(obs).to_bytes(8, "little")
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

    # ------------------------------------------------------------------------------ match set
    def match(self, x: np.ndarray) -> np.ndarray:
        pop = self.pop
        return self.rep.match(pop.cond_a, pop.cond_b, pop.num, x)

    def match_set(self, raw: np.ndarray, x: np.ndarray, cover: bool) -> np.ndarray:
        """GENERATE MATCH SET: the matching slots; with ``cover``, cover until every weight's match set
        advocates ``theta_mna`` actions, one covering classifier at a time, deleting after each."""
        idx = self.match(x)
        if not cover:
            return idx
        pop = self.pop
        while True:
            present = np.zeros((self.n_weights, self.n_actions), dtype=bool)
            present[pop.weight[idx], pop.action[idx]] = True
            short = np.flatnonzero(present.sum(axis=1) < self.theta_mna)
            if short.size == 0:
                return idx
            w = int(short[0])
            missing = np.flatnonzero(~present[w])
            action = int(missing[self.rng.integers(missing.size)])
            self.cover(raw, action, w)
            self.delete_from_population()
            idx = self.match(x)

    def cover(self, raw: np.ndarray, action: int, weight: int) -> int:
        """GENERATE COVERING CLASSIFIER for ``raw`` with ``action`` (and ``weight``), added to [P]."""
        cfg = self.cfg
        a, b = self.rep.cover(self.rng, raw, cfg.p_hash, cfg.s_0)
        k = self.k
        return self.pop.add(
            a, b, action, weight,
            np.full(k, cfg.p_i), np.full(k, cfg.epsilon_i), np.full(k, cfg.f_i), ts=self.t,
        )  # fmt: skip

    # ------------------------------------------------------------------------------ prediction
    def prediction_array(self, idx: np.ndarray) -> np.ndarray:
        """``PA[w, a, o]``: fitness-weighted predictions of the match set (NaN: no classifier)."""
        pop = self.pop
        return kernels.prediction_array(
            idx, pop.action, pop.weight, pop.p, pop.fit, self.n_weights, self.n_actions
        )

    def scalarise(self, pa: np.ndarray) -> np.ndarray:
        """``PA_lambda[w, a]`` (eq 4.1): each objective's array normalised to [0, 1] by the payoff range
        seen so far (when ``normalise``), then weighted by ``lambda^w``."""
        if self.normalise:
            lo = np.where(np.isfinite(self.lo), self.lo, 0.0)
            pa = (pa - lo) / self.payoff_range()
        out = self.weights[:, 0][:, None] * pa[:, :, 0]
        for o in range(1, self.k):
            out = out + self.weights[:, o][:, None] * pa[:, :, o]
        return out

    @staticmethod
    def best(values: np.ndarray) -> np.ndarray:
        """Argmax over the last axis ignoring NaN (no classifier); ties go to the lowest action."""
        return np.where(np.isnan(values), -np.inf, values).argmax(axis=-1)

    def targets(self, reward: np.ndarray, pa_next: np.ndarray | None) -> np.ndarray:
        """``P[w] = r + gamma * PA_w[a*_w]`` with ``a*_w`` the action of eq 4.2; ``r`` at the end."""
        out = np.tile(reward, (self.n_weights, 1))
        if pa_next is not None:
            a_star = self.best(self.scalarise(pa_next))
            nxt = pa_next[np.arange(self.n_weights), a_star]
            out = out + self.cfg.gamma * np.where(np.isnan(nxt), 0.0, nxt)
        return out

    # ------------------------------------------------------------------------------ update
    def update_set(self, idx: np.ndarray, targets: np.ndarray) -> None:
        """UPDATE SET (MAM updates of p, eps, as; then UPDATE FITNESS) and, if enabled, action-set
        subsumption."""
        if idx.size == 0:
            return
        self.lo = np.minimum(self.lo, targets.min(axis=0))
        self.hi = np.maximum(self.hi, targets.max(axis=0))
        pop, cfg = self.pop, self.cfg
        kernels.update_set(
            idx, targets, pop.weight, pop.num, pop.exp, pop.p, pop.eps, pop.asz, pop.fit,
            self.error_scale(), cfg.beta, cfg.alpha, cfg.epsilon_0, cfg.nu,
        )  # fmt: skip
        if cfg.do_action_set_subsumption:
            self.action_set_subsumption(idx)

    # ------------------------------------------------------------------------------ subsumption
    def could_subsume(self, slot: int) -> bool:
        """COULD SUBSUME: experienced (``exp > theta_sub``) and accurate in every objective."""
        pop = self.pop
        if pop.exp[slot] <= self.cfg.theta_sub:
            return False
        return bool(np.all(pop.eps[slot] / self.error_scale() < self.cfg.epsilon_0))

    def does_subsume(self, slot: int, cond_a, cond_b, action: int, weight: int) -> bool:
        """DOES SUBSUME: same action (and weight), could subsume, and more general."""
        pop = self.pop
        return (
            int(pop.action[slot]) == action
            and int(pop.weight[slot]) == weight
            and self.could_subsume(slot)
            and self.rep.is_more_general(pop.cond_a[slot], pop.cond_b[slot], cond_a, cond_b)
        )

    def action_set_subsumption(self, idx: np.ndarray) -> None:
        """DO ACTION SET SUBSUMPTION within each weight's action set."""
        pop = self.pop
        for w in np.unique(pop.weight[idx]):
            niche = idx[pop.weight[idx] == w]
            best, best_gen = -1, -np.inf
            for slot in niche:
                if not self.could_subsume(int(slot)):
                    continue
                gen = self.rep.generality(pop.cond_a[slot], pop.cond_b[slot])
                if best < 0 or gen > best_gen or (gen == best_gen and self.rng.random() < 0.5):
                    best, best_gen = int(slot), gen
            if best < 0:
                continue
            for slot in niche:
                slot = int(slot)
                if (
                    slot != best
                    and pop.num[slot] > 0
                    and self.rep.is_more_general(
                        pop.cond_a[best], pop.cond_b[best], pop.cond_a[slot], pop.cond_b[slot]
                    )
                ):
                    pop.num[best] += pop.num[slot]
                    pop.remove(slot)

    # ------------------------------------------------------------------------------ GA
    def select_offspring(self, pool: np.ndarray) -> int:
        """SELECT OFFSPRING by roulette wheel on fitness, or by tournament on micro-fitness."""
        pop = self.pop
        fit = pop.fit[pool, 0]
        for o in range(1, self.k):
            fit = fit + pop.fit[pool, o]
        fit = fit / self.k
        if self.cfg.selection == "roulette":
            acc = np.cumsum(fit)
            j = int(np.searchsorted(acc, self.rng.random() * acc[-1], side="right"))
            return int(pool[min(j, pool.size - 1)])
        # Tournament (Butz, Sastry & Goldberg 2003): each micro-classifier enters with probability tau;
        # the entrant with the highest micro-fitness wins.
        num = pop.num[pool]
        enter_p = 1.0 - (1.0 - self.cfg.tau) ** num
        micro = fit / num
        while True:
            entered = self.rng.random(pool.size) < enter_p
            if entered.any():
                return int(pool[np.flatnonzero(entered)[np.argmax(micro[entered])]])

    def run_ga(self, idx: np.ndarray, raw: np.ndarray) -> None:
        """RUN GA in the action set ``idx`` (of the situation ``raw``), for every weight whose niche's mean
        time since its last GA exceeds ``theta_GA``."""
        if idx.size == 0:
            return
        pop, cfg = self.pop, self.cfg
        idx = idx[pop.num[idx] > 0]  # action-set subsumption may have just removed some
        uids = pop.uid[idx].copy()
        for w in np.unique(pop.weight[idx]):
            w = int(w)
            # The GA of an earlier weight may have deleted members of this set: keep the living ones.
            keep = pop.uid[idx] == uids
            idx, uids = idx[keep], uids[keep]
            weights_in = pop.weight[idx]
            niche = idx[weights_in == w]
            if niche.size == 0:
                continue
            n = pop.num[niche]
            if self.t - int(np.dot(pop.ts[niche], n)) / int(n.sum()) <= cfg.theta_ga:
                continue
            pop.ts[niche] = self.t
            pool = idx[np.isin(weights_in, self.neighbours[w])]
            self._reproduce(pool, raw, w)

    def _reproduce(self, pool: np.ndarray, raw: np.ndarray, weight: int) -> None:
        pop, cfg, rep = self.pop, self.cfg, self.rep
        parents = (self.select_offspring(pool), self.select_offspring(pool))
        parent_uid = [int(pop.uid[s]) for s in parents]
        genes = [rep.genes(pop.cond_a[s], pop.cond_b[s]) for s in parents]
        actions = [int(pop.action[s]) for s in parents]
        p = [pop.p[s].copy() for s in parents]
        eps = [pop.eps[s].copy() for s in parents]
        fit = [pop.fit[s].copy() for s in parents]
        asz = [float(pop.asz[s]) for s in parents]
        if self.rng.random() < cfg.chi:
            # APPLY CROSSOVER: two-point, over the genes (bits, or the bounds l_0, u_0, l_1, ...).
            x = int(self.rng.random() * (rep.n_genes + 1))
            y = int(self.rng.random() * (rep.n_genes + 1))
            g0, g1 = two_point_crossover(genes[0], genes[1], x, y)
            genes = [rep.repair(g0), rep.repair(g1)]
            p = [(p[0] + p[1]) / 2] * 2
            eps = [(eps[0] + eps[1]) / 2] * 2
            fit = [(fit[0] + fit[1]) / 2] * 2
        children = []
        for c in range(2):
            child_fit = fit[c] * 0.1
            child_genes = rep.mutate(self.rng, genes[c], raw, cfg.mu, cfg.s_0)
            action = actions[c]
            if self.n_actions > 1 and self.rng.random() < cfg.mu:
                other = int(self.rng.integers(self.n_actions - 1))
                action = other if other < action else other + 1
            a, b = rep.from_genes(child_genes)
            absorbed = False
            if cfg.do_ga_subsumption:
                for s, uid in zip(parents, parent_uid, strict=True):
                    if pop.uid[s] == uid and self.does_subsume(s, a, b, action, weight):
                        pop.num[s] += 1
                        absorbed = True
                        break
            if not absorbed:
                self.insert(a, b, action, weight, p[c], eps[c], child_fit, asz[c])
            children.append(p[c])
            self.delete_from_population()
        if getattr(cfg, "neighbour_update", False):
            self._neighbour_update(pool, children)

    def _neighbour_update(self, pool: np.ndarray, children: list[np.ndarray]) -> None:
        """§4.2.1 steps (3)-(4): raise the reference point ``z*`` to the children's predictions, then give
        each neighbour ``l`` in [T] a child's prediction vector when it is nearer to ``z*`` in the
        Tchebycheff metric ``g(p | lambda_l, z*) = max_o lambda_lo |z*_o - p_o| / range_o``."""
        pop = self.pop
        for child in children:
            self.z_star = np.maximum(self.z_star, child)
        span = self.payoff_range()
        for slot in pool:
            if pop.num[slot] == 0:
                continue
            lam = self.weights[pop.weight[slot]]
            current = np.max(lam * np.abs(self.z_star - pop.p[slot]) / span)
            for child in children:
                if np.max(lam * np.abs(self.z_star - child) / span) < current:
                    pop.p[slot] = child
                    current = np.max(lam * np.abs(self.z_star - child) / span)

    def insert(self, a, b, action, weight, p, eps, fit, asz) -> None:
        """INSERT IN POPULATION: an identical classifier gains numerosity, else the child is added."""
        pop = self.pop
        same = pop.identical(a, b, action, weight)
        if same >= 0:
            pop.num[same] += 1
        else:
            pop.add(a, b, action, weight, p, eps, fit, ts=self.t, asz=asz)

    def delete_from_population(self) -> None:
        """DELETE FROM POPULATION: while above N micro-classifiers, one loses numerosity by roulette on
        the deletion vote."""
        pop, cfg = self.pop, self.cfg
        if pop.micro_size() <= cfg.n:
            return
        slot = kernels.deletion_slot(
            pop.num, pop.asz, pop.exp, pop.fit, cfg.theta_del, cfg.delta, self.rng.random()
        )
        if pop.num[slot] > 1:
            pop.num[slot] -= 1
        else:
            pop.remove(slot)

    # ------------------------------------------------------------------------------ problems
    def run_problem(
        self, env: Any, explore: bool, weight: int, seed: int | None = None
    ) -> tuple[int, np.ndarray]:
        """One problem (episode): explore (learning: covering, updates, GA) or exploit (greedy for the
        weight ``weight``, no learning). Returns the steps taken and the discounted return vector."""
        cfg, pop = self.cfg, self.pop
        obs, _ = env.reset(seed=seed)
        previous: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        ret = np.zeros(self.k)
        discount = 1.0
        steps = 0
        while True:
            raw, x = self.encode(obs)
            idx = self.match_set(raw, x, cover=explore)
            pa = self.prediction_array(idx)
            action = self.select_action(pa, explore, weight)
            a_set = idx[pop.action[idx] == action]
            a_uid = pop.uid[a_set].copy()
            obs, reward, terminated, truncated, _ = env.step(action)
            r = self.reward_vector(reward)
            steps += 1
            ret = ret + discount * r
            discount *= cfg.gamma
            if explore:
                if previous is not None:
                    p_set, p_uid, p_reward, p_raw = previous
                    p_set = pop.valid(p_set, p_uid)
                    self.update_set(p_set, self.targets(p_reward, pa))
                    self.run_ga(p_set, p_raw)
                if terminated:
                    a_set = pop.valid(a_set, a_uid)
                    self.update_set(a_set, self.targets(r, None))
                    self.run_ga(a_set, raw)
                self.t += 1
            if terminated or truncated:
                return steps, ret
            previous = (a_set, a_uid, r, raw)

    def reward_vector(self, reward: Any) -> np.ndarray:
        r = np.asarray(reward, dtype=np.float64).reshape(-1)
        if r.size != self.k:
            raise ValueError(
                f"expected a reward with {self.k} objective(s), got {reward!r}"
                + (" (wrap the env in mo_gymnasium.wrappers.LinearReward for XCS)" if self.k == 1 else "")
            )
        return r

    def select_action(self, pa: np.ndarray, explore: bool, weight: int) -> int:
        """SELECT ACTION: in explore problems a random advocated action with probability ``p_explr``,
        else the best of the weight's scalarised prediction array."""
        present = ~np.isnan(pa[:, :, 0]).all(axis=0)
        if not present.any():
            return int(self.rng.integers(self.n_actions))
        if explore and self.rng.random() < self.cfg.p_explore:
            choices = np.flatnonzero(present)
            return int(choices[self.rng.integers(choices.size)])
        return int(self.best(self.scalarise(pa)[weight]))
