"""Observation wrappers that turn a continuous observation into the LCS view of thesis chapter 6.

The thesis' XCS and MOXCS read Mountain Car in two stages (§6.3.1-§6.3.2):

1. :class:`DiscretizeObservation` buckets each continuous variable into equal-width bins: 12 position
   bins of width 0.15 from -1.2 (Table 6.1) and 20 velocity bins of width 0.007 from -0.07 (Table 6.2).
   The intervals are open on the left, ``(a, b]``, and the lowest bin also takes the exact minimum, so
   ``(-1.2, -1.05]`` is position bin 0 and ``-1.2`` itself is bin 0 too. The result is a
   ``MultiDiscrete([12, 20])`` observation.
2. :class:`BinaryObservation` writes each integer as a fixed-width binary code, most significant bit
   first, and concatenates them: 5 bits each for Mountain Car, ``MultiBinary(10)``, the condition of a
   classifier.

Worked example (thesis Fig 6.2): position -0.25 lies in ``(-0.3, -0.15]``, bin 6, and velocity 0.029 in
``(0.028, 0.035]``, bin 14, so the code is ``00110 01110`` = ``0011001110``. The thesis' Fig 6.2 prints
bin 5 (code ``0010101110``) for -0.25, which contradicts its own Table 6.1; the table wins here.

>>> from mo_lcs_envs.envs.mountain_car import MOMountainCarZeroThrottle
>>> env = BinaryObservation(DiscretizeObservation(MOMountainCarZeroThrottle()))
>>> env.observation_space
MultiBinary(10)
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.spaces import Box, Discrete, MultiBinary, MultiDiscrete
from numpy.typing import ArrayLike, NDArray

__all__ = ["BinaryObservation", "DiscretizeObservation"]

# Position and velocity bins of thesis Tables 6.1 and 6.2.
THESIS_MOUNTAIN_CAR_BINS = (12, 20)


def _is_int(value: object) -> bool:
    """True for Python and numpy integers, but not bools (a bool is almost always a caller's mistake)."""
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, (bool, np.bool_))


def _typed_bound(value: np.floating[Any]) -> float:
    """The shortest decimal that rounds to ``value`` in its own dtype, as a Python float.

    A ``float32`` Box stores -1.2 as -1.2000000476837158; spacing edges from that value puts some of
    them one float32 ulp away from ``float32(-1.05)``, so an observation exactly at the table's edge
    would land in the upper bin. Recovering the decimal the bound was written as (-1.2) and casting
    the edges computed from it gives exactly the float32 edges of Tables 6.1-6.2.
    """
    return float(np.format_float_positional(value, unique=True, trim="-"))


class DiscretizeObservation(
    gym.ObservationWrapper[NDArray[np.int64], Any, NDArray[Any]], gym.utils.RecordConstructorArgs
):
    """Map a 1-D ``Box`` observation to equal-width bin indices, ``MultiDiscrete(bins)`` (thesis §6.3.1).

    Each dimension ``d`` with bounds ``[low_d, high_d]`` is cut into ``bins[d]`` intervals of equal width,
    open on the left, ``(a, b]``, the lowest one also taking ``low_d`` itself (thesis Tables 6.1-6.2).
    The default ``bins=(12, 20)`` is the thesis' Mountain Car setting: position bins
    ``(-1.2, -1.05], (-1.05, -0.9], ..., (0.45, 0.6]`` numbered 0-11 and velocity bins
    ``(-0.07, -0.063], ..., (0.063, 0.07]`` numbered 0-19. (The thesis' text names the first velocity
    bin ``(-0.07, -0.06]``; Table 6.2 and the 0.007 width say ``(-0.07, -0.063]``.)

    The inner edges are computed once and cast to the observation's dtype, so a ``float32`` value exactly
    at an edge (``np.float32(-1.05)``) falls in the lower bin, as the tables say. Thesis Fig 6.2 puts
    position -0.25 in bin 5; Table 6.1 puts it in ``(-0.3, -0.15]``, bin 6, and the table wins.
    Values outside the bounds are clipped into the outer bins.

    Args:
        env: an env whose observation space is a 1-D ``Box`` with finite bounds.
        bins: the number of bins, an int applied to every dimension or one positive int per dimension.

    Attributes:
        bins: the number of bins per dimension, a tuple of ints.
        edges: per dimension, the ``bins[d] - 1`` inner edges in the observation's dtype; bin ``i`` is
            ``(edges[d][i - 1], edges[d][i]]``.
    """

    def __init__(self, env: gym.Env[Any, Any], bins: int | Sequence[int] = THESIS_MOUNTAIN_CAR_BINS) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, bins=bins)
        gym.ObservationWrapper.__init__(self, env)
        space = env.observation_space
        if not isinstance(space, Box):
            raise TypeError(f"DiscretizeObservation needs a Box observation space, got {space!r}")
        if len(space.shape) != 1:
            raise ValueError(
                f"DiscretizeObservation needs a 1-D Box observation space, got shape {space.shape}"
            )
        if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
            raise ValueError(f"DiscretizeObservation needs finite Box bounds, got {space!r}")
        if not np.all(space.low < space.high):
            raise ValueError(f"DiscretizeObservation needs low < high in every dimension, got {space!r}")
        n_dims = space.shape[0]
        self.bins: tuple[int, ...] = self._validated_bins(bins, n_dims)

        # Edges live in the observation's dtype so that the comparison is the one the tables describe;
        # an integer Box is compared in float64 (its edges are not integers).
        self._dtype = space.dtype if np.issubdtype(space.dtype, np.floating) else np.dtype(np.float64)
        self.edges: list[NDArray[Any]] = []
        for d, n in enumerate(self.bins):
            low = _typed_bound(space.low[d])
            high = _typed_bound(space.high[d])
            inner = low + (high - low) * np.arange(1, n, dtype=np.float64) / n
            self.edges.append(inner.astype(self._dtype))
        self.observation_space = MultiDiscrete(np.array(self.bins, dtype=np.int64), dtype=np.int64)

    @staticmethod
    def _validated_bins(bins: int | Sequence[int], n_dims: int) -> tuple[int, ...]:
        if _is_int(bins):
            counts = (int(bins),) * n_dims  # type: ignore[arg-type]
        elif isinstance(bins, (Sequence, np.ndarray)) and not isinstance(bins, str):
            if len(bins) != n_dims or not all(_is_int(b) for b in bins):
                raise ValueError(
                    f"bins must be an int or a sequence of {n_dims} ints (one per observation dimension), "
                    f"got {bins!r}"
                )
            counts = tuple(int(b) for b in bins)
        else:
            raise ValueError(f"bins must be an int or a sequence of {n_dims} ints, got {bins!r}")
        if any(c < 1 for c in counts):
            raise ValueError(f"bins must be positive, got {bins!r}")
        return counts

    def bin_of(self, obs: ArrayLike) -> NDArray[np.int64]:
        """The bin index of every dimension of ``obs``, an ``int64`` array of shape ``(n_dims,)``."""
        x = np.asarray(obs, dtype=self._dtype)
        if x.shape != (len(self.bins),):
            raise ValueError(f"expected an observation of shape ({len(self.bins)},), got shape {x.shape}")
        if np.any(np.isnan(x)):
            raise ValueError(f"cannot discretize an observation containing NaN: {obs!r}")
        # side="left" counts the edges strictly below x: an x equal to an edge stays in the lower bin,
        # i.e. the intervals are (a, b]. Below the first edge (the minimum included, or anything
        # smaller) gives 0 and above the last gives bins - 1, which is the clipping into the outer bins.
        return np.array(
            [np.searchsorted(edges, x[d], side="left") for d, edges in enumerate(self.edges)],
            dtype=np.int64,
        )

    def observation(self, observation: NDArray[Any]) -> NDArray[np.int64]:
        """Discretize one observation (see :meth:`bin_of`)."""
        return self.bin_of(observation)


class BinaryObservation(gym.ObservationWrapper[NDArray[np.int8], Any, Any], gym.utils.RecordConstructorArgs):
    """Write each integer of a ``MultiDiscrete`` observation as a fixed-width binary code (thesis §6.3.2).

    Every integer (its offset from the space's ``start``) becomes ``bits`` binary digits, most
    significant bit first, and the codes are concatenated in dimension order, giving
    ``MultiBinary(n_dims * bits)`` as ``int8``. ``bits`` defaults to the fewest bits covering the largest
    ``nvec - 1`` over all dimensions, so every dimension shares one width: 5 bits for the thesis'
    ``(12, 20)`` Mountain Car bins, ``MultiBinary(10)``. A ``Discrete`` space is treated as one integer.

    The thesis' Fig 6.2 example, position -0.25 and velocity 0.029, is bins ``(6, 14)`` by Tables
    6.1-6.2 and code ``0011001110`` (Fig 6.2 itself prints bin 5 and ``0010101110``; the table wins).

    Args:
        env: an env whose observation space is a 1-D ``MultiDiscrete`` or a ``Discrete``.
        bits: the code width per integer; ``None`` for the fewest bits that cover every dimension.

    Attributes:
        bits: the code width per integer.
    """

    def __init__(self, env: gym.Env[Any, Any], bits: int | None = None) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, bits=bits)
        gym.ObservationWrapper.__init__(self, env)
        space = env.observation_space
        if isinstance(space, MultiDiscrete):
            if space.nvec.ndim != 1:
                raise ValueError(f"BinaryObservation needs a 1-D MultiDiscrete space, got {space!r}")
            nvec = space.nvec.astype(np.int64)
            start = space.start.astype(np.int64)
        elif isinstance(space, Discrete):
            nvec = np.array([space.n], dtype=np.int64)
            start = np.array([space.start], dtype=np.int64)
        else:
            raise TypeError(
                f"BinaryObservation needs a MultiDiscrete or Discrete observation space, got {space!r}"
            )
        self._nvec = nvec
        self._start = start
        # At least one bit, so that a dimension with a single value still has a (constant) code.
        needed = max(1, int(nvec.max() - 1).bit_length())
        if bits is None:
            bits = needed
        elif not _is_int(bits) or bits < 1:
            raise ValueError(f"bits must be a positive int or None, got {bits!r}")
        elif bits < needed:
            raise ValueError(
                f"bits={bits} is too small for nvec {nvec.tolist()}: the largest value {int(nvec.max() - 1)} "
                f"needs {needed} bits"
            )
        self.bits: int = int(bits)
        # Shifts for the most significant bit first.
        self._shifts = np.arange(self.bits - 1, -1, -1, dtype=np.int64)
        self.observation_space = MultiBinary(len(nvec) * self.bits)

    def encode(self, ints: ArrayLike) -> NDArray[np.int8]:
        """The concatenated binary code of one observation of the wrapped space."""
        values = np.asarray(ints).reshape(-1)
        if values.shape != self._nvec.shape or not np.issubdtype(values.dtype, np.integer):
            raise ValueError(f"expected {len(self._nvec)} integers, got {ints!r}")
        offsets = values.astype(np.int64) - self._start
        if np.any(offsets < 0) or np.any(offsets >= self._nvec):
            raise ValueError(
                f"observation {ints!r} is outside the wrapped space {self.env.observation_space!r}"
            )
        return ((offsets[:, None] >> self._shifts) & 1).astype(np.int8).reshape(-1)

    def observation(self, observation: Any) -> NDArray[np.int8]:
        """Encode one observation (see :meth:`encode`)."""
        return self.encode(observation)
