"""CoinRun (thesis chapter 5): one pure-Python engine (``engine``), the envs (``env``), levels in
``mo_lcs_envs.maps.coinrun_levels``."""

from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.envs.coinrun.env import DEFAULT_SUB_ACTIONS, CoinRun, MOCoinRun

__all__ = ["DEFAULT_SUB_ACTIONS", "CoinRun", "MOCoinRun", "SearchBudgetExceeded"]
