"""The one backend switch: the numba and numpy paths give the same learning curve and population for one
seed, every agent reports the same path name, the background compile, and a cache that follows edits."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from mo_gymnasium.wrappers import LinearReward

import agents
import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import MOXCS, XCS, MOXCSConfig, ParetoQLearning, QLearning, XCSConfig
from agents.lcs import backend, population

needs_numba = pytest.mark.skipif(not backend.NUMBA_AVAILABLE, reason="numba is not installed")


def _run(make_agent, make_env, problems):
    agent = make_agent()
    history = agent.learn(make_env(), problems)
    return history, agent.core.pop.arrays()


@needs_numba
@pytest.mark.parametrize(
    "kind", ["xcs", "xcs-roulette", "moxcs", "moxcs-interval", "moxcs-roulette", "moxcs-accrued"]
)
def test_same_seed_same_curve_on_both_paths(kind, monkeypatch):
    """Every operator runs on both paths: covering, matching, tournament and roulette selection,
    crossover, mutation of both condition types, GA and action-set subsumption, insertion with the
    identical check, deletion, the neighbour update, and the growth of the population arrays."""
    monkeypatch.setattr(population, "INITIAL_SLOTS", 32)  # the arrays grow during the run
    if kind.startswith("xcs"):
        if kind == "xcs":
            cfg = XCSConfig(n=150, theta_ga=5, do_action_set_subsumption=True)
        else:
            cfg = XCSConfig(n=300, theta_ga=5, selection="roulette", mu=0.2, p_hash=0.5,
                            child_initial="error", epsilon_i=0.5)  # fmt: skip

        def make_env():
            return LinearReward(gym.make("MOMaze4-v0"), weight=np.array([0.5, 0.5]))

        def make_agent():
            env = make_env()
            return XCS(env.observation_space, env.action_space, config=cfg, seed=3)
    else:
        env_id = "MODeepSeaTreasure-v0" if kind in ("moxcs-interval", "moxcs-accrued") else "MOMaze4-v0"
        cfg = MOXCSConfig(n=400, n_weights=3, n_neighbours=2, theta_ga=5, neighbour_update=True, s_0=2)
        if kind == "moxcs-roulette":
            cfg = cfg.replace(selection="roulette", mu=0.2, do_action_set_subsumption=True, n=250,
                              child_initial="crossover", p_i=(5.0, -1.0), epsilon_i=(0.1, 0.01),
                              f_i=(2.0, 0.5))  # fmt: skip
        if kind == "moxcs-accrued":
            cfg = cfg.replace(scalarisation="tchebycheff", accrued=True, gamma=1.0)

        def make_env():
            return gym.make(env_id)

        def make_agent():
            env = make_env()
            return MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=3)

    with backend.use_numba(True):
        h_nb, pop_nb = _run(make_agent, make_env, 40)
    with backend.use_numba(False):
        h_np, pop_np = _run(make_agent, make_env, 40)
    assert h_nb.steps == h_np.steps
    assert h_nb.exploit_steps == h_np.exploit_steps
    for a, b in zip(h_nb.returns, h_np.returns, strict=True):
        assert np.array_equal(a, b)
    for name in pop_nb:
        assert np.array_equal(pop_nb[name], pop_np[name]), name
    assert pop_nb["num"].shape[0] > 32  # the arrays grew, identically


@needs_numba
def test_environment_variable_selects_numpy_path():
    code = "from agents.lcs import backend; print(backend.name())"
    env = {**os.environ, backend.ENV_VAR: "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "numpy"
    env.pop(backend.ENV_VAR)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "numba"


def test_numpy_fallback_warns_once_without_numba():
    """With numba unimportable the numpy path is used and exactly one warning says so."""
    code = (
        "import sys, warnings\n"
        "sys.modules['numba'] = None\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    import agents\n"
        "    from agents.lcs import backend, kernels, core\n"
        "print(backend.name(), sum('numba' in str(x.message) for x in w))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != backend.ENV_VAR}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["numpy", "1"]


class FakeHelper:
    """Stands in for the compile helper process: ``poll()`` is None until ``finish(code)``."""

    def __init__(self) -> None:
        import tempfile

        self.code = None
        self.log = tempfile.TemporaryFile()  # noqa: SIM115 - read and closed like the real helper's log
        self.polls = 0

    def finish(self, code: int, message: bytes = b"") -> None:
        self.log.write(message)
        self.code = code

    def poll(self):
        self.polls += 1
        return self.code

    def wait(self, timeout=None):
        return self.code


@pytest.fixture
def background(monkeypatch):
    """The numba path selected but not compiled yet: one helper still running."""
    helper = FakeHelper()
    monkeypatch.setattr(backend, "_state", {"numba": True, "forced": False, "ready": False})
    monkeypatch.setattr(backend, "_helpers", {"fake": helper})
    monkeypatch.setattr(backend, "prepare", lambda agent: None)
    return helper


def _moxcs(seed=5):
    env = gym.make("MOMaze4-v0")
    cfg = MOXCSConfig(n=400, n_weights=3, n_neighbours=2, theta_ga=5)
    return env, MOXCS(env.observation_space, env.action_space, reward_dim=2, config=cfg, seed=seed)


@needs_numba
def test_an_agent_moves_to_the_compiled_path_between_problems_with_the_same_curve(background):
    """Until the helper is done the agent runs on numpy; it moves at the next problem, and the run is the
    one it would have been on either path alone."""
    paths = []

    def flip_after_three(agent, problem, history):
        paths.append(backend.numba_enabled())
        if problem == 2:
            background.finish(0)

    env, agent = _moxcs()
    switched = agent.learn(env, 8, callback=flip_after_three)
    assert paths == [False] * 3 + [True] * 5
    with backend.use_numba(True):
        env, agent = _moxcs()
        compiled = agent.learn(env, 8)
    assert switched.steps == compiled.steps and switched.exploit_steps == compiled.exploit_steps


@needs_numba
def test_a_failed_compile_warns_once_and_keeps_the_numpy_path(background):
    background.finish(1, b"Traceback ...\nnumba.core.errors.TypingError: boom\n")
    with pytest.warns(RuntimeWarning, match="TypingError: boom"):
        backend.refresh()
    assert not backend.numba_enabled() and backend.name() == "numba"
    assert backend._helpers == {"fake": "failed"}
    backend.refresh()  # no second warning: the helper is settled


@needs_numba
def test_one_helper_per_kind_of_agent_and_none_for_a_warm_cache(monkeypatch, tmp_path):
    started = []
    monkeypatch.setattr(backend, "_state", {"numba": True, "forced": False, "ready": False})
    monkeypatch.setattr(backend, "_helpers", {})
    monkeypatch.setattr(backend, "marker_path", lambda key: tmp_path / f"{len(key)}-{key.count('Box')}.ok")
    monkeypatch.setattr(backend, "_start_helper", lambda agent, key: started.append(key) or FakeHelper())
    _moxcs(0), _moxcs(1)  # the same kind twice: one helper
    assert len(started) == 1 and "MOXCS|MultiBinary" in started[0]
    env = gym.make("MODeepSeaTreasure-v0")
    backend.marker_path(f"agents.moxcs.MOXCS|MultiDiscrete|{env.observation_space.dtype}").touch()
    MOXCS(env.observation_space, env.action_space, reward_dim=2, seed=0)  # cached already: no helper
    assert len(started) == 1
    assert not backend.numba_enabled()  # the first helper is still running


@needs_numba
def test_the_helper_builds_the_agent_it_is_asked_for_and_writes_its_marker(tmp_path):
    """The real helper process: a fresh numba cache folder (seeded with this tree's cached kernels, so
    that it loads rather than compiles most of them) has no marker, so building an XCS starts the helper,
    which rebuilds the agent from the pickled request, runs it on a synthetic env and leaves the marker;
    a process started afterwards is on the compiled path at once, with no helper."""
    env = {k: v for k, v in os.environ.items() if k != backend.ENV_VAR}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    folder_code = "from agents.lcs import backend; print(backend._cache_folder())"
    fresh = Path(subprocess.run([sys.executable, "-c", folder_code], env=env, capture_output=True,
                                text=True, check=True).stdout.strip())  # fmt: skip
    fresh.mkdir(parents=True, exist_ok=True)
    for cached in backend._cache_folder().glob("*.nb[ic]"):
        shutil.copy(cached, fresh / cached.name)
    code = (
        "import gymnasium as gym, mo_lcs_envs\n"
        "from agents import XCS\n"
        "from agents.lcs import backend\n"
        "from mo_gymnasium.wrappers import LinearReward\n"
        "import numpy as np\n"
        "env = LinearReward(gym.make('MOMaze4-v0'), weight=np.array([0.5, 0.5]))\n"
        "agent = XCS(env.observation_space, env.action_space, seed=0)\n"
        "print(len(backend._helpers), backend.numba_enabled(), backend.wait_compiled(900), backend.numba_enabled())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["1", "False", "True", "True"], out.stdout + out.stderr
    assert len(list(fresh.glob("mo-lcs-compiled-*.ok"))) == 1
    again = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert again.stdout.split() == ["1", "True", "True", "True"]  # the marker: compiled from the start


def test_every_agent_reports_the_one_backend_name():
    """The tabular agents and the classifier systems report the path of the same switch."""
    env = gym.make("MOMaze4-v0")
    xcs_env = LinearReward(env, weight=np.array([0.5, 0.5]))
    built = [
        XCS(xcs_env.observation_space, xcs_env.action_space, config=XCSConfig(n=100), seed=0),
        MOXCS(
            env.observation_space,
            env.action_space,
            reward_dim=2,
            config=MOXCSConfig(n=100, n_weights=1, n_neighbours=1),
            seed=0,
        ),
        ParetoQLearning(env.observation_space, env.action_space, reward_dim=2, seed=0),
        QLearning(xcs_env.observation_space, xcs_env.action_space, seed=0),
    ]
    assert backend.name() in ("numba", "numpy")
    for agent in built:
        assert f"backend={backend.name()})" in repr(agent), repr(agent)


MATCH_SCRIPT = """
import numpy as np
from agents.lcs import backend, classifiers
from agents.lcs.classifiers import Newcomer
from agents.lcs.conditions import Ternary
from agents.lcs.population import Population
rep = Ternary(3, (3,))
pop = Population(rep.width, rep.dtype, 1, 10)
for genes in ([1, 2, 2], [0, 2, 2], [2, 2, 2]):  # 1##, 0##, ###
    a, b = rep.from_genes(np.array(genes))
    pop.add(Newcomer(a, b, 0, 0, np.zeros(1), np.zeros(1), np.ones(1), 1.0))
match = backend.compiled(classifiers.match)
slots = match(pop.record, rep.encode(np.array([1, 0, 0])), rep.record).tolist()
print(slots, sum(match.stats.cache_hits.values()))
"""


@needs_numba
def test_an_edited_primitive_is_compiled_again_not_served_from_the_cache(tmp_path):
    """numba checks a cached function against its own file alone; every function of the package is stamped
    with all the package's sources instead. In a copy of the package, the operator ``match`` (in
    ``classifiers.py``) loads from the cache on a second run, and an edit to the primitive it calls (in
    ``kernels.py``) is compiled and shows on the next."""
    source = tmp_path / "src"
    shutil.copytree(
        Path(agents.__file__).parent, source / "agents", ignore=shutil.ignore_patterns("__pycache__")
    )
    env = {k: v for k, v in os.environ.items() if k != backend.ENV_VAR}
    env.update(PYTHONPATH=str(source), NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def run() -> str:
        out = subprocess.run([sys.executable, "-c", MATCH_SCRIPT], env=env, cwd=tmp_path, capture_output=True,
                             text=True, check=True)  # fmt: skip
        return out.stdout.strip()

    assert run() == "[0, 2] 0"  # compiled
    assert run() == "[0, 2] 1"  # loaded from the cache
    kernels = source / "agents" / "lcs" / "kernels.py"
    text = kernels.read_text()
    assert text.count("out[k] = i\n") == 2  # one loop per representation
    kernels.write_text(text.replace("out[k] = i\n", "out[k] = i + 100\n"))
    assert run() == "[100, 102] 0"  # the edit, compiled again
