"""The classifier system of ParetoXCS (thesis chapter 3, MO-XCS): the shared core plus Pareto sets.

:class:`ParetoClassifierSystem` is :class:`~agents.lcs.core.ClassifierSystem` with one weight: covering,
matching, the niche GA, insertion, deletion, subsumption and numerosity are the core's, unchanged. What
chapter 3 adds per classifier lives in a side table keyed by the classifier's ``uid`` (:class:`Rule`),
so the core's arrays keep their meaning:

- ``pop.p[slot]`` is the average immediate reward vector ``cl.R`` (eq 3.2; the GA averages it under
  crossover as XCS averages ``p``), ``pop.eps[slot]`` the error ``cl.eps`` of eq 3.5 in every column
  (the core's subsumption test reads it against ``epsilon_0``), ``pop.fit[slot]`` the fitness in every
  column, ``pop.exp`` the ``n`` of eq 3.2;
- ``Rule.nd``/``Rule.err``/``Rule.cnt`` the history ``cl.H`` of the error control of §3.2.1: every
  non-dominated next-step payoff set ``cl.ND`` observed (eq 3.3), each with its own average error, and
  ``Rule.pred`` the prediction ``cl.P = cl.R + gamma cl.ND`` of eq 3.1 from the most accurate one.

The core's explore/exploit loop runs each step through :meth:`ParetoClassifierSystem.decide`, written
here in Python around the core's compiled covering (``match_set``), subsumption
(``action_set_subsumption``) and GA (``run_ga``): the prediction array of ParetoXCS is a set per action
(eq 3.6), not the core's fitness-weighted vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from agents._pareto import hypervolume, non_dominated
from agents.config import XCSConfig
from agents.lcs.core import ClassifierSystem
from agents.lcs.pareto_sets import same_set, set_distance
from agents.lcs.records import Previous, Situation

HV_MARGIN = 0.1
"""A2's hypervolume reference point lies this share of the payoff range below the lowest payoff seen,
so the boundary vectors of a set still count."""


@dataclass
class Rule:
    """The chapter-3 data of one classifier (see the module docstring)."""

    pred: np.ndarray  # (m, k) cl.P of eq 3.1
    nd: list[np.ndarray] = field(default_factory=list)  # the history cl.H of next-step sets
    err: list[float] = field(default_factory=list)  # each set's average error
    cnt: list[int] = field(default_factory=list)  # each set's number of error updates
    best: int = -1  # index of the most accurate set in the history (-1: empty history)

    def copy(self) -> Rule:
        return Rule(self.pred.copy(), [s.copy() for s in self.nd], list(self.err), list(self.cnt), self.best)


def core_config(config: Any) -> XCSConfig:
    """The core's view of a ``ParetoXCSConfig``: the XCS fields, with the GA's parent selection."""
    names = {f.name for f in fields(XCSConfig)}
    values = {f.name: getattr(config, f.name) for f in fields(config) if f.name in names}
    values["selection"] = config.ga_selection
    return XCSConfig(**values)


class ParetoClassifierSystem(ClassifierSystem):
    """The core with Pareto sets per classifier; see the module docstring. ``config`` is a
    ``ParetoXCSConfig``, kept as ``self.pcfg`` (the core reads its XCS view, :func:`core_config`)."""

    def __init__(self, rep, n_actions, config, rng, weighting):
        self.pcfg = config
        super().__init__(rep, n_actions, core_config(config), rng, weighting)
        self.table: dict[int, Rule] = {}
        self._seen_uid = self.pop.next_uid  # uids below this one have a Rule (or are dead)

    # ------------------------------------------------------------------------------ side table
    def rule(self, slot: int) -> Rule:
        return self.table[int(self.pop.uid[slot])]

    def _fresh(self, slot: int) -> Rule:
        return Rule(self.pop.p[slot][None, :].copy())

    def sync(self, donor: Rule | None = None) -> None:
        """Give every classifier born since the last call a :class:`Rule` (a copy of ``donor``'s history,
        for the GA's children, else an empty one), and forget the classifiers that died."""
        pop = self.pop
        if pop.next_uid != self._seen_uid:
            live = pop.active()
            for slot in live[pop.uid[live] >= self._seen_uid]:
                rule = self._fresh(slot) if donor is None else donor.copy()
                self.table[int(pop.uid[slot])] = rule
                if donor is not None:
                    self.refresh(slot, rule)
            self._seen_uid = pop.next_uid
        if len(self.table) > pop.macro_size():
            alive = set(pop.uid[pop.active()].tolist())
            for uid in [u for u in self.table if u not in alive]:
                del self.table[uid]

    def refresh(self, slot: int, rule: Rule) -> None:
        """``cl.P = cl.R (+) gamma cl.ND`` (eq 3.1) from the history's most accurate set."""
        reward = self.pop.p[slot]
        if rule.best < 0:
            rule.pred = reward[None, :].copy()
        else:
            rule.pred = reward + self.cfg.gamma * rule.nd[rule.best]

    # ------------------------------------------------------------------------------ prediction
    def action_sets(self, idx: np.ndarray) -> dict[int, np.ndarray]:
        """The match set split by action: ``{action: slots}``, actions ascending."""
        actions = self.pop.action[idx]
        return {int(a): idx[actions == a] for a in np.unique(actions)}

    def prediction_sets(self, idx: np.ndarray) -> dict[int, np.ndarray]:
        """``PA(s, a)`` of eq 3.6 for every advocated action: the prediction of the action's most
        accurate classifier. Errors below ``epsilon_0`` count as equal (accuracy 1, as in XCS), and
        among equally accurate classifiers the fitter one wins; experienced classifiers come first."""
        return {a: self.rule(self.most_accurate(slots)).pred for a, slots in self.action_sets(idx).items()}

    def most_accurate(self, slots: np.ndarray) -> int:
        """The slot of eq 3.6's classifier among ``slots`` (see :meth:`prediction_sets`)."""
        pop = self.pop
        err = np.maximum(pop.eps[slots, 0], self.cfg.epsilon_0)
        return int(slots[np.lexsort((-pop.fit[slots, 0], err, pop.exp[slots] == 0))[0]])

    def observed_set(self, idx: np.ndarray) -> np.ndarray | None:
        """``ND(U cl'.P)`` of eq 3.3-3.4 over the high-fitness classifiers of the match set ``idx``: per
        action the experienced classifier of the highest fitness. None when none is experienced."""
        pop, preds = self.pop, []
        for slots in self.action_sets(idx).values():
            slots = slots[pop.exp[slots] > 0]
            if slots.size:
                preds.append(self.rule(int(slots[np.argmax(pop.fit[slots, 0])])).pred)
        if not preds:
            return None
        return non_dominated(np.concatenate(preds))

    def reference(self) -> np.ndarray:
        """A2's hypervolume reference point (see :data:`HV_MARGIN`)."""
        lo = np.where(np.isfinite(self.lo), self.lo, 0.0)
        return lo - HV_MARGIN * self.payoff_range()

    def scores(self, sets: dict[int, np.ndarray]) -> dict[int, float]:
        """A1: the number of non-dominated vectors of ``PA(s, a)``; A2: its hypervolume (§3.2.2)."""
        if self.pcfg.selection == "A1":
            return {a: float(s.shape[0]) for a, s in sets.items()}
        ref = self.reference()
        return {a: hypervolume(s, ref) for a, s in sets.items()}

    def greedy(self, sets: dict[int, np.ndarray], random_ties: bool) -> int:
        """The most promising action by A1 or A2; ties at random (explore) or to the lowest action."""
        scores = self.scores(sets)
        top = max(scores.values())
        tied = [a for a, v in scores.items() if v == top]
        if random_ties and len(tied) > 1:
            return tied[int(self.rng.integers(len(tied)))]
        return tied[0]

    # ------------------------------------------------------------------------------ learning
    def update_pareto_set(self, idx: np.ndarray, reward: np.ndarray, nd: np.ndarray | None) -> None:
        """UPDATE SET of chapter 3 on the action set ``idx``: experience, ``cl.R`` by eq 3.2, then with
        the observed next-step set ``nd`` (eq 3.3) and ``OP = r (+) gamma nd`` (eq 3.4) every history
        set's error and ``cl.eps`` (eq 3.5, Butz & Wilson's MAM rule), the most accurate set, and the
        action-set size and fitness as in XCS."""
        pop, cfg, pcfg = self.pop, self.cfg, self.pcfg
        beta, gamma, tol = cfg.beta, cfg.gamma, pcfg.tolerance
        op = None
        if nd is not None:
            op = reward + gamma * nd
            np.minimum(self.lo, op.min(axis=0), out=self.lo)
            np.maximum(self.hi, op.max(axis=0), out=self.hi)
        span = self.payoff_range()
        set_size = float(pop.num[idx].sum())
        for slot in idx.tolist():
            rule = self.rule(slot)
            pop.exp[slot] += 1
            n = int(pop.exp[slot])
            young = n < 1.0 / beta
            pop.p[slot] += (reward - pop.p[slot]) / n  # eq 3.2: the running mean of the rewards
            r_mean = pop.p[slot]
            if op is not None:
                assert nd is not None
                used = r_mean + gamma * rule.nd[rule.best] if rule.best >= 0 else r_mean[None, :]
                d_used = set_distance(pcfg.distance, used, op, span, tol)
                eps = float(pop.eps[slot, 0])
                pop.eps[slot] = eps + ((d_used - eps) / n if young else beta * (d_used - eps))
                self._record(rule, nd, span)
                for j, past in enumerate(rule.nd):
                    d = set_distance(pcfg.distance, r_mean + gamma * past, op, span, tol)
                    rule.cnt[j] += 1
                    c = rule.cnt[j]
                    rule.err[j] += (d - rule.err[j]) / c if c < 1.0 / beta else beta * (d - rule.err[j])
                rule.best = int(np.argmin(rule.err))  # ties: the older set stays
            asz = float(pop.asz[slot])
            pop.asz[slot] = asz + ((set_size - asz) / n if young else beta * (set_size - asz))
            self.refresh(slot, rule)
        # UPDATE FITNESS (Butz & Wilson): accuracy, relative accuracy within the set, fitness.
        err = pop.eps[idx, 0]
        kappa = np.ones_like(err)
        high = err >= cfg.epsilon_0
        kappa[high] = cfg.alpha * np.array([math.pow(e / cfg.epsilon_0, -cfg.nu) for e in err[high]])
        weighted = kappa * pop.num[idx]
        rel = weighted / weighted.sum()
        fit = pop.fit[idx, 0]
        pop.fit[idx] = (fit + beta * (rel - fit))[:, None]

    def _record(self, rule: Rule, nd: np.ndarray, span: np.ndarray) -> None:
        """Add the observed set to the history unless it is there already (§3.2.1: it joins the history,
        replacing nothing); a full history drops its least accurate set other than the current one."""
        tol = self.pcfg.tolerance
        if any(same_set(past, nd, span, tol) for past in rule.nd):
            return
        limit = self.pcfg.history_size
        if limit is not None and len(rule.nd) >= limit:
            worst = int(np.argmax([e if j != rule.best else -np.inf for j, e in enumerate(rule.err)]))
            del rule.nd[worst], rule.err[worst], rule.cnt[worst]
            if rule.best > worst:
                rule.best -= 1
        rule.nd.append(nd.copy())
        rule.err.append(0.0)  # "initially ... an average error of 0" (§3.2.1); overwritten by its count
        rule.cnt.append(0)

    def learn_pareto(self, learner: Previous, nd: np.ndarray | None) -> None:
        """One explore step's learning on the action set of ``learner``: the update above, action-set
        subsumption if enabled, then the core's GA (children inherit the history of the set's most
        accurate classifier)."""
        idx = self.pop.valid(learner.slots, learner.uids)
        if idx.size == 0:
            return
        self.update_pareto_set(idx, learner.reward, nd)
        if self.cfg.do_action_set_subsumption:
            self.action_set_subsumption(idx)
            self.sync()
            idx = idx[self.pop.num[idx] > 0]
        if idx.size == 0:
            return
        donor = self.rule(self.most_accurate(idx)).copy()
        self.run_ga(idx, learner.raw)
        self.sync(donor)

    # ------------------------------------------------------------------------------ problems
    def decide(self, now: Situation, prev: Previous) -> tuple[int, np.ndarray, np.ndarray]:
        """One step of an explore (covering, eq 3.2-3.5 updates, GA; epsilon-greedy A1/A2 actions) or
        exploit (A1/A2 greedy, no learning) problem, in Python around the core's compiled covering,
        subsumption and GA: the prediction array of ParetoXCS is a set per action (eq 3.6)."""
        idx = self.match_set(now.raw, now.x, cover=now.explore)
        if now.explore:
            self.sync()  # covering's classifiers get a Rule, deleted ones lose theirs
        sets = self.prediction_sets(idx) if idx.size else {}
        if not sets:
            action = int(self.rng.integers(self.n_actions))
        elif now.explore and self.rng.random() < self.pcfg.p_explore:
            action = list(sets)[int(self.rng.integers(len(sets)))]
        else:
            action = self.greedy(sets, random_ties=now.explore)
        a_set = idx[self.pop.action[idx] == action]
        a_uid = self.pop.uid[a_set].copy()
        if now.explore and prev.exists:
            # As in the core: the action set is formed before the previous one learns (and breeds).
            self.learn_pareto(prev, self.observed_set(idx))
        return action, a_set, a_uid

    def learn_last(self, last: Previous) -> None:
        """The last action set learns from the final reward; the next state's set is ``{0}``."""
        self.learn_pareto(last, np.zeros((1, self.k)))
