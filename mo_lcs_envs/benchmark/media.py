"""What a person looks at after a run: the policy per cell and a rollout video of the learned agent."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mo_lcs_envs.benchmark.experiment import Experiment
from mo_lcs_envs.evaluation.protocol import start_cell, sync_time_limit

VIDEO_FPS = 4
VIDEO_WEIGHTS = 3  # the first, middle and last evaluation weight
VIDEO_MAX_FRAMES = 400  # per weight: long enough for any grid world, a CoinRun level or a car episode


def video_weights(weights: np.ndarray) -> np.ndarray:
    index = sorted({0, len(weights) // 2, len(weights) - 1})
    return weights[index[:VIDEO_WEIGHTS]]


def policy_map(agent: Any, env: gym.Env, weights: np.ndarray) -> dict[str, Any] | None:
    """The greedy action in every open cell for each evaluation weight (grid worlds only)."""
    base = env.unwrapped
    if not hasattr(base, "observation_of"):
        return None
    actions = [[int(agent.act(base.observation_of(cell), w)) for cell in base.open_cells] for w in weights]
    return {
        "cells": [list(c) for c in base.open_cells],
        "weights": weights.tolist(),
        "actions": actions,
        "action_names": list(getattr(base, "action_names", [])),
    }


def rollout_video(agent: Any, experiment: Experiment, weights: np.ndarray, out: Path) -> str | None:
    """Greedy episodes for a few weights, one after the other, written to ``out/rollout.gif``."""
    from mo_lcs_envs.rendering import save_gif

    env = sync_time_limit(experiment.make_env(evaluation=True, render_mode="rgb_array"))
    # the cell the start-state metrics and front.png use, at the experiment's gamma and time limit
    start = start_cell(env, gamma=experiment.gamma)
    frames = []
    for w in video_weights(weights):
        options = None if start is None else {"start": start}
        obs, _ = env.reset(seed=0, options=options)
        frames.append(env.render())
        for _ in range(VIDEO_MAX_FRAMES):
            obs, _, terminated, truncated, _ = env.step(agent.act(obs, w))
            frames.append(env.render())
            if terminated or truncated:
                break
        frames.extend([frames[-1]] * 2)  # a short pause between weights
    env.close()
    from mo_lcs_envs.rendering import mp4_available, save_mp4

    if mp4_available():  # an MP4 too when an encoder is installed (the `video` extra)
        try:
            save_mp4(frames, out / "rollout.mp4", fps=VIDEO_FPS)
        except OSError as error:  # a broken encoder must not cost the seed's finished metrics
            warnings.warn(f"rollout.mp4 not written: {error}", RuntimeWarning, stacklevel=2)
    try:
        return str(save_gif(frames, out / "rollout.gif", fps=VIDEO_FPS))
    except ImportError:
        return None


def video_missing(out: Path) -> bool:
    """Whether the rollout video could be written but is not there (then seed 0 is relearned for it);
    without Pillow or an MP4 encoder it never can be, and the seed is not relearned at every rerun."""
    from importlib.util import find_spec

    from mo_lcs_envs.rendering import mp4_available

    if (out / "rollout.gif").exists() or (out / "rollout.mp4").exists():
        return False
    return find_spec("PIL") is not None or mp4_available()
