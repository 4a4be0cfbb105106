"""The classifier-system core that XCS, MOXCS and ParetoXCS share (Butz & Wilson 2001; thesis ch 2-4).

::

    agents.XCS      agents.MOXCS      agents.ParetoXCS        spaces, config, act / track / front
          \\              |                 /
    LCSAgent, VectorLCSAgent     agent.py    learn, rules, explain, save, load  (files.py, tables.py)
                  |
    ClassifierSystem             core.py     the explore/exploit loop, in Python: one call of
                  |                          steps.step per env step; ParetoClassifierSystem
                  |                          (pareto_core.py, pareto_sets.py) adds eq 3.1-3.6
                  v
    records.py   NamedTuples numba compiles as structs, shared with Python (no copies):
                 Classifiers (the population's arrays, kept by population.Population), Representation
                 (from conditions.Ternary / Interval), Params (the config), Draws (the uniform
                 stream), Objectives (weights, payoff range, z*), Situation and Previous (one step)
                  |
    operators    one source for both paths (backend.kernel), Butz & Wilson's procedures:
                 steps.py        step, learn_set, SELECT ACTION, scalarise (eq 4.1)
                 classifiers.py  GENERATE MATCH SET with covering, INSERT, DELETE, subsumption
                 ga.py           RUN GA, SELECT OFFSPRING, children, MOXCS's neighbour update
                 genes.py        a condition's genes: covering, crossover, mutation, generality
                  |
    kernels.py   the population scans, twice: a numpy expression (Python) and a loop (numba,
                 backend.loop_of), adding in the same order: the paths agree bit for bit
                  |
    backend.py   the one switch: numba unless MO_LCS_NO_NUMBA=1 or numba is missing; pick() gives a
                 kernel's form in use; a cache stamped with all the sources; the background compile
                 (_warmup.py), after which an agent moves to numba at its next problem

Randomness enters the operators only as Draws, blocks of the agent's generator read in order, so a seed
fixes the run on either path.
"""

from agents.history import History
from agents.lcs.agent import LCSAgent
from agents.lcs.conditions import Interval, Ternary, representation_for
from agents.lcs.core import ClassifierSystem, Weighting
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
    "Weighting",
    "representation_for",
]
