"""Pareto Q-learning: kernels, spaces, fronts learned per cell, invariants, tracking and persistence.

The slow acceptance check on MO-Gymnasium's deep-sea-treasure-v0 is in ``test_pql_slow.py``.
"""

from __future__ import annotations

import itertools
import subprocess
import sys

import gymnasium as gym
import mo_gymnasium as mo_gym
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import _pareto as pareto
from agents import pql as pql_module
from agents.lcs import backend
from agents.pql import ParetoQLearning, ParetoQLearningConfig
from mo_lcs_envs.evaluation import evaluate
from mo_lcs_envs.evaluation.hypervolume import hypervolume as reference_hypervolume


# ------------------------------------------------------------------------------------------ small envs
class Chain(gym.Env):
    """A deterministic chain with Discrete observations that starts in state 3 (not 0).

    From state s, action 0 ends the episode with reward (s, -1) ("take the treasure here"), action 1
    moves to s + 1 with reward (0, -1); the last state must end. Front from the start: every
    (s * gamma^k, -sum gamma^i) for k = s - 3.
    """

    def __init__(self, n: int = 7, start: int = 3, reward_dim: int = 2) -> None:
        self.n, self.start, self.reward_dim = n, start, reward_dim
        self.observation_space = spaces.Discrete(n)
        self.action_space = spaces.Discrete(2)
        self.s = start

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = self.start
        return self.s, {}

    def step(self, action):
        extra = [float(self.s % 2)] if self.reward_dim == 3 else []
        if int(action) == 0 or self.s == self.n - 1:
            return self.s, np.array([float(self.s), -1.0, *extra]), True, False, {}
        self.s += 1
        return self.s, np.array([0.0, -1.0, *extra]), False, False, {}

    def front(self, gamma: float) -> np.ndarray:
        points = []
        for k, s in enumerate(range(self.start, self.n)):
            points.append([s * gamma**k, -sum(gamma**i for i in range(k + 1))])
        return pareto.non_dominated(np.array(points))


class NoisyBandit(gym.Env):
    """Three steps, two actions, Gaussian vector rewards: for the running-mean invariant.

    The observation is the step index, so the state graph is acyclic and the sets stay small (with
    noisy rewards in a recurrent state, Pareto Q-learning's sets keep growing: see docs/agents/pql.md).
    """

    def __init__(self) -> None:
        self.observation_space = spaces.MultiDiscrete([4])
        self.action_space = spaces.Discrete(2, start=1)
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.array([self.t]), {}

    def step(self, action):
        reward = self.np_random.normal([float(action), -float(self.t)], 1.0)
        self.t += 1
        return np.array([self.t]), reward, self.t >= 3, False, {}


def make(agent_env: gym.Env, seed: int = 0, **config) -> ParetoQLearning:
    return ParetoQLearning(
        agent_env.observation_space,
        agent_env.action_space,
        reward_dim=2,
        config=ParetoQLearningConfig(**config),
        seed=seed,
    )


def learn_until_exact(agent, env, fronts, chunk=50, limit=3000) -> int | None:
    """Learn in chunks until every ``start -> front`` is predicted exactly; the problems it took."""
    done = 0
    while done < limit:
        agent.learn(env, chunk)
        done += chunk
        if all(_same(agent.predict_front(obs), front) for obs, front in fronts):
            return done
    return None


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-9)


def cell_fronts(env: gym.Env, gamma: float) -> list[tuple[np.ndarray, np.ndarray]]:
    u = env.unwrapped
    cells = u.open_cells if u.fixed_start is None else [u.fixed_start]
    return [(np.asarray(u.observation_of(c)), u.pareto_front(gamma, start=c)) for c in cells]


def stored_sets(agent: ParetoQLearning):
    for s in range(agent.n_states):
        for b in range(agent.n_actions):
            if agent.counts[s, b]:
                yield agent.nd[s, b, : agent.nd_len[s, b]]


def is_non_dominated(points: np.ndarray) -> bool:
    # no row weakly dominates another (dominated or duplicate)
    return not any(np.all(points[j] >= points[i]) for i, j in itertools.permutations(range(len(points)), 2))


# ------------------------------------------------------------------------------------------ kernels
points_2d = st.lists(st.tuples(st.integers(-6, 6), st.integers(-6, 6)), min_size=0, max_size=25).map(
    lambda rows: np.array(rows, dtype=np.float64).reshape(-1, 2)
)
points_3d = st.lists(
    st.tuples(st.integers(-3, 3), st.integers(-3, 3), st.integers(-3, 3)), min_size=0, max_size=20
).map(lambda rows: np.array(rows, dtype=np.float64).reshape(-1, 3))


def python_form(kernel):
    """A kernel as Python runs it: numba's dispatcher keeps the plain function as ``py_func``."""
    return getattr(kernel, "py_func", kernel)


def brute_non_dominated(points: np.ndarray) -> set[tuple[float, ...]]:
    rows = {tuple(p) for p in points}
    return {p for p in rows if not any(all(q[k] >= p[k] for k in range(len(p))) and q != p for q in rows)}


@settings(max_examples=200, deadline=None)
@given(st.one_of(points_2d, points_3d))
def test_nd_filter_matches_brute_force_on_both_paths(points):
    for fn in (pareto.nd_filter, python_form(pareto.nd_filter)):
        out = np.zeros_like(points)
        count = fn(points, len(points), out)
        kept = out[:count]
        assert {tuple(p) for p in kept} == brute_non_dominated(points)
        assert len({tuple(p) for p in kept}) == count  # distinct
        assert np.all(np.diff(kept[:, 0]) <= 0) if count else True  # first objective descending


@settings(max_examples=200, deadline=None)
@given(points_2d, st.tuples(st.integers(-7, 0), st.integers(-7, 0)))
def test_hypervolume_2d_is_exact(points, ref):
    ref = np.array(ref, dtype=np.float64)
    expected = reference_hypervolume(points, ref) if len(points) else 0.0
    for fn in (pareto.hypervolume_2d, python_form(pareto.hypervolume_2d)):
        assert fn(points, len(points), ref) == pytest.approx(expected, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.one_of(points_2d, points_3d), st.randoms(use_true_random=False))
def test_non_dominated_is_the_brute_force_set_in_one_canonical_order(points, rng):
    kept = pareto.non_dominated(points)
    assert {tuple(p) for p in kept} == brute_non_dominated(points) and len(kept) == len(set(map(tuple, kept)))
    assert [tuple(p) for p in kept] == sorted(tuple(p) for p in kept)  # lexicographic
    shuffled = points[rng.sample(range(len(points)), len(points))]
    np.testing.assert_array_equal(pareto.non_dominated(shuffled), kept)  # same set, same array
    assert pareto.is_non_dominated(kept) and (pareto.is_non_dominated(points) == (len(kept) == len(points)))


@settings(max_examples=100, deadline=None)
@given(st.one_of(points_2d, points_3d))
def test_set_hypervolume_matches_the_evaluation_hypervolume(points):
    ref = np.full(points.shape[1], -4.0)
    assert pareto.hypervolume(points, ref) == pytest.approx(reference_hypervolume(points, ref), abs=1e-9)


def test_hypervolume_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="ref"):
        pareto.hypervolume(np.zeros((2, 3)), np.zeros(2))


def test_hypervolume_of_the_published_deep_sea_treasure_front():
    env = mo_gym.make("deep-sea-treasure-v0")
    front = np.array(env.unwrapped.pareto_front(gamma=0.99))
    assert pareto.hypervolume(front, [0.0, -25.0]) == pytest.approx(360.40, abs=0.005)


# ------------------------------------------------------------------------------------------ config and spaces
def test_config_is_frozen_and_validated():
    config = ParetoQLearningConfig()
    with pytest.raises(dataclasses_frozen_error()):
        config.gamma = 0.5  # type: ignore[misc]
    assert config.replace(gamma=0.5).gamma == 0.5
    for bad in ({"gamma": 1.5}, {"epsilon": -0.1}, {"scoring": "volume"}, {"epsilon_decay_steps": -1}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ParetoQLearningConfig(**bad)
    assert ParetoQLearningConfig(ref_point=[0, -25]).ref_point == (0.0, -25.0)


def dataclasses_frozen_error():
    import dataclasses

    return dataclasses.FrozenInstanceError


@pytest.mark.parametrize(
    "space",
    [
        spaces.Box(0.0, 1.0, (2,)),
        spaces.Dict({"a": spaces.Discrete(2)}),
        spaces.Tuple((spaces.Discrete(2),)),
        spaces.Text(5),
    ],
    ids=lambda s: type(s).__name__,
)
def test_unsupported_observation_space_is_a_type_error_naming_it(space):
    with pytest.raises(TypeError, match=type(space).__name__):
        ParetoQLearning(space, spaces.Discrete(2), reward_dim=2)


def test_unsupported_action_space_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="MultiDiscrete"):
        ParetoQLearning(spaces.Discrete(3), spaces.MultiDiscrete([2, 2]), reward_dim=2)


def test_hypervolume_scoring_with_three_objectives_says_what_to_use():
    with pytest.raises(NotImplementedError, match="cardinality"):
        ParetoQLearning(spaces.Discrete(3), spaces.Discrete(2), reward_dim=3)


def test_three_objectives_learn_with_cardinality_scoring():
    env = Chain(reward_dim=3)
    agent = ParetoQLearning(
        env.observation_space,
        env.action_space,
        reward_dim=3,
        config=ParetoQLearningConfig(scoring="cardinality"),
        seed=0,
    )
    agent.learn(env, 300)
    front = agent.predict_front(3)
    assert front.shape[1] == 3 and is_non_dominated(front)
    assert len(front) == 4  # states 3..6: all distinct in (treasure, time, parity)


# ------------------------------------------------------------------------------------------ fronts
@pytest.mark.parametrize("scoring", ["hypervolume", "cardinality"])
def test_discrete_chain_front_from_a_start_that_is_not_state_0(scoring):
    env = Chain()
    agent = make(env, scoring=scoring, gamma=0.9)
    assert learn_until_exact(agent, env, [(3, env.front(0.9))], chunk=20, limit=1000)
    assert len(agent.predict_front(0)) == 0  # never observed: nothing predicted
    assert agent.act(0) == 0


def test_our_deep_sea_treasure_front_exactly():
    env = gym.make("MODeepSeaTreasure-v0")
    agent = make(env, gamma=0.9, seed=1)
    assert learn_until_exact(agent, env, cell_fronts(env, 0.9), chunk=100, limit=6000)


@pytest.mark.parametrize("env_id", ["MOMaze4-v0", "MOMultiMaze-v0"])
@pytest.mark.parametrize("seed", [0, 1])
def test_maze_fronts_in_every_cell(env_id, seed):
    env = gym.make(env_id, obs_mode="position")
    agent = make(env, gamma=0.9, seed=seed)
    fronts = cell_fronts(env, 0.9)
    assert len(fronts) == len(env.unwrapped.open_cells)
    assert learn_until_exact(agent, env, fronts, chunk=50, limit=1500)
    # and through the evaluation protocol: the greedy linear policies are optimal in every cell
    metrics = evaluate(agent, gym.make(env_id, obs_mode="position"), gamma=0.9)
    assert metrics["op"] == 1.0
    assert metrics["thv_ratio"] == pytest.approx(1.0)
    assert metrics["front_recall"] == 1.0


def test_mo_gymnasium_integer_box_observations():
    env = mo_gym.make("deep-sea-treasure-v0")
    assert isinstance(env.observation_space, spaces.Box) and env.observation_space.dtype == np.int32
    agent = make(env, gamma=0.99, ref_point=(0.0, -25.0))
    history = agent.learn(env, 200)
    start, _ = env.reset(seed=0)
    front = agent.predict_front(start)
    assert len(front) >= 1 and is_non_dominated(front)
    assert _same(agent.predict_front([0, 0]), front)  # any int sequence hashes the same
    assert len(history.steps) == 200 and agent.t == sum(history.steps)


# ------------------------------------------------------------------------------------------ invariants
@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**16), st.sampled_from(["MOMaze4-v0", "MODeepSeaTreasure-v0"]))
def test_every_stored_set_is_non_dominated(seed, env_id):
    env = gym.make(env_id, obs_mode="position")
    agent = make(env, seed=seed, gamma=0.9)
    agent.learn(env, 30)
    for points in stored_sets(agent):
        assert len(points) >= 1 and is_non_dominated(points)


class Recorder(gym.Wrapper):
    """Keeps every (observation, action, reward) the agent experienced."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.seen: dict[tuple[int, int], list[np.ndarray]] = {}

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.obs = obs
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.seen.setdefault((int(np.asarray(self.obs)[0]), int(action)), []).append(np.array(reward))
        self.obs = obs
        return obs, reward, terminated, truncated, info


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**16), st.integers(1, 40))
def test_mean_reward_is_the_running_mean_of_what_was_observed(seed, problems):
    env = Recorder(NoisyBandit())
    agent = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, seed=seed)
    agent.learn(env, problems)
    assert sum(len(v) for v in env.seen.values()) == agent.t
    for (s, action), rewards in env.seen.items():
        assert agent.count([s], action) == len(rewards)
        np.testing.assert_allclose(
            agent.mean_reward([s], action), np.mean(rewards, axis=0), rtol=1e-12, atol=1e-12
        )
    for points in stored_sets(agent):
        assert is_non_dominated(points)


def test_q_set_is_mean_reward_plus_discounted_nd_set():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    agent = make(env, gamma=0.9)
    agent.learn(env, 100)
    obs, _ = env.reset(seed=3)
    for action in range(4):
        q = agent.q_set(obs, action)
        np.testing.assert_array_equal(q, agent.mean_reward(obs, action) + 0.9 * agent.nd_set(obs, action))


# ------------------------------------------------------------------------------------------ tracking
def follow(
    agent: ParetoQLearning, env: gym.Env, target: np.ndarray, gamma: float, options=None, update="set"
):
    obs, _ = env.reset(options=options)
    ret, discount = np.zeros(2), 1.0
    while True:
        action, nxt = agent.track(obs, target, return_next=True)
        obs, reward, terminated, truncated, _ = env.step(action)
        ret += discount * np.asarray(reward, dtype=np.float64)
        discount *= gamma
        target = nxt if update == "set" else (target - np.asarray(reward, dtype=np.float64)) / gamma
        if terminated or truncated:
            return ret


@pytest.mark.parametrize("update", ["set", "reward"])
def test_track_follows_every_front_point_exactly(update):
    env = gym.make("MODeepSeaTreasure-v0")
    agent = make(env, gamma=0.9, seed=1)
    fronts = cell_fronts(env, 0.9)
    assert learn_until_exact(agent, env, fronts, chunk=100, limit=6000)
    ((_, front),) = fronts
    for point in front:
        np.testing.assert_allclose(follow(agent, env, point, 0.9, update=update), point, rtol=0, atol=1e-9)


def test_track_follows_front_points_from_every_maze_cell():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    agent = make(env, gamma=0.9, seed=0)
    assert learn_until_exact(agent, env, cell_fronts(env, 0.9))
    for cell in env.unwrapped.open_cells:
        for point in env.unwrapped.pareto_front(0.9, start=cell):
            got = follow(agent, env, point, 0.9, options={"start": cell})
            np.testing.assert_allclose(got, point, rtol=0, atol=1e-9)


# ------------------------------------------------------------------------------------------ learn / act API
def test_learn_in_chunks_continues_and_reports_steps():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    agent = make(env)
    first = agent.learn(env, 7)
    second = agent.learn(env, 5)
    assert len(first.steps) == 7 and len(second.steps) == 5
    assert agent.t == first.total_steps + second.total_steps and agent.episodes == 12
    assert all(1 <= n <= 50 for n in first.steps + second.steps)
    assert len(first.returns[0]) == 2 and len(first.epsilon) == 7
    stopped = agent.learn(env, 10, callback=lambda a, problem, h: problem < 2)
    assert len(stopped) == 3


def test_learn_checks_the_env_spaces():
    agent = make(gym.make("MOMaze4-v0", obs_mode="position"))
    with pytest.raises(ValueError, match="spaces"):
        agent.learn(gym.make("MODeepSeaTreasure-v0"), 1)


def test_act_validates_weights_and_handles_unseen_states():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    agent = make(env)
    assert agent.act(np.array([1, 1]), np.array([0.5, 0.5])) == 0  # never seen
    with pytest.raises(ValueError, match="2 entries"):
        agent.act(np.array([1, 1]), [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="2 entries"):
        agent.track(np.array([1, 1]), [1.0])


def test_harness_builds_and_runs_it():
    from mo_lcs_envs.benchmark.agents_registry import build_from_class

    env = gym.make("MOMaze4-v0", obs_mode="position")
    agent = build_from_class(ParetoQLearning, env, 3, {"gamma": 0.9}, baseline=True)
    assert isinstance(agent, ParetoQLearning) and agent.reward_dim == 2 and agent.config.gamma == 0.9
    history = agent.learn(env, 5)
    assert len(history.steps) == 5
    assert agent.act(env.reset(seed=0)[0], np.array([0.1, 0.9])) in range(4)


@pytest.mark.skipif(not backend.numba_selected(), reason="without numba both sides are the Python path")
def test_numba_and_python_paths_learn_identically(monkeypatch):
    env = gym.make("MOMaze4-v0", obs_mode="position")
    compiled = make(env, seed=5)
    compiled_history = compiled.learn(env, 40)
    for name in ("_update", "_scores", "argmax_random", "_greedy_linear", "nd_filter", "hypervolume_2d"):
        monkeypatch.setattr(pql_module, name, getattr(pql_module, name).py_func)
    plain = make(env, seed=5)
    plain_history = plain.learn(env, 40)
    assert plain_history.steps == compiled_history.steps
    np.testing.assert_array_equal(plain.nd, compiled.nd)
    np.testing.assert_array_equal(plain.rmean, compiled.rmean)


def test_agents_do_not_import_the_envs():
    code = "import sys, agents.pql, agents.q_learning; assert 'mo_lcs_envs' not in sys.modules, 'imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


# ------------------------------------------------------------------------------------------ persistence
def test_save_load_continues_learning_identically(tmp_path):
    config = {"gamma": 0.9, "epsilon_decay_steps": 2000}
    env = gym.make("MOMultiMaze-v0", obs_mode="position")
    agent = make(env, seed=11, **config)
    agent.learn(env, 30)
    path = tmp_path / "pql.npz"
    agent.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["pql.npz"]  # the temporary file is gone
    loaded = ParetoQLearning.load(path)
    assert loaded.config == agent.config and loaded.t == agent.t and loaded.n_states == agent.n_states
    for obs, _ in cell_fronts(env, 0.9):
        assert _same(loaded.predict_front(obs), agent.predict_front(obs))
    ours = agent.learn(gym.make("MOMultiMaze-v0", obs_mode="position"), 40)
    theirs = loaded.learn(gym.make("MOMultiMaze-v0", obs_mode="position"), 40)
    assert ours.steps == theirs.steps
    np.testing.assert_array_equal(np.array(ours.returns), np.array(theirs.returns))
    n = agent.n_states
    np.testing.assert_array_equal(agent.nd[:n, :, : agent.nd.shape[2]], loaded.nd[:n, :, : agent.nd.shape[2]])
    np.testing.assert_array_equal(agent.counts[:n], loaded.counts[:n])
    assert agent.rng.bit_generator.state == loaded.rng.bit_generator.state


def test_save_load_keeps_discrete_observations_and_action_start(tmp_path):
    env = NoisyBandit()
    agent = ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, seed=0)
    agent.learn(env, 10)
    agent.save(tmp_path / "a.npz")
    loaded = ParetoQLearning.load(tmp_path / "a.npz")
    assert loaded.action_space == env.action_space and loaded.observation_space == env.observation_space
    assert loaded.count([0], 1) == agent.count([0], 1) > 0

    chain = Chain()
    agent = make(chain)
    agent.learn(chain, 20)
    agent.save(tmp_path / "b.npz")
    assert _same(ParetoQLearning.load(tmp_path / "b.npz").predict_front(3), agent.predict_front(3))


def test_load_rejects_truncated_and_foreign_files(tmp_path):
    env = gym.make("MOMaze4-v0", obs_mode="position")
    agent = make(env)
    agent.learn(env, 5)
    good = tmp_path / "good.npz"
    agent.save(good)
    data = good.read_bytes()
    (tmp_path / "truncated.npz").write_bytes(data[: len(data) // 2])
    (tmp_path / "noise.npz").write_bytes(b"not an npz at all")
    np.savez(tmp_path / "foreign.npz", x=np.arange(3))
    for name in ("truncated.npz", "noise.npz", "foreign.npz"):
        with pytest.raises(ValueError, match=str(tmp_path / name)):
            ParetoQLearning.load(tmp_path / name)
    from agents.q_learning import QLearning

    QLearning(env.observation_space, env.action_space).save(tmp_path / "q.npz")
    with pytest.raises(ValueError, match="QLearning agent, not a ParetoQLearning"):
        ParetoQLearning.load(tmp_path / "q.npz")
    with pytest.raises(FileNotFoundError):
        ParetoQLearning.load(tmp_path / "missing.npz")
