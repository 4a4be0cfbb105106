"""Attacks a hostile or unlucky user makes, collected so they stay fixed.

Nothing a user saved is ever destroyed (writes replace regular files only), no file crashes the
interpreter (``load`` checks every array before a kernel sees it), and bad settings are errors at once
instead of hangs. Device files are never touched: the tests make their own with ``mknod`` in a temporary
folder (root only; skipped otherwise), FIFOs, sockets and symlinks.
"""

from __future__ import annotations

import os
import socket
import stat
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs  # noqa: F401  (registers the ids)
from agents import (
    MOXCS,
    XCS,
    MOXCSConfig,
    ParetoQLearning,
    ParetoQLearningConfig,
    ParetoXCS,
    ParetoXCSConfig,
    QLearning,
    QLearningConfig,
    XCSConfig,
)
from mo_lcs_envs._files import atomic_path, check_writable, write_atomically

IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


# ------------------------------------------------------------------------------ writes: special files
def _char_device(folder: Path) -> Path:
    """A copy of /dev/null's device node inside ``folder`` (major 1, minor 3)."""
    if not IS_ROOT:
        pytest.skip("mknod of a character device needs root")
    path = folder / "null"
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    return path


def _fifo(folder: Path) -> Path:
    path = folder / "fifo"
    os.mkfifo(path)
    return path


def _socket(folder: Path) -> Path:
    path = folder / "sock"
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(path))
    server.close()
    return path


SPECIAL = {"character device": _char_device, "FIFO": _fifo, "socket": _socket}


def _pql():
    env = gym.make("MOMaze4-v0")
    return ParetoQLearning(env.observation_space, env.action_space, reward_dim=2)


WRITERS = {
    "agent.save": lambda path: _pql().save(path),
    "write_atomically": lambda path: write_atomically(path, lambda handle: handle.write(b"results")),
    "atomic_path": lambda path: atomic_path(path).__enter__(),
}


def _still(path: Path, kind: str) -> bool:
    mode = os.lstat(path).st_mode
    return {"character device": stat.S_ISCHR, "FIFO": stat.S_ISFIFO, "socket": stat.S_ISSOCK}[kind](mode)


@pytest.mark.parametrize("writer", sorted(WRITERS))
@pytest.mark.parametrize("kind", sorted(SPECIAL))
def test_a_special_file_is_never_replaced(kind, writer, tmp_path):
    path = SPECIAL[kind](tmp_path)
    with pytest.raises(ValueError, match=f"{path}.*{kind}, not a regular file"):
        WRITERS[writer](path)
    assert _still(path, kind)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary left beside it


@pytest.mark.parametrize("writer", sorted(WRITERS))
@pytest.mark.parametrize("kind", sorted(SPECIAL))
def test_a_symlink_to_a_special_file_is_refused_and_both_stay(kind, writer, tmp_path):
    target = SPECIAL[kind](tmp_path)
    link = tmp_path / "results.npz"
    link.symlink_to(target)
    with pytest.raises(ValueError, match=f"{link} \\(a link to {target}\\).*{kind}"):
        WRITERS[writer](link)
    assert link.is_symlink() and _still(target, kind)


def test_saving_to_a_copy_of_dev_null_as_root_leaves_the_device():
    """The reported attack, as its shell commands ran: mknod a /dev/null twin, save() onto it, stat it."""
    if not IS_ROOT:
        pytest.skip("mknod of a character device needs root")
    code = (
        "import sys, gymnasium as gym, mo_lcs_envs\n"
        "from agents import ParetoQLearning as P\n"
        "e = gym.make('MOMaze4-v0')\n"
        "P(e.observation_space, e.action_space, reward_dim=2).save(sys.argv[1])\n"
    )
    folder = Path(subprocess.run(["mktemp", "-d"], capture_output=True, text=True, check=True).stdout.strip())
    try:
        subprocess.run(["mknod", "-m", "666", str(folder / "null"), "c", "1", "3"], check=True)
        result = subprocess.run([sys.executable, "-c", code, str(folder / "null")], capture_output=True, text=True)
        kind = subprocess.run(["stat", "-c", "%F", str(folder / "null")], capture_output=True, text=True).stdout
        assert result.returncode == 1 and "not a regular file" in result.stderr.splitlines()[-1]
        assert kind.strip() == "character special file"
    finally:
        subprocess.run(["rm", "-rf", str(folder)], check=True)


@pytest.mark.parametrize("writer", sorted(set(WRITERS) - {"atomic_path"}))
def test_a_symlink_to_a_file_writes_the_file_beside_it(writer, tmp_path):
    real = tmp_path / "store" / "real.npz"
    real.parent.mkdir()
    real.write_bytes(b"old")
    real.chmod(0o640)
    link = tmp_path / "link.npz"
    link.symlink_to(real)
    WRITERS[writer](link)
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_bytes() != b"old" and stat.S_IMODE(real.stat().st_mode) == 0o640
    assert sorted(p.name for p in real.parent.iterdir()) == ["real.npz"]


def test_the_writability_probe_writes_real_bytes(tmp_path, monkeypatch):
    """An empty file can be created on a full disk; the probe writes (and flushes) data, so a full disk
    is found before any work starts."""
    written = []
    real_open = open

    def recording_open(file, mode="r", *args, **kwargs):
        handle = real_open(file, mode, *args, **kwargs)
        if "w" in mode:
            original = handle.write
            handle.write = lambda data: written.append(len(data)) or original(data)
        return handle

    monkeypatch.setattr("builtins.open", recording_open)
    check_writable(tmp_path)
    assert sum(written) >= 4096
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_fails_the_probe():
    """On a tmpfs filled to the last byte, creating an empty file still works, the probe does not."""
    if not IS_ROOT or not Path("/usr/bin/unshare").exists():
        pytest.skip("mounting a tmpfs in a private mount namespace needs root and util-linux's unshare")
    code = (
        "import errno, os, sys\n"
        "from mo_lcs_envs._files import check_writable\n"
        "d = sys.argv[1]\n"
        "fd = os.open(os.path.join(d, 'fill'), os.O_WRONLY | os.O_CREAT)\n"
        "for size in (4096, 1):\n"
        "    try:\n"
        "        while True:\n"
        "            os.write(fd, b'x' * size)\n"
        "    except OSError:\n"
        "        pass\n"
        "os.close(fd)\n"
        "open(os.path.join(d, 'empty'), 'wb').close()  # an empty file still fits\n"
        "try:\n"
        "    check_writable(d)\n"
        "except OSError as e:\n"
        "    print('refused', e.errno == errno.ENOSPC, d in str(e))\n"
    )
    script = 'd=$(mktemp -d) && mount -t tmpfs -o size=100k tmpfs "$d" && exec "$0" -c "$1" "$d"'
    result = subprocess.run(
        ["unshare", "--mount", "sh", "-c", script, sys.executable, code], capture_output=True, text=True
    )
    assert result.stdout.split() == ["refused", "True", "True"], result.stdout + result.stderr


@pytest.mark.parametrize("cls", [MOXCS, ParetoXCS, XCS, QLearning, ParetoQLearning])
def test_every_agent_refuses_to_save_over_a_fifo(cls, tmp_path):
    env = gym.make("MOMaze4-v0")
    scalar = cls in (XCS, QLearning)
    agent = cls(env.observation_space, env.action_space, **({} if scalar else {"reward_dim": 2}))
    path = _fifo(tmp_path)
    with pytest.raises(ValueError, match="FIFO, not a regular file"):
        agent.save(path)
    assert stat.S_ISFIFO(os.lstat(path).st_mode)


# ------------------------------------------------------------------------------ configs that cannot learn
def test_a_population_bound_below_what_covering_needs_is_refused_at_once():
    """``MOXCSConfig(n=40)`` on Maze4 (4 actions x 11 weights = 44 covering classifiers) hung learn():
    covering and deletion undid each other in a compiled loop, past Ctrl-C."""
    env = gym.make("MOMaze4-v0")
    with pytest.raises(ValueError, match=r"MOXCSConfig.n = 40 is below the 44 classifiers covering needs"):
        MOXCS(env.observation_space, env.action_space, reward_dim=2, config=MOXCSConfig(n=40))
    with pytest.raises(ValueError, match=r"XCSConfig.n = 3 is below the 4"):
        XCS(env.observation_space, env.action_space, config=XCSConfig(n=3))
    with pytest.raises(ValueError, match=r"ParetoXCSConfig.n = 2 is below the 3"):
        ParetoXCS(env.observation_space, env.action_space, reward_dim=2, config=ParetoXCSConfig(n=2, theta_mna=3))
    agent = MOXCS(env.observation_space, env.action_space, reward_dim=2, config=MOXCSConfig(n=44), seed=0)
    assert len(agent.learn(env, 1).steps) == 1  # the smallest bound that works returns


BOOL_CONFIGS = [MOXCSConfig, XCSConfig, ParetoXCSConfig, ParetoQLearningConfig, QLearningConfig]


@pytest.mark.parametrize("config_class", BOOL_CONFIGS)
def test_every_boolean_field_takes_only_a_bool(config_class):
    import dataclasses

    names = [f.name for f in dataclasses.fields(config_class) if f.type in ("bool", bool)]
    assert names or config_class is QLearningConfig
    for name in names:
        for value in ("False", 0, 1, None, 0.0):
            with pytest.raises(ValueError, match=rf"{config_class.__name__}\.{name} .*{value!r}"):
                config_class(**{name: value})
        assert getattr(config_class(**{name: np.bool_(False)}), name) is False


@pytest.mark.parametrize(
    ("config_class", "field", "value"),
    [
        (ParetoQLearningConfig, "gamma", True), (ParetoQLearningConfig, "gamma", "0.9"),
        (ParetoQLearningConfig, "epsilon", "x"), (ParetoQLearningConfig, "epsilon_decay_steps", 2.5),
        (ParetoQLearningConfig, "scoring", 3), (ParetoQLearningConfig, "ref_point", "ab"),
        (QLearningConfig, "gamma", True), (QLearningConfig, "alpha", "0.1"), (QLearningConfig, "q_init", 1e30),
        (QLearningConfig, "q_init", float("nan")), (QLearningConfig, "epsilon_final", None),
        (QLearningConfig, "weights", "ab"),
    ],
)  # fmt: skip
def test_tabular_configs_name_the_bad_field(config_class, field, value):
    with pytest.raises(ValueError, match=rf"{config_class.__name__}\.{field} is out of range or of the wrong type"):
        config_class(**{field: value})


# ------------------------------------------------------------------------------ small ones
@pytest.mark.parametrize("cls", [MOXCS, ParetoXCS, ParetoQLearning])
def test_huge_or_tiny_weights_pick_the_action_of_the_normalised_weights(cls):
    """A linear preference does not depend on its scale; ``[1e300, 1e300]`` overflowed MOXCS's scores to
    ties and picked another action."""
    env = gym.make("MOMaze4-v0")
    agent = cls(env.observation_space, env.action_space, reward_dim=2, seed=0)
    agent.learn(env, 60)
    for seed in range(25):
        obs, _ = env.reset(seed=seed)
        for w in ([0.1, 0.9], [0.5, 0.5], [0.9, 0.1], [1.0, 1.0]):
            w = np.array(w)
            chosen = agent.act(obs, w / w.sum())
            assert agent.act(obs, w * 1e300) == chosen and agent.act(obs, w * 1e-300) == chosen


@pytest.mark.parametrize("module", ["multi_maze_v0", "deep_sea_treasure_v0"])
@pytest.mark.parametrize("form", ["parallel_env", "env"])
def test_the_multi_agent_envs_refuse_unknown_reset_options(module, form):
    import importlib

    env = getattr(importlib.import_module(f"mo_lcs_envs.marl.{module}"), form)()
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['strat'\]"):
        env.reset(seed=0, options={"strat": {}})
    env.reset(seed=0, options={"options": 1})  # what PettingZoo's api tests pass: accepted, ignored


@pytest.mark.parametrize(
    "options",
    [{"low": -5.0}, {"high": 5.0}, {"low": 0.5, "high": 0.9}, {"low": -0.1, "high": -0.2},
     {"low": float("nan")}, {"high": "0.1"}, {"low": True}],
)  # fmt: skip
def test_mountain_car_reset_bounds_must_be_positions_of_the_space(options):
    env = gym.make("MOMountainCarZeroThrottle-v0")
    with pytest.raises(ValueError, match="reset option"):
        env.reset(seed=0, options=options)
    obs, _ = env.reset(seed=0, options={"low": -1.2, "high": 0.6})  # the space's own ends are fine
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("env_id", sorted(mo_lcs_envs.ENV_IDS))
def test_a_huge_action_is_an_invalid_action(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    for action in (10**30, -(10**30), 2**64, np.int64(2**62)):
        with pytest.raises(gym.error.InvalidAction):
            env.step(action)
