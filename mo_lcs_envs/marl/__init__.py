"""Multi-agent, multi-objective grid worlds with PettingZoo's API and MOMAland's conventions.

Each module (``multi_maze_v0``, ``deep_sea_treasure_v0``) has ``parallel_env()`` / ``raw_env`` (the
parallel env) and ``env()`` (its AEC form). Every agent's reward is a ``float32`` vector inside
``reward_space(agent)``; ``mo_parallel_to_aec`` is the conversion that keeps vector rewards.
"""

from mo_lcs_envs.marl import deep_sea_treasure_v0, multi_maze_v0
from mo_lcs_envs.marl._conversions import MOParallelToAECWrapper, mo_parallel_to_aec

__all__ = ["MOParallelToAECWrapper", "deep_sea_treasure_v0", "mo_parallel_to_aec", "multi_maze_v0"]
