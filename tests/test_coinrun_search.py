"""The search over decisions (``coinrun/search.py``): a pure function of frozen ``Dynamics``, its result
object, and the process-wide memo of ``pareto_front``."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import gymnasium as gym
import numpy as np
import pytest
from helpers import count_front_searches

import mo_lcs_envs  # noqa: F401  (registers the ids)
from mo_lcs_envs.core.pareto import SearchBudgetExceeded
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun import search
from mo_lcs_envs.envs.coinrun.tasks import MultiCoin, StepVsReward
from mo_lcs_envs.maps.coinrun_levels import LEVELS

ENV1 = search.Dynamics(LEVELS["env1"].rows)
TWO_COINS = search.Dynamics(LEVELS["env1_two_coins"].rows)
START = LEVELS["env1"].start


def test_dynamics_is_a_hashable_value():
    same = search.Dynamics(tuple(LEVELS["env1"].rows), None, (4, 5), 1000, "coinrun2018", None)
    assert same == ENV1 and hash(same) == hash(ENV1)
    assert dataclasses.replace(ENV1, sub_actions=(3, 6)) != ENV1
    with pytest.raises(dataclasses.FrozenInstanceError):
        ENV1.physics = "procgen"  # type: ignore[misc]


def test_decide_runs_n1_steps_of_the_action_then_n2_of_nothing_within_its_limit():
    a, b = ENV1.engine(), ENV1.engine()
    a.reset(*START)
    b.reset(*START)
    collected, steps = search.decide(a, eng.RIGHT, (4, 5), limit=100)
    for action in [eng.RIGHT] * 4 + [eng.NOTHING] * 5:
        b.step(action)
    assert (collected, steps) == ([], 9) and a.get_state() == b.get_state()
    assert search.decide(a, eng.RIGHT, (4, 5), limit=3)[1] == 3


def test_the_search_finds_the_shortest_route_and_says_how_far_it_got():
    result = search.search(ENV1, START, horizon=12, stop=search.coin_reached)
    assert isinstance(result, search.SearchResult)
    ((outcome, path),) = result.found.items()
    assert outcome == ((6, 9, "1"),) and len(path) == 7 == result.depth
    assert not result.exhausted and not result.over_budget
    engine = ENV1.engine()  # the path replays on a fresh engine: the search touched nothing else
    engine.reset(*START)
    for action in path:
        search.decide(engine, action, ENV1.sub_actions, 9)
    assert engine.done and not engine.dead


def test_a_search_reports_its_budget_and_an_exhausted_level():
    over = search.search(ENV1, START, horizon=20, budget=50)
    assert over.over_budget and not over.exhausted and over.depth < 20
    tiny = search.Dynamics(("AAAAA", "A..AA", "AAAAA", "AAA1A", "AAAAA"))  # a closed room, its coin outside
    closed = search.search(tiny, (1, 1), horizon=100)
    assert closed.exhausted and not closed.over_budget and closed.found == {}


def test_the_front_is_memoised_per_dynamics_and_shared_by_copies_and_fresh_envs(monkeypatch):
    env = gym.make("MOCoinRunStepVsReward-Env5-v0")
    calls = count_front_searches(monkeypatch, env.unwrapped)
    front = env.unwrapped.pareto_front(0.9)
    for other in (
        copy.deepcopy(env),
        pickle.loads(pickle.dumps(env)),
        gym.make("MOCoinRunStepVsReward-Env5-v0"),
    ):
        np.testing.assert_array_equal(other.unwrapped.pareto_front(0.9), front)
    assert len(calls) == 1
    search.clear_front_cache()
    env.unwrapped.pareto_front(0.9)
    assert len(calls) == 2


def test_the_pure_front_matches_the_env_and_refuses_tasks_without_one():
    task = StepVsReward()
    front = search.pareto_front(TWO_COINS, task, 1.0, START, horizon=100)
    assert front.tolist() == [[30.0, -1.0], [60.0, -7.0]]
    with pytest.raises(ValueError, match="gamma = 1 only"):
        search.pareto_front(TWO_COINS, MultiCoin(), 0.9, START, horizon=100)


def test_a_budget_error_is_memoised_with_what_it_completed(monkeypatch):
    with pytest.raises(SearchBudgetExceeded) as first:
        search.pareto_front(TWO_COINS, StepVsReward(), 0.9, START, horizon=100, budget=10)
    calls = count_front_searches(monkeypatch, gym.make("MOCoinRunStepVsReward-Env1-v0").unwrapped)
    with pytest.raises(SearchBudgetExceeded) as again:
        search.pareto_front(TWO_COINS, StepVsReward(), 0.9, START, horizon=100, budget=10)
    assert calls == [] and (again.value.depth, again.value.found) == (first.value.depth, first.value.found)
    assert again.value is not first.value  # a fresh error each time: the memo keeps its own


def test_a_noisy_front_is_searched_every_time(monkeypatch):
    noisy = gym.make("MOCoinRunStepVsReward-Env1-v0", jump_noise="thesis").unwrapped
    noisy.reset(seed=0)
    calls = count_front_searches(monkeypatch, noisy)
    noisy.pareto_front(1.0)
    noisy.pareto_front(1.0)
    assert len(calls) == 2  # each search draws its own jumps: no answer to keep
