"""The benchmark harness and the `mo-lcs` command, tried as a user would."""

from __future__ import annotations

import functools
import json
import os
import re
import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

from mo_lcs_envs.benchmark import Experiment, ExperimentMismatch, UnknownAgent, format_table, make_agent, run
from mo_lcs_envs.benchmark.cli import main
from mo_lcs_envs.evaluation import evaluate

TESTS = Path(__file__).parent
SMALL = {"env_id": "MOMaze4-v0", "problems": 20, "eval_every": 10}


def cli(*args: str, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    environ = {**os.environ, "PYTHONPATH": str(TESTS), **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "mo_lcs_envs.benchmark.cli", *args],
        capture_output=True,
        text=True,
        env=environ,
        timeout=timeout,
    )


@pytest.fixture(autouse=True)
def third_party_on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(TESTS))


def test_run_writes_results_plots_and_video_then_reuses_finished_seeds(tmp_path, capsys):
    experiment = Experiment(agent="random", seeds=(0, 1), **SMALL)
    summary = run(experiment, tmp_path, progress=False, workers=1)
    assert [c["problem"] for c in summary["checkpoints"]] == [0, 10, 20]
    for name in (
        "experiment.json",
        "summary.json",
        "learning_curves.png",
        "front.png",
        "policy_map.png",
        "rollout.gif",
    ):
        assert (tmp_path / name).is_file(), name
    seeds = sorted(p.name for p in (tmp_path / "seeds").iterdir())
    assert seeds == ["seed_0.json", "seed_1.json"]
    first = json.loads((tmp_path / "seeds" / "seed_1.json").read_text())
    assert first["complete"] and first["curve"][-1]["env_steps"] > 0
    assert {"thv", "thv_star", "op", "op_per_weight", "front_recall", "front_precision", "hv_start"} <= set(
        first["curve"][-1]
    )
    capsys.readouterr()
    again = run(experiment.with_seeds((0, 1, 2)), tmp_path, progress=False, workers=1)
    out = capsys.readouterr().out
    assert "reusing the finished results of seed(s) 0, 1" in out and "running seed(s) 2" in out
    assert again["seeds"] == [0, 1, 2]
    assert json.loads((tmp_path / "seeds" / "seed_1.json").read_text()) == first  # untouched
    assert not list(tmp_path.rglob("*.tmp"))


def test_a_different_experiment_in_the_same_folder_is_an_error(tmp_path):
    run(Experiment(agent="random", **SMALL), tmp_path, progress=False, plots=False)
    with pytest.raises(ExperimentMismatch, match="problems"):
        run(Experiment(agent="random", **{**SMALL, "problems": 30}), tmp_path, progress=False, plots=False)


def test_seeds_are_deterministic_and_parallel_equals_sequential(tmp_path):
    experiment = Experiment(agent="third_party_agent:SlowLearner", seeds=(0, 1), **SMALL)
    a = run(experiment, tmp_path / "a", progress=False, workers=1, plots=False)
    b = run(experiment, tmp_path / "b", progress=False, workers=2, plots=False)
    assert a["checkpoints"] == b["checkpoints"]


def test_third_party_agent_with_only_act_from_python_and_cli(tmp_path):
    from third_party_agent import AlwaysEast

    result = evaluate(AlwaysEast(), "MOMaze4-v0")
    assert 0 <= result["op"] < 1
    done = cli(
        "bench",
        "--agent",
        "third_party_agent:AlwaysEast",
        "--env",
        "MOMaze4-v0",
        "--problems",
        "10",
        "--seeds",
        "1",
        "--eval-every",
        "10",
        "--out",
        str(tmp_path / "run"),
        "--no-progress",
    )
    assert done.returncode == 0, done.stderr
    assert "thv_ratio" in done.stdout and (tmp_path / "run" / "rollout.gif").is_file()


def test_killed_run_resumes_without_redoing_finished_seeds(tmp_path):
    out = tmp_path / "run"
    args = (
        "bench",
        "--agent",
        "third_party_agent:SlowLearner",
        "--config",
        '{"die_on_seed": 1}',
        "--env",
        "MOMaze4-v0",
        "--problems",
        "10",
        "--eval-every",
        "5",
        "--seeds",
        "3",
        "--workers",
        "1",
        "--out",
        str(out),
        "--no-progress",
    )
    killed = cli(*args, env={"MO_LCS_TEST_DIE": "1"})
    assert killed.returncode == 3  # died hard in the middle of seed 1
    assert sorted(p.name for p in (out / "seeds").iterdir()) == ["seed_0.json"]
    assert not list(out.rglob("*.tmp"))  # the seed died while learning, not while writing
    seed0 = (out / "seeds" / "seed_0.json").read_text()
    resumed = cli(*args)
    assert resumed.returncode == 0, resumed.stderr
    assert "reusing the finished results of seed(s) 0" in resumed.stdout
    assert "running seed(s) 1, 2" in resumed.stdout
    assert (out / "seeds" / "seed_0.json").read_text() == seed0
    json.loads((out / "summary.json").read_text())


THIRD_PARTY_TYPO = ["--config", '{"n": 1}', "--out", "X"]


# Agents a third party could get wrong, imported by the harness as broken_agents:Class (see the fixture).
class FromEnv:
    @classmethod
    def from_env(cls, env, seed=0, alpha=0.1):
        return cls()

    def act(self, obs, weights):
        return 0


class NeedsTable:
    def __init__(self, action_space, table):
        self.table = table

    def act(self, obs, weights):
        return 0


class NoAct:
    def __init__(self, action_space):
        pass


class FailsInside:
    def __init__(self, action_space):
        len(action_space.n)  # a TypeError of its own: the harness must not call it a config mistake

    def act(self, obs, weights):
        return 0


@pytest.fixture
def broken_agents(monkeypatch):
    module = types.ModuleType("broken_agents")
    for cls in (FromEnv, NeedsTable, NoAct, FailsInside):
        setattr(module, cls.__name__, cls)
    # callables without a __name__ of their own
    module.Partial = functools.partial(NeedsTable, table=7)
    module.Factory = type(
        "Factory", (), {"__call__": lambda self, action_space: NeedsTable(action_space, 8)}
    )()
    monkeypatch.setitem(sys.modules, "broken_agents", module)


BENCH_MAZE = ["bench", "--env", "MOMaze4-v0", "--out", "X"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["bench", "--agent", "nobody", "--env", "MOMaze4-v0", "--out", "X"], "unknown agent"),
        (["bench", "--agent", "random", "--env", "NoSuchEnv-v0", "--out", "X"], "unknown env"),
        (
            ["bench", "--agent", "random", "--env", "MOMaze4-v0", "--problems", "-2", "--out", "X"],
            "integer >= 0",
        ),
        (
            ["bench", "--agent", "random", "--env", "MOMaze4-v0", "--weights", "0.5,0.6", "--out", "X"],
            "sum to 1",
        ),
        (["bench", "--agent", "random", "--env", "MOMaze4-v0", "--weights", "1,0,0", "--out", "X"], "shape"),
        (["bench", "--agent", "random", "--env", "MOMaze4-v0", "--out", "FILE"], "is a file"),
        (["bench", "--agent", "random", "--env", "MOMaze4-v0", "--config", "{bad", "--out", "X"], "JSON"),
        (["bench", "--agent", "nomodule:Agent", "--env", "MOMaze4-v0", "--out", "X"], "cannot import"),
        (
            ["bench", "--agent", "moxcs", "--env", "MOMaze4-v0", "--config", '{"nn": 5}', "--out", "X"],
            "MOXCSConfig has no field(s) 'nn'",
        ),
        (
            ["bench", "--agent", "pql", "--env", "MOMaze4-v0", "--config", '{"gama": 0.9}', "--out", "X"],
            "has no field(s) 'gama'",
        ),
        (
            ["bench", "--agent", "third_party_agent:SlowLearner", "--env", "MOMaze4-v0", *THIRD_PARTY_TYPO],
            "SlowLearner() takes no argument(s) 'n'",
        ),
        (
            ["bench", "--agent", "random", "--env", "MOMaze4-v0", "--out", "FILE/sub"],
            "cannot create the folder",
        ),
        (
            [*BENCH_MAZE, "--agent", "broken_agents:FromEnv", "--config", '{"zz": 3}'],
            "FromEnv.from_env() takes no argument(s) 'zz'; it takes: alpha",
        ),
        (
            [*BENCH_MAZE, "--agent", "broken_agents:FromEnv", "--config", '{"seed": 3}'],
            "FromEnv.from_env(): the config cannot set 'seed', the harness passes it",
        ),
        ([*BENCH_MAZE, "--agent", "broken_agents:NeedsTable"], "NeedsTable() needs argument(s) 'table'"),
        ([*BENCH_MAZE, "--agent", "broken_agents:NoAct"], "NoAct has no callable act(obs, weights)"),
        # an eval env the learned agent cannot act in is refused before seed 0 learns (moxcs), and not
        # scored without a word (random, which never looks at its observations)
        (
            [*BENCH_MAZE, "--agent", "moxcs", "--eval-env", "MODeepSeaTreasure-v0"],
            "observation space MultiBinary(16) in MOMaze4-v0, MultiDiscrete([11 10]) in MODeepSeaTreasure-v0",
        ),
        (
            [*BENCH_MAZE, "--agent", "random", "--eval-env", "MODeepSeaTreasure-v0"],
            "cannot score on the eval env MODeepSeaTreasure-v0 an agent that learns in MOMaze4-v0",
        ),
        (
            [*BENCH_MAZE, "--agent", "random", "--eval-env", "MOCorridor-v0"],
            "action space Discrete(4) in MOMaze4-v0, Discrete(2) in MOCorridor-v0",
        ),
        (
            [
                "bench",
                "--agent",
                "random",
                "--env",
                "CoinRun-Env1-v0",
                "--eval-env",
                "MOCoinRun-Env1-v0",
                "--out",
                "X",
            ],
            "reward dimension 1 in CoinRun-Env1-v0, 2 in MOCoinRun-Env1-v0",
        ),
        (["reproduce", "no-such-experiment"], "unknown experiment"),
        (["render", "--env", "NoSuchEnv-v0", "--out", "x.gif"], "unknown env"),
        (["render", "--env", "MOMaze4-v0", "--out", "x.png"], "must end in .gif or .mp4"),
        (["render", "--env", "MOMaze4-v0", "--out", "FILE/x.gif"], "cannot write --out"),
        (["render", "--env", "MOMaze4-v0", "--agent", "moxcs", "--out", "x.gif"], "pass --agent-file"),
        (
            [
                "bench",
                "--agent",
                "random",
                "--env",
                "MOMaze4-v0",
                "--env-kwargs",
                '{"bogus": 1}',
                "--out",
                "X",
            ],
            "cannot make MOMaze4-v0 with env_kwargs",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path, capsys, broken_agents, args, message):
    (tmp_path / "FILE").write_text("not a folder")
    args = [str(tmp_path / a) if a in ("X", "FILE", "FILE/sub", "FILE/x.gif") else a for a in args]
    with pytest.raises(SystemExit) if "--problems" in args else _no_exit():
        code = main(args)
        assert code == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) <= 2 and "Traceback" not in err
    assert not (tmp_path / "X").exists()  # nothing written: a corrected rerun into X is not refused


class _no_exit:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.parametrize(
    "budget", [["--problems", "-1"], ["--steps", "0"], ["--problems", "10", "--steps", "100"]]
)
def test_a_negative_or_double_budget_exits_2(budget, capsys):
    with pytest.raises(SystemExit) as info:
        main(["bench", "--agent", "random", "--env", "MOMaze4-v0", *budget, "--out", "x"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ("expected" in err or "not allowed with" in err)


def test_list_experiments_render(tmp_path, capsys):
    assert main(["list"]) == 0
    listing = capsys.readouterr().out
    assert "MOMaze4-v0" in listing and "MODeepSeaTreasure-v0" in listing
    assert main(["experiments"]) == 0
    experiments = capsys.readouterr().out
    assert "ch4-maze4-moxcs" in experiments and "Table 4.1" in experiments
    assert (
        main(["render", "--env", "MOMaze4-v0", "--out", str(tmp_path / "r.gif"), "--weights", "0.1,0.9"]) == 0
    )
    assert (tmp_path / "r.gif").is_file()


def test_reproduce_says_which_agent_is_missing(capsys, monkeypatch):
    from mo_lcs_envs.benchmark import agents_registry, thesis

    monkeypatch.setitem(
        agents_registry._REGISTRY,
        "future-agent",
        agents_registry.AgentEntry("future-agent", "lands later", target="agents:NoSuchAgentYet"),
    )
    monkeypatch.setitem(
        thesis.EXPERIMENTS, "future", Experiment(env_id="MOMaze4-v0", agent="future-agent", name="future")
    )
    assert main(["reproduce", "future"]) == 2
    assert "needs agent 'future-agent', which is not available yet" in capsys.readouterr().err
    assert main(["experiments"]) == 0
    assert "future  " in capsys.readouterr().out  # listed, with the agent it still needs
    with pytest.raises(UnknownAgent, match="not available yet"):
        make_agent("future-agent", None, 0)  # pyright: ignore[reportArgumentType]  (never reaches env)


def test_unknown_agent_and_config_errors(tmp_path):
    import gymnasium as gym

    env = gym.make("MOMaze4-v0")
    with pytest.raises(UnknownAgent):
        make_agent("nobody", env, 0)
    with pytest.raises(ValueError, match="no config"):
        make_agent("random", env, 0, {"n": 3})


def test_a_third_party_constructor_is_called_as_its_signature_says(broken_agents):
    import gymnasium as gym

    env = gym.make("MOMaze4-v0")
    assert make_agent("broken_agents:NeedsTable", env, 0, {"table": 3}).table == 3
    assert make_agent("broken_agents:Partial", env, 0).table == 7
    assert make_agent("broken_agents:Factory", env, 0).table == 8
    # the signature fits: a TypeError raised inside the constructor is the agent's own bug, shown as itself
    with pytest.raises(TypeError, match="has no len"):
        make_agent("broken_agents:FailsInside", env, 0)


def test_ray_backend_gives_the_local_numbers(tmp_path):
    pytest.importorskip("ray")
    experiment = Experiment(agent="third_party_agent:SlowLearner", seeds=(0, 1), **SMALL)
    local = run(experiment, tmp_path / "local", progress=False, plots=False, workers=1)
    env = {**os.environ, "PYTHONPATH": str(TESTS) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    os.environ["PYTHONPATH"] = env["PYTHONPATH"]  # Ray's workers import the third party's module
    remote = run(experiment, tmp_path / "ray", progress=False, plots=False, backend="ray", workers=2)
    assert remote["checkpoints"] == local["checkpoints"]


def test_mp4_written_when_an_encoder_is_installed(tmp_path):
    from mo_lcs_envs.rendering import mp4_available

    if not mp4_available():
        pytest.skip("imageio-ffmpeg is not installed")
    run(Experiment(agent="random", **SMALL), tmp_path, progress=False, plots=False)
    import imageio.v2 as imageio

    video = tmp_path / "rollout.mp4"
    assert video.stat().st_size > 1000
    reader = imageio.get_reader(video)
    assert reader.get_meta_data()["fps"] == 4
    assert reader.get_data(0).shape == (8 * 48, 8 * 48, 3)
    # `mo-lcs render` picks the format from the suffix: an .mp4 is an MP4, not GIF bytes
    assert main(["render", "--env", "MOMaze4-v0", "--out", str(tmp_path / "r.mp4")]) == 0
    assert imageio.get_reader(tmp_path / "r.mp4").get_meta_data()["fps"] == 4


def test_render_a_saved_baseline_agent(tmp_path, capsys):
    from mo_lcs_envs.benchmark import is_available

    if not is_available("moxcs"):
        pytest.skip("MOXCS has not landed")
    import gymnasium as gym

    from agents import MOXCS, MOXCSConfig

    env = gym.make("MOMaze4-v0")
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=MOXCSConfig(n=500), seed=0)
    agent.learn(env, 5)
    agent.save(tmp_path / "moxcs.npz")
    out = tmp_path / "rollout.gif"
    args = ["render", "--env", "MOMaze4-v0", "--agent", "moxcs", "--agent-file", str(tmp_path / "moxcs.npz")]
    assert main([*args, "--weights", "0.1,0.9;0.9,0.1", "--out", str(out)]) == 0
    assert out.is_file() and "2 weight(s)" in capsys.readouterr().out
    assert main([*args[:-1], str(tmp_path / "missing.npz"), "--out", str(out)]) == 2
    assert (
        main(
            ["render", "--env", "MOMaze4-v0", "--agent-file", str(tmp_path / "moxcs.npz"), "--out", str(out)]
        )
        == 2
    )


def test_generalisation_scores_on_the_eval_env(tmp_path):
    """eval_env_id: learn the single maze, score every open cell of the three copies (thesis §4.6.1)."""
    experiment = Experiment(
        env_id="MOMultiMaze-Single-v0",
        eval_env_id="MOMultiMaze-v0",
        agent="random",
        problems=10,
        eval_every=10,
    )
    summary = run(experiment, tmp_path, progress=False, plots=False)
    thv_star_multi = summary["final"]["thv_star"]["mean"]
    from mo_lcs_envs.evaluation import thv_star

    assert thv_star_multi == pytest.approx(thv_star("MOMultiMaze-v0"))
    assert thv_star_multi > thv_star("MOMultiMaze-Single-v0")
    seed = json.loads((tmp_path / "seeds" / "seed_0.json").read_text())
    assert seed["curve"][-1]["env_steps"] > 0  # it learned in the single maze
    with pytest.raises(ValueError, match="unknown env id"):
        run(
            Experiment(env_id="MOMaze4-v0", eval_env_id="Nope-v0", agent="random"),
            tmp_path / "x",
            progress=False,
        )


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_seed_keeps_the_other_seeds_results(tmp_path, workers):
    experiment = Experiment(
        agent="third_party_agent:SlowLearner", seeds=(0, 1, 2), agent_config={"raise_on_seed": 1}, **SMALL
    )
    with pytest.raises(RuntimeError, match="seed 1 failed on purpose"):
        run(experiment, tmp_path, progress=False, workers=workers, plots=False)
    assert sorted(p.name for p in (tmp_path / "seeds").iterdir()) == ["seed_0.json", "seed_2.json"]


@pytest.mark.skipif(os.name != "posix", reason="SIGTERM")
def test_sigterm_stops_the_workers_and_keeps_finished_seeds(tmp_path):
    import signal
    import time

    out = tmp_path / "run"
    args = [
        sys.executable,
        "-m",
        "mo_lcs_envs.benchmark.cli",
        "bench",
        "--agent",
        "third_party_agent:SlowLearner",
    ]
    args += ["--config", '{"sleep": 8}', "--env", "MOMaze4-v0", "--problems", "4", "--eval-every", "2"]
    args += ["--seeds", "2", "--workers", "2", "--no-progress", "--out", str(out)]
    environ = {**os.environ, "PYTHONPATH": str(TESTS)}
    process = subprocess.Popen(args, env=environ, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out / "experiment.json").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(2)  # both seeds are in their 8 s sleep now
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=30)
    assert process.returncode == 143, err
    assert "finished seeds are kept" in err
    time.sleep(10)  # a worker left running would have finished its seed and written the video by now
    assert not (out / "rollout.gif").exists() and not (out / "seeds").exists()


@pytest.mark.parametrize("env_id", ["MOCoinRun-Env1-v0", "MOCoinRunStepVsReward-Env5-v0"])
def test_coinrun_runs_write_their_plots_with_or_without_a_front(tmp_path, env_id):
    # Action Bias defines no front: the plots leave the true front out instead of failing
    experiment = Experiment(agent="random", env_id=env_id, problems=2, eval_every=1, gamma=0.9, seeds=(0,))
    summary = run(experiment, tmp_path, progress=False, workers=1)
    assert (tmp_path / "front.png").is_file()
    assert any(p.endswith("front.png") for p in summary["plots"])


def test_gamma_1_and_1_0_are_the_same_experiment(tmp_path):
    run(Experiment(agent="random", seeds=(0,), gamma=1, **SMALL), tmp_path, progress=False, plots=False)
    again = run(
        Experiment(agent="random", seeds=(0,), gamma=1.0, **SMALL), tmp_path, progress=False, plots=False
    )
    assert again["seeds"] == [0]


def test_every_thesis_experiment_builds_its_agent_config():
    # a preset name that no config has would only fail when someone runs `mo-lcs reproduce`
    from mo_lcs_envs.benchmark import agents_registry, runner, thesis

    for name, experiment in thesis.EXPERIMENTS.items():
        if not agents_registry.is_available(experiment.agent):
            continue
        env, values = runner.make_learning_env(experiment)  # takes the harness' own keys out
        env.close()
        cls = agents_registry.agent_class(experiment.agent)
        config = agents_registry.baseline_config(cls.config_class, values)
        assert hasattr(config, "gamma"), name
        if experiment.agent in ("moxcs", "pareto-xcs", "pql"):  # multi-objective: learns as it is scored
            assert config.gamma == experiment.gamma or experiment.gamma == 1.0, name


# ------------------------------------------------------------------ resuming: what a folder holds is kept
def _bench(out, *extra: str) -> list[str]:
    """`mo-lcs bench` of the random agent: 2 seeds of 20 problems (SMALL) unless ``extra`` says otherwise."""
    args = ["bench", "--agent", "random", "--env", "MOMaze4-v0", "--problems", "20", "--eval-every", "10"]
    return [*args, "--seeds", "2", "--workers", "1", "--no-progress", "--out", str(out), *extra]


def _seed_files(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((out / "seeds").iterdir())}


@pytest.fixture
def finished(tmp_path) -> Path:
    """A finished 2-seed run of SMALL (no plots, to stay fast)."""
    out = tmp_path / "finished"
    run(Experiment(agent="random", seeds=(0, 1), **SMALL), out, progress=False, plots=False, workers=1)
    return out


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        ("cut", "experiment.json is not a readable experiment file (not whole JSON"),
        ("null", "experiment.json is not a readable experiment file (JSON null, not an object"),
        ("list", "experiment.json is not a readable experiment file (a JSON array, not an object"),
        ("missing", "holds seed results but no experiment.json"),
    ],
)
def test_a_damaged_or_missing_experiment_json_never_lets_another_experiment_overwrite_seeds(
    finished, capsys, damage, message
):
    stored = finished / "experiment.json"
    {
        "cut": lambda: stored.write_bytes(stored.read_bytes()[:50]),
        "null": lambda: stored.write_text("null"),
        "list": lambda: stored.write_text("[1, 2, 3]"),
        "missing": stored.unlink,
    }[damage]()
    seeds = _seed_files(finished)
    capsys.readouterr()
    assert main(_bench(finished, "--problems", "10")) == 2  # another experiment: 10 problems, not 20
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
    assert _seed_files(finished) == seeds


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"fingerprint": "0123456789abcdef"}, "seed_1.json holds a result of a different experiment"),
        ({"version": 99}, "seed_1.json was written by a newer mo-lcs-envs (results version 99"),
    ],
)
def test_a_seed_file_of_another_experiment_or_a_newer_version_is_never_overwritten(
    finished, capsys, change, message
):
    path = finished / "seeds" / "seed_1.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **change}))
    seeds = _seed_files(finished)
    capsys.readouterr()
    assert main(_bench(finished)) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
    assert _seed_files(finished) == seeds


def _cut_curve(data):
    data["curve"] = data["curve"][:1]
    return data


def _text_metric(data):
    data["curve"][1]["thv"] = "a lot"
    return data


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        (lambda text: "[1, 2, 3]", "a JSON array, not a result object"),
        (lambda text: text[: len(text) // 2], "not whole JSON"),
        (lambda text: "\x00garbage", "not whole JSON"),
        (lambda text: json.dumps(_cut_curve(json.loads(text))), "its curve has 1 row(s), the experiment 3"),
        (
            lambda text: json.dumps(_text_metric(json.loads(text))),
            'thv at problem 10 is "a lot", not a number',
        ),
        (lambda text: json.dumps({**json.loads(text), "version": 0}), "results version 0, this mo-lcs-envs"),
    ],
)
def test_an_unreadable_seed_file_of_the_experiment_is_named_and_recomputed(finished, capsys, damage, reason):
    path = finished / "seeds" / "seed_1.json"
    path.write_text(damage(path.read_text()))
    seed0 = (finished / "seeds" / "seed_0.json").read_bytes()
    capsys.readouterr()
    assert main(_bench(finished)) == 0
    out = capsys.readouterr().out
    assert f"{path} is unreadable ({reason}" in out and "): recomputing it" in out, out
    assert "reusing the finished results of seed(s) 0 " in out and "running seed(s) 1 " in out
    recomputed = json.loads(path.read_text())
    assert recomputed["complete"] and len(recomputed["curve"]) == 3
    assert (finished / "seeds" / "seed_0.json").read_bytes() == seed0


def test_relearning_seed_0_for_a_missing_video_keeps_its_stored_result(finished, capsys):
    pytest.importorskip("PIL")
    path = finished / "seeds" / "seed_0.json"
    # what a third-party agent that is not deterministic would have stored: other numbers than a relearn
    kept = {**json.loads(path.read_text()), "learn_seconds": 123.0}
    policy_map = kept.pop("policy_map")  # stored by a run that drew no map: the relearn brings it back
    path.write_text(json.dumps(kept))
    for video in ("rollout.gif", "rollout.mp4"):
        (finished / video).unlink(missing_ok=True)
    capsys.readouterr()
    summary = run(Experiment(agent="random", seeds=(0, 1), **SMALL), finished, progress=False, plots=False)
    out = capsys.readouterr().out
    assert "reusing the finished results of seed(s) 0, 1" in out
    assert "relearning seed 0 for the rollout video" in out and "running seed(s)" not in out
    assert (finished / "rollout.gif").is_file()
    assert json.loads(path.read_text()) == {**kept, "policy_map": policy_map}  # the numbers as stored
    assert summary["learn_seconds"] >= 123.0  # the summary is made of the stored result too


def test_an_out_dir_whose_seeds_cannot_be_written_is_refused_before_any_seed_learns(finished, capsys):
    # as root a read-only folder is writable (the next test); a file in the way of seeds/ is not
    shutil.rmtree(finished / "seeds")
    (finished / "seeds").write_text("in the way")
    capsys.readouterr()
    assert main(_bench(finished)) == 2
    captured = capsys.readouterr()
    assert f"--out {finished}: cannot write in {finished / 'seeds'}" in captured.err
    assert len(captured.err.strip().splitlines()) == 1 and "running seed(s)" not in captured.out


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes into read-only folders")
@pytest.mark.parametrize("read_only", ["out", "seeds"])
def test_a_read_only_out_dir_is_one_line_and_nothing_learns(finished, capsys, read_only):
    folder = finished if read_only == "out" else finished / "seeds"
    (finished / "seeds" / "seed_1.json").unlink()  # a seed left to learn, whose result could not be kept
    seeds = _seed_files(finished)
    folder.chmod(0o555)
    try:
        capsys.readouterr()
        assert main(_bench(finished)) == 2
        captured = capsys.readouterr()
    finally:
        folder.chmod(0o755)
    assert f"cannot write in {folder}: Permission denied" in captured.err, captured.err
    assert "Traceback" not in captured.err and "running seed(s)" not in captured.out
    assert _seed_files(finished) == seeds


def test_a_run_removes_the_temporaries_a_killed_write_left_and_only_those(finished):
    leftovers = [
        finished / ".rollout.mp4.0123456789ab.tmp.mp4",
        finished / ".summary.json.0123456789ab.tmp",
        finished / ".front.png.0123456789ab.png",
        finished / ".write-check.0123456789ab.tmp",
        finished / "seeds" / ".seed_1.json.0123456789ab.tmp",
    ]
    kept = [
        finished / ".rollout.mp4.tmp.mp4",  # no token
        finished / ".rollout.mp4.0123456789AB.tmp.mp4",  # not one of ours: tokens are lowercase
        finished / ".notes.0123456789ab.txt",  # an extension that is not the target's
        finished / "rollout.mp4.0123456789ab.tmp.mp4",  # not hidden
        finished / ".config",
    ]
    for path in (*leftovers, *kept):
        path.write_text("x")
    assert main(_bench(finished)) == 0
    assert [p for p in leftovers if p.exists()] == []
    assert [p for p in kept if not p.exists()] == []


# `mo-lcs ARGS` with Ctrl-C handled as in a terminal: a process started in the background of a shell
# without job control (as a CI runner may start the suite) inherits SIGINT ignored, and Python keeps an
# ignored SIGINT ignored, so the run would never see the test's Ctrl-C.
WITH_CTRL_C = (
    "import runpy, signal, sys\n"
    "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
    "sys.argv = ['mo-lcs', *sys.argv[1:]]\n"
    "runpy.run_module('mo_lcs_envs.benchmark.cli', run_name='__main__', alter_sys=True)\n"
)


@pytest.mark.skipif(os.name != "posix", reason="process groups")
def test_ctrl_c_while_a_worker_writes_the_video_leaves_no_temporary_and_no_noise(tmp_path):
    """The video's writer is held mid-write (``harness_agents.VideoHeld``: its temporary has bytes in it)
    until the test has sent Ctrl-C, so the signal always finds it writing."""
    import signal
    import socket
    import tempfile

    from mo_lcs_envs.rendering import mp4_available

    if not mp4_available():
        pytest.skip("imageio-ffmpeg is not installed")
    out = tmp_path / "run"
    folder = Path(tempfile.mkdtemp(prefix="mo-lcs-"))  # a socket's path must stay under 108 bytes
    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as listener:
        listener.bind(str(folder / "socket"))
        listener.settimeout(120)  # a bound on a broken run, not a wait for the run
        args = ["bench", "--agent", "harness_agents:VideoHeld", "--env", "MOMaze4-v0", "--problems", "2"]
        args += ["--seeds", "2", "--workers", "2", "--no-progress", "--out", str(out)]
        environ = {**os.environ, "PYTHONPATH": str(TESTS), "MO_LCS_TEST_SOCKET": str(folder / "socket")}
        process = subprocess.Popen(
            [sys.executable, "-c", WITH_CTRL_C, *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
            env=environ,
        )
        try:
            _, _, temporary = listener.recv(4096).decode().split(" ", 2)
            assert Path(temporary).stat().st_size > 0  # the writer is mid-write
            os.killpg(process.pid, signal.SIGINT)  # what Ctrl-C in a terminal sends: the whole group
            _, err = process.communicate(timeout=60)
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
            shutil.rmtree(folder)
    assert process.returncode == 130, err
    assert err.strip().splitlines() == [
        "mo-lcs: interrupted; finished seeds are kept and a rerun continues from them"
    ]
    assert not Path(temporary).exists() and not (out / "rollout.mp4").exists()
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".mo-lcs.lock"]


def test_the_results_table_pads_its_columns_prints_noise_as_0_and_op_in_percent():
    from mo_lcs_envs.benchmark import format_table

    def stats(mean, std=0.0, low=None, high=None):
        return {
            "mean": mean,
            "std": std,
            "min": mean if low is None else low,
            "max": mean if high is None else high,
        }

    summary = {
        "experiment": {
            "thesis": {"op": "100 % after 50 problems", "thv_ratio": "optimal after 1200 problems"}
        },
        "seeds": [0, 1, 2],
        "final": {
            "problem": 100,
            "thv": stats(1234567.0, 234567.0, 1000000.0, 1500000.0),  # longer than the old fixed column
            "thv_ratio": stats(1.0, 1.11e-16),
            "op": stats(0.9, 0.05, 0.85, 1.0),
            "op_per_weight": stats([1.0, 0.8]),
            "igd": stats(-2.2e-17, 1e-13),
        },
        "learn_seconds": 1.0,
        "eval_seconds": 1.0,
        "eval_share": 0.5,
    }
    lines = format_table(summary).splitlines()
    rows = {line.split("  ")[0]: line for line in lines[3:-1]}
    assert lines[1].split() == ["metric", "ours", "thesis"] and set(lines[2]) == {"-"}
    assert re.split(r"\s{2,}", rows["thv_ratio"])[1] == "1 ± 0 (1 .. 1)"
    assert "90.0 ± 5 (85.0 .. 100.0)" in rows["op (%)"] and rows["op (%)"].endswith("100 % after 50 problems")
    assert "100.0 80.0" in rows["op per weight (%)"]
    assert "0 ± 0 (0 .. 0)" in rows["igd"] and "e-1" not in "\n".join(lines)
    # every figure of the thesis starts in the same column, after the longest of ours
    starts = {
        line.index(figure) for line in lines for figure in ("100 % after", "optimal after") if figure in line
    }
    assert len(starts) == 1 and starts.pop() > rows["thv"].index(")")
    assert lines[1].index("thesis") == rows["op (%)"].index("100 % after")


def test_a_closed_stdout_pipe_ends_the_cli_quietly():
    """`mo-lcs list | head -1`: the reader leaves early; no traceback, the shell's SIGPIPE status."""
    code = (
        "import os, sys\n"
        "r, w = os.pipe(); os.close(r); os.dup2(w, 1)\n"  # stdout: a pipe nobody reads any more
        "from mo_lcs_envs.benchmark.cli import main\n"
        "sys.exit(main(['list']))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 141, result.stderr
    assert "Traceback" not in result.stderr and "BrokenPipe" not in result.stderr


# ------------------------------------------------------------------ budgets: problems, steps, none
def test_a_problem_budget_keeps_the_fingerprint_it_had_before_step_budgets():
    import hashlib

    experiment = Experiment(**SMALL, agent="random", seeds=(0, 1))
    old_fields = ("env_id", "eval_env_id", "env_kwargs", "wrappers", "agent", "agent_config", "problems")
    old_fields += ("eval_every", "gamma", "weights")
    data = {k: v for k, v in experiment.to_dict().items() if k in old_fields}
    digest = hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]
    assert experiment.fingerprint() == digest
    assert Experiment(env_id="MOMaze4-v0", agent="random").problems == 1000
    steps = Experiment(env_id="MOMaze4-v0", agent="random", steps=1000)
    assert steps.problems is None and steps.fingerprint() not in (digest, experiment.fingerprint())
    assert steps.eval_every == 100 and steps.checkpoints == list(range(0, 1001, 100))
    assert Experiment.from_dict(steps.to_dict()) == steps


def test_a_budget_is_problems_or_steps_not_both():
    with pytest.raises(ValueError, match="problems or of steps, not both"):
        Experiment(env_id="MOMaze4-v0", agent="random", problems=10, steps=10)
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        Experiment(env_id="MOMaze4-v0", agent="random", steps=0)
    with pytest.raises(ValueError, match="problems must be an integer >= 0"):
        Experiment(env_id="MOMaze4-v0", agent="random", problems=-3)


@pytest.mark.parametrize("agent", ["harness_agents:StepLearner", "harness_agents:EpisodeLearner"])
def test_a_step_budget_gives_curves_against_steps_and_problems(tmp_path, agent):
    experiment = Experiment(env_id="MOMaze4-v0", agent=agent, steps=300, eval_every=100)
    summary = run(experiment, tmp_path / "out", progress=False, log=lambda _: None, plots=False)
    rows = json.loads((tmp_path / "out" / "seeds" / "seed_0.json").read_text())["curve"]
    assert [r["step"] for r in rows] == [0, 100, 200, 300] and "problem" not in rows[0]
    counted = [r["env_steps"] for r in rows]
    if agent.endswith("StepLearner"):  # learn(env, n_steps=...): exactly the budget
        assert counted == [0, 100, 200, 300]
    else:  # one problem at a time until the steps are reached: past each checkpoint by under an episode
        assert all(0 <= got - want < 50 for got, want in zip(counted, [0, 100, 200, 300], strict=True))
    assert rows[-1]["episodes"] > rows[1]["episodes"] > 0  # the problems that makes
    final = summary["final"]
    assert final["step"] == 300 and final["episodes"]["mean"] == rows[-1]["episodes"]
    table = format_table(summary)
    assert table.splitlines()[0].startswith(
        f"after 300 env steps ({rows[-1]['episodes']:,} problems on average)"
    )


def test_a_learner_that_takes_no_step_cannot_meet_a_step_budget(tmp_path, capsys):
    args = ["bench", "--agent", "harness_agents:Idle", "--env", "MOMaze4-v0", "--steps", "100"]
    assert main([*args, "--seeds", "1", "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    assert "learn(env, 1) took no env step" in capsys.readouterr().err


def test_the_learning_curves_are_drawn_against_problems_and_env_steps(tmp_path):
    pytest.importorskip("matplotlib")
    experiment = Experiment(env_id="MOMaze4-v0", agent="harness_agents:EpisodeLearner", steps=200)
    run(experiment, tmp_path / "out", progress=False, log=lambda _: None)
    from PIL import Image

    with Image.open(tmp_path / "out" / "learning_curves.png") as image:
        width, height = image.size
    assert height > width / 2  # two rows of panels: against problems, then against env steps


def test_problems_zero_scores_the_agent_as_built_and_says_pre_trained(tmp_path, capsys):
    (tmp_path / "weights.json").write_text(json.dumps({"action": 1}))
    config = json.dumps({"path": str(tmp_path / "weights.json")})
    args = ["bench", "--agent", "harness_agents:Pretrained", "--env", "MOMaze4-v0", "--problems", "0"]
    assert (
        main([*args, "--config", config, "--seeds", "1", "--out", str(tmp_path / "out"), "--no-progress"])
        == 0
    )
    out = capsys.readouterr().out
    assert "pre-trained (scored without learning), 1 seed(s)" in out and "after 0 problems" not in out
    result = json.loads((tmp_path / "out" / "seeds" / "seed_0.json").read_text())
    assert [r["problem"] for r in result["curve"]] == [0] and result["learned"] is False
    from third_party_agent import AlwaysEast  # acts 1 (east) everywhere, as the file told Pretrained

    expected = evaluate(AlwaysEast(), "MOMaze4-v0")
    assert result["curve"][0]["thv"] == expected["thv"] and result["curve"][0]["op"] == expected["op"]


# ------------------------------------------------------------------ score, render: the harness' checks
def saved_pql(path: Path, problems: int, env_id: str, **env_kwargs):
    """A ParetoQLearning that learned ``problems`` problems of ``env_id``, saved to ``path``."""
    import gymnasium as gym

    from agents import ParetoQLearning

    env = gym.make(env_id, **env_kwargs)
    agent = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, seed=0)
    agent.learn(env, problems)
    agent.save(path)
    return agent


def test_score_loads_a_saved_agent_and_reports_it_as_pre_trained(tmp_path, capsys):
    import gymnasium as gym

    agent = saved_pql(tmp_path / "pql.npz", 30, "MOMaze4-v0", obs_mode="position")
    args = ["score", "--agent", "pql", "--env", "MOMaze4-v0", "--agent-file", str(tmp_path / "pql.npz")]
    out_file = tmp_path / "scores.json"
    assert (
        main([*args, "--env-kwargs", '{"obs_mode": "position"}', "--gamma", "0.9", "--out", str(out_file)])
        == 0
    )
    out = capsys.readouterr().out
    assert (
        out.startswith("pre-trained (scored without learning), 1 seed(s)")
        and "problems" not in out.split("\n")[0]
    )
    scores = json.loads(out_file.read_text())
    expected = evaluate(agent, gym.make("MOMaze4-v0", obs_mode="position"), gamma=0.9)
    assert scores["thv"] == expected["thv"] and scores["set_recall"] == expected["set_recall"]
    # the file's own settings: a --config beside a file that holds them is refused
    assert main([*args, "--env-kwargs", '{"obs_mode": "position"}', "--config", '{"gamma": 0.5}']) == 2
    assert "--config is not used with --agent-file" in capsys.readouterr().err


def test_score_builds_an_agent_that_loads_its_own_weights(tmp_path, capsys):
    (tmp_path / "weights.json").write_text(json.dumps({"action": 2}))
    config = json.dumps({"path": str(tmp_path / "weights.json")})
    assert (
        main(["score", "--agent", "harness_agents:Pretrained", "--env", "MOMaze4-v0", "--config", config])
        == 0
    )
    assert "pre-trained" in capsys.readouterr().out


def test_render_takes_env_kwargs_and_the_agent_file_of_that_env(tmp_path, capsys):
    saved_pql(tmp_path / "pql.npz", 20, "MODeepSeaTreasure-v0", treasures="convex")
    args = ["render", "--env", "MOMaze4-v0", "--agent", "pql", "--agent-file", str(tmp_path / "pql.npz")]
    out = str(tmp_path / "r.gif")
    assert main([*args, "--env-kwargs", '{"obs_mode": "position"}', "--out", out]) == 0
    assert "wrote" in capsys.readouterr().out
    assert main([*args, "--env-kwargs", '{"obs_mode": "sideways"}', "--out", out]) == 2
    err = capsys.readouterr().err.strip()
    assert "obs_mode must be one of" in err and len(err.splitlines()) == 1
    assert main([*args, "--env-kwargs", '{"colour": 1}', "--out", out]) == 2
    assert "cannot make MOMaze4-v0 with --env-kwargs {'colour': 1}" in capsys.readouterr().err


@pytest.mark.parametrize(
    "agent, message",
    [
        ("broken_agents:NoAct", "NoAct has no callable act(obs, weights)"),
        ("harness_agents:EpisodeLearner", "--agent harness_agents:EpisodeLearner learns: pass --agent-file"),
    ],
)
def test_render_and_bench_ask_the_same_acts_and_learns_questions(
    tmp_path, capsys, broken_agents, agent, message
):
    from mo_lcs_envs.benchmark.agents_registry import learns

    render = ["render", "--env", "MOMaze4-v0", "--agent", agent, "--out", str(tmp_path / "r.gif")]
    assert main(render) == 2
    assert message in capsys.readouterr().err
    if "NoAct" in agent:  # bench refuses it with the same words
        assert main(["bench", "--env", "MOMaze4-v0", "--agent", agent, "--out", str(tmp_path / "o")]) == 2
        assert message in capsys.readouterr().err
    else:  # bench trains what render refuses to show untrained: learns() is the one test of both
        import harness_agents

        assert learns(harness_agents.EpisodeLearner) and not learns(harness_agents.EnvTaker)


def test_a_constructor_may_ask_for_the_env(tmp_path):
    import gymnasium as gym

    env = gym.make("MOMaze4-v0")
    agent = make_agent("harness_agents:EnvTaker", env, 0)
    assert agent.env is env
    summary = run(
        Experiment(**SMALL, agent="harness_agents:EnvTaker"), tmp_path / "o", progress=False, plots=False
    )
    assert summary["final"]["op"]["mean"] >= 0


# ------------------------------------------------------------------ one thread per worker
def test_thread_variables_leave_what_the_user_set():
    from mo_lcs_envs.benchmark.threads import THREAD_VARIABLES, thread_variables, worker_environment

    assert thread_variables(1, environ={}) == {name: "1" for name in THREAD_VARIABLES}
    assert "OMP_NUM_THREADS" not in thread_variables(1, environ={"OMP_NUM_THREADS": "4"})
    assert thread_variables(None, environ={}) == {}
    with pytest.raises(ValueError, match="threads must be a positive integer or None"):
        thread_variables(0)
    before = dict(os.environ)
    with worker_environment(2) as added:
        assert all(os.environ[name] == "2" for name in added)
    assert dict(os.environ) == before


@pytest.mark.parametrize(
    "threads, user, expected", [(1, {}, "1"), (None, {}, None), (1, {"OMP_NUM_THREADS": "3"}, "3")]
)
def test_worker_processes_run_with_one_thread_per_library_unless_told_otherwise(
    tmp_path, monkeypatch, threads, user, expected
):
    from mo_lcs_envs.benchmark.threads import THREAD_VARIABLES

    for name in THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    for name, value in user.items():
        monkeypatch.setenv(name, value)
    record = tmp_path / "record"
    record.mkdir()
    experiment = Experiment(
        **SMALL, agent="harness_agents:Recorder", seeds=(0, 1), agent_config={"record": str(record)}
    )
    run(
        experiment,
        tmp_path / "o",
        workers=2,
        threads=threads,
        progress=False,
        plots=False,
        log=lambda _: None,
    )
    seen = [json.loads((record / f"seed_{k}.json").read_text()) for k in (0, 1)]
    assert all(s["pid"] != os.getpid() for s in seen)  # learned in worker processes
    assert all(s["OMP_NUM_THREADS"] == expected for s in seen)
    others = set(THREAD_VARIABLES) - set(user)
    assert all(s[name] == (None if threads is None else "1") for s in seen for name in others)
    assert all(name not in os.environ for name in others)  # the parent's environment is as it was


def test_torch_is_pinned_in_the_process_that_learns_and_restored(monkeypatch):
    from mo_lcs_envs.benchmark.threads import pin_torch

    class FakeTorch:  # what pin_torch calls of torch, which this venv need not have
        threads = 8

        def get_num_threads(self):
            return self.threads

        def set_num_threads(self, n):
            self.threads = n

    fake = FakeTorch()
    monkeypatch.setitem(sys.modules, "torch", fake)
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.delenv("MKL_NUM_THREADS", raising=False)
    restore = pin_torch(1)
    assert fake.threads == 1
    restore()
    assert fake.threads == 8
    pin_torch(None)()
    assert fake.threads == 8
    monkeypatch.setenv("OMP_NUM_THREADS", "4")  # the user's setting wins
    pin_torch(1)
    assert fake.threads == 8


def test_the_harness_closes_an_agent_after_its_last_snapshot(tmp_path):
    record = tmp_path / "closed.txt"
    experiment = Experiment(
        **SMALL, agent="harness_agents:Closing", seeds=(0, 1), agent_config={"record": str(record)}
    )
    run(experiment, tmp_path / "o", workers=1, progress=False, plots=False, log=lambda _: None)
    # the probe built before anything is written, then one per seed
    assert record.read_text().splitlines() == ["closed"] * 3


def test_the_table_puts_front_and_ccs_recall_side_by_side_for_a_pareto_set_agent(tmp_path):
    experiment = Experiment(
        env_id="MODeepSeaTreasure-v0",
        env_kwargs={"treasures": "original"},
        agent="pql",
        agent_config={"gamma": 0.9},
        problems=3000,
        eval_every=1500,
        gamma=0.9,
    )
    summary = run(experiment, tmp_path / "o", progress=False, plots=False, log=lambda _: None)
    rows = json.loads((tmp_path / "o" / "seeds" / "seed_0.json").read_text())["curve"]
    # the set from every cell at the final snapshot only, from the start cell at every one
    assert ["set_recall" in r for r in rows] == [False, False, True]
    assert all("set_recall_start" in r for r in rows)
    lines = format_table(summary).splitlines()
    header = lines.index(next(line for line in lines if line.startswith("front recall ")))
    assert re.split(r"\s{2,}", lines[header]) == ["front recall", "full front", "convex coverage set"]
    table = {
        re.split(r"\s{2,}", line)[0]: re.split(r"\s{2,}", line)[1:] for line in lines[header + 2 : header + 6]
    }
    final = summary["final"]
    assert table["act(obs, w), start cell"] == ["0.222 ± 0", "1 ± 0"]  # 2 of the 9 points at gamma 0.9
    assert table["agent's set, start cell"][0] == f"{final['set_recall_start']['mean']:.3g} ± 0"
    assert list(table) == [
        "act(obs, w), every cell",
        "act(obs, w), start cell",
        "agent's set, every cell",
        "agent's set, start cell",
    ]


def test_a_run_without_a_budget_takes_the_agents_own():
    """Deep agents budget env steps: a morl-baselines algorithm named without --problems or --steps learns
    for its registered step budget (PQL: the 50,000 steps its whole Deep Sea Treasure front needs); every
    other agent for 1000 problems. Naming a budget overrides it."""
    from mo_lcs_envs.benchmark import adapters
    from mo_lcs_envs.benchmark.experiment import Experiment

    pql = Experiment(env_id="MODeepSeaTreasure-v0", agent="morl-baselines:pql")
    assert (pql.budget_unit, pql.steps, pql.problems) == ("steps", 50_000, None)
    for algorithm in adapters.ALGORITHMS:
        assert (
            Experiment(env_id="MOMaze4-v0", agent=f"morl-baselines:{algorithm.name}").steps
            == algorithm.default_steps
        )
    for agent in ("moxcs", "random", "tests.third_party_agent:Agent"):
        run = Experiment(env_id="MOMaze4-v0", agent=agent)
        assert (run.steps, run.problems) == (None, 1000)
    assert Experiment(env_id="MOMaze4-v0", agent="morl-baselines:pql", problems=200).problems == 200
