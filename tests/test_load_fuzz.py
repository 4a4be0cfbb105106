"""``load`` trusts nothing in a file: mutated saves of every agent are refused or load as the same agent.

For each agent a trained save is mutated one field at a time (an array's values, shape or dtype, a
field removed, a value of the JSON header replaced), and each mutated file is loaded and used in a
forked child process, so that a crash in a compiled kernel fails the test instead of killing pytest.
The child reports one outcome: refused with a ``ValueError``, or loaded as an agent that acts exactly
as the saved one on a fixed set of observations and weights. Anything else (another exception, other
actions, a crash, a hang) fails. The array mutations are invalid by construction (out-of-range indices
and counts, NaN and infinities, wrong shapes and dtypes) or leave what ``act`` reads unchanged. A
header value may also redefine the agent validly (another action space ``start``, a larger ``N``): the
agent it then loads must be that agent, acting inside its own action space.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mo_gymnasium.wrappers import LinearReward

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, ParetoQLearning, ParetoXCS, QLearning, XCSConfig

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="the cases run in forked children")

REFUSED, SAME, OTHER_ACTIONS, OTHER_ERROR, REDEFINED = 10, 11, 12, 13, 14
OUTCOMES = {REFUSED: "refused", SAME: "the same agent", OTHER_ACTIONS: "other actions", OTHER_ERROR: "another error",
            REDEFINED: "the agent its header now defines"}  # fmt: skip
CHILD_SECONDS = 60


@dataclass
class Saved:
    """A trained agent's file, what its arrays and header hold, and how it acts."""

    cls: type
    path: Path
    arrays: dict[str, np.ndarray]
    meta: dict[str, Any]
    probes: list[Any]
    weights: list[np.ndarray | None]
    actions: list[int]
    definition: tuple[Any, ...]


def _definition(agent: Any) -> tuple[Any, ...]:
    return (agent.config, agent.observation_space, agent.action_space, getattr(agent, "reward_dim", 1))


def _acts(agent: Any, probes: list[Any], weights: list[np.ndarray | None]) -> list[int]:
    return [int(agent.act(obs) if w is None else agent.act(obs, w)) for obs in probes for w in weights]


def _saved(name: str, folder: Path) -> Saved:
    if name in ("XCS", "QLearning"):
        env = LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))
        cls = XCS if name == "XCS" else QLearning
        kwargs = {"config": XCSConfig(n=400)} if name == "XCS" else {}
        weights: list[np.ndarray | None] = [None]
    else:
        env_id = "MODeepSeaTreasure-v0" if name == "MOXCS-interval" else "MOMaze4-v0"
        env = gym.make(env_id, **({"obs_mode": "position"} if name == "ParetoQLearning" else {}))
        cls = {
            "MOXCS": MOXCS,
            "MOXCS-interval": MOXCS,
            "ParetoXCS": ParetoXCS,
            "ParetoQLearning": ParetoQLearning,
        }[name]
        kwargs = {"reward_dim": 2}
        if cls is MOXCS:
            kwargs["config"] = MOXCSConfig(n=600, n_weights=3, n_neighbours=2)
        weights = [np.array([0.9, 0.1]), np.array([0.5, 0.5]), np.array([0.1, 0.9])]
    agent = cls(env.observation_space, env.action_space, seed=0, **kwargs)
    agent.learn(env, 15)
    path = folder / f"{name}.npz"
    agent.save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: np.array(data[key]) for key in data.files if key != "meta"}
        meta = json.loads(str(data["meta"][()]))
    probes = [env.reset(seed=s)[0] for s in range(6)]
    return Saved(cls, path, arrays, meta, probes, weights, _acts(agent, probes, weights), _definition(agent))


AGENTS = ("XCS", "MOXCS", "MOXCS-interval", "ParetoXCS", "ParetoQLearning", "QLearning")


@pytest.fixture(scope="module")
def saves(tmp_path_factory) -> dict[str, Saved]:
    folder = tmp_path_factory.mktemp("saves")
    return {name: _saved(name, folder) for name in AGENTS}


# ------------------------------------------------------------------------------------------ mutations
INTS = (-1, -(2**63), 10**6, 2**62)
FLOATS = (float("nan"), float("inf"), float("-inf"))
DTYPES = (np.float32, np.int32, np.bool_, np.uint8, np.complex64, np.str_)


def _mutate_array(value: np.ndarray, kind: str, draw: Any) -> np.ndarray | None:
    """One mutation of an array (None: remove the field)."""
    if kind == "value":
        if value.size == 0:
            return np.zeros((1, *value.shape[1:]), dtype=value.dtype) + 1
        out = value.copy()
        index = draw(st.integers(0, value.size - 1))
        flat = out.reshape(-1)
        if value.dtype.kind == "f":
            flat[index] = draw(st.sampled_from(FLOATS))
        elif value.dtype.kind == "u":
            flat[index] = np.uint64(draw(st.sampled_from(INTS)) % 2**64).astype(value.dtype)
        else:
            flat[index] = draw(st.sampled_from(INTS))
        return out
    if kind == "shape":
        change = draw(
            st.sampled_from(("drop-row", "add-row", "flatten", "scalar", "add-axis", "drop-column"))
        )
        if change == "drop-row":
            return value[:-1]
        if change == "add-row":
            return (
                np.concatenate([value, value[-1:]])
                if value.size
                else np.zeros((1, *value.shape[1:]), value.dtype)
            )
        if change == "flatten":
            return value.reshape(-1)
        if change == "scalar":
            return np.array(value.reshape(-1)[0] if value.size else 0, dtype=value.dtype)
        if change == "add-axis":
            return value[..., None]
        return value[..., :-1] if value.ndim > 1 else value[:0]
    if kind == "dtype":
        target = draw(st.sampled_from(DTYPES))
        with np.errstate(all="ignore"):
            return value.astype(target)
    return None  # "remove"


def _bad_value(draw: Any) -> Any:
    return draw(st.sampled_from((-1, None, "x", 10**30, 2.5, float("nan"), [1], {"a": 1}, True)))


@st.composite
def mutations(draw: Any, saved: Saved) -> tuple[str, dict[str, np.ndarray], dict[str, Any]]:
    arrays, meta = dict(saved.arrays), json.loads(json.dumps(saved.meta))
    if draw(st.booleans()):
        name = draw(st.sampled_from(sorted(arrays)))
        kind = draw(st.sampled_from(("value", "value", "shape", "dtype", "remove")))
        mutated = _mutate_array(arrays[name], kind, draw)
        if mutated is None:
            del arrays[name]
        else:
            arrays[name] = mutated
        return f"array {name}: {kind}", arrays, meta
    key = draw(st.sampled_from(sorted(k for k in meta if k not in ("format", "agent", "version"))))
    if isinstance(meta[key], dict) and meta[key] and draw(st.booleans()):
        inner = draw(st.sampled_from(sorted(meta[key])))
        meta[key][inner] = _bad_value(draw)
        return f"header {key}.{inner} = {meta[key][inner]!r}", arrays, meta
    if draw(st.booleans()):
        del meta[key]
        return f"header {key} removed", arrays, meta
    meta[key] = _bad_value(draw)
    return f"header {key} = {meta[key]!r}", arrays, meta


# ------------------------------------------------------------------------------------------ the child
def _write(path: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    with open(path, "wb") as handle:  # np.savez pickles an object array; load must refuse that too
        np.savez(handle, meta=np.array(json.dumps(meta)), **arrays)


def _run_child(saved: Saved, path: Path, header: bool = False) -> int:
    """Load and use ``path`` in a forked child; its exit status is the outcome (or a signal)."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        os.close(read)
        code = OTHER_ERROR
        try:
            signal.alarm(CHILD_SECONDS)  # a hang ends the child with SIGALRM
            try:
                agent = saved.cls.load(path)
            except ValueError:
                code = REFUSED
            else:
                acts = _acts(agent, saved.probes, saved.weights)
                if acts == saved.actions:
                    code = SAME
                elif _definition(agent) != saved.definition and all(
                    agent.action_space.contains(a) for a in acts
                ):
                    code = REDEFINED
                else:
                    code = OTHER_ACTIONS
        except BaseException as error:
            os.write(write, f"{type(error).__name__}: {error}"[:2000].encode())
        finally:
            os._exit(code)
    os.close(write)
    with os.fdopen(read, "rb") as pipe:
        message = pipe.read().decode(errors="replace")
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        pytest.fail(f"{path.name}: the child died of signal {signal.Signals(os.WTERMSIG(status)).name}")
    code = os.WEXITSTATUS(status)
    allowed = (REFUSED, SAME, REDEFINED) if header else (REFUSED, SAME)
    assert code in allowed, f"{path.name}: {OUTCOMES.get(code, code)} {message}"
    return code


def _fuzz(saved: Saved, folder: Path, examples: int) -> None:
    counts = {REFUSED: 0, SAME: 0, REDEFINED: 0}

    @settings(max_examples=examples, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))  # fmt: skip
    @given(case=mutations(saved))
    def check(case: tuple[str, dict[str, np.ndarray], dict[str, Any]]) -> None:
        description, arrays, meta = case
        path = folder / "mutated.npz"
        _write(path, arrays, meta)
        try:
            counts[_run_child(saved, path, header=description.startswith("header"))] += 1
        except AssertionError as error:
            raise AssertionError(f"{saved.cls.__name__}, {description}: {error}") from None

    check()
    print(f"{saved.cls.__name__}: {counts[REFUSED]} refused, {counts[SAME]} loaded unchanged, "
          f"{counts[REDEFINED]} loaded as their header's new agent", file=sys.stderr)  # fmt: skip
    assert counts[REFUSED] > examples // 2  # most mutations are invalid: the checks did refuse them


def test_the_unmutated_saves_load_as_the_same_agents(saves, tmp_path):
    for saved in saves.values():
        _write(tmp_path / "same.npz", saved.arrays, saved.meta)
        assert _run_child(saved, tmp_path / "same.npz") == SAME


@pytest.mark.parametrize("name", AGENTS)
def test_mutated_saves_are_refused_or_load_unchanged(name, saves, tmp_path):
    _fuzz(saves[name], tmp_path, 200)


@pytest.mark.slow
@pytest.mark.parametrize("name", AGENTS)
def test_many_more_mutated_saves_are_refused_or_load_unchanged(name, saves, tmp_path):
    _fuzz(saves[name], tmp_path, 3000)
