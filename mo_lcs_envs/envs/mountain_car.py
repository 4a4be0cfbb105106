"""Bi-objective Mountain Car with a zero-throttle objective (thesis chapter 6).

The dynamics are Gymnasium's ``MountainCar-v0``, reused through inheritance; only the reward changes.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from gymnasium.envs.classic_control.mountain_car import MountainCarEnv
from gymnasium.error import ResetNeeded
from gymnasium.spaces import Box
from numpy.typing import NDArray

from mo_lcs_envs.core.validation import check_action, check_render_mode, check_reset_options

__all__ = ["MOMountainCarZeroThrottle"]

PUSH_LEFT = 0
ZERO_THROTTLE = 1
PUSH_RIGHT = 2
N_ACTIONS = 3
ACTION_NAMES = ("push left", "zero throttle", "push right")

# Reward components (thesis §6.2.1, "Multi-Objective Mountain Car").
TIME_PENALTY = -1.0
THROTTLE_PENALTY = -1.0

# pygame objects Gymnasium's renderer keeps on the instance; they cannot be pickled and are recreated
# lazily by the next ``render()``.
_PYGAME_ATTRIBUTES = ("screen", "surf", "clock")


class MOMountainCarZeroThrottle(MountainCarEnv):
    """Mountain Car with two objectives: reach the flag fast, and use the throttle as little as possible.

    ## Description

    The bi-objective Mountain Car of thesis chapter 6 (§6.2.1, "Multi-Objective Mountain Car"): the
    standard Mountain Car, in which an under-powered car must rock back and forth in a valley to build
    enough momentum to reach the flag on the right-hand hill, with a second objective that rewards the
    zero-throttle action. The first objective counts the steps to the goal, the second the steps on which
    the engine pushed (left or right). The dynamics are exactly Gymnasium's `MountainCar-v0` (this class
    subclasses `gymnasium.envs.classic_control.mountain_car.MountainCarEnv` and calls its `step`); only
    the reward is replaced by a vector.

    Unlike MO-Gymnasium's `mo-mountaincar-v0`, which copies the physics and sets the time reward to 0 on
    the step that reaches the goal (outside its own `reward_space` before mo-gymnasium 1.3.3, whose time
    component was bounded by `[-1, -1]`), this env emits `-1` in the time component on every step, the
    terminal step included, so every reward lies inside `reward_space` and the goal step costs time like
    any other.

    Deviations from the thesis: the thesis states the goal as position >= 0.6; the reused Gymnasium
    dynamics put the flag at 0.5 (the thesis otherwise cites the same standard problem, Sutton 2008).

    ## Observation Space

    A `Box(2,)` of `float32`, inherited unchanged from Gymnasium:

    | index | observation | min | max |
    |---|---|---|---|
    | 0 | position of the car along the x-axis | -1.2 | 0.6 |
    | 1 | velocity of the car | -0.07 | 0.07 |

    The thesis discretises it (Tables 6.1-6.2) and encodes it in 10 bits (§6.3.2); apply
    `mo_lcs_envs.wrappers.DiscretizeObservation` and `mo_lcs_envs.wrappers.BinaryObservation` to get
    that view.

    ## Action Space

    `Discrete(3)`: `0` push left, `1` zero throttle, `2` push right. Anything else (out of range,
    a float, a bool, a string) raises `gymnasium.error.InvalidAction`, also under `python -O`.

    ## Reward Space

    A `float32` vector of shape `(2,)`:

    | index | objective | min | max |
    |---|---|---|---|
    | 0 | time: -1 on every step, the goal step included | -1 | -1 |
    | 1 | throttle: -1 when the action is 0 or 2, 0 on zero throttle (action 1) | -1 | 0 |

    ## Starting State

    As in Gymnasium: position uniform in `[-0.6, -0.4]` drawn from `self.np_random`, velocity 0.
    `reset(options={"low": ..., "high": ...})` changes the position bounds.

    ## Episode End

    - Termination: the position reaches the flag (`>= 0.5`) with velocity `>= goal_velocity`.
    - Truncation: after 1000 steps under `gym.make` (the thesis counts 1000 steps as "never reached the
      goal"); a directly constructed env has no time limit.

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import mo_lcs_envs  # registers the id
    >>> env = gym.make("MOMountainCarZeroThrottle-v0", render_mode="rgb_array", goal_velocity=0)
    ```

    - `render_mode`: `None`, `"human"` or `"rgb_array"`.
    - `goal_velocity`: the minimum velocity at the flag that ends the episode (default 0).

    ## Pareto Front

    No closed-form front is computed: the state space is continuous and the optimal policies take
    about a hundred steps or more. The two objectives trade time against the number of throttle
    actions: coasting (zero throttle) saves throttle penalty but needs more swings to reach the flag.
    The thesis (Table 6.5) reports one MOXCS run reaching the goal in 164, 169 and 305 steps with 26, 43
    and 53 zero-throttle actions for the weights `[1, 0]`, `[0.5, 0.5]` and `[0, 1]`.

    ## Version History

    - v0: initial release
    """

    #: The action the second objective rewards (read by the evaluation protocol's task metrics).
    zero_throttle_action = ZERO_THROTTLE

    reward_space: Box
    reward_dim: int

    def __init__(self, render_mode: str | None = None, goal_velocity: float = 0) -> None:
        check_render_mode(render_mode, self.metadata)
        if (
            isinstance(goal_velocity, bool)
            or not isinstance(goal_velocity, numbers.Real)
            or not np.isfinite(goal_velocity)
        ):
            raise ValueError(f"goal_velocity must be a finite real number, got {goal_velocity!r}")
        # Gymnasium annotates goal_velocity as int, but any real number works in its comparison.
        super().__init__(render_mode=render_mode, goal_velocity=goal_velocity)  # pyright: ignore[reportArgumentType]
        # Gymnasium creates `surf` only inside render(); define it here so every pygame attribute exists.
        self.surf = None
        # Gymnasium sets `state` only in reset(); None lets step() report a missing reset clearly.
        self.state = None
        self._terminated = False  # the goal was reached: stepping on needs a reset, as in every env here
        self.reward_dim = 2
        self.reward_space = Box(
            low=np.array([TIME_PENALTY, THROTTLE_PENALTY], dtype=np.float32),
            high=np.array([TIME_PENALTY, 0.0], dtype=np.float32),
            dtype=np.float32,
        )

    def _validated_action(self, action: Any) -> int:
        """Return `action` as a Python int, or raise `InvalidAction` (Gymnasium only `assert`s)."""
        return check_action(action, self.action_space, ACTION_NAMES, who=type(self).__name__)

    def step(
        self, action: Any
    ) -> tuple[NDArray[np.float32], NDArray[np.float32], bool, bool, dict[str, Any]]:
        """Advance Gymnasium's dynamics one step and return the vector reward `[time, throttle]`."""
        value = self._validated_action(action)
        if self.state is None:
            raise ResetNeeded(f"call reset() before step() on {type(self).__name__}")
        if self._terminated:
            raise ResetNeeded(f"the episode of {type(self).__name__} ended at the goal: call reset()")
        obs, _scalar_reward, terminated, truncated, info = super().step(value)
        self._terminated = bool(terminated)
        # The time component stays -1 on the goal step (the thesis counts every step to the goal).
        reward = np.array(
            [TIME_PENALTY, 0.0 if value == ZERO_THROTTLE else THROTTLE_PENALTY],
            dtype=np.float32,
        )
        return obs, reward, terminated, truncated, info

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset as Gymnasium's Mountain Car does (position uniform in [-0.6, -0.4], velocity 0; its
        options ``low`` and ``high`` move those bounds, which must be finite, ordered and inside the
        observation space's positions)."""
        options = check_reset_options(options, ("low", "high"))
        bounds = [float(self.observation_space.low[0]), float(self.observation_space.high[0])]
        low, high = options.get("low", -0.6), options.get("high", -0.4)
        for name, value in (("low", low), ("high", high)):
            if (
                isinstance(value, bool)
                or not isinstance(value, numbers.Real)
                or not bounds[0] <= value <= bounds[1]
            ):
                raise ValueError(
                    f"reset option {name!r} must be a position in [{bounds[0]}, {bounds[1]}] (the observation "
                    f"space), got {value!r}"
                )
        if low > high:
            raise ValueError(f"reset options must have low <= high, got low={low!r}, high={high!r}")
        self._terminated = False
        return super().reset(seed=seed, options=options or None)

    def __getstate__(self) -> dict[str, Any]:
        """Keep the full episode state; drop the pygame objects, which cannot be pickled."""
        state = self.__dict__.copy()
        for name in _PYGAME_ATTRIBUTES:
            state[name] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def close(self) -> None:
        """Close the pygame window or surface; safe to call any number of times."""
        if self.screen is not None:
            super().close()
        for name in _PYGAME_ATTRIBUTES:
            setattr(self, name, None)
