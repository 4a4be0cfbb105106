"""morl-baselines agents as agents of the evaluation protocol and the harness, with no glue.

``wrap(agent)`` takes any morl-baselines ``MOAgent`` (built with ``log=False``) and returns an agent
with the methods the protocol and the harness call:

- ``act(obs, weights)``: the agent's own greedy ``eval(obs, w)`` with the dtypes it needs (a float32
  observation of its ``observation_shape``, a float32 weight), not its epsilon-greedy ``act``, which
  takes torch tensors. MORL/D's policies are stochastic: the most probable action of the policy whose
  weight is nearest. Pareto Q-learning has no ``eval``: the action whose Q-set holds the largest
  ``w . q`` (:class:`PQL` also offers ``predict_front`` and ``track``).
- ``learn(env, n_problems)`` or ``learn(env, n_steps=n)``: the agent's own ``train`` with an episode or
  a step budget. ``train`` runs once, in a thread, over the agent's whole life, and the env it learns in
  pauses it when the budget is spent (before the step past it, or before the reset after the last
  episode) and resumes it at the next ``learn``: so the harness' snapshots every ``eval_every``
  problems or steps see what one uninterrupted ``train`` call would have learned by then, with its
  schedules (epsilon, GPI-LS's weight search, MORL/D's exchanges) intact. The agent's own evaluations
  (GPI-LS's corner weights, MORL/D's archive) run on a copy of the env and are not counted.
- ``save(path)`` and ``load(path, env, **config)`` through the agent's own ``save`` and ``load``
  (Pareto Q-learning has none: its tables are written to an ``.npz``).

``Envelope``, ``GPILS``, ``GPIPD``, ``PQL`` and ``MORLD`` are the agents ``mo-lcs bench --agent
morl-baselines:<name>`` builds: ``from_env(env, seed, **config)`` calls the morl-baselines class with
the env, the seed, ``log=False`` (no wandb: the protocol's metrics replace it) and ``config`` (its
keyword arguments; ``config["train"]`` holds keyword arguments of its ``train``). torch and
morl_baselines are imported only when an agent is built, so the package works without them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from mo_lcs_envs.benchmark.morl_agent import INSTALL, MorlBaselinesAgent, is_morl_baselines
from mo_lcs_envs.benchmark.morl_algorithms import GPILS, GPIPD, MORLD, PQL, Envelope
from mo_lcs_envs.benchmark.morl_training import BudgetEnv

__all__ = [
    "ADAPTERS", "ALGORITHMS", "GPILS", "GPIPD", "INSTALL", "MORLD", "PQL", "Algorithm", "BudgetEnv",
    "Envelope", "MorlBaselinesAgent", "adapter_class", "adapter_for", "available",
    "from_class", "is_morl_baselines", "wrap",
]  # fmt: skip


@dataclass(frozen=True)
class Algorithm:
    """One morl-baselines algorithm the harness knows by name."""

    name: str  # after "morl-baselines:" on the command line
    target: str  # module:Class in morl_baselines
    description: str
    #: the env steps per seed of a run that names no budget: deep agents budget steps, not episodes
    default_steps: int = 10_000


ALGORITHMS = (
    Algorithm(
        "envelope",
        "morl_baselines.multi_policy.envelope.envelope:Envelope",
        "Envelope Q-learning (Yang et al. 2019), from morl-baselines",
    ),
    Algorithm(
        "gpi-ls",
        "morl_baselines.multi_policy.gpi_pd.gpi_pd:GPILS",
        "GPI-LS (Alegre et al. 2023), from morl-baselines",
    ),
    Algorithm(
        "gpi-pd",
        "morl_baselines.multi_policy.gpi_pd.gpi_pd:GPIPD",
        "GPI-PD, model-based GPI-LS (Alegre et al. 2023), from morl-baselines",
    ),
    Algorithm(
        "pql",
        "morl_baselines.multi_policy.pareto_q_learning.pql:PQL",
        "Pareto Q-learning (Van Moffaert & Nowe 2014), from morl-baselines",
        50_000,  # its whole front on Deep Sea Treasure (gamma 0.99), from about 25,000 steps on
    ),
    Algorithm(
        "morld",
        "morl_baselines.multi_policy.morld.morld:MORLD",
        "MORL/D (Felten et al. 2024), from morl-baselines",
    ),
)


def available() -> bool:
    """Whether morl-baselines (and so torch) can be imported."""
    from importlib.util import find_spec

    return find_spec("morl_baselines") is not None and find_spec("torch") is not None


ADAPTERS: dict[str, type[MorlBaselinesAgent]] = {
    "Envelope": Envelope,
    "GPILS": GPILS,
    "GPIPD": GPIPD,
    "PQL": PQL,
    "MORLD": MORLD,
}


def adapter_class(obj: Any) -> type[MorlBaselinesAgent]:
    """The adapter for a morl-baselines class or agent: by the nearest class of its MRO that has one (a
    subclass of Envelope is an Envelope), else the generic :class:`MorlBaselinesAgent`."""
    cls = obj if isinstance(obj, type) else type(obj)
    for base in cls.__mro__:
        if base.__module__.split(".")[0] == "morl_baselines" and base.__name__ in ADAPTERS:
            return ADAPTERS[base.__name__]
    return MorlBaselinesAgent


def wrap(agent: Any, train: Mapping[str, Any] | None = None) -> MorlBaselinesAgent:
    """``agent``, a morl-baselines ``MOAgent`` built with ``log=False``, as an agent of the protocol;
    ``train`` holds keyword arguments for its ``train`` (the adapter gives the budget, ``eval_env`` and
    ``ref_point``). An agent already wrapped is returned as it is."""
    if isinstance(agent, MorlBaselinesAgent):
        return agent
    return adapter_class(agent)(agent, train)


def adapter_for(cls: type) -> type[MorlBaselinesAgent]:
    """The adapter class that builds ``cls`` itself, a morl-baselines class or a subclass of one (what
    ``module:Class`` on the command line names): its :func:`adapter_class`, with ``cls`` as algorithm."""
    adapter = adapter_class(cls)
    target = f"{cls.__module__}:{cls.__qualname__}"
    if adapter.algorithm == target:
        return adapter
    return type(cls.__name__, (adapter,), {"algorithm": target, "__module__": __name__})


def from_class(cls: type, env: gym.Env, seed: int, config: Mapping[str, Any]) -> MorlBaselinesAgent:
    """A morl-baselines class, built and wrapped as the registered names are (``from_env``)."""
    return adapter_for(cls).from_env(env, seed, **config)
