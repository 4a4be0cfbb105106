"""Vector envs of every id: ``gymnasium.make_vec(id, num_envs=N)``.

Gymnasium's own ``SyncVectorEnv`` and ``AsyncVectorEnv`` keep one float reward per copy, so they cannot
hold a vector reward (``gym.make_vec(id, N, vectorization_mode="sync")`` fails on the first step, for
MO-Gymnasium's ids as for ours). Each id therefore registers :func:`make_vector_env` as its vector entry
point, which ``gym.make_vec`` uses by default (``vectorization_mode=None`` or ``"vector_entry_point"``):
it batches copies of ``gym.make(id, **kwargs)`` in MO-Gymnasium's ``MOSyncVectorEnv`` or, with
``vector_mode="async"``, ``MOAsyncVectorEnv`` (one process per copy), whose rewards are ``float32``
arrays of shape ``(N, reward_dim)``; the two scalar CoinRun ids use Gymnasium's own classes. Copies
autoreset on the step after an episode ends (Gymnasium's next-step mode), with a zero reward.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import gymnasium as gym

VECTOR_MODES = ("sync", "async")


def make_vector_env(env_id: str, num_envs: int = 1, *, vector_mode: str = "sync", **kwargs: Any) -> gym.vector.VectorEnv:
    """``num_envs`` copies of ``gym.make(env_id, **kwargs)`` stepped together; ``vector_mode`` is
    ``"sync"`` (in this process) or ``"async"`` (a process per copy)."""
    from mo_gymnasium.wrappers.vector import MOAsyncVectorEnv, MOSyncVectorEnv

    from mo_lcs_envs.registration import SCALAR_REWARD_IDS

    if vector_mode not in VECTOR_MODES:
        raise ValueError(f"vector_mode must be one of {VECTOR_MODES}, got {vector_mode!r}")
    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
    env_fns = [partial(gym.make, env_id, **kwargs) for _ in range(num_envs)]
    if env_id in SCALAR_REWARD_IDS:
        classes = {"sync": gym.vector.SyncVectorEnv, "async": gym.vector.AsyncVectorEnv}
    else:
        classes = {"sync": MOSyncVectorEnv, "async": MOAsyncVectorEnv}
    return classes[vector_mode](env_fns)
