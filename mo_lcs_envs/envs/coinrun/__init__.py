"""CoinRun (thesis chapter 5) in four layers: ``engine`` (one engine step of the physics), ``search``
(decisions and the search over them), ``tasks`` (reward rules) and ``env`` (the Gymnasium envs);
``levels`` checks levels, whose data live in ``mo_lcs_envs.maps.coinrun_levels``."""

from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.envs.coinrun.env import CoinRun, MOCoinRun
from mo_lcs_envs.envs.coinrun.search import DEFAULT_SUB_ACTIONS, clear_front_cache

__all__ = ["DEFAULT_SUB_ACTIONS", "CoinRun", "MOCoinRun", "SearchBudgetExceeded", "clear_front_cache"]
