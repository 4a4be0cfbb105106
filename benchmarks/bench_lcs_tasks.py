"""XCS and MOXCS on CoinRun and Mountain Car: the issue-5 learning checks, measured over seeds.

    python benchmarks/bench_lcs_tasks.py coinrun-xcs --seeds 5 --workers 2
    python benchmarks/bench_lcs_tasks.py coinrun-moxcs --seeds 5 --workers 2
    python benchmarks/bench_lcs_tasks.py mountaincar-moxcs --seeds 10 --workers 2
    python benchmarks/bench_lcs_tasks.py dst-moxcs --seeds 10 --workers 2
    python benchmarks/bench_lcs_tasks.py mountaincar-xcs --seeds 10 --workers 2 --tests 5
    python benchmarks/bench_lcs_tasks.py mountaincar-q --seeds 10 --workers 2 --tests 5 --problems 3000
    python benchmarks/bench_lcs_tasks.py coinrun-xcs --set p_explore=1.0 --set theta_ga=25   # a variant

Tasks (issue 5, acceptance):

- ``coinrun-xcs``: ``XCS`` (the §5.4.1 presets ``XCSConfig.thesis_coinrun()`` in Env1 and
  ``thesis_coinrun_env5()`` in Env5) learns ``CoinRun-Env1-v0`` and ``-Env5-v0``
  for 100 problems; then ``--tests`` greedy test episodes from the start. A test succeeds when it
  collects the coin in <= 7 decisions. Target: >= 95 % of the test episodes (over all seeds).
- ``coinrun-moxcs``: ``MOXCS`` (the §5.6.2 presets ``MOXCSConfig.thesis_step_vs_reward()`` in Env1 and
  ``thesis_step_vs_reward_env5()`` in Env5) learns
  ``MOCoinRunStepVsReward-Env1-v0`` and ``-Env5-v0`` (reward [coin value, -1 per decision]) for 500
  problems; then a greedy test episode per evaluation weight (11 weights (w_coin, w_time), from (0, 1)
  to (1, 0)). The coin a weight should reach is the one whose front point (``pareto_front(gamma)``,
  with the learning gamma: 0.9 in the preset, or a ``--set gamma=...`` variant's) is best for it: the near coin 2 (30) for time-heavy weights, the far coin 1
  (60) for treasure-heavy ones. Target: >= 98 % of the test episodes reach their coin.
- ``mountaincar-moxcs``: ``MOXCS`` (``MOXCSConfig.thesis_mountain_car()``) on
  ``MOMountainCarZeroThrottle-v0`` with ``DiscretizeObservation`` and ``BinaryObservation`` for 200
  problems; a greedy episode (1000 steps at most) for each weight (time, throttle) of [1, 0],
  [0.5, 0.5], [0, 1]. Target: >= 8 of 10 seeds reach the goal for all three weights, with the
  zero-throttle counts ordered by weight.
- ``mountaincar-xcs``: ``XCS`` (``XCSConfig.thesis_mountain_car()``) on ``MOMountainCarZeroThrottle-v0``
  scalarised to steps (``LinearReward`` (1, 0)) with the discretising and binary wrappers, 200
  problems; then ``--tests`` greedy episodes (1000 steps at most, 1000 = no goal) from random starts.
  A seed's figure is its median steps-to-goal. Target: the median over seeds <= 160.
- ``mountaincar-q``: the same protocol with tabular ``QLearning`` (``MC_Q_CONFIG``) instead of XCS, the
  reference that tells what one-step TD on these bins reaches with a given number of problems.
- ``dst-moxcs``: ``MOXCS`` with interval conditions on ``MODeepSeaTreasure-v0`` (the thesis' treasure
  values), in three "levels" (``dst_config``): ``linear`` and ``tchebycheff`` (that ``scalarisation``,
  21 weights, 3000 problems) and ``accrued`` (Tchebycheff on the episode's return, 61 weights,
  single-cell intervals, 6000 problems);
  then a greedy episode from (0, 0) for each of 101 evaluation weights (time, treasure) and each
  learned weight. A seed's figure is the number of the 10 treasures some weight reaches. Target: all
  10 (every seed).

Every run prints one line per seed and the measured figure against the target. Seeds run in
``--workers`` processes (at most 2 on the shared machine).
"""

from __future__ import annotations

import argparse
import ast
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import gymnasium as gym
import numpy as np
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, QLearning, QLearningConfig, XCSConfig
from mo_lcs_envs.wrappers import BinaryObservation, DiscretizeObservation

COINRUN_LEVELS = ("Env1", "Env5")
COINRUN_XCS_PROBLEMS = 100
COINRUN_XCS_MAX_DECISIONS = 7
COINRUN_XCS_TARGET = 0.95
COINRUN_MOXCS_PROBLEMS = 500
COINRUN_MOXCS_TARGET = 0.98
EVAL_WEIGHTS = np.stack([np.linspace(0, 1, 11), 1 - np.linspace(0, 1, 11)], axis=1)  # (w_coin, w_time)
NEAR_COIN, FAR_COIN = 30.0, 60.0
MC_PROBLEMS = 200
MC_WEIGHTS = ((1.0, 0.0), (0.5, 0.5), (0.0, 1.0))  # (time, throttle)
MC_MAX_STEPS = 1000
MC_TARGET_SEEDS = 8


XCS_PRESETS = {"Env1": XCSConfig.thesis_coinrun, "Env5": XCSConfig.thesis_coinrun_env5}
"""The §5.4.1 preset of each CoinRun level."""
MOXCS_PRESETS = {"Env1": MOXCSConfig.thesis_step_vs_reward, "Env5": MOXCSConfig.thesis_step_vs_reward_env5}
"""The §5.6.2 preset of each Step vs Reward level."""


def _config(base: Any, overrides: dict[str, Any]) -> Any:
    return base.replace(**overrides) if overrides else base


# ------------------------------------------------------------------------------------ CoinRun XCS
def coin_decisions(env: gym.Env, agent: Any, seed: int) -> int | None:
    """One greedy episode of a scalar agent from ``reset(seed=seed)``: its decisions to the coin (None: no coin)."""
    obs, info = env.reset(seed=seed)
    n, done = 0, False
    while not done:
        obs, _r, term, trunc, info = env.step(agent.act(obs))
        n += 1
        done = term or trunc
    return n if info["coins_collected"] > 0 else None


def coinrun_xcs_seed(level: str, seed: int, overrides: dict[str, Any], problems: int, tests: int) -> dict:
    """One seed: learn ``problems`` problems, then ``tests`` greedy episodes from the start."""
    env = gym.make(f"CoinRun-{level}-v0")
    agent = XCS(env.observation_space, env.action_space, _config(XCS_PRESETS[level](), overrides), seed)
    t0 = time.perf_counter()
    agent.learn(env, problems)
    decisions, solved = [], 0
    test_env = gym.make(f"CoinRun-{level}-v0")
    for k in range(tests):
        n = coin_decisions(test_env, agent, seed=10_000 + k)
        decisions.append(n)
        solved += bool(n is not None and n <= COINRUN_XCS_MAX_DECISIONS)
    return {
        "level": level,
        "seed": seed,
        "solved": solved,
        "tests": tests,
        "decisions": decisions[0],
        "population": agent.core.pop.macro_size(),
        "seconds": round(time.perf_counter() - t0, 1),
    }


# ---------------------------------------------------------------------------------- CoinRun MOXCS
def coin_for_weight(front: np.ndarray, w: np.ndarray) -> float | None:
    """The coin value of the front point that is best for ``w`` (None on an exact tie)."""
    scores = front @ w
    if np.isclose(scores[0], scores[1]):
        return None
    best = front[int(np.argmax(scores))]
    return FAR_COIN if best[0] == front[:, 0].max() else NEAR_COIN


def score_coins(test_env: gym.Env, agent: Any, gamma: float) -> tuple[int, int, list[tuple]]:
    """One greedy episode per evaluation weight: ``(reached their coin, weights counted, per-weight rows
    (w_coin, wanted coin, coin reached, decisions))``; the wanted coin is the one of
    ``pareto_front(gamma)`` (the learning gamma) best for the weight; exact ties are not counted."""
    front = test_env.unwrapped.pareto_front(gamma)
    rows, solved, counted = [], 0, 0
    for w in EVAL_WEIGHTS:
        want = coin_for_weight(front, w)
        obs, _ = test_env.reset(seed=10_000)
        n, done, coin = 0, False, 0.0
        while not done:
            obs, r, term, trunc, _info = test_env.step(agent.act(obs, w))
            n += 1
            coin = max(coin, float(r[0]))
            done = term or trunc
        if want is not None:
            counted += 1
            solved += coin == want
        rows.append((round(float(w[0]), 1), want, coin, n))
    return solved, counted, rows


def coinrun_moxcs_seed(level: str, seed: int, overrides: dict[str, Any], problems: int, tests: int) -> dict:
    """One seed: learn, then one greedy episode per evaluation weight; which coin each reaches."""
    env_id = f"MOCoinRunStepVsReward-{level}-v0"
    env = gym.make(env_id)
    cfg = _config(MOXCS_PRESETS[level](), overrides)
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=seed)
    t0 = time.perf_counter()
    agent.learn(env, problems)
    solved, counted, rows = score_coins(gym.make(env_id), agent, cfg.gamma)
    return {
        "level": level,
        "seed": seed,
        "solved": solved,
        "tests": counted,
        "per_weight": rows,
        "population": agent.core.pop.macro_size(),
        "seconds": round(time.perf_counter() - t0, 1),
    }


# ------------------------------------------------------------------------------ Mountain Car MOXCS
def mountain_car_env() -> gym.Env:
    return BinaryObservation(DiscretizeObservation(gym.make("MOMountainCarZeroThrottle-v0")))


def mountaincar_moxcs_seed(
    level: str, seed: int, overrides: dict[str, Any], problems: int, tests: int
) -> dict:
    """One seed: learn, then a greedy episode per weight: goal reached, steps, zero-throttle count."""
    env = mountain_car_env()
    cfg = _config(MOXCSConfig.thesis_mountain_car(), overrides)
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=seed)
    t0 = time.perf_counter()
    agent.learn(env, problems)
    rows = []
    for w in MC_WEIGHTS:
        test_env = mountain_car_env()
        obs, _ = test_env.reset(seed=10_000 + seed)
        steps, zero, term = 0, 0, False
        while steps < MC_MAX_STEPS:
            a = agent.act(obs, np.array(w))
            zero += a == 1
            obs, _r, term, trunc, _ = test_env.step(a)
            steps += 1
            if term or trunc:
                break
        rows.append((w, bool(term), steps, int(zero)))
    goal = all(r[1] for r in rows)
    zeros = [r[3] for r in rows]
    ordered = goal and zeros[0] <= zeros[1] <= zeros[2]
    return {
        "level": "MountainCar",
        "seed": seed,
        "solved": int(goal and ordered),
        "goal_all": goal,
        "ordered": ordered,
        "tests": 1,
        "per_weight": rows,
        "population": agent.core.pop.macro_size(),
        "seconds": round(time.perf_counter() - t0, 1),
    }


# ---------------------------------------------------------------------------------- Mountain Car XCS
MC_XCS_TARGET_STEPS = 160


def mountain_car_steps_env() -> gym.Env:
    """The Mountain Car of ``mountaincar-xcs``: scalarised to steps, 12 x 20 bins as 10-bit codes."""
    return LinearReward(mountain_car_env(), weight=np.array([1.0, 0.0]))


def mountaincar_steps_seed(
    level: str, seed: int, env: gym.Env, agent: Any, problems: int, tests: int
) -> dict:
    """One seed: ``agent`` learns in ``env`` (a :func:`mountain_car_steps_env`) for ``problems``, then
    ``tests`` greedy episodes from random starts; the seed solves when its median steps-to-goal is <= 160."""
    t0 = time.perf_counter()
    agent.learn(env, problems)
    test_env, steps = mountain_car_steps_env(), []
    for k in range(tests):
        obs, _ = test_env.reset(seed=10_000 + 100 * seed + k)
        n, term = 0, False
        while n < MC_MAX_STEPS:
            obs, _r, term, trunc, _ = test_env.step(agent.act(obs))
            n += 1
            if term or trunc:
                break
        steps.append(n if term else MC_MAX_STEPS)
    median = float(np.median(steps))
    return {
        "level": level,
        "seed": seed,
        "solved": int(median <= MC_XCS_TARGET_STEPS),
        "tests": 1,
        "median_steps": median,
        "steps": steps,
        "seconds": round(time.perf_counter() - t0, 1),
    }


def mountaincar_xcs_seed(level: str, seed: int, overrides: dict[str, Any], problems: int, tests: int) -> dict:
    """``mountaincar-xcs``: :class:`agents.XCS` with the §6.4 preset."""
    env = mountain_car_steps_env()
    config = _config(XCSConfig.thesis_mountain_car(), overrides)
    agent = XCS(env.observation_space, env.action_space, config, seed)
    return mountaincar_steps_seed(level, seed, env, agent, problems, tests)


MC_Q_CONFIG = QLearningConfig(alpha=0.1, gamma=0.99, epsilon=0.0, q_init=0.0)
"""The reference for ``mountaincar-xcs``: tabular Q-learning on the same bins, greedy from an optimistic
0 (the true values are below -50), so that exploration comes from the initialisation alone."""


def mountaincar_q_seed(level: str, seed: int, overrides: dict[str, Any], problems: int, tests: int) -> dict:
    """``mountaincar-q``: :class:`agents.QLearning` (``MC_Q_CONFIG``), one table entry per bin pair."""
    env = mountain_car_steps_env()
    config = _config(MC_Q_CONFIG, overrides)
    agent = QLearning(env.observation_space, env.action_space, config=config, seed=seed)
    return mountaincar_steps_seed(level, seed, env, agent, problems, tests)


# ---------------------------------------------------------------------------- Deep Sea Treasure MOXCS
DST_PROBLEMS = {"linear": 3000, "tchebycheff": 3000, "accrued": 6000}
DST_WEIGHTS = 21
DST_ACCRUED_WEIGHTS = 61
DST_LEVELS = ("linear", "tchebycheff", "accrued")


def dst_config(level: str) -> MOXCSConfig:
    """Interval MOXCS for DST: no exploit problems, p_explr = 0.5 (with 1.0 the far treasures are rarely
    met from (0, 0)). ``linear`` and ``tchebycheff``: that scalarisation, 21 weights (N = 30,000), gamma
    0.9, covering spread s_0 = 2 (3000 problems). ``accrued``: Tchebycheff on the episode's return
    (``accrued=True``) undiscounted (gamma 1, as the treasures are scored), 61 weights (N = 90,000), as
    the weights that prefer 200 or 320 span only 0.01-0.03 of this front, and s_0 = 0 (6000 problems).

    Why s_0 = 0: no interval over two or more cells is accurate on DST. Under a Pareto-optimal policy
    two adjacent cells either head for different treasures or lie one step apart on shortest paths to
    the same one (the grid is bipartite), so their returns differ by at least a step, 1/20 of the time
    range and five times eps_0. A wider interval only blurs the prediction of every cell it spans, and
    the blur is what made the narrow middle treasures flip (docs/agents/moxcs.md)."""
    if level == "accrued":
        return MOXCSConfig(n=90_000, n_weights=DST_ACCRUED_WEIGHTS, s_0=0, p_explore=0.5, gamma=1.0,
                           explore_exploit=False, scalarisation="tchebycheff", accrued=True)  # fmt: skip
    return MOXCSConfig(n=30_000, n_weights=DST_WEIGHTS, s_0=2, p_explore=0.5, explore_exploit=False,
                       scalarisation=level)  # fmt: skip


def dst_moxcs_seed(level: str, seed: int, overrides: dict[str, Any], problems: int, tests: int) -> dict:
    """One seed: learn, then which treasure each evaluation and each learned weight reaches from (0, 0).
    With ``accrued`` the greedy episode passes the return collected so far to ``act``."""
    env, test_env = gym.make("MODeepSeaTreasure-v0"), gym.make("MODeepSeaTreasure-v0")
    agent = MOXCS(
        env.observation_space, env.action_space, config=_config(dst_config(level), overrides), seed=seed
    )
    t0 = time.perf_counter()
    agent.learn(env, problems)
    gamma, accrued = agent.config.gamma, agent.config.accrued
    reached: dict[float, list[float]] = {}
    weights = [np.array([w, 1.0 - w]) for w in np.linspace(0, 1, 101)] + list(agent.weights)
    for w in weights:
        obs, _ = test_env.reset(seed=0, options={"start": (0, 0)})
        treasure, done = 0.0, False
        past, discount = np.zeros(2), 1.0
        while not done:
            history = {"accrued": past, "discount": discount} if accrued else {}
            obs, r, term, trunc, _ = test_env.step(agent.act(obs, w, **history))
            past, discount = past + discount * np.asarray(r, dtype=np.float64), discount * gamma
            treasure = max(treasure, float(r[1]))
            done = term or trunc
        reached.setdefault(treasure, []).append(round(float(w[0]), 3))
    treasures = sorted(float(t) for t in test_env.unwrapped.treasures)
    return {
        "level": level,
        "seed": seed,
        "solved": sum(t in reached for t in treasures),
        "tests": len(treasures),
        "time_weights_per_treasure": {t: (min(v), max(v), len(v)) for t, v in sorted(reached.items())},
        "seconds": round(time.perf_counter() - t0, 1),
    }


TASKS = {
    "coinrun-xcs": (coinrun_xcs_seed, COINRUN_LEVELS, COINRUN_XCS_PROBLEMS, COINRUN_XCS_TARGET),
    "coinrun-moxcs": (coinrun_moxcs_seed, COINRUN_LEVELS, COINRUN_MOXCS_PROBLEMS, COINRUN_MOXCS_TARGET),
    "mountaincar-moxcs": (mountaincar_moxcs_seed, ("MountainCar",), MC_PROBLEMS, MC_TARGET_SEEDS / 10),
    "mountaincar-xcs": (mountaincar_xcs_seed, ("MountainCar",), MC_PROBLEMS, MC_XCS_TARGET_STEPS),
    "mountaincar-q": (mountaincar_q_seed, ("MountainCar",), MC_PROBLEMS, MC_XCS_TARGET_STEPS),
    "dst-moxcs": (dst_moxcs_seed, DST_LEVELS, DST_PROBLEMS, 1.0),
}


def _call(args: tuple) -> dict:
    fn, *rest = args
    return fn(*rest)


def _problems(default: int | dict[str, int], level: str) -> int:
    """A task's problem count: one for every level, or one per level."""
    return default[level] if isinstance(default, dict) else default


def run_task(
    task: str,
    seeds: int = 5,
    overrides: dict[str, Any] | None = None,
    problems: int | None = None,
    tests: int = 10,
    workers: int = 1,
    levels: tuple[str, ...] | None = None,
    first_seed: int = 0,
) -> dict[str, dict]:
    """Run every (level, seed) of ``task`` for the seeds ``first_seed .. first_seed + seeds - 1``;
    return per level the seed results and the share solved."""
    fn, all_levels, default_problems, target = TASKS[task]
    jobs = [
        (fn, level, seed, overrides or {}, problems or _problems(default_problems, level), tests)
        for level in (levels or all_levels)
        for seed in range(first_seed, first_seed + seeds)
    ]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            results = list(pool.map(_call, jobs))
    else:
        results = [_call(j) for j in jobs]
    out: dict[str, dict] = {}
    for r in results:
        level = out.setdefault(r["level"], {"seeds": [], "target": target})
        level["seeds"].append(r)
    for level in out.values():
        solved = sum(r["solved"] for r in level["seeds"])
        tests_total = sum(r["tests"] for r in level["seeds"])
        level["share"] = solved / tests_total if tests_total else 0.0
        level["met"] = level["share"] >= target
        if "median_steps" in level["seeds"][0]:  # a steps task: the target is on the median over seeds
            level["median_steps"] = float(np.median([r["median_steps"] for r in level["seeds"]]))
            level["met"] = level["median_steps"] <= target
    return out


def _parse_set(items: list[str]) -> dict[str, Any]:
    out = {}
    for item in items:
        key, value = item.split("=", 1)
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            out[key] = value
    return out


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("task", choices=sorted(TASKS))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument(
        "--first-seed", type=int, default=0, help="seeds first-seed .. first-seed + seeds - 1"
    )
    parser.add_argument("--problems", type=int, default=None)
    parser.add_argument("--tests", type=int, default=10)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--level", action="append", default=None)
    parser.add_argument("--set", action="append", default=[], help="config override, e.g. theta_ga=25")
    args = parser.parse_args()
    overrides = _parse_set(args.set)
    t0 = time.perf_counter()
    out = run_task(
        args.task, args.seeds, overrides, args.problems, args.tests, args.workers, args.level, args.first_seed
    )
    print(f"{args.task} overrides={overrides} problems={args.problems or TASKS[args.task][2]}")
    for name, level in out.items():
        for r in level["seeds"]:
            print(" ", {k: v for k, v in r.items() if k != "level"})
        verdict = "met" if level["met"] else "NOT met"
        if "median_steps" in level:
            print(
                f"{name}: median steps-to-goal {level['median_steps']:.1f} (target <= {level['target']}): {verdict}"
            )
        else:
            print(
                f"{name}: solved share {100 * level['share']:.1f} % (target >= {100 * level['target']:.0f} %): {verdict}"
            )
    print(f"wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
