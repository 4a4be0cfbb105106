"""Evaluation helpers: hypervolume now; the benchmark protocol (THV, %OP, rollouts) builds on it."""

from mo_lcs_envs.core.pareto import convex_coverage_set, non_dominated
from mo_lcs_envs.evaluation.hypervolume import hypervolume

__all__ = ["convex_coverage_set", "hypervolume", "non_dominated"]
