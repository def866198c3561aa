"""What Hybrid A* builds before it searches: the lattice's motion primitives, and, once per map and kept there, the
2-D heuristic, the inflation field, the discs covering the body, the default lattice and the collision memo
(:mod:`hybridplan.planners.hybrid_astar` uses them).

Each is cached on its :class:`~hybridplan.world.grid.GridMap` (:meth:`~hybridplan.world.grid.GridMap.cached`), so
a second query on the same map, a replan for instance, skips its cost.
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict

import numpy as np

from ..world.collision import CollisionModel, Footprint
from ..world.grid import GridMap
from ._holonomic_kernel import (DIJKSTRA_DONE, DIJKSTRA_FULL, grid_distance_run as dijkstra_run,
                                grid_distance_start as dijkstra_start)
from ._reeds_shepp import LEFT, RIGHT, STRAIGHT

__all__ = ["primitive_set", "holonomic_distance", "usable_cells", "inflation_field", "body_discs", "auto_lattice", "collision_memo",
           "zeros_field", "heuristic_weights", "MAX_MEMO"]

_CACHED_GOALS = 8
_LOCK = threading.Lock()


def primitive_set(radius: float, resolution: float, heading_bins: int, reverse: bool, turns=None):
    """The motion primitives: ``(types (P, 2), signed lengths (P, 2) in m, bin shifts (P,), sharpest turn in rad)``.

    Each primitive is an arc of ``radius`` turning by ``j`` heading bins
    followed by a straight (of length 0 for the sharpest turn), or a straight
    alone.  ``j`` is ``k``, the fewest bins whose arc's chord reaches a cell
    diagonal, and 1 (``turns`` gives other values), so that every heading bin
    can be reached; the straight part brings each primitive's end a cell
    diagonal away from its start.

    >>> t, l, shift, angle = primitive_set(2.078, 1.0, 72, reverse=False)
    >>> np.round(l, 3).tolist(), shift.tolist(), round(math.degrees(angle))
    ([[1.414, 0.0], [0.181, 1.233], [0.181, 1.233], [1.451, 0.0], [1.451, 0.0]], [0, 1, -1, 8, -8], 40)
    """
    w = 2 * math.pi / heading_bins
    diag = math.sqrt(2.0) * resolution
    if 2 * radius > diag:
        k = max(1, math.ceil(2 * math.asin(diag / (2 * radius)) / w - 1e-9))
        if 2 * radius * math.sin(k * w / 2) < diag:
            k += 1
    else:
        k = heading_bins // 2
    js = sorted({1, k} if turns is None else set(turns))
    types, lens, shift = [(STRAIGHT, STRAIGHT)], [(diag, 0.0)], [0]
    for j in js:
        a = j * w
        ax, ay = radius * math.sin(a), radius * (1 - math.cos(a))  # the arc's end, turning left
        along = ax * math.cos(a) + ay * math.sin(a)
        gap = diag * diag - (ax * ax + ay * ay)
        tail = 0.0 if gap <= 0 else -along + math.sqrt(along * along + gap)
        for side, ty in ((1, LEFT), (-1, RIGHT)):
            types.append((ty, STRAIGHT))
            lens.append((radius * a, tail))
            shift.append(side * j)
    if reverse:  # the same curves driven backwards: a left arc in reverse turns clockwise
        n = len(types)
        types += types[:n]
        lens += [(-u, -v) for u, v in lens[:n]]
        shift += [-v for v in shift[:n]]
    return (np.array(types, dtype=np.int64), np.array(lens, dtype=np.float64), np.array(shift, dtype=np.int64),
            k * w)


def holonomic_distance(grid: GridMap, goal_cell, deadline: float = math.inf, inner: float = 0.0, weight=None):
    """Cost from each cell to ``goal_cell`` over 16 moves through the cells a reference point keeping ``inner``
    metres from every obstacle may lie in (inf where cut off); cached per grid, ``inner``, weights and goal.

    A cell is usable unless it is an obstacle or its centre keeps less than
    ``inner`` less half a cell diagonal (then no point of it keeps ``inner``).
    A move costs its length times ``1 +`` the smaller ``weight`` (a read-only
    ``(H, W)`` array, default zeros: metres) of its cells.  The search runs in
    slices of cells and stops when ``time.perf_counter()`` passes
    ``deadline``; it then returns None and caches nothing.
    """
    weight = zeros_field(grid) if weight is None else weight
    key = (int(goal_cell[0]), int(goal_cell[1]), float(inner), id(weight))
    store = grid.cached("hybrid-astar holonomic distance", OrderedDict)
    with _LOCK:
        if key in store:
            store.move_to_end(key)
            return store[key][0]
    occ = usable_cells(grid, inner)
    d, hk, hs, size = dijkstra_start(occ, key[0], key[1])
    while True:
        state = dijkstra_run(occ, weight, grid.resolution, d, hk, hs, size, 1 << 12)
        if state == DIJKSTRA_DONE:
            break
        if state == DIJKSTRA_FULL:
            hk, hs = np.resize(hk, 2 * len(hk)), np.resize(hs, 2 * len(hs))
        elif time.perf_counter() > deadline:
            return None
    d.setflags(write=False)
    with _LOCK:
        store[key] = (d, weight)  # the weights kept alive: their id stays theirs
        while len(store) > _CACHED_GOALS:
            store.popitem(last=False)
    return d


def usable_cells(grid: GridMap, inner: float) -> np.ndarray:
    """The cells the 2-D heuristic may not use (True): obstacles, and cells no point of which keeps ``inner``."""
    if inner <= 0:
        return grid.occupancy
    return grid.cached(("hybrid-astar blocked cells", float(inner)),
                       lambda: grid.occupancy | (grid.clearance < inner - grid.resolution * math.sqrt(0.5)))


def inflation_field(grid: GridMap, inner: float, inflation_radius: float, cost_scaling_factor: float) -> np.ndarray:
    """Per cell, ``exp(-cost_scaling_factor (d - inner))`` for a centre keeping ``d`` metres from the obstacles,
    1 within ``inner``, 0 beyond ``inner + inflation_radius`` (Nav2's inflation layer over 252, made continuous).

    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> occ = np.zeros((1, 6), dtype=bool); occ[0, 0] = True
    >>> inflation_field(GridMap(occ), 0.5, 3.0, 1.0).round(3).tolist()
    [[1.0, 1.0, 0.368, 0.135, 0.05, 0.0]]
    """
    def build():
        d = grid.clearance - inner
        with np.errstate(over="ignore", invalid="ignore"):
            out = np.where(d <= 0, 1.0, np.exp(-cost_scaling_factor * np.maximum(d, 0.0)))
        out[~(d <= inflation_radius)] = 0.0   # beyond the radius, and inf (no obstacle)
        out.setflags(write=False)
        return out

    return grid.cached(("hybrid-astar inflation", float(inner), float(inflation_radius), float(cost_scaling_factor)),
                       build)


def body_discs(footprint: Footprint) -> tuple[np.ndarray, float]:
    """Discs covering the body, for the clearance cost: ``(centres (n, 2) in the body frame, radius)``.

    A disc is itself; a polygon's bounding box ``a`` x ``b`` (``a`` the longer
    side) is cut across into ``n = ceil(a / b)`` squares-or-less, each in the disc
    of its half diagonal.  The cost reads the inflation field (made for that
    radius) under each centre and keeps the largest, so the part of the body
    nearest an obstacle decides, not the reference point.

    >>> centres, r = body_discs(Footprint.rectangle(4.0, 2.0, 1.0))
    >>> centres.tolist(), round(r, 4)
    ([[0.0, 0.0], [2.0, 0.0]], 1.4142)
    """
    if footprint.kind == "disc":
        return np.zeros((1, 2)), footprint.radius
    v = footprint.corners
    lo, hi = v.min(axis=0), v.max(axis=0)
    size = hi - lo
    long_axis = int(size[1] > size[0])
    a, b = size[long_axis], max(size[1 - long_axis], 1e-9)
    n = max(1, int(math.ceil(a / b - 1e-9)))
    piece = a / n
    centres = np.zeros((n, 2))
    centres[:, long_axis] = lo[long_axis] + piece * (np.arange(n) + 0.5)
    centres[:, 1 - long_axis] = (lo[1 - long_axis] + hi[1 - long_axis]) / 2
    return centres, math.hypot(piece / 2, b / 2)


def auto_lattice(resolution: float, turning_radius: float, heading_bins: int) -> float:
    """The default lattice cell: the larger of the map's cell and the chord of a one-bin arc over sqrt 2.

    With it, the gentlest turn (one heading bin) is a primitive that leaves its
    lattice cell, so finer cells would only add states the primitives skip
    over; the map's cell is kept where the car turns more sharply than that.

    >>> round(auto_lattice(0.1, 3.57, 72), 4), auto_lattice(1.0, 2.0, 72)
    (0.2202, 1.0)
    """
    w = 2 * math.pi / heading_bins
    return max(resolution, 2 * turning_radius * math.sin(w / 2) / math.sqrt(2.0))


def zeros_field(grid: GridMap) -> np.ndarray:
    """A read-only field of zeros of the map's shape (the inflation field's type, so one compiled search serves both)."""
    def build():
        z = np.zeros(grid.shape)
        z.setflags(write=False)  # read-only like the inflation field: one compiled search for both
        return z

    return grid.cached("zeros", build)


def heuristic_weights(grid: GridMap, field: np.ndarray, pen: float) -> np.ndarray:
    """The 2-D heuristic's cell weights: ``pen`` times the inflation field (cached with it)."""
    if pen == 0:
        return zeros_field(grid)

    def build():
        w = pen * field
        w.setflags(write=False)
        return w

    return grid.cached(("hybrid-astar weights", id(field), float(pen)), build)


#: The largest memo of (map cell, heading bin) answers one search keeps (bytes); beyond it the checks go without.
MAX_MEMO = 1 << 27


def collision_memo(model: CollisionModel) -> tuple:
    """The memo :func:`._car_check_kernel.pose_ok` reads for ``model`` (kept on its map, for every query with the
    same footprint and margin): ``(table, bins, accept, reject, can_reject)``.

    Its heading bins are fine enough that half a bin turns the body's farthest
    point by about a cell (a disc has one), so the memo's "every pose of this
    cell and bin" covers little more than the cell itself.
    """
    grid, fp = model.grid, model.footprint
    b = 1 if fp.kind == "disc" else int(min(max(math.ceil(math.pi * fp.circumscribed_radius / grid.resolution), 8),
                                                360))
    n = grid.height * grid.width * b
    stats = np.zeros(4, np.int64)
    if n > MAX_MEMO:
        return np.zeros(1, np.uint8), 0, model.kernel_args(), model.kernel_args(), False, stats
    spread = grid.resolution * math.sqrt(0.5) + (0.0 if b == 1 else fp.circumscribed_radius * math.pi / b)
    accept = CollisionModel(grid, fp, spread).kernel_args()
    inside = fp.shrunk(spread)
    reject = CollisionModel(grid, inside).kernel_args() if inside is not None else accept
    key = ("hybrid-astar memo", tuple(sorted(fp.to_dict().items(), key=str)).__repr__(), b)
    table = grid.cached(key, lambda: np.zeros(n, np.uint8))
    return table, b, accept, reject, inside is not None, stats


