"""What every baseline agent does with unusual spaces and bad input: the env's own action numbers, a
``ValueError`` (or ``TypeError`` for a space) naming the problem, never a silent guess, a hang or a
failure that waits until ``save``."""

from __future__ import annotations

import os
import re
import stat

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from agents import (
    MOXCS,
    XCS,
    History,
    MOXCSConfig,
    ParetoQLearning,
    ParetoQLearningConfig,
    ParetoXCS,
    QLearning,
    QLearningConfig,
    XCSConfig,
)

VECTOR = ("MOXCS", "ParetoXCS", "ParetoQLearning")
TWO_ACTIONS = spaces.Discrete(2)
ALL = ("XCS", "QLearning", *VECTOR)


class Chain(gym.Env):
    """Five states in a row; ``right`` moves on, the last state pays 10 (a vector ``[-1, 10]`` or its sum)."""

    def __init__(self, observation_space, encode, actions=TWO_ACTIONS, scalar=False):
        self.observation_space, self.action_space = observation_space, actions
        self.encode, self.scalar = encode, scalar
        self.sent: list[int] = []

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return self.encode(self.s), {}

    def step(self, action):
        assert self.action_space.contains(action), f"invalid action {action!r}"
        self.sent.append(int(action))
        right = int(action) - int(self.action_space.start) == 1
        self.s = min(4, self.s + 1) if right else max(0, self.s - 1)
        done = self.s == 4
        reward = np.array([-1.0, 10.0 if done else 0.0])
        return self.encode(self.s), float(reward.sum()) if self.scalar else reward, done, False, {}


def make(name, observation_space, action_space=TWO_ACTIONS, seed=0, **config):
    if name == "XCS":
        return XCS(observation_space, action_space, config=XCSConfig(**config), seed=seed)
    if name == "QLearning":
        return QLearning(observation_space, action_space, config=QLearningConfig(**config), seed=seed)
    if name == "MOXCS":
        return MOXCS(observation_space, action_space, reward_dim=2, config=MOXCSConfig(**config), seed=seed)
    if name == "ParetoXCS":
        return ParetoXCS(observation_space, action_space, reward_dim=2, seed=seed)
    return ParetoQLearning(observation_space, action_space, reward_dim=2, seed=seed)


def chain(name, observation_space, encode, actions=TWO_ACTIONS):
    env = Chain(observation_space, encode, actions, scalar=name in ("XCS", "QLearning"))
    return gym.wrappers.TimeLimit(env, 30)  # a greedy exploit problem may walk back and forth


def act(agent, obs):
    return agent.act(obs, np.array([0.5, 0.5]))


@pytest.mark.parametrize("name", ALL)
def test_an_action_space_with_a_start_gets_the_envs_action_numbers(name):
    actions = spaces.Discrete(2, start=1)
    env = chain(name, spaces.Discrete(5), int, actions)
    agent = make(name, env.observation_space, actions)
    agent.learn(env, 5)  # Chain asserts every action it is sent
    assert set(env.unwrapped.sent) <= {1, 2} and env.unwrapped.sent
    assert act(agent, 0) in (1, 2) and act(agent, 3) in (1, 2)


@pytest.mark.parametrize("name", ALL)
def test_negative_discrete_observations_as_python_ints(name):
    space = spaces.Discrete(5, start=-2)
    env = chain(name, space, lambda s: s - 2)
    agent = make(name, space)
    agent.learn(env, 3)
    assert act(agent, -2) in (0, 1)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize(
    ("space", "bad"),
    [
        (spaces.MultiDiscrete([3, 5]), np.array([3, 0])),  # outside the space
        (spaces.MultiDiscrete([3, 5]), np.array([-1, 0])),
        (spaces.MultiDiscrete([3, 5]), np.array([1.5, 2.0])),  # not an integer
        (spaces.Discrete(7), 9),
        (spaces.Discrete(7), "x"),
        (spaces.MultiBinary(4), np.array([0.0, 0.5, 1.0, 0.0])),  # not a bit
        (spaces.MultiBinary(4), np.array([0, 2, 1, 0])),
    ],
)
def test_an_observation_outside_the_space_is_a_value_error(name, space, bad):
    agent = make(name, space)
    with pytest.raises(ValueError, match="observation"):
        act(agent, bad)


@pytest.mark.parametrize("name", ["XCS", "MOXCS", "ParetoXCS"])
def test_an_out_of_space_observation_stops_learning_instead_of_looping(name):
    # covering clips to the space, so such a state could never be matched: learn used to spin forever
    space = spaces.MultiDiscrete([3, 5])
    env = chain(name, space, lambda s: np.array([s, 0]))  # s = 3 and 4 lie outside [0, 2]
    agent = make(name, space, p_explore=0.0) if name != "ParetoXCS" else make(name, space)
    with pytest.raises(ValueError, match="outside"):
        for _ in range(50):
            agent.learn(env, 10)


@pytest.mark.parametrize("name", ["XCS", "MOXCS", "ParetoXCS"])
def test_the_encoding_cache_does_not_let_another_dtype_or_shape_through(name):
    agent = make(name, spaces.MultiDiscrete([4, 5]))
    act(agent, np.array([1, 2]))  # 16 bytes, as the next one
    with pytest.raises(ValueError, match="2 integers"):
        act(agent, np.array([1, 0, 2, 0], dtype=np.int32))


@pytest.mark.parametrize("name", ["XCS", "MOXCS", "ParetoXCS"])
@pytest.mark.parametrize(
    "space",
    [
        spaces.Box(np.iinfo(np.int64).min, np.iinfo(np.int64).max, (1,), np.int64),
        spaces.Box(0, np.iinfo(np.uint64).max, (1,), np.uint64),
    ],
)
def test_an_integer_box_too_wide_for_intervals_is_a_type_error(name, space):
    with pytest.raises(TypeError, match="too wide"):
        make(name, space)


@pytest.mark.parametrize("name", ALL)
def test_numpy_seeds_and_config_values_save(tmp_path, name):
    space = spaces.Discrete(5)
    config = {}
    if name == "XCS":
        config = {"theta_ga": np.int64(25), "gamma": np.float32(0.9)}
    elif name == "QLearning":
        config = {"alpha": np.float32(0.25)}
    agent = make(name, space, seed=np.int64(3), **config)
    agent.learn(chain(name, space, int), 2)
    agent.save(tmp_path / "agent.npz")
    loaded = type(agent).load(tmp_path / "agent.npz")
    assert loaded.seed == 3 and isinstance(loaded.seed, int)
    assert loaded.config == agent.config


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("seed", [np.random.default_rng(0), "7", 2.5, True, -1])
def test_a_seed_that_is_not_a_non_negative_int_is_refused(name, seed):
    with pytest.raises((TypeError, ValueError), match="seed"):
        make(name, spaces.Discrete(5), seed=seed)


@pytest.mark.parametrize("name", ALL)
def test_a_refused_or_empty_learn_call_leaves_the_run_unchanged(name):
    space = spaces.Discrete(5)
    fresh, other = make(name, space), make(name, space)
    with pytest.raises(ValueError, match="n_problems"):
        other.learn(chain(name, space, int), -1)
    with pytest.raises(ValueError, match="n_problems"):
        other.learn(chain(name, space, int), True)
    assert len(other.learn(chain(name, space, int), 0)) == 0
    ours, theirs = fresh.learn(chain(name, space, int), 6), other.learn(chain(name, space, int), 6)
    assert ours.steps == theirs.steps


@pytest.mark.parametrize("name", ALL)
def test_every_agent_returns_the_one_history_class(name):
    space = spaces.Discrete(5)
    history = make(name, space).learn(chain(name, space, int), 2)
    assert isinstance(history, History) and len(history.steps) == 2
    if name in ("XCS", "QLearning"):
        assert all(isinstance(r, float) for r in history.returns)
    else:
        assert all(np.shape(r) == (2,) for r in history.returns)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize(("stop_after", "problems"), [(None, 3), (1, 2)])
def test_progress_bar_and_callback_are_the_same_for_every_agent(name, stop_after, problems, capsys):
    space = spaces.Discrete(5)
    seen = []

    def callback(agent, problem, history):
        seen.append((problem, len(history.steps)))
        return None if stop_after is None or problem < stop_after else False

    history = make(name, space).learn(chain(name, space, int), 3, callback=callback, progress=True)
    assert len(history.steps) == problems and seen == [(i, i + 1) for i in range(problems)]
    err = capsys.readouterr().err
    assert f"{problems}/3 problems" in err and err.endswith("\n") and err.count("\n") == 1


@pytest.mark.parametrize("name", ["MOXCS", "ParetoXCS", "ParetoQLearning"])
@pytest.mark.parametrize("reward_dim", [2.7, "2", True, 0])
def test_reward_dim_must_be_a_positive_int(name, reward_dim):
    cls = {"MOXCS": MOXCS, "ParetoXCS": ParetoXCS, "ParetoQLearning": ParetoQLearning}[name]
    with pytest.raises(ValueError, match="reward_dim"):
        cls(spaces.Discrete(5), spaces.Discrete(2), reward_dim=reward_dim)


@pytest.mark.parametrize("name", ["QLearning", "ParetoQLearning"])
def test_tabular_agents_take_a_boolean_box(name):
    space = spaces.Box(0, 1, (3,), dtype=np.bool_)
    agent = make(name, space)
    agent.learn(chain(name, space, lambda s: np.array([s & 1, s & 2, s & 4], dtype=bool)), 2)
    assert act(agent, np.array([True, False, False])) in (0, 1)


def test_nan_in_tabular_configs_is_refused():
    with pytest.raises(ValueError, match="weights"):
        QLearningConfig(weights=(float("nan"), 1.0))
    with pytest.raises(ValueError, match="ref_point"):
        ParetoQLearningConfig(ref_point=(float("nan"), 0.0))


@pytest.mark.parametrize("name", ALL)
def test_a_plain_npy_file_is_a_value_error_on_load(tmp_path, name):
    np.save(tmp_path / "plain.npy", np.zeros(3))
    agent = make(name, spaces.Discrete(5))
    with pytest.raises(ValueError, match=r"not a saved agent: it is not an \.npz archive"):
        type(agent).load(tmp_path / "plain.npy")


def test_a_population_array_of_the_wrong_shape_is_a_value_error(tmp_path):
    agent = make("MOXCS", spaces.Discrete(5))
    agent.learn(chain("MOXCS", spaces.Discrete(5), int), 2)
    agent.save(tmp_path / "a.npz")
    with np.load(tmp_path / "a.npz") as data:
        arrays = {name: data[name] for name in data.files}
    arrays["pop_p"] = arrays["pop_p"][:, :1]
    np.savez(tmp_path / "b.npz", **arrays)
    with pytest.raises(ValueError, match=r"saved field 'pop_p' has shape \(1024, 1\), expected \(1024, 2\)"):
        MOXCS.load(tmp_path / "b.npz")


@pytest.mark.skipif(os.name != "posix", reason="symlinks and modes")
def test_saving_over_a_symlink_writes_its_target_and_keeps_the_mode(tmp_path):
    agent = make("QLearning", spaces.Discrete(5))
    target, link = tmp_path / "real.npz", tmp_path / "link.npz"
    agent.save(target)
    os.chmod(target, 0o600)
    link.symlink_to(target)
    agent.learn(chain("QLearning", spaces.Discrete(5), int), 2)
    agent.save(link)
    assert link.is_symlink() and stat.S_IMODE(target.stat().st_mode) == 0o600
    assert QLearning.load(link).episodes == agent.episodes


def test_save_creates_missing_folders(tmp_path):
    agent = make("MOXCS", spaces.Discrete(5))
    agent.save(tmp_path / "run" / "deeper" / "moxcs.npz")
    assert MOXCS.load(tmp_path / "run" / "deeper" / "moxcs.npz").seed == agent.seed


def test_save_refuses_a_directory_and_a_read_only_file_and_names_the_users_path(tmp_path, monkeypatch):
    agent = make("QLearning", spaces.Discrete(5))
    with pytest.raises(IsADirectoryError, match="it is a directory"):
        agent.save(tmp_path)
    kept = tmp_path / "kept.npz"
    agent.save(kept)
    before = kept.read_bytes()
    os.chmod(kept, 0o444)
    agent.learn(chain("QLearning", spaces.Discrete(5), int), 2)
    with pytest.raises(PermissionError, match="the file is read-only"):
        agent.save(kept)  # a rename would replace it, even as root
    assert kept.read_bytes() == before
    os.chmod(kept, 0o644)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr("agents._persistence.os.open", refuse)
    target = tmp_path / "ro" / "agent.npz"
    with pytest.raises(
        PermissionError, match=re.escape(f"cannot save an agent to {target}: Permission denied")
    ):
        agent.save(target)


@pytest.mark.parametrize("name", ["XCS", "MOXCS", "ParetoXCS"])
@pytest.mark.parametrize("start", [1, -1])
def test_explain_names_the_chosen_action_with_a_start(name, start):
    actions = spaces.Discrete(2, start=start)
    env = chain(name, spaces.Discrete(5), int, actions)
    agent = make(name, env.observation_space, actions)
    agent.learn(env, 5)
    explanation = agent.explain(0, np.array([0.5, 0.5])) if name != "XCS" else agent.explain(0)
    chosen = explanation.action
    assert chosen in (start, start + 1)
    assert str(explanation).splitlines()[-1].startswith(f"action: {agent.action_names[chosen - start]}")


@pytest.mark.parametrize("config", ["XCSConfig", "MOXCSConfig", "ParetoXCSConfig"])
@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("theta_ga", 2.5),
        ("theta_del", 20.5),
        ("n", True),
        ("beta", "x"),
        ("gamma", float("nan")),
        ("mu", None),
    ],
)
def test_lcs_config_fields_of_the_wrong_type_are_value_errors_naming_the_field(config, field, value):
    import agents

    cls = getattr(agents, config)
    with pytest.raises(ValueError, match=rf"^{config}\.{field} is out of range or of the wrong type"):
        cls(**{field: value})


@pytest.mark.parametrize(
    ("config", "field", "value"),
    [("ParetoXCSConfig", "tolerance", "x"), ("ParetoXCSConfig", "history_size", 2.5),
     ("ParetoXCSConfig", "history_size", "x"), ("MOXCSConfig", "n_weights", 2.5)],
)  # fmt: skip
def test_agent_specific_config_fields_of_the_wrong_type_are_value_errors(config, field, value):
    import agents

    with pytest.raises(ValueError, match=rf"^{config}\.{field} is out of range or of the wrong type"):
        getattr(agents, config)(**{field: value})


def test_integer_fields_take_numpy_ints_and_integral_floats_as_python_ints():
    """A file saved with theta_ga=500.0, or a config built from numpy counts, still loads and builds."""
    config = XCSConfig(theta_ga=500.0, n=np.int64(700), theta_mna=np.int32(2))
    assert (config.theta_ga, config.n, config.theta_mna) == (500, 700, 2)
    assert all(type(v) is int for v in (config.theta_ga, config.n, config.theta_mna))
    moxcs = MOXCSConfig(n_weights=np.int64(5), n_neighbours=2.0)
    assert (moxcs.n_weights, moxcs.n_neighbours) == (5, 2) and type(moxcs.n_weights) is int
