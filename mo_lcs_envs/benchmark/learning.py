"""One seed of an experiment: the env it learns in (its steps counted), learning from checkpoint to
checkpoint, and the evaluation protocol's scores of each snapshot (:mod:`mo_lcs_envs.evaluation`)."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mo_lcs_envs.benchmark import agents_registry
from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.benchmark.store import RESULTS_VERSION, UNSTORED
from mo_lcs_envs.benchmark.threads import DEFAULT_THREADS, pin_torch
from mo_lcs_envs.evaluation.protocol import check_weights, evaluate, in_agent


class StepCounter(gym.Wrapper):
    """Counts the env steps an agent takes while learning, whatever the agent reports."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.steps = 0
        self.episodes = 0

    def step(self, action):
        result = self.env.step(action)
        self.steps += 1
        if result[2] or result[3]:
            self.episodes += 1
        return result


def make_learning_env(experiment: Experiment) -> tuple[gym.Env, dict[str, Any]]:
    """The env the agent learns in and the agent's own config: ``agent_config["scalarise_weights"]``
    (required by agents that learn scalar rewards, such as XCS) wraps the env in MO-Gymnasium's
    ``LinearReward``."""
    env = experiment.make_env()
    config = dict(experiment.agent_config)
    weights = config.pop("scalarise_weights", None)
    vector = getattr(env.unwrapped, "reward_dim", 1) > 1
    if vector and (weights is not None or agents_registry.needs_scalar_reward(experiment.agent)):
        from mo_gymnasium.wrappers import LinearReward  # pyright: ignore[reportPrivateImportUsage]

        if weights is None:
            raise ValueError(
                f"agent {experiment.agent!r} learns a scalar reward: give agent_config['scalarise_weights'] "
                "(on the command line: --config '{\"scalarise_weights\": [0.5, 0.5]}') "
                f"for the {env.unwrapped.reward_dim} objectives of {experiment.env_id}"
            )
        env = LinearReward(env, weight=np.asarray(weights, dtype=np.float32))
    return StepCounter(env), config


def check_eval_env(experiment: Experiment, env: gym.Env, eval_env: gym.Env) -> None:
    """An agent learned in ``env`` must be able to act in ``eval_env``: the same observation and action
    spaces and reward dimension, else a ``ValueError`` naming what differs. Checked once before any seed
    learns: otherwise a learner fails at its first evaluation, after seed 0 has learned, and an agent
    that ignores its observations (``random``) is scored on the other env without a word."""
    if experiment.eval_env_id is None:
        return
    differences = [
        f"{what} {ours} in {experiment.env_id}, {theirs} in {experiment.eval_env_id}"
        for what, ours, theirs in (
            ("observation space", env.observation_space, eval_env.observation_space),
            ("action space", env.action_space, eval_env.action_space),
            (
                "reward dimension",
                getattr(env.unwrapped, "reward_dim", 1),
                getattr(eval_env.unwrapped, "reward_dim", 1),
            ),
        )
        if ours != theirs
    ]
    if differences:
        # one line, however a space prints its bounds
        differences = [" ".join(d.split()) for d in differences]
        raise ValueError(
            f"cannot score on the eval env {experiment.eval_env_id} an agent that learns in "
            f"{experiment.env_id}: {'; '.join(differences)}"
        )


def check_experiment(experiment: Experiment) -> None:
    """Everything a seed needs, checked before any seed learns or anything is written: the agent can be
    built, the env ids exist, the env takes its kwargs and wrappers, the weights fit its objectives, the
    eval env fits what the agent learns in, and the agent takes its config (it is built once). A
    ``ValueError`` (``UnknownAgent``) naming the problem otherwise."""
    agents_registry.check_agent(experiment.agent)
    for env_id in (experiment.env_id, experiment.eval_env_id):
        if env_id is not None and env_id not in gym.registry:
            raise ValueError(f"unknown env id {env_id!r}; `mo-lcs list` shows the registered ids")
    try:
        probe = experiment.make_env(evaluation=True)
    except TypeError as error:  # an unknown env keyword or a wrapper that does not fit: the error names it
        raise ValueError(
            f"cannot make {experiment.eval_env_id or experiment.env_id} with env_kwargs="
            f"{dict(experiment.env_kwargs)} and wrappers={list(experiment.wrappers)}: {error}"
        ) from None
    if experiment.weights is not None:
        check_weights(experiment.weights, getattr(probe.unwrapped, "reward_dim", 1))
    learning_env, config = make_learning_env(experiment)
    check_eval_env(experiment, learning_env, probe)
    probe.close()
    agent = agents_registry.make_agent(experiment.agent, learning_env, experiment.seeds[0], config)
    if callable(getattr(agent, "close", None)):
        agent.close()
    learning_env.close()


def learn_until(agent: Any, env: StepCounter, experiment: Experiment, checkpoint: int, done: int) -> None:
    """Train ``agent`` in ``env`` from ``done`` to ``checkpoint`` (problems or steps, by the budget).

    A step budget goes to ``learn(env, n_steps=n)`` when the agent takes one (the steps still missing,
    so an earlier overshoot is made up); an agent that counts problems only learns one problem at a
    time until ``env`` has counted the steps, passing the checkpoint by less than one episode (the
    curve records the steps it took). An error raised inside ``learn`` is marked as the agent's
    (:func:`mo_lcs_envs.evaluation.protocol.raised_in_agent`)."""
    if experiment.steps is None:
        _learn(agent, env, checkpoint - done)
        return
    if agents_registry.learns_steps(agent):
        if checkpoint > env.steps:
            _learn(agent, env, n_steps=checkpoint - env.steps)
        return
    while env.steps < checkpoint:
        before = env.steps
        _learn(agent, env, 1)
        if env.steps == before:
            raise ValueError(
                f"agent {experiment.agent!r}: learn(env, 1) took no env step, so a step budget cannot be "
                "met (give it a problem budget, or a learn(env, n_problems, *, n_steps) that takes one)"
            )


def _learn(agent: Any, env: gym.Env, *args: Any, **kwargs: Any) -> None:
    with in_agent("learn(env, ...)"):
        agent.learn(env, *args, **kwargs)


def run_seed(
    experiment_data: Mapping[str, Any],
    seed: int,
    media_dir: str | None = None,
    report: Callable[[str, int], None] | None = None,
    threads: int | None = DEFAULT_THREADS,
    keep: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Learn and evaluate one seed; returns the seed's results.

    ``report(kind, n)`` is told of progress: ``("learn", problems or steps)`` and ``("eval", 1)``.
    ``keep(result)`` is called with the result as soon as its numbers are complete, before the media
    are drawn (:func:`mo_lcs_envs.benchmark.store.write_result` stores it: nothing after can cost it);
    if it cannot (an ``OSError``), the result is returned at once, its ``UNSTORED`` field saying why.
    ``media_dir``: also record the policy map and write the rollout video there (done for one seed).
    ``threads``: torch's thread count while the seed runs (:mod:`mo_lcs_envs.benchmark.threads`;
    ``None`` leaves it). An agent's ``close()``, if it has one, is called at the end.
    """
    experiment = Experiment.from_dict(experiment_data)
    env, config = make_learning_env(experiment)
    eval_env = experiment.make_env(evaluation=True)
    reward_dim = getattr(eval_env.unwrapped, "reward_dim", 1)
    weights = check_weights(experiment.weights, reward_dim)  # a scalar env: its one weight [[1.0]]
    agent = agents_registry.make_agent(experiment.agent, env, seed, config)
    restore_threads = pin_torch(threads)  # after the agent is built: it imports torch, if it uses it
    try:
        result = _learn_and_score(experiment, seed, agent, env, eval_env, weights, report)
        if keep is not None:
            try:
                keep(result)
            except OSError as error:  # a full disk: the caller keeps it when there is room; no media then
                return {**result, UNSTORED: error.strerror or str(error)}
        if media_dir is not None:
            from mo_lcs_envs.benchmark import media

            result.update(media.draw(agent, experiment, eval_env, weights, Path(media_dir)))
        return result
    finally:
        restore_threads()
        if callable(getattr(agent, "close", None)):
            agent.close()


def _learn_and_score(
    experiment: Experiment,
    seed: int,
    agent: Any,
    env: StepCounter,
    eval_env: gym.Env,
    weights: np.ndarray,
    report: Callable[[str, int], None] | None,
) -> dict[str, Any]:
    env.reset(seed=seed)
    can_learn = agents_registry.learns(agent) and experiment.budget > 0
    curve = []
    learned = 0
    learn_seconds = eval_seconds = 0.0
    for checkpoint in experiment.checkpoints:
        if checkpoint > learned and can_learn:
            start = time.perf_counter()
            learn_until(agent, env, experiment, checkpoint, learned)
            learn_seconds += time.perf_counter() - start
            if report:
                report("learn", checkpoint - learned)
        learned = checkpoint
        start = time.perf_counter()
        # an agent's own set from every open cell at the final snapshot, from the start cell before
        last = checkpoint == experiment.checkpoints[-1]
        metrics = evaluate(agent, eval_env, weights, experiment.gamma, set_every_cell=last)
        eval_seconds += time.perf_counter() - start
        if report:
            report("eval", 1)
        row = {experiment.checkpoint_key: checkpoint, "env_steps": env.steps, "episodes": env.episodes}
        curve.append({**row, **metrics})
    return {
        "version": RESULTS_VERSION,
        "fingerprint": experiment.fingerprint(),
        "seed": seed,
        "complete": True,
        "learned": can_learn,
        "curve": curve,
        "learn_seconds": learn_seconds,
        "eval_seconds": eval_seconds,
    }
