"""The classifier-system core shared by every LCS agent (XCS, MOXCS): conditions, population arrays,
the compiled/numpy kernels and Butz & Wilson's algorithm."""

from agents.history import History
from agents.lcs.agent import LCSAgent
from agents.lcs.conditions import Interval, Ternary, representation_for
from agents.lcs.core import ClassifierSystem
from agents.lcs.population import Population
from agents.lcs.tables import Explanation, RuleTable

__all__ = [
    "ClassifierSystem",
    "Explanation",
    "History",
    "Interval",
    "LCSAgent",
    "Population",
    "RuleTable",
    "Ternary",
    "representation_for",
]
