"""A tour of the suite in one command (what ``make demo`` runs until the benchmark harness exists).

    python -m mo_lcs_envs.demo [--out DIR]

1. Prints every registered id with its reward space and the summary line of its class docstring.
2. Prints the Pareto front of ``MODeepSeaTreasure-v0`` (gamma 1, from the surface cell) and its
   hypervolume with respect to ``env.unwrapped.hv_reference_point()``.
3. Renders three episodes of ``MOMaze4-v0`` under a greedy policy that walks the shortest path to the
   G treasure, to ``DIR/maze4_rollout.gif``, and prints each episode's return.
"""

from __future__ import annotations

import os

# Headless: no window opens and no sound device is needed (pygame is imported lazily by the renderers).
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import argparse
import importlib
import inspect
import sys
from collections import deque
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np

from mo_lcs_envs.core.cells import Cell
from mo_lcs_envs.core.grid_world import COMPASS_MOVES, Position
from mo_lcs_envs.evaluation import hypervolume
from mo_lcs_envs.registration import ENV_TABLE

FRONT_ID = "MODeepSeaTreasure-v0"
FRONT_START = (0, 0)
ROLLOUT_ID = "MOMaze4-v0"
ROLLOUT_GOAL = "G"  # the far, large treasure (100) of Maze4
ROLLOUT_EPISODES = 3
ROLLOUT_SEED = 0
GIF_FPS = 4
GIF_NAME = "maze4_rollout.gif"
DEFAULT_OUT = "demo-output"


def summary_line(entry_point: str) -> str:
    """The first line of the docstring of the class an entry point ``"module:Class"`` names."""
    module_name, _, attribute = entry_point.partition(":")
    doc = inspect.getdoc(getattr(importlib.import_module(module_name), attribute)) or ""
    return doc.splitlines()[0] if doc else ""


def number(value: float) -> str:
    value = float(value)
    return str(int(value)) if value.is_integer() else f"{value:.6g}"


def vector(values: Sequence[float] | np.ndarray) -> str:
    return "[" + ", ".join(number(v) for v in values) + "]"


def print_table(header: Sequence[str], rows: Sequence[Sequence[str]], right: Sequence[bool] = ()) -> None:
    """Print ``rows`` under ``header`` in aligned columns (columns flagged in ``right`` right-aligned)."""
    widths = [max(len(str(cell)) for cell in column) for column in zip(header, *rows, strict=True)]
    flags = list(right) + [False] * (len(header) - len(right))

    def line(cells: Sequence[str]) -> str:
        parts = [
            str(c).rjust(w) if r else str(c).ljust(w) for c, w, r in zip(cells, widths, flags, strict=True)
        ]
        return "  ".join(parts).rstrip()

    print(line(header))
    print("  ".join("-" * w for w in widths))
    for row in rows:
        print(line(row))


def list_ids() -> None:
    print(f"Registered ids ({len(ENV_TABLE)}):\n")
    rows = []
    for row in ENV_TABLE:
        env = gym.make(row.id)
        try:
            space = env.unwrapped.reward_space  # type: ignore[attr-defined]
            rows.append((row.id, vector(space.low), vector(space.high), summary_line(row.entry_point)))
        finally:
            env.close()
    print_table(("id", "reward low", "reward high", "summary"), rows)


def show_front() -> None:
    env = gym.make(FRONT_ID)
    try:
        unwrapped = env.unwrapped
        front = unwrapped.pareto_front(1.0, start=FRONT_START)  # type: ignore[attr-defined]
        ref = unwrapped.hv_reference_point(1.0)  # type: ignore[attr-defined]
    finally:
        env.close()
    print(f"\nPareto front of {FRONT_ID} (gamma 1, from {FRONT_START}), {len(front)} points:\n")
    print_table(("time", "treasure"), [(number(t), number(v)) for t, v in front], right=(True, True))
    print(f"\nhypervolume {number(hypervolume(front, ref))} (reference point {vector(ref)})")


def shortest_path_actions(layout: Sequence[str], start: Position, goal_char: str) -> list[int]:
    """Actions (0..3 = north, east, south, west) of a shortest path from ``start`` to a ``goal_char``
    cell, by breadth-first search over the map; other final cells end the episode, so they block."""
    parents: dict[Position, tuple[Position, int] | None] = {start: None}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        if layout[cell[0]][cell[1]] == goal_char:
            actions = []
            while parents[cell] is not None:
                cell, action = parents[cell]  # type: ignore[misc]
                actions.append(action)
            return actions[::-1]
        if cell != start and layout[cell[0]][cell[1]] in Cell.FINALS:
            continue
        for action, (dr, dc) in enumerate(COMPASS_MOVES):
            r, c = cell[0] + dr, cell[1] + dc
            inside = 0 <= r < len(layout) and 0 <= c < len(layout[0])
            if inside and layout[r][c] in Cell.PASSABLE and (r, c) not in parents:
                parents[(r, c)] = (cell, action)
                queue.append((r, c))
    raise ValueError(f"no path from {start} to a {goal_char!r} cell")


def rollout(out_dir: Path) -> None:
    from mo_lcs_envs.rendering import save_gif  # needs Pillow, the "media" extra

    env = gym.make(ROLLOUT_ID, render_mode="rgb_array")
    layout = env.unwrapped.layout  # type: ignore[attr-defined]
    frames: list[np.ndarray] = []
    returns = []
    print(
        f"\n{ROLLOUT_ID}: {ROLLOUT_EPISODES} episodes following the shortest path to {ROLLOUT_GOAL!r} "
        f"(seed {ROLLOUT_SEED}):\n"
    )
    try:
        for episode in range(ROLLOUT_EPISODES):
            _, info = env.reset(seed=ROLLOUT_SEED if episode == 0 else None)
            frames.append(env.render())
            total = np.zeros(env.unwrapped.reward_dim)  # type: ignore[attr-defined]
            start = info["cell"]
            for action in shortest_path_actions(layout, start, ROLLOUT_GOAL):
                _, reward, terminated, truncated, info = env.step(action)
                total += reward
                frames.append(env.render())
                if terminated or truncated:
                    break
            returns.append((str(episode + 1), str(start), str(info["cell"]), vector(total)))
    finally:
        env.close()
    print_table(("episode", "start", "end", "return [time, treasure]"), returns)
    path = save_gif(frames, out_dir / GIF_NAME, fps=GIF_FPS)
    print(f"\nwrote {path} ({len(frames)} frames at {GIF_FPS} fps)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mo_lcs_envs.demo",
        description=(
            "List every registered id, print the Pareto front and hypervolume of Deep Sea Treasure, and "
            f"render a greedy rollout of {ROLLOUT_ID} to DIR/{GIF_NAME}."
        ),
    )
    parser.add_argument(
        "--out", metavar="DIR", default=DEFAULT_OUT, help=f"directory for the GIF (default: {DEFAULT_OUT})"
    )
    args = parser.parse_args(argv)
    list_ids()
    show_front()
    try:
        rollout(Path(args.out))
    except ImportError as error:
        print(f"\ncannot write the rollout GIF: {error}", file=sys.stderr)
        return 1
    except OSError as error:
        print(f"\ncannot write to {args.out}: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
