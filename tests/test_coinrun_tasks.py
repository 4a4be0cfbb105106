"""The CoinRun task objects (``coinrun/tasks.py``), one unit test each: reward space, per-decision
reward, how an outcome scores on the front, and the bounds on the rest of an episode."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs  # noqa: F401  (registers the ids)
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.tasks import (
    TASKS,
    ActionBias,
    CoinTask,
    MultiCoin,
    StepVsReward,
    check_coin_values,
    make_task,
)
from mo_lcs_envs.evaluation import default_weights

TWO_COINS = {(4, 1): "2", (6, 9): "1"}
NEAR = (4, 1, "2")
FAR = (6, 9, "1")


def test_coin_task_is_a_scalar_1000_on_the_coin():
    task = CoinTask()
    space = task.reward_space({(6, 9): "1"}, None)
    assert task.reward_dim == 1 and space.shape == () and space.dtype == np.float32
    assert task.reward(eng.RIGHT, [], False) == 0.0
    reward = task.reward(eng.RIGHT, [FAR], True)
    assert type(reward) is float and reward == 1000.0 and space.contains(np.asarray(reward, np.float32))
    assert "single-objective" in task.front_problem(1.0)


def test_action_bias_pays_each_right_jump_and_the_coin():
    task = ActionBias()
    assert task.reward(eng.RIGHT_JUMP, [], False).tolist() == [150.0, 0.0]
    assert task.reward(eng.RIGHT, [], False).tolist() == [0.0, 0.0]
    on_coin = task.reward(eng.RIGHT_JUMP, [FAR], True)
    assert on_coin.dtype == np.float32 and on_coin.tolist() == [300.0, 1000.0]
    assert task.reward_space(TWO_COINS, None).contains(on_coin)
    assert "grows with the time limit" in task.front_problem(1.0)


def test_step_vs_reward_scores_the_coin_value_against_time():
    task = make_task("step_vs_reward", {"1": 30.0, "2": 60.0})  # Jump Left's swapped values
    assert isinstance(task, StepVsReward) and task.front_problem(0.9) is None
    assert task.reward(eng.JUMP, [NEAR], True).tolist() == [60.0, -1.0]
    assert task.reward(eng.JUMP, [], False).tolist() == [0.0, -1.0]
    assert task.value([FAR]) == 30.0 and task.best_value(TWO_COINS) == 60.0
    assert task.front_point([FAR], 7, 1.0) == [30.0, -7.0]
    assert task.front_point([NEAR], 3, 0.9) == pytest.approx([60.0 * 0.9**2, -(1 + 0.9 + 0.81)])


def test_step_vs_reward_bounds_what_one_engine_step_can_collect():
    task = StepVsReward()  # 1 = 60, 2 = 30
    apart = task.reward_space(TWO_COINS, None)
    assert apart.low.tolist() == [0.0, -1.0] and apart.high.tolist() == [60.0, -1.0]
    # two coins one cell apart diagonally lie in one 3x3 block: one step's two half-steps can touch both
    near = task.reward_space({(4, 1): "2", (5, 2): "1"}, None)
    assert near.high.tolist() == [90.0, -1.0]
    # with a goal the other coins end nothing: one decision may collect every coin
    assert task.reward_space({(4, 1): "2", (4, 8): "2", (6, 9): "1"}, (6, 9)).high.tolist() == [120.0, -1.0]


def test_multi_coin_counts_coins_and_its_front_is_undiscounted():
    task = MultiCoin()
    assert task.reward(eng.RIGHT, [NEAR, FAR], True).tolist() == [2.0, -1.0]
    assert task.reward_space(TWO_COINS, (6, 9)).high.tolist() == [2.0, -1.0]
    assert task.value([NEAR, FAR]) == 2.0 and task.best_value(TWO_COINS) == 2.0
    assert task.front_point([NEAR, FAR], 12, 1.0) == [2.0, -12.0]
    assert task.front_problem(1.0) is None and "gamma = 1 only" in task.front_problem(0.9)


def test_tasks_are_hashable_values_and_bad_names_or_values_are_refused():
    assert set(TASKS) == {"coin", "action_bias", "step_vs_reward", "multi_coin"}
    assert make_task("step_vs_reward") == StepVsReward()
    assert hash(make_task("multi_coin")) == hash(MultiCoin())
    with pytest.raises(ValueError, match="task must be one of"):
        make_task("treasure")
    for bad in ({"1": 60.0}, {"1": 60.0, "2": -1.0}, {"1": float("nan"), "2": 30.0}):
        with pytest.raises(ValueError, match="coin_values"):
            check_coin_values(bad)


def test_the_tail_bounds_of_each_task():
    weights = np.array([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]])
    lo, hi = CoinTask().tail_bounds(np.ones((1, 1)), 0.9, [FAR], None)
    assert lo.tolist() == [0.0] and hi.tolist() == [1000.0]
    lo, hi = ActionBias().tail_bounds(weights, 0.9, [FAR], None)
    # for ever a right-jump bonus (1500 w0 at gamma 0.9) or one last decision of bonus and coin
    assert lo.tolist() == [0.0] * 3 and hi == pytest.approx([1000.0, 750.0, 1500.0])
    lo, hi = StepVsReward().tail_bounds(weights, 0.9, [NEAR, FAR], None)
    assert lo == pytest.approx([-10.0, -5.0, 0.0]) and hi == pytest.approx([-1.0, 29.5, 60.0])  # one coin
    lo, hi = MultiCoin().tail_bounds(weights, 0.9, [NEAR, FAR, (7, 1, "1")], (6, 9))
    assert lo == pytest.approx([-10.0, -5.0, 0.0]) and hi == pytest.approx([-1.0, 1.0, 3.0])  # every coin


@pytest.mark.parametrize(
    "env_id",
    ["CoinRun-Env5-v0", "MOCoinRun-Env1-v0", "MOCoinRunStepVsReward-Env1-v0", "MOCoinRunMultiCoin-Env1-v0"],
)
def test_every_rest_of_a_random_episode_lies_within_the_tail_bounds(env_id):
    """What the aliasing census starts every state's value from: the discounted return of the rest of
    each episode that ends (from any decision of it) lies within the task's bounds for that state."""
    env = gym.make(env_id)
    base = env.unwrapped
    weights = default_weights(base.reward_dim)
    rng = np.random.default_rng(0)
    checked = 0
    for episode in range(40):
        env.reset(seed=episode)
        bounds, rewards = [], []
        while True:
            bounds.append(base.task.tail_bounds(weights, 0.9, base.engine.coins_left(), base.goal))
            _, reward, terminated, truncated, _ = env.step(int(rng.integers(eng.N_ACTIONS)))
            rewards.append(weights @ np.atleast_1d(np.asarray(reward, dtype=np.float64)))
            if terminated or truncated:
                break
        if not terminated:
            continue  # the rest of a truncated episode is not known
        tail = np.zeros(len(weights))
        for (lo, hi), r in zip(reversed(bounds), reversed(rewards), strict=True):
            tail = r + 0.9 * tail
            assert np.all(lo - 1e-9 <= tail) and np.all(tail <= hi + 1e-9)
            checked += 1
    assert checked > 20
