"""What a person looks at after a run: the policy per cell and a rollout video of the learned agent.

The video is ``rollout.gif`` (Pillow, the ``media`` extra) and ``rollout.mp4`` when an encoder is
installed (the ``video`` extra). A video that is missing, or that does not decode (cut short by a full
disk or a kill), is drawn again by the next run (:func:`video_to_draw`); a drawing that fails removes
what it wrote, so no half of a video is left under its name.
"""

from __future__ import annotations

import errno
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
VIDEOS = ("rollout.gif", "rollout.mp4")
# Errors of the disk, not of the encoder: they stop the run (the encoder's own failures only warn).
DISK_ERRORS = (errno.ENOSPC, errno.EDQUOT)


def video_weights(weights: np.ndarray) -> np.ndarray:
    index = sorted({0, len(weights) // 2, len(weights) - 1})
    return weights[index[:VIDEO_WEIGHTS]]


def draw(agent: Any, experiment: Experiment, eval_env: gym.Env, weights: np.ndarray, out: Path) -> dict:
    """The media fields of a seed's result: its policy map (for the plots) and the rollout video, which
    is written into ``out``."""
    # the map reads the env's own observations, so it needs an env without observation wrappers
    return {
        "policy_map": None if experiment.wrappers else policy_map(agent, eval_env, weights),
        "rollout_video": rollout_video(agent, experiment, weights, out),
    }


def policy_map(agent: Any, env: gym.Env, weights: np.ndarray) -> dict[str, Any] | None:
    """The greedy action in every open cell for each evaluation weight (grid worlds only)."""
    base = env.unwrapped
    if not hasattr(base, "observation_of"):
        return None
    actions = [
        [int(agent.act(base.observation_of(cell), w.copy())) for cell in base.open_cells] for w in weights
    ]
    return {
        "cells": [list(c) for c in base.open_cells],
        "weights": weights.tolist(),
        "actions": actions,
        "action_names": list(getattr(base, "action_names", [])),
    }


def rollout_video(agent: Any, experiment: Experiment, weights: np.ndarray, out: Path) -> str | None:
    """Greedy episodes for a few weights, one after the other, written to ``out/rollout.gif`` (and
    ``rollout.mp4``); returns the GIF's path, ``None`` without Pillow."""
    from mo_lcs_envs.rendering import mp4_available, save_gif, save_mp4

    frames = _frames(agent, experiment, weights)
    written: list[Path] = []
    try:
        if mp4_available():  # an MP4 too when an encoder is installed (the `video` extra)
            try:
                written.append(save_mp4(frames, out / "rollout.mp4", fps=VIDEO_FPS))
            except OSError as error:
                if error.errno in DISK_ERRORS:
                    raise
                # a broken encoder must not cost the seed's finished metrics
                warnings.warn(f"rollout.mp4 not written: {error}", RuntimeWarning, stacklevel=2)
        try:
            written.append(save_gif(frames, out / "rollout.gif", fps=VIDEO_FPS))
        except ImportError:
            return None
    except BaseException:
        for path in written:  # half of a video: both are drawn again by the next run
            path.unlink(missing_ok=True)
        raise
    return str(written[-1])


def _frames(agent: Any, experiment: Experiment, weights: np.ndarray) -> list[np.ndarray]:
    env = sync_time_limit(experiment.make_env(evaluation=True, render_mode="rgb_array"))
    # the cell the start-state metrics and front.png use, at the experiment's gamma and time limit
    start = start_cell(env, gamma=experiment.gamma)
    frames = []
    for w in video_weights(weights):
        options = None if start is None else {"start": start}
        obs, _ = env.reset(seed=0, options=options)
        frames.append(env.render())
        for _ in range(VIDEO_MAX_FRAMES):
            obs, _, terminated, truncated, _ = env.step(agent.act(obs, w.copy()))
            frames.append(env.render())
            if terminated or truncated:
                break
        frames.extend([frames[-1]] * 2)  # a short pause between weights
    env.close()
    return frames


def video_to_draw(out: Path) -> bool:
    """Whether the rollout video should be drawn (then seed 0 is relearned for it): it is missing, or a
    file of it does not decode. Without Pillow or an MP4 encoder it never can be drawn, and the seed is
    not relearned at every rerun."""
    from importlib.util import find_spec

    from mo_lcs_envs.rendering import mp4_available
    from mo_lcs_envs.rendering.video import decodes

    can = {"rollout.gif": find_spec("PIL") is not None, "rollout.mp4": mp4_available()}
    if not any(can.values()):
        return False
    present = [name for name in VIDEOS if (out / name).exists()]
    if not present:
        return True
    return any(can[name] and not decodes(out / name) for name in present)
