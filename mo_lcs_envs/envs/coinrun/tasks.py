"""The CoinRun tasks (thesis chapter 5): what a decision earns and how an episode scores on the front.

A task is a small frozen value, one per reward rule, shared by every level that uses it: its
``reward_space`` (from the level's coins), its per-decision ``reward`` (from the action, the coins the
decision collected and whether it ended the episode on a coin) and, for the tasks that have a Pareto
front, how an episode-ending outcome (the coins collected, see ``search.py``) scores on it. The env
(``env.py``) turns engine events into rewards through its task and nothing else.

| name | thesis | reward |
|---|---|---|
| ``coin`` | §5.2-§5.5 | scalar: 1000 on the coin |
| ``action_bias`` | §5.2.2, §5.6.1 | ``[150 per right-jump decision + 150 on the coin, 1000 on the coin]`` |
| ``step_vs_reward`` | §5.6.2, §5.8.3 | ``[value of the coins collected, -1 per decision]`` |
| ``multi_coin`` | §5.8.1 | ``[coins collected, -1 per decision]`` |
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from mo_lcs_envs.core.pareto import discounted_steps
from mo_lcs_envs.core.validation import FLOAT32_MAX
from mo_lcs_envs.envs.coinrun import engine as eng

Position = tuple[int, int]
Coin = tuple[int, int, str]  # (row, col, char), as the engine reports a collected coin

COIN_REWARD = 1000.0  # thesis §5.2.2: the coin is worth 1000
RIGHT_JUMP_BONUS = 150.0  # Action Bias: 150 per right-jump decision, and 150 on the coin
DEFAULT_COIN_VALUES: Mapping[str, float] = {"1": 60.0, "2": 30.0}  # Step vs Reward, thesis §5.6.2
TIME_COST = -1.0  # the second objective of the coin-choice tasks: -1 per decision


def _box(low: Sequence[float], high: Sequence[float]) -> spaces.Box:
    return spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)


def _best_block(coin_cells: Mapping[Position, str], values: Mapping[str, float]) -> float:
    """The most one decision can collect where every coin ends the episode: the coins of one engine
    step, the 2x2 cells its two half-steps each touch (coinrun2018) or the cells under procgen's
    1 x 1.16 box, all within one 3x3 block. The best block's value."""
    best = 0.0
    for r, c in coin_cells:
        for top in range(r - 2, r + 1):
            for left in range(c - 2, c + 1):
                block = [coin_cells.get((top + i, left + j)) for i in range(3) for j in range(3)]
                best = max(best, sum(values[ch] for ch in block if ch))
    return best


@dataclass(frozen=True)
class Task:
    """A reward rule. ``reward_dim`` objectives; ``front_problem(gamma)`` is ``None`` where the task has
    a Pareto front, else why not."""

    name: ClassVar[str]
    reward_dim: ClassVar[int] = 2
    #: Whether a front point's value is discounted (``value * gamma**(d - 1)``) like a final reward.
    discounted: ClassVar[bool] = True

    def reward_space(self, coin_cells: Mapping[Position, str], goal: Position | None) -> spaces.Box:
        """Bounds of every reward, from the level's coins and its goal (``None``: every coin ends the
        episode)."""
        raise NotImplementedError

    def reward(self, action: int, collected: Sequence[Coin], on_coin: bool) -> Any:
        """The reward of one decision: ``collected`` are the coins it touched, ``on_coin`` whether it
        ended the episode on an episode-ending coin (not by death)."""
        raise NotImplementedError

    def front_problem(self, gamma: float) -> str | None:
        return f"pareto_front is not defined for the {self.name!r} task"

    def value(self, outcome: Sequence[Coin]) -> float:
        """The first objective of an episode that collected ``outcome`` (undiscounted)."""
        raise NotImplementedError

    def best_value(self, coin_cells: Mapping[Position, str]) -> float:
        """The largest ``value`` any episode can reach: a search stops once it has found it."""
        raise NotImplementedError

    def tail_bounds(
        self, weights: np.ndarray, gamma: float, coins_left: Sequence[Coin], goal: Position | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on the discounted return ``w . r`` of the rest of an episode that has not ended, with
        ``coins_left`` in the level, for each row ``w`` of ``weights`` (``gamma < 1``): what the
        aliasing census (``census.py``) starts every state's optimal value from."""
        raise NotImplementedError

    def front_point(self, outcome: Sequence[Coin], decisions: int, gamma: float) -> list[float]:
        """``[value, time]`` of an episode of ``decisions`` decisions ending with ``outcome``."""
        value = self.value(outcome)
        if self.discounted:
            value *= gamma ** (decisions - 1)
        return [value, -discounted_steps(decisions, gamma)]


@dataclass(frozen=True)
class CoinTask(Task):
    """Single-objective CoinRun: 1000 on the coin, a Python ``float``."""

    name: ClassVar[str] = "coin"
    reward_dim: ClassVar[int] = 1

    def reward_space(self, coin_cells: Mapping[Position, str], goal: Position | None) -> spaces.Box:
        # shape (): the space of a scalar reward, so that reward_space.contains(reward) holds for the
        # float step() returns (MO-Gymnasium's own env test checks exactly that)
        return spaces.Box(0.0, COIN_REWARD, shape=(), dtype=np.float32)

    def reward(self, action: int, collected: Sequence[Coin], on_coin: bool) -> float:
        return COIN_REWARD if on_coin else 0.0

    def front_problem(self, gamma: float) -> str | None:
        return "pareto_front is not defined for the single-objective ids: they have one objective"

    def tail_bounds(
        self, weights: np.ndarray, gamma: float, coins_left: Sequence[Coin], goal: Position | None
    ) -> tuple[np.ndarray, np.ndarray]:
        # the one reward is the coin's, once
        return np.zeros(len(weights)), weights[:, 0] * COIN_REWARD


@dataclass(frozen=True)
class ActionBias(Task):
    """Thesis §5.2.2: a bonus for every right-jump decision against the coin."""

    name: ClassVar[str] = "action_bias"

    def reward_space(self, coin_cells: Mapping[Position, str], goal: Position | None) -> spaces.Box:
        return _box([0.0, 0.0], [2 * RIGHT_JUMP_BONUS, COIN_REWARD])

    def reward(self, action: int, collected: Sequence[Coin], on_coin: bool) -> np.ndarray:
        bonus = RIGHT_JUMP_BONUS * (action == eng.RIGHT_JUMP) + RIGHT_JUMP_BONUS * on_coin
        return np.array([bonus, COIN_REWARD * on_coin], dtype=np.float32)

    def front_problem(self, gamma: float) -> str | None:
        return (
            "pareto_front is not defined for the action_bias task: its front grows with the time limit "
            "(every extra right-jump decision adds 150)"
        )

    def tail_bounds(
        self, weights: np.ndarray, gamma: float, coins_left: Sequence[Coin], goal: Position | None
    ) -> tuple[np.ndarray, np.ndarray]:
        # at most the bonus on every decision forever, or the best last decision (bonus and coin)
        forever = weights[:, 0] * RIGHT_JUMP_BONUS / (1.0 - gamma)
        last = weights @ np.array([2 * RIGHT_JUMP_BONUS, COIN_REWARD])
        return np.zeros(len(weights)), np.maximum(forever, last)


@dataclass(frozen=True)
class StepVsReward(Task):
    """Thesis §5.6.2 (and Jump Block, Jump Left, §5.8.3): the value of the coin taken against time.

    ``coin_values`` maps each coin char to its value, as sorted ``(char, value)`` pairs (hashable)."""

    name: ClassVar[str] = "step_vs_reward"
    coin_values: tuple[tuple[str, float], ...] = tuple(sorted(DEFAULT_COIN_VALUES.items()))

    def _values(self) -> dict[str, float]:
        return dict(self.coin_values)

    def reward_space(self, coin_cells: Mapping[Position, str], goal: Position | None) -> spaces.Box:
        values = self._values()
        if goal is not None:  # the other coins end nothing: one decision may collect them all
            return _box([0.0, TIME_COST], [sum(values[ch] for ch in coin_cells.values()), TIME_COST])
        return _box([0.0, TIME_COST], [_best_block(coin_cells, values), TIME_COST])

    def reward(self, action: int, collected: Sequence[Coin], on_coin: bool) -> np.ndarray:
        values = self._values()
        return np.array([sum(values[ch] for _, _, ch in collected), TIME_COST], dtype=np.float32)

    def front_problem(self, gamma: float) -> str | None:
        return None

    def tail_bounds(
        self, weights: np.ndarray, gamma: float, coins_left: Sequence[Coin], goal: Position | None
    ) -> tuple[np.ndarray, np.ndarray]:
        # at worst the time cost forever; at best one more decision that collects the best coins
        values = self._values()
        cells = {(r, c): ch for r, c, ch in coins_left}
        gain = sum(values[ch] for ch in cells.values()) if goal is not None else _best_block(cells, values)
        return weights[:, 1] * TIME_COST / (1.0 - gamma), weights @ np.array([gain, TIME_COST])

    def value(self, outcome: Sequence[Coin]) -> float:
        values = self._values()
        return sum(values[ch] for _, _, ch in outcome)

    def best_value(self, coin_cells: Mapping[Position, str]) -> float:
        values = self._values()
        return max(values[ch] for ch in coin_cells.values())


@dataclass(frozen=True)
class MultiCoin(Task):
    """Thesis §5.8.1 (future work): every coin counts one, only the goal coin ends the episode."""

    name: ClassVar[str] = "multi_coin"
    # the coins' count is not discounted: the front is exact at gamma = 1 only
    discounted: ClassVar[bool] = False

    def reward_space(self, coin_cells: Mapping[Position, str], goal: Position | None) -> spaces.Box:
        return _box([0.0, TIME_COST], [float(len(coin_cells)), TIME_COST])

    def reward(self, action: int, collected: Sequence[Coin], on_coin: bool) -> np.ndarray:
        return np.array([len(collected), TIME_COST], dtype=np.float32)

    def front_problem(self, gamma: float) -> str | None:
        return None if gamma == 1.0 else "the Multi-Coin front is computed for gamma = 1 only"

    def tail_bounds(
        self, weights: np.ndarray, gamma: float, coins_left: Sequence[Coin], goal: Position | None
    ) -> tuple[np.ndarray, np.ndarray]:
        # at worst the time cost forever; at best every coin left, undiscounted, for one decision's cost
        return weights[:, 1] * TIME_COST / (1.0 - gamma), weights @ np.array([len(coins_left), TIME_COST])

    def value(self, outcome: Sequence[Coin]) -> float:
        return float(len(outcome))

    def best_value(self, coin_cells: Mapping[Position, str]) -> float:
        return float(len(coin_cells))


TASKS: Mapping[str, type[Task]] = {t.name: t for t in (CoinTask, ActionBias, StepVsReward, MultiCoin)}


def check_coin_values(coin_values: Mapping[str, float] | None) -> dict[str, float]:
    """``coin_values`` (default: Step vs Reward's) checked: both coins, real numbers (not ``bool``) >= 0
    and finite in float32, the dtype of the rewards and the reward space (1e39 would be inf there)."""
    if coin_values is not None and not isinstance(coin_values, Mapping):
        raise ValueError(f"coin_values must map both '1' and '2' to numbers, got {coin_values!r}")
    values = dict(DEFAULT_COIN_VALUES if coin_values is None else coin_values)
    if set(values) != set(eng.COIN_CHARS) or not all(
        isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
        and np.isfinite(v) and 0 <= v <= FLOAT32_MAX
        for v in values.values()
    ):  # fmt: skip
        raise ValueError(
            f"coin_values must map both '1' and '2' to numbers >= 0 and finite in float32, got {coin_values!r}"
        )
    return {k: float(v) for k, v in values.items()}


def make_task(name: str, coin_values: Mapping[str, float] | None = None) -> Task:
    """The task called ``name``; ``coin_values`` (checked) is used by ``step_vs_reward``."""
    if name not in TASKS:
        raise ValueError(f"task must be one of {tuple(TASKS)}, got {name!r}")
    values = check_coin_values(coin_values)
    if TASKS[name] is StepVsReward:
        return StepVsReward(tuple(sorted(values.items())))
    return TASKS[name]()
