"""save/load round trips, rules() and explain(), and the config docstrings (docs/agents/index.md)."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import zipfile

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, ParetoQLearningConfig, ParetoXCSConfig, QLearningConfig, XCSConfig
from agents import config as config_module


def xcs_agent(n_problems=20):
    env = LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
    agent = XCS(env.observation_space, env.action_space, config=XCSConfig(n=200, theta_ga=5), seed=1)
    agent.learn(env, n_problems)
    return agent, env


def moxcs_agent(env_id="MOMaze4-v0", n_problems=10, **changes):
    env = gym.make(env_id)
    cfg = MOXCSConfig(n=500, n_weights=3, n_neighbours=2, theta_ga=5, **changes)
    agent = MOXCS(env.observation_space, env.action_space, config=cfg, seed=1)
    agent.learn(env, n_problems)
    return agent, env


TCHEBYCHEFF = {"scalarisation": "tchebycheff", "p_i": (5.0, -3.0), "accrued": True}


@pytest.mark.parametrize("make", [xcs_agent, moxcs_agent, lambda: moxcs_agent("MODeepSeaTreasure-v0"),
                                  lambda: moxcs_agent("MODeepSeaTreasure-v0", **TCHEBYCHEFF)],
                         ids=["xcs", "moxcs", "moxcs-interval", "moxcs-tchebycheff"])  # fmt: skip
def test_save_load_round_trip_continues_identically(make, tmp_path):
    agent, env = make()
    path = tmp_path / "agent.npz"
    agent.save(path)
    loaded = type(agent).load(path)
    assert loaded.config == agent.config and loaded.action_names == agent.action_names
    for name, value in agent.core.pop.arrays().items():
        assert np.array_equal(value, loaded.core.pop.arrays()[name]), name
    assert loaded.core.t == agent.core.t
    obs, _ = env.reset(seed=3)
    assert loaded.act(obs, np.array([0.5, 0.5])) == agent.act(obs, np.array([0.5, 0.5]))
    # Learning goes on identically: the generator's state travelled with the file.
    h1 = agent.learn(env, 10)
    h2 = loaded.learn(env, 10)
    assert h1.steps == h2.steps and h1.exploit_steps == h2.exploit_steps
    for name, value in agent.core.pop.arrays().items():
        assert np.array_equal(value, loaded.core.pop.arrays()[name]), name
    assert not list(tmp_path.glob("*.tmp"))  # the atomic write leaves no temporary file


def test_load_rejects_truncated_foreign_and_other_agent_files(tmp_path):
    agent, _ = xcs_agent(3)
    good = tmp_path / "good.npz"
    agent.save(good)
    data = good.read_bytes()
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="truncated or foreign"):
        XCS.load(truncated)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.arange(3))
    with pytest.raises(ValueError, match=r"truncated or foreign|not a file written"):
        XCS.load(foreign)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ValueError, match=r"not an \.npz archive") as error:
        XCS.load(text)
    assert "pickle" not in str(error.value)  # numpy's own message suggests unpickling the file
    with pytest.raises(ValueError, match="holds a XCS agent, not a MOXCS"):
        MOXCS.load(good)
    # A file whose version field is not ours.
    with zipfile.ZipFile(good) as z:
        members = {n: z.read(n) for n in z.namelist()}
    import io
    import json

    meta = json.loads(str(np.load(io.BytesIO(members["meta.npy"]))[()]))
    meta["version"] = 999
    buf = io.BytesIO()
    np.save(buf, np.array(json.dumps(meta)))
    members["meta.npy"] = buf.getvalue()
    other = tmp_path / "other.npz"
    with zipfile.ZipFile(other, "w") as z:
        for n, b in members.items():
            z.writestr(n, b)
    with pytest.raises(ValueError, match="version 999"):
        XCS.load(other)


def test_rules_table_xcs():
    agent, _ = xcs_agent()
    table = agent.rules()
    assert len(table) == agent.core.pop.macro_size()
    assert table.columns == (
        "id",
        "condition",
        "action",
        "prediction",
        "error",
        "fitness",
        "numerosity",
        "experience",
    )
    row = table[0]
    assert set(row["condition"]) <= set("01#") and len(row["condition"]) == 16
    assert row["action"] in ("north", "east", "south", "west")
    nums = table.column("numerosity")
    assert nums == sorted(nums, reverse=True)
    text = str(table.head(3))
    assert "condition" in text and row["condition"] in text
    assert len(agent.rules(sort="id")) == len(table)
    with pytest.raises(ValueError, match="sort"):
        agent.rules(sort="nope")


def test_rules_table_moxcs_intervals():
    agent, _ = moxcs_agent("MODeepSeaTreasure-v0")
    table = agent.rules()
    assert "weight" in table.columns
    row = table[0]
    assert row["prediction"].shape == (2,) and row["weight"].shape == (2,)
    assert "[" in row["condition"] or "#" in row["condition"]


def test_explain_xcs_and_moxcs():
    agent, env = xcs_agent()
    obs, _ = env.reset(seed=0)
    ex = agent.explain(obs)
    assert ex.action == agent.act(obs)
    assert ex.prediction_array.shape == (1, 4)
    assert all(r["condition"] for r in ex.rules)
    text = str(ex)
    assert "prediction array" in text and "action:" in text
    m, menv = moxcs_agent()
    obs, _ = menv.reset(seed=0)
    ex = m.explain(obs, weights=[0.1, 0.9])
    assert ex.action == m.act(obs, [0.1, 0.9]) and ex.prediction_array.shape == (3, 4, 2)
    assert "0.1" in str(ex)


def test_action_names_come_from_the_env_or_the_caller():
    agent, _ = xcs_agent(1)
    assert agent.action_names == ("north", "east", "south", "west")
    named = XCS(gym.spaces.MultiBinary(2), gym.spaces.Discrete(2), action_names=["left", "right"])
    assert named.action_names == ("left", "right")


CONFIGS = [XCSConfig, MOXCSConfig, ParetoXCSConfig, ParetoQLearningConfig, QLearningConfig]


def field_docstrings() -> dict[str, dict[str, str | None]]:
    """Per class of ``agents/config.py``: each field it declares and the docstring under it (None if bare)."""
    tree = ast.parse(inspect.getsource(config_module))
    out = {}
    for node in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        docs = {}
        for stmt, nxt in zip(node.body, [*node.body[1:], None], strict=True):
            if isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name):
                is_doc = isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)
                docs[stmt.target.id] = nxt.value.value if is_doc else None  # type: ignore[union-attr]
        out[node.name] = docs
    return out


@pytest.mark.parametrize("cls", CONFIGS)
def test_every_config_field_is_documented_once_with_its_symbol_first(cls):
    """A field's meaning is the docstring of the base-most class declaring it, and starts with its symbol
    (or says it has none); a subclass that redeclares a field only to change its default may add why."""
    classes = field_docstrings()
    for field in dataclasses.fields(cls):
        docs = [
            classes[k.__name__][field.name] for k in cls.__mro__ if field.name in classes.get(k.__name__, {})
        ]
        meaning = docs[-1]
        assert meaning, f"{cls.__name__}.{field.name} has no docstring"
        assert meaning.startswith(("`", "(")), f"{cls.__name__}.{field.name}: the symbol comes first"
    for name in (
        "n",
        "beta",
        "gamma",
        "theta_ga",
        "p_hash",
        "epsilon_0",
        "theta_del",
        "theta_sub",
        "chi",
        "mu",
    ):
        if name in {f.name for f in dataclasses.fields(cls)}:
            assert classes["_ClassifierFields"][name].startswith("`"), name
    presets = [m for m in vars(cls) if m.startswith("thesis_")]
    for m in presets:
        assert "§" in getattr(cls, m).__doc__, m
        assert isinstance(getattr(cls, m)(), cls)


def test_no_field_docstring_is_written_twice():
    texts = [doc for docs in field_docstrings().values() for doc in docs.values() if doc]
    repeated = {doc[:60] for doc in texts if texts.count(doc) > 1}
    assert not repeated


def test_the_configs_and_presets_are_defined_in_agents_config_alone():
    import re
    from pathlib import Path

    import agents

    for cls in CONFIGS:
        assert cls.__module__ == "agents.config" and getattr(agents, cls.__name__) is cls
    for path in Path(agents.__file__).parent.rglob("*.py"):
        if path.name != "config.py":
            text = path.read_text()
            assert not re.search(r"def thesis_\w+|^class \w+Config\b", text, re.MULTILINE), path


def _vector_agents():
    from agents import ParetoQLearning, ParetoXCS

    env = gym.make("MOMaze4-v0")
    moxcs, _ = moxcs_agent()
    pql = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, seed=0)
    pxcs = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, seed=0)
    for agent in (pql, pxcs):
        agent.learn(env, 2)
    return env, (moxcs, pql, pxcs)


@pytest.mark.parametrize(
    ("weights", "message"),
    [
        ([np.nan, 1.0], "finite"),
        ([0.0, 0.0], "non-negative and not all zero"),
        ([-0.5, 1.5], "non-negative"),
        ([[0.5, 0.5]], r"2 entries \(shape \(2,\)\)"),
        ([1.0, 0.0, 0.0], "2 entries"),
        ("ab", "2 numbers"),
    ],
)
def test_a_bad_preference_is_refused_by_every_vector_agent(weights, message):
    env, agents = _vector_agents()
    obs, _ = env.reset(seed=0)
    for agent in agents:
        with pytest.raises(ValueError, match=message):
            agent.act(obs, weights)
        assert agent.act(obs, [0.3, 0.7]) in range(env.action_space.n)  # a good one still works
    with pytest.raises(ValueError, match="target must be finite"):
        agents[0].track(obs, [np.inf, 0.0])


@pytest.mark.parametrize("n_problems", [-1, 2.5, "3"])
def test_a_bad_budget_is_refused_by_every_learner(n_problems):
    from agents import QLearning

    env, agents = _vector_agents()
    scalar_env = LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
    q = QLearning(scalar_env.observation_space, scalar_env.action_space, seed=0)
    xcs, _ = xcs_agent(0)
    for agent, learn_env in [*((a, env) for a in agents), (q, scalar_env), (xcs, scalar_env)]:
        with pytest.raises(ValueError, match="n_problems"):
            agent.learn(learn_env, n_problems)
    assert len(q.learn(scalar_env, 0).steps) == 0  # zero is a valid, empty budget


@pytest.mark.parametrize("name", ["XCS", "MOXCS"])
def test_explain_says_when_no_rule_matches(name):
    from gymnasium import spaces

    import agents

    cls = getattr(agents, name)
    kwargs = {"reward_dim": 2} if name == "MOXCS" else {}
    agent = cls(spaces.MultiBinary(4), spaces.Discrete(3), seed=0, **kwargs)
    obs = np.array([1, 0, 1, 0], dtype=np.int8)
    text = str(agent.explain(obs))
    assert "matching rules: 0" in text
    assert text.splitlines()[-1] == "action: 0 (no rule matches: act() falls back to the first action)"
    assert agent.act(obs, np.array([0.5, 0.5])) == 0
