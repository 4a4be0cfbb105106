"""The project's CoinRun, Mountain Car and Deep Sea Treasure learning checks for XCS and MOXCS, run by the
benchmark harness (slow): each check is a target of ``mo_lcs_envs.benchmark.thesis_tasks.CHECKS`` on an
experiment of ``mo-lcs experiments``, measured from the stored seeds of a run, whose per-seed values
are printed. The fast tests here check the task metrics and the agent scored on its episode's return."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from mo_lcs_envs.benchmark.targets import REPRODUCED, Target, env_facts, measure, metric_function
from mo_lcs_envs.benchmark.thesis import EXPERIMENTS
from mo_lcs_envs.benchmark.thesis_tasks import CHECKS, AccruedMOXCS, run_checks

ROOT = Path(__file__).resolve().parents[1]


def not_met(reason: str) -> pytest.MarkDecorator:
    """A check measured as missed: expected to fail, and strict, so that meeting it is reported (XPASS
    fails the run) and the mark must then be removed; any error but the assertion still fails."""
    return pytest.mark.xfail(reason=f"target not met: {reason}", raises=AssertionError, strict=True)


def _assert_checks(tmp_path: Path, names: tuple[str, ...], **run) -> None:
    """Run each experiment of ``names`` through the harness and assert every check on it."""
    failures = []
    for name in names:
        measured = run_checks(name, tmp_path / name, **run)[2]
        for check, got in measured:
            print(name, check.text(), "per seed:", got.values, "->", got.aggregate, got.verdict)
            if got.verdict != REPRODUCED:
                failures.append(f"{name}: {check.text()}: {got.aggregate}")
    assert not failures, failures


# ------------------------------------------------------------------------------------------- fast
def test_coin_of_front_picks_the_front_point_of_each_weight():
    """Step vs Reward on Env1 at gamma 0.9: the near coin (30) is best for the time-heavy weights and
    for (0.5, 0.5), the far coin (60) for (1, 0); reaching the near coin for (1, 0) is a miss."""
    row = {
        "front_start": [[30.0, -1.0], [31.88646, -5.217031]],
        "weights": [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]],
        "returns_per_weight": [[30.0, -1.0], [30.0, -1.0], [30.0, -1.0]],
    }
    read = metric_function("coin_of_front")
    facts = {"coin_values": (60.0, 30.0)}
    assert read(row, facts) == pytest.approx(2 / 3)
    row["returns_per_weight"][2] = [60.0, -6.0]
    assert read(row, facts) == 1.0


def test_task_metrics_read_coins_goals_and_treasures():
    row = {"coins_per_weight": [1, 1, 0], "steps_per_weight": [7, 8, 3], "zero_throttle_per_weight": [0, 4, 9],
           "returns_start": [[-1.0, 0.7], [-3.0, 8.2], [-3.0, 8.2], [-9.0, 0.0]], "op_per_weight": [0.5, 1.0]}  # fmt: skip
    facts = {"max_steps": 8}
    assert metric_function("coin_within:7")(row, facts) == pytest.approx(1 / 3)
    assert metric_function("steps")(row, facts) == 6.0
    assert metric_function("goal_all_ordered")(row, facts) == 0.0  # the second episode hit the limit
    assert metric_function("goal_all_ordered")(row, {"max_steps": 9}) == 1.0
    row["zero_throttle_per_weight"] = [0, 9, 4]
    assert metric_function("goal_all_ordered")(row, {"max_steps": 9}) == 0.0
    assert metric_function("treasures")(row, facts) == 2.0
    assert metric_function("op_weight:1")(row, facts) == 1.0
    with pytest.raises(ValueError, match="parameter"):
        Target("op:1", ">=", 1.0)


def test_op_start_scores_the_episodes_from_the_start_against_its_front():
    """%OP from the start cell: a weight counts when its return attains the front's best for it."""
    facts = {"front_start": ((-1.0, 1.0), (-3.0, 10.0))}
    row = {"weights": [[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]], "returns_start": [[-1.0, 1.0]] * 3}
    assert metric_function("op_start")(row, facts) == pytest.approx(1 / 3)  # only the time-heavy weight
    row["returns_start"] = [[-1.0, 1.0], [-3.0, 10.0], [-3.0, 10.0]]
    assert metric_function("op_start")(row, facts) == 1.0
    assert np.isnan(metric_function("op_start")(row, {"front_start": None}))  # a random-start env
    experiment = EXPERIMENTS["ch4-dst-pql"]
    assert len(env_facts(experiment)["front_start"]) == len(
        gym.make("MODeepSeaTreasure-v0").unwrapped.pareto_front(0.85)
    )


def test_target_verdicts():
    assert Target("op", ">=", 1.0).verdict(1.0) == "reproduced"
    assert Target("op", ">=", 1.0).verdict(0.99) == "missed"
    steps = Target("steps", "~", 244.0, at="best", tolerance=0.1, better="lower")
    assert [steps.verdict(v) for v in (250.0, 200.0, 300.0)] == ["reproduced", "beaten", "missed"]
    assert Target("cardinality", "==", 2.0).verdict(3.0) == "missed"


def test_mountain_car_steps_check_reads_the_median_over_seeds(tmp_path):
    """The steps check of XCS on Mountain Car, on its tabular reference (two problems): a seed's figure
    is the steps of its greedy episode at the end (the time limit when it never reaches the goal), the
    check's the median over seeds."""
    name = "check-mountaincar-q-learning-binary"
    experiment, seed_results, _ = run_checks(name, tmp_path, seeds=3, problems=2, workers=1)
    got = measure(CHECKS["ch6-mountaincar-xcs"][0], experiment, seed_results)
    steps = [float(r["curve"][-1]["steps_per_weight"][0]) for r in seed_results]
    limit = env_facts(experiment)["max_steps"]
    assert [r["seed"] for r in seed_results] == [0, 1, 2]
    assert got.values == tuple(steps) and all(1 <= n <= limit for n in steps)
    assert got.aggregate == float(np.median(steps))
    assert got.verdict == (REPRODUCED if got.aggregate <= 160 else "missed")


@pytest.mark.parametrize("level", ["tchebycheff", "accrued"])
def test_dst_check_counts_the_treasures_from_the_start(tmp_path, level):
    """The DST checks' bookkeeping (fast, a tiny population and three weights, time-heavy first): every
    weight's greedy episode from (0, 0) ends somewhere, and the count is that of the distinct treasures
    among them."""
    name = f"check-dst-{level}-moxcs"
    weights = ((0.9, 0.1), (0.5, 0.5), (0.1, 0.9))
    run = {"seeds": 1, "problems": 5, "workers": 1, "agent_config": {"n_weights": 3, "n": 3000}}
    run |= {"weights": weights, "env_kwargs": {"max_episode_steps": 20}}
    experiment, seed_results, measured = run_checks(name, tmp_path, **run)
    row = seed_results[0]["curve"][-1]
    assert len(row["returns_start"]) == len(experiment.weights) and row["start"] == [0, 0]
    treasures = {v for _, v in row["returns_start"] if v > 0}
    assert measured[0][1].values == (float(len(treasures)),) and 0 <= len(treasures) <= 10


def test_accrued_agent_acts_on_the_return_collected_so_far():
    """``AccruedMOXCS`` replays each episode: its actions are MOXCS's with the accrued return passed."""
    env = gym.make("MODeepSeaTreasure-v0")
    config = {
        "n": 3000,
        "n_weights": 5,
        "s_0": 0,
        "p_explore": 0.5,
        "gamma": 1.0,
        "scalarisation": "tchebycheff",
    }
    agent = AccruedMOXCS.from_env(env, seed=0, **config)
    agent.learn(env, 30)
    for w in (np.array([0.3, 0.7]), np.array([0.8, 0.2])):
        for _episode in range(2):  # the second starts where the first did: a new episode is seen
            obs, _ = env.reset(options={"start": (0, 0)})
            past, discount, done = np.zeros(2), 1.0, False
            while not done:
                expected = agent.agent.act(obs, w, accrued=past, discount=discount)
                action = agent.act(obs, w)
                assert action == expected
                obs, reward, terminated, truncated, _ = env.step(action)
                past, discount, done = past + discount * np.asarray(reward), discount, terminated or truncated


def test_every_check_names_a_registered_experiment_and_a_checkpoint_it_has():
    for name, checks in CHECKS.items():
        experiment = EXPERIMENTS[name]
        for check in checks:
            assert check.at in (None, "best") or check.at in experiment.checkpoints, (name, check)


def test_coinrun_route_count_of_env5(monkeypatch):
    """The yardstick of the <= 7 decisions check (the timing script ``benchmarks/bench_coinrun_routes.py``,
    which imports its neighbour ``bench_lcs_tasks.py``): of the 117,649 sequences of 6 decisions exactly 6
    end on Env5's coin, and none shorter does."""
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    path = ROOT / "benchmarks" / "bench_coinrun_routes.py"
    spec = importlib.util.spec_from_file_location("bench_coinrun_routes", path)
    assert spec is not None and spec.loader is not None
    routes = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(routes)
    counts = routes.route_counts("Env5", extra=0)
    assert [d for d, *_ in counts] == [1, 2, 3, 4, 5, 6]
    assert [wins for _d, wins, *_ in counts] == [0, 0, 0, 0, 0, 6]
    assert counts[-1][2:] == (489, 13)  # distinct engine states at depth 6; neighbors codes up to it


# ------------------------------------------------------------------------------------------- slow
@pytest.mark.slow
@not_met("2/10 on Env1, 2/10 on Env5: the neighbors code aliases the 7-decision route (docs/agents/xcs.md)")
def test_xcs_solves_coinrun_in_seven_decisions(tmp_path):
    """After 100 problems, >= 95 % of the greedy episodes from the start collect the coin in <= 7
    decisions, on Env1 and Env5 (thesis preset, 10 seeds)."""
    names = ("ch5-coinrun-env1-xcs", "ch5-coinrun-env5-xcs")
    _assert_checks(tmp_path, names, seeds=10, problems=100, workers=2)


@pytest.mark.slow
@not_met(
    "63.6 % on Env1, 45.5 % on Env5 with the presets; the traced variant of benchmarks/RESULTS.md (gamma "
    "0.97, trace_lambda 1, trace_cut) 61.8 / 72.7 % scored at this experiment's gamma 0.9, and 99.1 / 100 % "
    "only when each weight's coin is read off the front at its own gamma 0.97"
)
def test_moxcs_reaches_both_step_vs_reward_coins(tmp_path):
    """After 500 problems, >= 98 % of the greedy episodes reach the near coin for time-heavy weights and
    the far coin for coin-heavy ones, on Env1 and Env5 (thesis preset, 10 seeds, 11 weights)."""
    names = ("ch5-stepvsreward-env1-moxcs", "ch5-stepvsreward-env5-moxcs")
    _assert_checks(tmp_path, names, seeds=10, problems=500, workers=2)


@pytest.mark.slow
@not_met("0/10 seeds: under the zero-throttle reward coasting is optimal for [0, 1] (docs/agents/moxcs.md)")
def test_moxcs_mountain_car_three_weights(tmp_path):
    """>= 8 of 10 seeds reach the goal for [1, 0], [0.5, 0.5] and [0, 1], with zero-throttle counts
    ordered by weight (thesis preset, 200 problems, discretising and binary wrappers)."""
    _assert_checks(tmp_path, ("ch6-mountaincar-moxcs",), seeds=10, workers=2)


@pytest.mark.slow
def test_moxcs_reaches_every_dst_treasure(tmp_path):
    """Interval MOXCS on DST (Tchebycheff on the accrued return, 61 weights, single-cell intervals, 6000
    problems) reaches each of the 10 treasures from (0, 0) for some weight, in every seed of 10 (about
    20 minutes on 2 cores). The linear and plain Tchebycheff levels, which do not, are experiments of
    ``mo-lcs experiments`` too."""
    _assert_checks(tmp_path, ("check-dst-accrued-moxcs",), seeds=10, workers=2)


@pytest.mark.slow
@not_met(
    "median 235.0 with the preset (best variant 200.0): one-step TD on the 12 x 20 bins needs 1000-3000"
    " problems for 160 (docs/agents/xcs.md)"
)
def test_xcs_mountain_car_steps_to_goal(tmp_path):
    """XCS scalarised to steps, discretising and binary wrappers, 200 problems: the median over 10 seeds
    of the steps of the greedy episode from the start is <= 160."""
    _assert_checks(tmp_path, ("ch6-mountaincar-xcs",), seeds=10, workers=2)


# ------------------------------------------------- slow: the second-pass targets, on the floored cell
def _assert_targets(tmp_path: Path, names: tuple[str, ...], target: Target, **run) -> None:
    """Run each experiment of ``names`` through the harness (``run`` overriding its settings) and assert
    ``target`` on its stored seeds."""
    failures = []
    for name in names:
        experiment, results, _ = run_checks(name, tmp_path / name, **run)
        got = measure(target, experiment, results)
        print(name, target.text(), "per seed:", got.values, "->", got.aggregate, got.verdict)
        if got.verdict != REPRODUCED:
            failures.append(f"{name}: {target.text()}: {got.aggregate}")
    assert not failures, failures


COINRUN_XCS = ("ch5-coinrun-env1-xcs", "ch5-coinrun-env5-xcs")
# The best variant measured (benchmarks/RESULTS.md, "XCS on CoinRun"): lambda-returns cut at a
# non-greedy action, less exploration, a shorter horizon and fully specific covering.
COINRUN_XCS_TRACED = {"trace_lambda": 1.0, "trace_cut": True, "p_explore": 0.2, "gamma": 0.8, "p_hash": 0.0}


@pytest.mark.slow
@not_met(
    "the presets: 5/10 on Env1 and 4/10 on Env5 after 300 problems; on the bench protocol of "
    "benchmarks/RESULTS.md tabular Q-learning 3/10, 5/10 and the best variant (COINRUN_XCS_TRACED) 7/10, 9/10"
)
def test_xcs_reaches_the_coin_in_seven_decisions_after_300_problems(tmp_path):
    """After 300 problems, >= 95 % of the greedy episodes from the start collect the coin in <= 7
    decisions (thesis observation, markers and floored cell; presets, 10 seeds)."""
    target = Target("coin_within:7", ">=", 0.95, at=300, over="mean", source="project")
    _assert_targets(tmp_path, COINRUN_XCS, target, seeds=10, problems=300, workers=2)


@pytest.mark.slow
@not_met(
    "the presets: 3/10 on Env1 and 5/10 on Env5 after 100 problems (bench protocol: 2/10, 4/10; best variant 4/10, "
    "3/10)"
)
def test_xcs_on_neighbors_markov_reaches_the_coin_within_100_problems(tmp_path):
    """With ``obs_mode="neighbors_markov"``: the same share after 100 problems (presets, 10 seeds)."""
    target = Target("coin_within:7", ">=", 0.95, at=100, over="mean", source="project")
    failures = []
    for name in COINRUN_XCS:
        env_kwargs = {**EXPERIMENTS[name].env_kwargs, "obs_mode": "neighbors_markov"}
        try:
            _assert_targets(
                tmp_path, (name,), target, seeds=10, problems=100, workers=2, env_kwargs=env_kwargs
            )
        except AssertionError as error:  # measure both levels before failing
            failures.append(str(error))
    assert not failures, failures


@pytest.mark.slow
@not_met(
    "median 183 steps at 1000 problems with the preset (seed 0); 135.0 at 1000 and at 3000 with greedy "
    "explore problems, beta 0.1 and trace_lambda 0.9 (bench protocol, 5 random starts; "
    "benchmarks/RESULTS.md): <= 150 at 1000 met by that variant, <= 130 at 3000 not"
)
def test_xcs_mountain_car_steps_within_1000_and_3000_problems(tmp_path):
    """XCS scalarised to steps with the thesis wrappers: the median over 10 seeds of the greedy episode's
    steps to the goal is <= 150 after 1,000 problems and <= 130 after 3,000 (tabular Q-learning on the
    same bins: 160.5 and 134.5)."""
    name = "ch6-mountaincar-xcs"
    within = {1000: Target("steps", "<=", 150.0, at=1000, source="project")}
    within[3000] = Target("steps", "<=", 130.0, at=3000, source="project")
    for problems, target in within.items():
        run = {"seeds": 10, "problems": problems, "workers": 2, "eval_every": 100}  # the curve every 100
        _assert_targets(tmp_path / str(problems), (name,), target, **run)
