"""Test helpers: scripted goal-reaching rollouts, written independently of the env code."""

from __future__ import annotations

import re
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

# STYLE.md: every env docstring has these Markdown sections, in this order, after a one-line summary.
DOC_SECTIONS = (
    "Description",
    "Observation Space",
    "Action Space",
    "Reward Space",
    "Starting State",
    "Episode End",
    "Arguments",
    "Pareto Front",
    "Version History",
)


def doc_section(doc: str, name: str) -> str:
    return doc.split(f"## {name}")[1].split("## ")[0]


def assert_doc_sections(doc: str | None) -> None:
    """The fixed sections of STYLE.md, a summary line first, and a Reward Space table with min and max."""
    assert doc and doc.strip().splitlines()[0].strip(), "a one-line summary comes first"
    headings = re.findall(r"^\s*## (.+?)\s*$", doc, flags=re.MULTILINE)
    assert tuple(headings) == DOC_SECTIONS
    table_header = r"\|\s*index\s*\|\s*objective\s*\|\s*min\s*\|\s*max\s*\|"
    assert re.search(table_header, doc_section(doc, "Reward Space"))


# The canonical moves by action name (docs/conventions.md); the env's action_names give the action order.
MOVE_OF_NAME = {"north": (-1, 0), "east": (0, 1), "south": (1, 0), "west": (0, -1)}
PASSABLE = ".FGH"


def bfs_paths(layout: tuple[str, ...], action_names: tuple[str, ...], source: tuple[int, int]):
    """Shortest action sequences from ``source`` to every final cell, never passing through a final cell."""
    rows, cols = len(layout), len(layout[0])
    moves = [MOVE_OF_NAME[name] for name in action_names]
    parent: dict[tuple[int, int], tuple[tuple[int, int], int] | None] = {source: None}
    queue = deque([source])
    finals: dict[tuple[int, int], list[int]] = {}
    while queue:
        cell = queue.popleft()
        for action, (dr, dc) in enumerate(moves):
            r, c = cell[0] + dr, cell[1] + dc
            if not (0 <= r < rows and 0 <= c < cols) or layout[r][c] not in PASSABLE or (r, c) in parent:
                continue
            parent[(r, c)] = (cell, action)
            if layout[r][c] == ".":
                queue.append((r, c))
            else:
                path, at = [], (r, c)
                while parent[at] is not None:
                    at, a = parent[at]  # type: ignore[misc]
                    path.append(a)
                finals[(r, c)] = path[::-1]
    return finals


@dataclass
class ScriptedEpisode:
    """An episode that must reach a goal: reset options, a policy, and what the end must look like."""

    name: str
    options: dict[str, Any] | None
    policy: Callable[[Any, dict[str, Any], int], int]
    check_end: Callable[[gym.Env, np.ndarray, dict[str, Any]], None]
    seed: int = 0


def scripted_episodes(env: gym.Env) -> Iterator[ScriptedEpisode]:
    """Goal-reaching episodes for any env of the package: every final cell of a grid world (from the
    open cell nearest to it), the goal of Mountain Car."""
    base = env.unwrapped
    if hasattr(base, "final_cells"):
        targets: dict[tuple[int, int], tuple[tuple[int, int], list[int]]] = {}
        for source in base.open_cells:
            for final, path in bfs_paths(base.layout, base.action_names, source).items():
                if final not in targets or len(path) < len(targets[final][1]):
                    targets[final] = (source, path)
        assert set(targets) == set(base.final_cells), "some final cell is unreachable"
        for final, (source, path) in sorted(targets.items()):
            value = base.final_cells[final]

            def check(env, reward, info, final=final, value=value):
                assert info["cell"] == final
                assert float(reward[1]) == np.float32(value)

            yield ScriptedEpisode(
                f"to {final}", {"start": source}, lambda obs, info, t, path=path: path[t], check
            )
    elif type(base).__name__ == "MOMountainCarZeroThrottle":

        def pump(obs, info, t):  # push in the direction of motion: the classic energy-pumping policy
            return 2 if obs[1] >= 0 else 0

        def at_goal(env, reward, info):
            assert env.unwrapped.state[0] >= env.unwrapped.goal_position

        for seed in range(3):
            yield ScriptedEpisode(f"pump seed {seed}", None, pump, at_goal, seed)
    elif hasattr(base, "shortest_decisions"):  # CoinRun: the shortest decision sequence to a coin
        # from the level start: every id's episode-ending coin is within reach of its decisions there
        found = base.search(horizon=SCRIPT_HORIZON, stop=_coin_reached)
        assert any("dead" not in outcome for outcome in found), "no coin reachable from the start"
        for outcome, path in sorted(found.items()):
            if "dead" in outcome:
                continue

            def coin(env, reward, info, outcome=outcome):
                assert info["coins_collected"] == len(outcome) >= 1
                assert env.unwrapped.engine.done and not env.unwrapped.engine.dead

            yield ScriptedEpisode(f"to coins {outcome}", None, lambda obs, info, t, path=path: path[t], coin)
    else:  # a new family must bring its scripted episodes with it
        raise NotImplementedError(f"no scripted goal-reaching episode for {type(base).__name__}")


def _coin_reached(found: dict) -> bool:
    return any("dead" not in outcome for outcome in found)


SCRIPT_HORIZON = 10


def count_front_searches(monkeypatch: Any, env: Any) -> list:
    """Patch the search behind CoinRun's ``pareto_front`` (``coinrun.search._front``, which its memo
    calls on a miss) to record each call; the list returned grows by one per search. ``env`` is the
    CoinRun env whose fronts the caller asks for (every CoinRun env shares the one search)."""
    from mo_lcs_envs.envs.coinrun import search as coinrun_search

    assert hasattr(env, "dynamics"), f"{type(env).__name__} is not a CoinRun env"
    calls: list = []
    front = coinrun_search._front

    def counting(*args, **kwargs):
        calls.append(args)
        return front(*args, **kwargs)

    monkeypatch.setattr(coinrun_search, "_front", counting)
    return calls
