"""Adapters that run peer grid path-planning libraries on one common query.

Every peer is wrapped in a class with the same interface, so a benchmark can
compare them with hybridplan's A* on identical input:

* ``Peer(blocked)`` does the per-map preparation (cost arrays, graphs, JIT
  warm-up), which a benchmark should keep out of its per-query timing;
* ``peer.solve(start, goal)`` answers one query;
* ``Peer.run(blocked, start, goal)`` does both, for one-off use.

Conventions shared by all adapters:

* the map is a 2-D ``numpy`` bool array ``blocked`` of shape ``(H, W)``,
  indexed ``[row, col]``, where ``True`` marks an obstacle;
* ``start`` and ``goal`` are ``(row, col)`` tuples of free cells;
* moves are 8-connected, a straight step costs 1 and a diagonal step
  ``sqrt(2)``;
* the *MovingAI rule*: a diagonal step is allowed only if both orthogonal
  cells beside it are free (no corner cutting);
* a solve returns the list of ``(row, col)`` cells from ``start`` to ``goal``
  inclusive, or ``None`` when the peer finds no path.

Not every peer can follow the rule; each class says so in its
``follows_rule`` attribute and describes what it really solves in ``note``.
The peers are optional dependencies: each is imported only when its adapter
is built, and a missing one raises :class:`PeerUnavailableError`.
"""

from __future__ import annotations

import importlib
import itertools
import math
from types import ModuleType
from typing import ClassVar

import numpy as np

Cell = tuple[int, int]
"""A ``(row, col)`` grid cell."""

SQRT2 = math.sqrt(2.0)

_STRAIGHT_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))
_DIAGONAL_MOVES = ((-1, -1), (-1, 1), (1, -1), (1, 1))

_INT32_MAX = 2**31 - 1


class PeerUnavailableError(ImportError):
    """A peer library is not installed or fails to import."""


def _require(module: str, requirement: str) -> ModuleType:
    """Import a peer's module or raise :class:`PeerUnavailableError`.

    Parameters
    ----------
    module : str
        Dotted name of the module to import.
    requirement : str
        The pip requirement that provides it, quoted in the error message.

    Returns
    -------
    types.ModuleType
        The imported module.

    Raises
    ------
    PeerUnavailableError
        If the import fails for any reason.
    """
    try:
        return importlib.import_module(module)
    except Exception as exc:
        raise PeerUnavailableError(
            f"peer unavailable: cannot import {module!r} ({exc}); "
            f"install it with: pip install {requirement}"
        ) from exc


def path_length(path: list[Cell]) -> float:
    """Return the length of a cell path under 8-connected unit moves.

    Parameters
    ----------
    path : list of tuple of int
        Consecutive ``(row, col)`` cells.

    Returns
    -------
    float
        Sum of the steps, 1 for a straight step and ``sqrt(2)`` for a
        diagonal one; 0.0 for a path of fewer than two cells.

    Raises
    ------
    ValueError
        If two consecutive cells are not 8-neighbours (including a repeated
        cell).
    """
    straight = diagonal = 0
    for (r0, c0), (r1, c1) in itertools.pairwise(path):
        dr, dc = abs(r1 - r0), abs(c1 - c0)
        if max(dr, dc) != 1:
            raise ValueError(f"cells {(r0, c0)} and {(r1, c1)} are not 8-neighbours")
        if dr and dc:
            diagonal += 1
        else:
            straight += 1
    return straight + diagonal * SQRT2


def valid_under_rule(blocked: np.ndarray, path: list[Cell]) -> bool:
    """Tell whether a cell path is legal under the MovingAI rule.

    Parameters
    ----------
    blocked : numpy.ndarray
        Bool array of shape ``(H, W)``, ``True`` for obstacles.
    path : list of tuple of int
        Consecutive ``(row, col)`` cells.

    Returns
    -------
    bool
        ``True`` if the path has at least one cell, every cell lies on the
        map and is free, every step moves to an 8-neighbour, and every
        diagonal step has both orthogonal side cells free.
    """
    height, width = blocked.shape

    def free(r: int, c: int) -> bool:
        return 0 <= r < height and 0 <= c < width and not blocked[r, c]

    if not path or not all(free(r, c) for r, c in path):
        return False
    for (r0, c0), (r1, c1) in itertools.pairwise(path):
        if max(abs(r1 - r0), abs(c1 - c0)) != 1:
            return False
        if r0 != r1 and c0 != c1 and not (free(r0, c1) and free(r1, c0)):
            return False
    return True


def _move_mask(free: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """Return where the move ``(dr, dc)`` is legal under the MovingAI rule.

    Parameters
    ----------
    free : numpy.ndarray
        Bool array of shape ``(H, W)``, ``True`` for free cells.
    dr, dc : int
        The move, each component in ``{-1, 0, 1}``.

    Returns
    -------
    numpy.ndarray
        Bool array of shape ``(H, W)``: ``True`` at each source cell from
        which the move stays on the map, lands on a free cell and, for a
        diagonal move, passes two free side cells.
    """
    height, width = free.shape
    padded = np.pad(free, 1, constant_values=False)

    def shifted(sr: int, sc: int) -> np.ndarray:
        return padded[1 + sr : 1 + sr + height, 1 + sc : 1 + sc + width]

    mask = free & shifted(dr, dc)
    if dr and dc:
        mask &= shifted(dr, 0) & shifted(0, dc)
    return mask


def _rule_edges(free: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """List every directed move allowed by the MovingAI rule.

    Parameters
    ----------
    free : numpy.ndarray
        Bool array of shape ``(H, W)``, ``True`` for free cells.

    Returns
    -------
    source, target : numpy.ndarray
        Flat (row-major) indices of each edge's two cells.
    weight : numpy.ndarray
        Each edge's length, 1.0 or ``sqrt(2)``.
    """
    width = free.shape[1]
    sources, targets, weights = [], [], []
    for dr, dc in _STRAIGHT_MOVES + _DIAGONAL_MOVES:
        source = np.flatnonzero(_move_mask(free, dr, dc))
        sources.append(source)
        targets.append(source + dr * width + dc)
        weights.append(np.full(source.size, SQRT2 if dr and dc else 1.0))
    return np.concatenate(sources), np.concatenate(targets), np.concatenate(weights)


def _cells(flat: np.ndarray, width: int) -> list[Cell]:
    """Turn row-major flat indices into ``(row, col)`` tuples of ints."""
    rows, cols = np.divmod(flat, width)
    return list(zip(rows.tolist(), cols.tolist(), strict=True))


def _octile(a: Cell, b: Cell) -> float:
    """Return the octile distance between two cells (exact on an empty map)."""
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)


def _adjacent_free_pair(blocked: np.ndarray) -> tuple[Cell, Cell] | None:
    """Return a free cell and a free straight neighbour, or ``None`` if none."""
    free = ~blocked
    for dr, dc in ((0, 1), (1, 0)):
        sources = np.argwhere(_move_mask(free, dr, dc))
        if sources.size:
            row, col = (int(v) for v in sources[0])
            return (row, col), (row + dr, col + dc)
    return None


class Peer:
    """Base class of the peer adapters.

    Construction copies and checks the map, lets the subclass prepare the
    peer for it (``_prepare``), then runs one warm-up solve between a free
    cell and a free straight neighbour. The warm-up moves one-off first-call
    costs (numba compilation, lazy submodule imports, tcod's rule
    compilation) into set-up, so that timed queries see the peer as a
    long-running program would.

    Parameters
    ----------
    blocked : numpy.ndarray
        Bool array of shape ``(H, W)``, indexed ``[row, col]``, ``True`` for
        obstacles. It is copied, so later changes by the caller do not leak
        into the prepared peer.

    Raises
    ------
    ValueError
        If `blocked` is not a non-empty 2-D bool array.
    PeerUnavailableError
        If the peer library cannot be imported (raised by subclasses).

    Attributes
    ----------
    name : str
        Key of the peer in :data:`PEERS`.
    follows_rule : bool
        Whether the peer forbids corner cutting (the MovingAI rule).
    note : str
        One line on what the peer really solves.
    blocked : numpy.ndarray
        The adapter's copy of the map.
    """

    name: ClassVar[str]
    follows_rule: ClassVar[bool]
    note: ClassVar[str]

    def __init__(self, blocked: np.ndarray) -> None:
        blocked = np.array(blocked, copy=True)
        if blocked.dtype != np.bool_ or blocked.ndim != 2 or blocked.size == 0:
            raise ValueError(
                "blocked must be a non-empty 2-D bool array, got "
                f"dtype {blocked.dtype} and shape {blocked.shape}"
            )
        self.blocked = blocked
        self._prepare()
        warm_up = _adjacent_free_pair(blocked)
        if warm_up:
            self._solve(*warm_up)

    def solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        """Answer one query.

        Parameters
        ----------
        start, goal : tuple of int
            Free ``(row, col)`` cells.

        Returns
        -------
        list of tuple of int or None
            Cells from `start` to `goal` inclusive, or ``None`` if the peer
            found no path. ``start == goal`` gives ``[start]`` without calling
            the peer.

        Raises
        ------
        ValueError
            If `start` or `goal` lies off the map or on an obstacle.
        """
        start, goal = self._check_cell(start, "start"), self._check_cell(goal, "goal")
        if start == goal:
            return [start]
        return self._solve(start, goal)

    @classmethod
    def run(cls, blocked: np.ndarray, start: Cell, goal: Cell) -> list[Cell] | None:
        """Prepare the peer for `blocked` and answer one query.

        Parameters
        ----------
        blocked : numpy.ndarray
            Bool obstacle map, see :class:`Peer`.
        start, goal : tuple of int
            Free ``(row, col)`` cells.

        Returns
        -------
        list of tuple of int or None
            As :meth:`solve`.
        """
        return cls(blocked).solve(start, goal)

    def _check_cell(self, cell: Cell, role: str) -> Cell:
        """Return `cell` as a tuple of two ints after checking it is free."""
        row, col = (int(v) for v in cell)
        height, width = self.blocked.shape
        if not (0 <= row < height and 0 <= col < width):
            raise ValueError(f"{role} {(row, col)} lies off the {height}x{width} map")
        if self.blocked[row, col]:
            raise ValueError(f"{role} {(row, col)} lies on an obstacle")
        return row, col

    def _prepare(self) -> None:
        """Do the per-map preparation for ``self.blocked``."""
        raise NotImplementedError

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        """Answer one checked query with ``start != goal``."""
        raise NotImplementedError


class PyAstar2dPeer(Peer):
    """pyastar2d's C++ A* with diagonal moves allowed.

    The weight array holds 1 for free cells and ``inf`` for obstacles. A move
    costs the weight of the cell it enters, so a diagonal step costs the same
    as a straight one, and diagonals may cut corners: paths minimise the
    number of steps, not the octile length. Each query also pays the
    wrapper's ``weights.min()`` and flattening copy of the whole array.
    """

    name = "pyastar2d"
    follows_rule = False
    note = "8-connected A* minimising step count (diagonal costs 1), cuts corners"

    def _prepare(self) -> None:
        self._pyastar2d = _require("pyastar2d", "pyastar2d==1.1.4")
        self._weights = np.where(self.blocked, np.inf, 1.0).astype(np.float32)

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        path = self._pyastar2d.astar_path(self._weights, start, goal, allow_diagonal=True)
        if path is None:
            return None
        return [(int(r), int(c)) for r, c in path]


def _sqrt2_integer_costs(max_diagonal: int) -> tuple[int, int]:
    """Return integer costs ``(q, p)`` with ``p / q`` close to ``sqrt(2)``.

    Parameters
    ----------
    max_diagonal : int
        Largest diagonal cost ``p`` allowed.

    Returns
    -------
    tuple of int
        ``(q, p)``: the last convergent ``p / q`` of the continued fraction of
        ``sqrt(2)`` with ``p <= max_diagonal``.

    Raises
    ------
    ValueError
        If even ``3 / 2`` does not fit (a map far beyond int32 distances).
    """
    p, q = 3, 2
    if p > max_diagonal:
        raise ValueError("map too large for tcod's int32 distances")
    while p + 2 * q <= max_diagonal:
        p, q = p + 2 * q, p + q
    return q, p


class TcodPathfinderPeer(Peer):
    """tcod's ``Pathfinder`` on a ``CustomGraph`` that encodes the rule.

    The graph has four straight edges and four diagonal edges. Each diagonal
    edge carries a ``condition`` array that is true only at source cells whose
    two side cells (and target) are free, so corner cutting is forbidden
    exactly. The cost array holds 1 for free cells and 0 (blocked) for
    obstacles.

    tcod distances are int32, so edge costs are integers: straight ``q`` and
    diagonal ``p``, where ``p / q`` is the largest convergent of ``sqrt(2)``
    whose worst-case distance plus heuristic still fits in int32 on this map
    (665857/470832 on a 49x49 map, 8119/5741 on a full 512x512 one). The
    ratio is off ``sqrt(2)`` by about ``1 / (2 * sqrt(2) * q**2)``, about
    1e-8 for ``q = 5741``, so a returned path can exceed the shortest length
    by at most that much per diagonal step (1e-5 over 1000 diagonals); in
    practice it is the shortest. The heuristic is tcod's octile estimate
    with the same ``q`` and ``p``, which is admissible. Each query builds a
    fresh ``Pathfinder`` (two H x W int32 arrays) rooted at `start`.
    """

    name = "tcod-pathfinder"
    follows_rule = True
    note = "A* on a CustomGraph with the no-corner-cutting rule; sqrt(2) as an integer ratio p/q"

    def _prepare(self) -> None:
        self._tcod_path = _require("tcod.path", "tcod==21.2.2")
        free = ~self.blocked
        steps_bound = int(free.sum()) + max(free.shape)
        self.cardinal, self.diagonal = _sqrt2_integer_costs(_INT32_MAX // steps_bound)
        cost = free.astype(np.int8)
        graph = self._tcod_path.CustomGraph(free.shape)
        for move in _STRAIGHT_MOVES:
            graph.add_edge(move, self.cardinal, cost=cost)
        for move in _DIAGONAL_MOVES:
            condition = _move_mask(free, *move).astype(np.int8)
            graph.add_edge(move, self.diagonal, cost=cost, condition=condition)
        graph.set_heuristic(cardinal=self.cardinal, diagonal=self.diagonal)
        self._graph = graph

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        pathfinder = self._tcod_path.Pathfinder(self._graph)
        pathfinder.add_root(start)
        path = pathfinder.path_to(goal)
        if pathfinder.distance[goal] == _INT32_MAX:
            return None
        return [(int(r), int(c)) for r, c in path]


class TcodAStarPeer(Peer):
    """tcod's classic ``tcod.path.AStar`` (libtcod's original A*).

    The cost array holds 1 for free cells and 0 (blocked) for obstacles; the
    diagonal multiplier is ``sqrt(2)``. tcod reads a plain array with its
    first axis as ``x``, so ``(row, col)`` is passed as ``(x, y)`` unchanged.
    Diagonal moves may cut corners. The peer returns the path without its
    start cell, which the adapter puts back.
    """

    name = "tcod-astar"
    follows_rule = False
    note = "libtcod's classic 8-connected A* with diagonal cost sqrt(2), cuts corners"

    def _prepare(self) -> None:
        tcod_path = _require("tcod.path", "tcod==21.2.2")
        self._astar = tcod_path.AStar((~self.blocked).astype(np.int8), diagonal=SQRT2)

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        steps = self._astar.get_path(*start, *goal)
        if not steps:
            return None
        return [start] + [(int(r), int(c)) for r, c in steps]


class SkimageMCPPeer(Peer):
    """scikit-image's ``route_through_array`` (``MCP_Geometric``, Dijkstra).

    The cost array holds 1 for free cells and ``inf`` (impassable) for
    obstacles; with ``geometric=True`` a straight step costs 1 and a
    diagonal one ``sqrt(2)``, but diagonals may cut corners. Each query
    builds a new ``MCP_Geometric`` over the whole array, as the function
    does.
    """

    name = "skimage-mcp"
    follows_rule = False
    note = "Dijkstra over the cost array with octile step lengths, cuts corners"

    def _prepare(self) -> None:
        self._route = _require("skimage.graph", "scikit-image==0.26.0").route_through_array
        self._costs = np.where(self.blocked, np.inf, 1.0)

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        try:
            path, _ = self._route(self._costs, start, goal, fully_connected=True, geometric=True)
        except ValueError:  # raised when no finite-cost path reaches goal
            return None
        return [(int(r), int(c)) for r, c in path]


class NetworkxAStarPeer(Peer):
    """networkx's ``astar_path`` on a graph of the rule's moves.

    Per-map set-up builds an undirected ``networkx.Graph`` whose nodes are
    the free ``(row, col)`` cells and whose edges are exactly the moves the
    MovingAI rule allows, weighted 1 or ``sqrt(2)``. Queries use the octile
    heuristic, which is admissible and consistent on that graph.
    """

    name = "networkx-astar"
    follows_rule = True
    note = "pure-Python A* with octile heuristic on a graph of the rule's moves"

    def _prepare(self) -> None:
        self._nx = _require("networkx", "networkx==3.6.1")
        free = ~self.blocked
        width = free.shape[1]
        source, target, weight = _rule_edges(free)
        keep = source < target  # each undirected edge once
        graph = self._nx.Graph()
        graph.add_nodes_from(_cells(np.flatnonzero(free), width))
        graph.add_weighted_edges_from(
            zip(
                _cells(source[keep], width),
                _cells(target[keep], width),
                weight[keep].tolist(),
                strict=True,
            )
        )
        self._graph = graph

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        try:
            return self._nx.astar_path(self._graph, start, goal, heuristic=_octile, weight="weight")
        except self._nx.NetworkXNoPath:
            return None


class PmpAStarPeer(Peer):
    """python-motion-planning 2.1's graph-search ``AStar`` on a strict ``Grid``.

    The map becomes a ``Grid`` with ``bounds=[[0, H], [0, W]]``,
    ``resolution=1`` (so map coordinates are ``(row, col)`` cells) and a
    ``type_map`` holding ``TYPES.OBSTACLE`` (1) for obstacles and
    ``TYPES.FREE`` (0) elsewhere. ``strict_collision=True`` rejects a
    diagonal step when either side cell is an obstacle, which is exactly
    the MovingAI rule. Steps cost their Euclidean length (1 or ``sqrt(2)``)
    and the heuristic is the Euclidean distance, so paths are shortest.

    One planner is built per map (its constructor computes the map's ESDF)
    and each query only resets its ``start`` and ``goal``. The neighbour
    search is numba-compiled on first use: about 1.5 s with numba's on-disk
    cache cold, about 0.35 s with it warm, on top of about 1.2 s of import.
    The warm-up solve of :class:`Peer` keeps that out of query timing.
    """

    name = "pmp"
    follows_rule = True
    note = "pure-Python A* on a strict_collision Grid (no corner cutting), numba neighbour search"

    def _prepare(self) -> None:
        pmp = _require("python_motion_planning", "python-motion-planning==2.1")
        height, width = self.blocked.shape
        type_map = np.where(self.blocked, pmp.TYPES.OBSTACLE, pmp.TYPES.FREE).astype(np.int8)
        grid = pmp.Grid(
            bounds=[[0, height], [0, width]],
            resolution=1.0,
            type_map=type_map,
            strict_collision=True,
        )
        # start and goal are placeholders here: each query sets its own.
        self._planner = pmp.AStar(map_=grid, start=(0, 0), goal=(0, 0), diagonal=True)

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        self._planner.start, self._planner.goal = start, goal
        path, info = self._planner.plan()
        if not info["success"]:
            return None
        return [(int(r), int(c)) for r, c in path]


class PathfindingPeer(Peer):
    """python-pathfinding's ``AStarFinder`` with corner cutting forbidden.

    The ``Grid`` matrix holds 1 (walkable, weight 1) for free cells and 0
    (obstacle) for obstacles; the library addresses nodes as ``(x, y) =
    (col, row)``. ``DiagonalMovement.only_when_no_obstacle`` allows a
    diagonal only when both side cells are walkable, which is the MovingAI
    rule, and the default heuristic for diagonal movement is octile. Each
    query resets every node of the grid first (the library's own
    ``cleanup``), an O(H*W) pure-Python pass that belongs to its cost.
    """

    name = "pathfinding"
    follows_rule = True
    note = "pure-Python A* with octile heuristic, DiagonalMovement.only_when_no_obstacle"

    def _prepare(self) -> None:
        core_grid = _require("pathfinding.core.grid", "pathfinding==1.0.23")
        movement = _require("pathfinding.core.diagonal_movement", "pathfinding==1.0.23")
        a_star = _require("pathfinding.finder.a_star", "pathfinding==1.0.23")
        self._grid = core_grid.Grid(matrix=(~self.blocked).astype(np.int8).tolist())
        self._finder = a_star.AStarFinder(
            diagonal_movement=movement.DiagonalMovement.only_when_no_obstacle
        )

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        nodes, _ = self._finder.find_path(
            self._grid.node(start[1], start[0]), self._grid.node(goal[1], goal[0]), self._grid
        )
        if not nodes:
            return None
        return [(node.y, node.x) for node in nodes]


class ScipyDijkstraPeer(Peer):
    """SciPy's ``csgraph.dijkstra`` on a CSR graph of the rule's moves.

    Per-map set-up builds a directed CSR adjacency over all ``H * W`` cells
    (row-major index ``row * W + col``) holding exactly the moves the
    MovingAI rule allows, weighted 1 or ``sqrt(2)``. Each query runs a
    single-source Dijkstra from `start` over the whole component (SciPy has
    no early exit at a target) and walks the predecessor array back from
    `goal`.
    """

    name = "scipy-dijkstra"
    follows_rule = True
    note = "full single-source Dijkstra on a CSR graph of the rule's moves, then backtrack"

    def _prepare(self) -> None:
        sparse = _require("scipy.sparse", "scipy==1.17.1")
        self._csgraph = _require("scipy.sparse.csgraph", "scipy==1.17.1")
        source, target, weight = _rule_edges(~self.blocked)
        size = self.blocked.size
        self._graph = sparse.csr_array((weight, (source, target)), shape=(size, size))

    def _solve(self, start: Cell, goal: Cell) -> list[Cell] | None:
        width = self.blocked.shape[1]
        _, predecessors = self._csgraph.dijkstra(
            self._graph,
            directed=True,
            indices=start[0] * width + start[1],
            return_predecessors=True,
        )
        node = goal[0] * width + goal[1]
        if predecessors[node] < 0:
            return None
        reversed_path = []
        while node >= 0:
            reversed_path.append(divmod(int(node), width))
            node = predecessors[node]
        return reversed_path[::-1]


PEERS: dict[str, type[Peer]] = {
    peer.name: peer
    for peer in (
        PyAstar2dPeer,
        TcodPathfinderPeer,
        TcodAStarPeer,
        SkimageMCPPeer,
        NetworkxAStarPeer,
        PmpAStarPeer,
        PathfindingPeer,
        ScipyDijkstraPeer,
    )
}
"""Peer adapter classes by name."""
