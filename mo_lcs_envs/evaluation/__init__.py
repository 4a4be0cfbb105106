"""The evaluation protocol (AGENTS-SPEC §3): hypervolume, THV, %OP, front recall/precision, rollouts."""

from mo_lcs_envs.core.pareto import convex_coverage_set, non_dominated
from mo_lcs_envs.evaluation.hypervolume import hypervolume
from mo_lcs_envs.evaluation.protocol import (
    Agent,
    cardinality,
    check_weights,
    default_weights,
    evaluate,
    expected_utility,
    front_precision,
    front_recall,
    igd,
    op_rate,
    reference_point,
    rollout,
    sparsity,
    start_cell,
    sync_time_limit,
    thv,
    thv_star,
)

__all__ = [
    "Agent",
    "cardinality",
    "check_weights",
    "convex_coverage_set",
    "default_weights",
    "evaluate",
    "expected_utility",
    "front_precision",
    "front_recall",
    "hypervolume",
    "igd",
    "non_dominated",
    "op_rate",
    "reference_point",
    "rollout",
    "sparsity",
    "start_cell",
    "sync_time_limit",
    "thv",
    "thv_star",
]
