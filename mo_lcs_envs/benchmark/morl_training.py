"""How a morl-baselines ``train()`` learns for the harness' budgets: it runs once, in a thread, over the
agent's whole life, and the env it learns in pauses it when the budget ``learn`` granted is spent (before
the step past it, or before the reset after the last episode), and resumes it at the next ``learn``
(:class:`mo_lcs_envs.benchmark.morl_agent.MorlBaselinesAgent`)."""

from __future__ import annotations

import contextlib
import io
import threading
from collections.abc import Callable
from typing import Any

import gymnasium as gym

# A train budget that never ends by itself: the env pauses train() when learn()'s budget is spent.
UNLIMITED_STEPS = 2**62


class _Closed(BaseException):
    """Raised inside a paused ``train`` when its agent is closed, to unwind it (a ``BaseException``, so
    no ``except Exception`` of the algorithm takes it for its own error)."""


class PausedTrain:
    """``train()`` in a thread that runs only while ``learn`` waits for it: exactly one of the two
    threads runs at any time, so the agent's state is never read while it is being changed, and a seed
    gives the same numbers as one uninterrupted call."""

    def __init__(self, start: Callable[[], Any], name: str) -> None:
        self._start, self._name = start, name
        self._thread: threading.Thread | None = None
        self._to_train = threading.Semaphore(0)
        self._to_caller = threading.Semaphore(0)
        self.steps_left: int | None = None
        self.episodes_left: int | None = None
        self.finished = False
        self._closing = False
        self._error: BaseException | None = None
        self.episode_steps = 0  # steps of the episode under way
        self.finished_episodes: list[int] = []  # the steps of each episode finished in this learn()

    def run(self, *, steps: int | None = None, episodes: int | None = None) -> list[int]:
        """Let ``train`` take ``steps`` env steps or ``episodes`` whole episodes, then pause it; returns
        the steps of each episode it finished meanwhile. After ``train`` returned by itself, nothing."""
        self.finished_episodes = []
        if self.finished:
            return []
        self.steps_left, self.episodes_left = steps, episodes
        # morl-baselines prints its progress ("Next weight vector: ..."); the caller waits meanwhile
        with contextlib.redirect_stdout(io.StringIO()):
            if self._thread is None:
                self._thread = threading.Thread(target=self._main, name=f"{self._name}.train", daemon=True)
                self._thread.start()
            else:
                self._to_train.release()
            self._to_caller.acquire()
        if self._error is not None:
            error, self._error = self._error, None
            raise error
        return self.finished_episodes

    def _main(self) -> None:
        try:
            self._start()
        except _Closed:
            pass
        except BaseException as error:  # handed to the caller of run(), in its thread
            self._error = error
        finally:
            self.finished = True
            self._to_caller.release()

    def _pause(self) -> None:
        self._to_caller.release()
        self._to_train.acquire()
        if self._closing:
            raise _Closed

    def before_step(self) -> None:
        while self.steps_left is not None and self.steps_left <= 0:
            self._pause()

    def after_step(self, done: bool) -> None:
        self.episode_steps += 1
        if self.steps_left is not None:
            self.steps_left -= 1
        if done:
            self.finished_episodes.append(self.episode_steps)
            self.episode_steps = 0
            if self.episodes_left is not None:
                self.episodes_left -= 1

    def before_reset(self) -> None:
        while self.episodes_left is not None and self.episodes_left <= 0:
            self._pause()
        self.episode_steps = 0  # an episode cut short by the algorithm's own reset is not counted

    def close(self) -> None:
        """Unwind a paused ``train`` (its thread ends); idempotent."""
        if self._thread is None or self.finished:
            return
        self._closing = True
        self._to_train.release()
        self._thread.join(timeout=60)


class BudgetEnv(gym.Wrapper):
    """The env a morl-baselines agent learns in: it pauses the agent's ``train`` when the budget that
    ``learn`` granted is spent (see :class:`MorlBaselinesAgent`)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.paused: PausedTrain | None = None

    def step(self, action: Any):
        paused = self.paused
        if paused is not None:
            paused.before_step()
        result = self.env.step(action)
        if paused is not None:
            paused.after_step(bool(result[2] or result[3]))
        return result

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if self.paused is not None:
            self.paused.before_reset()
        return self.env.reset(seed=seed, options=options)
