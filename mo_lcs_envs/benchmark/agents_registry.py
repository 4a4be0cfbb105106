"""The agent registry of the harness: names -> factories, ``module:Class`` for a third party's agent.

A factory builds an agent for a made env: ``factory(env, seed, config) -> agent``. The baseline agents of
the ``agents`` package are listed by name here and looked up lazily (the envs never import ``agents``
at import time), so an installation without them still runs third-party and ``random`` agents. So are
the morl-baselines algorithms (``morl-baselines:envelope`` ..., :mod:`mo_lcs_envs.benchmark.adapters`),
available when morl-baselines is installed; a morl-baselines class named as ``module:Class`` is built
and wrapped the same way.

The harness and ``mo-lcs render`` ask the same two questions of a built agent: it must act
(:func:`check_acts`), and it learns if it has a callable ``learn`` (:func:`learns`).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from mo_lcs_envs.benchmark import adapters
from mo_lcs_envs.benchmark.construction import baseline_config, call_checked

AgentFactory = Callable[[gym.Env, int, Mapping[str, Any]], Any]


class UnknownAgent(ValueError):
    """An agent name that is neither registered nor a loadable ``module:Class``."""


@dataclass(frozen=True)
class AgentEntry:
    name: str
    description: str
    factory: AgentFactory | None = None
    # for the baselines: the class in the `agents` package, imported when first used
    target: str | None = None
    # a scalar agent takes no reward_dim (docs/agents/index.md, the common interface) ...
    scalar: bool = False
    # ... and may need the harness to scalarise the env's vector reward (agent_config["scalarise_weights"])
    needs_scalar_reward: bool = False
    # what must be installed besides (the morl-baselines algorithms: "morl-baselines")
    requires: str | None = None
    # the env steps per seed of a run that names no budget (None: the problems default)
    default_steps: int | None = None


class RandomAgent:
    """Uniformly random actions: the floor every learner must beat. ``learn`` just plays episodes."""

    def __init__(self, action_space: gym.spaces.Space, seed: int = 0) -> None:
        self.action_space = action_space
        self.rng = np.random.default_rng(seed)
        self.action_space.seed(int(self.rng.integers(2**31)))

    def act(self, obs: Any, weights: np.ndarray | None = None) -> Any:
        return self.action_space.sample()

    def learn(
        self, env: gym.Env, n_problems: int, callback=None, progress: bool = False
    ) -> dict[str, list[int]]:
        steps = []
        for _ in range(n_problems):
            env.reset(seed=int(self.rng.integers(2**31)))
            n = 0
            while True:
                n += 1
                *_, terminated, truncated, _ = env.step(self.act(None))
                if terminated or truncated:
                    break
            steps.append(n)
        return {"steps": steps}


def _random_factory(env: gym.Env, seed: int, config: Mapping[str, Any]) -> RandomAgent:
    if config:
        raise ValueError(f"the random agent takes no config, got {dict(config)}")
    return RandomAgent(env.action_space, seed)


_REGISTRY: dict[str, AgentEntry] = {}


def register_agent(
    name: str,
    factory: AgentFactory | None = None,
    *,
    description: str,
    target: str | None = None,
    scalar: bool = False,
    needs_scalar_reward: bool = False,
    requires: str | None = None,
    default_steps: int | None = None,
) -> None:
    """Register an agent under ``name`` (a factory, or a ``module:Class`` target of the baselines);
    ``requires`` names the distribution it needs besides, for the error when it is missing, and
    ``default_steps`` the step budget of a run that names none (deep agents budget steps)."""
    if (factory is None) == (target is None):
        raise ValueError("register_agent needs exactly one of factory= and target=")
    _REGISTRY[name] = AgentEntry(
        name, description, factory, target, scalar, needs_scalar_reward, requires, default_steps
    )


def default_steps(name: str) -> int | None:
    """The step budget a registered agent learns for when a run names no budget (None: problems)."""
    entry = _REGISTRY.get(name)
    return None if entry is None else entry.default_steps


register_agent("random", _random_factory, description="uniformly random actions (the floor to beat)")
register_agent("moxcs", target="agents:MOXCS", description="MOXCS: XCS + MOEA/D (thesis ch 4)")
register_agent(
    "xcs",
    target="agents:XCS",
    description="XCS on a scalarised reward (thesis ch 5-6)",
    scalar=True,
    needs_scalar_reward=True,
)
register_agent("pareto-xcs", target="agents:ParetoXCS", description="MO-XCS with Pareto sets (thesis ch 3)")
register_agent("pql", target="agents:ParetoQLearning", description="Pareto Q-learning (Van Moffaert & Nowe)")
register_agent(
    "q-learning",
    target="agents:QLearning",
    description="tabular Q-learning on a linear scalarisation (thesis ch 6)",
    scalar=True,
)

for _algorithm in adapters.ALGORITHMS:
    register_agent(
        f"morl-baselines:{_algorithm.name}",
        target=f"mo_lcs_envs.benchmark.adapters:{_algorithm.target.rpartition(':')[2]}",
        description=_algorithm.description,
        requires="morl-baselines",
        default_steps=_algorithm.default_steps,
    )


def _import(target: str) -> Any:
    module_name, _, attribute = target.partition(":")
    if not module_name or not attribute:
        raise UnknownAgent(f"agent {target!r} is not a name or module:Class")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise UnknownAgent(
            f"cannot import module {module_name!r} for agent {target!r}: {error} "
            "(the module must be importable: is its folder on PYTHONPATH?)"
        ) from None
    try:
        return getattr(module, attribute)
    except AttributeError:
        raise UnknownAgent(f"module {module_name!r} has no {attribute!r}") from None


def agent_names() -> dict[str, str]:
    """``name -> description`` of every registered agent, with '(not available yet)' where missing."""
    out = {}
    for name, entry in _REGISTRY.items():
        missing = f"  (needs {entry.requires})" if entry.requires else "  (not available yet)"
        out[name] = entry.description + ("" if is_available(name) else missing)
    return out


def is_available(name: str) -> bool:
    entry = _REGISTRY.get(name)
    if entry is None:
        return False
    if entry.target is None:
        return True
    if entry.requires is not None and not adapters.available():
        return False
    try:
        _import(entry.target)
    except UnknownAgent:
        return False
    return True


def check_agent(name: str) -> None:
    """Raise ``UnknownAgent`` with a one-line reason if ``name`` cannot be built."""
    if name in _REGISTRY:
        entry = _REGISTRY[name]
        if entry.requires is not None and not is_available(name):
            raise UnknownAgent(
                f"agent {name!r} needs {entry.requires}, which is not installed: {adapters.INSTALL}"
            )
        if entry.target is not None and not is_available(name):
            raise UnknownAgent(
                f"agent {name!r} is not available yet: {entry.target.replace(':', '.')} does not exist in this "
                "installation (reinstall mo-lcs-envs, which ships the agents package)"
            )
        return
    if ":" not in name:
        raise UnknownAgent(f"unknown agent {name!r}; known agents: {', '.join(_REGISTRY)}, or module:Class")
    _import(name)


def needs_scalar_reward(name: str) -> bool:
    entry = _REGISTRY.get(name)
    return bool(entry and entry.needs_scalar_reward)


def make_agent(name: str, env: gym.Env, seed: int, config: Mapping[str, Any] | None = None) -> Any:
    """Build agent ``name`` for ``env`` with ``seed`` and ``config`` (a dict of its config's fields)."""
    check_agent(name)
    config = dict(config or {})
    entry = _REGISTRY.get(name)
    if entry is not None and entry.factory is not None:
        agent = entry.factory(env, seed, config)
    else:
        cls = _import(entry.target if entry is not None and entry.target else name)
        if adapters.is_morl_baselines(cls):  # log=False, its eval for act, its train for learn
            agent = adapters.from_class(cls, env, seed, config)
        else:
            agent = build_from_class(cls, env, seed, config, baseline=entry is not None)
    if adapters.is_morl_baselines(agent):  # a factory's morl-baselines agent: its act takes tensors
        agent = adapters.wrap(agent)
    check_acts(agent, name)
    return agent


def check_acts(agent: Any, name: str) -> None:
    """``agent`` must have a callable ``act(obs, weights)``, the one method the evaluation needs: without
    it a run would fail only at the first evaluation, with an AttributeError from inside the protocol
    (after seed 0 has learned). A ``ValueError`` naming ``name`` otherwise."""
    if not callable(getattr(agent, "act", None)):
        raise ValueError(
            f"agent {name!r}: {type(agent).__name__} has no callable act(obs, weights), "
            "the one method the evaluation protocol needs"
        )


def learns(agent: Any) -> bool:
    """Whether the harness trains ``agent`` (or an agent of the class ``agent``): a callable ``learn``."""
    return callable(getattr(agent, "learn", None))


def learns_steps(agent: Any) -> bool:
    """Whether ``agent.learn`` takes a step budget, ``learn(env, n_steps=n)``."""
    try:
        parameters = inspect.signature(agent.learn).parameters
    except (TypeError, ValueError):
        return False
    return "n_steps" in parameters


def load_agent(name: str, path: str, env: gym.Env, seed: int, config: Mapping[str, Any] | None = None) -> Any:
    """The agent saved in ``path`` by agent ``name``: ``cls.load(path)``, or ``cls.load(path, env,
    seed=, **config)`` for a class whose ``load`` takes the env (one built from it, as the morl-baselines
    adapters are). ``config`` is only for the latter (a ``ValueError`` otherwise)."""
    config = dict(config or {})
    cls = agent_class(name)
    if adapters.is_morl_baselines(cls):
        cls = adapters.adapter_for(cls)
    try:
        parameters = inspect.signature(cls.load).parameters
    except (TypeError, ValueError, AttributeError):
        raise ValueError(f"agent {name!r}: {getattr(cls, '__name__', cls)} has no load(path)") from None
    if "env" in parameters:
        agent = cls.load(path, env, seed=seed, **config)
    elif config:
        raise ValueError(
            f"agent {name!r}: {cls.__name__}.load(path) takes the settings from the file; --config is "
            f"not used with --agent-file (got {', '.join(map(repr, config))})"
        )
    else:
        agent = cls.load(path)
    check_acts(agent, name)
    return agent


def build_from_class(cls: Any, env: gym.Env, seed: int, config: dict[str, Any], *, baseline: bool) -> Any:
    """The construction protocol: ``cls.from_env(env, seed=, **config)`` if defined, else the baselines'
    ``cls(obs_space, action_space, [reward_dim=], config=<cls>Config(**config), seed=)``, else a third
    party's ``cls(**config)`` given whichever of ``env``, ``observation_space``, ``action_space``,
    ``reward_dim`` and ``seed`` its ``__init__`` names, by keyword."""
    # a module attribute may be any callable (functools.partial, a factory object), not only a class
    name = getattr(cls, "__name__", type(cls).__name__)
    if hasattr(cls, "from_env"):
        label = f"{name}.from_env()"
        return call_checked(cls.from_env, label, (env,), {"seed": seed}, config, offers="the env and seed")
    reward_dim = getattr(env.unwrapped, "reward_dim", 1)
    if baseline:
        config_cls = _import(f"{cls.__module__}:{cls.__name__}Config")
        kwargs: dict[str, Any] = {"config": baseline_config(config_cls, config), "seed": seed}
        if not is_scalar_class(cls):
            kwargs["reward_dim"] = reward_dim
        return cls(env.observation_space, env.action_space, **kwargs)
    offered = {
        "env": env,
        "observation_space": env.observation_space,
        "action_space": env.action_space,
        "reward_dim": reward_dim,
        "seed": seed,
    }
    try:
        parameters = inspect.signature(cls).parameters
    except (TypeError, ValueError):  # no signature to read (a builtin): offer nothing, the call decides
        parameters = {}
    takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())
    harness = {name: value for name, value in offered.items() if name in parameters or takes_any}
    offers = "env, observation_space, action_space, reward_dim and seed to the parameters so named"
    return call_checked(cls, f"{name}()", (), harness, config, offers=offers)


def is_scalar_class(cls: Any) -> bool:
    return any(
        entry.scalar and entry.target and entry.target.endswith(":" + cls.__name__)
        for entry in _REGISTRY.values()
    )


def agent_class_or_none(name: str) -> Any:
    """The class behind a registered baseline name or a ``module:Class``; None for a factory-built agent
    (``random``)."""
    check_agent(name)
    entry = _REGISTRY.get(name)
    if entry is not None and entry.target is None:
        return None
    return _import(entry.target if entry is not None and entry.target else name)


def agent_class(name: str) -> Any:
    """:func:`agent_class_or_none` for ``cls.load(path)``: a factory-built agent is an ``UnknownAgent``."""
    cls = agent_class_or_none(name)
    if cls is None:
        raise UnknownAgent(f"agent {name!r} is built by a factory and cannot load saved files")
    return cls
