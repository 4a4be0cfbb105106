"""An experiment is plain data: which env, which agent, how long, how often to evaluate, which seeds.

How long is a budget of learning problems (episodes, the thesis' unit) or of env steps (what deep
agents budget): ``problems=`` or ``steps=``, one of them. ``problems=0`` scores the agent as it is built,
without learning (a pre-trained agent).
"""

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
    "steps",
    "eval_every",
    "gamma",
    "weights",
)
DEFAULT_PROBLEMS = 1000
DEFAULT_EVAL_EVERY = 50  # problems (thesis §3.3.2); a step budget is evaluated ten times by default
STEP_SNAPSHOTS = 10


@dataclass(frozen=True)
class Experiment:
    """One benchmark: an agent learning an env over ``problems`` explore episodes, or ``steps`` env
    steps, per seed, scored every ``eval_every`` problems (or steps).

    With neither, an agent registered with a step budget (the morl-baselines algorithms) learns for it,
    any other for 1000 problems; ``eval_every`` defaults to 50 problems, or to a tenth of ``steps``;
    ``problems=0`` scores the agent once, as built, without learning.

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
    problems: int | None = None
    seeds: tuple[int, ...] = (0,)
    eval_every: int | None = None
    gamma: float = 1.0
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    agent_config: Mapping[str, Any] = field(default_factory=dict)
    weights: tuple[tuple[float, ...], ...] | None = None
    wrappers: tuple[str, ...] = ()
    eval_env_id: str | None = None
    name: str = ""
    cite: str = ""
    thesis: Mapping[str, str] = field(default_factory=dict)
    steps: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.env_id, str) or not self.env_id:
            raise ValueError(f"env_id must be a registered id, got {self.env_id!r}")
        if not isinstance(self.agent, str) or not self.agent:
            raise ValueError(f"agent must be an agent name or module:Class, got {self.agent!r}")
        if self.steps is not None and self.problems is not None:
            raise ValueError(
                f"give a budget of problems or of steps, not both (got problems={self.problems!r}, "
                f"steps={self.steps!r})"
            )
        if self.steps is None and self.problems is None:  # no budget named: the agent's own default
            from mo_lcs_envs.benchmark.agents_registry import default_steps

            object.__setattr__(self, "steps", default_steps(self.agent))
        if self.steps is None:
            problems = DEFAULT_PROBLEMS if self.problems is None else self.problems
            _check_int("problems", problems, minimum=0)
            object.__setattr__(self, "problems", problems)
        else:
            _check_int("steps", self.steps, minimum=1)
        default_every = DEFAULT_EVAL_EVERY if self.steps is None else -(-self.steps // STEP_SNAPSHOTS)
        every = default_every if self.eval_every is None else self.eval_every
        _check_int("eval_every", every, minimum=1)
        object.__setattr__(self, "eval_every", every)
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
        object.__setattr__(self, "env_kwargs", check_env_kwargs(self.env_kwargs))
        object.__setattr__(self, "agent_config", dict(self.agent_config))
        object.__setattr__(self, "thesis", dict(self.thesis))

    @property
    def budget_unit(self) -> str:
        """``"problems"`` or ``"steps"``: what the budget, the checkpoints and ``eval_every`` count."""
        return "problems" if self.steps is None else "steps"

    @property
    def budget(self) -> int:
        """The learning budget of a seed, in :attr:`budget_unit` (0: scored without learning)."""
        value = self.problems if self.steps is None else self.steps
        assert value is not None  # __post_init__ set it
        return value

    @property
    def checkpoint_key(self) -> str:
        """The key of a curve row that holds its checkpoint: ``"problem"`` or ``"step"``."""
        return "problem" if self.steps is None else "step"

    @property
    def checkpoints(self) -> list[int]:
        """The budget counts at which a snapshot is evaluated: 0, every ``eval_every``, and the last."""
        every = self.eval_every
        assert every is not None  # __post_init__ set it
        points = [*range(0, self.budget, every), self.budget]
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
        """A digest of the fields that decide the numbers (not the seeds, the name or the citation). A
        problem budget's digest leaves ``steps`` out, so it is the one it had before step budgets."""
        data = {k: v for k, v in self.to_dict().items() if k in FINGERPRINT_FIELDS}
        if data["steps"] is None:
            del data["steps"]
        else:
            del data["problems"]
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


def check_env_kwargs(env_kwargs: Any) -> dict[str, Any]:
    """``env_kwargs`` as a dict, checked where ``gym.make`` checks too little: ``max_episode_steps``, if
    given, is a positive integer (or ``None``, the registered limit); a negative one would lift the
    limit and let an episode that never ends run for ever."""
    if not isinstance(env_kwargs, Mapping):
        raise ValueError(f"env_kwargs must be a mapping of gym.make keywords, got {env_kwargs!r}")
    limit = env_kwargs.get("max_episode_steps")
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        raise ValueError(
            f"max_episode_steps in the env kwargs must be a positive integer (or null for the registered "
            f"limit), got {limit!r}"
        )
    return dict(env_kwargs)


def _check_int(name: str, value: object, *, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        kind = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
        raise ValueError(f"{name} must be {kind}, got {value!r}")
