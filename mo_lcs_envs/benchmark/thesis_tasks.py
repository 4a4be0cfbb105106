"""The targets of the thesis' experiments, and the project's acceptance checks on them.

:data:`TARGETS` holds, for an experiment of :mod:`mo_lcs_envs.benchmark.thesis`, the thesis' figure as
a :class:`~mo_lcs_envs.benchmark.targets.Target` its verdict is computed from (the results page,
``docs/results.md``); an experiment without one has no thesis figure to compare with (its curves are
only drawn, or the figure is not comparable). :data:`CHECKS` holds the project's acceptance checks,
which the slow tests assert; :data:`CHECK_EXPERIMENTS` the experiments that exist for a check alone
(the agent settings of the MOXCS chapters' extensions on Deep Sea Treasure, MOXCS's default settings on
the mazes, tabular Q-learning on Mountain Car's binary codes as the reference of XCS there).
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.targets import Measured, Target, measure

# ------------------------------------------------------------------------- the thesis' own figures
_FROM_THE_START = "%OP of the greedy episodes from the start cell, as the thesis tests it (§4.5.1)"
TARGETS: dict[str, Target] = {
    # §3.4, Figs 3.5-3.7: MO-XCS's %OP "fluctuates below 100 %" on every maze, for every combination
    **{
        f"ch3-maze{maze}-pareto-xcs-{selection}-{distance}": Target("op", "<", 1.0, better="higher")
        for maze in ("4", "5", "6")
        for selection in ("a1", "a2")
        for distance in ("single", "complete", "core", "jaccard")
    },
    # §4.4, Tables 4.1-4.3: %OP of the weight (0.1, 0.9), the second of the 11 evaluation weights
    **{
        f"ch4-maze{maze}-moxcs": Target("op_weight:1", ">=", 1.0, at=at)
        for maze, at in (("4", 400), ("5", 550), ("6", 550))
    },
    # §4.5.1-4.5.2: "in the testing process, each trail starts from the top left state": %OP from the
    # start cell (on DST the thesis adds that its trials "include many trails that only go from state
    # (1,1) to (1,2)")
    "ch4-dstc-moxcs": Target("op_start", ">=", 1.0, at=50, note=_FROM_THE_START),
    "ch4-dst-moxcs": Target("op_start", ">=", 1.0, at=50, note=_FROM_THE_START),
    "ch4-dst-pql": Target("op_start", ">=", 1.0, at=100, note=_FROM_THE_START),
    "ch4-dstc-xcs": Target("cardinality", "==", 1.0),
    "ch4-trifinal-moxcs": Target("cardinality", "==", 2.0, better="higher"),
    "ch4-multimaze-moxcs": Target(
        "op", ">=", 1.0, at=100, note="the thesis: after 80 problems; 100 is the first checkpoint after it"
    ),
    "ch4-multimaze-connection-moxcs": Target("op", "<", 1.0, better="higher"),
    # §6.5, Table 6.3: the best average steps to the goal over the learning curve; within 10 % of it is
    # taken as reproduced
    "ch6-mountaincar-xcs": Target("steps", "~", 244.0, at="best", over="mean", tolerance=0.1, better="lower"),
    "ch6-mountaincar-q-learning": Target(
        "steps", "~", 426.0, at="best", over="mean", tolerance=0.1, better="lower"
    ),
}


def _check(metric: str, op: str, value: float, **fields: Any) -> Target:
    return Target(metric, op, value, source="project", **fields)


def _interval_dst(level: str) -> Experiment:
    """Interval MOXCS on Deep Sea Treasure (the treasure values of thesis §4.5.2), one of three levels:
    ``linear`` and ``tchebycheff`` (that scalarisation, 21 weights, N = 30,000, gamma 0.9, covering
    spread s_0 = 2, 3000 problems) and ``accrued`` (Tchebycheff on the episode's return, 61 weights,
    N = 90,000, gamma 1, single-cell intervals s_0 = 0, 6000 problems). No exploit problems and
    p_explr = 0.5: with 1.0 the far treasures are rarely met from (0, 0). Scored undiscounted from every
    open cell for 101 evenly spaced weights and the agent's own (docs/agents/moxcs.md explains the
    spreads). Why s_0 = 0 for ``accrued``: no interval over two or more cells is accurate on DST, where
    two adjacent cells head for different treasures or lie a step apart on the way to the same one."""
    accrued = level == "accrued"
    n_weights = 61 if accrued else 21
    config: dict[str, Any] = {
        "n": 90_000 if accrued else 30_000,
        "n_weights": n_weights,
        "s_0": 0 if accrued else 2,
        "p_explore": 0.5,
        "explore_exploit": False,
        "scalarisation": "tchebycheff" if accrued else level,
    }
    if accrued:
        config.update(gamma=1.0, accrued=True)
    time_weights = np.unique(
        np.round(np.concatenate([np.linspace(0, 1, 101), np.linspace(0, 1, n_weights)]), 12)
    )
    return Experiment(
        env_id="MODeepSeaTreasure-v0",
        agent="mo_lcs_envs.benchmark.thesis_tasks:AccruedMOXCS" if accrued else "moxcs",
        agent_config=config,
        problems=6000 if accrued else 3000,
        eval_every=6000 if accrued else 3000,  # the start and the end: a snapshot scores 100+ weights
        gamma=1.0,  # the treasures are told apart by their undiscounted value
        weights=tuple((float(w), float(1 - w)) for w in time_weights),
        seeds=tuple(range(10)),
        name=f"check-dst-{level}-moxcs",
        cite="thesis §4.5.2 (Deep Sea Treasure, integer inputs), with the Tchebycheff and accrued-return "
        "extensions of docs/agents/moxcs.md",
    )


def _maze_default(maze: str, problems: int) -> Experiment:
    return Experiment(
        env_id=f"MOMaze{maze}-v0",
        agent="moxcs",
        problems=problems,
        eval_every=50,
        gamma=0.9,
        seeds=tuple(range(10)),
        name=f"check-maze{maze}-moxcs",
        cite=f"thesis §4.4 (MOXCS on Maze{maze}), MOXCS's default settings",
    )


CHECK_EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        *(_interval_dst(level) for level in ("linear", "tchebycheff", "accrued")),
        _maze_default("4", 600),
        _maze_default("5", 400),
        _maze_default("6", 400),
        Experiment(
            env_id="MOMountainCarZeroThrottle-v0",
            agent="q-learning",
            # greedy from an optimistic 0 (the true values are below -50): exploring comes from the start
            agent_config={
                "scalarise_weights": (1.0, 0.0),
                "alpha": 0.1,
                "gamma": 0.99,
                "epsilon": 0.0,
                "q_init": 0.0,
            },
            problems=200,
            eval_every=5,
            gamma=0.99,
            weights=((1.0, 0.0),),
            wrappers=("DiscretizeObservation", "BinaryObservation"),
            seeds=tuple(range(10)),
            name="check-mountaincar-q-learning-binary",
            cite="thesis §6.5 (tabular Q-learning on XCS's 10-bit codes: what one-step TD reaches there)",
        ),
    )
}

# ------------------------------------------------------------------- the project's acceptance checks
CHECKS: dict[str, tuple[Target, ...]] = {
    # thesis §5.4: after 100 problems the greedy episode collects the coin in <= 7 decisions
    "ch5-coinrun-env1-xcs": (_check("coin_within:7", ">=", 0.95, at=100, over="mean"),),
    "ch5-coinrun-env5-xcs": (_check("coin_within:7", ">=", 0.95, at=100, over="mean"),),
    # thesis §5.6.2: after 500 problems each weight reaches the coin its front point stands for
    "ch5-stepvsreward-env1-moxcs": (_check("coin_of_front", ">=", 0.98, at=500, over="mean"),),
    "ch5-stepvsreward-env5-moxcs": (_check("coin_of_front", ">=", 0.98, at=500, over="mean"),),
    # thesis §6.6: 8 of 10 seeds reach the goal for all three weights, zero throttle ordered by weight
    "ch6-mountaincar-moxcs": (_check("goal_all_ordered", ">=", 0.8, over="mean"),),
    "ch6-mountaincar-xcs": (_check("steps", "<=", 160.0),),
    "check-dst-accrued-moxcs": (_check("treasures", ">=", 10.0, over="min"),),
    "check-dst-linear-moxcs": (_check("treasures", ">=", 10.0, over="min"),),
    "check-dst-tchebycheff-moxcs": (_check("treasures", ">=", 10.0, over="min"),),
    "check-maze4-moxcs": (
        _check("op_weight:1", ">=", 1.0, at=300),
        _check("op", ">=", 0.98, at=300),
        _check("thv_ratio", ">=", 0.99, at=600),
    ),
    **{
        f"check-maze{maze}-moxcs": (
            _check("op_weight:1", ">=", 1.0, at=400),
            _check("op", ">=", 0.98, at=400),
        )
        for maze in ("5", "6")
    },
}


def run_checks(
    name: str,
    out: str | Path,
    *,
    seeds: int | None = None,
    problems: int | None = None,
    workers: int | None = None,
    agent_config: dict[str, Any] | None = None,
    **fields: Any,
) -> tuple[Experiment, list[dict[str, Any]], list[tuple[Target, Measured]]]:
    """Run experiment ``name`` into ``out`` (``seeds`` seeds, ``problems`` problems, its agent
    config updated with ``agent_config`` and its other ``fields`` replaced) and measure the project's
    checks on it: ``(the experiment run, its seed results, [(check, measured)])``, what the slow tests
    assert."""
    from mo_lcs_envs.benchmark import runner
    from mo_lcs_envs.benchmark.results import reduced, stored
    from mo_lcs_envs.benchmark.thesis import EXPERIMENTS

    data = reduced(EXPERIMENTS[name], seeds, problems).to_dict()
    if problems is not None and data["problems"] is not None and problems > data["problems"]:
        data["problems"] = problems  # a longer run than the experiment's own: its eval_every kept
    data["agent_config"] = {**data["agent_config"], **(agent_config or {})}
    experiment = Experiment.from_dict({**data, **fields})
    runner.run(experiment, out, workers=workers, progress=False, plots=False, log=lambda _: None)
    _, results = stored(Path(out))
    return (
        experiment,
        results,
        [(check, measure(check, experiment, results)) for check in CHECKS.get(name, ())],
    )


# ------------------------------------------------------------- an agent scored on its episode's return
class AccruedMOXCS:
    """:class:`agents.MOXCS` with ``accrued=True``, scored as it learns: each greedy action is chosen
    for the whole episode's return, the return collected so far included (``act(obs, w, accrued=,
    discount=)``). The evaluation protocol hands ``act`` the observation and the weight alone, so this
    agent replays each episode on its own copy of the env, which must be deterministic and tell its
    cells apart by their observations (Deep Sea Treasure): an observation it did not predict, or one
    after its copy ended an episode, starts a new episode there. Learning is MOXCS's own."""

    def __init__(self, agent: Any, env: gym.Env) -> None:
        self.agent = agent
        self.config = agent.config
        self._env = copy.deepcopy(env.unwrapped)
        self._cells = {}
        for cell in self._env.open_cells:
            obs, _ = self._env.reset(options={"start": cell})
            self._cells[np.asarray(obs).tobytes()] = cell
        self._expected: bytes | None = None
        self._accrued = np.zeros(self._env.reward_dim)
        self._discount = 1.0
        self._steps = 0
        spec = env.spec
        self._limit = (
            spec.max_episode_steps if spec and spec.max_episode_steps else self._env.max_episode_steps
        )

    @classmethod
    def from_env(cls, env: gym.Env, seed: int = 0, **config: Any) -> AccruedMOXCS:
        from agents import MOXCS, MOXCSConfig
        from mo_lcs_envs.benchmark.construction import baseline_config

        settings = baseline_config(MOXCSConfig, {**config, "accrued": True})
        reward_dim = getattr(env.unwrapped, "reward_dim", 2)
        agent = MOXCS(
            env.observation_space, env.action_space, reward_dim=reward_dim, config=settings, seed=seed
        )
        return cls(agent, env)

    def learn(self, env: gym.Env, n_problems: int, **kwargs: Any) -> Any:
        return self.agent.learn(env, n_problems, **kwargs)

    def predict_front(self, obs: Any) -> np.ndarray:
        return self.agent.predict_front(obs)

    def act(self, obs: Any, weights: Any = None) -> int:
        key = np.asarray(obs).tobytes()
        if key != self._expected:
            cell = self._cells.get(key)
            if cell is not None:
                self._env.reset(options={"start": cell})
            self._accrued[:] = 0.0
            self._discount = 1.0
            self._steps = 0
        action = self.agent.act(obs, weights, accrued=self._accrued.copy(), discount=self._discount)
        after, reward, terminated, truncated, _ = self._env.step(action)
        self._steps += 1
        self._accrued += self._discount * np.asarray(reward, dtype=np.float64)
        self._discount *= self.config.gamma
        ended = terminated or truncated or self._steps >= self._limit
        self._expected = None if ended else np.asarray(after).tobytes()
        return action
