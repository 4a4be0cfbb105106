"""Property-based fuzzing of CoinRun: any action sequence keeps the agent inside the level, finite, and
every reward inside ``reward_space``."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import mo_lcs_envs
from mo_lcs_envs.envs.coinrun import engine as eng

IDS = [i for i in mo_lcs_envs.ENV_IDS if "CoinRun" in i]


@settings(max_examples=60, deadline=None)
@given(
    env_id=st.sampled_from(IDS),
    physics=st.sampled_from(["coinrun2018", "procgen"]),
    n1=st.integers(1, 5),
    n2=st.integers(0, 4),
    actions=st.lists(st.integers(0, 6), min_size=1, max_size=60),
    noise=st.booleans(),
)
def test_any_action_sequence_stays_inside_and_rewards_in_bounds(env_id, physics, n1, n2, actions, noise):
    try:
        env = gym.make(env_id, physics=physics, sub_actions=(n1, n2), jump_noise="thesis" if noise else None)
    except ValueError as error:
        # a level these dynamics provably cannot solve (Jump Left with procgen's taller box) is refused
        assert "no coin reachable" in str(error)
        assume(False)
    base = env.unwrapped
    env.reset(seed=0)
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        assert env.observation_space.contains(obs)
        # a float for the scalar ids (a shape-() reward_space), a float32 vector for the others
        assert base.reward_space.contains(np.asarray(reward, dtype=np.float32)), (reward, base.reward_space)
        x, y, vx, vy = info["agent_state"]
        assert all(math.isfinite(v) for v in (x, y, vx, vy))
        assert 0.0 <= x <= base.n_cols and 0.0 <= y <= base.n_rows
        assert abs(vx) <= 0.5 and abs(vy) <= 1.5
        # the cell is the floored corner of the box (thesis §5.3.1)
        cx, cy = base.engine.corner()
        assert info["cell"] == (base.n_rows - 1 - math.floor(cy), math.floor(cx))
        row, col = info["cell"]
        assert 0 <= row < base.n_rows and 0 <= col < base.n_cols
        # the corner may sit a sliver inside a wall (the 2018 engine tests the feet at x + 0.1 and
        # x + 0.9, procgen its corners at 98 %), the box's centre never does
        height = eng.PROCGEN_HEIGHT if physics == "procgen" else 1.0
        centre = (base.n_rows - 1 - math.floor(cy + height / 2), math.floor(cx + 0.5))
        assert base.layout[centre[0]][centre[1]] not in eng.WALL_CHARS, (centre, info)
        if terminated or truncated:
            env.reset()
