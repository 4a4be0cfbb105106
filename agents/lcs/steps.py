"""The sequential operators of the core, written once and run twice: compiled by numba, or as Python.

Covering, selection, crossover, mutation, GA and action-set subsumption, insertion with the
identical-classifier check, deletion and the MOXCS neighbour update are loops over a handful of
classifiers with random draws in between, so they cannot be one vectorised expression. They are written
here once, as scalar code that numba compiles (:data:`COMPILED`) and Python runs as it is over the
vectorised numpy primitives of :mod:`agents.lcs.kernels` (:data:`PYTHON`). Both versions execute the
same arithmetic in the same order and draw the same random numbers (uniform draws only, read in order
from blocks of the agent's one ``np.random.Generator``: :class:`UniformStream`), so the two paths stay
bit-identical (``tests/test_lcs_backend.py``). ``step`` is everything between two env steps, so a
problem costs one compiled call per step.

The population is passed as the tuple ``P = (cond_a, cond_b, action, weight, num, exp, ts, asz, p,
eps, fit, uid, counter)`` of :class:`~agents.lcs.population.Population` (conditions as ``int64`` views;
``counter[0]`` is the next uid, ``counter[1]`` the high-water mark below which every occupied slot lies,
where the population scans stop). The representation is ``R = (ternary, n_genes, low, high)`` and the
configuration the float vector of :func:`params`. The caller guarantees free slots for every classifier
a call may add (``Population.ensure_room``; covering, whose count is open, returns ``done = False``
when it runs out): numba cannot grow the arrays.

The operators themselves live as top-level functions in :mod:`agents.lcs._operators`, and that one file
is run twice: imported normally it is :data:`PYTHON`; loaded a second time as
``agents.lcs._operators_numba`` with ``COMPILE = True`` it is :data:`COMPILED`, whose every operator numba
compiles and caches on disk (a closure could not be cached: see that module). Without numba
:data:`COMPILED` is None.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from agents.config import CHILD_INITIALS
from agents.lcs import _operators, backend, kernels
from agents.lcs._operators import (  # noqa: F401 - re-exported: callers read them from here
    ACCRUED,
    ALPHA,
    AS_SUB,
    BETA,
    CHI,
    CHILD_AVERAGED,
    CHILD_CROSSOVER,
    CHILD_ERROR,
    CHILD_INIT,
    DELTA,
    EPS0,
    EPS_I,
    F_I,
    GA_SUB,
    HASH,
    MU,
    N_MAX,
    N_PARAMS,
    NEIGHBOUR,
    NORM_ERR,
    NU,
    P_HASH,
    P_I,
    S_0,
    TAU,
    TCHEBY,
    THETA_DEL,
    THETA_GA,
    THETA_MNA,
    THETA_SUB,
    TOURNAMENT,
)  # fmt: skip

CHILD_CODES = dict(zip(CHILD_INITIALS, (CHILD_AVERAGED, CHILD_CROSSOVER, CHILD_ERROR), strict=True))
"""The config's ``child_initial`` names (:data:`agents.config.CHILD_INITIALS`), and the codes
``_operators.reproduce`` reads."""


def params(cfg: Any, theta_mna: int, normalise_errors: bool) -> np.ndarray:
    """The config as the float vector the operators read (indices above). When any of ``p_I``,
    ``epsilon_I`` and ``F_I`` is per objective (a tuple), ``3 k`` entries follow the named ones: the ``k``
    values of each in turn (``_operators.initial_values``)."""
    initial = (cfg.p_i, cfg.epsilon_i, cfg.f_i)
    per_objective = [np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in initial]
    k = max(v.size for v in per_objective)
    extra = np.concatenate([np.broadcast_to(v, k) for v in per_objective]) if k > 1 else np.zeros(0)
    out = np.zeros(N_PARAMS + extra.size)
    for index, value in (
        (BETA, cfg.beta), (ALPHA, cfg.alpha), (EPS0, cfg.epsilon_0), (NU, cfg.nu),
        (THETA_GA, cfg.theta_ga), (CHI, cfg.chi), (MU, cfg.mu), (THETA_DEL, cfg.theta_del),
        (DELTA, cfg.delta), (THETA_SUB, cfg.theta_sub), (P_HASH, cfg.p_hash), (P_I, per_objective[0][0]),
        (EPS_I, per_objective[1][0]), (F_I, per_objective[2][0]), (TAU, cfg.tau), (S_0, cfg.s_0),
        (N_MAX, cfg.n), (GA_SUB, cfg.do_ga_subsumption), (AS_SUB, cfg.do_action_set_subsumption),
        (TOURNAMENT, cfg.selection == "tournament"), (NEIGHBOUR, getattr(cfg, "neighbour_update", False)),
        (THETA_MNA, theta_mna), (NORM_ERR, normalise_errors),
        (TCHEBY, getattr(cfg, "scalarisation", "linear") == "tchebycheff"),
        (ACCRUED, getattr(cfg, "accrued", False)),
        (CHILD_INIT, CHILD_CODES[cfg.child_initial]),
    ):  # fmt: skip
        out[index] = float(value)
    out[N_PARAMS:] = extra
    return out


UNIFORMS = 1 << 16
"""Uniform draws are taken from the agent's generator in blocks of this many (``UniformStream``)."""
RESERVE = 1 << 15
"""A block is refilled before a call when fewer than this many draws remain in it."""


class UniformStream:
    """The agent's uniform draws in blocks: ``buf`` holds ``UNIFORMS`` draws of ``rng.random``, ``pos[0]``
    counts those used. The compiled operators read the block as the tuple ``(buf, pos)`` (passing the
    generator itself to numba costs more than a whole step), the Python ones through :meth:`random`; both
    consume it in the same order, and :meth:`refill` runs between calls at the same points on both paths.
    """

    def __init__(self) -> None:
        self.buf = np.zeros(UNIFORMS)
        self.pos = np.array([UNIFORMS], dtype=np.int64)

    def refill(self, rng: np.random.Generator) -> None:
        """Draw a new block when fewer than ``RESERVE`` draws are left (no call uses that many)."""
        if self.pos[0] > UNIFORMS - RESERVE:
            self.buf[:] = rng.random(UNIFORMS)
            self.pos[0] = 0

    def random(self) -> float:
        i = int(self.pos[0])
        self.pos[0] = i + 1
        return float(self.buf[i % UNIFORMS])

    def view(self) -> tuple[np.ndarray, np.ndarray]:
        return self.buf, self.pos


_uniform_nb = kernels._uniform_nb
_uniform_py = kernels._uniform_py


def _load_compiled() -> ModuleType:
    """``agents/lcs/_operators.py`` run again as its own module with ``COMPILE = True``: the numba path."""
    name = "agents.lcs._operators_numba"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, Path(_operators.__file__))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    module.COMPILE = True
    sys.modules[name] = module  # numba rebuilds cached functions' environments by module name
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


PYTHON: Any = _operators
"""The operators run as Python over the numpy primitives."""

COMPILED: Any = _load_compiled() if backend.NUMBA_AVAILABLE else None
"""The operators compiled by numba (None without numba: nothing may then pick the compiled draws)."""
