"""The learning curve every agent's ``learn`` returns (docs/agents/index.md: it includes ``history.steps``)."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Any


@dataclass
class History:
    """The learning curve of one ``learn`` call: one entry per explore problem (episode).

    Every agent fills ``steps[i]``, the environment steps of problem ``i``, and ``returns[i]``, its
    discounted return: a float for the scalar agents (``XCS``, ``QLearning``), a vector for the others.
    The other lists are filled by the agents they concern and stay empty otherwise:

    - ``epsilon[i]``: the exploration rate at the end of problem ``i`` (``QLearning``,
      ``ParetoQLearning``);
    - ``exploit_steps[i]``, ``exploit_returns[i]``, ``exploit_weight[i]``: the exploit (test) problem run
      after problem ``i`` with ``explore_exploit`` and the weight index it used (the LCS agents);
    - ``population[i]``: the number of macro-classifiers after problem ``i`` (the LCS agents).
    """

    steps: list[int] = field(default_factory=list)
    returns: list[Any] = field(default_factory=list)
    epsilon: list[float] = field(default_factory=list)
    exploit_steps: list[int] = field(default_factory=list)
    exploit_returns: list[Any] = field(default_factory=list)
    exploit_weight: list[int] = field(default_factory=list)
    population: list[int] = field(default_factory=list)

    @property
    def total_steps(self) -> int:
        """Environment steps taken by explore and exploit problems together."""
        return int(sum(self.steps) + sum(self.exploit_steps))

    def __len__(self) -> int:
        return len(self.steps)


def progress_bar(done: int, total: int, history: History) -> None:
    """One line on stderr, redrawn in place: problems done, the last problem's steps (its exploit
    problem's when there is one) and the exploration rate when the agent records it."""
    width = 30
    filled = int(width * done / max(total, 1))
    last = history.exploit_steps[-1] if history.exploit_steps else history.steps[-1]
    epsilon = f", epsilon {history.epsilon[-1]:.3f}" if history.epsilon else ""
    sys.stderr.write(
        f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} problems, last {last} steps{epsilon}"
    )
    sys.stderr.flush()


def after_problem(
    agent: Any, problem: int, n_problems: int, history: History, callback: Any, progress: bool
) -> bool:
    """The end of every learning problem of every agent: redraw the progress bar, call
    ``callback(agent, problem, history)``, and end the bar's line after the last problem; False when
    the callback returned ``False`` (learning stops there)."""
    if progress:
        progress_bar(problem + 1, n_problems, history)
    go_on = callback is None or callback(agent, problem, history) is not False
    if progress and (not go_on or problem + 1 == n_problems):
        sys.stderr.write("\n")
    return go_on
