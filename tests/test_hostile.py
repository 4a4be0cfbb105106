"""Attacks a hostile or unlucky user makes, collected so they stay fixed.

Nothing a user saved is ever destroyed (writes replace regular files only), no file crashes the
interpreter (``load`` checks every array before a kernel sees it), and bad settings are errors at once
instead of hangs. Device files are never touched: the tests make their own with ``mknod`` in a temporary
folder (root only; skipped otherwise), FIFOs, sockets and symlinks.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import stat
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mo_lcs_envs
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
        result = subprocess.run(
            [sys.executable, "-c", code, str(folder / "null")], capture_output=True, text=True
        )
        kind = subprocess.run(
            ["stat", "-c", "%F", str(folder / "null")], capture_output=True, text=True
        ).stdout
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
        ParetoXCS(
            env.observation_space, env.action_space, reward_dim=2, config=ParetoXCSConfig(n=2, theta_mna=3)
        )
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
    with pytest.raises(
        ValueError, match=rf"{config_class.__name__}\.{field} is out of range or of the wrong type"
    ):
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


@pytest.mark.parametrize(
    "coin_values",
    [{"1": True, "2": 30.0}, {"1": 60.0, "2": np.True_}, {"1": 1e39, "2": 30.0}, {"1": "60", "2": 30.0},
     [("1", 60.0), ("2", 30.0)], {"1": 60.0, "2": float("inf")}],
)  # fmt: skip
def test_coin_values_must_be_numbers_finite_in_float32(coin_values):
    with pytest.raises(ValueError, match="coin_values"):
        gym.make("MOCoinRunStepVsReward-Env1-v0", coin_values=coin_values)
    env = gym.make("MOCoinRunStepVsReward-Env1-v0", coin_values={"1": np.float32(60), "2": 3.0e38})
    assert env.unwrapped.reward_space.contains(np.array([3.0e38, -1.0], dtype=np.float32))


@pytest.mark.parametrize("env_id", sorted(mo_lcs_envs.ENV_IDS))
def test_a_huge_action_is_an_invalid_action(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    for action in (10**30, -(10**30), 2**64, np.int64(2**62)):
        with pytest.raises(gym.error.InvalidAction):
            env.step(action)


# ------------------------------------------------------------------------------ the harness: kills, locks, disks
TESTS = Path(__file__).parent
SMALL_BENCH = ["--env", "MOMaze4-v0", "--problems", "20", "--eval-every", "10", "--no-progress"]


def _bench(out: Path, agent: str, *extra: str) -> list[str]:
    return ["bench", "--agent", agent, *SMALL_BENCH, "--out", str(out), *extra]


class Rendezvous:
    """Where the test meets the agents of ``harness_agents`` in the processes of a run: a datagram socket
    they report to (``MO_LCS_TEST_SOCKET``) and a FIFO that holds them (``MO_LCS_TEST_RELEASE``)."""

    def __init__(self) -> None:
        import tempfile

        self.folder = Path(tempfile.mkdtemp(prefix="mo-lcs-"))  # a socket's path: at most 108 bytes
        self.socket = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.socket.bind(str(self.folder / "socket"))
        self.socket.settimeout(120)  # a bound on a broken run, not a wait for the run
        self.release = self.folder / "release"
        os.mkfifo(self.release)
        self.env = {
            **os.environ,
            "PYTHONPATH": str(TESTS),
            "MO_LCS_TEST_SOCKET": str(self.folder / "socket"),
            "MO_LCS_TEST_RELEASE": str(self.release),
        }

    def receive(self) -> list[str]:
        return self.socket.recv(4096).decode().split()

    def let_go(self) -> bool:
        """Release the processes waiting on the FIFO (opening it to write, without blocking, finds them);
        whether there was one."""
        try:
            os.close(os.open(self.release, os.O_WRONLY | os.O_NONBLOCK))  # the reader reads EOF: let go
        except OSError as error:
            if error.errno == errno.ENXIO:  # no reader
                return False
            raise
        return True

    def close(self) -> None:
        while self.let_go():  # let go of anything a failed test left waiting
            pass
        self.socket.close()
        import shutil

        shutil.rmtree(self.folder)


@pytest.fixture
def rendezvous():
    meeting = Rendezvous()
    yield meeting
    meeting.close()


def _start(args: list[str], env: dict, log: Path) -> subprocess.Popen:
    """``mo-lcs ARGS`` in a session of its own (as ``setsid`` starts it), its output in ``log``: a pipe
    would be held open by workers that outlive it."""
    with open(log, "w") as output:
        return subprocess.Popen(
            [sys.executable, "-m", "mo_lcs_envs.benchmark.cli", *args],
            stdout=output,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,
        )


def _descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (read from /proc)."""
    children: dict[int, set[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(parent, set()).add(int(entry.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), ()):
            found.add(child)
            todo.append(child)
    return found


def _ended_by(pid: int, deadline: float) -> bool:
    """Whether process ``pid`` has ended (or ends) before ``deadline`` (``time.monotonic()``), waiting on
    its pidfd, not polling."""
    import select
    import time

    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return True
    try:
        readable, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        return bool(readable)
    finally:
        os.close(fd)


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.skipif(not hasattr(os, "pidfd_open"), reason="pidfd_open: Linux 5.3 and Python 3.9")
def test_workers_die_within_5_s_of_a_kill_9_of_their_run_and_write_nothing_after(tmp_path, rendezvous):
    """The repro: `setsid mo-lcs bench ... --workers 2 & kill -9 $!` left the workers running and writing
    into the results folder. Both workers are held inside learn() when the run is killed; every process
    of the run must then end within 5 s, and none is left to release and write a result."""
    import signal
    import time

    out = tmp_path / "run"
    run = _start(
        _bench(out, "harness_agents:HeldInLearn", "--seeds", "2", "--workers", "2"),
        rendezvous.env,
        tmp_path / "log",
    )
    workers = {int(rendezvous.receive()[1]) for _ in range(2)}
    processes = _descendants(run.pid)
    assert workers <= processes
    before = _files(out)
    run.kill()
    run.wait()
    deadline = time.monotonic() + 5
    outlived = [pid for pid in sorted(processes) if not _ended_by(pid, deadline)]
    for pid in outlived:
        os.kill(pid, signal.SIGKILL)
    assert outlived == [], f"processes of the killed run still alive 5 s after: {outlived}"
    assert not rendezvous.let_go()  # no worker is waiting to be released
    assert _files(out) == before


def test_a_second_run_into_a_folder_is_refused_naming_the_first(tmp_path, rendezvous):
    out = tmp_path / "run"
    args = _bench(out, "harness_agents:HeldInLearn", "--seeds", "1", "--workers", "1")
    first = _start(args, rendezvous.env, tmp_path / "first.log")
    rendezvous.receive()  # the first run is learning
    second = subprocess.run(
        [sys.executable, "-m", "mo_lcs_envs.benchmark.cli", *args],
        capture_output=True,
        text=True,
        env=rendezvous.env,
    )
    assert second.returncode == 2, second.stderr
    (line,) = second.stderr.strip().splitlines()
    assert f"--out {out} is in use by another run (pid {first.pid} on " in line, line
    assert "mo-lcs bench --agent harness_agents:HeldInLearn" in line and "choose another --out" in line
    assert rendezvous.let_go()  # the first run goes on
    assert first.wait(timeout=120) == 0, (tmp_path / "first.log").read_text()


def test_the_lock_of_a_killed_run_is_taken_over(tmp_path, rendezvous):
    out = tmp_path / "run"
    args = _bench(out, "harness_agents:HeldInLearn", "--seeds", "1", "--workers", "1")
    killed = _start(args, rendezvous.env, tmp_path / "killed.log")
    rendezvous.receive()
    killed.kill()
    killed.wait()
    assert f'"pid": {killed.pid}' in (out / ".mo-lcs.lock").read_text()  # the dead run's lock is there
    again = _start(args, rendezvous.env, tmp_path / "again.log")
    rendezvous.receive()  # it took the lock over and learns
    assert f'"pid": {again.pid}' in (out / ".mo-lcs.lock").read_text()
    assert rendezvous.let_go()
    assert again.wait(timeout=120) == 0, (tmp_path / "again.log").read_text()


FULL_DISK = """
import json, os, subprocess, sys
d = sys.argv[1]
fd = os.open(os.path.join(d, "fill"), os.O_WRONLY | os.O_CREAT)
for size in (4096, 1):  # fill the disk to its last byte, then leave {free} bytes
    try:
        while True:
            os.write(fd, b"x" * size)
    except OSError:
        pass
os.ftruncate(fd, os.fstat(fd).st_size - {free})
os.close(fd)
args = [sys.executable, "-m", "mo_lcs_envs.benchmark.cli", *{args!r}, "--out", os.path.join(d, "run")]
runs = [subprocess.run(args, capture_output=True, text=True)]
listing = sorted(os.path.relpath(os.path.join(p, f), d) for p, _, fs in os.walk(d) for f in fs)
subprocess.run(["mount", "-o", "remount,size=20m", d], check=True)  # room again: the rerun resumes
runs.append(subprocess.run(args, capture_output=True, text=True))
seeds = {{f: json.load(open(os.path.join(d, "run", "seeds", f))) for f in os.listdir(os.path.join(d, "run", "seeds"))}}
from mo_lcs_envs.rendering.video import decodes
print(json.dumps({{"runs": [[r.returncode, r.stdout, r.stderr] for r in runs], "listing": listing,
                  "complete": {{f: s.get("complete") for f, s in seeds.items()}},
                  "video": decodes(os.path.join(d, "run", "rollout.gif"))}}))
"""


def test_a_full_disk_is_one_line_keeps_the_finished_seeds_and_a_rerun_resumes():
    """The repro: on a 100 KB tmpfs with little room left, `mo-lcs bench` learned both seeds, lost them
    and ended in an OSError traceback (errno 28), leaving a broken rollout.mp4. Now each seed's numbers
    are written the moment they are complete, before the video; the disk filling is one line, exit 1;
    no temporary or half video is left; and once there is room a rerun reuses what was kept."""
    if not IS_ROOT or not Path("/usr/bin/unshare").exists():
        pytest.skip("mounting a tmpfs in a private mount namespace needs root and util-linux's unshare")
    args = ["bench", "--agent", "random", *SMALL_BENCH, "--seeds", "2", "--workers", "2"]
    code = FULL_DISK.format(free=24576, args=args)  # 6 pages: the lock, experiment.json, both seeds
    script = 'd=$(mktemp -d) && mount -t tmpfs -o size=100k tmpfs "$d" && exec "$0" -c "$1" "$d"'
    done = subprocess.run(
        ["unshare", "--mount", "sh", "-c", script, sys.executable, code],
        capture_output=True,
        text=True,
        env={**os.environ, "SDL_VIDEODRIVER": "dummy"},
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    (code_1, _, err_1), (code_2, out_2, err_2) = report["runs"]
    assert code_1 == 1, err_1
    assert len(err_1.strip().splitlines()) == 1, err_1
    (line,) = err_1.strip().splitlines()
    assert line.startswith("mo-lcs bench: error: cannot write ") and "No space left on device" in line, line
    assert "a rerun continues from them" in line
    kept = [name for name in report["listing"] if name.startswith("run/seeds/")]
    assert kept == ["run/seeds/seed_0.json", "run/seeds/seed_1.json"]  # the seeds' numbers fit: kept
    assert "of its seeds 0, 1 are kept in " in line, line
    hidden = [
        name for name in report["listing"] if Path(name).name.startswith(".") and not name.endswith(".lock")
    ]
    assert hidden == [], hidden  # no temporary
    assert not any(Path(name).name.startswith("rollout") for name in report["listing"])  # no half video
    assert code_2 == 0, err_2
    assert "reusing the finished results of seed(s) 0, 1 " in out_2, out_2
    assert "relearning seed 0 for the rollout video" in out_2, out_2
    assert report["complete"] == {"seed_0.json": True, "seed_1.json": True} and report["video"]


@pytest.fixture
def finished(tmp_path) -> Path:
    """A finished 2-seed run of the random agent (no plots, to stay fast)."""
    from mo_lcs_envs.benchmark.cli import main

    out = tmp_path / "finished"
    assert main(_bench(out, "random", "--seeds", "2", "--workers", "1")) == 0
    return out


@pytest.mark.parametrize("video", ["rollout.gif", "rollout.mp4"])
def test_a_video_that_does_not_decode_is_drawn_again(finished, capsys, video):
    from mo_lcs_envs.benchmark.cli import main
    from mo_lcs_envs.rendering import mp4_available
    from mo_lcs_envs.rendering.video import decodes

    if video.endswith(".mp4") and not mp4_available():
        pytest.skip("imageio-ffmpeg is not installed")
    path = finished / video
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 3])  # cut short, as by a full disk
    assert not decodes(path)
    capsys.readouterr()
    assert main(_bench(finished, "random", "--seeds", "2", "--workers", "1")) == 0
    assert "relearning seed 0 for the rollout video" in capsys.readouterr().out
    assert decodes(path)


class _Mutates:
    """Changes the weights it is handed (an agent's own normalisation, done in place), then acts by them."""

    def act(self, obs, weights):
        weights[:] = [1.0, 0.0]
        return 1


class _Honest:
    def act(self, obs, weights):
        return 1


def test_evaluate_hands_act_a_copy_of_the_weights():
    from mo_lcs_envs.evaluation import evaluate

    weights = np.array([[0.1, 0.9], [0.5, 0.5], [0.9, 0.1]])
    given = weights.copy()
    mutated = evaluate(_Mutates(), "MOMaze4-v0", weights, gamma=0.9)
    assert np.array_equal(weights, given)  # the caller's array is untouched
    honest = evaluate(_Honest(), "MOMaze4-v0", weights, gamma=0.9)
    assert mutated["op_per_weight"] == honest["op_per_weight"] and mutated["thv"] == honest["thv"]


@pytest.mark.parametrize("where", ["act", "learn"])
def test_an_error_inside_the_agent_is_reported_as_its_own_with_its_traceback(tmp_path, capsys, where):
    """A ``ValueError`` raised inside the user's agent read as a bad flag: one line, exit 2."""
    from mo_lcs_envs.benchmark.cli import main

    sys.path.insert(0, str(TESTS))
    try:
        args = _bench(
            tmp_path / "run", "harness_agents:RaisesInside", "--config", json.dumps({"where": where})
        )
        code = main([*args, "--seeds", "1", "--workers", "1"])
    finally:
        sys.path.remove(str(TESTS))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1
    assert err[0] == "Traceback (most recent call last):" and any("harness_agents.py" in line for line in err)
    assert err[-1] == (
        f"mo-lcs bench: error: the agent raised ValueError in {where}({'obs, weights' if where == 'act' else 'env, ...'}): "
        f"a bug inside the agent's {where} (traceback above)"
    )


@pytest.mark.parametrize("limit", ["0", "-1", "true", "2.5"])
@pytest.mark.parametrize("command", ["bench", "score", "render"])
def test_a_zero_or_negative_episode_limit_is_one_line(tmp_path, capsys, command, limit):
    """`--env-kwargs '{"max_episode_steps": -1}'` lifted the limit (an episode of the random agent could
    run for ever); 0 was gymnasium's message, `true` failed only once the seed ran."""
    from mo_lcs_envs.benchmark.cli import main

    kwargs = ["--env-kwargs", f'{{"max_episode_steps": {limit}}}']
    args = {
        "bench": _bench(tmp_path / "run", "random", "--seeds", "1"),
        "score": ["score", "--agent", "random", "--env", "MOMaze4-v0"],
        "render": ["render", "--env", "MOMaze4-v0", "--out", str(tmp_path / "r.gif")],
    }[command]
    assert main([*args, *kwargs]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert (
        f"max_episode_steps in the env kwargs must be a positive integer (or null for the registered limit), got {'True' if limit == 'true' else limit}"
        in line
    )
    assert not (tmp_path / "run").exists() and not (tmp_path / "r.gif").exists()


def _set(row_key: str, value):
    def tamper(data):
        data["curve"][1][row_key] = value
        return data

    return tamper


@pytest.mark.parametrize(
    ("tamper", "reason"),
    [
        (_set("op_per_weight", [1.0, 0.5, 0.0]), "op_per_weight at problem 10 has shape (3,), the evaluation gives it (11)"),
        (_set("thv", [1.0, 2.0]), "thv at problem 10 has shape (2,), the evaluation gives it a number"),
        (_set("returns_start", [[1.0, 2.0], [3.0]]), "returns_start at problem 10 is [[1.0, 2.0], [3.0]], not a number"),
        (_set("thv", float("nan")), "thv at problem 10 is NaN, not a finite number"),
        (_set("op", float("inf")), "op at problem 10 is Infinity, not a finite number"),
        (_set("weights", [[0.5, 0.5]]), "its weights at problem 10 are not the experiment's"),
        (lambda data: {**data, "policy_map": "here"}, "its policy_map or rollout_video is not what the run wrote"),
        (lambda data: {**data, "learn_seconds": float("nan")}, "learn_seconds is NaN, not a number"),
    ],
)  # fmt: skip
def test_a_tampered_seed_file_is_named_and_recomputed(finished, capsys, tamper, reason):
    """A seed file with a metric of the wrong type or length crashed the summary; NaN and inf were reused."""
    from mo_lcs_envs.benchmark.cli import main

    path = finished / "seeds" / "seed_1.json"
    path.write_text(json.dumps(tamper(json.loads(path.read_text()))))
    capsys.readouterr()
    assert main(_bench(finished, "random", "--seeds", "2", "--workers", "1")) == 0
    out = capsys.readouterr().out
    assert f"{path} is unreadable ({reason}): recomputing it" in out, out
    recomputed = json.loads(path.read_text())
    assert recomputed["complete"] and np.isfinite(recomputed["curve"][1]["thv"])
