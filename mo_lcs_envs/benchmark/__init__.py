"""The benchmark harness: experiments as plain data, a runner that keeps every finished seed, the agent
registry, and the ``mo-lcs`` command (``mo_lcs_envs.benchmark.cli``)."""

from mo_lcs_envs.benchmark.agents_registry import (
    RandomAgent,
    UnknownAgent,
    agent_names,
    is_available,
    make_agent,
    register_agent,
)
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.runner import ExperimentMismatch, format_table, run, run_seed, summarise

__all__ = [
    "Experiment",
    "ExperimentMismatch",
    "RandomAgent",
    "UnknownAgent",
    "agent_names",
    "format_table",
    "is_available",
    "make_agent",
    "register_agent",
    "run",
    "run_seed",
    "summarise",
]
