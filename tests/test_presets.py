"""The thesis presets against the numbers the thesis gives for each experiment (chapters 4-6).

Each row is the thesis' own list for one experiment section; a preset that drifts from it fails here.
"""

from __future__ import annotations

import pytest

from agents import MOXCSConfig, ParetoXCSConfig, XCSConfig

COINRUN = {"gamma": 0.9, "p_hash": 0.18, "mu": 0.04, "p_explore": 0.5, "theta_del": 200, "delta": 0.1,
           "theta_sub": 20, "chi": 0.8, "beta": 0.2, "alpha": 0.1, "nu": 5.0,
           "child_initial": "crossover"}  # fmt: skip
"""§5.4.1's settings shared by every chapter 5 experiment (ch_a on)."""
THREE_WEIGHTS = {"n_weights": 3, "n_neighbours": 2}
"""§5.6.1: "trained and tested by MOXCS with three different weights"; later sections inherit it."""
MAZE = {"n": 6000, "chi": 0.8, "mu": 0.001, "epsilon_0": 0.05, "theta_del": 200, "theta_sub": 20,
        "do_ga_subsumption": False, "theta_ga": 500}  # fmt: skip
"""§3.4 and §4.3: the maze settings of chapters 3 and 4."""

CASES = [
    (XCSConfig.thesis_coinrun, "§5.4.1 Env1",
     {**COINRUN, "n": 8_000_000, "theta_ga": 2000, "p_i": 20.0, "epsilon_i": 0.001, "f_i": 10.0}),
    (XCSConfig.thesis_coinrun_env5, "§5.4.1 Env5", {**COINRUN, "n": 800_000, "theta_ga": 2000}),
    (XCSConfig.thesis_coinrun_generalisation_env1, "§5.5.1 train Env1",
     {"n": 8000, "theta_ga": 200_000, "gamma": 0.93, "f_i": 0.0005, "mu": 0.05, "p_hash": 0.7}),
    (XCSConfig.thesis_coinrun_generalisation_env5, "§5.5.1 train Env5",
     {"n": 8000, "theta_ga": 200_000, "gamma": 0.93, "f_i": 0.0005, "mu": 0.04, "p_hash": 0.79}),
    (XCSConfig.thesis_mountain_car, "§6.4",
     {"p_hash": 0.00001, "theta_mna": 3, "theta_ga": 8_000_000, "gamma": 0.99, "n": 4_000_000,
      "epsilon_i": 0.01, "f_i": 0.01, "p_i": 0.01, "mu": 0.04, "theta_del": 25, "theta_sub": 20,
      "child_initial": "error"}),
    (ParetoXCSConfig.thesis_maze, "§3.4", MAZE),
    (XCSConfig.thesis_dstc, "§4.5.3", MAZE),
    (MOXCSConfig.thesis_maze, "§4.3", {**MAZE, "n_weights": 11}),
    (MOXCSConfig.thesis_dstc, "§4.5.1", {**MAZE, "n_weights": 11}),
    (MOXCSConfig.thesis_dst, "§4.5.3", {**MAZE, "gamma": 0.85}),
    (MOXCSConfig.thesis_action_bias, "§5.6.1",
     {**COINRUN, **THREE_WEIGHTS, "n": 80_000, "theta_ga": 20_000, "p_i": 20.0, "epsilon_i": 0.001,
      "f_i": 10.0}),
    (MOXCSConfig.thesis_action_bias_generalisation_env1, "§5.7 train Env1",
     {**THREE_WEIGHTS, "p_hash": 0.6, "n": 80_000}),
    (MOXCSConfig.thesis_action_bias_generalisation_env5, "§5.7 train Env5",
     {**THREE_WEIGHTS, "p_hash": 0.7, "n": 80_000}),
    # Step vs Reward and after: the thesis' first objective is time; the env's reward is [coin, time]
    (MOXCSConfig.thesis_step_vs_reward, "§5.6.2 Env1",
     {**COINRUN, **THREE_WEIGHTS, "n": 8_000_000, "theta_ga": 2000, "p_i": (20.0, 0.2),
      "epsilon_i": (0.001, 0.0001), "f_i": (10.0, 10.0)}),
    (MOXCSConfig.thesis_step_vs_reward_env5, "§5.6.2 Env5",
     {**COINRUN, **THREE_WEIGHTS, "n": 800_000, "theta_ga": 2000, "p_i": (20.0, 0.3),
      "epsilon_i": (0.001, 0.000001), "f_i": (10.0, 10.0)}),
    (MOXCSConfig.thesis_step_vs_reward_generalisation_env1, "§5.7 train Env1",
     {**THREE_WEIGHTS, "p_i": (20.0, 0.2), "epsilon_i": (0.0005, 0.00000001), "f_i": (10.0, 10.0),
      "gamma": 0.93, "n": 8000, "theta_ga": 200_000, "p_hash": 0.7, "mu": 0.05}),
    (MOXCSConfig.thesis_step_vs_reward_generalisation_env5, "§5.7 train Env5",
     {"epsilon_i": (0.0005, 0.00000001), "gamma": 0.93, "n": 8_000_000, "theta_ga": 2000, "p_hash": 0.74,
      "mu": 0.04}),
    (MOXCSConfig.thesis_jump_block, "§5.8.3 Jump Block",
     {**THREE_WEIGHTS, "n": 8000, "theta_ga": 200_000, "p_i": (20.0, 0.2), "epsilon_i": (0.001, 0.0001),
      "gamma": 0.9}),
    (MOXCSConfig.thesis_jump_left, "§5.8.3 Jump Left",
     {"n": 80_000, "theta_ga": 20_000, "gamma": 0.93, "mu": 0.05, "p_i": (20.0, 0.3),
      "epsilon_i": (0.001, 0.000001), "f_i": (0.0005, 0.00000001)}),
    (MOXCSConfig.thesis_jump_left_generalisation, "§5.8.3 Jump Left, across levels",
     {"n": 8000, "theta_ga": 20_000, "p_hash": 0.6, "gamma": 0.9, "mu": 0.04, "p_i": (20.0, 0.3),
      "epsilon_i": (0.001, 0.2), "f_i": (10.0, 0.0001)}),
    (MOXCSConfig.thesis_mountain_car, "§6.6 three weights",
     {"n": 80_000_000, "n_weights": 3, "theta_ga": 8_000_000, "gamma": 0.99, "child_initial": "error"}),
]  # fmt: skip


@pytest.mark.parametrize(("preset", "section", "expected"), CASES, ids=[c[1] for c in CASES])
def test_preset_has_the_thesis_values(preset, section, expected):
    config = preset()
    got = {name: getattr(config, name) for name in expected}
    assert got == expected, section
    assert section.split()[0] in (preset.__doc__ or ""), "the docstring cites its section"
