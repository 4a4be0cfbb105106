"""The classifier population as a struct of arrays with macro-classifiers (numerosity).

One row (slot) per macro-classifier; ``num[slot] == 0`` marks a free slot. The arrays are allocated for
``min(n, initial)`` slots and doubled when full, never beyond ``n + slack`` (the bound N on the sum of
numerosities also bounds the number of macro-classifiers; ``slack`` covers the children a GA inserts
before deletion restores the bound). ``uid`` identifies the classifier in a slot: sets hold slots and
their uids, so a slot freed and reused by another classifier is never mistaken for the old one. The
operators see the arrays as one :class:`~agents.lcs.records.Classifiers` record (:attr:`record`).
"""

from __future__ import annotations

import numpy as np

from agents.lcs.classifiers import Newcomer
from agents.lcs.records import Classifiers

INITIAL_SLOTS = 1024
SLACK = 4

# Array fields: name -> (columns: None = one value per slot, "k" = one per objective, "w" = condition
# width; dtype). The conditions are stored in the representation's dtype (uint64 bit planes or int64
# bounds) and seen by the operators as int64. Their meaning: ``records.Classifiers``.
FIELDS: dict[str, tuple[str | None, type]] = {
    "cond_a": ("w", np.int64),
    "cond_b": ("w", np.int64),
    "action": (None, np.int64),
    "weight": (None, np.int64),
    "num": (None, np.int64),
    "exp": (None, np.int64),
    "ts": (None, np.int64),
    "asz": (None, np.float64),
    "p": ("k", np.float64),
    "eps": ("k", np.float64),
    "fit": ("k", np.float64),
    "uid": (None, np.int64),
}


class Population:
    """Fixed-bound struct-of-arrays population; see the module docstring."""

    def __init__(self, cond_width: int, cond_dtype: type, n_objectives: int, n_max: int) -> None:
        self.cond_width = int(cond_width)
        self.cond_dtype = cond_dtype
        self.k = int(n_objectives)
        self.n_max = int(n_max)
        self.capacity_max = self.n_max + SLACK
        # counter[0]: the next uid; counter[1]: the high-water mark, one past the highest slot ever
        # filled. Slots are filled lowest first, so the scans of every step (matching, the identical
        # check, deletion) stop there instead of at the capacity, which doubling leaves half empty.
        self.counter = np.array([1, 0], dtype=np.int64)
        self._set({name: np.zeros(self._shape(cols, min(self.capacity_max, INITIAL_SLOTS)),
                                  dtype=self._dtype(name, dtype)) for name, (cols, dtype) in FIELDS.items()})  # fmt: skip

    # ---------------------------------------------------------------------------------- storage
    def _shape(self, cols: str | None, rows: int) -> tuple[int, ...]:
        if cols is None:
            return (rows,)
        return (rows, self.k if cols == "k" else self.cond_width)

    def _dtype(self, name: str, dtype: type) -> type:
        return self.cond_dtype if name in ("cond_a", "cond_b") else dtype

    def _set(self, arrays: dict[str, np.ndarray]) -> None:
        """Take new arrays, and the record and plain tuple the operators read them through."""
        for name, value in arrays.items():
            setattr(self, name, value)
        views = {name: getattr(self, name) for name in FIELDS}
        views["cond_a"], views["cond_b"] = self.cond_a.view(np.int64), self.cond_b.view(np.int64)
        self.record = Classifiers(**views, counter=self.counter)
        self.plain = tuple(self.record)  # what ``steps.step_from_python`` takes

    @property
    def next_uid(self) -> int:
        return int(self.counter[0])

    @next_uid.setter
    def next_uid(self, value: int) -> None:
        self.counter[0] = int(value)

    @property
    def high_water(self) -> int:
        """One past the highest slot filled so far: every occupied slot lies below it."""
        return int(self.counter[1])

    def ensure_room(self, slots: int) -> None:
        """Grow until ``slots`` slots are free, or to the largest capacity (which always has room)."""
        if self.num.shape[0] - self.counter[1] >= slots:  # the slots above the high-water mark are free
            return
        while self.capacity - int(np.count_nonzero(self.num)) < slots and self.capacity < self.capacity_max:
            self._grow()

    @property
    def capacity(self) -> int:
        return int(self.num.shape[0])

    def _grow(self) -> None:
        rows = min(self.capacity_max, 2 * self.capacity)
        if rows <= self.capacity:
            raise RuntimeError("population overflow: more macro-classifiers than N + slack")
        grown = {}
        for name, (cols, dtype) in FIELDS.items():
            old = getattr(self, name)
            grown[name] = np.zeros(self._shape(cols, rows), dtype=self._dtype(name, dtype))
            grown[name][: old.shape[0]] = old
        self._set(grown)

    # ---------------------------------------------------------------------------------- bookkeeping
    def active(self) -> np.ndarray:
        """The occupied slots, in slot order."""
        return np.flatnonzero(self.num > 0)

    def micro_size(self) -> int:
        """The sum of numerosities (the number of micro-classifiers), bounded by N."""
        return int(self.num.sum())

    def macro_size(self) -> int:
        return int(np.count_nonzero(self.num))

    def add(self, new: Newcomer, ts: int = 0, num: int = 1, exp: int = 0) -> int:
        """Write ``new`` into the lowest free slot (growing the arrays if none is free) with numerosity
        ``num``, experience ``exp`` and time stamp ``ts``; return the slot."""
        if not (self.num == 0).any():
            self._grow()
        slot = int(np.flatnonzero(self.num == 0)[0])
        for name in ("cond_a", "cond_b", "action", "weight", "p", "eps", "fit", "asz"):
            getattr(self, name)[slot] = getattr(new, name)
        self.num[slot], self.exp[slot], self.ts[slot] = num, exp, ts
        self.uid[slot] = self.next_uid
        self.next_uid += 1
        self.counter[1] = max(self.high_water, slot + 1)
        return slot

    def remove(self, slot: int) -> None:
        self.num[slot] = 0
        self.uid[slot] = 0

    def valid(self, slots: np.ndarray, uids: np.ndarray) -> np.ndarray:
        """The slots of a set whose classifiers still exist (deletion may have freed or reused some)."""
        keep = self.uid[slots] == uids
        return slots if keep.all() else slots[keep]

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field at its current capacity (for ``save``)."""
        return {name: getattr(self, name) for name in FIELDS}

    def restore(self, arrays: dict[str, np.ndarray], next_uid: int) -> None:
        """Take the arrays ``arrays()`` saved; a ``ValueError`` if their shapes do not fit this population."""
        rows = np.shape(arrays["num"])[0] if np.ndim(arrays["num"]) == 1 else -1
        for name, (cols, _) in FIELDS.items():
            expected = self._shape(cols, rows)
            if rows < 0 or np.shape(arrays[name]) != expected or rows > self.capacity_max:
                raise ValueError(
                    f"population array {name!r} has shape {np.shape(arrays[name])}, expected {expected} "
                    f"(at most {self.capacity_max} rows)"
                )
        self._set({name: np.array(arrays[name], dtype=self._dtype(name, FIELDS[name][1])) for name in FIELDS})
        self.next_uid = int(next_uid)
        live = np.flatnonzero(self.num)
        self.counter[1] = int(live[-1]) + 1 if live.size else 0
