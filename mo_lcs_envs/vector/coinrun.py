"""Many copies of one CoinRun env stepped together: the native vector env of every CoinRun id.

The copies' engines are arrays (:class:`~mo_lcs_envs.envs.coinrun.batch.AgentBatch`): one decision of
all copies is ``n1 + n2`` batched engine steps, compiled by numba when it is installed, plain Python over
float32 arrays otherwise, bit for bit the scalar engine's states either way (``physics="procgen"``
steps one scalar engine per copy). Observations are array lookups: the ``"neighbors"`` and ``"chars"``
codes are tabulated per cell from the env's own ``neighbors``, ``"rgb"`` crops the cached level image
(``CoinRunRenderer.agent_views``). Rewards come from the env's task: a table per action for the copies
whose decision collected nothing and ended nothing, ``task.reward`` for the others. Copy ``i`` reset with
``seed`` is the single env reset with ``seed + i``, its jump noise drawn from its own generator, and it
then follows that env's trajectory step for step (``tests/test_vector_coinrun.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

from mo_lcs_envs.core.observations import pack_codes
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.batch import AgentBatch
from mo_lcs_envs.vector.native import NativeVectorEnv

#: The ``obs_mode``s this vector env computes itself.
OBS_MODES = ("neighbors", "chars", "state", "rgb", "rgb_chw")


class CoinRunVectorEnv(NativeVectorEnv):
    """``num_envs`` copies of ``gym.make(env_id, **kwargs)`` for a CoinRun id.

    The time limit applies per copy: a copy is truncated once it has taken ``max_episode_steps``
    decisions or ``max_engine_steps`` engine steps, as the single env. A copy whose episode ended is reset
    on its next step (Gymnasium's next-step autoreset: that step returns the new episode's first
    observation, a zero reward and no termination). ``reset(options=...)`` takes ``{"start": (row, col)}``
    for every copy or ``{"start": [cell_0, ..., cell_{N-1}]}``, one per copy (None: the level's start).
    Rewards are ``(N, reward_dim)`` float32 arrays (``(N,)`` floats for the single-objective ids);
    ``info`` holds the single env's keys, ``"agent_state"``, ``"engine_steps"``, ``"cell"`` and
    ``"coins_collected"``, batched as Gymnasium's vector envs batch them, with their ``"_key"`` masks.
    ``compiled`` tells whether the engine steps run compiled by numba.
    """

    def __init__(self, env_id: str, num_envs: int, *, render_mode: str | None = None, **kwargs: Any) -> None:
        super().__init__(env_id, num_envs, render_mode, kwargs)
        env = self._single.unwrapped
        if env.obs_mode not in OBS_MODES:
            raise ValueError(
                f"obs_mode={env.obs_mode!r} has no native vector env; use vector_mode='sync' "
                f"(the native one computes {OBS_MODES})"
            )
        self._env = env
        self._scalar = env.reward_space.shape == ()
        uniforms = [partial(self._uniform, i) for i in range(num_envs)] if env.jump_noise else None
        self._batch = AgentBatch(env.dynamics, num_envs, uniforms)
        self.compiled = self._batch.compiled
        self._limit = env.max_engine_steps
        self._start = env.start
        self._task = env.task
        dtype = np.float64 if self._scalar else np.float32
        self._action_rewards = np.array(
            [self._task.reward(a, [], False) for a in range(eng.N_ACTIONS)], dtype
        )
        self._engine_steps = np.zeros(num_envs, dtype=np.int64)
        self._coins_collected = np.zeros(num_envs, dtype=np.int64)
        self._copies = np.arange(num_envs)
        self._renderer: Any = None
        if env.obs_mode in ("neighbors", "chars"):
            self._codes, self._coin_slots = _neighbor_tables(env)
            self._code_bits = np.stack(
                [pack_codes([c], env.bits_per_cell) for c in range(len(env.symbol_codes))]
            )
            self._sky = env.symbol_codes[eng.SKY]

    # ------------------------------------------------------------------------------------------ API
    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        starts = self._start_cells(options)
        self._seed(seed)
        for cell in set(starts):
            self._batch.reset(np.array([i for i, s in enumerate(starts) if s == cell], dtype=np.intp), *cell)
        self._engine_steps[:] = 0
        self._coins_collected[:] = 0
        self._started = True
        return self._observe()

    def step(self, actions: Any):
        actions = self._checked(actions)
        batch = self._batch
        ended = self._ended
        live = ~ended
        restart = ended.nonzero()[0] if self._any_ended else None
        if restart is not None:  # the copies that start their next episode on this step
            batch.reset(restart, *self._start)
            self._engine_steps[restart] = 0
            self._coins_collected[restart] = 0
            self._elapsed[restart] = 0
        used = batch.decide(actions, live, self._limit - self._engine_steps)
        self._engine_steps += used
        self._elapsed += live
        terminated = batch.done & live
        counts = batch.collected[:, 0]
        self._coins_collected += counts
        rewards = self._action_rewards.take(actions, axis=0)
        for i in (terminated | (counts > 0)).nonzero()[0].tolist():
            on_coin = bool(terminated[i]) and not bool(batch.dead[i])
            rewards[i] = self._task.reward(int(actions[i]), batch.collected_coins(i), on_coin)
        if restart is not None:
            rewards[restart] = 0.0
        # the engine-step limit is the env's own; the decision limit is Gymnasium's TimeLimit, which
        # truncates on its last step whether or not the episode terminated there
        truncated = (~terminated & (self._engine_steps >= self._limit)) | (
            self._elapsed >= self.max_episode_steps
        )
        truncated &= live
        self._ended = ended = terminated | truncated
        self._any_ended = np.count_nonzero(ended) > 0
        obs, info = self._observe()
        return obs, rewards, terminated, truncated, info

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array'")
            return None
        engine = self._env.dynamics.engine()
        frames = []
        for i in range(self.num_envs):
            engine.set_state(self._batch.engine_state(i))
            frames.append(self._get_renderer().rgb_array(engine))
        return tuple(frames)

    # ------------------------------------------------------------------------------------ internals
    def _uniform(self, i: int) -> float:
        """Copy ``i``'s jump noise: its generator, drawn as the single env's ``np_random`` is."""
        if self._rngs[i] is None:
            self._rngs[i] = seeding.np_random(None)[0]
        return float(self._rngs[i].random())  # type: ignore[union-attr]

    def _observe(self) -> tuple[Any, dict[str, np.ndarray]]:
        batch = self._batch
        corners = batch.corners()
        rows, cols = batch.cells(corners)
        mode = self._env.obs_mode
        if mode == "state":
            obs: Any = batch.state[:, :4].copy()
        elif mode in ("rgb", "rgb_chw"):
            obs = self._get_renderer().agent_views(corners, batch.coins_left(), batch.physics)
            if mode == "rgb_chw":
                obs = np.ascontiguousarray(obs.transpose(0, 3, 1, 2))
        else:
            at = rows * self._env.n_cols + cols
            codes = self._codes[at]
            if batch.coin_index.size:  # a coin already collected reads as sky
                left = np.concatenate([batch.coins_left(), self._everyone[:, None]], axis=1)
                codes = np.where(left[self._copies[:, None], self._coin_slots[at]], codes, self._sky)
            obs = codes if mode == "chars" else self._code_bits[codes].reshape(self.num_envs, -1)
        cells = np.fromiter(zip(rows.tolist(), cols.tolist(), strict=True), dtype=object, count=self.num_envs)
        agent = np.fromiter(map(tuple, batch.state[:, :4].tolist()), dtype=object, count=self.num_envs)
        every = self._everyone
        info = {"agent_state": agent, "_agent_state": every.copy(), "engine_steps": self._engine_steps.copy(),
                "_engine_steps": every.copy(), "cell": cells, "_cell": every.copy(),
                "coins_collected": self._coins_collected.copy(), "_coins_collected": every.copy()}  # fmt: skip
        return obs, info

    def _start_cells(self, options: dict[str, Any] | None) -> list[tuple[int, int]]:
        """Each copy's start cell, checked as the single env checks ``options["start"]``."""
        cells = []
        for cell in self._start_options(options):
            if cell is None:
                cells.append(self._start)
                continue
            self._single.reset(options={"start": cell})  # the single env's own check, and its errors
            cells.append(tuple(int(v) for v in np.asarray(cell).reshape(2)))
        return cells

    def _get_renderer(self) -> Any:
        if self._renderer is None:
            from mo_lcs_envs.rendering.coinrun import CoinRunRenderer  # pygame only when rendering

            self._renderer = CoinRunRenderer(
                self._env.layout, self._env.markers, title=str(self._single.spec.id)
            )
        return self._renderer


def _neighbor_tables(env: Any) -> tuple[np.ndarray, np.ndarray]:
    """The ``"neighbors"`` codes of every cell of ``env``'s level with every coin present, ``(cells, 8)``,
    and for each of them the coin (an index into the level's coins, row by row) whose collection turns
    it to sky, or -1: both read from the env's own ``neighbors(cell)``, with the coins removed one by one
    from its engine (which is then reset)."""
    engine = env.engine
    engine.reset(*env.start)
    full = engine.get_state()
    cells = [(r, c) for r in range(env.n_rows) for c in range(env.n_cols)]
    codes = np.array([[env.symbol_codes[ch] for ch in env.neighbors(cell)] for cell in cells], dtype=np.int64)
    slots = np.full(codes.shape, -1, dtype=np.int64)
    for k, (r, c, _) in enumerate(engine.coins_left()):
        coins = bytearray(full[-1])
        coins[engine.index(c, env.n_rows - 1 - r)] = 0
        engine.set_state((*full[:-1], bytes(coins)))
        without = np.array(
            [[env.symbol_codes[ch] for ch in env.neighbors(cell)] for cell in cells], dtype=np.int64
        )
        slots[without != codes] = k
    engine.reset(*env.start)
    return codes, slots
