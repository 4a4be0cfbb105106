"""How narrow CoinRun's shortest routes are: the yardstick for the "<= 7 decisions" targets of
``bench_lcs_tasks.py``.

    python benchmarks/bench_coinrun_routes.py                  # both parts, 10 seeds
    python benchmarks/bench_coinrun_routes.py --seeds 5 --problems 100

Prints, for ``CoinRun-Env1-v0`` and ``-Env5-v0`` (default ``sub_actions``, 2018 physics):

1. **Routes**: how many of the ``7**d`` decision sequences of length ``d`` end on the coin, for each
   ``d`` up to one past the shortest. Sequences are counted on the decision graph (states merged on
   the exact float32 engine state, path counts added), so the count is exact.
2. **Tabular Q-learning on the exact engine state**: ``agents.QLearning`` (settings mirroring
   ``XCSConfig.thesis_coinrun()``: ``epsilon`` 0.5, ``alpha`` 0.2, ``gamma`` 0.9, ``Q_0`` 20) whose
   observation is the engine's full state (position, velocity, spring, crate flag, coins left), not
   the 24-bit ``neighbors`` code an LCS sees. This is a Markov observation, so aliasing plays no part:
   what it misses after ``--problems`` problems, one-step TD on this level misses for want of
   exploration alone. One greedy episode per seed; the share solved in <= 7 decisions is printed.
   Runs after 100 and 1000 problems by default.
3. **XCS on the exact engine state**: ``agents.XCS`` (the §5.4.1 preset of the level, ``XCSConfig.thesis_coinrun()``
   or ``thesis_coinrun_env5()``, with ``P_# = 0``,
   so tabular: the bits of a state number carry no meaning to generalise over) on the number of part 2's
   state as a 16-bit code. Same protocol.
4. **XCS with the hidden state spelled out**: ``agents.XCS`` (the level's §5.4.1 preset) on the
   ``neighbors`` code plus 10 bits of what it hides (the signs of ``vx`` and ``vy``, the quarter of the
   cell the agent's position falls in along each axis, spring charged, supported). If aliasing were
   all that kept XCS from 7 decisions, these bits would close the gap. Same protocol.
5. With ``--moxcs``: ``agents.MOXCS`` (the level's §5.6.2 preset, ``P_#`` 0, ``p_i=(60, -1)``) on
   the exact state of ``MOCoinRunStepVsReward-Env1/5-v0`` for 500 problems, scored as the
   ``coinrun-moxcs`` task of ``bench_lcs_tasks.py`` scores it (the share of the 11 weights' greedy
   episodes that reach the coin best for the weight).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import gymnasium as gym
import numpy as np
from bench_lcs_tasks import (  # the same presets and greedy scoring as its tasks
    MOXCS_PRESETS,
    XCS_PRESETS,
    coin_decisions,
    score_coins,
)

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, QLearning, QLearningConfig
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.search import decide

LEVELS = ("Env1", "Env5")
MAX_DECISIONS = 7
LEARNERS = {
    "q-exact": "Q-learning on the exact state",
    "xcs-exact": "XCS (P_# 0) on the exact state",
    "xcs-hidden": "XCS on neighbors + hidden-state bits",
}
Q_CONFIG = QLearningConfig(
    alpha=0.2, gamma=0.9, epsilon=0.5, epsilon_final=0.5, epsilon_decay_steps=0, q_init=20.0
)


def route_counts(level: str, extra: int = 1) -> list[tuple[int, int, int, int]]:
    """Per depth ``d`` up to the shortest + ``extra``: ``(d, coin sequences of length d, distinct engine
    states at depth d, distinct neighbors codes among all states up to depth d)``.

    Not ``env.search``: that keeps one shortest path per outcome and merges states across depths, while
    counting sequences needs every path, layer by layer (each decision run by ``search.decide``, as
    ``env.step`` runs it)."""
    u = gym.make(f"CoinRun-{level}-v0").unwrapped
    u.reset(seed=0)
    engine = u.engine
    layer = {engine.key(): (engine.get_state(), 1)}  # state key -> (state, paths reaching it)
    codes = {u.neighbors()}
    out, shortest, d = [], None, 0
    while shortest is None or d < shortest + extra:
        d += 1
        nxt: dict[tuple, tuple[tuple, int]] = {}
        wins = 0
        for state, paths in layer.values():
            for action in range(eng.N_ACTIONS):
                engine.set_state(state)
                collected, _ = decide(engine, action, u.sub_actions, sum(u.sub_actions))  # as env.step
                if engine.done:
                    wins += paths if collected and not engine.dead else 0
                    continue
                key = engine.key()
                seen = nxt.get(key)
                if seen is None:  # a new state: its code is new to this layer at most once
                    nxt[key] = (engine.get_state(), paths)
                    codes.add(u.neighbors())
                else:
                    nxt[key] = (seen[0], seen[1] + paths)
        out.append((d, wins, len(nxt), len(codes)))
        if wins and shortest is None:
            shortest = d
        layer = nxt
    return out


class ExactState(gym.ObservationWrapper):
    """The engine's full state, numbered at first sight, as a ``Discrete`` observation (diagnostic only)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = gym.spaces.Discrete(2**31 - 1)
        self._ids: dict[tuple, int] = {}

    def observation(self, observation: Any) -> int:
        return self._ids.setdefault(self.env.unwrapped.engine.key(), len(self._ids))


class HiddenBits(gym.ObservationWrapper):
    """The ``neighbors`` bits plus 10 bits of the state they hide (diagnostic only)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = gym.spaces.MultiBinary(env.observation_space.n + 10)

    def observation(self, observation: Any) -> np.ndarray:
        e = self.env.unwrapped.engine
        qx, qy = int(e.x % 1 * 4), int(e.y % 1 * 4)  # quarter within the cell (thesis §5.3.1, floored)
        bits = (
            e.vx > 0.05,
            e.vx < -0.05,
            e.vy > 0,
            e.vy < 0,
            qx & 1,
            qx >> 1,
            qy & 1,
            qy >> 1,
            e.spring > 0,
            e.supported,
        )
        return np.concatenate([observation, np.array(bits, dtype=observation.dtype)])


class StateCode(gym.ObservationWrapper):
    """:class:`ExactState`'s number as a 16-bit binary code, for XCS (diagnostic only)."""

    BITS = 16

    def __init__(self, env: gym.Env) -> None:
        super().__init__(ExactState(env))
        self.observation_space = gym.spaces.MultiBinary(self.BITS)

    def observation(self, observation: Any) -> np.ndarray:
        if observation >= 1 << self.BITS:
            raise ValueError(f"more than {1 << self.BITS} engine states seen: widen StateCode.BITS")
        return np.array([(observation >> k) & 1 for k in range(self.BITS)], dtype=np.int8)


def greedy_seed(args: tuple[str, str, int, int]) -> tuple[str, str, int, int, int | None]:
    """One seed of ``learner`` (a key of ``LEARNERS``): learn, then one greedy episode; its decisions."""
    learner, level, seed, problems = args
    if learner == "q-exact":
        env: gym.Env = ExactState(gym.make(f"CoinRun-{level}-v0"))
        agent: Any = QLearning(env.observation_space, env.action_space, config=Q_CONFIG, seed=seed)
    elif learner == "xcs-exact":
        env = StateCode(gym.make(f"CoinRun-{level}-v0"))
        agent = XCS(env.observation_space, env.action_space, XCS_PRESETS[level]().replace(p_hash=0.0), seed)
    else:
        env = HiddenBits(gym.make(f"CoinRun-{level}-v0"))
        agent = XCS(env.observation_space, env.action_space, XCS_PRESETS[level](), seed)
    agent.learn(env, problems)
    return learner, level, seed, problems, coin_decisions(env, agent, seed=10_000)


def moxcs_seed(args: tuple[str, int, int]) -> tuple[str, int, int]:
    """One seed of part 5: weights that reach their coin, weights counted."""
    level, seed, problems = args
    env = StateCode(gym.make(f"MOCoinRunStepVsReward-{level}-v0"))
    cfg = MOXCS_PRESETS[level]().replace(p_hash=0.0, p_i=(60.0, -1.0))
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=seed)
    agent.learn(env, problems)
    solved, counted, _rows = score_coins(env, agent, cfg.gamma)
    return level, solved, counted


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--problems", type=int, action="append", default=None)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--moxcs", action="store_true", help="also run part 5 (MOXCS on the exact state)")
    args = parser.parse_args()
    t0 = time.perf_counter()
    for level in LEVELS:
        for d, wins, states, codes in route_counts(level):
            print(
                f"{level} routes: {wins:,} of {7**d:,} sequences of {d} decisions end on the coin ({states:,} states; {codes} neighbors codes up to here)"
            )
    problems = args.problems or [100, 1000]
    jobs = [
        (who, level, seed, p)
        for who in LEARNERS
        for p in problems
        for level in LEVELS
        for seed in range(args.seeds)
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(greedy_seed, jobs))
    for who, name in LEARNERS.items():
        for p in problems:
            for level in LEVELS:
                got = [n for w, lv, _s, pp, n in results if (w, lv, pp) == (who, level, p)]
                ok = sum(n is not None and n <= MAX_DECISIONS for n in got)
                shown = ", ".join("-" if n is None else str(n) for n in got)
                print(f"{level} {name}, {p} problems: decisions {shown}; <= {MAX_DECISIONS}: {ok}/{len(got)}")
    if args.moxcs:
        with ProcessPoolExecutor(args.workers) as pool:
            got = list(
                pool.map(moxcs_seed, [(level, seed, 500) for level in LEVELS for seed in range(args.seeds)])
            )
        for level in LEVELS:
            solved = sum(s for lv, s, _c in got if lv == level)
            counted = sum(c for lv, _s, c in got if lv == level)
            print(
                f"{level} MOXCS on the exact state, 500 problems: {100 * solved / counted:.1f} % reach their coin"
            )
    print(f"wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
