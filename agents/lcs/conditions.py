"""Classifier conditions: ternary bit-planes for binary observations, min-max intervals for integers.

A representation turns the observation space into a condition encoding: the observation in the form
matching compares, the genes the operators of :mod:`agents.lcs.genes` work on (its
:class:`~agents.lcs.records.Representation` record), the check of a loaded population's conditions,
and the readable form of ``rules()``.

- :class:`Ternary` (``MultiBinary``, binary ``Box``): ``{0, 1, #}`` per bit, stored as two bit-planes
  packed in ``uint64`` words, ``care`` (1 = the bit is specified) and ``value`` (the specified bit); a
  classifier matches ``x`` when ``(x ^ value) & care == 0`` in every word.
- :class:`Interval` (``MultiDiscrete``, integer ``Box``, ``Discrete`` as one integer): ``[l_i, u_i]``
  per attribute (thesis §4.2.2, the min-max representation of Stone & Bull); matches when
  ``l <= x <= u``. Covering draws ``l = x - R[0, s_0]``, ``u = x + R[0, s_0]``; mutation moves a bound by a
  random step of at most ``s_0`` and keeps the niche's observation inside; crossover exchanges bounds;
  a condition is more general when it contains the other.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from agents.lcs.genes import HASH
from agents.lcs.records import Representation

_NO_BOUNDS = np.zeros(1, dtype=np.int64)
_BIT = np.left_shift(np.uint64(1), np.arange(64, dtype=np.uint64))


def _describe(space: Any) -> str:
    return f"{type(space).__name__} {space!r}"


class Ternary:
    """``{0, 1, #}`` conditions over ``n_bits`` binary attributes, packed in ``n_words`` uint64 words."""

    kind = "ternary"

    def __init__(self, n_bits: int, shape: tuple[int, ...]) -> None:
        if n_bits < 1:
            raise TypeError("a binary observation space needs at least one bit")
        self.n_bits = int(n_bits)
        self.shape = tuple(shape)
        self.n_words = (self.n_bits + 63) // 64
        self.width = self.n_words  # columns of each condition plane
        self.dtype = np.uint64
        self.n_genes = self.n_bits
        self.record = Representation(True, self.n_genes, _NO_BOUNDS, _NO_BOUNDS)

    # -------------------------------------------------------------------------------- observations
    def raw(self, obs: Any) -> np.ndarray:
        """The observation as a flat int64 array of bits (raises ``ValueError`` on a non-binary one)."""
        values = np.asarray(obs).reshape(-1)
        # compared before the cast: 0.5 or 1.7 must not pass as a bit
        if values.size != self.n_bits or np.any((values != 0) & (values != 1)):
            raise ValueError(
                f"the agent's observation space is {self.n_bits} bits (0 or 1), got {obs!r} ({values.size} values): "
                "was the agent made (or saved) for another env or observation wrapper?"
            )
        return values.astype(np.int64)

    def pack(self, bits: np.ndarray) -> np.ndarray:
        """Pack 0/1 bits into uint64 words (bit ``i`` is bit ``i % 64`` of word ``i // 64``)."""
        padded = np.zeros(self.n_words * 64, dtype=np.uint64)
        padded[: self.n_bits] = bits.astype(np.uint64)
        return np.bitwise_or.reduce(padded.reshape(self.n_words, 64) * _BIT, axis=1)

    def unpack(self, words: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`pack`: 0/1 int64 bits."""
        bits = (words[:, None] & _BIT) != 0
        return bits.reshape(-1)[: self.n_bits].astype(np.int64)

    def encode(self, raw: np.ndarray) -> np.ndarray:
        """What matching compares against: the packed bits, as the int64 words the operators read."""
        return self.pack(raw).view(np.int64)

    # -------------------------------------------------------------------------------- genes
    def genes(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The condition as one gene per bit: 0, 1 or ``HASH``."""
        care = self.unpack(a)
        return np.where(care == 1, self.unpack(b), HASH)

    def from_genes(self, genes: np.ndarray):
        care = (genes != HASH).astype(np.int64)
        return self.pack(care), self.pack(np.where(care == 1, genes, 0))

    def check_conditions(self, a: np.ndarray, b: np.ndarray) -> None:
        """A ``ValueError`` unless loaded conditions are ones this representation makes: no care bit
        past the last attribute, and a value bit only where the care bit is set."""
        unused = ~self.pack(np.ones(self.n_bits, dtype=np.int64))
        if ((a & unused) != 0).any():
            raise ValueError(
                f"saved conditions have care bits past the {self.n_bits} bits of the observation"
            )
        if ((b & ~a) != 0).any():
            raise ValueError("saved conditions have value bits under don't-care ('#') positions")

    def text(self, a: np.ndarray, b: np.ndarray) -> str:
        """The condition as ``01#1...``, one char per bit in observation order."""
        return "".join("#" if g == HASH else str(int(g)) for g in self.genes(a, b))


class Interval:
    """``[l_i, u_i]`` conditions over integer attributes bounded by ``low`` and ``high`` (inclusive)."""

    kind = "interval"

    def __init__(self, low: np.ndarray, high: np.ndarray, shape: tuple[int, ...], scalar: bool) -> None:
        self.low = np.asarray(low, dtype=np.int64).reshape(-1)
        self.high = np.asarray(high, dtype=np.int64).reshape(-1)
        self.shape = tuple(shape)
        self.scalar = bool(scalar)  # a Discrete space: the observation is one Python int
        self.n_attributes = self.low.size
        self.width = self.n_attributes
        self.dtype = np.int64
        self.n_genes = 2 * self.n_attributes  # l_0, u_0, l_1, u_1, ...
        self.record = Representation(False, self.n_genes, self.low, self.high)

    def raw(self, obs: Any) -> np.ndarray:
        x = np.asarray(obs).reshape(-1)
        integral = x.dtype.kind in "iub" or (x.dtype.kind == "f" and bool(np.all(x == np.round(x))))
        if x.size != self.n_attributes or not integral:
            raise ValueError(
                f"the agent's observation space is {self.n_attributes} integers, got {obs!r} ({x.size} values): "
                "was the agent made (or saved) for another env or observation wrapper?"
            )
        if np.any(x < self.low) or np.any(x > self.high):
            # covering clips to the space, so such an input would never be matched (and learn would loop)
            raise ValueError(
                f"observation {obs!r} is outside the agent's observation space (bounds {self.low.tolist()} "
                f"to {self.high.tolist()})"
            )
        return x.astype(np.int64)

    def encode(self, raw: np.ndarray) -> np.ndarray:
        """What matching compares against: the integers themselves."""
        return raw

    def check_conditions(self, a: np.ndarray, b: np.ndarray) -> None:
        """A ``ValueError`` unless every loaded interval lies in the space, lower bound first."""
        if ((a < self.low) | (b > self.high) | (a > b)).any():
            raise ValueError(
                f"saved conditions have an interval outside the space (bounds {self.low.tolist()} to "
                f"{self.high.tolist()}) or with its lower bound above its upper one"
            )

    def genes(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.stack([a, b], axis=1).reshape(-1)

    def from_genes(self, genes: np.ndarray):
        pairs = genes.reshape(-1, 2)
        return pairs[:, 0].copy(), pairs[:, 1].copy()

    def text(self, a: np.ndarray, b: np.ndarray) -> str:
        """The condition as ``[l0,u0] [l1,u1]``; a full-range attribute reads ``#``."""
        parts = []
        for lo, hi, low, high in zip(a, b, self.low, self.high, strict=True):
            parts.append("#" if lo == low and hi == high else f"[{int(lo)},{int(hi)}]")
        return " ".join(parts)


_MAX_BOUND = 2**61  # interval bounds, and spans ``high - low + 1``, stay inside int64


def _is_integer_dtype(dtype: Any) -> bool:
    return np.issubdtype(dtype, np.integer) or np.issubdtype(dtype, np.bool_)


def representation_for(space: Any) -> Ternary | Interval:
    """The condition representation of an observation space (ternary for binary inputs, thesis §4.2.2's
    intervals for integers), or ``TypeError``."""
    if isinstance(space, spaces.MultiBinary):
        return Ternary(int(np.prod(space.shape)), tuple(space.shape))
    if isinstance(space, spaces.Box):
        if not _is_integer_dtype(space.dtype):
            raise TypeError(
                f"cannot build classifier conditions for the continuous observation space {_describe(space)}; "
                "discretise it first (e.g. mo_lcs_envs.wrappers.DiscretizeObservation)"
            )
        low, high = space.low.reshape(-1), space.high.reshape(-1)
        # Python ints: int64 would wrap a uint64 bound, and ``high - low + 1`` (generality) must fit
        if any(abs(int(bound)) > _MAX_BOUND for bound in (*low, *high)):
            raise TypeError(
                f"the integer space {_describe(space)} is too wide for interval conditions: each attribute's "
                "bounds must lie within +-2**61"
            )
        if np.all(low == 0) and np.all(high == 1):
            return Ternary(low.size, tuple(space.shape))
        return Interval(low, high, tuple(space.shape), scalar=False)
    if isinstance(space, spaces.MultiDiscrete):
        start = np.asarray(getattr(space, "start", np.zeros_like(space.nvec)))
        nvec = np.asarray(space.nvec)
        return Interval(start, start + nvec - 1, tuple(nvec.shape), scalar=False)
    if isinstance(space, spaces.Discrete):
        start = int(space.start)
        return Interval(np.array([start]), np.array([start + int(space.n) - 1]), (), scalar=True)
    raise TypeError(
        f"classifier systems read MultiBinary, MultiDiscrete, Discrete or integer Box observations, "
        f"not {_describe(space)}"
    )
