"""morl-baselines agents as agents of the evaluation protocol and the harness, with no glue.

``wrap(agent)`` takes any morl-baselines ``MOAgent`` (built with ``log=False``) and returns an agent
with the methods the protocol and the harness call:

- ``act(obs, weights)``: the agent's own greedy ``eval(obs, w)`` with the dtypes it needs (a float32
  observation of its ``observation_shape``, a float32 weight), not its epsilon-greedy ``act``, which
  takes torch tensors. MORL/D's policies are stochastic: the most probable action of the policy whose
  weight is nearest. Pareto Q-learning has no ``eval``: the action whose Q-set holds the largest
  ``w . q`` (:class:`PQL` also offers ``predict_front`` and ``track``).
- ``learn(env, n_problems)`` or ``learn(env, n_steps=n)``: the agent's own ``train`` with an episode or
  a step budget. ``train`` runs once, in a thread, over the agent's whole life, and the env it learns in
  pauses it when the budget is spent (before the step past it, or before the reset after the last
  episode) and resumes it at the next ``learn``: so the harness' snapshots every ``eval_every``
  problems or steps see what one uninterrupted ``train`` call would have learned by then, with its
  schedules (epsilon, GPI-LS's weight search, MORL/D's exchanges) intact. The agent's own evaluations
  (GPI-LS's corner weights, MORL/D's archive) run on a copy of the env and are not counted.
- ``save(path)`` and ``load(path, env, **config)`` through the agent's own ``save`` and ``load``
  (Pareto Q-learning has none: its tables are written to an ``.npz``).

``Envelope``, ``GPILS``, ``GPIPD``, ``PQL`` and ``MORLD`` are the agents ``mo-lcs bench --agent
morl-baselines:<name>`` builds: ``from_env(env, seed, **config)`` calls the morl-baselines class with
the env, the seed, ``log=False`` (no wandb: the protocol's metrics replace it) and ``config`` (its
keyword arguments; ``config["train"]`` holds keyword arguments of its ``train``). torch and
morl_baselines are imported only when an agent is built, so the package works without them.
"""

from __future__ import annotations

import contextlib
import copy
import inspect
import io
import random
import threading
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from mo_lcs_envs.core.pareto import non_dominated

# A train budget that never ends by itself: the env pauses train() when learn()'s budget is spent.
UNLIMITED_STEPS = 2**62
INSTALL = "pip install morl-baselines (docs/morl_baselines.md)"


@dataclass(frozen=True)
class Algorithm:
    """One morl-baselines algorithm the harness knows by name."""

    name: str  # after "morl-baselines:" on the command line
    target: str  # module:Class in morl_baselines
    description: str
    #: the env steps per seed of a run that names no budget: deep agents budget steps, not episodes
    default_steps: int = 10_000


ALGORITHMS = (
    Algorithm(
        "envelope",
        "morl_baselines.multi_policy.envelope.envelope:Envelope",
        "Envelope Q-learning (Yang et al. 2019), from morl-baselines",
    ),
    Algorithm(
        "gpi-ls",
        "morl_baselines.multi_policy.gpi_pd.gpi_pd:GPILS",
        "GPI-LS (Alegre et al. 2023), from morl-baselines",
    ),
    Algorithm(
        "gpi-pd",
        "morl_baselines.multi_policy.gpi_pd.gpi_pd:GPIPD",
        "GPI-PD, model-based GPI-LS (Alegre et al. 2023), from morl-baselines",
    ),
    Algorithm(
        "pql",
        "morl_baselines.multi_policy.pareto_q_learning.pql:PQL",
        "Pareto Q-learning (Van Moffaert & Nowe 2014), from morl-baselines",
        50_000,  # its whole front on Deep Sea Treasure (gamma 0.99), from about 25,000 steps on
    ),
    Algorithm(
        "morld",
        "morl_baselines.multi_policy.morld.morld:MORLD",
        "MORL/D (Felten et al. 2024), from morl-baselines",
    ),
)


def available() -> bool:
    """Whether morl-baselines (and so torch) can be imported."""
    from importlib.util import find_spec

    return find_spec("morl_baselines") is not None and find_spec("torch") is not None


def _import(target: str) -> Any:
    import importlib

    module_name, _, attribute = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ImportError(f"{target} needs morl-baselines: {INSTALL} ({error})") from None
    return getattr(module, attribute)


def is_morl_baselines(obj: Any) -> bool:
    """Whether ``obj`` (a class or an instance) comes from morl-baselines (read without importing it)."""
    cls = obj if isinstance(obj, type) else type(obj)
    return any(c.__module__.split(".")[0] == "morl_baselines" for c in cls.__mro__)


# ------------------------------------------------------------------ a train() paused by its env
class _Closed(BaseException):
    """Raised inside a paused ``train`` when its agent is closed, to unwind it (a ``BaseException``, so
    no ``except Exception`` of the algorithm takes it for its own error)."""


class _PausedTrain:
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
        self.paused: _PausedTrain | None = None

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


# ------------------------------------------------------------------ the adapter
def _seed_everything(seed: int | None) -> None:
    """Seed the generators morl-baselines draws from besides its own (torch's, numpy's and Python's
    global ones: network initialisation, replay sampling, GPI's weight choice)."""
    if seed is None:
        return
    import torch

    torch.manual_seed(seed)
    np.random.seed(seed)  # noqa: NPY002  (the global generator is the one morl-baselines samples)
    random.seed(seed)


def _reference_point(env: gym.Env, gamma: float) -> np.ndarray:
    from mo_lcs_envs.evaluation.protocol import reference_point

    return reference_point(env, gamma)


def _discrete_observations(env: gym.Env, name: str) -> None:
    space = env.observation_space
    if not isinstance(space, gym.spaces.MultiDiscrete):
        raise ValueError(
            f"{name} needs integer observations (MultiDiscrete), got {space}: make a grid world with "
            "obs_mode='position'"
        )


def _named_constructor(algorithm: type) -> Callable[..., Any]:
    """``algorithm`` as a callable whose signature names its parameters: that of the first ``__init__``
    in its MRO that names them (GPILS passes ``*args, **kwargs`` on to GPIPD's), so that a config key
    it does not take is the harness' one-line error, not a TypeError from inside."""
    variadic = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    for klass in algorithm.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        named = [p for p in inspect.signature(init).parameters.values() if p.kind not in variadic]
        if len(named) > 1:  # more than self
            break
    else:
        return algorithm

    def construct(**kwargs: Any) -> Any:
        return algorithm(**kwargs)

    keyword = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in named[1:]]
    construct.__signature__ = inspect.Signature(keyword)  # type: ignore[attr-defined]
    return construct


class MorlBaselinesAgent:
    """A morl-baselines ``MOAgent`` as an agent of the protocol and the harness (see the module)."""

    algorithm: ClassVar[str | None] = None  # the morl-baselines module:Class a subclass builds
    #: keyword arguments of ``train`` the adapter sets itself (a file per iteration otherwise)
    fixed_train: ClassVar[Mapping[str, Any]] = {}

    def __init__(self, agent: Any, train: Mapping[str, Any] | None = None) -> None:
        if not is_morl_baselines(agent):
            raise TypeError(f"wrap() takes a morl-baselines agent, got {type(agent).__name__}")
        if getattr(agent, "log", False):
            raise ValueError(
                f"{type(agent).__name__} was built with log=True, which sends its metrics to wandb: build "
                "it with log=False (the protocol's metrics replace them)"
            )
        self.agent = agent
        self.train_kwargs = dict(train or {})
        self._check_train(type(agent), self.train_kwargs)
        learning_env = agent.env
        budget = learning_env if isinstance(learning_env, BudgetEnv) else BudgetEnv(learning_env)
        self.env = budget
        self._point_at(budget)
        self._paused = _PausedTrain(self._train, type(agent).__name__)
        budget.paused = self._paused

    def _point_at(self, budget: BudgetEnv) -> None:
        """Make every env reference of the agent the budget env (the agent steps through it)."""
        self.agent.env = budget

    # -------------------------------------------------------------- construction
    @classmethod
    def from_env(cls, env: gym.Env, seed: int = 0, **config: Any) -> MorlBaselinesAgent:
        """Build ``cls.algorithm`` for ``env`` with ``seed``, ``log=False`` and ``config`` (its keyword
        arguments; ``config["train"]``: keyword arguments of its ``train``)."""
        from mo_lcs_envs.benchmark.agents_registry import call_checked

        if cls.algorithm is None:
            raise TypeError("MorlBaselinesAgent.from_env needs a subclass naming its algorithm")
        algorithm = _import(cls.algorithm)
        values = dict(config)
        train = values.pop("train", {})
        if not isinstance(train, Mapping):
            raise ValueError(f"config['train'] must be a mapping of {algorithm.__name__}.train() arguments")
        cls._check_train(algorithm, train)  # before the agent is built (a replay buffer, networks)
        values = cls.defaults(env, values)
        _seed_everything(seed)
        env.action_space.seed(seed)
        budget = BudgetEnv(env)
        constructor = _named_constructor(algorithm)
        parameters = inspect.signature(constructor).parameters
        offered = {"env": budget, "seed": seed, "log": False}
        harness = {name: value for name, value in offered.items() if name in parameters}
        label = f"{algorithm.__name__}()"
        with contextlib.redirect_stdout(io.StringIO()):  # MORL/D prints its weights
            agent = call_checked(
                constructor, label, (), harness, values, offers="the env, the seed and log=False"
            )
        return cls(agent, train)

    @classmethod
    def defaults(cls, env: gym.Env, config: dict[str, Any]) -> dict[str, Any]:
        """``config`` with the arguments a subclass gives when the user does not."""
        return config

    @classmethod
    def _check_train(cls, algorithm: Any, train: Mapping[str, Any]) -> None:
        """A ``train`` argument ``algorithm.train`` does not take, or that the adapter gives, is a
        ``ValueError`` listing those it does take."""
        parameters = inspect.signature(algorithm.train).parameters
        given = {"self", "total_timesteps", "eval_env", "ref_point", *cls.fixed_train}
        unknown = sorted(set(train) - (set(parameters) - given))
        if unknown:
            settable = [p for p in parameters if p not in given]
            raise ValueError(
                f"{algorithm.__name__}.train() takes no argument(s) {', '.join(map(repr, unknown))} in "
                f"config['train']; it takes: {', '.join(settable)}"
            )

    # -------------------------------------------------------------- acting
    @property
    def gamma(self) -> float:
        """The agent's discount."""
        return float(self.agent.gamma)

    def _obs(self, obs: Any) -> np.ndarray:
        return np.asarray(obs, dtype=np.float32).reshape(self.agent.observation_shape)

    def act(self, obs: Any, weights: Any) -> int:
        """The agent's greedy ``eval(obs, w)``."""
        return int(self.agent.eval(self._obs(obs), np.asarray(weights, dtype=np.float32)))

    # -------------------------------------------------------------- learning
    def learn(
        self, env: gym.Env, n_problems: int | None = None, *, n_steps: int | None = None
    ) -> dict[str, list[int]]:
        """Go on with the agent's ``train`` for ``n_problems`` whole episodes or ``n_steps`` env steps of
        ``env``, the env it was built with; returns ``{"steps": steps of each episode it finished}``."""
        if env is not self.env and env is not self.env.env:
            raise ValueError(
                f"{type(self.agent).__name__} learns in the env it was built with (morl-baselines agents "
                "keep theirs): pass that env to learn()"
            )
        if (n_problems is None) == (n_steps is None):
            raise ValueError(
                "learn() takes a budget of n_problems episodes or n_steps env steps, one of them"
            )
        budget = n_problems if n_steps is None else n_steps
        if isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < 0:
            raise ValueError(f"the budget must be a non-negative integer, got {budget!r}")
        if budget == 0:
            return {"steps": []}
        if n_steps is None:
            episodes = self._paused.run(episodes=int(budget))
        else:
            episodes = self._paused.run(steps=int(budget))
        if self._paused.finished:
            warnings.warn(
                f"{type(self.agent).__name__}.train() has returned by itself: it learns no more",
                RuntimeWarning,
                stacklevel=2,
            )
        return {"steps": episodes}

    def _train(self) -> Any:
        """The one ``train`` call, from the thread of :class:`_PausedTrain`."""
        agent = self.agent
        parameters = inspect.signature(agent.train).parameters
        offered: dict[str, Any] = {
            "total_timesteps": UNLIMITED_STEPS,
            "eval_env": copy.deepcopy(self.env.env),
            "ref_point": _reference_point(self.env.env, self.gamma),
            **self.fixed_train,
        }
        kwargs = {name: value for name, value in offered.items() if name in parameters}
        return agent.train(**kwargs, **self.train_kwargs)

    def close(self) -> None:
        """End the paused ``train`` (the harness calls it after the last snapshot); idempotent."""
        self._paused.close()

    # -------------------------------------------------------------- files
    def save(self, path: str | Path) -> None:
        """Through the agent's own ``save`` (without its replay buffer), to ``path``, a ``.tar`` file."""
        path = Path(path)
        if path.suffix != ".tar":
            raise ValueError(
                f"{type(self.agent).__name__} saves to a .tar file (morl-baselines' format), got {path}"
            )
        path.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.redirect_stdout(io.StringIO()):
            self.agent.save(save_dir=str(path.parent), filename=path.stem, save_replay_buffer=False)

    @classmethod
    def load(cls, path: str | Path, env: gym.Env, seed: int = 0, **config: Any) -> MorlBaselinesAgent:
        """An agent built by ``from_env(env, seed, **config)`` (the settings it was saved with) with the
        parameters in ``path`` loaded by the agent's own ``load``."""
        adapter = cls.from_env(env, seed, **config)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                adapter.agent.load(str(path), load_replay_buffer=False)
        except Exception as error:
            name = type(adapter.agent).__name__
            raise ValueError(
                f"cannot load {path} into {name}: {type(error).__name__}: {' '.join(str(error).split())[:300]} "
                "(a file its save() wrote, built with the same config?)"
            ) from None
        return adapter

    def __repr__(self) -> str:
        return f"wrap({type(self.agent).__name__})"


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
            gamma = config.get("gamma", inspect.signature(_import(cls.algorithm)).parameters["gamma"].default)
            config["ref_point"] = _reference_point(env, float(gamma))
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


ADAPTERS: dict[str, type[MorlBaselinesAgent]] = {
    "Envelope": Envelope,
    "GPILS": GPILS,
    "GPIPD": GPIPD,
    "PQL": PQL,
    "MORLD": MORLD,
}


def adapter_class(obj: Any) -> type[MorlBaselinesAgent]:
    """The adapter for a morl-baselines class or agent: by the nearest class of its MRO that has one (a
    subclass of Envelope is an Envelope), else the generic :class:`MorlBaselinesAgent`."""
    cls = obj if isinstance(obj, type) else type(obj)
    for base in cls.__mro__:
        if base.__module__.split(".")[0] == "morl_baselines" and base.__name__ in ADAPTERS:
            return ADAPTERS[base.__name__]
    return MorlBaselinesAgent


def wrap(agent: Any, train: Mapping[str, Any] | None = None) -> MorlBaselinesAgent:
    """``agent``, a morl-baselines ``MOAgent`` built with ``log=False``, as an agent of the protocol;
    ``train`` holds keyword arguments for its ``train`` (the adapter gives the budget, ``eval_env`` and
    ``ref_point``). An agent already wrapped is returned as it is."""
    if isinstance(agent, MorlBaselinesAgent):
        return agent
    return adapter_class(agent)(agent, train)


def adapter_for(cls: type) -> type[MorlBaselinesAgent]:
    """The adapter class that builds ``cls`` itself, a morl-baselines class or a subclass of one (what
    ``module:Class`` on the command line names): its :func:`adapter_class`, with ``cls`` as algorithm."""
    adapter = adapter_class(cls)
    target = f"{cls.__module__}:{cls.__qualname__}"
    if adapter.algorithm == target:
        return adapter
    return type(cls.__name__, (adapter,), {"algorithm": target, "__module__": __name__})


def from_class(cls: type, env: gym.Env, seed: int, config: Mapping[str, Any]) -> MorlBaselinesAgent:
    """A morl-baselines class, built and wrapped as the registered names are (``from_env``)."""
    return adapter_for(cls).from_env(env, seed, **config)
