"""Fixed seeds give fixed learning curves: XCS, MOXCS and ParetoXCS on Maze4 (and MOXCS's interval
conditions on Deep Sea Treasure) against curves stored in ``tests/data/lcs_curves.json``, on both paths.

Each case stores the steps of every explore and exploit problem, the population size after each problem
and a SHA-256 of what ``save`` writes at the end (the population arrays, the ParetoXCS histories, the
payoff ranges, the uniform draws and the generator's state), so any change to what the agents compute,
or to the files they write, shows here. The cases between them run every operator: tournament and
roulette selection, GA and action-set subsumption, every child-initialisation rule, per-objective
initial values, the Tchebycheff scalarisation with accrued reward, the neighbour update, the growth of
the population arrays, and ParetoXCS' four set distances.

To record the curves again after a change that must alter them (and say why in the commit):
``.venv/bin/python tests/test_lcs_curves.py --record``.
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, ParetoXCS, ParetoXCSConfig, XCSConfig
from agents.lcs import backend, population

STORED = Path(__file__).parent / "data" / "lcs_curves.json"
GROWING_SLOTS = 64
"""The population arrays start this small in every case, so that each run also grows them."""

# name -> (agent class, config, env id, problems, seeds)
CASES: dict[str, tuple[type, Any, str, int, tuple[int, ...]]] = {
    "xcs": (XCS, XCSConfig(n=1500, theta_ga=10), "MOMaze4-v0", 60, (0, 1)),
    "xcs-roulette-as-subsumption": (
        XCS,
        XCSConfig(
            n=400,
            theta_ga=5,
            selection="roulette",
            do_action_set_subsumption=True,
            child_initial="error",
            epsilon_i=0.5,
            mu=0.1,
            p_hash=0.4,
        ),
        "MOMaze4-v0",
        60,
        (2,),
    ),
    "moxcs": (
        MOXCS,
        MOXCSConfig(n=1500, n_weights=3, n_neighbours=2, theta_ga=10, neighbour_update=True),
        "MOMaze4-v0",
        40,
        (0, 1),
    ),
    "moxcs-tchebycheff-accrued": (
        MOXCS,
        MOXCSConfig(
            n=600,
            n_weights=5,
            n_neighbours=3,
            theta_ga=5,
            selection="roulette",
            scalarisation="tchebycheff",
            accrued=True,
            child_initial="crossover",
            p_i=(5.0, -1.0),
            epsilon_i=(0.1, 0.01),
            f_i=(2.0, 0.5),
            do_action_set_subsumption=True,
            mu=0.1,
        ),
        "MOMaze4-v0",
        40,
        (2,),
    ),
    "moxcs-interval": (
        MOXCS,
        MOXCSConfig(n=600, n_weights=3, n_neighbours=2, theta_ga=5, s_0=2, neighbour_update=True),
        "MODeepSeaTreasure-v0",
        40,
        (0,),
    ),
    "pareto-xcs": (ParetoXCS, ParetoXCSConfig(n=600, theta_ga=10), "MOMaze4-v0", 30, (0, 1)),
    "pareto-xcs-core-a2": (
        ParetoXCS,
        ParetoXCSConfig(
            n=400,
            theta_ga=5,
            distance="core",
            selection="A2",
            do_action_set_subsumption=True,
            do_ga_subsumption=True,
            ga_selection="tournament",
            history_size=4,
        ),
        "MOMaze4-v0",
        30,
        (2,),
    ),
    "pareto-xcs-complete": (
        ParetoXCS,
        ParetoXCSConfig(n=400, theta_ga=5, distance="complete"),
        "MOMaze4-v0",
        20,
        (3,),
    ),
    "pareto-xcs-jaccard": (
        ParetoXCS,
        ParetoXCSConfig(n=400, theta_ga=5, distance="jaccard"),
        "MOMaze4-v0",
        20,
        (4,),
    ),
}

PATHS = [pytest.param(True, id="numba"), pytest.param(False, id="numpy")]
if not backend.NUMBA_AVAILABLE:  # pragma: no cover - a plain install: the numpy path alone
    PATHS = [pytest.param(False, id="numpy")]


def saved_digest(agent: Any) -> str:
    """SHA-256 over every array ``agent.save`` writes (name, dtype, shape, bytes) and its time, next uid
    and generator state."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "agent.npz"
        agent.save(path)
        with np.load(path, allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in npz.files}
    digest = hashlib.sha256()
    for name in sorted(arrays):
        if name == "meta":
            meta = json.loads(str(arrays[name][()]))
            state = {key: meta[key] for key in ("t", "next_uid", "rng")}
            digest.update(json.dumps(state, sort_keys=True).encode())
            continue
        value = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}|{value.dtype.str}|{value.shape}".encode())
        digest.update(value.tobytes())
    return digest.hexdigest()


def run_case(name: str, seed: int) -> dict[str, Any]:
    cls, config, env_id, problems, _ = CASES[name]
    env = gym.make(env_id)
    if cls is XCS:
        env = LinearReward(env, weight=np.array([0.5, 0.5]))
        agent = cls(env.observation_space, env.action_space, config=config, seed=seed)
    else:
        agent = cls(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    history = agent.learn(env, problems)
    return {
        "steps": [int(s) for s in history.steps],
        "exploit_steps": [int(s) for s in history.exploit_steps],
        "population": [int(s) for s in history.population],
        "slots": int(agent.core.pop.num.shape[0]),
        "saved": saved_digest(agent),
    }


def _stored() -> dict[str, Any]:
    return json.loads(STORED.read_text())


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize(("name", "seed"), [(n, s) for n, case in CASES.items() for s in case[4]])
def test_a_seed_gives_its_stored_curve_and_final_population(name, seed, compiled, monkeypatch):
    monkeypatch.setattr(population, "INITIAL_SLOTS", GROWING_SLOTS)
    with backend.use_numba(compiled):
        got = run_case(name, seed)
    want = _stored()[f"{name}/{seed}"]
    assert got["steps"] == want["steps"]
    assert got["exploit_steps"] == want["exploit_steps"]
    assert got["population"] == want["population"]
    assert got["slots"] == want["slots"]
    assert got["saved"] == want["saved"]


def test_the_stored_runs_grow_the_population_arrays():
    """Every case outgrows its first arrays, so the growth path is part of what is compared."""
    assert all(run["slots"] > GROWING_SLOTS for run in _stored().values())


def record() -> None:
    """Run every case on both paths (they must agree) and write the stored curves."""
    population.INITIAL_SLOTS = GROWING_SLOTS
    out = {}
    for name, case in CASES.items():
        for seed in case[4]:
            with backend.use_numba(True):
                compiled = run_case(name, seed)
            with backend.use_numba(False):
                numpy_path = run_case(name, seed)
            if compiled != numpy_path:
                raise SystemExit(f"{name}/{seed}: the two paths disagree")
            out[f"{name}/{seed}"] = compiled
            print(name, seed, sum(compiled["steps"]), compiled["saved"][:12])
    STORED.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        raise SystemExit("usage: python tests/test_lcs_curves.py --record")
    record()
