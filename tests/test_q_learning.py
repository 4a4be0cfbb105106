"""Tabular Q-learning: the update, scalarisation, spaces, the harness protocol and persistence.

The slow Mountain Car check is in ``test_q_learning_slow.py``.
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import q_learning as q_module
from agents.q_learning import QLearning, QLearningConfig


class Corridor(gym.Env):
    """States 2..6 on a line (start 2, not 0), action 1 moves right, 0 left; the right end pays (10, -1)."""

    def __init__(self, vector: bool = True) -> None:
        self.observation_space = spaces.Discrete(7)
        self.action_space = spaces.Discrete(2)
        self.vector = vector
        self.s = 2

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 2
        return self.s, {}

    def step(self, action):
        self.s = min(6, max(2, self.s + (1 if int(action) == 1 else -1)))
        done = self.s == 6
        reward = np.array([10.0 if done else 0.0, -1.0])
        return self.s, (reward if self.vector else float(reward.sum())), done, False, {}


def test_config_frozen_and_validated():
    config = QLearningConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.alpha = 0.5  # type: ignore[misc]
    assert config.gamma == 0.99 and config.replace(alpha=0.5).alpha == 0.5
    for bad in ({"alpha": 0.0}, {"gamma": 2.0}, {"epsilon": 1.5}, {"epsilon_decay_steps": -3}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            QLearningConfig(**bad)
    assert QLearningConfig(weights=[1, 0]).weights == (1.0, 0.0)


def test_the_update_is_watkins_q_learning():
    q = np.zeros((3, 2))
    q[1] = [2.0, 5.0]
    q_module._q_update(q, 0, 1, -1.0, 1, False, 0.5, 0.9)
    assert q[0, 1] == pytest.approx(0.5 * (-1.0 + 0.9 * 5.0))
    q_module._q_update(q, 0, 0, 3.0, 1, True, 0.5, 0.9)  # terminal: no bootstrap
    assert q[0, 0] == pytest.approx(1.5)
    q2 = np.zeros((3, 2))
    q2[1] = [2.0, 5.0]
    getattr(q_module._q_update, "py_func", q_module._q_update)(q2, 0, 1, -1.0, 1, False, 0.5, 0.9)
    assert q2[0, 1] == q[0, 1]


@pytest.mark.parametrize("vector", [True, False])
def test_learns_the_corridor_from_vector_or_scalar_rewards(vector):
    env = Corridor(vector=vector)
    config = QLearningConfig(weights=(1.0, 1.0) if vector else None, epsilon_decay_steps=500)
    agent = QLearning(env.observation_space, env.action_space, config=config, seed=0)
    history = agent.learn(env, 60)
    assert len(history.steps) == 60 and history.steps[-1] == 4
    assert all(agent.act(s, np.array([0.3, 0.7])) == 1 for s in range(2, 6))
    assert agent.q_values(5)[1] == pytest.approx(9.0, abs=0.5)
    assert agent.act(0) == 0  # never seen


def test_vector_reward_without_weights_is_a_clear_error():
    env = Corridor(vector=True)
    agent = QLearning(env.observation_space, env.action_space, seed=0)
    with pytest.raises(ValueError, match="weights"):
        agent.learn(env, 1)


@pytest.mark.parametrize("space", [spaces.Box(-1.0, 1.0, (2,)), spaces.Dict({"x": spaces.Discrete(2)})])
def test_unsupported_spaces_are_type_errors_naming_them(space):
    with pytest.raises(TypeError, match=type(space).__name__):
        QLearning(space, spaces.Discrete(2))
    with pytest.raises(TypeError, match="Box"):
        QLearning(spaces.Discrete(2), spaces.Box(0.0, 1.0, (1,)))


def test_takes_no_reward_dim():
    with pytest.raises(TypeError):
        QLearning(spaces.Discrete(2), spaces.Discrete(2), reward_dim=2)  # type: ignore[call-arg]


def test_harness_builds_it_on_a_scalarised_env():
    from mo_gymnasium.wrappers import LinearReward

    from mo_lcs_envs.benchmark.agents_registry import build_from_class, is_scalar_class
    from mo_lcs_envs.wrappers import DiscretizeObservation

    assert is_scalar_class(QLearning)
    env = LinearReward(
        DiscretizeObservation(gym.make("MOMountainCarZeroThrottle-v0")),
        weight=np.array([1.0, 0.0], dtype=np.float32),
    )
    agent = build_from_class(QLearning, env, 0, {"alpha": 0.2}, baseline=True)
    assert agent.config.alpha == 0.2
    history = agent.learn(env, 1)
    assert len(history.steps) == 1 and history.returns[0] < 0
    assert agent.act(env.reset(seed=0)[0], np.array([1.0, 0.0])) in range(3)


def test_integer_box_and_multidiscrete_observations():
    import mo_gymnasium as mo_gym

    env = mo_gym.make("deep-sea-treasure-v0")
    agent = QLearning(
        env.observation_space, env.action_space, config=QLearningConfig(weights=(1.0, 1.0)), seed=0
    )
    agent.learn(env, 20)
    assert agent.n_states > 1
    maze = gym.make("MOMaze4-v0", obs_mode="position")
    agent = QLearning(
        maze.observation_space, maze.action_space, config=QLearningConfig(weights=(0.5, 0.5)), seed=0
    )
    agent.learn(maze, 20)
    assert agent.n_states > 1


def test_save_load_continues_learning_identically(tmp_path):
    env = gym.make("MOMaze4-v0", obs_mode="position")
    config = QLearningConfig(weights=(0.1, 0.9), epsilon=0.5, epsilon_decay_steps=3000)
    agent = QLearning(env.observation_space, env.action_space, config=config, seed=4)
    agent.learn(env, 25)
    path = tmp_path / "q.npz"
    agent.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["q.npz"]
    loaded = QLearning.load(path)
    assert loaded.config == agent.config and loaded.t == agent.t
    ours = agent.learn(gym.make("MOMaze4-v0", obs_mode="position"), 30)
    theirs = loaded.learn(gym.make("MOMaze4-v0", obs_mode="position"), 30)
    assert ours.steps == theirs.steps and ours.returns == theirs.returns
    np.testing.assert_array_equal(agent.q[: agent.n_states], loaded.q[: loaded.n_states])


def test_load_rejects_truncated_and_foreign_files(tmp_path):
    env = Corridor()
    agent = QLearning(env.observation_space, env.action_space, config=QLearningConfig(weights=(1, 0)))
    agent.learn(env, 3)
    agent.save(tmp_path / "q.npz")
    data = (tmp_path / "q.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[:100])
    np.savez(tmp_path / "other.npz", meta=np.array("{}"))
    for name in ("cut.npz", "other.npz"):
        with pytest.raises(ValueError, match=name):
            QLearning.load(tmp_path / name)
    from agents.pql import ParetoQLearning

    ParetoQLearning(env.observation_space, env.action_space, reward_dim=2).save(tmp_path / "p.npz")
    with pytest.raises(ValueError, match="ParetoQLearning agent, not a QLearning"):
        QLearning.load(tmp_path / "p.npz")
