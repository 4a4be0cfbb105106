"""XCS: interface, a fast smoke run on each compatible env, and the slow Maze learning check."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import XCS, XCSConfig
from mo_lcs_envs.evaluation import op_rate

W = np.array([0.5, 0.5])


def scalar_env(env_id: str, **kwargs):
    return LinearReward(gym.make(env_id, **kwargs), weight=W)


def test_import_agents_does_not_import_mo_lcs_envs_and_reverse():
    code = (
        "import sys\n"
        "import agents\n"
        "assert 'mo_lcs_envs' not in sys.modules, 'agents imported mo_lcs_envs'\n"
        "del sys.modules['agents']\n"
        "for m in [m for m in sys.modules if m.startswith('agents')]: del sys.modules[m]\n"
        "import mo_lcs_envs\n"
        "assert not any(m == 'agents' or m.startswith('agents.') for m in sys.modules), 'reverse'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize(
    "env_id,kwargs",
    [
        ("MOMaze4-v0", {}),
        ("MOMaze5-v0", {}),
        ("MODeepSeaTreasure-v0", {}),
        ("MOMaze4-v0", {"obs_mode": "index"}),
        ("MODeepSeaTreasureCorridor-v0", {}),
    ],
    ids=["maze4", "maze5", "dst-position", "maze4-index", "dstc"],
)
def test_xcs_smoke(env_id, kwargs):
    env = scalar_env(env_id, **kwargs)
    agent = XCS(env.observation_space, env.action_space, config=XCSConfig(n=300), seed=0)
    history = agent.learn(env, 15)
    assert len(history.steps) == 15 and all(s >= 1 for s in history.steps)
    assert len(history.exploit_steps) == 15 and history.total_steps >= sum(history.steps)
    obs, _ = env.reset(seed=1)
    assert agent.act(obs) in range(env.action_space.n)
    assert 0 < agent.core.pop.micro_size() <= 300


def test_xcs_learns_maze4_quickly():
    """A short run already solves most cells (the full check is the slow test below)."""
    env, ev = scalar_env("MOMaze4-v0"), gym.make("MOMaze4-v0")
    cfg = XCSConfig(explore_exploit=False)
    agent = XCS(env.observation_space, env.action_space, config=cfg, seed=0)
    agent.learn(env, 300)
    assert op_rate(agent, ev, W[None, :], 0.71)[0] >= 0.9


def test_xcs_rejects_bad_spaces_and_rewards():
    with pytest.raises(TypeError, match="Box"):
        XCS(gym.spaces.Box(-1.0, 1.0, (2,)), gym.spaces.Discrete(2))
    with pytest.raises(TypeError, match="Discrete action space"):
        XCS(gym.spaces.MultiBinary(3), gym.spaces.Box(-1.0, 1.0, (2,)))
    env = gym.make("MOMaze4-v0")
    agent = XCS(env.observation_space, env.action_space, config=XCSConfig(n=50), seed=0)
    with pytest.raises(ValueError, match="LinearReward"):
        agent.learn(env, 1)


def test_learn_callback_and_progress(capsys):
    env = scalar_env("MOMaze4-v0")
    agent = XCS(env.observation_space, env.action_space, config=XCSConfig(n=100), seed=0)
    history = agent.learn(env, 10, callback=lambda ag, i, h: i < 3, progress=True)
    assert len(history) == 4
    assert "4/10" in capsys.readouterr().err


def test_seed_fixes_the_run():
    def curve(seed):
        env = scalar_env("MOMaze4-v0")
        agent = XCS(env.observation_space, env.action_space, config=XCSConfig(n=200), seed=seed)
        return agent.learn(env, 20).steps

    assert curve(5) == curve(5)
    assert curve(5) != curve(6)


# ------------------------------------------------------------------------------------------- slow
@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["MOMaze4-v0", "MOMaze5-v0", "MOMaze6-v0"])
def test_xcs_learns_the_optimal_scalar_policy(env_id):
    """Greedy optimal from every open cell within 2000 explore problems in >= 8 of 10 seeds
    (LinearReward (0.5, 0.5), gamma 0.71). Prints the problems each seed needed."""
    needed = []
    for seed in range(10):
        env, ev = scalar_env(env_id), gym.make(env_id)
        agent = XCS(env.observation_space, env.action_space, config=XCSConfig(), seed=seed)
        solved = None
        for done in range(100, 2001, 100):
            agent.learn(env, 100)
            # the protocol's %OP for the one weight (0.5, 0.5): w . J against the optimal w-value
            if op_rate(agent, ev, W[None, :], 0.71)[0] == 1.0:
                solved = done
                break
        needed.append(solved)
    print(f"{env_id}: problems needed per seed {needed}")
    assert sum(n is not None for n in needed) >= 8, needed


def test_the_worked_example_in_the_docs_is_what_seed_0_prints():
    """docs/agents/xcs.md shows ``explain`` on Maze4's cell (1, 5) after 500 problems with seed 0: every
    line it shows (the rules it keeps, the prediction array) must be in what the agent prints now."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "agents" / "xcs.md").read_text()
    block = doc.split(">>> print(agent.explain(env.unwrapped.observation_of((1, 5))))\n", 1)[1].split(
        "```", 1
    )[0]
    shown = [line for line in block.splitlines() if line.strip() and line.strip() != "..."]
    env = LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
    agent = XCS(env.observation_space, env.action_space, config=XCSConfig(), seed=0)
    agent.learn(env, n_problems=500)
    printed = str(agent.explain(env.unwrapped.observation_of((1, 5)))).splitlines()
    assert len(shown) > 10
    missing = [line for line in shown if line not in printed]
    assert not missing, f"docs/agents/xcs.md's worked example is stale; now printed:\n{chr(10).join(printed)}"
