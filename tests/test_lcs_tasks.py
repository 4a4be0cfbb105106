"""Issue 5's CoinRun, Mountain Car and Deep Sea Treasure learning checks for XCS and MOXCS (slow; the figures are measured
by ``benchmarks/bench_lcs_tasks.py``, which these tests drive and whose per-seed lines they print)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import bench_lcs_tasks as bench


def not_met(reason: str) -> pytest.MarkDecorator:
    """An issue-5 target measured as missed: expected to fail, and strict, so that meeting it is reported
    (XPASS fails the run) and the mark must then be removed; any error but the assertion still fails."""
    return pytest.mark.xfail(reason=f"issue 5 target not met: {reason}", raises=AssertionError, strict=True)


def test_coin_for_weight_picks_the_front_point_of_each_weight():
    front = np.array([[30.0, -1.0], [31.88646, -5.217031]])  # Env1 Step vs Reward, gamma 0.9
    assert bench.coin_for_weight(front, np.array([0.0, 1.0])) == bench.NEAR_COIN
    assert bench.coin_for_weight(front, np.array([1.0, 0.0])) == bench.FAR_COIN
    assert bench.coin_for_weight(front, np.array([0.5, 0.5])) == bench.NEAR_COIN


def _report(out: dict) -> None:
    for name, level in out.items():
        for r in level["seeds"]:
            print(name, {k: v for k, v in r.items() if k != "level"})
        print(f"{name}: solved share {100 * level['share']:.1f} % (target {100 * level['target']:.0f} %)")


@pytest.mark.slow
@not_met("0/10 on Env1, 3/10 on Env5: the neighbors code aliases the 7-decision route (docs/agents/xcs.md)")
def test_xcs_solves_coinrun_in_seven_decisions():
    """Issue 5: after 100 problems, >= 95 % of greedy test episodes collect the coin in <= 7 decisions,
    on Env1 and Env5 (thesis preset, 10 seeds)."""
    out = bench.run_task("coinrun-xcs", seeds=10, tests=1, workers=2)
    _report(out)
    assert all(level["met"] for level in out.values()), {k: v["share"] for k, v in out.items()}


@pytest.mark.slow
@not_met(
    "63.6 % on Env1, 45.5 % on Env5 (best variant, gamma 0.95: 69.7 / 99.1 %): Env1's far coin needs the same "
    "aliased route (docs/agents/moxcs.md)"
)
def test_moxcs_reaches_both_step_vs_reward_coins():
    """Issue 5: after 500 problems, >= 98 % of greedy test episodes reach the near coin for time-heavy
    weights and the far coin for treasure-heavy ones, on Env1 and Env5 (thesis preset, 10 seeds)."""
    out = bench.run_task("coinrun-moxcs", seeds=10, workers=2)
    _report(out)
    assert all(level["met"] for level in out.values()), {k: v["share"] for k, v in out.items()}


@pytest.mark.slow
@not_met("0/10 seeds: under SPEC's reward coasting is optimal for [0, 1] (docs/agents/moxcs.md)")
def test_moxcs_mountain_car_three_weights():
    """Issue 5: >= 8 of 10 seeds reach the goal for [1, 0], [0.5, 0.5] and [0, 1], with zero-throttle
    counts ordered by weight (thesis preset, 200 problems, discretising and binary wrappers)."""
    out = bench.run_task("mountaincar-moxcs", seeds=10, workers=2)
    _report(out)
    assert out["MountainCar"]["met"], out["MountainCar"]["share"]


@pytest.mark.parametrize("level", ["tchebycheff", "accrued"])
def test_dst_task_reports_the_treasure_of_every_weight(level):
    """The DST task's bookkeeping (fast): every evaluation and learned weight ends somewhere."""
    r = bench.dst_moxcs_seed(level, 0, {"n_weights": 3, "n": 3000}, 5, 0)
    assert r["tests"] == 10 and 0 <= r["solved"] <= 10
    assert sum(n for _, _, n in r["time_weights_per_treasure"].values()) == 101 + 3


@pytest.mark.slow
def test_moxcs_reaches_every_dst_treasure():
    """Issue 5: interval MOXCS on DST (Tchebycheff on the accrued return, 61 weights, single-cell
    intervals, 6000 problems) reaches each of the 10 treasures from (0, 0) for some weight, in every seed
    of 10; prints which time weights reach which treasure (about 17 minutes on 2 cores). The linear and
    plain Tchebycheff levels, which do not, run in the benchmark."""
    out = bench.run_task("dst-moxcs", seeds=10, workers=2, levels=("accrued",))
    _report(out)
    assert out["accrued"]["met"], out["accrued"]["share"]


@pytest.mark.slow
@not_met(
    "median 235.0 with the preset (best variant 200.0): one-step TD on the 12 x 20 bins needs 1000-3000"
    " problems for 160 (docs/agents/xcs.md)"
)
def test_xcs_mountain_car_steps_to_goal():
    """Issue 5: XCS scalarised to steps, discretising and binary wrappers, 200 problems: the median over
    10 seeds of each seed's median steps-to-goal (5 greedy episodes from random starts) is <= 160."""
    out = bench.run_task("mountaincar-xcs", seeds=10, tests=5, workers=2)
    _report(out)
    level = out["MountainCar"]
    assert level["met"], level["median_steps"]


def test_mountain_car_tasks_score_the_median_over_seeds_of_each_seeds_median():
    """The Mountain Car steps bookkeeping (fast) that ``mountaincar-xcs`` and its tabular reference
    ``mountaincar-q`` share: a seed's figure is the median of its test episodes (1000 = no goal), the
    task's the median over seeds, met when <= 160."""
    out = bench.run_task("mountaincar-q", seeds=3, problems=2, tests=3)["MountainCar"]
    medians = [r["median_steps"] for r in out["seeds"]]
    assert [len(r["steps"]) for r in out["seeds"]] == [3, 3, 3]
    assert all(1 <= n <= bench.MC_MAX_STEPS for r in out["seeds"] for n in r["steps"])
    assert medians == [float(np.median(r["steps"])) for r in out["seeds"]]
    assert out["median_steps"] == float(np.median(medians))
    assert out["met"] == (out["median_steps"] <= bench.MC_XCS_TARGET_STEPS)


def test_coinrun_route_count_of_env5():
    """The yardstick of the <= 7 decisions targets (``bench_coinrun_routes.py``): of the 117,649 sequences
    of 6 decisions exactly 6 end on Env5's coin, and none shorter does."""
    import bench_coinrun_routes as routes

    counts = routes.route_counts("Env5", extra=0)
    assert [d for d, *_ in counts] == [1, 2, 3, 4, 5, 6]
    assert [wins for _d, wins, *_ in counts] == [0, 0, 0, 0, 0, 6]
    assert counts[-1][2:] == (489, 13)  # distinct engine states at depth 6; neighbors codes up to it
