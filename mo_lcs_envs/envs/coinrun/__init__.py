"""CoinRun (thesis chapter 5) in layers: ``engine`` (one engine step of the physics), ``search``
(decisions and the search over them), ``tasks`` (reward rules), ``observations`` (what the agent sees),
``census`` (the aliasing census of an observation) and ``env`` (the Gymnasium envs); ``levels`` checks
levels, whose data live in ``mo_lcs_envs.maps.coinrun_levels``."""

from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.envs.coinrun.census import Aliasing, Route, SharedObservation
from mo_lcs_envs.envs.coinrun.env import CoinRun, MOCoinRun
from mo_lcs_envs.envs.coinrun.search import DEFAULT_SUB_ACTIONS, clear_front_cache

__all__ = [
    "DEFAULT_SUB_ACTIONS",
    "Aliasing",
    "CoinRun",
    "MOCoinRun",
    "Route",
    "SearchBudgetExceeded",
    "SharedObservation",
    "clear_front_cache",
]
