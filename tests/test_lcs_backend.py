"""The numba and numpy paths give the same learning curve and the same population for one seed."""

from __future__ import annotations

import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, XCSConfig
from agents.lcs import backend, population

pytestmark = pytest.mark.skipif(not backend.NUMBA_AVAILABLE, reason="numba is not installed")


def _run(make_agent, make_env, problems):
    agent = make_agent()
    history = agent.learn(make_env(), problems)
    return history, agent.core.pop.arrays()


@pytest.mark.parametrize(
    "kind", ["xcs", "xcs-roulette", "moxcs", "moxcs-interval", "moxcs-roulette", "moxcs-accrued"]
)
def test_same_seed_same_curve_on_both_paths(kind, monkeypatch):
    """Every operator runs on both paths: covering, matching, tournament and roulette selection,
    crossover, mutation of both condition types, GA and action-set subsumption, insertion with the
    identical check, deletion, the neighbour update, and the growth of the population arrays."""
    monkeypatch.setattr(population, "INITIAL_SLOTS", 32)  # the arrays grow during the run
    if kind.startswith("xcs"):
        if kind == "xcs":
            cfg = XCSConfig(n=150, theta_ga=5, do_action_set_subsumption=True)
        else:
            cfg = XCSConfig(n=300, theta_ga=5, selection="roulette", mu=0.2, p_hash=0.5,
                            child_initial="error", epsilon_i=0.5)  # fmt: skip

        def make_env():
            return LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))

        def make_agent():
            env = make_env()
            return XCS(env.observation_space, env.action_space, config=cfg, seed=3)
    else:
        env_id = "MODeepSeaTreasure-v0" if kind in ("moxcs-interval", "moxcs-accrued") else "MOMaze4-v0"
        cfg = MOXCSConfig(n=400, n_weights=3, n_neighbours=2, theta_ga=5, neighbour_update=True, s_0=2)
        if kind == "moxcs-roulette":
            cfg = cfg.replace(selection="roulette", mu=0.2, do_action_set_subsumption=True, n=250,
                              child_initial="crossover", p_i=(5.0, -1.0), epsilon_i=(0.1, 0.01),
                              f_i=(2.0, 0.5))  # fmt: skip
        if kind == "moxcs-accrued":
            cfg = cfg.replace(scalarisation="tchebycheff", accrued=True, gamma=1.0)

        def make_env():
            return gym.make(env_id)

        def make_agent():
            env = make_env()
            return MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=3)

    with backend.use_numba(True):
        h_nb, pop_nb = _run(make_agent, make_env, 40)
    with backend.use_numba(False):
        h_np, pop_np = _run(make_agent, make_env, 40)
    assert h_nb.steps == h_np.steps
    assert h_nb.exploit_steps == h_np.exploit_steps
    for a, b in zip(h_nb.returns, h_np.returns, strict=True):
        assert np.array_equal(a, b)
    for name in pop_nb:
        assert np.array_equal(pop_nb[name], pop_np[name]), name
    assert pop_nb["num"].shape[0] > 32  # the arrays grew, identically


def test_environment_variable_selects_numpy_path():
    code = "from agents.lcs import backend; print(backend.name())"
    env = {**os.environ, backend.ENV_VAR: "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "numpy"
    env.pop(backend.ENV_VAR)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "numba"


def test_numpy_fallback_warns_once_without_numba():
    """With numba unimportable the numpy path is used and exactly one warning says so."""
    code = (
        "import sys, warnings\n"
        "sys.modules['numba'] = None\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    import agents\n"
        "    from agents.lcs import backend, kernels, core\n"
        "print(backend.name(), sum('numba' in str(x.message) for x in w))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != backend.ENV_VAR}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["numpy", "1"]
