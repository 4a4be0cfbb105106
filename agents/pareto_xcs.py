"""ParetoXCS: the thesis' MO-XCS, XCS with Pareto sets of payoff vectors (thesis chapter 3, §3.2).

A thin layer over :mod:`agents.lcs`: the core's covering, matching, GA, deletion, subsumption and
numerosity, with the chapter-3 data per classifier in a side table (``agents.lcs.pareto_core``):

- eq 3.2  ``cl.R <- cl.R + (r - cl.R) / n``: the average immediate reward vector;
- eq 3.3  ``cl.ND <- ND(U cl'.P)`` over the high-fitness classifiers ``cl'`` of the next match set
  (per action, the one of the highest fitness), kept in a history ``cl.H`` of such sets, each with its
  own average error (the error control of §3.2.1);
- eq 3.1  ``cl.P = cl.R (+) gamma cl.ND`` with the history's most accurate set;
- eq 3.4  ``cl.OP = r (+) gamma ND(U cl'.P)``, the observed prediction;
- eq 3.5  ``cl.eps <- cl.eps + beta (||cl.P, cl.OP|| - cl.eps)`` with the set distance of
  ``config.distance`` (:mod:`agents.lcs.pareto_sets` states the four definitions);
- eq 3.6  ``PA(s, a)``: the prediction of the action's most accurate classifier; the most promising
  action by A1 (most non-dominated vectors) or A2 (largest hypervolume), epsilon-greedy when exploring;
- §3.2.3  the front is built afterwards by weighted tracing: ``act(obs, weights)`` takes the action whose
  ``PA(s, a)`` holds the vector best for ``weights``; ``predict_front`` and ``track`` serve any point.

See ``docs/agents/pareto_xcs.md``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents import _loading as loading
from agents._checks import check_weights, preference
from agents._pareto import non_dominated
from agents.config import ParetoXCSConfig
from agents.history import History
from agents.lcs.agent import VectorLCSAgent
from agents.lcs.core import Weighting
from agents.lcs.pareto_core import ParetoClassifierSystem, Rule
from agents.lcs.tables import Explanation, RuleTable

__all__ = ["ParetoXCS", "ParetoXCSConfig"]


class ParetoXCS(VectorLCSAgent):
    """MO-XCS for a vector-reward Gymnasium env with a ``Discrete`` action space, configured by a
    :class:`~agents.config.ParetoXCSConfig` (the arguments are :class:`~agents.lcs.agent.LCSAgent`'s);
    see the module docstring.
    """

    config_class = ParetoXCSConfig
    kind = "pareto-xcs"
    core_class = ParetoClassifierSystem
    core: ParetoClassifierSystem

    def _weighting(self) -> Weighting:
        # One "weight": learning does not depend on weights (§3.2.3); the core's niches are the actions.
        # Raw payoffs: the set distances are normalised already.
        return Weighting.single(self.reward_dim)

    def learn(self, env: Any, n_problems: int, callback: Any = None, progress: bool = False) -> History:
        """Run ``n_problems`` explore problems; see :meth:`agents.lcs.agent.LCSAgent.learn`."""
        return super().learn(env, n_problems, callback=callback, progress=progress)

    # ------------------------------------------------------------------------------ prediction
    def prediction_sets(self, obs: Any) -> dict[int, np.ndarray]:
        """``PA(s, a)`` (eq 3.6) in ``obs``: ``{action: (m, reward_dim) non-dominated vectors}`` for
        every action some matching classifier advocates."""
        _raw, x = self.core.encode(obs)
        idx = self.core.match(x)
        return self.core.prediction_sets(idx) if idx.size else {}

    def _candidates(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        sets = self.prediction_sets(obs)
        if not sets:
            return np.zeros(0, dtype=np.int64), np.zeros((0, self.reward_dim))
        actions = np.concatenate([np.full(s.shape[0], a) for a, s in sets.items()])
        return actions, np.concatenate(list(sets.values()))

    def act(self, obs: Any, weights: Any = None) -> int:
        """§3.2.3's weighted tracing: the action whose ``PA(s, a)`` holds the vector of the largest
        ``weights . q``; without ``weights``, the A1/A2 choice of ``config.selection``."""
        if weights is None:
            sets = self.prediction_sets(obs)
            return self._env_action(self.core.greedy(sets, random_ties=False) if sets else 0)
        w = check_weights(weights, self.reward_dim)
        actions, vectors = self._candidates(obs)
        if actions.size == 0:
            return self._env_action(0)
        return self._env_action(actions[int(np.argmax(vectors @ w))])

    def predict_front(self, obs: Any) -> np.ndarray:
        """``ND(U_a PA(s, a))``: the predicted non-dominated returns in ``obs``, ``(k, reward_dim)``,
        in lexicographic order (every objective maximised)."""
        return non_dominated(self._candidates(obs)[1])

    def front_weights(self, obs: Any, resolution: int = 101) -> list[tuple[np.ndarray, np.ndarray | None]]:
        """§3.2.3's construction: for each vector of ``predict_front(obs)`` a weight vector (from an even
        grid of ``resolution`` bi-objective weights) for which it is the best predicted return, or
        None when no such weight exists (a point in a concave part of the front: use ``track``)."""
        front = self.predict_front(obs)
        _, vectors = self._candidates(obs)
        if self.reward_dim == 2:
            first = np.linspace(0.0, 1.0, resolution)
            grid = np.stack([first, 1.0 - first], axis=1)
        else:
            grid = np.eye(self.reward_dim)
        values = vectors @ grid.T
        out: list[tuple[np.ndarray, np.ndarray | None]] = []
        for q in front:
            margin = q @ grid.T - values.max(axis=0)
            ok = np.flatnonzero(margin >= -1e-12)
            out.append((q, grid[ok[len(ok) // 2]].copy() if ok.size else None))
        return out

    # ------------------------------------------------------------------------------ explaining
    def _table(self, slots: np.ndarray, sort: str) -> RuleTable:
        pop, core = self.core.pop, self.core
        keys = {
            "numerosity": (-pop.fit[slots, 0], -pop.num[slots]),
            "fitness": (-pop.num[slots], -pop.fit[slots, 0]),
            "experience": (-pop.fit[slots, 0], -pop.exp[slots]),
            "id": (slots,),
        }
        if sort not in keys:
            raise ValueError(f"sort must be one of {sorted(keys)}, got {sort!r}")
        order = slots[np.lexsort(keys[sort])]
        columns = ("id", "condition", "action", "reward", "prediction", "error", "fitness", "numerosity",
                   "experience", "history")  # fmt: skip
        rows = []
        for s in order:
            rule: Rule = core.rule(int(s))
            rows.append(
                {
                    "id": int(s),
                    "condition": core.rep.text(pop.cond_a[s], pop.cond_b[s]),
                    "action": self.action_names[int(pop.action[s])],
                    "reward": pop.p[s].copy(),
                    "prediction": rule.pred.copy(),
                    "error": float(pop.eps[s, 0]),
                    "fitness": float(pop.fit[s, 0]),
                    "numerosity": int(pop.num[s]),
                    "experience": int(pop.exp[s]),
                    "history": len(rule.nd),
                }
            )
        return RuleTable(columns, tuple(rows))

    def explain(self, obs: Any, weights: Any = None) -> Explanation:
        """The rules matching ``obs``; per action the vector of ``PA(s, a)`` best for ``weights`` (equal
        weights if None) and the score that chose the action (A1/A2 without weights, ``w . q`` with)."""
        _raw, x = self.core.encode(obs)
        idx = self.core.match(x)
        sets = self.core.prediction_sets(idx) if idx.size else {}
        w = preference(weights, self.reward_dim)
        n_a = int(self.action_space.n)
        pa = np.full((1, n_a, self.reward_dim), np.nan)
        scores = np.full((1, n_a), np.nan)
        a_scores = self.core.scores(sets)
        for a, s in sets.items():
            best = s[int(np.argmax(s @ w))]
            pa[0, a] = best
            scores[0, a] = a_scores[a] if weights is None else float(best @ w)
        action = self.act(obs, weights)
        how = f"{self.config.selection} choice" if weights is None else f"weights {np.round(w, 4).tolist()}"
        lines = [f"{self.action_names[a]}: {np.round(s, 4).tolist()}" for a, s in sets.items()]
        return Explanation(
            observation=self._observation_text(obs),
            rules=self._table(idx, "numerosity"),
            action_names=self.action_names,
            weights=w[None, :],
            prediction_array=pa,
            scores=scores,
            action=action,
            note=f"{how}; PA(s, a) sets: " + "; ".join(lines),
            array_label="per action, the vector of its PA(s, a) set best for the weights, thesis eq 3.6",
            action_start=self.action_start,
        )

    # ------------------------------------------------------------------------------ persistence
    def _save_extra(self) -> dict[str, np.ndarray]:
        """The side table, flattened: per history set its owner's uid, error, count and size, the
        vectors stacked; per classifier its most accurate set (the predictions are recomputed)."""
        uids, err, cnt, size, vecs, owners, best = [], [], [], [], [], [], []
        for uid, rule in self.core.table.items():
            owners.append(uid)
            best.append(rule.best)
            for j, nd in enumerate(rule.nd):
                uids.append(uid)
                err.append(rule.err[j])
                cnt.append(rule.cnt[j])
                size.append(nd.shape[0])
                vecs.append(nd)
        k = self.reward_dim
        return {
            "owner": np.array(owners, dtype=np.int64),
            "best": np.array(best, dtype=np.int64),
            "set_uid": np.array(uids, dtype=np.int64),
            "set_err": np.array(err, dtype=np.float64),
            "set_cnt": np.array(cnt, dtype=np.int64),
            "set_size": np.array(size, dtype=np.int64),
            "set_vectors": np.concatenate(vecs) if vecs else np.zeros((0, k)),
            "seen_uid": np.array([self.core._seen_uid], dtype=np.int64),
        }

    def _check_extra(self, arrays: dict[str, np.ndarray], uids: np.ndarray, next_uid: int) -> None:
        """The side table must describe exactly the classifiers that had one when saved, each set's
        vectors must be where its size says, and every index within its history."""
        seen = loading.array(arrays, "seen_uid", "int", (1,), low=1, high=next_uid)[0]
        owner = loading.array(arrays, "owner", "int", (None,))
        expected = np.sort(uids[uids < seen])
        loading.require(
            np.array_equal(np.sort(owner), expected),
            "saved field 'owner' does not list each classifier with a history exactly once",
        )
        m = owner.size
        set_uid = loading.array(arrays, "set_uid", "int", (None,))
        s = set_uid.size
        loading.require(
            bool(np.isin(set_uid, owner).all()), "saved field 'set_uid' names a classifier without a history"
        )
        size = loading.array(arrays, "set_size", "int", (s,), low=1)
        loading.array(arrays, "set_err", "float", (s,), low=0.0)
        loading.array(arrays, "set_cnt", "int", (s,), low=0)
        loading.array(arrays, "set_vectors", "float", (int(size.sum()), self.reward_dim))
        counts = {int(u): 0 for u in owner.tolist()}
        for u in set_uid.tolist():
            counts[u] += 1
        limit = self.config.history_size
        if limit is not None:
            loading.require(
                max(counts.values(), default=0) <= limit, f"a saved history holds more than {limit} sets"
            )
        best = loading.array(arrays, "best", "int", (m,), low=-1)
        held = np.array([counts[int(u)] for u in owner.tolist()], dtype=np.int64)
        loading.require(bool((best < held).all()), "saved field 'best' points past a classifier's history")

    def _load_extra(self, arrays: dict[str, np.ndarray]) -> None:
        core, pop = self.core, self.core.pop
        slot_of = {int(u): int(s) for s, u in zip(pop.active(), pop.uid[pop.active()], strict=True)}
        core.table = {}
        for uid, best in zip(arrays["owner"].tolist(), arrays["best"].tolist(), strict=True):
            core.table[uid] = Rule(np.zeros((1, self.reward_dim)), best=best)
        start = 0
        for j, uid in enumerate(arrays["set_uid"].tolist()):
            size = int(arrays["set_size"][j])
            rule = core.table[uid]
            rule.nd.append(arrays["set_vectors"][start : start + size].copy())
            rule.err.append(float(arrays["set_err"][j]))
            rule.cnt.append(int(arrays["set_cnt"][j]))
            start += size
        for uid, rule in core.table.items():
            core.refresh(slot_of[uid], rule)
        core._seen_uid = int(arrays["seen_uid"][0])
