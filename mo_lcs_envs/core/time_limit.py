"""The step limit that an env's exact fronts and reference point count with (grid worlds and CoinRun)."""

from __future__ import annotations

from typing import Any, ClassVar

from mo_lcs_envs.core.validation import check_positive_int


class TimeLimited:
    """``max_episode_steps``: the limit the fronts use. It is the registry's when the env was made with
    ``gym.make``, else the family default; setting it overrides both. The evaluation protocol sets it on its
    copy to the limit of the copy's ``TimeLimit`` wrapper (``gym.make(id, max_episode_steps=n)`` changes
    only the wrapper, which the unwrapped env cannot see)."""

    default_max_episode_steps: ClassVar[int]
    spec: Any
    _time_limit: int | None = None

    @property
    def max_episode_steps(self) -> int:
        if self._time_limit is not None:
            return self._time_limit
        if self.spec is not None and self.spec.max_episode_steps is not None:
            return int(self.spec.max_episode_steps)
        return self.default_max_episode_steps

    @max_episode_steps.setter
    def max_episode_steps(self, value: int) -> None:
        self._time_limit = check_positive_int(value, "max_episode_steps")
