"""The adapter of any morl-baselines ``MOAgent`` (built with ``log=False``): the protocol's ``act`` through
its greedy ``eval``, the harness' ``learn`` budgets through one paused ``train``
(:mod:`mo_lcs_envs.benchmark.morl_training`), ``save`` and ``load`` through its own. The algorithms
that need more than this are in :mod:`mo_lcs_envs.benchmark.morl_algorithms`."""

from __future__ import annotations

import contextlib
import copy
import inspect
import io
import random
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from mo_lcs_envs.benchmark.construction import call_checked
from mo_lcs_envs.benchmark.morl_training import UNLIMITED_STEPS, BudgetEnv, PausedTrain

INSTALL = "pip install morl-baselines (docs/morl_baselines.md)"


def import_algorithm(target: str) -> Any:
    """The morl-baselines class ``module:Class``; an ``ImportError`` saying how to install it."""
    import importlib

    module_name, _, attribute = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ImportError(f"{target} needs morl-baselines: {INSTALL} ({error})") from None
    return getattr(module, attribute)


def is_morl_baselines(obj: Any) -> bool:
    """Whether ``obj`` (a class or an instance) comes from morl-baselines (read without importing it)."""
    cls = obj if isinstance(obj, type) else type(obj)
    return any(c.__module__.split(".")[0] == "morl_baselines" for c in cls.__mro__)


def _seed_everything(seed: int | None) -> None:
    """Seed the generators morl-baselines draws from besides its own (torch's, numpy's and Python's
    global ones: network initialisation, replay sampling, GPI's weight choice)."""
    if seed is None:
        return
    import torch

    torch.manual_seed(seed)
    np.random.seed(seed)  # noqa: NPY002  (the global generator is the one morl-baselines samples)
    random.seed(seed)


def _reference_point(env: gym.Env, gamma: float) -> np.ndarray:
    from mo_lcs_envs.evaluation.protocol import reference_point

    return reference_point(env, gamma)


def _named_constructor(algorithm: type) -> Callable[..., Any]:
    """``algorithm`` as a callable whose signature names its parameters: that of the first ``__init__``
    in its MRO that names them (GPILS passes ``*args, **kwargs`` on to GPIPD's), so that a config key
    it does not take is the harness' one-line error, not a TypeError from inside."""
    variadic = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    for klass in algorithm.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        named = [p for p in inspect.signature(init).parameters.values() if p.kind not in variadic]
        if len(named) > 1:  # more than self
            break
    else:
        return algorithm

    def construct(**kwargs: Any) -> Any:
        return algorithm(**kwargs)

    keyword = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in named[1:]]
    construct.__signature__ = inspect.Signature(keyword)  # type: ignore[attr-defined]
    return construct


class MorlBaselinesAgent:
    """A morl-baselines ``MOAgent`` as an agent of the protocol and the harness (see the module)."""

    algorithm: ClassVar[str | None] = None  # the morl-baselines module:Class a subclass builds
    #: keyword arguments of ``train`` the adapter sets itself (a file per iteration otherwise)
    fixed_train: ClassVar[Mapping[str, Any]] = {}

    def __init__(self, agent: Any, train: Mapping[str, Any] | None = None) -> None:
        if not is_morl_baselines(agent):
            raise TypeError(f"wrap() takes a morl-baselines agent, got {type(agent).__name__}")
        if getattr(agent, "log", False):
            raise ValueError(
                f"{type(agent).__name__} was built with log=True, which sends its metrics to wandb: build "
                "it with log=False (the protocol's metrics replace them)"
            )
        self.agent = agent
        self.train_kwargs = dict(train or {})
        self._check_train(type(agent), self.train_kwargs)
        learning_env = agent.env
        budget = learning_env if isinstance(learning_env, BudgetEnv) else BudgetEnv(learning_env)
        self.env = budget
        self._point_at(budget)
        self._paused = PausedTrain(self._train, type(agent).__name__)
        budget.paused = self._paused

    def _point_at(self, budget: BudgetEnv) -> None:
        """Make every env reference of the agent the budget env (the agent steps through it)."""
        self.agent.env = budget

    # -------------------------------------------------------------- construction
    @classmethod
    def from_env(cls, env: gym.Env, seed: int = 0, **config: Any) -> MorlBaselinesAgent:
        """Build ``cls.algorithm`` for ``env`` with ``seed``, ``log=False`` and ``config`` (its keyword
        arguments; ``config["train"]``: keyword arguments of its ``train``)."""
        if cls.algorithm is None:
            raise TypeError("MorlBaselinesAgent.from_env needs a subclass naming its algorithm")
        algorithm = import_algorithm(cls.algorithm)
        values = dict(config)
        train = values.pop("train", {})
        if not isinstance(train, Mapping):
            raise ValueError(f"config['train'] must be a mapping of {algorithm.__name__}.train() arguments")
        cls._check_train(algorithm, train)  # before the agent is built (a replay buffer, networks)
        values = cls.defaults(env, values)
        _seed_everything(seed)
        env.action_space.seed(seed)
        budget = BudgetEnv(env)
        constructor = _named_constructor(algorithm)
        parameters = inspect.signature(constructor).parameters
        offered = {"env": budget, "seed": seed, "log": False}
        harness = {name: value for name, value in offered.items() if name in parameters}
        label = f"{algorithm.__name__}()"
        with contextlib.redirect_stdout(io.StringIO()):  # MORL/D prints its weights
            agent = call_checked(
                constructor, label, (), harness, values, offers="the env, the seed and log=False"
            )
        return cls(agent, train)

    @classmethod
    def defaults(cls, env: gym.Env, config: dict[str, Any]) -> dict[str, Any]:
        """``config`` with the arguments a subclass gives when the user does not."""
        return config

    @classmethod
    def _check_train(cls, algorithm: Any, train: Mapping[str, Any]) -> None:
        """A ``train`` argument ``algorithm.train`` does not take, or that the adapter gives, is a
        ``ValueError`` listing those it does take."""
        parameters = inspect.signature(algorithm.train).parameters
        given = {"self", "total_timesteps", "eval_env", "ref_point", *cls.fixed_train}
        unknown = sorted(set(train) - (set(parameters) - given))
        if unknown:
            settable = [p for p in parameters if p not in given]
            raise ValueError(
                f"{algorithm.__name__}.train() takes no argument(s) {', '.join(map(repr, unknown))} in "
                f"config['train']; it takes: {', '.join(settable)}"
            )

    # -------------------------------------------------------------- acting
    @property
    def gamma(self) -> float:
        """The agent's discount."""
        return float(self.agent.gamma)

    def _obs(self, obs: Any) -> np.ndarray:
        return np.asarray(obs, dtype=np.float32).reshape(self.agent.observation_shape)

    def act(self, obs: Any, weights: Any) -> int:
        """The agent's greedy ``eval(obs, w)``."""
        return int(self.agent.eval(self._obs(obs), np.asarray(weights, dtype=np.float32)))

    # -------------------------------------------------------------- learning
    def learn(
        self, env: gym.Env, n_problems: int | None = None, *, n_steps: int | None = None
    ) -> dict[str, list[int]]:
        """Go on with the agent's ``train`` for ``n_problems`` whole episodes or ``n_steps`` env steps of
        ``env``, the env it was built with; returns ``{"steps": steps of each episode it finished}``."""
        if env is not self.env and env is not self.env.env:
            raise ValueError(
                f"{type(self.agent).__name__} learns in the env it was built with (morl-baselines agents "
                "keep theirs): pass that env to learn()"
            )
        if (n_problems is None) == (n_steps is None):
            raise ValueError(
                "learn() takes a budget of n_problems episodes or n_steps env steps, one of them"
            )
        budget = n_problems if n_steps is None else n_steps
        if isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < 0:
            raise ValueError(f"the budget must be a non-negative integer, got {budget!r}")
        if budget == 0:
            return {"steps": []}
        if n_steps is None:
            episodes = self._paused.run(episodes=int(budget))
        else:
            episodes = self._paused.run(steps=int(budget))
        if self._paused.finished:
            warnings.warn(
                f"{type(self.agent).__name__}.train() has returned by itself: it learns no more",
                RuntimeWarning,
                stacklevel=2,
            )
        return {"steps": episodes}

    def _train(self) -> Any:
        """The one ``train`` call, from the thread of :class:`PausedTrain`."""
        agent = self.agent
        parameters = inspect.signature(agent.train).parameters
        offered: dict[str, Any] = {
            "total_timesteps": UNLIMITED_STEPS,
            "eval_env": copy.deepcopy(self.env.env),
            "ref_point": _reference_point(self.env.env, self.gamma),
            **self.fixed_train,
        }
        kwargs = {name: value for name, value in offered.items() if name in parameters}
        return agent.train(**kwargs, **self.train_kwargs)

    def close(self) -> None:
        """End the paused ``train`` (the harness calls it after the last snapshot); idempotent."""
        self._paused.close()

    # -------------------------------------------------------------- files
    def save(self, path: str | Path) -> None:
        """Through the agent's own ``save`` (without its replay buffer), to ``path``, a ``.tar`` file."""
        path = Path(path)
        if path.suffix != ".tar":
            raise ValueError(
                f"{type(self.agent).__name__} saves to a .tar file (morl-baselines' format), got {path}"
            )
        path.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.redirect_stdout(io.StringIO()):
            self.agent.save(save_dir=str(path.parent), filename=path.stem, save_replay_buffer=False)

    @classmethod
    def load(cls, path: str | Path, env: gym.Env, seed: int = 0, **config: Any) -> MorlBaselinesAgent:
        """An agent built by ``from_env(env, seed, **config)`` (the settings it was saved with) with the
        parameters in ``path`` loaded by the agent's own ``load``."""
        adapter = cls.from_env(env, seed, **config)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                adapter.agent.load(str(path), load_replay_buffer=False)
        except Exception as error:
            name = type(adapter.agent).__name__
            raise ValueError(
                f"cannot load {path} into {name}: {type(error).__name__}: {' '.join(str(error).split())[:300]} "
                "(a file its save() wrote, built with the same config?)"
            ) from None
        return adapter

    def __repr__(self) -> str:
        return f"wrap({type(self.agent).__name__})"
