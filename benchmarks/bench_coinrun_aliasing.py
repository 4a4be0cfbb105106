"""The aliasing census of the CoinRun ids, the search that chose ``neighbors_markov``'s bits, and what
aliasing costs one-step TD.

    python benchmarks/bench_coinrun_aliasing.py                              # parts 1 and 3 (under a minute)
    python benchmarks/bench_coinrun_aliasing.py --part encodings --ids all   # part 2 (about 8 minutes)
    python benchmarks/bench_coinrun_aliasing.py --part census --ids all      # part 1 for every id

1. **Census** (``env.unwrapped.aliasing()``, default settings, ``docs/coinrun.md``) of ``--ids`` (default
   ``CoinRun-Env1-v0`` and ``-Env5-v0``) for ``neighbors`` and ``neighbors_markov``: decision states
   within the horizon, distinct observations, observations in conflict (on actions, on values), those
   shown on an optimal route, those whose states on or next to the routes need different actions, and
   the optimal routes a policy of one action per observation can follow.
2. **Encodings**: for every candidate set of extra bits (the box corner's offset inside its cell along
   x in 1, 2, 4 or 8 parts and along y in 1, 2 or 4, the signs of ``vx`` and ``vy`` in none, one or two
   bits, and in levels whose coins do not all end the episode the coins collected as nothing, a count or
   one bit per coin), the ids whose states on or next to the optimal routes still share an observation
   but need different actions, fewest bits first, up to the fewest that leave none: ``neighbors_markov``
   uses those (x in eighths and ``vy > 0``, with the count of coins).
3. **Tabular Q-learning** (``agents.QLearning``: gamma 0.9, alpha 0.2, epsilon 0.3 falling linearly to
   0.05 over the first 12,000 decisions, ``Q_0`` 20) on ``CoinRun-Env1-v0`` with each of the two
   observations: 600 problems, 5 seeds, and after every 100 problems one greedy episode from the
   start, whose decisions to the coin are printed ("-": no coin within the 100-decision limit). For
   reference, the same on the engine's whole state (``bench_coinrun_routes.ExactState``), which no
   aliasing touches.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import gymnasium as gym
from bench_coinrun_routes import ExactState

import mo_lcs_envs
from agents import QLearning, QLearningConfig
from mo_lcs_envs.envs.coinrun import census
from mo_lcs_envs.evaluation import default_weights

MODES = ("neighbors", "neighbors_markov")
EXACT = "engine state"
Q_CONFIG = QLearningConfig(
    alpha=0.2, gamma=0.9, epsilon=0.3, epsilon_final=0.05, epsilon_decay_steps=12_000, q_init=20.0
)
PROBLEMS, TEST_EVERY = 600, 100
GAMMA = 0.9


# ----------------------------------------------------------------------------------------- part 1
def census_rows(env_id: str) -> list[str]:
    env = gym.make(env_id).unwrapped
    lines = []
    for mode in MODES:
        t0 = time.perf_counter()
        a = env.aliasing(GAMMA, obs_mode=mode)
        on_route = ", ".join(f"`{c.neighbors}`" for c in a.route_conflicts) or "none"
        lines.append(
            f"{env_id} {mode}: horizon {a.horizon}, {a.states:,} states ({a.unsettled:,} unsettled), "
            f"{a.observations:,} observations, {len(a.conflicts)} in conflict ({len(a.action_conflicts)} on "
            f"actions, {len(a.value_conflicts)} on values), {len(a.route_conflicts)} on a route ({on_route}); "
            f"near the routes: {a.near_route_states} states, {a.near_route_unsettled} unsettled, "
            f"{len(a.near_route_action_conflicts)} observations needing two actions; routes "
            f"{len(a.memoryless_routes())} memoryless of {len(a.routes)} ({time.perf_counter() - t0:.0f} s)"
        )
    return lines


# ----------------------------------------------------------------------------------------- part 2
Feature = Callable[[dict[str, Any]], Any]
SIGNS: dict[str, tuple[int, Callable[[float], int]]] = {
    "": (0, lambda v: 0),
    ">0": (1, lambda v: int(v > 0)),
    "<0": (1, lambda v: int(v < 0)),
    " sign": (2, lambda v: (v > 0) - (v < 0)),
}


def _part(value: float, bits: int) -> int:
    """The part, of ``2**bits`` equal ones, of its cell that ``value`` lies in."""
    return int((value - math.floor(value)) * (1 << bits))


def motion_candidates() -> list[tuple[str, int, Feature]]:
    """``(name, bits, feature)`` of each quantisation of the offset and velocity, fewest bits first."""
    out = []
    for kx, ky, (vx, (bx, fx)), (vy, (by, fy)) in itertools.product(
        range(4), range(3), SIGNS.items(), SIGNS.items()
    ):
        parts = [f"x/{1 << kx}" if kx else "", f"y/{1 << ky}" if ky else "", f"vx{vx}" if vx else "",
                 f"vy{vy}" if vy else ""]  # fmt: skip
        feature = lambda s, kx=kx, ky=ky, fx=fx, fy=fy: (  # noqa: E731
            _part(s["x"], kx),
            _part(s["y"], ky),
            fx(s["vx"]),
            fy(s["vy"]),
        )
        out.append((", ".join(p for p in parts if p) or "nothing", kx + ky + bx + by, feature))
    return sorted(out, key=lambda c: c[1])


#: How the optional coins collected are read where a level has any: ``(name, bits for n coins, feature)``.
COIN_CANDIDATES: list[tuple[str, Callable[[int], int], Feature]] = [
    ("nothing", lambda n: 0, lambda s: 0),
    ("count", lambda n: n.bit_length(), lambda s: len(s["coins"])),
    ("one bit per coin", lambda n: n, lambda s: s["coins"]),
]


def near_route_records(env_id: str) -> tuple[int, list[dict[str, Any]]]:
    """``(optional coins, records)``: the states on or next to the optimal routes of each weight (the
    census' default search), with what the candidates read (the env's engine is moved to each state)."""
    env = gym.make(env_id).unwrapped
    weights = default_weights(env.reward_dim)
    graph = census.explore(
        env.dynamics, env.task, env.start, weights, GAMMA, census.default_horizon(env, GAMMA)
    )
    engine = env.engine
    optional = [c for c in env.coin_cells if env.goal is not None and c != env.goal]
    settled = graph.settled
    records = []
    for w in range(len(weights)):
        for node in graph.near(graph.route_states(w)):
            engine.set_state(graph.states[node])
            x, y = engine.corner()
            records.append({
                "w": w, "neighbors": env.neighbors(), "x": x, "y": y, "vx": engine.vx, "vy": engine.vy,
                "coins": tuple(c for c in optional if not engine.coin_present(*c)),
                "possible": int(graph.possible[node, w]), "settled": bool(settled[node, w]),
            })  # fmt: skip
    return len(optional), records


def conflicts(records: Sequence[dict[str, Any]], feature: Feature) -> int:
    """The observations (per weight) of states on or next to the routes that need different actions."""
    groups: dict[tuple, set[int]] = {}
    for r in records:
        groups.setdefault((r["w"], r["neighbors"], feature(r)), set()).add(r["possible"])
    return sum(any(a & b == 0 for a in masks for b in masks) for masks in groups.values())


def encodings(ids: Sequence[str]) -> None:
    """Print the candidates by bits with the ids still in conflict, until the fewest bits that leave none."""
    found = {env_id: near_route_records(env_id) for env_id in ids}
    for env_id, (optional, records) in found.items():
        unsettled = sum(not r["settled"] for r in records)
        print(f"{env_id}: {len(records)} (weight, state) pairs on or next to the routes, {unsettled} unsettled"
              + (f"; {optional} coins that do not end the episode" if optional else ""))  # fmt: skip
    coins = COIN_CANDIDATES if any(optional for optional, _ in found.values()) else COIN_CANDIDATES[:1]
    enough = None
    for name, bits, motion in motion_candidates():
        if enough is not None and bits > enough:
            break
        for coin_name, coin_bits, coin in coins:
            left = {}
            for env_id, (optional, records) in found.items():
                read = (lambda s, m=motion, c=coin: (m(s), c(s))) if optional else motion
                if n := conflicts(records, read):
                    left[env_id] = n
            where = {o: coin_bits(o) for o, _ in found.values() if o}
            coin_text = (
                f" + coins as {coin_name} ({', '.join(f'{b} bits for {o}' for o, b in where.items())})"
            )
            print(f"{bits} bits: {name}{coin_text if where else ''}: "
                  + (f"still in conflict {left}" if left else "none in conflict"))  # fmt: skip
            if not left and enough is None:
                enough = bits


# ----------------------------------------------------------------------------------------- part 3
def greedy_decisions(env: gym.Env, agent: QLearning) -> int | None:
    obs, info = env.reset(seed=0)
    for n in range(1, env.spec.max_episode_steps + 1):
        obs, _r, terminated, truncated, info = env.step(agent.act(obs))
        if terminated or truncated:
            return n if info["coins_collected"] else None
    return None


def q_learning_seed(args: tuple[str, int]) -> tuple[str, int, list[int | None]]:
    mode, seed = args
    # tested greedily in the env it learns in (a deterministic level: the test episode starts afresh)
    if mode == EXACT:  # the reference: the engine's whole state, numbered (bench_coinrun_routes.py)
        env: gym.Env = ExactState(gym.make("CoinRun-Env1-v0"))
    else:
        env = gym.make("CoinRun-Env1-v0", obs_mode=mode)
    agent = QLearning(env.observation_space, env.action_space, config=Q_CONFIG, seed=seed)
    curve = []
    for _ in range(PROBLEMS // TEST_EVERY):
        agent.learn(env, TEST_EVERY)
        curve.append(greedy_decisions(env, agent))
    return mode, seed, curve


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--part", choices=("census", "encodings", "q-learning"), action="append")
    parser.add_argument("--ids", nargs="+", default=["CoinRun-Env1-v0", "CoinRun-Env5-v0"])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    parts = args.part or ["census", "q-learning"]
    ids = [i for i in mo_lcs_envs.ENV_IDS if "CoinRun" in i] if args.ids == ["all"] else args.ids
    t0 = time.perf_counter()
    if "census" in parts:
        for env_id in ids:
            for line in census_rows(env_id):
                print(line, flush=True)
    if "encodings" in parts:
        encodings(ids)
    if "q-learning" in parts:
        jobs = [(mode, seed) for mode in (*MODES, EXACT) for seed in range(args.seeds)]
        with ProcessPoolExecutor(args.workers) as pool:
            results = list(pool.map(q_learning_seed, jobs))
        for mode in (*MODES, EXACT):
            print(f"Q-learning on CoinRun-Env1-v0, obs_mode={mode!r}: greedy decisions to the coin after "
                  + ", ".join(str(k * TEST_EVERY) for k in range(1, PROBLEMS // TEST_EVERY + 1)) + " problems")  # fmt: skip
            for m, seed, curve in results:
                if m == mode:
                    print(f"  seed {seed}: " + " ".join("-" if n is None else str(n) for n in curve))
            final = [curve[-1] for m, _s, curve in results if m == mode]
            print(f"  after {PROBLEMS}: " + ", ".join("-" if n is None else str(n) for n in final))
    print(f"wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
