"""The interface every LCS agent shares (docs/agents/index.md): learn, act, rules, explain, save, load.

``agents.XCS`` subclasses :class:`LCSAgent`, ``agents.MOXCS`` and ``agents.ParetoXCS`` its vector-reward
form :class:`VectorLCSAgent`, supplying their config class, their weight vectors and how ``act`` reads
the prediction array. Everything else is here and in the core.
"""

from __future__ import annotations

import os
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents import _checks as checks
from agents._persistence import load_npz, save_npz, space_from_spec
from agents.history import History, after_problem
from agents.lcs import backend, files
from agents.lcs.conditions import representation_for
from agents.lcs.core import ClassifierSystem, Weighting
from agents.lcs.tables import Explanation, RuleTable


def action_names_of(space: spaces.Discrete, names: Any = None) -> tuple[str, ...]:
    if names is None:
        return tuple(str(int(space.start) + a) for a in range(int(space.n)))
    names = tuple(str(n) for n in names)
    if len(names) != int(space.n):
        raise ValueError(f"action_names needs {int(space.n)} names, got {len(names)}")
    return names


class LCSAgent:
    """Shared machinery of the LCS agents; not used directly.

    Every LCS agent is built from the same arguments:

    Args:
        observation_space: ``MultiBinary`` or binary ``Box`` (ternary conditions), ``MultiDiscrete``,
            integer ``Box`` or ``Discrete`` (interval conditions, thesis §4.2.2); anything else is a
            ``TypeError``.
        action_space: ``Discrete``.
        reward_dim: the number of objectives ``m`` (not for the scalar ``XCS``).
        config: the agent's config (its defaults if omitted).
        seed: seeds the agent's one ``np.random.Generator``.
        action_names: names shown by ``rules()``/``explain()``; by default read from the env's
            ``action_names`` attribute when it has one, else the action numbers.
    """

    config_class: ClassVar[type]
    kind: ClassVar[str]
    core_class: ClassVar[type] = ClassifierSystem
    """The classifier system the agent runs (a subclass adds per-classifier data, e.g. ParetoXCS)."""

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        *,
        reward_dim: int,
        config: Any,
        seed: int | None,
        action_names: Any = None,
    ) -> None:
        if config is None:
            config = self.config_class()
        if not isinstance(config, self.config_class):
            raise TypeError(f"config must be a {self.config_class.__name__}, got {type(config).__name__}")
        for name in ("p_i", "epsilon_i", "f_i"):
            value = getattr(config, name, 0.0)
            if isinstance(value, tuple) and len(value) != reward_dim:
                raise ValueError(
                    f"config.{name} has {len(value)} values for {reward_dim} objective(s): {value!r}"
                )
        checks.check_action_space(type(self).__name__, action_space)
        self.observation_space = observation_space
        self.action_space = action_space
        self.config = config
        self.reward_dim = int(reward_dim)
        self.seed = checks.check_seed(seed)
        self.action_names = action_names_of(action_space, action_names)
        self._names_given = action_names is not None
        self.rng = np.random.default_rng(seed)
        self.core = self.core_class(
            representation_for(observation_space), int(action_space.n), config, self.rng, self._weighting()
        )
        # Covering fills every weight's match set with theta_mna actions, deleting down to N after each
        # new classifier: below that many, deletion undoes covering forever and learn() never returns.
        needed = self.core.theta_mna * self.core.n_weights
        if config.n < needed:
            per = f" for each of the {self.core.n_weights} weights" if self.core.n_weights > 1 else ""
            raise ValueError(
                f"{type(config).__name__}.n = {config.n} is below the {needed} classifiers covering needs: "
                f"{self.core.theta_mna} actions (theta_mna){per}"
            )
        # The core counts actions from 0; the env's are ``start + index`` (a ``Discrete(n, start)``).
        self.core.action_start = self.action_start = int(action_space.start)
        backend.prepare(self)  # compiles the kernels in a helper process if numba's cache lacks them

    def _rebuild_args(self) -> dict[str, Any]:
        """What the background compile (``agents.lcs._warmup``) needs to build an agent like this one."""
        kwargs: dict[str, Any] = {"config": self.config}
        if self.kind != "xcs":
            kwargs["reward_dim"] = self.reward_dim
        return {
            "observation_space": self.observation_space,
            "action_space": self.action_space,
            "kwargs": kwargs,
        }

    # hooks for the subclasses
    def _weighting(self) -> Weighting:
        """The weight vectors the classifiers serve and how payoffs are normalised."""
        raise NotImplementedError

    @property
    def weights(self) -> np.ndarray:
        """The weight vectors the classifiers serve, one row each (``[[1.0]]`` for XCS)."""
        return self.core.weights.copy()

    # ------------------------------------------------------------------------------ learning
    def learn(self, env: Any, n_problems: int, callback: Any = None, progress: bool = False) -> History:
        """Run ``n_problems`` explore problems (episodes) in ``env``, each followed by an exploit problem
        when ``config.explore_exploit``; return the :class:`History`.

        The env is reset with a seed drawn from the agent's generator at the first problem, so the seed
        of the agent fixes the whole run. ``callback(agent, problem, history)`` is called after every
        problem; returning ``False`` stops learning. ``progress`` prints a progress bar to stderr.
        """
        n_problems = checks.check_problems(n_problems)  # before any draw: a refused call changes nothing
        self._check_env(env)
        history = History()
        if n_problems == 0:
            return history
        seed: int | None = int(self.rng.integers(2**31 - 1))
        n_weights = self.core.n_weights
        for problem in range(n_problems):
            weight = int(self.rng.integers(n_weights))
            steps, ret = self.core.run_problem(env, explore=True, weight=weight, seed=seed)
            seed = None
            history.steps.append(steps)
            history.returns.append(self._history_return(ret))
            if self.config.explore_exploit:
                test_weight = problem % n_weights
                steps, ret = self.core.run_problem(env, explore=False, weight=test_weight)
                history.exploit_steps.append(steps)
                history.exploit_returns.append(self._history_return(ret))
                history.exploit_weight.append(test_weight)
            history.population.append(self.core.pop.macro_size())
            if not after_problem(self, problem, n_problems, history, callback, progress):
                break
        return history

    def _history_return(self, ret: np.ndarray) -> Any:
        """A problem's return as the History holds it: a float for scalar XCS, else the vector."""
        return float(ret[0]) if self.kind == "xcs" else ret

    def _check_env(self, env: Any) -> None:
        checks.check_env_spaces(self, env)
        if not self._names_given:
            try:
                names = env.get_wrapper_attr("action_names")
                self.action_names = action_names_of(self.action_space, names)
            except (AttributeError, ValueError, TypeError):
                pass

    # ------------------------------------------------------------------------------ acting
    def _env_action(self, index: Any) -> int:
        """The env's action for the core's action ``index`` (``Discrete.start`` + index)."""
        return int(index) + self.action_start

    def _prediction(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        _raw, x = self.core.encode(obs)
        idx = self.core.match(x)
        return idx, self.core.prediction_array(idx)

    def prediction_array(self, obs: Any) -> np.ndarray:
        """``PA[w, a, o]`` in ``obs``: the fitness-weighted prediction of objective ``o`` for action ``a``
        among the classifiers of weight ``w`` (NaN where no classifier advocates ``a``)."""
        return self._prediction(obs)[1]

    # ------------------------------------------------------------------------------ explaining
    def rules(self, sort: str = "numerosity") -> RuleTable:
        """The population as a :class:`RuleTable`, sorted by ``numerosity`` (then fitness), ``fitness``,
        ``experience`` or ``id``."""
        return self._table(self.core.pop.active(), sort)

    def _table(self, slots: np.ndarray, sort: str) -> RuleTable:
        pop, core = self.core.pop, self.core
        scalar = self.kind == "xcs"
        fit = pop.fit[slots].mean(axis=1)
        keys = {
            "numerosity": (-fit, -pop.num[slots]),
            "fitness": (-pop.num[slots], -fit),
            "experience": (-fit, -pop.exp[slots]),
            "id": (slots,),
        }
        if sort not in keys:
            raise ValueError(f"sort must be one of {sorted(keys)}, got {sort!r}")
        order = slots[np.lexsort(keys[sort])]
        columns = ["id", "condition", "action"] + ([] if scalar else ["weight"])
        columns += ["prediction", "error", "fitness", "numerosity", "experience"]
        rows = []
        for s in order:
            row: dict[str, Any] = {
                "id": int(s),
                "condition": core.rep.text(pop.cond_a[s], pop.cond_b[s]),
                "action": self.action_names[int(pop.action[s])],
            }
            if not scalar:
                row["weight"] = core.weights[int(pop.weight[s])].copy()
            for name, values in (("prediction", pop.p), ("error", pop.eps), ("fitness", pop.fit)):
                row[name] = float(values[s, 0]) if scalar else values[s].copy()
            row["numerosity"] = int(pop.num[s])
            row["experience"] = int(pop.exp[s])
            rows.append(row)
        return RuleTable(tuple(columns), tuple(rows))

    def explain(self, obs: Any, weights: Any = None) -> Explanation:
        """The rules matching ``obs``, the prediction array they form and the action chosen from it."""
        idx, pa = self._prediction(obs)
        scores = self.core.scalarise(pa)
        action, note = self._explained_action(obs, pa, weights)
        if idx.size == 0:
            note = "no rule matches: act() falls back to the first action"
        return Explanation(
            observation=self._observation_text(obs),
            rules=self._table(idx, "numerosity"),
            action_names=self.action_names,
            weights=self.core.weights.copy(),
            prediction_array=pa if self.kind != "xcs" else pa[:, :, 0],
            scores=scores,
            action=action,
            note=note,
            action_start=self.action_start,
        )

    def _explained_action(self, obs: Any, pa: np.ndarray, weights: Any) -> tuple[int, str]:
        raise NotImplementedError

    def _observation_text(self, obs: Any) -> str:
        """``obs`` as :meth:`explain` prints it: the bits (``0110...``) or the integers the intervals see."""
        raw, _ = self.core.encode(obs)
        return "".join(str(int(v)) for v in raw) if self.core.rep.kind == "ternary" else str(raw.tolist())

    # ------------------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the agent to one ``.npz`` file (atomically: a temporary file, then ``os.replace``).

        The file holds the config, the spaces, the population, the time, the payoff ranges and the state
        of the random generator, so ``load`` gives an agent that acts and goes on learning exactly as
        this one would (:mod:`agents.lcs.files`).
        """
        save_npz(path, *files.contents(self))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Any:
        """Read an agent written by ``save``; a truncated, foreign or other-agent file is a ``ValueError``."""
        meta, arrays = load_npz(path, cls.__name__, files.VERSION)
        try:
            agent = cls._rebuild(meta)
            agent._check_file(meta, arrays)  # every index, count and value, before any kernel runs
            files.restore(agent, meta, arrays)
        except (KeyError, TypeError, ValueError, OverflowError) as exc:
            raise ValueError(f"{path} is missing or has malformed agent data: {exc}") from exc
        return agent

    def _check_file(self, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
        """Check a loaded file's population and state against this agent (built from the file's config
        and spaces), then what a subclass saved besides (:meth:`_check_extra`)."""
        uids, next_uid = files.check(self, meta, arrays)
        self._check_extra({n[6:]: v for n, v in arrays.items() if n.startswith("extra_")}, uids, next_uid)

    def _check_extra(self, arrays: dict[str, np.ndarray], uids: np.ndarray, next_uid: int) -> None:
        """Check what :meth:`_save_extra` wrote (``uids``: the classifiers' uids); nothing here."""

    def _save_extra(self) -> dict[str, np.ndarray]:
        """Arrays a subclass saves besides the population (stored as ``extra_<name>``); none here."""
        return {}

    def _load_extra(self, arrays: dict[str, np.ndarray]) -> None:
        """Restore what :meth:`_save_extra` wrote (called by ``load`` after the population)."""

    @classmethod
    def _rebuild(cls, meta: dict[str, Any]) -> Any:
        config = cls.config_class(**meta["config"])
        kwargs: dict[str, Any] = {}
        if cls.kind != "xcs":
            kwargs["reward_dim"] = meta["reward_dim"]
        agent = cls(
            space_from_spec(meta["observation_space"]),
            space_from_spec(meta["action_space"]),
            config=config,
            seed=meta["seed"],
            action_names=meta["action_names"] if meta["names_given"] else None,
            **kwargs,
        )
        agent.action_names = action_names_of(agent.action_space, meta["action_names"])
        return agent

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(observation_space={self.observation_space}, "
            f"action_space={self.action_space}, classifiers={self.core.pop.macro_size()}, "
            f"micro={self.core.pop.micro_size()}, backend={backend.name()})"
        )


class VectorLCSAgent(LCSAgent):
    """An LCS agent for vector rewards (MOXCS, ParetoXCS): the public constructor with ``reward_dim``."""

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        reward_dim: int = 2,
        config: Any = None,
        seed: int | None = None,
        action_names: Any = None,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            reward_dim=checks.check_reward_dim(reward_dim),
            config=config,
            seed=seed,
            action_names=action_names,
        )

    def _candidates(self, obs: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(actions, vectors)``: every predicted return vector in ``obs`` with the action advocating it."""
        raise NotImplementedError

    def track(self, obs: Any, target: Any) -> int:
        """The action whose predicted return vector is nearest to ``target`` (Euclidean).

        To follow the policy of a front point ``J`` from ``obs``: ``track(obs, J)``, step, and go on with
        ``target = (target - reward) / gamma`` (for ParetoXCS the next state's set holds that vector
        exactly when the predictions are exact, eq 3.1).
        """
        goal = checks.check_vector(target, self.reward_dim, "target")
        actions, vectors = self._candidates(obs)
        if actions.size == 0:
            return self._env_action(0)
        return self._env_action(actions[int(np.argmin(np.linalg.norm(vectors - goal, axis=1)))])
