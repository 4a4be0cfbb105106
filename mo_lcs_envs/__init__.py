"""mo-lcs-envs: the multi-objective environments of the thesis *Learning Classifier Systems for
Multi-Objective Reinforcement Learning Problems*, with MO-Gymnasium conventions.

``import mo_lcs_envs`` registers every id of :data:`ENV_IDS` with Gymnasium, so that
``gymnasium.make("MOMaze4-v0")`` works; ``gymnasium.make("mo_lcs_envs:MOMaze4-v0")`` works without it.
"""

from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.registration import ENV_IDS, ENV_TABLE, GENERALIZATION_PAIRS, register_envs

__version__ = "0.1.0"

register_envs()

# SearchBudgetExceeded: what a CoinRun `pareto_front()` raises when its search exceeds its budget.
__all__ = [
    "ENV_IDS",
    "ENV_TABLE",
    "GENERALIZATION_PAIRS",
    "SearchBudgetExceeded",
    "__version__",
    "register_envs",
]
