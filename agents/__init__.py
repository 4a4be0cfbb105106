"""Baseline agents for mo-lcs-envs: the classifier systems XCS, MOXCS and ParetoXCS (thesis chapters 2.6.4,
4 and 3), Pareto Q-learning (the chapter 4 baseline) and tabular Q-learning (the chapter 6 baseline).

The agents see only the Gymnasium API (spaces, ``reset``, ``step``) and the reward dimension; this
package never imports :mod:`mo_lcs_envs`. Hot loops run compiled with numba when it is installed
(``pip install mo-lcs-envs[fast]``), else on a pure-numpy path (``MO_LCS_NO_NUMBA=1`` forces it); the
choice is :mod:`agents.lcs.backend`'s, for every agent. The five configs and the thesis' presets are in
:mod:`agents.config`.
"""

from agents.config import MOXCSConfig, ParetoQLearningConfig, ParetoXCSConfig, QLearningConfig, XCSConfig
from agents.history import History
from agents.moxcs import MOXCS
from agents.pareto_xcs import ParetoXCS
from agents.pql import ParetoQLearning
from agents.q_learning import QLearning
from agents.xcs import XCS

__all__ = [
    "MOXCS",
    "XCS",
    "History",
    "MOXCSConfig",
    "ParetoQLearning",
    "ParetoQLearningConfig",
    "ParetoXCS",
    "ParetoXCSConfig",
    "QLearning",
    "QLearningConfig",
    "XCSConfig",
]
