"""Parallel -> AEC conversion that keeps vector rewards (MOMAland's convention).

PettingZoo's ``parallel_to_aec`` sets ``rewards`` and ``_cumulative_rewards`` to the scalar ``0`` on
``reset`` and at the start of every cycle, so an AEC agent sees ``0`` before its first vector reward and
between cycles. This subclass keeps everything else of PettingZoo's wrapper and only makes those zeros
``float32`` vectors of the agent's reward dimension; it also checks each action when it is given (an
illegal action raises ``gymnasium.error.InvalidAction`` at once, not at the end of the cycle).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.error import InvalidAction
from pettingzoo.utils.conversions import parallel_to_aec_wrapper
from pettingzoo.utils.env import AECEnv, ParallelEnv
from pettingzoo.utils.wrappers import OrderEnforcingWrapper


class MOParallelToAECWrapper(parallel_to_aec_wrapper):
    """PettingZoo's ``parallel_to_aec_wrapper`` with vector zero rewards and an immediate action check."""

    def __init__(self, parallel_env: ParallelEnv) -> None:
        super().__init__(parallel_env)
        self._zeros = {
            agent: np.zeros(parallel_env.reward_space(agent).shape, dtype=np.float32)  # type: ignore[attr-defined]
            for agent in parallel_env.possible_agents
        }

    def reward_space(self, agent: Any):
        return self.env.reward_space(agent)  # type: ignore[attr-defined]

    @property
    def reward_spaces(self) -> dict[Any, Any]:
        return self.env.reward_spaces  # type: ignore[attr-defined]

    @property
    def max_cycles(self) -> int:
        """The parallel env's step limit (docs/marl.md lists it on either form)."""
        return self.env.max_cycles  # type: ignore[attr-defined]

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> None:
        super().reset(seed=seed, options=options)
        self.rewards = {agent: self._zeros[agent].copy() for agent in self.agents}
        self._cumulative_rewards = {agent: self._zeros[agent].copy() for agent in self.agents}

    def _clear_rewards(self) -> None:
        for agent in self.rewards:
            self.rewards[agent] = self._zeros[agent].copy()

    def add_new_agent(self, new_agent: Any) -> None:
        super().add_new_agent(new_agent)
        self.rewards[new_agent] = self._zeros[new_agent].copy()
        self._cumulative_rewards[new_agent] = self._zeros[new_agent].copy()

    def step(self, action: Any) -> None:
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            if action is not None:
                raise InvalidAction(f"{agent} has finished: the only valid action is None, got {action!r}")
        else:
            self.env.unwrapped._checked_action(agent, action)  # type: ignore[attr-defined]
        before = self._cumulative_rewards
        super().step(action)
        if self._cumulative_rewards is not before:
            # A cycle ended: PettingZoo's wrapper put the same arrays in both dicts; give each its own, so
            # that accumulating into one in place cannot change the other.
            self._cumulative_rewards = {a: np.array(r) for a, r in self._cumulative_rewards.items()}


def _forwarded(name: str) -> property:
    def get(self: OrderEnforcingWrapper) -> Any:
        if not self._has_reset:
            raise AttributeError(f"{name} cannot be accessed before reset")
        return getattr(self.env, name)

    return property(get, doc=f"The wrapped env's ``{name}`` (an ``AttributeError`` before ``reset``).")


class MOOrderEnforcingWrapper(OrderEnforcingWrapper):
    """PettingZoo's ``OrderEnforcingWrapper``, reading the per-turn attributes directly.

    PettingZoo's wrapper finds ``agents``, ``rewards``, ``terminations``... through two ``__getattr__``
    fallbacks each, about a dozen per AEC turn: most of the time of a turn. Here they are properties with
    the same before-``reset`` error, and ``last`` is delegated in one call.
    """

    # PettingZoo declares these as instance attributes; here they are read-only views of the wrapped env.
    agents = _forwarded("agents")  # pyright: ignore[reportAssignmentType]
    agent_selection = _forwarded("agent_selection")  # pyright: ignore[reportAssignmentType]
    rewards = _forwarded("rewards")  # pyright: ignore[reportAssignmentType]
    terminations = _forwarded("terminations")  # pyright: ignore[reportAssignmentType]
    truncations = _forwarded("truncations")  # pyright: ignore[reportAssignmentType]
    infos = _forwarded("infos")  # pyright: ignore[reportAssignmentType]
    _cumulative_rewards = _forwarded("_cumulative_rewards")  # pyright: ignore[reportAssignmentType]

    def last(self, observe: bool = True) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        if not self._has_reset:
            raise AssertionError("reset() needs to be called before last().")
        return self.env.last(observe)


def mo_parallel_to_aec(parallel_env: ParallelEnv) -> AECEnv:
    """The AEC form of a multi-objective parallel env: the vector-reward conversion, order enforced."""
    return MOOrderEnforcingWrapper(MOParallelToAECWrapper(parallel_env))
