"""The evaluation protocol against independent computations and morl-baselines' definitions."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from helpers import MOVE_OF_NAME, bfs_paths, count_front_searches

import mo_lcs_envs  # noqa: F401
from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.evaluation import (
    cardinality,
    check_weights,
    default_weights,
    evaluate,
    expected_utility,
    front_precision,
    front_recall,
    igd,
    op_rate,
    reference_point,
    rollout,
    sparsity,
    thv,
    thv_star,
)

WEIGHTS = default_weights()


def independent_returns(layout, names, cell, values, gamma):
    """Every final cell's shortest-path return from ``cell`` (BFS in tests/helpers.py)."""
    out = []
    for final, path in bfs_paths(layout, names, cell).items():
        d = len(path)
        time = -d if gamma == 1 else -sum(gamma**t for t in range(d))
        out.append((time, values[final] * gamma ** (d - 1)))
    return np.array(out)


def sweep_hv(points, ref):
    """A second 2-D hypervolume: the union of boxes, by sorting on the second objective."""
    points = [p for p in points if p[0] > ref[0] and p[1] > ref[1]]
    volume, best_x = 0.0, ref[0]
    for x, y in sorted(points, key=lambda p: (-p[1], -p[0])):
        if x > best_x:
            volume += (x - best_x) * (y - ref[1])
            best_x = x
    return volume


def independent_thv_star(env_id, gamma):
    env = gym.make(env_id).unwrapped
    limit = gym.spec(env_id).max_episode_steps
    ref = (-limit if gamma == 1 else -sum(gamma**t for t in range(limit)), 0.0)
    total = 0.0
    for cell in env.open_cells:
        returns = independent_returns(env.layout, env.action_names, cell, env.final_cells, gamma)
        chosen = set()
        for w in WEIGHTS:
            values = returns @ w
            chosen |= {tuple(p) for p in returns[np.isclose(values, values.max(), rtol=1e-9, atol=1e-12)]}
        total += sweep_hv(chosen, ref)
    return total


@pytest.mark.parametrize("env_id", ["MOMaze4-v0", "MOMaze5-v0", "MOMaze6-v0"])
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_thv_star_matches_an_independent_computation(env_id, gamma):
    assert thv_star(env_id, gamma=gamma) == pytest.approx(independent_thv_star(env_id, gamma), rel=1e-12)


class Oracle:
    """Acts optimally for any weight from the exact fronts, reading the cell from "position" observations."""

    def __init__(self, env: gym.Env, gamma: float):
        self.base, self.gamma = env.unwrapped, gamma
        self.fronts = self.base.pareto_fronts(gamma)

    def act(self, obs, weights):
        cell = (int(obs[0]), int(obs[1]))
        best, choice = (-np.inf, -np.inf), 0
        for action, name in enumerate(self.base.action_names):
            dr, dc = MOVE_OF_NAME[name]
            nxt = (cell[0] + dr, cell[1] + dc)
            if nxt in self.base.final_cells:
                ret = np.array([-1.0, self.base.final_cells[nxt]])
            elif nxt in self.fronts:
                # the next cell's best point for w; among ties the quicker, then the richer one, so that a weight blind
                # to one objective, like (0, 1), still walks straight to a Pareto-optimal treasure
                point = max(self.fronts[nxt], key=lambda p: (round(float(p @ weights), 9), p[0], p[1]))
                ret = np.array([-1.0, 0.0]) + self.gamma * point
            else:
                continue
            score = (round(float(ret @ weights), 9), ret[0], ret[1])
            if score > best:
                best, choice = score, action
        return choice


class Constant:
    def act(self, obs, weights):
        return 1


@pytest.mark.parametrize("env_id", ["MOMaze4-v0", "MOMaze6-v0", "MODeepSeaTreasure-v0", "MOMultiMaze-v0"])
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_oracle_scores_perfectly_and_a_constant_agent_does_not(env_id, gamma):
    env = gym.make(env_id, obs_mode="position")
    result = evaluate(Oracle(env, gamma), env, gamma=gamma)
    assert result["op"] == 1.0 and result["op_per_weight"] == [1.0] * 11
    assert result["thv"] == pytest.approx(result["thv_star"], rel=1e-12)
    assert result["front_precision"] == 1.0
    assert 0 < result["front_recall"] <= 1.0
    constant = evaluate(Constant(), env, gamma=gamma)
    assert constant["op"] < 1.0 and constant["thv"] < result["thv_star"]
    assert set(result) >= {
        "thv",
        "thv_star",
        "op",
        "op_per_weight",
        "front_recall",
        "front_precision",
        "hv_start",
    }


def test_dst_oracle_recalls_the_convex_front_from_the_start():
    env = gym.make("MODeepSeaTreasure-v0", treasures="convex", obs_mode="position")
    weights = np.stack([np.linspace(0, 1, 101), 1 - np.linspace(0, 1, 101)], axis=1)
    result = evaluate(Oracle(env, 1.0), env, weights=weights)
    assert result["start"] == [0, 0]
    front = env.unwrapped.pareto_front()
    optima = {tuple(front[np.argmax(front @ w + 1e-9 * front[:, 0])]) for w in weights}
    assert result["cardinality"] == len(optima) >= 9  # the weight grid hits all but the narrowest optimum
    assert 0.99 * result["hv_start_star"] < result["hv_start"] <= result["hv_start_star"]
    assert result["front_precision"] == 1.0 and 0 <= result["igd"] < 1.0


def test_evaluation_never_touches_the_learning_env():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    env.reset(seed=5)
    env.step(0)
    state = env.unwrapped.agent_cell, env.unwrapped.np_random.bit_generator.state
    evaluate(Constant(), env)
    assert (env.unwrapped.agent_cell, env.unwrapped.np_random.bit_generator.state) == state


def test_rollout_thv_and_op_rate_agree_with_evaluate():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    oracle = Oracle(env, 0.9)
    ret = rollout(oracle, env, [0.1, 0.9], start=(1, 4), gamma=0.9)
    front = env.unwrapped.pareto_front(0.9, (1, 4))
    assert any(np.allclose(ret, p) for p in front)
    assert thv(oracle, env, gamma=0.9) == pytest.approx(thv_star(env, gamma=0.9))
    mean, per_weight = op_rate(Constant(), env, gamma=0.9)
    assert mean == pytest.approx(per_weight.mean()) and per_weight.shape == (11,)
    assert thv_star("MOMaze4-v0") == thv_star(gym.make("MOMaze4-v0"))  # ids and envs alike


class PushRight:
    def act(self, obs, weights):
        return 2


def test_envs_without_cells_get_start_and_task_metrics():
    result = evaluate(PushRight(), "MOMountainCarZeroThrottle-v0", weights=[[1, 0], [0.5, 0.5], [0, 1]])
    assert result["steps_per_weight"] == [1000, 1000, 1000]  # always pushing right never climbs out
    assert result["returns_per_weight"][0] == [-1000.0, -1000.0]
    assert result["hv_start"] == 0.0  # the reference point is the worst return: nothing dominates it
    assert result["zero_throttle_per_weight"] == [0, 0, 0]
    ref = reference_point(gym.make("MOMountainCarZeroThrottle-v0"))
    np.testing.assert_array_equal(ref, [-1000.0, -1000.0])


@pytest.mark.parametrize("env_id", ["CoinRun-Env1-v0", "MOCoinRun-Env1-v0", "MOCoinRunMultiCoin-Env5-v0"])
def test_coinrun_ids_without_a_front_are_evaluated_without_front_metrics(env_id):
    env = gym.make(env_id)
    dim = getattr(env.unwrapped, "reward_dim", 1)
    weights = [[1.0]] if dim == 1 else [[0.5, 0.5]]
    result = evaluate(PushRight(), env, weights=weights, gamma=0.9)
    assert "defines no front at gamma=0.9" in result["front_unavailable"]
    assert "front_recall" not in result and "igd" not in result and "hv_start_star" not in result
    assert result["steps_per_weight"][0] >= 1 and "coins_per_weight" in result


def test_a_front_over_budget_is_reported_not_scored(monkeypatch):
    env = gym.make("MOCoinRunStepVsReward-Env1-v0")

    def over_budget(gamma):
        raise SearchBudgetExceeded("the search visited more than 10 states without finishing")

    monkeypatch.setattr(env.unwrapped, "pareto_front", over_budget)
    result = evaluate(PushRight(), env, weights=[[0.5, 0.5]], gamma=0.9)
    assert "more than 10 states" in result["front_unavailable"] and "front_recall" not in result
    with_front = evaluate(
        PushRight(), gym.make("MOCoinRunStepVsReward-Env1-v0"), weights=[[0.5, 0.5]], gamma=0.9
    )
    assert "front_unavailable" not in with_front and "front_recall" in with_front


# Expected values printed by tests/data/morl_baselines_fixture.py: morl-baselines 1.3.0's
# common/performance_indicators.py with pymoo 0.6.2, on FRONT / ESTIMATE / the 11 weights below.
FRONT = np.array([[-1, 20], [-3, 100], [-5, 130], [-7, 200], [-8, 320]], dtype=float)
ESTIMATE = np.array([[-1, 20], [-4, 100], [-8, 320], [-9, 300]], dtype=float)
MORL_BASELINES = {
    "hypervolume@[-10,0]": 1100.0,
    "igd": 26.207332008001437,
    "sparsity": 15608.666666666666,
    "expected_utility": 156.63636363636363,
    "cardinality": 4,
}


def test_metrics_match_morl_baselines_fixture():
    from mo_lcs_envs.evaluation import hypervolume

    assert hypervolume(ESTIMATE, [-10, 0]) == MORL_BASELINES["hypervolume@[-10,0]"]
    assert igd(FRONT, ESTIMATE) == pytest.approx(MORL_BASELINES["igd"], rel=1e-12)
    assert sparsity(ESTIMATE) == pytest.approx(MORL_BASELINES["sparsity"], rel=1e-12)
    assert expected_utility(ESTIMATE, WEIGHTS) == pytest.approx(MORL_BASELINES["expected_utility"], rel=1e-12)
    assert cardinality(ESTIMATE) == MORL_BASELINES["cardinality"]


def test_recall_and_precision_by_hand():
    assert front_recall(ESTIMATE, FRONT) == 2 / 5
    assert front_precision(ESTIMATE, FRONT) == 2 / 4
    assert front_precision(np.vstack([ESTIMATE, ESTIMATE]), FRONT) == 2 / 4  # duplicates count once


@pytest.mark.parametrize(
    "weights",
    [[[0.5, 0.6]], [[1, 0, 0]], [[-0.5, 1.5]], [[np.nan, 1]], np.zeros((0, 2))],
)
def test_bad_weights(weights):
    with pytest.raises(ValueError, match="weight"):
        check_weights(weights, 2)


def test_a_coinrun_front_is_searched_once_for_every_evaluation_of_the_same_env(monkeypatch):
    env = gym.make("MOCoinRunStepVsReward-Env5-v0")
    calls = count_front_searches(monkeypatch, env.unwrapped)
    results = [evaluate(Constant(), env, gamma=0.9) for _ in range(3)]
    assert len(calls) == 1  # evaluate scores on deep copies; they share the env's front cache
    assert all(r["front_start"] == results[0]["front_start"] for r in results)


def test_a_scalarised_env_is_refused_instead_of_scored_wrong():
    import mo_gymnasium

    env = mo_gymnasium.wrappers.LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
    with pytest.raises(ValueError, match="scalarising wrapper"):
        evaluate(Constant(), env)


def test_rollout_leaves_the_given_env_as_it_was_and_takes_one_weight():
    env = gym.make("MOMaze4-v0")
    env.reset(seed=0, options={"start": (4, 6)})
    env.step(0)
    cell = env.unwrapped.agent_cell
    rollout(Constant(), env, [0.5, 0.5], start=(3, 5))
    assert env.unwrapped.agent_cell == cell
    with pytest.raises(ValueError, match="one weight vector"):
        rollout(Constant(), env, [[0.5, 0.5], [0.1, 0.9]])


def test_the_evaluation_copy_of_a_human_rendered_env_does_not_render(monkeypatch):
    env = gym.make("MOMaze4-v0", render_mode="human")
    rendered = []
    monkeypatch.setattr(type(env.unwrapped), "render", lambda self: rendered.append(1))
    evaluate(Constant(), env)
    assert not rendered and env.unwrapped.render_mode == "human"


@pytest.mark.parametrize("metric", [thv, op_rate])
def test_per_cell_metrics_on_an_env_without_cells_say_so_before_scoring(metric):
    with pytest.raises(ValueError, match=r"needs per-cell fronts.*MOMountainCarZeroThrottle-v0"):
        metric(Constant(), "MOMountainCarZeroThrottle-v0")


def test_a_scalar_env_is_evaluated_with_its_one_weight_by_default():
    result = evaluate(Constant(), "CoinRun-Env1-v0")
    assert result["weights"] == [[1.0]] and len(result["steps_per_weight"]) == 1


def test_fronts_count_with_a_shorter_time_limit_given_to_gym_make():
    short = gym.make("MOMaze4-v0", max_episode_steps=4)
    base = gym.make("MOMaze4-v0").unwrapped
    base.max_episode_steps = 4
    # from (3, 5) the near F takes 3 steps, the far G 7: only F fits in 4
    np.testing.assert_array_equal(base.pareto_front(1.0, (3, 5)), [[-3.0, 30.0]])
    np.testing.assert_array_equal(base.hv_reference_point(), [-4.0, 0.0])
    expected = thv_star(gym.wrappers.TimeLimit(base, 4))
    assert thv_star(short) == expected < thv_star("MOMaze4-v0")
    assert short.unwrapped.max_episode_steps == 50  # the caller's env is left as it was
    with pytest.raises(ValueError, match="max_episode_steps"):
        base.max_episode_steps = 0


def test_a_time_limit_put_on_by_hand_and_the_public_reference_point_count_too():
    base = gym.make("MOMaze4-v0").unwrapped
    by_hand = gym.wrappers.TimeLimit(base, 4)  # no spec says 4 here
    short = gym.make("MOMaze4-v0", max_episode_steps=4)
    assert thv_star(by_hand) == thv_star(short) < thv_star("MOMaze4-v0")
    np.testing.assert_array_equal(reference_point(short), [-4.0, 0.0])
    assert base.max_episode_steps == 50 and short.unwrapped.max_episode_steps == 50  # the callers' envs


def test_op_tolerance_is_relative_with_a_floor_only_at_zero():
    from mo_lcs_envs.evaluation.protocol import attains

    assert attains(-100.0, -100.0) and attains(-100.00005, -100.0)  # 5e-7 relative
    assert not attains(-100.0002, -100.0)  # 2e-6 relative
    # a small optimum keeps its relative tolerance (an absolute 1e-6 would accept a 0.05 % shortfall)
    assert attains(0.001 * (1 - 5e-7), 0.001)
    assert not attains(0.0009995, 0.001)
    assert attains(0.0, 0.0) and not attains(-1e-9, 0.0)


def test_metrics_of_empty_or_mismatched_fronts():
    front = [[1.0, 2.0]]
    assert front_precision([], front) == 0.0
    assert front_recall([], front) == 0.0
    assert igd(front, []) == float("inf")
    with pytest.raises(ValueError, match="at least one front point"):
        expected_utility([], WEIGHTS)
    with pytest.raises(ValueError, match="front has 3 objectives and weights 2"):
        expected_utility([[1.0, 2.0, 3.0]], WEIGHTS)
    with pytest.raises(ValueError, match="known front of at least one point"):
        igd([], front)
    with pytest.raises(ValueError, match="known_front has 2 objectives and estimate 3"):
        igd(front, [[1.0, 2.0, 3.0]])


# ------------------------------------------------------------------ agents scored on their own set
class FrontOracle(Oracle):
    """Holds every cell's exact front: ``predict_front`` reads it, ``track`` follows any point of it."""

    def _cell(self, obs):
        return (int(obs[0]), int(obs[1]))

    def predict_front(self, obs):
        return self.fronts[self._cell(obs)]

    def track(self, obs, target):
        cell, best, choice = self._cell(obs), np.inf, 0
        for action, name in enumerate(self.base.action_names):
            dr, dc = MOVE_OF_NAME[name]
            nxt = (cell[0] + dr, cell[1] + dc)
            if nxt in self.base.final_cells:
                returns = np.array([[-1.0, self.base.final_cells[nxt]]])
            elif nxt in self.fronts:
                returns = np.array([-1.0, 0.0]) + self.gamma * self.fronts[nxt]
            else:
                continue
            distance = float(np.min(np.linalg.norm(returns - target, axis=1)))
            if distance < best:
                best, choice = distance, action
        return choice


class PredictsOnly(FrontOracle):
    track = None  # type: ignore[assignment]  (not callable: the agent offers predict_front alone)

    def predict_front(self, obs):
        return np.vstack([super().predict_front(obs), [[0.0, 0.0]]])  # one point no episode returns


class TracksOnly(FrontOracle):
    predict_front = None  # type: ignore[assignment]


@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_an_agent_with_predict_front_and_track_is_scored_on_the_returns_its_set_reaches(gamma):
    env = gym.make("MODeepSeaTreasure-v0", treasures="original")
    result = evaluate(FrontOracle(env, gamma), env, gamma=gamma)
    assert result["set_source"] == "tracked"
    assert result["set_recall"] == result["set_ccs_recall"] == result["set_precision"] == 1.0
    assert result["set_recall_start"] == result["set_ccs_recall_start"] == 1.0
    np.testing.assert_allclose(result["set_start"], env.unwrapped.pareto_front(gamma), rtol=0, atol=1e-9)
    # the same agent through act(obs, w): only the convex points of the start front
    front, ccs = env.unwrapped.pareto_front(gamma), env.unwrapped.convex_coverage_set(gamma)
    assert len(ccs) < len(front)
    assert result["front_recall_start"] == len(ccs) / len(front) and result["ccs_recall_start"] == 1.0
    # from the start cell only: the same start figures, no per-cell averages
    start_only = evaluate(FrontOracle(env, gamma), env, gamma=gamma, set_every_cell=False)
    assert not {"set_recall", "set_ccs_recall", "set_precision"} & set(start_only)
    for key in ("set_recall_start", "set_ccs_recall_start", "set_start", "set_source", "thv", "front_recall"):
        assert start_only[key] == result[key]


def test_an_agent_with_predict_front_only_is_scored_on_its_predictions_and_one_with_track_only_on_the_true_front():
    env = gym.make("MOMaze4-v0", obs_mode="position")
    predicted = evaluate(PredictsOnly(env, 0.9), env, gamma=0.9)
    assert predicted["set_source"] == "predicted" and predicted["set_recall"] == 1.0
    sizes = [len(f) for f in env.unwrapped.pareto_fronts(0.9).values()]
    assert predicted["set_precision"] == pytest.approx(np.mean([n / (n + 1) for n in sizes]))
    tracked = evaluate(TracksOnly(env, 0.9), env, gamma=0.9)
    assert tracked["set_source"] == "tracked true front" and tracked["set_recall"] == 1.0
    assert "set_recall" not in evaluate(Oracle(env, 0.9), env, gamma=0.9)  # act alone: no set


def test_a_predicted_front_of_the_wrong_width_is_a_value_error_naming_the_method():
    class Wrong(Constant):
        def predict_front(self, obs):
            return np.zeros((2, 3))

    with pytest.raises(
        ValueError, match=r"Wrong.predict_front\(\) returned points of 3 objectives, the env has 2"
    ):
        evaluate(Wrong(), "MOMaze4-v0")


def test_pareto_q_learning_holds_the_concave_front_that_act_cannot_show():
    from agents import ParetoQLearning, ParetoQLearningConfig

    env = gym.make("MODeepSeaTreasure-v0", treasures="original")
    agent = ParetoQLearning(
        env.observation_space, env.action_space, reward_dim=2, config=ParetoQLearningConfig(gamma=0.9), seed=1
    )
    agent.learn(env, 3000)
    result = evaluate(agent, env, gamma=0.9)
    front, ccs = env.unwrapped.pareto_front(0.9), env.unwrapped.convex_coverage_set(0.9)
    assert (len(front), len(ccs)) == (9, 2)  # at gamma 0.9 (10 points at gamma 1)
    # act(obs, w) reaches the 2 convex points of the 9; the tracked set all 9
    assert result["front_recall_start"] == pytest.approx(2 / 9) and result["ccs_recall_start"] == 1.0
    assert result["set_recall_start"] == result["set_ccs_recall_start"] == 1.0
    np.testing.assert_allclose(result["set_start"], front, rtol=0, atol=1e-6)
    assert result["set_recall"] > result["front_recall"]  # over every open cell too
