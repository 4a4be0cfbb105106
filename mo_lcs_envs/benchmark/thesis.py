"""The thesis' experiments as named configs, each citing its section and figure or table.

The project's acceptance checks add a few experiments of their own, and the targets every verdict is
computed from (:mod:`mo_lcs_envs.benchmark.thesis_tasks`).

``mo-lcs experiments`` lists them; ``mo-lcs reproduce NAME`` runs one (and says which agent is missing
when the ``agents`` package is not installed). ``thesis`` holds the thesis' own figure for the final
table; the thesis' absolute THV values use a reference point it does not state, so its THV figures are
quoted as text and ours are best compared through ``thv_ratio`` = THV / THV*.
"""

from __future__ import annotations

from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.thesis_tasks import CHECK_EXPERIMENTS

THIRTY_SEEDS = tuple(range(30))  # thesis: every curve averages 30 independent runs


def _thesis(**fields) -> Experiment:
    """An experiment with the thesis' usual set-up: 30 seeds, evaluated every 50 problems, gamma 0.9."""
    defaults = {"seeds": THIRTY_SEEDS, "eval_every": 50, "gamma": 0.9}
    return Experiment(**{**defaults, **fields})


def _pareto_xcs_maze(maze: str, figure: str, distance: str, selection: str) -> Experiment:
    return _thesis(
        env_id=f"MOMaze{maze}-v0",
        env_kwargs={"final_rewards": (1, 10)},
        agent="pareto-xcs",
        agent_config={"preset": "thesis_maze", "distance": distance, "selection": selection},
        problems=5000,  # §3.4: "evaluated for 5000 problem instances"
        name=f"ch3-maze{maze}-pareto-xcs-{selection.lower()}-{distance}",
        cite=f"thesis §3.4, {figure} (MO-XCS, {selection} with the {distance} distance)",
        thesis={"op": "fluctuates below 100 % (Fig 3.5-3.7)"},
    )


def _moxcs_maze(maze: str, table: str, op_problems: str, thv_problems: str) -> Experiment:
    return _thesis(
        env_id=f"MOMaze{maze}-v0",
        env_kwargs={"final_rewards": (30, 100)},
        agent="moxcs",
        agent_config={"preset": "thesis_maze"},
        problems=3500,
        name=f"ch4-maze{maze}-moxcs",
        cite=f"thesis §4.4, {table} (MOXCS, R1 = 30)",
        thesis={
            # the thesis reports one weight, (0.1, 0.9): the second entry of `op per weight`
            # thesis_maze() does not reach it here (Maze4: 72-86 %); docs/agents/moxcs.md "Presets"
            "op": f"100 % after {op_problems} problems, weight (0.1, 0.9) only; thesis_maze() here: see "
            "docs/agents/moxcs.md, Presets",
            "thv_ratio": f"optimal after {thv_problems} problems",
        },
    )


EXPERIMENTS: dict[str, Experiment] = {}


def _add(experiment: Experiment) -> None:
    EXPERIMENTS[experiment.name] = experiment


for _maze, _figure in (("4", "Fig 3.5"), ("5", "Fig 3.6"), ("6", "Fig 3.7")):
    for _selection in ("A1", "A2"):
        for _distance in ("single", "complete", "core", "jaccard"):
            _add(_pareto_xcs_maze(_maze, _figure, _distance, _selection))

_add(_moxcs_maze("4", "Table 4.1 / Fig 4.4", "400", "800"))
_add(_moxcs_maze("5", "Table 4.2", "550", "1300"))
_add(_moxcs_maze("6", "Table 4.3", "550", "1250"))
_add(
    _thesis(
        env_id="MODeepSeaTreasureCorridor-v0",
        agent="moxcs",
        agent_config={"preset": "thesis_dstc"},
        problems=3500,
        name="ch4-dstc-moxcs",
        cite="thesis §4.5.1, §4.5.3, Fig 4.11, 4.14, Tables 4.4-4.6 (MOXCS, Deep Sea Treasure Corridor)",
        thesis={
            "op": "100 % after 50 problems",
            "cardinality": "3-5 of 10 treasures (20, 100, 3000; 1200 or 2000 in some runs)",
        },
    )
)
_add(
    _thesis(
        env_id="MODeepSeaTreasureCorridor-v0",
        agent="pql",
        problems=3500,
        name="ch4-dstc-pql",
        cite="thesis §4.5.1, Fig 4.11 (PQL baseline on Deep Sea Treasure Corridor)",
    )
)
# §4.5.2, Fig 4.12: MOXCS with integer conditions (min-max intervals) and the PQL baseline, gamma 0.85
for _agent, _config, _figures in (
    (
        "moxcs",
        {"preset": "thesis_dst"},
        {"thv_ratio": "optimal after 1200 problems", "op": "100 % after 50 problems"},
    ),
    (
        "pql",
        {"gamma": 0.85},
        {"thv_ratio": "optimal after about 400 problems", "op": "100 % after 100 problems"},
    ),
):
    _add(
        _thesis(
            env_id="MODeepSeaTreasure-v0",
            agent=_agent,
            agent_config=_config,  # both learn at 0.85, as they are scored
            problems=3500,
            gamma=0.85,
            name=f"ch4-dst-{_agent}",
            cite=f"thesis §4.5.2, Fig 4.12 ({_agent.upper()} on Deep Sea Treasure)",
            thesis=_figures,
        )
    )
_add(
    _thesis(
        env_id="MODeepSeaTreasureCorridor-v0",
        agent="xcs",
        # §4.5.3 does not say how XCS's scalar reward is formed: the two objectives are summed
        agent_config={"preset": "thesis_dstc", "scalarise_weights": (0.5, 0.5)},
        problems=3000,
        weights=((0.5, 0.5),),
        name="ch4-dstc-xcs",
        cite="thesis §4.5.3, Fig 4.13 (XCS on Deep Sea Treasure Corridor, 3000 problems: one policy)",
        thesis={"cardinality": "one treasure, 1200, in every run"},
    )
)
_add(
    _thesis(
        env_id="MOTriFinalMaze-v0",
        agent="moxcs",
        agent_config={"preset": "thesis_maze"},
        problems=500,
        seeds=tuple(range(10)),
        name="ch4-trifinal-moxcs",
        cite="thesis §4.5.3, Table 4.7 (treasures found on the three-final maze, 10 trials)",
        thesis={"cardinality": "20 and 100 found, 130 never"},
    )
)
# §4.6.1: MOXCS learns one copy of the small maze and is tested on all three; PQL (a table, which cannot
# generalise) learns and is tested on the three copies.
_add(
    _thesis(
        env_id="MOMultiMaze-Single-v0",
        eval_env_id="MOMultiMaze-v0",
        agent="moxcs",
        agent_config={"preset": "thesis_maze"},
        problems=1500,
        name="ch4-multimaze-moxcs",
        cite="thesis §4.6.1, Fig 4.19 (MOXCS trained on one copy, tested on Multi-Maze)",
        thesis={"op": "100 % after 80 problems"},
    )
)
_add(
    _thesis(
        env_id="MOMultiMaze-v0",
        agent="pql",
        problems=1500,
        name="ch4-multimaze-pql",
        cite="thesis §4.6.1, Fig 4.19 (PQL on Multi-Maze)",
        thesis={"thv": "about 94000 after 1200 problems"},
    )
)
_add(
    _thesis(
        env_id="MOMultiMaze-Single-v0",
        eval_env_id="MOMultiMazeConnection-v0",
        agent="moxcs",
        agent_config={"preset": "thesis_maze"},
        problems=1500,
        name="ch4-multimaze-connection-moxcs",
        cite="thesis §4.6.2, Fig 4.20 (trained on one copy, tested on the connected maze: fails by design)",
        thesis={"op": "below 100 %: the same view needs different actions"},
    )
)
# Chapter 5 on CoinRun, learned and tested on the same level (§5.4, §5.6) or learned on one level and
# tested on the other (§5.5, §5.7): the citations of XCS, Action Bias and Step vs Reward for each pair,
# and the N and theta_GA of its Step vs Reward preset (§5.6.2, §5.7), one of §5.8.2's four pairs.
_CHAPTER_5 = {
    ("Env1", "Env1"): ("§5.4, Fig 5.12", "§5.6.1, Fig 5.16, 5.18, 5.22",
                       "§5.6.2, Fig 5.26, 5.28, 5.30, 5.32", (8_000_000, 2000)),
    ("Env5", "Env5"): ("§5.4, Fig 5.13", "§5.6.1, Fig 5.17, 5.19, 5.23",
                       "§5.6.2, Fig 5.27, 5.29, 5.31, 5.33", (800_000, 2000)),
    ("Env1", "Env5"): ("§5.5, Fig 5.14", "§5.7.1, Fig 5.34, 5.36, 5.38",
                       "§5.7.2, Fig 5.40, 5.42, 5.44, 5.46", (8000, 200_000)),
    ("Env5", "Env1"): ("§5.5, Fig 5.15", "§5.7.1, Fig 5.35, 5.37, 5.39",
                       "§5.7.2, Fig 5.41, 5.43, 5.45, 5.47", (8_000_000, 2000)),
}  # fmt: skip


def _coinrun(task: str, train: str, test: str, **fields) -> Experiment:
    """A chapter 5 experiment learned on the ``train`` level of ``task`` and scored on the ``test`` one."""
    return _thesis(
        env_id=f"{task}-{train}-v0", eval_env_id=None if train == test else f"{task}-{test}-v0", **fields
    )


for (_train, _test), (_xcs_cite, _bias_cite, _svr_cite, _svr_sizes) in _CHAPTER_5.items():
    _same = _train == _test
    _pair = _train.lower() if _same else f"train-{_train.lower()}-test-{_test.lower()}"
    _where = f"on {_train}" if _same else f"learned on {_train}, tested on {_test}"
    # a preset is named for the level it learns in (no suffix: Env1), or for its generalisation run
    _suffix = ("" if _train == "Env1" else "_env5") if _same else f"_generalisation_{_train.lower()}"
    _gamma = 0.9 if _same else 0.93  # the generalisation presets learn at 0.93: returns are scored so
    _bias_suffix = "" if _same else _suffix

    _add(
        _coinrun(
            "CoinRun",
            _train,
            _test,
            agent="xcs",
            agent_config={"preset": f"thesis_coinrun{_suffix}"},
            gamma=_gamma,
            problems=300 if _same else 500,  # §5.5 discusses its curves up to 410 problems
            eval_every=10,
            name=f"ch5-coinrun-{_pair}-xcs",
            cite=f"thesis {_xcs_cite} (XCS {_where}: steps to the coin)",
        )
    )
    _add(
        _coinrun(
            "MOCoinRun",
            _train,
            _test,
            agent="moxcs",
            agent_config={"preset": f"thesis_action_bias{_bias_suffix}"},
            problems=200,
            eval_every=10,
            weights=((1.0, 0.0), (0.5, 0.5), (0.0, 1.0)),
            name=f"ch5-actionbias-{_pair}-moxcs",
            cite=f"thesis {_bias_cite} (Action Bias {_where}: steps and right-jumps per weight)",
        )
    )
    _add(
        _coinrun(
            "MOCoinRunJumpLeft",
            _train,
            _test,
            agent="moxcs",
            agent_config={"preset": "thesis_jump_left" if _same else "thesis_jump_left_generalisation"},
            gamma=0.93 if _same else 0.9,  # the preset's
            problems=100,  # "collected with 100 learning problems"
            name=f"ch5-jumpleft-{_pair}-moxcs",
            cite=f"thesis §5.8.3, Fig 5.62-5.63 and Tables 5.6-5.7 (Jump Left {_where})",
        )
    )
    # §5.6.2 / §5.7.2 with the preset's N and theta_GA, then §5.8.2's Population vs GA (Table 5.4 and
    # Figs 5.54-5.57): the same runs with four pairs of N and theta_GA.
    for _n, _theta in ((None, None), (8000, 200_000), (80_000, 20_000), (800_000, 2000), (8_000_000, 2000)):
        if (_n, _theta) == _svr_sizes:
            continue  # the Step vs Reward run itself: its preset has these
        if _n is None:
            _name = f"ch5-stepvsreward-{_pair}-moxcs"
            _cite = f"thesis {_svr_cite} (Step vs Reward {_where}: which coin, how many steps)"
        else:
            _name = f"ch5-popvsga-{_pair}-n{_n}-ga{_theta}-moxcs"
            _cite = (
                f"thesis §5.8.2, Table 5.4 and Figs 5.54-5.57 (Population vs GA {_where}, "
                f"N {_n:,}: theta_GA {_theta:,})"
            )
        _add(
            _coinrun(
                "MOCoinRunStepVsReward",
                _train,
                _test,
                agent="moxcs",
                agent_config={"preset": f"thesis_step_vs_reward{_suffix}"}
                | ({} if _n is None else {"n": _n, "theta_ga": _theta}),
                gamma=_gamma,
                problems=2000,
                name=_name,
                cite=_cite,
            )
        )
# Table 5.5: trained and tested on each block position, and across them.
for _train, _test in (("Block4", "Block4"), ("Block7", "Block7"), ("Block4", "Block7"), ("Block7", "Block4")):
    _pair = _train.lower() if _train == _test else f"train-{_train.lower()}-test-{_test.lower()}"
    _add(
        _thesis(
            env_id=f"MOCoinRunJumpBlock-{_train}-v0",
            eval_env_id=None if _train == _test else f"MOCoinRunJumpBlock-{_test}-v0",
            agent="moxcs",
            agent_config={"preset": "thesis_jump_block"},
            problems=500,
            name=f"ch5-jumpblock-{_pair}-moxcs",
            cite="thesis §5.8.3, Table 5.5 (Jump Block: 500 learning problems)",
        )
    )
_add(
    _thesis(
        env_id="MOMountainCarZeroThrottle-v0",
        agent="xcs",
        agent_config={"preset": "thesis_mountain_car", "scalarise_weights": (1.0, 0.0)},
        problems=200,
        eval_every=5,
        gamma=0.99,  # §6.4's gamma: the presets learn with it, so the returns are scored with it too
        weights=((1.0, 0.0),),
        wrappers=("DiscretizeObservation", "BinaryObservation"),
        name="ch6-mountaincar-xcs",
        cite="thesis §6.5, Fig 6.3 and Table 6.3 (steps to goal, single objective)",
        thesis={"steps": "best average 244 steps"},
    )
)
_add(
    _thesis(
        env_id="MOMountainCarZeroThrottle-v0",
        agent="q-learning",
        agent_config={"scalarise_weights": (1.0, 0.0)},
        problems=200,
        eval_every=5,
        gamma=0.99,  # §6.4's gamma: the presets learn with it, so the returns are scored with it too
        weights=((1.0, 0.0),),
        wrappers=("DiscretizeObservation",),
        name="ch6-mountaincar-q-learning",
        cite="thesis §6.5, Fig 6.4 and Table 6.3 (Q-learning baseline)",
        thesis={"steps": "best average 426 steps"},
    )
)
_add(
    _thesis(
        env_id="MOMountainCarZeroThrottle-v0",
        agent="moxcs",
        agent_config={"preset": "thesis_mountain_car"},
        problems=200,
        eval_every=5,
        gamma=0.99,  # §6.4's gamma: the presets learn with it, so the returns are scored with it too
        weights=((1.0, 0.0), (0.5, 0.5), (0.0, 1.0)),
        wrappers=("DiscretizeObservation", "BinaryObservation"),
        name="ch6-mountaincar-moxcs",
        cite="thesis §6.6, Table 6.5 and Fig 6.5 (MOXCS, three weights)",
        thesis={"steps": "one successful run reported"},
    )
)
EXPERIMENTS.update(CHECK_EXPERIMENTS)
