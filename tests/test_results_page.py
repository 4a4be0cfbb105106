"""The results page (``mo-lcs results``): generated from stored run folders alone, the same folders giving
the same page, listing every experiment of the registry, with medians and verdicts read from the seeds."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mo_lcs_envs.benchmark import results
from mo_lcs_envs.benchmark.cli import main
from mo_lcs_envs.benchmark.targets import metric_function
from mo_lcs_envs.benchmark.thesis import EXPERIMENTS
from mo_lcs_envs.benchmark.thesis_tasks import TARGETS

NAMES = ("ch4-trifinal-moxcs", "ch5-coinrun-env1-xcs", "ch3-maze4-pareto-xcs-a1-single")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Tiny real runs: three experiments at two seeds and 20 problems, the first at one seed and 10."""
    out = tmp_path_factory.mktemp("runs")
    limits = [("ch4-trifinal-*", 1, 10)]
    plan = results.run_all(out, seeds=2, max_problems=20, limits=limits, names=NAMES, log=lambda _: None)
    assert all(e["status"] == "done" for e in plan["experiments"].values()), plan
    return out


def test_the_page_is_a_function_of_the_folders(runs, tmp_path):
    first = results.write_pages(runs, tmp_path / "a" / "results.md")
    second = results.write_pages(runs, tmp_path / "b" / "results.md")
    assert [p.read_text() for p in first] == [p.read_text() for p in second]
    assert [p.relative_to(tmp_path / "a") for p in first] == [p.relative_to(tmp_path / "b") for p in second]
    # the command writes the same files
    assert main(["results", str(runs), "--out", str(tmp_path / "c" / "results.md")]) == 0
    assert (tmp_path / "c" / "results.md").read_text() == first[0].read_text()


def test_the_page_lists_every_experiment_and_says_which_ran(runs):
    page, fragments = results.page(runs)
    for name in EXPERIMENTS:
        assert f"| `{name}` |" in page, name
    lines = {line.split(" | ")[0][3:-1]: line for line in page.splitlines() if line.startswith("| `")}
    assert "| 2 (0-1) | 20 problems of 300 |" in lines["ch5-coinrun-env1-xcs"]
    assert "| 1 (0) | 10 problems of 500 |" in lines["ch4-trifinal-moxcs"]
    assert "not run" in lines["ch4-maze4-moxcs"]
    assert "'ch4-trifinal-*:1:10'" in page and "3 of" in page
    assert set(fragments) == {"xcs", "moxcs", "pareto_xcs", "pql", "q_learning"}
    for agent_file, text in fragments.items():
        listed = {n for n in EXPERIMENTS if f"| `{n}` |" in text}
        expected = {n for n, e in EXPERIMENTS.items() if results.AGENT_FILES[e.agent] == agent_file}
        assert listed == expected, agent_file


def test_medians_and_verdicts_are_read_from_the_seeds(runs):
    by_name = {row.name: row for row in results.rows(runs)}
    row = by_name["ch4-trifinal-moxcs"]
    target = TARGETS["ch4-trifinal-moxcs"]
    seeds = [json.loads(p.read_text()) for p in sorted((runs / row.name / "seeds").glob("seed_*.json"))]
    values = [metric_function(target.metric)(s["curve"][-1], {}) for s in seeds]
    assert row.measured is not None and row.measured.values == tuple(values)
    assert row.measured.median == float(np.median(values))
    assert row.measured.verdict == ("reproduced" if np.median(values) == 2 else "missed")
    # the CoinRun check reads problem 100, beyond the 20 problems run
    coinrun = by_name["ch5-coinrun-env1-xcs"]
    assert coinrun.checks and coinrun.checks[0][1].verdict == "not reached"
    assert by_name["ch4-maze4-moxcs"].measured is None


def test_reproduce_refuses_mixed_requests(capsys):
    assert main(["reproduce", "ch4-trifinal-moxcs", "--all"]) == 2
    assert main(["reproduce", "ch4-trifinal-moxcs", "--max-problems", "5"]) == 2
    with pytest.raises(SystemExit) as exit_:
        main(["reproduce", "--all", "--limit", "nonsense"])
    assert exit_.value.code == 2
    assert main(["reproduce"]) == 2
    capsys.readouterr()


def test_a_threshold_crossed_the_better_way_beats_the_figure():
    from mo_lcs_envs.benchmark.targets import BEATEN, MISSED, REPRODUCED, Target

    below = Target("op", "<", 1.0, better="higher")  # the thesis: "fluctuates below 100 %"
    assert [below.verdict(v) for v in (0.8, 1.0)] == [REPRODUCED, BEATEN]
    two = Target("cardinality", "==", 2.0, better="higher")  # the thesis: two of three treasures found
    assert [two.verdict(v) for v in (1.0, 2.0, 3.0)] == [MISSED, REPRODUCED, BEATEN]
    assert Target("op", "<", 1.0).verdict(1.0) == MISSED  # without a direction a miss stays a miss
