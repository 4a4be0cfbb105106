"""The aliasing census of a CoinRun id: which decision states an observation confuses, and whether the
confusion matters to the task (thesis §5.3.2: states that share a condition but need different actions
make CoinRun a PO-MDP; the markers T and N remove the ones the thesis found).

The decision graph is searched from the start (each decision run by ``search.decide``, states merged on
the exact float32 engine state, as ``search.search``): breadth-first over ``horizon + lookahead``
decisions, then deeper below the states on or next to the routes (below) that are still unsettled, up
to ``horizon + route_lookahead`` decisions. The **census states** are the decision states within
``horizon`` decisions of the start.

**Optimal** is per weight ``w`` of the evaluation protocol (``mo_lcs_envs.evaluation.default_weights``:
the single weight ``[1]`` of the scalar ids, the 11 weights ``(0, 1), (0.1, 0.9), ..., (1, 0)`` of the
two-objective ids): the optimal value of the reward ``w . r`` discounted by ``gamma``, without a time
limit. Values are bounded, never guessed: every state starts from the task's bounds on what the rest of
an episode can earn (``Task.tail_bounds``), and value iteration on the searched graph tightens them. A
state is **settled** for ``w`` when its bounds meet and every action is known optimal or known not to
be. An action is *possibly optimal* where its upper bound reaches the state's lower bound.

Two states showing one observation **conflict on actions** when, for some weight, no action is possibly
optimal in both (no policy of one action per observation is optimal in both), and **on values** when,
for some weight, their value bounds are disjoint (one-step TD mixes their targets). Both are proven, so
where states are unsettled the counts are lower bounds. The **routes** of a weight are the census
states the start reaches by possibly optimal actions (for the coin, the shortest routes); the states
**next to the routes** are those one decision from a route state, whatever the action.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mo_lcs_envs.core.pareto import SearchBudgetExceeded, check_gamma, discounted_steps
from mo_lcs_envs.envs.coinrun import engine as eng
from mo_lcs_envs.envs.coinrun.observations import STATE_MODES, View
from mo_lcs_envs.envs.coinrun.search import Dynamics, decide
from mo_lcs_envs.envs.coinrun.tasks import Task
from mo_lcs_envs.evaluation.protocol import default_weights

Position = tuple[int, int]
Observe = Callable[[eng.CoinRunEngine], np.ndarray]
Describe = Callable[[eng.CoinRunEngine], str]

#: States the census searches at most by default (a few hundred MB; a minute or two on one core).
CENSUS_BUDGET = 300_000
#: Decisions every census state is searched past the horizon by default.
DEFAULT_LOOKAHEAD = 2
#: Decisions past the horizon the search goes below unsettled states on or next to the routes.
DEFAULT_ROUTE_LOOKAHEAD = 8
#: Optimal routes listed at most (the Env1/Env5 coin has six shortest routes).
MAX_ROUTES = 10_000
_MAX_SWEEPS = 10_000
_RTOL = 1e-9
_ALL_ACTIONS = (1 << eng.N_ACTIONS) - 1


@dataclass(frozen=True)
class SharedObservation:
    """One observation that two or more census states show, and what their sharing costs."""

    observation: tuple[int, ...]
    """The observation as the env returns it, flattened."""
    neighbors: str
    """The 8 chars around the cell of its first state (NW, N, NE, W, E, SW, S, SE)."""
    states: int
    """Census states that show it."""
    action_conflict: bool
    """Two of them have, for some weight, no possibly optimal action in common."""
    value_conflict: bool
    """Two of them have, for some weight, disjoint optimal-value bounds."""
    on_route: bool
    """One of them lies on an optimal route from the start."""
    near_route_action_conflict: bool
    """Two of them on or next to the routes of one weight have no possibly optimal action in common."""


@dataclass(frozen=True)
class Route:
    """An optimal sequence of decisions from the start to the end of the episode."""

    actions: tuple[int, ...]
    weights: tuple[int, ...]
    """Indices into ``Aliasing.weights`` of the weights it is optimal for."""
    memoryless: bool
    """No observation along it is met twice with different actions: a policy of one action per
    observation follows it."""


@dataclass(frozen=True)
class Aliasing:
    """The census of one observation mode (see the module docstring): counts, the observations in
    conflict and the optimal routes."""

    obs_mode: str
    gamma: float
    horizon: int
    lookahead: int
    route_lookahead: int
    weights: tuple[tuple[float, ...], ...]
    states: int
    """Decision states within ``horizon`` decisions of the start."""
    unsettled: int
    """Census states whose optimal value or actions the search could not settle for some weight."""
    observations: int
    """Distinct observations of the census states."""
    conflicts: tuple[SharedObservation, ...]
    """The observations whose states conflict on actions or on values."""
    route_states: int
    """Census states on an optimal route of some weight."""
    near_route_states: int
    """Census states on or next to an optimal route of some weight."""
    near_route_unsettled: int
    """Of those, the states unsettled for a weight whose route they are on or next to."""
    routes: tuple[Route, ...]
    """The optimal routes from the start that end the episode within ``horizon`` decisions."""

    def _where(self, flag: str) -> tuple[SharedObservation, ...]:
        return tuple(c for c in self.conflicts if getattr(c, flag))

    action_conflicts = property(lambda self: self._where("action_conflict"), doc="Conflicts on actions.")
    value_conflicts = property(lambda self: self._where("value_conflict"), doc="Conflicts on values.")
    route_conflicts = property(
        lambda self: self._where("on_route"), doc="The conflicting observations shown on an optimal route."
    )
    near_route_action_conflicts = property(
        lambda self: self._where("near_route_action_conflict"),
        doc="The observations two states on or next to the routes show that need different actions.",
    )

    @property
    def markov_near_routes(self) -> bool:
        """Every state on or next to the routes is settled, and no two of them share an observation
        but need different actions."""
        return self.near_route_unsettled == 0 and not self.near_route_action_conflicts

    def memoryless_routes(self) -> tuple[Route, ...]:
        """The optimal routes a policy of one action per observation can follow."""
        return tuple(r for r in self.routes if r.memoryless)


@dataclass(frozen=True)
class Graph:
    """The searched decision graph and the value bounds of its states, per weight (``census`` reads
    it; one graph serves every observation mode). Nodes are numbered in the order found, breadth-first
    from the start (node 0), so the census states come first."""

    dynamics: Dynamics
    horizon: int
    lookahead: int
    route_lookahead: int
    gamma: float
    weights: np.ndarray
    states: list[tuple]
    """Engine states by node."""
    depth: np.ndarray
    """Decisions from the start, by node."""
    successors: np.ndarray
    """``(nodes, actions)``: the next node, or -1 where the decision ends the episode or the node was
    not expanded (``expanded``)."""
    expanded: np.ndarray
    lower: np.ndarray
    """``(nodes, weights)`` lower bounds of the optimal values."""
    upper: np.ndarray
    possible: np.ndarray
    """``(nodes, weights)`` bit masks of the possibly optimal actions (all actions where unexpanded)."""
    certain: np.ndarray
    """``(nodes, weights)`` bit masks of the actions known optimal."""

    @property
    def n_census(self) -> int:
        return int(np.searchsorted(self.depth, self.horizon, side="right"))

    @property
    def settled(self) -> np.ndarray:
        """``(nodes, weights)``: whether each node's optimal value and actions are known."""
        tol = _RTOL * (1.0 + np.abs(self.lower))
        return (self.upper - self.lower <= tol) & (self.possible == self.certain)

    def route_states(self, w: int) -> set[int]:
        """The census states the start reaches by actions possibly optimal for weight ``w``."""
        n_census = self.n_census
        seen, todo = {0}, [0]
        while todo:
            node = todo.pop()
            if not self.expanded[node]:
                continue
            for action in _actions(int(self.possible[node, w])):
                nxt = int(self.successors[node, action])
                if 0 <= nxt < n_census and nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return seen

    def near(self, route: set[int]) -> set[int]:
        """``route`` and the census states one decision from it."""
        n_census = self.n_census
        near = set(route)
        for node in route:
            near.update(int(n) for n in self.successors[node] if 0 <= n < n_census)
        return near


class _Search:
    """The decision graph as it grows: breadth-first layers, then deeper below chosen states."""

    def __init__(self, dynamics: Dynamics, task: Task, start: Position, budget: int) -> None:
        self.dynamics, self.task, self.budget = dynamics, task, budget
        self.engine = dynamics.engine()
        self.engine.reset(*start)
        self.per_decision = sum(dynamics.sub_actions)
        self.max_depth = dynamics.max_engine_steps // self.per_decision  # a whole decision must fit
        self.index = {self.engine.key(): 0}
        self.states, self.depth = [self.engine.get_state()], [0]
        self.coins: dict[bytes, bytes] = {}  # one copy of each coins-left snapshot, shared by the states
        # expanded node -> (next node per action, reward id per action); rewards[id] is the vector
        self.rows: dict[int, tuple[tuple[int, ...], tuple[int, ...]]] = {}
        self.reward_ids: dict[tuple[float, ...], int] = {}
        self.bounds: tuple[np.ndarray, np.ndarray] | None = None  # of the last graph, for one weight set

    def expand(self, nodes: Sequence[int]) -> list[int]:
        """Run every decision from each of ``nodes``; returns the states found for the first time."""
        engine, task, sub_actions = self.engine, self.task, self.dynamics.sub_actions
        new = []
        for node in nodes:
            if node in self.rows or self.depth[node] >= self.max_depth:
                continue
            successors, rewards = [], []
            for action in range(eng.N_ACTIONS):
                engine.set_state(self.states[node])
                collected, _ = decide(engine, action, sub_actions, self.per_decision)
                reward = task.reward(action, collected, engine.done and not engine.dead)
                vector = tuple(float(v) for v in np.ravel(reward))
                rewards.append(self.reward_ids.setdefault(vector, len(self.reward_ids)))
                if engine.done:
                    successors.append(-1)
                    continue
                key = engine.key()
                other = self.index.get(key)
                if other is None:
                    coins = self.coins.setdefault(key[-1], key[-1])
                    other = self.index[(*key[:-1], coins)] = len(self.states)
                    self.states.append((*engine.get_state()[:-1], coins))
                    self.depth.append(self.depth[node] + 1)
                    new.append(other)
                successors.append(other)
            self.rows[node] = (tuple(successors), tuple(rewards))
        return new

    def unsettled_leaves(self, graph: Graph, roots: Sequence[set[int]], depth_limit: int) -> list[int]:
        """The unexpanded states above ``depth_limit`` that the bounds of ``roots[w]`` (states
        unsettled for weight ``w``) wait on: reached from them through possibly optimal actions and
        states still unsettled for ``w`` (a settled state or an action known not optimal needs no
        deeper search)."""
        settled, leaves = graph.settled, set()
        for w, nodes in enumerate(roots):
            seen, todo = set(nodes), list(nodes)
            while todo:
                node = todo.pop()
                if node not in self.rows:
                    if self.depth[node] < depth_limit:
                        leaves.add(node)
                    continue
                for action in _actions(int(graph.possible[node, w])):
                    nxt = self.rows[node][0][action]
                    if nxt >= 0 and nxt not in seen and not settled[nxt, w]:
                        seen.add(nxt)
                        todo.append(nxt)
        return sorted(leaves)

    def graph(self, weights: np.ndarray, gamma: float, horizon: int, lookahead: tuple[int, int]) -> Graph:
        """The graph so far with the value bounds of its states, one weight at a time."""
        n = len(self.states)
        successors = np.full((n, eng.N_ACTIONS), -1, dtype=np.int64)
        reward_id = np.zeros((n, eng.N_ACTIONS), dtype=np.int64)
        expanded = np.zeros(n, dtype=bool)
        nodes = np.fromiter(self.rows, dtype=np.int64, count=len(self.rows))
        successors[nodes] = [row[0] for row in self.rows.values()]
        reward_id[nodes] = [row[1] for row in self.rows.values()]
        expanded[nodes] = True
        table = np.array(list(self.reward_ids), dtype=np.float64).reshape(len(self.reward_ids), -1)
        lower, upper = self._tail_bounds(weights, gamma)
        if self.bounds is not None:  # the last graph's bounds still hold: start from them
            known = len(self.bounds[0])
            lower[:known] = np.maximum(lower[:known], self.bounds[0])
            upper[:known] = np.minimum(upper[:known], self.bounds[1])
        possible = np.full((n, len(weights)), _ALL_ACTIONS, dtype=np.int64)
        certain = np.zeros((n, len(weights)), dtype=np.int64)
        bits = 1 << np.arange(eng.N_ACTIONS, dtype=np.int64)
        for w, weight in enumerate(weights):
            reward = (table @ weight)[reward_id]
            q_lower, q_upper = _iterate(successors, expanded, reward, lower[:, w], upper[:, w], gamma)
            low, high = lower[expanded, w, None], upper[expanded, w, None]
            tol = _RTOL * (1.0 + np.abs(low))
            possible[expanded, w] = np.where(q_upper[expanded] >= low - tol, bits, 0).sum(axis=1)
            certain[expanded, w] = np.where(q_lower[expanded] >= high - tol, bits, 0).sum(axis=1)
        self.bounds = (lower.copy(), upper.copy())
        return Graph(self.dynamics, horizon, *lookahead, gamma, weights, self.states, np.array(self.depth),
                     successors, expanded, lower, upper, possible, certain)  # fmt: skip

    def _tail_bounds(self, weights: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
        """``(nodes, weights)`` bounds on what the rest of the episode earns from each state (by the
        coins it has left)."""
        by_coins: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        lower = np.empty((len(self.states), len(weights)))
        upper = np.empty_like(lower)
        for node, state in enumerate(self.states):
            coins = state[-1]
            if coins not in by_coins:
                self.engine.set_state(state)
                left = self.engine.coins_left()
                by_coins[coins] = self.task.tail_bounds(weights, gamma, left, self.dynamics.goal)
            lower[node], upper[node] = by_coins[coins]
        return lower, upper


def explore(
    dynamics: Dynamics,
    task: Task,
    start: Position,
    weights: np.ndarray,
    gamma: float,
    horizon: int,
    lookahead: int = DEFAULT_LOOKAHEAD,
    route_lookahead: int = DEFAULT_ROUTE_LOOKAHEAD,
    budget: int = CENSUS_BUDGET,
) -> Graph:
    """Search the decision graph from ``start`` and bound every state's optimal value for each row of
    ``weights``: every state within ``horizon + lookahead`` decisions, then, while states on or next to
    the routes are unsettled, one decision deeper below them, up to ``horizon + route_lookahead``
    decisions from the start or until ``budget`` states are known.

    Raises ``SearchBudgetExceeded`` when the breadth-first part alone passes ``budget`` states, and
    ``ValueError`` for jump noise (a census needs deterministic decisions) or ``gamma = 1`` (the optimal
    values have no time limit, so they need discounting)."""
    gamma = check_gamma(gamma)
    if gamma >= 1.0:
        raise ValueError("the aliasing census needs gamma < 1: its optimal values have no time limit")
    if dynamics.jump_noise is not None:
        raise ValueError("the aliasing census needs deterministic decisions: jump_noise must be None")
    if horizon < 1 or lookahead < 0 or route_lookahead < lookahead:
        raise ValueError(
            f"need horizon >= 1 and 0 <= lookahead <= route_lookahead, got horizon={horizon}, "
            f"lookahead={lookahead}, route_lookahead={route_lookahead}"
        )
    search = _Search(dynamics, task, start, budget)
    frontier = [0]
    for d in range(horizon + lookahead):
        frontier = search.expand(frontier)
        if len(search.states) > budget:
            raise SearchBudgetExceeded(
                f"the aliasing census found more than {budget:,} states within {d + 1} decisions (of "
                f"{horizon + lookahead}): pass a smaller horizon= or lookahead=, or a larger max_states=",
                depth=d + 1,
            )
    graph = search.graph(weights, gamma, horizon, (lookahead, route_lookahead))
    for _ in range(route_lookahead - lookahead):
        settled = graph.settled
        targets = [
            {node for node in graph.near(graph.route_states(w)) if not settled[node, w]}
            for w in range(len(weights))
        ]
        leaves = search.unsettled_leaves(graph, targets, horizon + route_lookahead)
        room = (budget - len(search.states)) // eng.N_ACTIONS  # each expansion finds at most 7 states
        if not leaves or room <= 0:
            break
        search.expand(leaves[:room])
        graph = search.graph(weights, gamma, horizon, (lookahead, route_lookahead))
    return graph


def _iterate(
    successors: np.ndarray,
    expanded: np.ndarray,
    reward: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    gamma: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Value iteration on both bounds ``(nodes,)`` of one weight, in place. A sweep keeps the tighter of
    old and new, so both stay bounds, and recomputes only the states whose successors changed. A
    decision that leads back to its own state (``r`` each time) is worth ``r / (1 - gamma)`` if taken
    for ever, which the sweeps use at once instead of reaching it geometrically. Returns the
    action-value bounds ``(nodes, actions)``."""
    n = len(successors)
    ends = successors < 0
    nxt = np.where(ends, 0, successors)
    loops = ~ends & (nxt == np.arange(n)[:, None])
    forever = reward / (1.0 - gamma)
    tol = 1e-13 * (1.0 + float(np.abs(upper).max() + np.abs(lower).max()))
    # the predecessors of each state, for the sweeps to follow a change upwards
    edge_from = np.repeat(np.arange(n), eng.N_ACTIONS)[~ends.ravel()]
    edge_to = nxt.ravel()[~ends.ravel()]
    order = np.argsort(edge_to, kind="stable")
    predecessors = edge_from[order]
    first = np.searchsorted(edge_to[order], np.arange(n + 1))
    rows = np.flatnonzero(expanded)
    for _ in range(_MAX_SWEEPS):
        if not rows.size:
            break
        end, step, loop, r, forever_r = ends[rows], nxt[rows], loops[rows], reward[rows], forever[rows]
        best_lower = np.where(loop, forever_r, r + gamma * np.where(end, 0.0, lower[step])).max(axis=1)
        best_upper = np.where(loop, forever_r, r + gamma * np.where(end, 0.0, upper[step])).max(axis=1)
        new_lower = np.maximum(lower[rows], best_lower)
        new_upper = np.minimum(upper[rows], best_upper)
        changed = rows[(new_lower - lower[rows] > tol) | (upper[rows] - new_upper > tol)]
        lower[rows], upper[rows] = new_lower, new_upper
        counts = first[changed + 1] - first[changed]
        offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        above = np.unique(predecessors[np.repeat(first[changed], counts) + offsets])
        rows = above[expanded[above]]
    q_lower = reward + gamma * np.where(ends, 0.0, lower[nxt])
    q_upper = reward + gamma * np.where(ends, 0.0, upper[nxt])
    return q_lower, q_upper


def census(graph: Graph, observe: Observe, describe: Describe, obs_mode: str) -> Aliasing:
    """The census of one observation mode on a searched graph: ``observe(engine)`` is the observation
    of the engine's state, ``describe(engine)`` the 8 chars around its cell."""
    engine = graph.dynamics.engine()
    n_census, n_weights = graph.n_census, len(graph.weights)
    settled = graph.settled[:n_census]
    route_sets = [graph.route_states(w) for w in range(n_weights)]
    near_sets = [graph.near(route) for route in route_sets]
    on_route = set().union(*route_sets)
    near_unsettled = {node for w, near in enumerate(near_sets) for node in near if not settled[node, w]}

    groups: dict[bytes, list[int]] = {}
    shown: dict[bytes, tuple[tuple[int, ...], str]] = {}
    obs_of: list[bytes] = []
    for node in range(n_census):
        engine.set_state(graph.states[node])
        obs = np.asarray(observe(engine))
        key = obs.tobytes()
        obs_of.append(key)
        if key not in groups:
            groups[key] = []
            shown[key] = (tuple(obs.reshape(-1).tolist()), describe(engine))
        groups[key].append(node)

    conflicts = []
    for key, nodes in groups.items():
        if len(nodes) < 2:
            continue
        members = np.array(nodes)
        lows, highs = graph.lower[members], graph.upper[members]
        tol = _RTOL * (1.0 + np.abs(lows).max(axis=0))
        value = bool(np.any(lows.max(axis=0) > highs.min(axis=0) + tol))
        action = any(_disjoint(graph.possible[members, w]) for w in range(n_weights))
        near = any(
            _disjoint(graph.possible[[n for n in nodes if n in near_sets[w]], w]) for w in range(n_weights)
        )
        if action or value:
            observation, neighbors = shown[key]
            route = any(n in on_route for n in nodes)
            conflicts.append(
                SharedObservation(observation, neighbors, len(nodes), action, value, route, near)
            )
    return Aliasing(
        obs_mode=obs_mode,
        gamma=graph.gamma,
        horizon=graph.horizon,
        lookahead=graph.lookahead,
        route_lookahead=graph.route_lookahead,
        weights=tuple(tuple(float(v) for v in w) for w in graph.weights),
        states=n_census,
        unsettled=int(np.sum(~settled.all(axis=1))),
        observations=len(groups),
        conflicts=tuple(conflicts),
        route_states=len(on_route),
        near_route_states=len(set().union(*near_sets)),
        near_route_unsettled=len(near_unsettled),
        routes=_routes(graph, obs_of),
    )


def _disjoint(masks: np.ndarray) -> bool:
    """Whether two of the action masks have no action in common."""
    distinct = sorted({int(m) for m in masks})
    return any(a & b == 0 for i, a in enumerate(distinct) for b in distinct[i:])


def _actions(mask: int) -> Iterator[int]:
    return (a for a in range(eng.N_ACTIONS) if mask >> a & 1)


def _routes(graph: Graph, obs_of: Sequence[bytes]) -> tuple[Route, ...]:
    """The action sequences from the start, each action known optimal, that end the episode within the
    census states, with the weights each is optimal for."""
    n_census = graph.n_census
    found: dict[tuple[int, ...], list[int]] = {}
    for w in range(len(graph.weights)):
        stack: list[tuple[int, tuple[int, ...], tuple[int, ...]]] = [(0, (), (0,))]
        while stack and len(found) <= MAX_ROUTES:
            node, actions, path = stack.pop()
            for action in _actions(int(graph.certain[node, w])):
                nxt = int(graph.successors[node, action])
                if nxt < 0:
                    found.setdefault((*actions, action), []).append(w)
                elif nxt < n_census and nxt not in path:
                    stack.append((nxt, (*actions, action), (*path, nxt)))
    ordered = sorted(found.items(), key=lambda item: (len(item[0]), item[0]))
    return tuple(Route(actions, tuple(ws), _memoryless(graph, obs_of, actions)) for actions, ws in ordered)


def _memoryless(graph: Graph, obs_of: Sequence[bytes], actions: Sequence[int]) -> bool:
    """Whether no observation along the route from the start is met twice with different actions."""
    chosen: dict[bytes, int] = {}
    node = 0
    for action in actions:
        if chosen.setdefault(obs_of[node], action) != action:
            return False
        node = int(graph.successors[node, action])
    return True


# ------------------------------------------------------------------------------------ the env's helper
#: The graphs searched last, most recent last, kept while they hold at most ``_KEPT_STATES`` states
#: between them (and always the last one).
_GRAPHS: dict[tuple, Graph] = {}
_KEPT_STATES = CENSUS_BUDGET


def horizon_from_front(front: np.ndarray, gamma: float, discounted: bool) -> int:
    """The decisions of the longest route optimal for some weight at ``gamma``, from the front at gamma
    = 1: a point ``(value, -d)`` stays on the front at ``gamma`` as ``(value * gamma**(d - 1),
    -discounted_steps(d, gamma))`` or drops off it; with an undiscounted value (Multi-Coin's coins, not
    discounted on the front) every point counts."""
    decisions = [round(-time) for _, time in front]
    if not discounted:
        return max(decisions)
    moved = np.array(
        [
            [v * gamma ** (d - 1), -discounted_steps(d, gamma)]
            for (v, _), d in zip(front, decisions, strict=True)
        ]
    )
    dominated = [np.any(np.all(moved >= p, axis=1) & np.any(moved > p, axis=1)) for p in moved]
    return max(d for d, out in zip(decisions, dominated, strict=True) if not out)


def default_horizon(env: Any, gamma: float) -> int:
    """``horizon_from_front`` of the id's front (``env.pareto_front(1.0)``, memoised) where it has one,
    else the fewest decisions to an episode-ending coin (``env.shortest_decisions()``)."""
    if env.has_pareto_front(1.0):
        return horizon_from_front(env.pareto_front(1.0), gamma, env.task.discounted)
    shortest = env.shortest_decisions()
    if shortest is None:
        raise ValueError("no episode-ending coin within the time limit: pass horizon=")
    return shortest


def search_graph(
    env: Any,
    gamma: float,
    horizon: int | None = None,
    lookahead: int = DEFAULT_LOOKAHEAD,
    route_lookahead: int = DEFAULT_ROUTE_LOOKAHEAD,
    budget: int = CENSUS_BUDGET,
) -> Graph:
    """``explore`` from the start of ``env`` (a CoinRun env, unwrapped) with the weights of the
    evaluation protocol and ``horizon`` defaulting to ``default_horizon``. The graphs of the last ids
    are kept (up to ``CENSUS_BUDGET`` states in all), so that the census of a second observation mode
    of the same id searches nothing."""
    gamma = check_gamma(gamma)
    if horizon is None:
        horizon = default_horizon(env, gamma)
    key = (env.dynamics, env.task, env.start, gamma, horizon, lookahead, route_lookahead, budget)
    graph = _GRAPHS.pop(key, None)
    if graph is None:
        weights = default_weights(env.reward_dim)
        graph = explore(
            env.dynamics, env.task, env.start, weights, gamma, horizon, lookahead, route_lookahead, budget
        )
    _GRAPHS[key] = graph  # the most recent last
    while sum(len(g.states) for g in _GRAPHS.values()) > _KEPT_STATES and len(_GRAPHS) > 1:
        del _GRAPHS[next(iter(_GRAPHS))]
    return graph


def aliasing(
    env: Any,
    view: View,
    gamma: float,
    horizon: int | None,
    obs_mode: str,
    lookahead: int,
    route_lookahead: int,
    budget: int,
) -> Aliasing:
    """The census of ``env`` (a CoinRun env, unwrapped, whose observations ``view`` reads) from its
    start under ``obs_mode``: what ``env.aliasing`` returns."""
    if obs_mode not in STATE_MODES:
        raise ValueError(
            f"the aliasing census compares observations computed from the engine state: obs_mode must be "
            f"one of {STATE_MODES}, got {obs_mode!r}"
        )
    graph = search_graph(env, gamma, horizon, lookahead, route_lookahead, budget)
    return census(graph, lambda e: view.observe(e, obs_mode), lambda e: view.neighbors(e, e.cell()), obs_mode)
