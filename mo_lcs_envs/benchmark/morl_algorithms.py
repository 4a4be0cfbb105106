"""The morl-baselines algorithms whose adapter needs more than :class:`MorlBaselinesAgent`: GPI's weight
support, MORL/D's population of policies, Pareto Q-learning's Q-sets (it has no ``eval`` and no
``save``)."""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from mo_lcs_envs.benchmark.morl_agent import MorlBaselinesAgent, import_algorithm
from mo_lcs_envs.benchmark.morl_training import BudgetEnv
from mo_lcs_envs.core.pareto import non_dominated
from mo_lcs_envs.evaluation.protocol import reference_point


def _discrete_observations(env: gym.Env, name: str) -> None:
    space = env.observation_space
    if not isinstance(space, gym.spaces.MultiDiscrete):
        raise ValueError(
            f"{name} needs integer observations (MultiDiscrete), got {space}: make a grid world with "
            "obs_mode='position'"
        )


class Envelope(MorlBaselinesAgent):
    """Envelope Q-learning: one weight-conditioned network; acts by its ``eval(obs, w)``."""

    algorithm = "morl_baselines.multi_policy.envelope.envelope:Envelope"


class GPILS(MorlBaselinesAgent):
    """GPI-LS: successor features over a weight support chosen by GPI linear support."""

    algorithm = "morl_baselines.multi_policy.gpi_pd.gpi_pd:GPILS"
    fixed_train: ClassVar[Mapping[str, Any]] = {"checkpoints": False}

    def act(self, obs: Any, weights: Any) -> int:
        """GPI over the weight support; before ``train`` has chosen one, the network's greedy action for
        ``weights`` (its ``eval`` with GPI off)."""
        agent = self.agent
        if getattr(agent, "weight_support", None):
            return super().act(obs, weights)
        use_gpi, agent.use_gpi = agent.use_gpi, False
        try:
            return super().act(obs, weights)
        finally:
            agent.use_gpi = use_gpi

    def save(self, path: str | Path) -> None:
        if not hasattr(self.agent, "weight_support"):  # its save() writes it; train() sets it
            self.agent.weight_support = []
        super().save(path)


class GPIPD(GPILS):
    """GPI-PD: GPI-LS with a learned dynamics model."""

    algorithm = "morl_baselines.multi_policy.gpi_pd.gpi_pd:GPIPD"


class MORLD(MorlBaselinesAgent):
    """MORL/D: a population of single-weight policies; acts with the one whose weight is nearest."""

    algorithm = "morl_baselines.multi_policy.morld.morld:MORLD"
    fixed_train: ClassVar[Mapping[str, Any]] = {"checkpoints": False}

    @classmethod
    def defaults(cls, env: gym.Env, config: dict[str, Any]) -> dict[str, Any]:
        """morl-baselines' default policy, MOSAC, is for continuous actions: MOSACDiscrete for a
        ``Discrete`` action space."""
        if isinstance(env.action_space, gym.spaces.Discrete):
            config.setdefault("policy_name", "MOSACDiscrete")
        return config

    def _point_at(self, budget: BudgetEnv) -> None:
        inner = budget.env
        self.agent.env = budget
        for policy in self.agent.population:  # each policy steps through the env it was given
            if getattr(policy.wrapped, "env", None) is inner:
                policy.wrapped.env = budget

    def act(self, obs: Any, weights: Any) -> int:
        """The most probable action (MOSAC's actors are stochastic) of the population's policy whose
        weight is nearest to ``weights``."""
        import torch

        w = np.asarray(weights, dtype=np.float64)
        policy = min(self.agent.population, key=lambda p: float(np.sum((np.asarray(p.weights) - w) ** 2)))
        wrapped = policy.wrapped
        actor = getattr(wrapped, "actor", None)
        if actor is None or not hasattr(wrapped, "action_dim"):
            return int(np.asarray(wrapped.eval(self._obs(obs), policy.weights)).reshape(-1)[0])
        with torch.no_grad():
            x = torch.as_tensor(self._obs(obs)).unsqueeze(0).to(wrapped.device)
            return int(torch.argmax(actor(x), dim=-1).item())


PQL_GAMMA = 0.99


class PQL(MorlBaselinesAgent):
    """Pareto Q-learning: Q-sets per state and action; ``act`` is the best ``w . q``, ``predict_front``
    and ``track`` read the sets. Needs ``MultiDiscrete`` observations (``obs_mode="position"``)."""

    algorithm = "morl_baselines.multi_policy.pareto_q_learning.pql:PQL"

    @classmethod
    def defaults(cls, env: gym.Env, config: dict[str, Any]) -> dict[str, Any]:
        """``gamma`` defaults to 0.99 (morl-baselines' 0.8 discounts Deep Sea Treasure's deep treasures
        until the shallow ones dominate them), and ``ref_point``, which morl-baselines requires, to the
        env's hypervolume reference point at that gamma (``[time, treasure]`` for a grid world)."""
        _discrete_observations(env, "morl-baselines' PQL")
        config.setdefault("gamma", PQL_GAMMA)
        if "ref_point" not in config:
            gamma = config.get(
                "gamma", inspect.signature(import_algorithm(cls.algorithm)).parameters["gamma"].default
            )
            config["ref_point"] = reference_point(env, float(gamma))
        else:
            config["ref_point"] = np.asarray(config["ref_point"], dtype=np.float64)
        return config

    def _state(self, obs: Any) -> int:
        return int(
            np.ravel_multi_index(tuple(np.asarray(obs, dtype=np.int64).reshape(-1)), self.agent.env_shape)
        )

    def _tried(self, state: int) -> list[int]:
        """The actions taken in ``state`` while learning: an untried one holds morl-baselines'
        placeholder Q-set ``{0}``, no estimate."""
        return [a for a in range(self.agent.num_actions) if self.agent.counts[state, a] > 0]

    def _q_set(self, state: int, action: int) -> np.ndarray:
        return np.array(sorted(self.agent.get_q_set(state, action)), dtype=np.float64)

    def act(self, obs: Any, weights: Any) -> int:
        """The tried action whose Q-set holds the largest ``w . q`` (the first such); the first action
        in a state where nothing was tried."""
        state = self._state(obs)
        w = np.asarray(weights, dtype=np.float64)
        best, choice = -np.inf, 0
        for action in self._tried(state):
            value = float(np.max(self._q_set(state, action) @ w))
            if value > best:
                best, choice = value, action
        return choice

    def predict_front(self, obs: Any) -> np.ndarray:
        """The non-dominated vectors of the tried actions' Q-sets in ``obs`` (morl-baselines'
        ``get_local_pcs`` without the untried placeholders), ``(k, reward_dim)``."""
        state = self._state(obs)
        sets = [self._q_set(state, a) for a in self._tried(state)]
        if not sets:
            return np.zeros((0, self.agent.num_objectives))
        return non_dominated(np.concatenate(sets))

    def track(self, obs: Any, target: Any) -> int:
        """The tried action whose ``R(s, a) + gamma q`` is nearest to ``target`` (L1, as morl-baselines'
        ``track_policy``); follow a return with ``target = (target - reward) / gamma`` after each step."""
        state = self._state(obs)
        goal = np.asarray(target, dtype=np.float64)
        agent = self.agent
        best, choice = np.inf, 0
        for action in self._tried(state):
            nd = np.array(sorted(agent.non_dominated[state][action]), dtype=np.float64)
            distance = np.abs(agent.avg_reward[state, action] + agent.gamma * nd - goal).sum(axis=1).min()
            if distance < best:
                best, choice = float(distance), action
        return choice

    # PQL has no save/load of its own: its tables go to an .npz
    def save(self, path: str | Path) -> None:
        """The tables (counts, mean rewards, non-dominated sets), step count and epsilon, to an ``.npz``."""
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"morl-baselines' PQL saves to an .npz file, got {path}")
        agent = self.agent
        sets = [np.array(sorted(s), dtype=np.float64).reshape(-1, agent.num_objectives)
                for row in agent.non_dominated for s in row]  # fmt: skip
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(
            path,
            counts=agent.counts,
            avg_reward=agent.avg_reward,
            set_sizes=np.array([len(s) for s in sets], dtype=np.int64),
            set_points=np.concatenate(sets) if sets else np.zeros((0, agent.num_objectives)),
            global_step=np.int64(agent.global_step),
            epsilon=np.float64(agent.epsilon),
        )

    @classmethod
    def load(cls, path: str | Path, env: gym.Env, seed: int = 0, **config: Any) -> PQL:
        adapter = cls.from_env(env, seed, **config)
        agent = adapter.agent
        n_states, n_actions, d = agent.num_states, agent.num_actions, agent.num_objectives
        try:
            with np.load(path, allow_pickle=False) as data:
                counts, avg_reward = data["counts"], data["avg_reward"]
                sizes, points = data["set_sizes"], data["set_points"]
                global_step, epsilon = int(data["global_step"]), float(data["epsilon"])
        except (OSError, KeyError, ValueError) as error:
            raise ValueError(f"cannot load {path} into PQL: {error}") from None
        expected = {
            "counts": (counts.shape, (n_states, n_actions)),
            "avg_reward": (avg_reward.shape, (n_states, n_actions, d)),
            "set_sizes": (sizes.shape, (n_states * n_actions,)),
            "set_points": (points.shape, (int(sizes.sum()) if sizes.size else 0, d)),
        }
        for name, (got, want) in expected.items():
            if got != want:
                raise ValueError(f"{path}: {name} has shape {got}, this env's PQL needs {want}")
        if np.any(sizes < 1):
            raise ValueError(f"{path}: every non-dominated set holds at least one vector")
        agent.counts, agent.avg_reward = counts.astype(np.float64), avg_reward.astype(np.float64)
        splits = np.split(points, np.cumsum(sizes)[:-1])
        agent.non_dominated = [
            [{tuple(map(float, p)) for p in splits[s * n_actions + a]} for a in range(n_actions)]
            for s in range(n_states)
        ]
        agent.global_step, agent.epsilon = global_step, epsilon
        return adapter
