"""CoinRun rendering: headless rgb_array of the whole level, distinguishable tiles, the play key map."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from mo_lcs_envs.rendering import coinrun as rc


def test_rgb_array_shows_level_coin_and_agent():
    env = gym.make("MOCoinRunStepVsReward-Env5-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (11 * rc.CELL_SIZE, 11 * rc.CELL_SIZE, 3) and frame.dtype == np.uint8
    colours = {tuple(p) for p in frame.reshape(-1, 3)}
    for c in (
        rc.SKY_COLOUR,
        rc.WALL_COLOUR,
        rc.SURFACE_COLOUR,
        rc.CRATE_COLOUR,
        rc.AGENT_COLOUR,
        rc.MARKER_BADGE_COLOUR,
    ):
        assert c in colours, c
    env.step(3)  # jump: coin 2 is collected and disappears
    after = env.render()
    size = rc.CELL_SIZE
    coin2 = after[4 * size : 5 * size, 1 * size : 2 * size]
    assert not np.array_equal(coin2, frame[4 * size : 5 * size, 1 * size : 2 * size])


def test_keys_to_action_is_a_play_key_map():
    env = gym.make("MOCoinRun-Env1-v0", render_mode="rgb_array")
    keys = env.unwrapped.get_keys_to_action()
    assert sorted(keys.values()) == [1, 2, 3, 4, 5, 6]
    assert keys["dw"] == 4 and keys["s"] == 6
