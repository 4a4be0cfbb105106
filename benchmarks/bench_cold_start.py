"""First use of each agent after a fresh install: the cold start (numba's cache empty) and the warm one.

The wheel of this checkout is installed (without dependencies) into a fresh folder, which is put first on
``PYTHONPATH`` of a new interpreter that has the dependencies and numba (this venv). For each agent the
script times, from the interpreter's start, the first ``learn(env, 1)`` on MOMaze4-v0 (the cold start)
and, for the classifier systems, how long until their compiled path is in use (``backend.wait_compiled``:
the helper process that fills numba's cache). Then the same in a second process (the warm start). It does
this twice, each time with an empty home folder: with the install folder writable (numba caches beside
the sources) and read-only (numba then caches in the user's cache folder). The target is a cold start of
at most 15 s per agent.

    .venv/bin/python benchmarks/bench_cold_start.py
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ("XCS", "MOXCS", "ParetoXCS", "ParetoQLearning", "QLearning")
TARGET = 15.0

FIRST_USE = r"""
import json, sys, time
start = time.perf_counter()
import gymnasium as gym, numpy as np
import mo_lcs_envs, agents
from agents.lcs import backend
from mo_gymnasium.wrappers import LinearReward
name = sys.argv[1]
assert agents.__file__.startswith(sys.argv[2]), agents.__file__
cls = getattr(agents, name)
env = gym.make("MOMaze4-v0")
if name in ("XCS", "QLearning"):
    env = LinearReward(env, weight=np.array([0.5, 0.5]))
    agent = cls(env.observation_space, env.action_space, seed=0)
else:
    agent = cls(env.observation_space, env.action_space, reward_dim=2, seed=0)
agent.learn(env, 1)
first = time.perf_counter() - start
compiled = backend.wait_compiled() if name not in ("ParetoQLearning", "QLearning") else backend.numba_selected()
print(json.dumps({"first_learn": first, "compiled_after": time.perf_counter() - start, "compiled": compiled}))
"""


def install(wheel: Path, folder: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(folder), str(wheel)],
        check=True,
    )


def first_use(name: str, site: Path, home: Path, prefix: list[str]) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("MO_LCS_NO_NUMBA", "NUMBA_CACHE_DIR")}
    env.update(PYTHONPATH=str(site), HOME=str(home), XDG_CACHE_HOME=str(home / ".cache"))
    out = subprocess.run(
        [*prefix, sys.executable, "-W", "ignore", "-c", FIRST_USE, name, str(site)],
        env=env,
        cwd=home,
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        raise RuntimeError(f"{name}: {out.stderr.strip()}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def read_only(site: Path) -> list[str] | None:
    """A command prefix under which ``site`` cannot be written. Root ignores file modes, so as root the
    folder is bind-mounted read-only in a private mount namespace (util-linux's ``unshare``); otherwise
    its write bits are cleared. None if neither is possible."""
    if os.geteuid() != 0:
        for path in [site, *site.rglob("*")]:
            path.chmod(path.stat().st_mode & ~0o222)
        return []
    unshare = shutil.which("unshare")
    if unshare is None:
        return None
    mount = f'mount --bind "{site}" "{site}" && mount -o remount,ro,bind "{site}" && exec "$@"'
    return [unshare, "--mount", "sh", "-c", mount, "sh"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", nargs="*", default=list(AGENTS))
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="mo-lcs-cold-"))
    os.chmod(work, 0o755)
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(work / "wheel"), str(ROOT)],
        check=True,
    )
    wheel = next((work / "wheel").glob("mo_lcs_envs-*.whl"))
    modes = ["writable", "read-only"]
    print(f"{'agent':16s} {'install':10s} {'cold: first learn':>18s} {'compiled after':>15s} "
          f"{'warm: first learn':>18s}  target <= {TARGET:.0f} s")  # fmt: skip
    worst = 0.0
    for name in args.agents:
        for mode in modes:
            site, home = work / f"{name}-{mode}" / "site", work / f"{name}-{mode}" / "home"
            install(wheel, site)
            home.mkdir(parents=True)
            prefix = read_only(site) if mode == "read-only" else []
            if prefix is None:
                print(f"{name:16s} {mode:10s} skipped: cannot make the folder read-only here")
                continue
            cold = first_use(name, site, home, prefix)
            warm = first_use(name, site, home, prefix)
            worst = max(worst, cold["first_learn"])
            compiled = f"{cold['compiled_after']:.1f} s" if cold["compiled"] else "numpy path"
            verdict = "PASS" if cold["first_learn"] <= TARGET else "MISS"
            print(f"{name:16s} {mode:10s} {cold['first_learn']:16.1f} s {compiled:>15s} "
                  f"{warm['first_learn']:16.1f} s  {verdict}", flush=True)  # fmt: skip
    print(
        f"slowest cold start: {worst:.1f} s (target {TARGET:.0f} s): {'PASS' if worst <= TARGET else 'MISS'}"
    )
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
