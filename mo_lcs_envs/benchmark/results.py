"""Every thesis experiment in one run, and the results page generated from its folders.

:func:`run_all` runs the experiments of :data:`mo_lcs_envs.benchmark.thesis.EXPERIMENTS` (``mo-lcs
reproduce --all``), each into ``RUNS/<name>`` with the harness' runner, at ``seeds`` seeds and, if
given, at most ``max_problems`` learning problems (a reduced budget the page states). :func:`write_pages`
(``mo-lcs results RUNS``) reads those folders and writes the page ``docs/results.md`` and one fragment
per agent, ``docs/agents/results/<agent>.md``: per experiment its citation, the seeds and budget it ran
with, the median and inter-quartile range over seeds of its headline metric, the thesis' figure and the
verdict against its target (:mod:`mo_lcs_envs.benchmark.thesis_tasks`), and the project's checks. The
page is a function of the folders alone: the same folders give the same page.
"""

from __future__ import annotations

import fnmatch
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.store import Unreadable, finished_seed, read_json, write_json_atomic
from mo_lcs_envs.benchmark.targets import Measured, Target, measure

ALL_SEEDS = 3  # the seeds of `mo-lcs reproduce --all` when --seeds is not given
PLAN_FILE = "reproduce-all.json"  # in RUNS: how the run was asked for, and how each experiment ended
# The fragment file of each agent (docs/agents/results/<file>.md), by the agent an experiment names.
AGENT_FILES = {
    "xcs": "xcs",
    "moxcs": "moxcs",
    "mo_lcs_envs.benchmark.thesis_tasks:AccruedMOXCS": "moxcs",
    "pareto-xcs": "pareto_xcs",
    "pql": "pql",
    "q-learning": "q_learning",
}
HEADLINE_DEFAULTS = ("op", "front_recall", "steps")  # the first measured is shown when there is no target


def reduced(experiment: Experiment, seeds: int | None, max_problems: int | None) -> Experiment:
    """``experiment`` with seeds ``0 .. seeds - 1`` and at most ``max_problems`` learning problems (its
    ``eval_every`` kept, or cut to the budget)."""
    data = experiment.to_dict()
    if seeds is not None:
        data["seeds"] = list(range(seeds))
    if max_problems is not None and experiment.steps is None and experiment.budget > max_problems:
        data["problems"] = max_problems
        data["eval_every"] = min(experiment.eval_every or max_problems, max_problems)
    return Experiment.from_dict(data)


def run_all(
    runs: str | Path,
    *,
    seeds: int,
    max_problems: int | None = None,
    limits: Sequence[tuple[str, int, int | None]] = (),
    names: Sequence[str] | None = None,
    run: Callable[[Experiment, Path], Any] | None = None,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Run every experiment (or those of ``names``) into ``runs/<name>``, one after the other, with
    ``run(experiment, out)`` (the runner's ``run`` by default); an experiment whose run fails is recorded
    as failed and the next one runs. ``limits`` are ``(pattern, seeds, max_problems)``: the experiments
    whose name matches the shell pattern (the first that matches) run with fewer seeds and problems.
    Writes and returns the plan file (``reproduce-all.json``), which the page states."""
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS

    if run is None:
        from mo_lcs_envs.benchmark import runner

        def run(experiment: Experiment, out: Path) -> Any:
            return runner.run(experiment, out, workers=1, progress=False, log=log)

    runs = Path(runs)
    runs.mkdir(parents=True, exist_ok=True)
    selected = list(EXPERIMENTS) if names is None else list(names)
    plan: dict[str, Any] = {
        "seeds": seeds,
        "max_problems": max_problems,
        "limits": [list(limit) for limit in limits],
        "experiments": {},
    }
    for i, name in enumerate(selected, 1):
        limit = next((lim for lim in limits if fnmatch.fnmatchcase(name, lim[0])), None)
        if limit is None:
            experiment = reduced(EXPERIMENTS[name], seeds, max_problems)
        else:
            cap = min(p for p in (max_problems, limit[2], EXPERIMENTS[name].budget) if p is not None)
            experiment = reduced(EXPERIMENTS[name], min(seeds, limit[1]), cap)
        log(f"[{i}/{len(selected)}] {name}: {experiment.cite}")
        start = time.perf_counter()
        try:
            run(experiment, runs / name)
            status = "done"
        except Exception as error:  # one experiment's failure must not cost the others
            status = f"failed: {type(error).__name__}: {error}"
            log(f"{name}: {status}")
        plan["experiments"][name] = {"status": status, "seconds": round(time.perf_counter() - start, 1)}
        write_json_atomic(runs / PLAN_FILE, plan)
    return plan


# ----------------------------------------------------------------------------------- the page
@dataclass(frozen=True)
class Row:
    """One experiment's line on the page."""

    name: str
    experiment: Experiment  # the registry's
    ran: Experiment | None  # what its folder holds (None: not run)
    seeds: tuple[int, ...]
    status: str
    headline: Target | None
    measured: Measured | None
    target: Target | None
    checks: tuple[tuple[Target, Measured], ...]


def stored(folder: Path) -> tuple[Experiment | None, list[dict[str, Any]]]:
    """The experiment in ``folder`` and its finished seed results, in seed order."""
    try:
        stored = read_json(folder / "experiment.json")
        experiment = Experiment.from_dict(stored["experiment"])
    except (FileNotFoundError, Unreadable, KeyError, TypeError, ValueError):
        return None, []
    results = []
    for path in sorted((folder / "seeds").glob("seed_*.json"), key=lambda p: int(p.stem.split("_")[1])):
        result = finished_seed(folder, experiment, int(path.stem.split("_")[1]), lambda _: None)
        if result is not None:
            results.append(result)
    return experiment, results


def _plan(runs: Path) -> dict[str, Any]:
    try:
        plan = read_json(runs / PLAN_FILE)
    except (FileNotFoundError, Unreadable):
        return {}
    return plan if isinstance(plan, dict) else {}


def _headline(name: str, results: list[dict[str, Any]]) -> Target | None:
    from mo_lcs_envs.benchmark.thesis_tasks import CHECKS, TARGETS

    if name in TARGETS:
        return TARGETS[name]
    if name in CHECKS:
        return CHECKS[name][0]
    final = results[0]["curve"][-1] if results else {}
    for metric in HEADLINE_DEFAULTS:
        if metric in final or (metric == "steps" and "steps_per_weight" in final):
            return Target(metric, ">=", math.nan)
    return None


def rows(runs: str | Path) -> list[Row]:
    """Every experiment of the registry, in its order, with what ``runs`` holds of it."""
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS
    from mo_lcs_envs.benchmark.thesis_tasks import CHECKS, TARGETS

    runs = Path(runs)
    statuses = _plan(runs).get("experiments", {})
    out = []
    for name, experiment in EXPERIMENTS.items():
        ran, results = stored(runs / name)
        status = statuses.get(name, {}).get("status", "done" if results else "not run")
        if ran is not None and ran.fingerprint() != _unreduced(ran, experiment).fingerprint():
            ran, results, status = None, [], "not run (its folder holds another experiment)"
        if not results:
            status = status if status != "done" else "not run"
            out.append(Row(name, experiment, None, (), status, None, None, TARGETS.get(name), ()))
            continue
        assert ran is not None
        headline = _headline(name, results)
        measured = None if headline is None else measure(headline, ran, results)
        checks = tuple((c, measure(c, ran, results)) for c in CHECKS.get(name, ()))
        seeds = tuple(r["seed"] for r in results)
        out.append(Row(name, experiment, ran, seeds, status, headline, measured, TARGETS.get(name), checks))
    return out


def _unreduced(ran: Experiment, registered: Experiment) -> Experiment:
    """The registered experiment at the budget ``ran`` had: its folder belongs to it if the two agree."""
    if ran.budget == registered.budget:
        return registered
    return reduced(registered, None, ran.budget)


def _fmt(value: float) -> str:
    if value != value:
        return "-"
    if abs(value) >= 1000:
        return f"{value:,.0f}"
    return f"{value:.3g}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _seeds(seeds: tuple[int, ...]) -> str:
    if not seeds:
        return "-"
    if list(seeds) == list(range(seeds[0], seeds[-1] + 1)):
        return f"{len(seeds)} ({seeds[0]}-{seeds[-1]})" if len(seeds) > 1 else f"1 ({seeds[0]})"
    return f"{len(seeds)} ({', '.join(map(str, seeds))})"


def _budget(row: Row) -> str:
    full = row.experiment.budget
    if row.ran is None:
        return f"{full:,} {row.experiment.budget_unit} (registered)"
    ran = row.ran.budget
    return f"{ran:,} {row.ran.budget_unit}" + ("" if ran == full else f" of {full:,}")


def _ours(measured: Measured | None) -> str:
    if measured is None:
        return "-"
    if measured.checkpoint is None:
        return "not reached at this budget"
    spread = f"{_fmt(measured.median)} [{_fmt(measured.q1)}, {_fmt(measured.q3)}]"
    return f"{spread} at {measured.checkpoint:,}"


def _figure(row: Row) -> str:
    thesis = row.experiment.thesis
    if row.target is None:
        return "no thesis figure" + (f" ({'; '.join(thesis.values())})" if thesis else "")
    return "; ".join(thesis.values()) if thesis else "(figure in the citation)"


def _verdict(target: Target | None, measured: Measured | None) -> str:
    if target is None or measured is None:
        return "-"
    if measured.checkpoint is None:
        return "not reached (budget below the target's checkpoint)"
    return f"**{measured.verdict}** ({target.over} {_fmt(measured.aggregate)})"


TABLE_HEAD = (
    "| experiment | thesis | seeds | budget | metric | ours: median [IQR] | thesis figure | target | verdict |",
    "|---|---|---|---|---|---|---|---|---|",
)
CHECK_HEAD = (
    "| experiment | seeds | budget | check | ours: median [IQR] | verdict |",
    "|---|---|---|---|---|---|",
)


def _table(selected: list[Row]) -> list[str]:
    lines = list(TABLE_HEAD)
    for row in selected:
        metric = f"`{row.headline.metric}`" if row.headline else "-"
        target = row.target.text() if row.target else "-"
        if row.target is not None and row.target.note:
            target += f" ({row.target.note})"
        ours = _ours(row.measured) if row.ran is not None else row.status
        cells = (f"`{row.name}`", row.experiment.cite, _seeds(row.seeds), _budget(row), metric, ours,
                 _figure(row), target, _verdict(row.target, row.measured))  # fmt: skip
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return lines


def _checks(selected: list[Row]) -> list[str]:
    lines = list(CHECK_HEAD)
    from mo_lcs_envs.benchmark.thesis_tasks import CHECKS

    for row in selected:
        if row.name not in CHECKS:
            continue
        measured = dict(row.checks)
        for check in CHECKS[row.name]:
            got = measured.get(check)
            ours = _ours(got) if row.ran is not None else row.status
            cells = (
                f"`{row.name}`",
                _seeds(row.seeds),
                _budget(row),
                check.text(),
                ours,
                _verdict(check, got),
            )
            lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return lines if len(lines) > 2 else []


def _summary(all_rows: list[Row], plan: dict[str, Any]) -> list[str]:
    ran = [r for r in all_rows if r.ran is not None]
    verdicts = [
        r.measured.verdict
        for r in ran
        if r.target is not None and r.measured and r.measured.checkpoint is not None
    ]
    counts = ", ".join(f"{verdicts.count(v)} {v}" for v in ("reproduced", "beaten", "missed"))
    seeds, cap, limits = plan.get("seeds"), plan.get("max_problems"), plan.get("limits") or []
    if seeds:
        command = f"mo-lcs reproduce --all --seeds {seeds}" + (f" --max-problems {cap}" if cap else "")
        command += "".join(f" --limit '{p}:{k}:{n}'" for p, k, n in limits)
        budget = f"at most {cap:,} learning problems" if cap else "its full budget"
        how = [f"Run with `{command}`: every experiment at {seeds} seed(s) and {budget}"]
        how += [f"; those matching `{p}` at {k} seed(s) and at most {n:,} problems" for p, k, n in limits]
        how.append(
            ". The thesis averages 30 runs over the whole budget: the seeds and budget columns say what "
            "each experiment ran with, and a target whose checkpoint lies beyond it is not reached."
        )
        lines = ["".join(how)]
    else:
        lines = ["No plan file: the folders were filled one `mo-lcs reproduce NAME` at a time."]
    lines += [
        "",
        f"{len(ran)} of {len(all_rows)} experiments ran; against the thesis' figures: {counts} "
        f"({sum(r.target is not None for r in all_rows)} experiments have one).",
    ]
    failed = [r.name for r in all_rows if r.status.startswith("failed")]
    if failed:
        lines += ["", f"Failed: {', '.join(f'`{n}`' for n in failed)} (the status column says why)."]
    return lines


PAGE_INTRO = """# Results

This page is generated by `mo-lcs results RUNS --out docs/results.md` from the run folders of `mo-lcs
reproduce --all --out RUNS` (see [the benchmark harness](benchmark.md)); nothing on it is typed by hand.
For each experiment of `mo-lcs experiments`: the thesis section and figure or table it reproduces, the
seeds and learning budget it ran with, the median and inter-quartile range over seeds of its headline
metric, the thesis' figure, and the verdict against the target computed from it: **reproduced** (the
threshold is met, or the figure matched within its tolerance), **beaten** (better than the figure by
more than the tolerance) or **missed**. "No thesis figure" marks an experiment with no number of the
thesis encoded as its target: its figures are curves, or tables not read into one yet, and the thesis'
absolute THV values use a reference point it does not state. %OP and the shares are fractions (1 = 100 %).
"""


def page(runs: str | Path) -> tuple[str, dict[str, str]]:
    """The results page and the fragment of each agent (``file name -> text``) for the folders in ``runs``."""
    plan = _plan(Path(runs))
    all_rows = rows(runs)
    lines = [PAGE_INTRO, *_summary(all_rows, plan), "", "## Thesis experiments", "", *_table(all_rows)]
    checks = _checks(all_rows)
    if checks:
        lines += ["", "## The project's acceptance checks", "",
                  "The targets the slow tests assert (`tests/test_lcs_tasks.py`, `tests/test_moxcs.py`), on "
                  "the same runs.", "", *checks]  # fmt: skip
    fragments = {}
    for agent_file in sorted(set(AGENT_FILES.values())):
        mine = [r for r in all_rows if AGENT_FILES.get(r.experiment.agent) == agent_file]
        text = [
            "Generated by `mo-lcs results` with the results page, `docs/results.md`, from the same runs.",
            "",
        ]
        text += _table(mine) if mine else ["No experiment of the thesis uses this agent."]
        mine_checks = _checks(mine)
        if mine_checks:
            text += ["", *mine_checks]
        fragments[agent_file] = "\n".join(text) + "\n"
    return "\n".join(lines) + "\n", fragments


def write_pages(runs: str | Path, out: str | Path, agents_dir: str | Path | None = None) -> list[Path]:
    """Write the page to ``out`` and the fragments to ``agents_dir`` (default: ``agents/results`` beside
    ``out``); returns the files written."""
    out = Path(out)
    agents_dir = out.parent / "agents" / "results" if agents_dir is None else Path(agents_dir)
    text, fragments = page(runs)
    out.parent.mkdir(parents=True, exist_ok=True)
    agents_dir.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    written = [out]
    for name, fragment in fragments.items():
        path = agents_dir / f"{name}.md"
        path.write_text(fragment)
        written.append(path)
    return written
