"""Every agent works in a plain install (no extras: no numba, Pillow, tqdm or matplotlib) and learns the
same curve there as on the compiled path.

``make test-plain`` runs this file in a venv made from the wheel alone (plus pytest), with
``MO_LCS_PLAIN=1`` (numba must then be absent) and ``MO_LCS_REFERENCE_PYTHON`` naming the interpreter of
the project's all-extras venv, whose numba path gives the reference curves. In the project's own venv
the same tests run too, comparing the two paths in two subprocesses.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs
from mo_lcs_envs.evaluation import evaluate

PLAIN = os.environ.get("MO_LCS_PLAIN") == "1"
REFERENCE_PYTHON = os.environ.get("MO_LCS_REFERENCE_PYTHON")
AGENTS = ("XCS", "MOXCS", "ParetoXCS", "ParetoQLearning", "QLearning")
SCALAR = {"XCS", "QLearning"}
WEIGHTS = [0.5, 0.5]

# One learning run per agent, printed as JSON: the same code runs on both paths (the compiled one in the
# reference interpreter, the numpy one here), so equal output means equal learning.
CURVE_SCRIPT = """
import json
import gymnasium as gym, numpy as np
import mo_lcs_envs, agents
from agents.lcs import backend
from mo_gymnasium.wrappers import LinearReward
out = {"backend": backend.name()}
for name in %r:
    cls = getattr(agents, name)
    env = gym.make("MOMaze4-v0")
    if name in ("XCS", "QLearning"):
        env = LinearReward(env, weight=np.array([0.5, 0.5]))
        agent = cls(env.observation_space, env.action_space, seed=7)
    else:
        agent = cls(env.observation_space, env.action_space, reward_dim=2, seed=7)
    history = agent.learn(env, 40)
    obs = [env.reset(seed=s)[0] for s in range(5)]
    if name in ("XCS", "QLearning"):
        acts = [int(agent.act(o)) for o in obs]
    else:
        acts = [int(agent.act(o, np.array([w, 1 - w]))) for o in obs for w in (0.1, 0.5, 0.9)]
    out[name] = {"steps": [int(s) for s in history.steps], "acts": acts}
print(json.dumps(out))
""" % (AGENTS,)  # noqa: UP031 - the script is full of braces


def _make(name: str):
    from mo_gymnasium.wrappers import LinearReward

    import agents

    cls = getattr(agents, name)
    env = gym.make("MOMaze4-v0")
    if name in SCALAR:
        env = LinearReward(env, weight=np.array(WEIGHTS))
        return cls, env, cls(env.observation_space, env.action_space, seed=0)
    return cls, env, cls(env.observation_space, env.action_space, reward_dim=2, seed=0)


def _curves(python: str, no_numba: bool) -> dict:
    env = {**os.environ, "MO_LCS_NO_NUMBA": "1" if no_numba else ""}
    result = subprocess.run(
        [python, "-W", "ignore", "-c", CURVE_SCRIPT],
        capture_output=True,
        text=True,
        env=env,
        cwd=Path(__file__).parent,  # never the source tree's root: the installed package is tested
        timeout=1800,
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def both_paths() -> tuple[dict, dict]:
    """The curves of every agent on the numpy path (here) and on the compiled path (the reference)."""
    if PLAIN:
        if not REFERENCE_PYTHON:
            pytest.fail(
                "MO_LCS_REFERENCE_PYTHON must name an interpreter with numba (make test-plain sets it)"
            )
        mine, reference = _curves(sys.executable, no_numba=False), _curves(REFERENCE_PYTHON, no_numba=False)
    else:
        if importlib.util.find_spec("numba") is None:
            pytest.skip("numba is not installed here: the plain venv compares against a reference")
        mine, reference = _curves(sys.executable, no_numba=True), _curves(sys.executable, no_numba=False)
    assert mine["backend"] == "numpy" and reference["backend"] == "numba"
    return mine, reference


def test_the_plain_venv_really_has_no_extras():
    """The smoke suite proves something only if numba and the media extras are absent and the package
    is the installed wheel, not the source tree."""
    if not PLAIN:
        pytest.skip("runs in the plain-install venv of `make test-plain`")
    import agents

    for extra in ("numba", "PIL", "tqdm", "matplotlib", "imageio"):
        assert importlib.util.find_spec(extra) is None, f"{extra} is installed in the plain venv"
    assert "site-packages" in agents.__file__ and "site-packages" in mo_lcs_envs.__file__
    from agents.lcs import backend

    assert backend.name() == "numpy"


@pytest.mark.parametrize("name", AGENTS)
def test_learn_act_save_load_and_evaluate(name, tmp_path):
    cls, env, agent = _make(name)
    history = agent.learn(env, 5)
    assert len(history.steps) == 5 and all(s >= 1 for s in history.steps)
    path = tmp_path / f"{name}.npz"
    agent.save(path)
    loaded = cls.load(path)
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        if name in SCALAR:
            assert loaded.act(obs) == agent.act(obs)
        else:
            for w in ([0.1, 0.9], [0.9, 0.1]):
                assert loaded.act(obs, np.array(w)) == agent.act(obs, np.array(w))
    if name not in SCALAR:
        result = evaluate(agent, "MOMaze4-v0", gamma=0.9)
        assert 0.0 <= result["op"] <= 1.0 and result["thv"] > 0


@pytest.mark.parametrize("name", AGENTS)
def test_same_seed_same_curve_as_the_compiled_path(name, both_paths):
    mine, reference = both_paths
    assert mine[name] == reference[name]


BENCH_AGENTS = {
    "moxcs": [],
    "pareto-xcs": [],
    "pql": [],
    "xcs": ["--config", json.dumps({"scalarise_weights": WEIGHTS})],
    "q-learning": ["--config", json.dumps({"weights": WEIGHTS})],
}


@pytest.mark.parametrize("agent", sorted(BENCH_AGENTS))
def test_mo_lcs_bench_runs(agent, tmp_path):
    if not PLAIN:
        pytest.skip("runs in `make test-plain`; tests/test_benchmark.py drives the harness here")
    script = Path(sys.executable).with_name("mo-lcs")
    assert script.exists(), f"the mo-lcs console script is not installed beside {sys.executable}"
    out = tmp_path / agent
    args = ["bench", "--agent", agent, "--env", "MOMaze4-v0", "--problems", "20", "--seeds", "1"]
    args += ["--eval-every", "10", "--gamma", "0.9", "--out", str(out), "--no-progress"]
    result = subprocess.run(
        [str(script), *args, *BENCH_AGENTS[agent]],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=900,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary, summary
