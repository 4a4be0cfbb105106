"""CoinRun rendering: headless rgb_array of the whole level, distinguishable tiles, the play key map."""

from __future__ import annotations

import itertools

import gymnasium as gym
import numpy as np
import pytest

from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.env import CoinRun
from mo_lcs_envs.maps.coinrun_levels import LEVELS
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


# ---------------------------------------------------------------------------- frames against a reference
def _reference_dynamic(frame, engine, height, size, pad=0, origin=(0, 0)):
    """The coins and the agent drawn the slow, generic way (float blends, per-frame rectangles)."""
    top0, left0 = origin
    fh, fw = frame.shape[:2]
    for r, c, ch in engine.coins_left():
        top, left = (r + pad) * size - top0, (c + pad) * size - left0
        if top < 0 or left < 0 or top + size > fh or left + size > fw:
            continue
        keep, paint = rc._disc(size, rc.COIN_RADIUS_FRACTION * size, rc.COIN_COLOURS[ch], rc.COIN_EDGE_COLOUR)
        patch = frame[top : top + size, left : left + size]
        patch[...] = (patch * keep + paint + 0.5).astype(np.uint8)
    x, y = engine.corner()
    box_h = float(eng.PROCGEN_HEIGHT) if engine.physics == "procgen" else 1.0
    inset = rc.AGENT_INSET_FRACTION * size
    x0 = round((x + pad) * size + inset) - left0
    x1 = round((x + 1 + pad) * size - inset) - left0
    y0 = round((height - y - box_h + pad) * size) - top0
    y1 = round((height - y + pad) * size) - top0
    x0, x1, y0, y1 = max(x0, 0), min(x1, fw), max(y0, 0), min(y1, fh)
    if x1 > x0 and y1 > y0:
        frame[y0:y1, x0:x1] = rc.AGENT_OUTLINE_COLOUR
        if x1 - x0 > 2 and y1 - y0 > 2:
            frame[y0 + 1 : y1 - 1, x0 + 1 : x1 - 1] = rc.AGENT_COLOUR
    return frame


def _reference_frame(renderer, engine):
    static = renderer._draw_static(renderer.rows, renderer.cell_size, renderer.markers)
    return _reference_dynamic(np.array(static), engine, renderer.height, renderer.cell_size)


def _reference_view(renderer, engine):
    size, pad, view = rc.VIEW_CELL_SIZE, rc.VIEW_PAD, rc.VIEW_SIZE
    static = renderer._view_static  # drawn by the first agent_view call
    x, y = engine.corner()
    cx, cy = (x + 0.5 + pad) * size, (renderer.height - y - 0.5 + pad) * size
    left = min(max(round(cx - view / 2), 0), static.shape[1] - view)
    top = min(max(round(cy - view / 2), 0), static.shape[0] - view)
    crop = np.array(static[top : top + view, left : left + view])
    return _reference_dynamic(crop, engine, renderer.height, size, pad, (top, left))


@pytest.mark.parametrize("physics", eng.PHYSICS)
def test_frames_match_the_reference_drawing_and_are_fresh(physics):
    """Random rollouts on every level, coins collected: each ``rgb_array`` frame (and 64x64 view) equals the
    slow reference drawing and is a new writable array, sharing no memory with the other frames."""
    rng = np.random.default_rng(7)
    p = [0.05, 0.1, 0.35, 0.1, 0.3, 0.05, 0.05]  # mostly right and jump-right: coins get collected
    frames_with_fewer_coins = 0
    for name in LEVELS:
        if physics == "procgen" and name.startswith("jump_left"):
            continue  # procgen's taller box cannot leave Jump Left's tunnel: the env refuses the pair
        env = CoinRun(name, physics=physics, sub_actions=(2, 1), render_mode="rgb_array")
        env.reset(seed=0)
        renderer = env._get_renderer()
        static = renderer._draw_static(renderer.rows, renderer.cell_size, renderer.markers)
        n_coins = len(env.engine.coins_left())
        frames = []
        for _ in range(100):
            frame = env.render()
            assert frame.flags.writeable and frame.flags.c_contiguous and frame.dtype == np.uint8
            expected = _reference_dynamic(np.array(static), env.engine, renderer.height, renderer.cell_size)
            np.testing.assert_array_equal(frame, expected)
            frames.append(frame)
            view = renderer.agent_view(env.engine)
            np.testing.assert_array_equal(view, _reference_view(renderer, env.engine))
            frames_with_fewer_coins += len(env.engine.coins_left()) < n_coins
            _, _, terminated, truncated, _ = env.step(int(rng.choice(7, p=p)))
            if terminated or truncated:
                env.reset()
        frames[0][...] = 0  # the caller owns its frames: writing one changes no other frame
        assert frames[1].any() and frames[-1].any()
        assert not any(np.shares_memory(a, b) for a, b in itertools.pairwise(frames))
    assert frames_with_fewer_coins > 0


class _StubEngine:
    """The part of the engine the renderer reads, at any position (also partly outside the level)."""

    def __init__(self, x, y, physics, coins=()):
        self.x, self.y, self.physics, self.coins = x, y, physics, list(coins)

    def corner(self):
        return self.x, self.y

    def coin_state(self):
        return repr(self.coins).encode()

    def coins_left(self):
        return self.coins


@pytest.mark.parametrize("physics", eng.PHYSICS)
def test_agent_clipped_at_the_frame_edges_as_the_reference(physics):
    renderer = rc.CoinRunRenderer(LEVELS["env1"].rows, LEVELS["env1"].markers)
    static = renderer._draw_static(renderer.rows, renderer.cell_size, renderer.markers)
    h, w = renderer.height, renderer.width
    rng = np.random.default_rng(3)
    xs = [-1.2, -0.95, -0.5, -0.01, 0.0, 0.37, w - 1.0, w - 0.6, w - 0.08, w + 0.1, 4.03125, 2.5]
    ys = [-1.3, -0.4, 0.0, 0.5, h - 1.0, h - 0.7, h - 0.1, h + 0.2, 3.0, 2.03125]
    xs += rng.uniform(-1.5, w + 0.5, 10).tolist()
    ys += rng.uniform(-1.5, h + 0.5, 10).tolist()
    for x in xs:
        for y in ys:
            stub = _StubEngine(x, y, physics, [(8, 9, "1"), (2, 3, "2")] if x > 2 else [(8, 9, "1")])
            expected = _reference_dynamic(np.array(static), stub, h, renderer.cell_size)
            np.testing.assert_array_equal(renderer.rgb_array(stub), expected, err_msg=f"{x}, {y}")
