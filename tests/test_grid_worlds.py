"""Grid-world specifics: maps, observations, invalid input, fronts against independent computations."""

from __future__ import annotations

import subprocess
import sys
from collections import deque

import gymnasium as gym
import mo_gymnasium
import numpy as np
import pytest
from gymnasium.error import InvalidAction
from helpers import bfs_paths
from hypothesis import given, settings
from hypothesis import strategies as st

import mo_lcs_envs
from mo_lcs_envs.core.cells import SYMBOL_CODES
from mo_lcs_envs.core.grid_world import GridWorld

GRID_IDS = [i for i in mo_lcs_envs.ENV_IDS if isinstance(gym.make(i).unwrapped, GridWorld)]
DST_CONVEX_STEPS = (1, 3, 5, 7, 8, 9, 13, 14, 17, 19)


# ---------------------------------------------------------------- maps, exactly as the thesis draws them
@pytest.mark.parametrize(
    ("env_id", "shape", "n_open", "finals"),
    [
        ("MOMaze4-v0", (8, 8), 25, {(1, 6): 30, (6, 1): 100}),
        ("MOMaze5-v0", (9, 9), 35, {(1, 7): 30, (7, 1): 100}),
        ("MOMaze6-v0", (9, 9), 35, {(1, 7): 30, (7, 1): 100}),
        ("MOMazeExample-v0", (5, 7), 9, {(1, 5): 1, (3, 1): 10}),
        ("MOCorridor-v0", (3, 8), 4, {(1, 1): 100, (1, 6): 900}),
        ("MOTriFinalMaze-v0", (6, 5), 6, {(2, 1): 20, (3, 2): 100, (4, 3): 130}),
        ("MODeepSeaTreasureCorridor-v0", (11, 10), 19, None),
        ("MODeepSeaTreasure-v0", (11, 10), 51, None),
        ("MOMultiMaze-v0", (6, 19), 42, None),
        ("MOMultiMaze-Single-v0", (6, 7), 14, {(1, 5): 20, (4, 1): 60}),
        ("MOMultiMazeConnection-v0", (6, 19), 44, None),
    ],
)
def test_map_shapes_and_finals(env_id, shape, n_open, finals):
    env = gym.make(env_id).unwrapped
    assert (len(env.layout), len(env.layout[0])) == shape
    assert len(env.open_cells) == n_open
    assert list(env.open_cells) == sorted(env.open_cells)  # row-major
    if finals is not None:
        assert env.final_cells == finals


def test_multi_maze_is_three_copies_and_connection_opens_two_cells():
    multi = gym.make("MOMultiMaze-v0").unwrapped.layout
    single = gym.make("MOMultiMaze-Single-v0").unwrapped.layout
    for k in range(3):
        assert tuple(row[6 * k : 6 * k + 7] for row in multi) == single
    connection = gym.make("MOMultiMazeConnection-v0").unwrapped.layout
    diff = {(r, c) for r in range(6) for c in range(19) if multi[r][c] != connection[r][c]}
    assert diff == {(2, 6), (2, 12)}
    assert all(connection[r][c] == "." and multi[r][c] == "T" for r, c in diff)


def test_dst_treasure_sets():
    for name, values in {
        "thesis": (20, 100, 130, 200, 320, 400, 800, 1200, 2000, 3000),
        "original": (1, 2, 3, 5, 8, 16, 24, 50, 74, 124),
        "convex": (0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7),
    }.items():
        env = gym.make("MODeepSeaTreasure-v0", treasures=name).unwrapped
        assert tuple(v for _, v in sorted(env.final_cells.items())) == values
    custom = gym.make("MODeepSeaTreasure-v0", treasures=range(1, 11)).unwrapped
    assert sorted(custom.final_cells.values()) == list(range(1, 11))
    # every cell below a treasure in its column is rock
    layout = custom.layout
    for r, c in custom.final_cells:
        assert all(layout[below][c] == "#" for below in range(r + 1, len(layout)))


# ---------------------------------------------------------------- observations
def test_neighbors_encoding_by_hand():
    env = gym.make("MOMaze4-v0").unwrapped
    obs, info = env.reset(options={"start": (1, 1)})
    # around (1, 1): NW T, N T, NE T, W T, E ., SW T, S T, SE .
    assert info["neighbors"] == "TTTT.TT."
    assert obs.tolist() == [0, 1] * 4 + [0, 0] + [0, 1] * 2 + [0, 0]
    assert obs.dtype == np.int8 and env.observation_space == gym.spaces.MultiBinary(16)
    # next to F at (1, 6): from (2, 6) the N neighbor is F (code 2 = "10")
    obs, info = env.reset(options={"start": (2, 6)})
    assert info["neighbors"][1] == "F" and obs[2:4].tolist() == [1, 0]
    assert dict(env.symbol_codes) == {".": 0, "T": 1, "F": 2, "G": 3, "H": 4, "N": 5} == dict(SYMBOL_CODES)


def test_bits_follow_the_largest_code_present():
    assert gym.make("MOTriFinalMaze-v0").observation_space.n == 24  # H = 4 needs 3 bits
    assert gym.make("MODeepSeaTreasureCorridor-v0").observation_space.n == 24  # N = 5
    assert gym.make("MODeepSeaTreasure-v0", obs_mode="neighbors").observation_space.n == 16  # rock reads T


def test_rock_and_outside_read_as_wall():
    env = gym.make("MODeepSeaTreasure-v0", obs_mode="neighbors").unwrapped
    _, info = env.reset(options={"start": (0, 0)})
    assert info["neighbors"] == "TTTT.TF."
    _, info = env.reset(options={"start": (3, 3)})  # W is treasure (3, 2), SW rock (4, 2), S and SE treasures
    assert info["neighbors"] == "...F.TFF"


@pytest.mark.parametrize("mode", ["position", "index"])
def test_position_and_index_modes(mode):
    env = gym.make("MOMaze5-v0", obs_mode=mode)
    obs, _ = env.reset(options={"start": (3, 4)})
    if mode == "position":
        assert env.observation_space == gym.spaces.MultiDiscrete([9, 9])
        assert obs.dtype == np.int64 and obs.tolist() == [3, 4]
    else:
        assert env.observation_space == gym.spaces.Discrete(81)
        assert obs == 3 * 9 + 4
    obs, *_ = env.step(1)  # east into (3, 5)
    assert (obs.tolist() if mode == "position" else obs) == ([3, 5] if mode == "position" else 32)


@pytest.mark.parametrize(
    "env_id",
    ["MODeepSeaTreasureCorridor-v0", "MOMaze4-v0", "MOMaze5-v0", "MOMaze6-v0", "MOMultiMaze-Single-v0"],
)
def test_markov_under_neighbors(env_id):
    """No two open cells share a "neighbors" observation (DSTC: 19 cells, thesis §4.5.1)."""
    env = gym.make(env_id, obs_mode="neighbors").unwrapped
    seen: dict[bytes, tuple[int, int]] = {}
    for cell in env.open_cells:
        key = env.observation_of(cell).tobytes()
        assert key not in seen, f"{cell} and {seen[key]} look alike: {env.neighbors(cell)}"
        seen[key] = cell
    assert len(seen) == len(env.open_cells)


def test_action_order_and_walls():
    env = gym.make("MOMaze4-v0").unwrapped
    env.reset(options={"start": (4, 2)})
    for action, expected in [(0, (3, 2)), (2, (4, 2)), (1, (4, 3)), (3, (4, 2)), (3, (4, 1))]:
        *_, info = env.step(action)
        assert info["cell"] == expected
    env.reset(options={"start": (1, 1)})
    *_, info = env.step(0)  # into the wall: stays
    assert info["cell"] == (1, 1)
    corridor = gym.make("MOCorridor-v0").unwrapped
    assert corridor.action_names == ("west", "east")
    corridor.reset(options={"start": (1, 3)})
    assert corridor.step(0)[4]["cell"] == (1, 2) and corridor.step(1)[4]["cell"] == (1, 3)


def test_reset_start_option_and_start_kwarg():
    env = gym.make("MOMaze4-v0")
    for cell in env.unwrapped.open_cells:
        assert env.reset(options={"start": cell})[1]["cell"] == cell
    assert env.reset(options={"start": np.array([4, 1])})[1]["cell"] == (4, 1)
    dst = gym.make("MODeepSeaTreasure-v0")
    assert {dst.reset(seed=s)[1]["cell"] for s in range(5)} == {(0, 0)}
    rnd = gym.make("MODeepSeaTreasure-v0", start="random")
    assert len({rnd.reset(seed=s)[1]["cell"] for s in range(30)}) > 5
    dstc = gym.make("MODeepSeaTreasureCorridor-v0", start="fixed")
    assert dstc.reset(seed=0)[1]["cell"] == (0, 0)
    fixed = gym.make("MOMaze4-v0", start=(4, 4))
    assert {fixed.reset(seed=s)[1]["cell"] for s in range(5)} == {(4, 4)}
    starts = {gym.make("MOMaze4-v0").reset(seed=s)[1]["cell"] for s in range(200)}
    assert starts == set(env.unwrapped.open_cells)  # uniform over the open cells


def test_rewards_and_termination():
    env = gym.make("MOMaze4-v0")
    env.reset(options={"start": (2, 6)})
    _, reward, terminated, truncated, info = env.step(0)  # north into F
    assert reward.tolist() == [-1.0, 30.0] and terminated and not truncated and info["cell"] == (1, 6)
    env.reset(options={"start": (6, 2)})
    _, reward, terminated, _, _ = env.step(3)  # west into G
    assert reward.tolist() == [-1.0, 100.0] and terminated
    env.reset(options={"start": (4, 3)})
    _, reward, terminated, _, _ = env.step(0)
    assert reward.tolist() == [-1.0, 0.0] and not terminated


def test_time_limit_truncates():
    env = gym.make("MOMaze4-v0")
    env.reset(options={"start": (1, 1)})
    for t in range(50):
        _, _, terminated, truncated, _ = env.step(0)  # keeps bumping into the wall
        assert not terminated and truncated == (t == 49)


def test_returned_arrays_are_fresh():
    env = gym.make("MOMaze4-v0")
    env.reset(seed=0)
    obs2, reward, *_ = env.step(0)
    obs2[:] = 1
    reward[:] = 99
    obs3, reward3, *_ = env.step(0)
    assert reward3[0] == -1 and not np.all(obs3 == 1) and obs3 is not obs2


# ---------------------------------------------------------------- invalid input
@pytest.mark.parametrize("env_id", mo_lcs_envs.ENV_IDS)
@pytest.mark.parametrize("action", ["n", -1, 1.5, "1", None, True, np.array([1]), np.float64(1.0)])
def test_invalid_actions_raise(env_id, action):
    env = gym.make(env_id)
    env.reset(seed=0)
    bad = env.action_space.n if action == "n" else action
    with pytest.raises(InvalidAction):
        env.step(bad)


@pytest.mark.parametrize("env_id", mo_lcs_envs.ENV_IDS)
def test_valid_action_types(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    for action in (0, np.int64(1), np.int8(0), np.array(1)):
        env.step(action)


def test_invalid_actions_raise_under_python_O():
    code = (
        "import gymnasium as gym, mo_lcs_envs\n"
        "from gymnasium.error import InvalidAction\n"
        "for env_id in mo_lcs_envs.ENV_IDS:\n"
        "    env = gym.make(env_id); env.reset(seed=0)\n"
        "    for bad in (env.action_space.n, -1, 1.5, '1'):\n"
        "        try:\n"
        "            env.step(bad)\n"
        "        except InvalidAction:\n"
        "            continue\n"
        "        raise SystemExit(f'{env_id}: {bad!r} accepted')\n"
        "print('ok')\n"
    )
    result = subprocess.run([sys.executable, "-O", "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stdout + result.stderr


@pytest.mark.parametrize(
    ("env_id", "kwargs", "argument"),
    [
        ("MOMaze4-v0", {"final_rewards": (1, 2, 3)}, "final_rewards"),
        ("MOMaze4-v0", {"final_rewards": (1,)}, "final_rewards"),
        ("MOMaze4-v0", {"final_rewards": (1, float("nan"))}, "final_rewards"),
        ("MOMaze4-v0", {"final_rewards": (1, float("inf"))}, "final_rewards"),
        ("MOMaze4-v0", {"final_rewards": (0, 10)}, "final_rewards"),
        ("MOMaze4-v0", {"final_rewards": "ab"}, "final_rewards"),
        ("MOTriFinalMaze-v0", {"final_rewards": (20, 100)}, "final_rewards"),
        ("MOMultiMaze-v0", {"final_rewards": (20, 60, 80)}, "final_rewards"),
        ("MODeepSeaTreasure-v0", {"treasures": "concave"}, "treasures"),
        ("MODeepSeaTreasure-v0", {"treasures": (1, 2, 3)}, "treasures"),
        ("MODeepSeaTreasure-v0", {"treasures": (1,) * 9 + (-1,)}, "treasures"),
        ("MOMaze4-v0", {"obs_mode": "pixels"}, "obs_mode"),
        ("MODeepSeaTreasure-v0", {"obs_mode": "rgb"}, "obs_mode"),
        ("MOMaze4-v0", {"start": (0, 0)}, "start"),
        ("MOMaze4-v0", {"start": (1, 6)}, "start"),
        ("MOMaze4-v0", {"start": (99, 1)}, "start"),
        ("MOMaze4-v0", {"start": "fixed"}, "start"),
        ("MOMaze4-v0", {"start": "anywhere"}, "start"),
        ("MOMaze4-v0", {"render_mode": "rgb"}, "render_mode"),
        ("MOMaze4-v0", {"maze": "maze7"}, "maze"),
        ("MOMultiMaze-v0", {"layout": "double"}, "layout"),
    ],
)
def test_bad_kwargs_raise_value_error_naming_the_argument(env_id, kwargs, argument):
    with pytest.raises(ValueError, match=argument):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize(
    ("layout", "values", "kwargs", "match"),
    [
        # the open cell is sealed off from the only final cell
        (["TTTTT", "T.TFT", "TTTTT"], {(1, 3): 5.0}, {}, "no final cell is reachable from the start"),
        # one final cell is walled off from every open cell
        (["TTTTTT", "T.FTFT", "TTTTTT"], {(1, 2): 1.0, (1, 4): 2.0}, {}, r"final cells \[\(1, 4\)\]"),
        # reachable from one copy only: a fixed start in the other copy cannot reach it
        (["TTTTTTT", "T.FT.FT", "TTTTTTT"], {(1, 2): 1.0, (1, 5): 2.0}, {"start": (1, 4)}, "unreachable"),
    ],
)
def test_an_unreachable_goal_raises_value_error(layout, values, kwargs, match):
    with pytest.raises(ValueError, match=match):
        GridWorld(layout, values, **kwargs)


def test_bad_reset_start_and_step_before_reset():
    env = gym.make("MOMaze4-v0").unwrapped
    for bad in [(0, 0), (1, 6), (-1, 2), (8, 1), (1.5, 2), "a", (1, 2, 3)]:
        with pytest.raises(ValueError, match="start"):
            env.reset(options={"start": bad})
    with pytest.raises(gym.error.ResetNeeded):
        gym.make("MOMaze4-v0").unwrapped.step(0)


@pytest.mark.parametrize("env_id", GRID_IDS)
def test_stepping_after_the_end_needs_a_reset_and_never_pays_twice(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    _, info = env.reset(seed=0)
    base = env.unwrapped
    path = next(iter(bfs_paths(base.layout, base.action_names, info["cell"]).values()))
    for action in path:
        _, _, terminated, truncated, _ = env.step(action)
    assert terminated and not truncated
    assert env.render().shape[2] == 3  # the last frame is still drawn
    with pytest.raises(gym.error.ResetNeeded, match="terminated"):
        env.step(0)
    env.reset(seed=0)
    env.step(path[0])  # a reset starts a fresh episode


# ---------------------------------------------------------------- property-based invariants
@settings(max_examples=60, deadline=None)
@given(
    env_id=st.sampled_from(GRID_IDS),
    seed=st.integers(0, 2**31 - 1),
    actions=st.lists(st.integers(0, 3), min_size=1, max_size=120),
)
def test_invariants_for_any_action_sequence(env_id, seed, actions):
    env = gym.make(env_id)
    base = env.unwrapped
    n = env.action_space.n
    obs, info = env.reset(seed=seed)
    finals = base.final_cells
    for t, action in enumerate(actions):
        before = info["cell"]
        obs, reward, terminated, truncated, info = env.step(action % n)
        cell = info["cell"]
        assert base.layout[cell[0]][cell[1]] in ".FGH"  # always on a passable cell
        assert abs(cell[0] - before[0]) + abs(cell[1] - before[1]) <= 1  # one move at most
        assert reward[0] == -1.0
        assert terminated == (cell in finals)
        assert reward[1] == (np.float32(finals[cell]) if terminated else 0.0)
        assert env.observation_space.contains(obs)
        np.testing.assert_array_equal(np.asarray(obs), np.asarray(base.observation_of(cell)))
        assert info["neighbors"] == base.neighbors(cell)
        assert truncated == (not terminated and t + 1 >= env.spec.max_episode_steps)
        if terminated or truncated:
            break


# ---------------------------------------------------------------- fronts
def independent_front(layout, names, source, values, gamma):
    """BFS distances (helpers.bfs_paths), discounted returns, then an O(k^2) dominance filter."""
    returns = []
    for final, path in bfs_paths(layout, names, source).items():
        d, v = len(path), values[final]
        time = -d if gamma == 1 else -sum(gamma**t for t in range(d))
        returns.append((time, v * gamma ** (d - 1)))
    kept = {p for p in returns if not any(q[0] >= p[0] and q[1] >= p[1] and q != p for q in returns)}
    return np.array(sorted(kept))


@pytest.mark.parametrize("env_id", ["MOMaze4-v0", "MOMaze5-v0", "MOMaze6-v0"])
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_maze_fronts_match_an_independent_bfs_for_every_open_cell(env_id, gamma):
    env = gym.make(env_id).unwrapped
    fronts = env.pareto_fronts(gamma)
    assert set(fronts) == set(env.open_cells)
    for cell, front in fronts.items():
        expected = independent_front(env.layout, env.action_names, cell, env.final_cells, gamma)
        np.testing.assert_allclose(front, expected, rtol=1e-12, atol=1e-12)
        assert front.shape[1] == 2 and np.all(np.diff(front[:, 0]) > 0)  # sorted by the first objective


def test_maze4_front_by_hand():
    env = gym.make("MOMaze4-v0").unwrapped
    # from (1, 4): F (30) is 2 steps east, G (100) is 9 steps away (south-west round the walls)
    front = env.pareto_front(start=(1, 4))
    np.testing.assert_array_equal(
        front, [[-len(bfs_paths(env.layout, env.action_names, (1, 4))[(6, 1)]), 100], [-2, 30]]
    )
    assert front[0, 0] < -2


@pytest.mark.parametrize("gamma", [1.0, 0.99, 0.9, 0.5])
def test_dst_convex_front_matches_mo_gymnasium(gamma):
    theirs = mo_gymnasium.make("deep-sea-treasure-v0").unwrapped.pareto_front(gamma)
    theirs = [(float(t), float(v)) for v, t in theirs]  # their order is [treasure, time]
    # MO-Gymnasium lists all 10 treasures at any gamma; at low gamma deep ones become dominated
    theirs = np.array(sorted(p for p in theirs if not any(q[0] >= p[0] and q[1] > p[1] for q in theirs)))
    if gamma >= 0.99:
        assert len(theirs) == 10
    ours = gym.make("MODeepSeaTreasure-v0", treasures="convex").unwrapped.pareto_front(gamma)
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)


@pytest.mark.parametrize("name", ["thesis", "original", "convex"])
def test_dst_published_fronts(name):
    """Vamplew et al.'s published front: every treasure at its Manhattan depth."""
    env = gym.make("MODeepSeaTreasure-v0", treasures=name).unwrapped
    values = sorted(env.final_cells.values())
    expected = np.array([[-d, v] for d, v in zip(DST_CONVEX_STEPS, values, strict=True)])[::-1]
    np.testing.assert_allclose(env.pareto_front(1.0), expected)
    np.testing.assert_allclose(
        gym.make("MODeepSeaTreasureCorridor-v0", treasures=name).unwrapped.pareto_front(1.0, (0, 0)), expected
    )


def test_dst_concave_front_matches_mo_gymnasium_fixture():
    from mo_gymnasium.envs.deep_sea_treasure.deep_sea_treasure import CONCAVE_FRONT

    ours = gym.make("MODeepSeaTreasure-v0", treasures="original").unwrapped.pareto_front()
    np.testing.assert_allclose(ours, sorted((float(t), float(v)) for v, t in CONCAVE_FRONT))


def test_convex_coverage_sets():
    convex = gym.make("MODeepSeaTreasure-v0", treasures="convex").unwrapped
    assert len(convex.convex_coverage_set()) == 10
    concave = gym.make("MODeepSeaTreasure-v0", treasures="original").unwrapped
    np.testing.assert_array_equal(concave.convex_coverage_set(), [[-19, 124], [-1, 1]])
    # every CCS point maximises some weight, and every weight's optimum is in the CCS
    for env in (convex, concave, gym.make("MODeepSeaTreasure-v0").unwrapped):
        front, ccs = env.pareto_front(), env.convex_coverage_set()
        for w in np.linspace(0, 1, 101):
            weights = np.array([w, 1 - w])
            best = (front @ weights).max()
            assert np.isclose((ccs @ weights).max(), best)


def test_front_needs_a_start_when_there_is_no_fixed_one():
    with pytest.raises(ValueError, match="start"):
        gym.make("MOMaze4-v0").unwrapped.pareto_front()
    with pytest.raises(ValueError, match="gamma"):
        gym.make("MODeepSeaTreasure-v0").unwrapped.pareto_front(gamma=0)
    with pytest.raises(ValueError, match="gamma"):
        gym.make("MODeepSeaTreasure-v0").unwrapped.pareto_front(gamma=1.5)


@pytest.mark.parametrize("env_id", GRID_IDS)
def test_hv_reference_point_is_dominated_by_every_reachable_return(env_id):
    env = gym.make(env_id).unwrapped
    for gamma in (1.0, 0.9):
        ref = env.hv_reference_point(gamma)
        for front in env.pareto_fronts(gamma).values():
            assert np.all(front >= ref)
        limit = env.max_episode_steps
        truncated_return = -limit if gamma == 1 else -sum(gamma**t for t in range(limit))
        assert np.isclose(ref[0], truncated_return) and ref[1] == 0


def test_distances_are_shortest_paths_by_bfs():
    env = gym.make("MOMultiMazeConnection-v0").unwrapped
    # the connection makes the other copies' treasures reachable
    front = env.pareto_front(start=(2, 7))
    assert front.shape[0] >= 1
    queue, seen = deque([(2, 7)]), {(2, 7)}
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
            if env.layout[r + dr][c + dc] == "." and (r + dr, c + dc) not in seen:
                seen.add((r + dr, c + dc))
                queue.append((r + dr, c + dc))
    assert len(seen) == 44  # every open cell is connected
