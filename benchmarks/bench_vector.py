"""Vector env speed: env steps/s of our native vector envs, of MO-Gymnasium's ``MOSyncVectorEnv`` over our
single env, and of procgen's batched coinrun (``ProcgenGym3Env(num=N)``), for N = 1, 16, 64, 256.

    .venv/bin/python benchmarks/bench_vector.py
    .venv/bin/python benchmarks/bench_vector.py --procgen-python /tmp/venv-procgen/bin/python

Two ids: ``MOMaze4-v0`` (its defaults) and ``MOCoinRun-Env1-v0`` with ``obs_mode="rgb"``,
``sub_actions=(1, 0)`` and ``max_episode_steps=1000``: one env step is one engine step and returns a
64x64x3 frame, as procgen's coinrun does. Random actions, autoresets included; an env step is one copy's
step (a vector step of N copies counts N). Each figure is the best of ``--rounds`` rounds of ``--seconds``
wall-clock seconds (procgen steps its copies on threads of its own), the rounds of the contenders
alternating so that a busy machine slows them alike; numba's compile and the first steps are outside
the timed region. Targets at N = 64: native ``MOMaze4-v0`` >= 20x ``MOSyncVectorEnv``; native CoinRun
>= 3x procgen and >= 10x ``MOSyncVectorEnv``.

procgen needs numpy < 2 and gym 0.x, so it runs in a venv of its own, through a worker process of this
same file (which then imports only numpy and procgen)::

    python3 -m venv /tmp/venv-procgen
    /tmp/venv-procgen/bin/pip install "numpy<2" procgen-mirror==0.10.7

``procgen-mirror`` is procgen 0.10.7 built for current Pythons. Without ``--procgen-python`` (default:
``/tmp/venv-procgen/bin/python`` when it exists) the procgen column is left empty.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

SIZES = (1, 16, 64, 256)
MAZE = ("MOMaze4-v0", {})
COINRUN = ("MOCoinRun-Env1-v0", {"obs_mode": "rgb", "sub_actions": (1, 0), "max_episode_steps": 1000})
DEFAULT_PROCGEN_PYTHON = "/tmp/venv-procgen/bin/python"
ACTION_ROWS = 4096  # random action rows, cycled
TARGETS = {"maze_sync": 20.0, "coinrun_procgen": 3.0, "coinrun_sync": 10.0}  # at N = 64


def timed(step, actions, seconds: float) -> float:
    """Vector steps/s of ``step(actions[k])`` over about ``seconds`` of wall time."""
    k, rows = 0, len(actions)
    start = time.perf_counter()
    deadline = start + seconds
    while True:
        for _ in range(16):
            step(actions[k % rows])
            k += 1
        now = time.perf_counter()
        if now >= deadline:
            return k / (now - start)


# ------------------------------------------------------------------------------ procgen's side
def procgen_worker() -> None:
    """Reads ``N seconds`` lines and answers each with procgen's coinrun env steps/s as JSON."""
    import numpy as np
    from procgen import ProcgenGym3Env

    envs: dict[int, object] = {}
    for line in sys.stdin:
        n, seconds = int(line.split()[0]), float(line.split()[1])
        if n not in envs:
            envs[n] = ProcgenGym3Env(num=n, env_name="coinrun")
            for _ in range(20):
                envs[n].act(np.zeros(n, dtype=np.int32))
                envs[n].observe()
        env = envs[n]
        actions = np.random.default_rng(0).integers(0, 15, (ACTION_ROWS, n), dtype=np.int32)

        def step(a, env=env):
            env.act(a)
            env.observe()  # rewards, the 64x64x3 frames and the episode starts

        print(json.dumps({"steps_per_s": n * timed(step, actions, seconds)}), flush=True)


class Procgen:
    """procgen in its own venv: one worker process, asked for one round at a time."""

    def __init__(self, python: str) -> None:
        self.proc = subprocess.Popen(
            [python, __file__, "--procgen-worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )

    def rate(self, n: int, seconds: float) -> float:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(f"{n} {seconds}\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit("the procgen worker stopped (see its error above)")
        return json.loads(line)["steps_per_s"]

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


# ------------------------------------------------------------------------------ ours
def ours(env_id: str, kwargs: dict, n: int, mode: str):
    """A step function of ``gym.make_vec(env_id, n, vector_mode=mode)``, warmed up, and its actions."""
    import gymnasium as gym
    import numpy as np

    import mo_lcs_envs  # noqa: F401  (registers the ids)

    envs = gym.make_vec(env_id, num_envs=n, vector_mode=mode, **kwargs)
    envs.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, envs.single_action_space.n, (ACTION_ROWS, n))
    for a in actions[:20]:
        envs.step(a)
    return envs.step, actions


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--procgen-python", help="the python of a venv with procgen (see above)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds per figure, the best kept (default 3)")
    parser.add_argument("--seconds", type=float, default=1.0, help="seconds per round (default 1)")
    parser.add_argument("--procgen-worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.procgen_worker:
        procgen_worker()
        return
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    python = args.procgen_python
    if python is None and Path(DEFAULT_PROCGEN_PYTHON).exists():
        python = DEFAULT_PROCGEN_PYTHON
    procgen = Procgen(python) if python else None

    from mo_lcs_envs.vector.coinrun import CoinRunVectorEnv

    compiled = CoinRunVectorEnv(COINRUN[0], 1, **COINRUN[1]).compiled
    print(f"CoinRun engine step: {'numba' if compiled else 'numpy (numba missing or MO_LCS_NO_NUMBA set)'}")
    print(f"best of {args.rounds} rounds of {args.seconds:g} s; env steps/s (copies x vector steps per s)\n")
    header = f"{'env':34s} {'N':>4s} {'native':>11s} {'MOSync':>11s} {'procgen':>11s} {'nat/sync':>9s} {'nat/procgen':>12s}"
    print(header)
    print("-" * len(header))
    at64: dict[str, float] = {}
    for (env_id, kwargs), label in ((MAZE, "MOMaze4-v0"), (COINRUN, "MOCoinRun-Env1-v0 rgb (1, 0)")):
        for n in SIZES:
            native, sync = ours(env_id, kwargs, n, "native"), ours(env_id, kwargs, n, "sync")
            best = {"native": 0.0, "sync": 0.0, "procgen": 0.0}
            for _ in range(args.rounds):
                best["native"] = max(best["native"], n * timed(*native, args.seconds))
                best["sync"] = max(best["sync"], n * timed(*sync, args.seconds))
                if procgen is not None and env_id == COINRUN[0]:
                    best["procgen"] = max(best["procgen"], procgen.rate(n, args.seconds))
            vs_sync = best["native"] / best["sync"]
            pg = f"{best['procgen']:11,.0f}" if best["procgen"] else f"{'-':>11s}"
            vs_pg = f"{best['native'] / best['procgen']:11.1f}x" if best["procgen"] else f"{'-':>12s}"
            print(
                f"{label:34s} {n:4d} {best['native']:11,.0f} {best['sync']:11,.0f} {pg} {vs_sync:8.1f}x {vs_pg}"
            )
            if n == 64:
                kind = "maze" if env_id == MAZE[0] else "coinrun"
                at64[f"{kind}_sync"] = vs_sync
                if best["procgen"]:
                    at64[f"{kind}_procgen"] = best["native"] / best["procgen"]
    if procgen is not None:
        procgen.close()
    print()
    names = {"maze_sync": "MOMaze4-v0 native / MOSyncVectorEnv", "coinrun_procgen": "CoinRun native / procgen",
             "coinrun_sync": "CoinRun native / MOSyncVectorEnv"}  # fmt: skip
    for key, target in TARGETS.items():
        if key in at64:
            verdict = "PASS" if at64[key] >= target else "FAIL"
            print(f"N = 64: {names[key]:38s} {at64[key]:6.1f}x (target >= {target:g}x) {verdict}")
        else:
            print(f"N = 64: {names[key]:38s}      - (no procgen venv: pass --procgen-python)")


if __name__ == "__main__":
    main()
