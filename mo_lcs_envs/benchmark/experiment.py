"""An experiment is plain data: which env, which agent, how long, how often to evaluate, which seeds."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import gymnasium as gym

from mo_lcs_envs.evaluation.protocol import check_weights

# The fields that decide the numbers: a results folder belongs to one value of these. The seeds are not
# among them, so that a rerun with more seeds reuses the finished ones.
FINGERPRINT_FIELDS = (
    "env_id",
    "eval_env_id",
    "env_kwargs",
    "wrappers",
    "agent",
    "agent_config",
    "problems",
    "eval_every",
    "gamma",
    "weights",
)


@dataclass(frozen=True)
class Experiment:
    """One benchmark: an agent learning an env over ``problems`` explore episodes per seed.

    ``eval_env_id`` scores the snapshots on another env than the one learned in (the generalisation tests
    of thesis §4.6 and §5.5: learn Env1, test Env5); the same ``env_kwargs`` and ``wrappers`` apply, and
    its observation space, action space and reward dimension must be the learning env's (``run`` checks).
    ``wrappers`` names classes of :mod:`mo_lcs_envs.wrappers` applied in order to the learning and the
    evaluation env (Mountain Car: ``("DiscretizeObservation", "BinaryObservation")``).
    ``thesis`` maps a metric name (``"op"``, ``"thv_ratio"`` ...) to the thesis' figure, printed beside
    ours in the final table; ``cite`` names the section and figure the experiment reproduces.
    """

    env_id: str
    agent: str
    problems: int = 1000
    seeds: tuple[int, ...] = (0,)
    eval_every: int = 50
    gamma: float = 1.0
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    agent_config: Mapping[str, Any] = field(default_factory=dict)
    weights: tuple[tuple[float, ...], ...] | None = None
    wrappers: tuple[str, ...] = ()
    eval_env_id: str | None = None
    name: str = ""
    cite: str = ""
    thesis: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.env_id, str) or not self.env_id:
            raise ValueError(f"env_id must be a registered id, got {self.env_id!r}")
        if not isinstance(self.agent, str) or not self.agent:
            raise ValueError(f"agent must be an agent name or module:Class, got {self.agent!r}")
        for name in ("problems", "eval_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        seeds = tuple(self.seeds)
        if (
            not seeds
            or len(set(seeds)) != len(seeds)
            or not all(isinstance(s, int) and s >= 0 for s in seeds)
        ):
            raise ValueError(f"seeds must be distinct non-negative integers, got {self.seeds!r}")
        object.__setattr__(self, "seeds", seeds)
        if not 0.0 < float(self.gamma) <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {self.gamma!r}")
        object.__setattr__(self, "gamma", float(self.gamma))  # 1 and 1.0 are the same experiment
        if self.weights is not None:
            w = check_weights(self.weights, len(self.weights[0]) if len(self.weights) else 2)
            object.__setattr__(self, "weights", tuple(tuple(float(x) for x in row) for row in w))
        from mo_lcs_envs import wrappers as wrapper_module

        unknown = [w for w in self.wrappers if not isinstance(getattr(wrapper_module, str(w), None), type)]
        if unknown:
            raise ValueError(f"wrappers must name classes of mo_lcs_envs.wrappers, got {unknown}")
        object.__setattr__(self, "wrappers", tuple(self.wrappers))
        object.__setattr__(self, "env_kwargs", dict(self.env_kwargs))
        object.__setattr__(self, "agent_config", dict(self.agent_config))
        object.__setattr__(self, "thesis", dict(self.thesis))

    @property
    def checkpoints(self) -> list[int]:
        """The problem counts at which a snapshot is evaluated: 0, every ``eval_every``, and the last."""
        points = [*range(0, self.problems, self.eval_every), self.problems]
        return sorted(set(points))

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["seeds"] = list(self.seeds)
        data["wrappers"] = list(self.wrappers)
        data["weights"] = None if self.weights is None else [list(w) for w in self.weights]
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Experiment:
        known = {f for f in cls.__dataclass_fields__}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"unknown experiment fields {sorted(unknown)}; known: {sorted(known)}")
        values = dict(data)
        for key in ("seeds", "wrappers"):
            if key in values:
                values[key] = tuple(values[key])
        if values.get("weights") is not None:
            values["weights"] = tuple(tuple(w) for w in values["weights"])
        return cls(**values)

    def fingerprint(self) -> str:
        """A digest of the fields that decide the numbers (not the seeds, the name or the citation)."""
        data = {k: v for k, v in self.to_dict().items() if k in FINGERPRINT_FIELDS}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def make_env(self, *, evaluation: bool = False, **kwargs: Any) -> gym.Env:
        """The env learned in (or, with ``evaluation``, the one scored on), with its wrappers
        (``kwargs`` such as ``render_mode`` added)."""
        from mo_lcs_envs import wrappers as wrapper_module

        env_id = self.eval_env_id if evaluation and self.eval_env_id else self.env_id
        env = gym.make(env_id, **{**self.env_kwargs, **kwargs})
        for name in self.wrappers:
            env = getattr(wrapper_module, name)(env)
        return env

    def with_seeds(self, seeds: Sequence[int]) -> Experiment:
        return Experiment.from_dict({**self.to_dict(), "seeds": list(seeds)})
