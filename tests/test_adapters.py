"""morl-baselines agents in the harness: the adapters (with morl-baselines installed; they skip without it)
and what they rest on that needs no morl-baselines (the paused train, the registry, random-start fronts).

Kept fast: a few hundred env steps and small networks per test."""

from __future__ import annotations

import json
import subprocess
import sys
import threading

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs  # noqa: F401
from mo_lcs_envs.benchmark import adapters, agent_names, make_agent
from mo_lcs_envs.benchmark.cli import main
from mo_lcs_envs.benchmark.morl_training import BudgetEnv, PausedTrain
from mo_lcs_envs.evaluation import evaluate

NAMES = ["envelope", "gpi-ls", "gpi-pd", "pql", "morld"]
# small networks and buffers, learning from the first steps: a few hundred steps per test
TINY_NET = {"net_arch": [16, 16], "batch_size": 16, "learning_starts": 20, "buffer_size": 2000}
TINY = {
    "envelope": dict(TINY_NET),
    "gpi-ls": {**TINY_NET, "gradient_updates": 1, "train": {"timesteps_per_iter": 100}},
    "gpi-pd": {
        **TINY_NET,
        "gradient_updates": 1,
        "dynamics_net_arch": [16, 16],
        "dynamics_buffer_size": 2000,
        "dynamics_rollout_starts": 100,
        "dynamics_rollout_batch_size": 50,
        "dynamics_ensemble_size": 2,
        "dynamics_num_elites": 1,
        "train": {"timesteps_per_iter": 100},
    },
    "pql": {"gamma": 1.0, "epsilon_decay_steps": 200},
    "morld": {
        "pop_size": 2,
        "exchange_every": 100,
        "policy_args": {"net_arch": [16, 16], "batch_size": 16, "learning_starts": 20, "buffer_size": 2000},
        "train": {"num_eval_episodes_for_front": 1},
    },
}


def position_env(env_id: str = "MOMaze4-v0", **kwargs) -> gym.Env:
    return gym.make(env_id, obs_mode="position", **kwargs)


# ------------------------------------------------------------------ without morl-baselines
def test_a_random_start_env_has_no_single_front_and_says_how_to_get_one():
    env = gym.make("MOMaze4-v0").unwrapped
    with pytest.raises(ValueError) as info:
        env.pareto_front(0.99)  # what morl-baselines' scripts call
    message = str(info.value)
    assert "MOMaze4-v0 starts each episode in a random open cell" in message
    assert "start=(row, col)" in message and "pareto_fronts(gamma)" in message
    cell = env.open_cells[3]
    fixed = gym.make("MOMaze4-v0", start=cell).unwrapped
    np.testing.assert_array_equal(fixed.pareto_front(0.99), env.pareto_front(0.99, start=cell))
    # Deep Sea Treasure starts at its surface: its front needs no start
    dst = gym.make("MODeepSeaTreasure-v0").unwrapped
    np.testing.assert_array_equal(dst.pareto_front(0.99), dst.pareto_front(0.99, start=(0, 0)))


def test_the_adapters_import_neither_torch_nor_morl_baselines():
    code = (
        "import sys, mo_lcs_envs.benchmark.adapters, mo_lcs_envs.benchmark.cli; "
        "print(sorted(m for m in ('torch', 'morl_baselines', 'wandb') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_every_algorithm_is_registered_under_morl_baselines_names():
    names = agent_names()
    for name in NAMES:
        assert f"morl-baselines:{name}" in names
        assert names[f"morl-baselines:{name}"].endswith("(needs morl-baselines)") != adapters.available()


@pytest.mark.skipif(adapters.available(), reason="morl-baselines is installed")
def test_without_morl_baselines_its_agents_are_a_one_line_error(tmp_path, capsys):
    args = [
        "bench",
        "--agent",
        "morl-baselines:envelope",
        "--env",
        "MOMaze4-v0",
        "--out",
        str(tmp_path / "o"),
    ]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(
        "needs morl-baselines, which is not installed: pip install morl-baselines (docs/morl_baselines.md)"
    )
    assert not (tmp_path / "o").exists()


class _Counting:
    """A train() of the shape morl-baselines' have: reset, then step until an episode ends, forever."""

    def __init__(self, env: BudgetEnv, fail_at: int | None = None) -> None:
        self.env, self.fail_at, self.steps = env, fail_at, 0
        self.thread: threading.Thread | None = None

    def train(self) -> None:
        self.thread = threading.current_thread()
        while True:
            self.env.reset()
            while True:
                *_, terminated, truncated, _ = self.env.step(0)
                self.steps += 1
                if self.steps == self.fail_at:
                    raise RuntimeError("the algorithm failed")
                if terminated or truncated:
                    break


def _paused(fail_at: int | None = None) -> tuple[BudgetEnv, _Counting, PausedTrain]:
    env = BudgetEnv(gym.make("MOMaze4-v0", start=(1, 1), max_episode_steps=7))
    algorithm = _Counting(env, fail_at)
    paused = PausedTrain(algorithm.train, "counting")
    env.paused = paused
    return env, algorithm, paused


def test_a_paused_train_takes_exactly_its_step_and_episode_budgets():
    _, algorithm, paused = _paused()
    assert paused.run(steps=10) == [7]  # one whole episode of 7 steps, and 3 of the next
    assert algorithm.steps == 10
    assert paused.run(episodes=2) == [7, 7]  # the episode under way (4 steps) ends, then a whole one
    assert algorithm.steps == 21
    assert paused.run(steps=1) == [] and algorithm.steps == 22
    paused.close()
    assert algorithm.thread is not None and not algorithm.thread.is_alive()
    assert paused.run(steps=5) == [] and algorithm.steps == 22  # closed: it learns no more


def test_an_error_in_a_paused_train_reaches_learn_in_its_own_thread():
    _, _, paused = _paused(fail_at=3)
    with pytest.raises(RuntimeError, match="the algorithm failed"):
        paused.run(steps=10)
    assert paused.finished


def test_wrap_refuses_what_morl_baselines_did_not_make():
    with pytest.raises(TypeError, match="wrap\\(\\) takes a morl-baselines agent, got object"):
        adapters.wrap(object())


# ------------------------------------------------------------------ with morl-baselines
@pytest.fixture
def morl(monkeypatch):
    pytest.importorskip("morl_baselines")
    monkeypatch.setenv("WANDB_MODE", "disabled")  # morl-baselines imports wandb; nothing may log to it


def built(name: str, env: gym.Env, seed: int = 0, **config):
    return make_agent(f"morl-baselines:{name}", env, seed, {**TINY[name], **config})


@pytest.mark.parametrize("name", ["envelope", "gpi-ls", "gpi-pd", "morld"])
def test_an_agent_learns_exactly_its_step_budget_acts_on_numpy_observations_and_is_scored(morl, name):
    import wandb

    from mo_lcs_envs.benchmark.runner import StepCounter

    env = StepCounter(position_env())
    agent = built(name, env)
    obs, _ = env.reset(seed=0)
    assert isinstance(agent.act(obs, np.array([0.5, 0.5])), int)  # before any learning too (GPI)
    finished = agent.learn(env, n_steps=150)["steps"]
    assert env.steps == 150 and sum(finished) <= 150  # the last episode may be under way
    agent.learn(env, n_steps=50)
    assert env.steps == 200
    result = evaluate(agent, position_env(), gamma=0.9)
    assert 0.0 <= result["op"] <= 1.0 and result["thv"] >= 0
    assert wandb.run is None  # log=False: nothing went to wandb
    agent.close()


# Pillow 12 deprecates fromarray(mode=), which the rollout GIF's writer passes (fixed there, not here)
@pytest.mark.filterwarnings("ignore:'mode' parameter is deprecated:DeprecationWarning")
def test_the_harness_runs_a_step_budget_with_the_env_its_agent_was_built_with(morl, tmp_path):
    from mo_lcs_envs.benchmark import Experiment, format_table, run

    experiment = Experiment(
        env_id="MOMaze4-v0",
        env_kwargs={"obs_mode": "position"},
        agent="morl-baselines:envelope",
        agent_config=TINY["envelope"],
        steps=200,
        eval_every=100,
        gamma=0.9,
    )
    summary = run(experiment, tmp_path / "o", progress=False, plots=False, log=lambda _: None)
    rows = json.loads((tmp_path / "o" / "seeds" / "seed_0.json").read_text())["curve"]
    assert [r["env_steps"] for r in rows] == [0, 100, 200]  # learn(env, n_steps=...): exactly
    assert format_table(summary).startswith("after 200 env steps")


def test_a_seed_learns_the_same_twice(morl):
    curves = []
    for _ in range(2):
        env = position_env()
        agent = built("envelope", env, seed=3)
        agent.learn(env, n_steps=120)
        curves.append(evaluate(agent, position_env(), gamma=0.9)["returns_start"])
        agent.close()
    assert curves[0] == curves[1]


def test_an_episode_budget_is_whole_episodes(morl):
    from mo_lcs_envs.benchmark.runner import StepCounter

    env = StepCounter(position_env(max_episode_steps=10))
    agent = built("envelope", env)
    taken = 0
    for done in (3, 6):
        steps = agent.learn(env, 3)["steps"]
        taken += sum(steps)
        assert len(steps) == 3 and all(1 <= s <= 10 for s in steps)
        # paused before the next episode's reset: no step of a fourth episode was taken
        assert env.episodes == done and env.steps == taken
    agent.close()


def test_learn_refuses_another_env_than_the_agent_was_built_with(morl):
    agent = built("envelope", position_env())
    with pytest.raises(ValueError, match="learns in the env it was built with"):
        agent.learn(position_env(), n_steps=10)
    with pytest.raises(ValueError, match="one of them"):
        agent.learn(agent.env.env, 5, n_steps=5)


@pytest.mark.parametrize("name, suffix", [("envelope", ".tar"), ("gpi-ls", ".tar"), ("pql", ".npz")])
def test_save_and_load_through_the_agents_own_methods_act_the_same(morl, tmp_path, name, suffix):
    env_id = "MODeepSeaTreasure-v0" if name == "pql" else "MOMaze4-v0"
    env = position_env(env_id)
    agent = built(name, env)
    agent.learn(env, n_steps=150)
    path = tmp_path / f"agent{suffix}"
    agent.save(path)
    cls = type(agent)
    loaded = cls.load(path, position_env(env_id), **TINY[name])
    weights = np.array([[0.9, 0.1], [0.5, 0.5], [0.1, 0.9]])
    for cell in env.unwrapped.open_cells[:10]:
        obs = env.unwrapped.observation_of(cell)
        assert [agent.act(obs, w) for w in weights] == [loaded.act(obs, w) for w in weights]
    with pytest.raises(ValueError, match=f"saves to a{'n' if suffix == '.npz' else ''} {suffix}"):
        agent.save(tmp_path / "agent.bin")
    agent.close()


def test_a_file_saved_with_other_settings_is_a_value_error_naming_it(morl, tmp_path):
    env = position_env()
    agent = built("envelope", env)
    agent.save(tmp_path / "e.tar")
    with pytest.raises(ValueError, match=r"cannot load .*e\.tar into Envelope: .*same config"):
        type(agent).load(tmp_path / "e.tar", position_env(), **{**TINY["envelope"], "net_arch": [8]})


def test_pql_acts_on_its_q_sets_and_is_scored_on_its_tracked_front(morl):
    env = position_env("MODeepSeaTreasure-v0", treasures="convex")
    agent = built("pql", env)
    agent.learn(env, n_steps=600)
    obs, _ = env.reset()
    front = agent.predict_front(obs)
    assert front.shape[1] == 2 and len(front) >= 1
    result = evaluate(agent, position_env("MODeepSeaTreasure-v0", treasures="convex"))
    assert result["set_source"] == "tracked" and "set_recall_start" in result
    # act's greedy choice is the tried action holding the best w . q
    for w in (np.array([0.9, 0.1]), np.array([0.1, 0.9])):
        state = agent._state(obs)
        values = {a: max(np.array(list(agent.agent.get_q_set(state, a))) @ w) for a in agent._tried(state)}
        assert agent.act(obs, w) == max(values, key=lambda a: (values[a], -a))


def test_pql_needs_integer_observations_and_says_which_obs_mode(morl):
    with pytest.raises(ValueError, match="obs_mode='position'"):
        make_agent("morl-baselines:pql", gym.make("MOMaze4-v0"), 0, {})


def test_a_morl_baselines_class_named_as_module_class_is_wrapped_with_log_off(morl):
    env = position_env()
    agent = make_agent("morl_baselines.multi_policy.envelope.envelope:Envelope", env, 0, TINY["envelope"])
    assert isinstance(agent, adapters.Envelope) and agent.agent.log is False
    assert isinstance(agent.act(env.reset(seed=0)[0], np.array([0.5, 0.5])), int)


def test_a_config_key_its_constructor_or_train_does_not_take_is_a_one_line_error(morl, tmp_path, capsys):
    base = ["bench", "--agent", "morl-baselines:envelope", "--env", "MOMaze4-v0", "--steps", "10"]
    base += ["--env-kwargs", '{"obs_mode": "position"}', "--out", str(tmp_path / "o")]
    assert main([*base, "--config", '{"lerning_rate": 0.1}']) == 2
    assert "Envelope() takes no argument(s) 'lerning_rate'" in capsys.readouterr().err
    assert main([*base, "--config", '{"train": {"eval_freqq": 3}}']) == 2
    assert "Envelope.train() takes no argument(s) 'eval_freqq'" in capsys.readouterr().err
    assert main([*base, "--config", '{"log": true}']) == 2
    assert "the config cannot set 'log'" in capsys.readouterr().err


def test_score_a_pre_trained_envelope_from_its_file(morl, tmp_path, capsys):
    env = position_env()
    agent = built("envelope", env)
    agent.learn(env, n_steps=100)
    agent.save(tmp_path / "envelope.tar")
    args = ["score", "--agent", "morl-baselines:envelope", "--env", "MOMaze4-v0", "--gamma", "0.9"]
    args += ["--env-kwargs", '{"obs_mode": "position"}', "--agent-file", str(tmp_path / "envelope.tar")]
    assert main([*args, "--config", json.dumps(TINY["envelope"])]) == 0
    out = capsys.readouterr().out
    assert out.startswith("pre-trained (scored without learning)")
    expected = evaluate(agent, position_env(), gamma=0.9)
    thv = next(line for line in out.splitlines() if line.startswith("thv "))
    assert f"{expected['thv']:.1f}" in thv or f"{expected['thv']:,.0f}" in thv


def test_the_python_example_of_the_docs_page_runs(morl, tmp_path, monkeypatch):
    from pathlib import Path

    page = (Path(__file__).parent.parent / "docs" / "morl_baselines.md").read_text()
    (example,) = [block.split("```", 1)[0] for block in page.split("```python\n")[1:]]
    monkeypatch.chdir(tmp_path)
    printed = []
    monkeypatch.setattr("builtins.print", lambda *args: printed.append(args))
    exec(compile(example, "docs/morl_baselines.md", "exec"), {})
    ((op, ratio),) = printed
    assert 0.0 <= op <= 1.0 and ratio >= 0.0
    assert (tmp_path / "runs" / "envelope.tar").is_file()


def test_wrap_checks_the_train_arguments_it_is_given(morl):
    from morl_baselines.multi_policy.envelope.envelope import Envelope

    from mo_lcs_envs.benchmark.runner import StepCounter

    env = StepCounter(position_env())
    agent = Envelope(env, log=False, seed=0, **TINY["envelope"])
    with pytest.raises(ValueError, match=r"Envelope\.train\(\) takes no argument\(s\) 'total_timesteps'"):
        adapters.wrap(agent, train={"total_timesteps": 5})  # the budget is learn()'s
    wrapped = adapters.wrap(agent, train={"num_eval_episodes_for_front": 1})
    assert adapters.wrap(wrapped) is wrapped
    wrapped.learn(env, n_steps=30)
    assert env.steps == 30
    wrapped.close()
