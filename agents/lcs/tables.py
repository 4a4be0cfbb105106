"""Readable views of a classifier system: the rule table of ``rules()`` and the report of ``explain()``."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def _fmt(value: Any) -> str:
    if isinstance(value, np.ndarray) and value.ndim > 1:  # a set of vectors (ParetoXCS' PA(s, a))
        return ", ".join(_fmt(row) for row in value)
    if isinstance(value, np.ndarray):
        return (
            "(" + ", ".join(_fmt(v) for v in value.tolist()) + ")" if value.size > 1 else _fmt(value.item())
        )
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


@dataclass(frozen=True)
class RuleTable:
    """The classifiers as rows (one dict each), printable as an aligned text table.

    Columns: ``id`` (population slot), ``condition`` (``01#1...`` or ``[l,u]`` intervals), ``action`` (its
    name), ``weight`` (MOXCS: the weight vector the rule serves), ``prediction``, ``error``, ``fitness``
    (vectors for MOXCS), ``numerosity`` and ``experience``.
    """

    columns: tuple[str, ...]
    rows: tuple[dict[str, Any], ...] = field(default=())

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.rows)

    def __getitem__(self, i: int) -> dict[str, Any]:
        return self.rows[i]

    def column(self, name: str) -> list[Any]:
        """One column as a list."""
        return [row[name] for row in self.rows]

    def head(self, n: int = 10) -> RuleTable:
        """The first ``n`` rows."""
        return RuleTable(self.columns, self.rows[:n])

    def __str__(self) -> str:
        return render(self.columns, [[_fmt(row[c]) for c in self.columns] for row in self.rows])

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:  # IPython shows the table
        printer.text(str(self))


def render(columns: Sequence[str], cells: Sequence[Sequence[str]]) -> str:
    """Columns padded to their widest cell, numbers right-aligned."""
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(columns)]
    numeric = [all(_is_number(row[i]) for row in cells) for i in range(len(columns))]

    def line(values: Sequence[str]) -> str:
        return "  ".join(
            v.rjust(w) if num else v.ljust(w) for v, w, num in zip(values, widths, numeric, strict=True)
        ).rstrip()

    return "\n".join([line(columns), line(["-" * w for w in widths]), *(line(row) for row in cells)])


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class Explanation:
    """Why the agent acts as it does in one observation: the matching rules and the prediction array.

    ``prediction_array[w][a]`` is the fitness-weighted prediction (a vector for MOXCS) of action ``a``
    for weight ``w`` (one weight for XCS); ``scores[w][a]`` the scalarised value the greedy choice
    maximises; ``action`` the chosen action, numbered as the env's (``action_start`` + its index in
    ``action_names``; for the weights asked for, or the internal weight ``w``); ``array_label`` what a
    ``prediction_array`` entry is (ParetoXCS: the best vector of the set PA(s, a)).
    """

    observation: str
    rules: RuleTable
    action_names: tuple[str, ...]
    weights: np.ndarray
    prediction_array: np.ndarray
    scores: np.ndarray
    action: int
    note: str = ""
    array_label: str = "fitness-weighted prediction per action"
    action_start: int = 0  # ``Discrete.start`` of the action space

    def __str__(self) -> str:
        lines = [
            f"observation: {self.observation}",
            f"matching rules: {len(self.rules)}",
            str(self.rules),
            "",
        ]
        header = ["weight", *self.action_names, "chosen"]
        cells = []
        for w in range(self.prediction_array.shape[0]):
            best = int(np.where(np.isnan(self.scores[w]), -np.inf, self.scores[w]).argmax())
            row = [_fmt(self.weights[w])]
            for a in range(len(self.action_names)):
                v = self.prediction_array[w, a]
                row.append("-" if np.isnan(v).all() else _fmt(v))
            row.append(self.action_names[best])
            cells.append(row)
        lines.append(f"prediction array ({self.array_label}):")
        lines.append(render(header, cells))
        lines.append("")
        name = self.action_names[self.action - self.action_start]
        lines.append(f"action: {name}" + (f" ({self.note})" if self.note else ""))
        return "\n".join(lines)
