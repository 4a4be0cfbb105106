"""ParetoXCS (thesis ch 3): set distances, A1/A2, the chapter-3 invariants, save/load, smoke runs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import ParetoXCS, ParetoXCSConfig
from agents._pareto import hypervolume, is_non_dominated, non_dominated
from agents.lcs import backend
from agents.lcs.pareto_sets import set_distance

GAMMA = 0.9
ONE = np.ones(2)


# ---------------------------------------------------------------------------------------------- sets
def test_set_distances_by_hand():
    a = np.array([[0.0, 0.0], [3.0, 4.0]])
    b = np.array([[0.0, 1.0], [6.0, 8.0]])
    # pairwise: (0,0)-(0,1) = 1, (0,0)-(6,8) = 10, (3,4)-(0,1) = sqrt(18), (3,4)-(6,8) = 5
    assert set_distance("single", a, b, ONE) == pytest.approx(1.0)
    assert set_distance("complete", a, b, ONE) == pytest.approx(10.0)
    # centroids (1.5, 2) and (3, 4.5): sqrt(1.5^2 + 2.5^2)
    assert set_distance("core", a, b, ONE) == pytest.approx(np.sqrt(1.5**2 + 2.5**2))
    assert set_distance("jaccard", a, b, ONE) == pytest.approx(1.0)  # nothing shared
    c = np.array([[0.0, 0.0], [6.0, 8.0], [9.0, 9.0]])
    assert set_distance("jaccard", a, c, ONE) == pytest.approx(1 - 1 / 4)  # |{(0,0)}| / 4 distinct
    assert set_distance("jaccard", a, a, ONE) == 0.0
    assert set_distance("single", a, a, ONE) == 0.0
    assert set_distance("complete", a, a, ONE) == pytest.approx(5.0)  # the set's diameter
    # objectives are divided by the payoff range before the Euclidean distance
    assert set_distance("single", a, b, np.array([1.0, 2.0])) == pytest.approx(0.5)
    # Jaccard's tolerance is a share of the range
    near = a + np.array([1e-8, 0.0])
    assert set_distance("jaccard", a, near, ONE, tol=1e-6) == 0.0
    assert set_distance("jaccard", a, near, ONE, tol=0.0) == 1.0
    with pytest.raises(ValueError, match="distance"):
        set_distance("hausdorff", a, b, ONE)


def test_non_dominated_and_hypervolume():
    pts = np.array([[-1.0, 30.0], [-5.0, 50.0], [-6.0, 40.0], [-1.0, 30.0], [-2.0, 10.0]])
    assert non_dominated(pts).tolist() == [[-5.0, 50.0], [-1.0, 30.0]]
    assert is_non_dominated(np.array([[-5.0, 50.0], [-1.0, 30.0]]))
    assert not is_non_dominated(pts)
    # (3,1) and (1,3) from (0,0): 3 + 3 - 1
    assert hypervolume(np.array([[3.0, 1.0], [1.0, 3.0]]), np.zeros(2)) == pytest.approx(5.0)
    assert hypervolume(np.array([[-1.0, -1.0]]), np.zeros(2)) == 0.0
    cube = np.array([[1.0, 1.0, 1.0], [2.0, 0.5, 0.5]])
    assert hypervolume(cube, np.zeros(3)) == pytest.approx(1.0 + 2 * 0.25 - 0.25)


def _agent(selection: str = "A2", **changes) -> ParetoXCS:
    config = ParetoXCSConfig.thesis_maze(selection=selection, **changes)
    return ParetoXCS(spaces.MultiBinary(4), spaces.Discrete(3), reward_dim=2, config=config, seed=0)


def test_a1_and_a2_selection():
    sets = {
        0: np.array([[1.0, 1.0], [0.0, 2.0], [2.0, 0.0]]),  # three vectors, hypervolume 6 from (-1, -1)
        1: np.array([[3.0, 3.0]]),  # one vector, hypervolume 16
        2: np.array([[0.5, 0.5], [0.0, 1.0]]),  # two vectors, hypervolume 0.5 * 1.5 + 1 * 2
    }
    a1, a2 = _agent("A1").core, _agent("A2").core
    a2.lo[:] = 0.0
    a2.hi[:] = 10.0
    assert a2.reference().tolist() == [-1.0, -1.0]
    assert a1.scores(sets) == {0: 3.0, 1: 1.0, 2: 2.0}
    assert a1.greedy(sets, random_ties=False) == 0
    assert a2.scores(sets) == pytest.approx({0: 6.0, 1: 16.0, 2: 2.75})
    assert a2.greedy(sets, random_ties=False) == 1


def test_config_preset_and_validation():
    cfg = ParetoXCSConfig.thesis_maze()
    assert (cfg.n, cfg.chi, cfg.mu, cfg.epsilon_0, cfg.theta_del, cfg.theta_sub) == (
        6000,
        0.8,
        0.001,
        0.05,
        200,
        20,
    )
    assert (cfg.do_ga_subsumption, cfg.theta_ga, cfg.gamma) == (False, 500, 0.9)
    assert ParetoXCSConfig.thesis_maze(distance="jaccard", selection="A1").distance == "jaccard"
    for bad in ({"distance": "hausdorff"}, {"selection": "A3"}, {"ga_selection": "A2"}, {"beta": 0.0}):
        with pytest.raises(ValueError):
            ParetoXCSConfig(**bad)
    with pytest.raises(Exception, match=r"frozen|cannot assign"):
        cfg.n = 3  # type: ignore[misc]


# ------------------------------------------------------------------------------------------ invariants
class RandomChain(gym.Env):
    """A small stochastic MORL env: 4 states seen one-hot, random moves and integer reward vectors,
    episodes end at random (no time limit, so every transition is learned from). Records every reward
    per (state, action). (One-hot bits, not ``Discrete``: the ternary kernels are compiled already.)"""

    def __init__(self, p_end: float = 0.3) -> None:
        self.observation_space = spaces.MultiBinary(4)
        self.action_space = spaces.Discrete(3)
        self.p_end = p_end
        self.seen: dict[tuple[int, int], list[np.ndarray]] = {}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = int(self.np_random.integers(4))
        return self._obs(), {}

    def _obs(self) -> np.ndarray:
        return np.eye(4, dtype=np.int8)[self.s]

    def step(self, action):
        r = self.np_random.integers(-3, 4, size=2).astype(np.float64)
        self.seen.setdefault((self.s, int(action)), []).append(r)
        self.s = int(self.np_random.integers(4))
        return self._obs(), r, bool(self.np_random.random() < self.p_end), False, {}


def _tabular(seed: int, selection: str = "A2", distance: str = "core") -> ParetoXCS:
    """Specific conditions and no GA: one classifier per (state, action), as in a table."""
    config = ParetoXCSConfig.thesis_maze(selection=selection, distance=distance, theta_ga=10**9, mu=0.0)
    return ParetoXCS(spaces.MultiBinary(4), spaces.Discrete(3), reward_dim=2, config=config, seed=seed)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), selection=st.sampled_from(["A1", "A2"]))
def test_reward_mean_is_the_running_mean_of_the_rewards(seed, selection):
    env = RandomChain()
    agent = _tabular(seed, selection)
    agent.learn(env, 40)
    pop = agent.core.pop
    slots = pop.active()
    assert len(slots) == 12
    for s in slots:
        state, action = agent.core.rep.text(pop.cond_a[s], pop.cond_b[s]).index("1"), int(pop.action[s])
        rewards = env.seen.get((state, action), [])
        assert pop.exp[s] == len(rewards)
        if rewards:
            assert np.allclose(pop.p[s], np.mean(rewards, axis=0), rtol=0, atol=1e-12)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10**6),
    distance=st.sampled_from(["single", "complete", "core", "jaccard"]),
    selection=st.sampled_from(["A1", "A2"]),
)
def test_every_stored_set_is_non_dominated(seed, distance, selection):
    env = gym.make("MOMaze4-v0")
    config = ParetoXCSConfig.thesis_maze(distance=distance, selection=selection, p_hash=0.2, mu=0.05,
                                         theta_ga=20, n=300)  # fmt: skip
    agent = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    agent.learn(env, 15)
    core = agent.core
    assert set(core.table) == set(core.pop.uid[core.pop.active()].tolist())
    for rule in core.table.values():
        assert is_non_dominated(rule.pred)
        assert len(rule.nd) == len(rule.err) == len(rule.cnt) <= config.history_size
        for nd in rule.nd:
            assert is_non_dominated(nd)
    for obs in range(3):
        o, _ = env.reset(seed=obs)
        for s in agent.prediction_sets(o).values():
            assert is_non_dominated(s)


def _learned_maze(problems: int = 500, seed: int = 0) -> tuple[gym.Env, ParetoXCS]:
    env = gym.make("MOMaze4-v0")
    config = ParetoXCSConfig.thesis_maze(distance="core", selection="A2", mu=0.0)
    agent = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=config, seed=seed)
    agent.learn(env, problems)
    return env, agent


def test_track_follows_every_front_point_exactly():
    """Maze4 is deterministic: from each cell, following ``track`` to each predicted front point gives
    exactly that discounted return, and the predicted front is the env's."""
    env, agent = _learned_maze()
    base = env.unwrapped
    for cell in base.open_cells:
        obs, _ = env.reset(options={"start": cell})
        front = agent.predict_front(obs)
        assert np.allclose(front, base.pareto_front(GAMMA, start=cell), rtol=0, atol=1e-9), cell
        for point in front:
            obs, _ = env.reset(options={"start": cell})
            target, ret, discount = point.copy(), np.zeros(2), 1.0
            for _ in range(50):
                obs, r, terminated, truncated, _ = env.step(agent.track(obs, target))
                r = np.asarray(r, dtype=np.float64)
                ret += discount * r
                discount *= GAMMA
                target = (target - r) / GAMMA
                if terminated or truncated:
                    break
            assert np.allclose(ret, point, rtol=0, atol=1e-9), (cell, point, ret)
        # §3.2.3: a weight found for a front point makes it the best predicted return there
        start, _ = env.reset(options={"start": cell})
        vectors = np.concatenate(list(agent.prediction_sets(start).values()))
        for q, w in agent.front_weights(start):
            if w is not None:
                assert q @ w >= np.max(vectors @ w) - 1e-12


def test_save_load_continues_learning_identically(tmp_path):
    env = gym.make("MOMaze4-v0")
    config = ParetoXCSConfig.thesis_maze(distance="jaccard", selection="A1", p_hash=0.2, theta_ga=25, n=400)
    agent = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=config, seed=3)
    agent.learn(env, 25)
    path = tmp_path / "pxcs.npz"
    agent.save(path)
    twin = ParetoXCS.load(path)
    env_a, env_b = gym.make("MOMaze4-v0"), gym.make("MOMaze4-v0")
    h_a, h_b = agent.learn(env_a, 25), twin.learn(env_b, 25)
    assert h_a.steps == h_b.steps
    assert all(np.array_equal(x, y) for x, y in zip(h_a.returns, h_b.returns, strict=True))
    for name, value in agent.core.pop.arrays().items():
        assert np.array_equal(value, twin.core.pop.arrays()[name]), name
    assert agent.core.table.keys() == twin.core.table.keys()
    for uid, rule in agent.core.table.items():
        other = twin.core.table[uid]
        assert np.array_equal(rule.pred, other.pred)
        assert rule.err == other.err and rule.cnt == other.cnt and rule.best == other.best
        assert all(np.array_equal(x, y) for x, y in zip(rule.nd, other.nd, strict=True))
    with pytest.raises(ValueError, match="holds a ParetoXCS"):
        from agents import MOXCS

        MOXCS.load(path)


def test_numba_and_numpy_paths_learn_alike():
    if not backend.NUMBA_AVAILABLE:
        pytest.skip("numba is not installed")
    runs = []
    for flag in (True, False):
        with backend.use_numba(flag):
            env = gym.make("MOMaze4-v0")
            config = ParetoXCSConfig.thesis_maze(p_hash=0.3, theta_ga=25, n=300, mu=0.04)
            agent = ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=config, seed=1)
            runs.append((agent.learn(env, 25).steps, agent.core.pop.arrays()))
    assert runs[0][0] == runs[1][0]
    for name in runs[0][1]:
        assert np.array_equal(runs[0][1][name], runs[1][1][name]), name


# --------------------------------------------------------------------------------------------- smoke
@pytest.mark.parametrize("selection", ["A1", "A2"])
@pytest.mark.parametrize("distance", ["single", "complete", "core", "jaccard"])
def test_smoke_every_combination(selection, distance):
    from mo_lcs_envs.evaluation import evaluate

    env = gym.make("MOMaze4-v0")
    agent = ParetoXCS(
        env.observation_space,
        env.action_space,
        reward_dim=2,
        config=ParetoXCSConfig.thesis_maze(distance=distance, selection=selection),
        seed=0,
    )
    history = agent.learn(env, 30)
    assert len(history) == 30 and all(s >= 1 for s in history.steps)
    result = evaluate(agent, env, gamma=GAMMA)
    assert 0.0 < result["thv_ratio"] <= 1.0 + 1e-9
    obs, _ = env.reset(seed=0)
    assert agent.predict_front(obs).shape[1] == 2
    assert agent.act(obs) in range(4) and agent.act(obs, [0.1, 0.9]) in range(4)
    assert len(agent.rules()) == agent.core.pop.macro_size()
    text = str(agent.explain(obs, [0.1, 0.9]))
    assert "PA(s, a) sets" in text and "prediction" in text


def test_the_harness_builds_it():
    from mo_lcs_envs.benchmark.agents_registry import is_available, make_agent

    assert is_available("pareto-xcs")
    env = gym.make("MOMaze4-v0")
    agent = make_agent(
        "pareto-xcs", env, 0, {"preset": "thesis_maze", "distance": "complete", "selection": "A1"}
    )
    assert isinstance(agent, ParetoXCS)
    assert (agent.config.distance, agent.config.selection, agent.config.n) == ("complete", "A1", 6000)


def test_config_errors_name_the_pareto_config():
    """ParetoXCSConfig's XCS fields are validated by XCSConfig; the error still names ParetoXCSConfig."""
    with pytest.raises(ValueError, match=r"^ParetoXCSConfig\.p_i must be a finite number"):
        ParetoXCSConfig(p_i=(1.0, 2.0))
    with pytest.raises(ValueError, match=r"^ParetoXCSConfig\.beta is out of range"):
        ParetoXCSConfig(beta=2.0)
