"""What an LCS agent's ``.npz`` file holds, and the checks a loaded one passes before any kernel sees it.

The header (JSON) holds the config, the spaces, the action names, the time, the next uid and the
generator's state; the arrays the population (``pop_<field>``), the payoff ranges, the reference point,
the weights and neighbourhoods, the block of uniform draws, and what a subclass adds (``extra_<name>``,
ParetoXCS's Pareto sets). A compiled kernel indexes arrays without bounds checks, so :func:`check` tests
every dtype, shape, index and count of a file against the agent its header describes.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from agents import _loading as loading
from agents._persistence import space_spec
from agents.lcs.population import FIELDS

VERSION = 2  # 2: the operators draw from blocks of uniforms, saved with the agent


def contents(agent: Any) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The header and the arrays of ``agent``'s file."""
    core = agent.core
    meta = {
        "version": VERSION,
        "agent": type(agent).__name__,
        "config": dataclasses.asdict(agent.config),
        "observation_space": space_spec(agent.observation_space),
        "action_space": space_spec(agent.action_space),
        "reward_dim": agent.reward_dim,
        "seed": agent.seed,
        "action_names": list(agent.action_names),
        "names_given": agent._names_given,
        "t": core.t,
        "next_uid": core.pop.next_uid,
        "rng": agent.rng.bit_generator.state,
    }
    arrays = {f"pop_{name}": value for name, value in core.pop.arrays().items()}
    arrays.update(
        lo=core.lo, hi=core.hi, z_star=core.z_star, weights=core.weights, neighbours=core.neighbours,
        uniforms=core.draws.record.buf, uniforms_used=core.draws.record.pos,
    )  # fmt: skip
    arrays.update({f"extra_{name}": value for name, value in agent._save_extra().items()})
    return meta, arrays


def restore(agent: Any, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
    """Give ``agent`` (built from the file's header, its arrays checked) the saved state."""
    core = agent.core
    core.pop.restore({name: arrays[f"pop_{name}"] for name in FIELDS}, meta["next_uid"])
    core.t = int(meta["t"])
    for name in ("lo", "hi", "z_star"):  # in place: the operators hold these arrays
        getattr(core, name)[:] = arrays[name]
    core.draws.record.buf[:] = arrays["uniforms"]
    core.draws.record.pos[:] = arrays["uniforms_used"]
    loading.generator_state(agent.rng, meta["rng"])
    agent._load_extra({n[6:]: v for n, v in arrays.items() if n.startswith("extra_")})


def check(agent: Any, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> tuple[np.ndarray, int]:
    """Check a loaded file's population and state against ``agent`` (built from the file's config and
    spaces): dtypes, shapes, every index within its array, counts within the bound ``N``. Returns the
    living classifiers' uids and the next uid, for the subclass's own check."""
    core, pop, n_max = agent.core, agent.core.pop, agent.config.n
    t = loading.number(meta, "t", 0)
    next_uid = loading.number(meta, "next_uid", 1)
    rows = arrays.get("pop_num", np.zeros(0)).shape[0] if np.ndim(arrays.get("pop_num")) == 1 else -1
    loading.require(
        1 <= rows <= pop.capacity_max, f"saved population has {rows} slots, not 1 to {pop.capacity_max}"
    )
    for name in ("cond_a", "cond_b"):
        field = loading.array(arrays, f"pop_{name}", "int", (rows, pop.cond_width))
        expected = np.dtype(pop.cond_dtype)
        loading.require(
            field.dtype == expected, f"saved field 'pop_{name}' has dtype {field.dtype}, expected {expected}"
        )
    num = loading.array(arrays, "pop_num", "int", (rows,), low=0, high=n_max)
    loading.require(int(num.sum()) <= n_max, f"saved numerosities sum to {int(num.sum())}, above N = {n_max}")
    live = num > 0
    loading.array(arrays, "pop_action", "int", (rows,), low=0, below=core.n_actions)
    loading.array(arrays, "pop_weight", "int", (rows,), low=0, below=core.n_weights)
    loading.array(arrays, "pop_exp", "int", (rows,), low=0)
    loading.array(arrays, "pop_ts", "int", (rows,), low=0, high=t)
    loading.array(arrays, "pop_asz", "float", (rows,), low=0.0)
    loading.array(arrays, "pop_p", "float", (rows, core.k))
    loading.array(arrays, "pop_eps", "float", (rows, core.k), low=0.0)
    loading.array(arrays, "pop_fit", "float", (rows, core.k), low=0.0)
    uid = loading.array(arrays, "pop_uid", "int", (rows,), low=0, below=next_uid)
    loading.require(
        bool((uid[live] > 0).all()) and not uid[~live].any(),
        "saved field 'pop_uid' has a zero uid on a classifier or a uid on a free slot",
    )
    loading.require(np.unique(uid[live]).size == int(live.sum()), "saved field 'pop_uid' repeats a uid")
    core.rep.check_conditions(arrays["pop_cond_a"][live], arrays["pop_cond_b"][live])
    for name in ("lo", "hi", "z_star"):  # +-inf until the first payoff of an objective is seen
        loading.array(arrays, name, "float", (core.k,), infinite=True)
    for name, own in (("weights", core.weights), ("neighbours", core.neighbours)):
        saved = loading.array(arrays, name, "float" if name == "weights" else "int", own.shape)
        loading.require(np.array_equal(saved, own), f"saved field {name!r} differs from the config's {name}")
    draws = core.draws.record.buf.shape
    loading.array(arrays, "uniforms", "float", draws, low=0.0, below=1.0)
    loading.array(arrays, "uniforms_used", "int", (1,), low=0, high=draws[0])
    return uid[live], next_uid
