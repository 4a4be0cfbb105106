"""The step limit that an env's exact fronts and reference point count with (grid worlds and CoinRun)."""

from __future__ import annotations

from typing import ClassVar

from mo_lcs_envs.core.validation import check_positive_int


class TimeLimited:
    """``max_episode_steps``: the limit the fronts use, the family default unless set.

    Every registered id's ``TimeLimit`` equals its family default (a test checks it). ``gym.make`` gives
    the unwrapped env a spec without the limit, so a limit passed to ``gym.make(id,
    max_episode_steps=n)`` reaches only the wrapper, which the unwrapped env cannot see. Then set
    ``env.unwrapped.max_episode_steps = n``, or call
    :func:`mo_lcs_envs.evaluation.sync_time_limit`, before asking for fronts. The evaluation protocol
    does this on its copies."""

    default_max_episode_steps: ClassVar[int]
    _time_limit: int | None = None

    @property
    def max_episode_steps(self) -> int:
        return self.default_max_episode_steps if self._time_limit is None else self._time_limit

    @max_episode_steps.setter
    def max_episode_steps(self, value: int) -> None:
        self._time_limit = check_positive_int(value, "max_episode_steps")
