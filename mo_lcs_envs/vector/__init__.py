"""Vector envs of every id: ``gymnasium.make_vec(id, num_envs=N)``.

Gymnasium's own ``SyncVectorEnv`` and ``AsyncVectorEnv`` keep one float reward per copy, so they cannot
hold a vector reward (``gym.make_vec(id, N, vectorization_mode="sync")`` fails on the first step, for
MO-Gymnasium's ids as for ours). Each id therefore registers :func:`make_vector_env` as its vector entry
point, which ``gym.make_vec`` uses by default (``vectorization_mode=None`` or ``"vector_entry_point"``).
Its ``vector_mode`` picks how the copies run:

- ``"native"`` (the default where it exists: every grid world and every CoinRun id): all copies stepped
  at once, many times faster than a loop over copies: the grid worlds by array indexing
  (:class:`~mo_lcs_envs.vector.grid.GridVectorEnv`), CoinRun by a batched engine step, compiled by numba
  when it is installed (:class:`~mo_lcs_envs.vector.coinrun.CoinRunVectorEnv`; every ``obs_mode`` of
  ``CoinRunVectorEnv.OBS_MODES``, the others run ``"sync"``);
- ``"sync"``: MO-Gymnasium's ``MOSyncVectorEnv`` over copies of ``gym.make(id, **kwargs)`` (the default
  of the other ids);
- ``"async"``: MO-Gymnasium's ``MOAsyncVectorEnv``, one process per copy.

Rewards are ``float32`` arrays of shape ``(N, reward_dim)`` in every mode (a ``(N,)`` array of floats for
the two scalar CoinRun ids, which use Gymnasium's own classes). Copies autoreset on the step after an
episode ends (Gymnasium's next-step mode), with a zero reward, and copy ``i`` of ``reset(seed=s)`` is the
single env reset with ``seed=s + i``.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import gymnasium as gym

VECTOR_MODES = ("native", "sync", "async")


def make_vector_env(
    env_id: str, num_envs: int = 1, *, vector_mode: str | None = None, **kwargs: Any
) -> gym.vector.VectorEnv:
    """``num_envs`` copies of ``gym.make(env_id, **kwargs)`` stepped together (see the module docstring
    for ``vector_mode``; None picks ``"native"`` where the id has one, else ``"sync"``)."""
    from mo_gymnasium.wrappers.vector import MOAsyncVectorEnv, MOSyncVectorEnv

    from mo_lcs_envs.registration import COINRUN_IDS, GRID_IDS, SCALAR_REWARD_IDS

    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
    coinrun_modes = None
    if env_id in COINRUN_IDS:
        from mo_lcs_envs.vector.coinrun import OBS_MODES as coinrun_modes
    native = env_id in GRID_IDS or (
        coinrun_modes is not None and kwargs.get("obs_mode", "neighbors") in coinrun_modes
    )
    if vector_mode is None:
        vector_mode = "native" if native else "sync"
    if vector_mode not in VECTOR_MODES or (vector_mode == "native" and not native):
        modes = VECTOR_MODES if native else VECTOR_MODES[1:]
        why = ""
        if not native and coinrun_modes is not None:
            why = (
                f" with obs_mode={kwargs.get('obs_mode')!r} (the native CoinRun env computes {coinrun_modes})"
            )
        raise ValueError(f"vector_mode must be one of {modes} for {env_id}{why}, got {vector_mode!r}")
    if vector_mode == "native" and coinrun_modes is not None:
        from mo_lcs_envs.vector.coinrun import CoinRunVectorEnv

        return CoinRunVectorEnv(env_id, num_envs, **kwargs)
    if vector_mode == "native":
        from mo_lcs_envs.vector.grid import GridVectorEnv

        return GridVectorEnv(env_id, num_envs, **kwargs)
    env_fns = [partial(gym.make, env_id, **kwargs) for _ in range(num_envs)]
    if env_id in SCALAR_REWARD_IDS:
        classes = {"sync": gym.vector.SyncVectorEnv, "async": gym.vector.AsyncVectorEnv}
    else:
        classes = {"sync": MOSyncVectorEnv, "async": MOAsyncVectorEnv}
    return classes[vector_mode](env_fns)
