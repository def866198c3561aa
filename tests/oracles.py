"""Oracles shared by several test modules."""

from __future__ import annotations

import math

import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def ompl_car_distance(reverse: bool, radius: float, a, b) -> float:
    """OMPL's length of the shortest Reeds-Shepp (``reverse``) or Dubins path between two poses: the oracle."""
    ob = pytest.importorskip("ompl.base")
    space = ob.ReedsSheppStateSpace(radius) if reverse else ob.DubinsStateSpace(radius, False)
    s, g = space.allocState(), space.allocState()
    for state, p in ((s, a), (g, b)):
        state.setX(float(p[0]))
        state.setY(float(p[1]))
        state.setYaw(float(p[2]))
    return space.distance(s, g)


def movingai_disagreements(map_path, rows, planner_name: str) -> list:
    """MovingAI scenario ``rows`` solved by hybridplan's ``astar`` or ``jps`` on the map at ``map_path``; the rows
    whose length is off the file's optimum by more than its printed precision (run in worker processes)."""
    from hybridplan.planners.grid_search import astar, jps
    from hybridplan.world.formats import read_movingai_map

    planner = {"astar": astar, "jps": jps}[planner_name]
    grid = read_movingai_map(map_path)
    bad = []
    for s in rows:
        assert (s.width, s.height) == (grid.width, grid.height)
        assert s.map_name.replace("\\", "/").split("/")[-1] == map_path.name
        res = planner(grid, s.start, s.goal)
        if not (res.reached and abs(res.length - s.optimal) <= s.tolerance()):
            bad.append((s.start_xy, s.goal_xy, s.optimal, res.length))
    return bad


# The eight moves (drow, dcol), counter-clockwise from east; row grows northwards (+y).
EAST, NE, NORTH, NW, WEST, SW, SOUTH, SE = (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)
CCW = [EAST, NE, NORTH, NW, WEST, SW, SOUTH, SE]
MOVE_SETS = {
    "8": CCW,
    "4": [EAST, NORTH, WEST, SOUTH],
    # "hex": the four orthogonal moves plus the NW and SE diagonals (NE and SW dropped)
    "hex": [EAST, NORTH, WEST, SOUTH, NW, SE],
}


def move_ok(occ, r, c, dr, dc, corner_cutting):
    """Can the robot step from free cell (r, c) by (dr, dc)?"""
    h, w = occ.shape
    nr, nc = r + dr, c + dc
    if not (0 <= nr < h and 0 <= nc < w) or occ[nr, nc]:
        return False
    if dr != 0 and dc != 0 and not corner_cutting:
        if occ[r + dr, c] or occ[r, c + dc]:
            return False
    return True


def cell_graph(occ, moves, corner_cutting=False, cost=None):
    """CSR graph over cells r * W + c with the given move set; edge weight = step (* (1 + cost))."""
    h, w = occ.shape
    src, dst, wt = [], [], []
    for r in range(h):
        for c in range(w):
            if occ[r, c]:
                continue
            for dr, dc in moves:
                if move_ok(occ, r, c, dr, dc, corner_cutting):
                    step = math.hypot(dr, dc)
                    if cost is not None:
                        step *= 1.0 + cost[r + dr, c + dc]
                    src.append(r * w + c)
                    dst.append((r + dr) * w + (c + dc))
                    wt.append(step)
    return csr_matrix((wt, (src, dst)), shape=(h * w, h * w))


def oracle_distance(occ, start, goal, moves, corner_cutting=False, cost=None):
    if tuple(start) == tuple(goal):
        return 0.0
    h, w = occ.shape
    dist = dijkstra(cell_graph(occ, moves, corner_cutting, cost), directed=True,
                    indices=start[0] * w + start[1])
    return float(dist[goal[0] * w + goal[1]])


def body_samples(footprint, step: float):
    """Points filling a footprint (inside and on its edge) about ``step`` apart, in its own frame: the
    brute-force probe the collision model is checked against."""
    import numpy as np

    if footprint.kind == "disc":
        r = footprint.radius
        n = max(2, int(math.ceil(2 * r / step)) + 1)
        g = np.linspace(-r, r, n)
        gx, gy = np.meshgrid(g, g)
        inside = gx**2 + gy**2 <= r * r
        t = np.linspace(0, 2 * math.pi, max(16, int(math.ceil(2 * math.pi * r / step))), endpoint=False)
        return np.vstack([np.column_stack([gx[inside], gy[inside]]), np.column_stack([r * np.cos(t), r * np.sin(t)])])
    v = footprint.corners
    lo, hi = v.min(axis=0), v.max(axis=0)
    n = np.maximum(2, np.ceil((hi - lo) / step).astype(int) + 1)
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], n[0]), np.linspace(lo[1], hi[1], n[1]))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    e = np.roll(v, -1, axis=0) - v  # keep the points inside the convex polygon (counter-clockwise edges)
    inside = np.all(e[:, 0] * (pts[:, None, 1] - v[:, 1]) - e[:, 1] * (pts[:, None, 0] - v[:, 0]) >= -1e-12, axis=1)
    edges = [v[k] + np.linspace(0, 1, max(2, int(math.ceil(np.hypot(*e[k]) / step)) + 1))[:, None] * e[k]
             for k in range(len(v))]
    return np.vstack([pts[inside], *edges])


def brute_force_collides(grid, footprint, pose, step: float) -> bool:
    """The footprint at ``pose`` probed at :func:`body_samples`: does a sample lie in an obstacle cell (or, on a
    walled map, off the map), or is the reference point off the map?"""
    import numpy as np

    pts = body_samples(footprint, step)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    world = np.column_stack([pose[0] + c * pts[:, 0] - s * pts[:, 1], pose[1] + s * pts[:, 0] + c * pts[:, 1]])
    if not grid.on_map(np.array([grid.world_to_cell((float(pose[0]), float(pose[1])))]))[0]:
        return True
    rc = grid.world_to_cell(world)
    on = grid.on_map(rc)
    if grid.border == "wall" and not on.all():
        return True
    rc = rc[on]
    return bool(grid.occupancy[rc[:, 0], rc[:, 1]].any())


def outline_collides(grid, footprint, pose, step: float) -> bool:
    """A polygon footprint at ``pose`` against the obstacle cells by brute force, outline and inside: a point of its
    edge (sampled ``step`` apart) lies in an obstacle cell (or off a walled map), or an obstacle cell's centre lies
    inside it (a cell wholly inside the body touches no edge); or the reference point is off the map."""
    import numpy as np

    v = footprint.outline(pose)
    seg = np.diff(v, axis=0)
    edge = np.vstack([v[k] + np.linspace(0, 1, max(2, int(math.ceil(np.hypot(*seg[k]) / step)) + 1))[:, None] * seg[k]
                      for k in range(len(seg))])
    if not grid.on_map(np.array([grid.world_to_cell((float(pose[0]), float(pose[1])))]))[0]:
        return True
    rc = grid.world_to_cell(edge)
    on = grid.on_map(rc)
    if grid.border == "wall" and not on.all():
        return True
    if grid.occupancy[rc[on, 0], rc[on, 1]].any():
        return True
    lo, hi = grid.world_to_cell(edge.min(axis=0)), grid.world_to_cell(edge.max(axis=0))
    r0, r1 = max(lo[0], 0), min(hi[0], grid.height - 1)
    c0, c1 = max(lo[1], 0), min(hi[1], grid.width - 1)
    cells = np.argwhere(grid.occupancy[r0:r1 + 1, c0:c1 + 1]) + [r0, c0]
    if not len(cells):
        return False
    p = grid.cell_to_world(cells).reshape(-1, 2)
    e = np.roll(v[:-1], -1, axis=0) - v[:-1]
    inside = np.all(e[:, 0] * (p[:, None, 1] - v[:-1, 1]) - e[:, 1] * (p[:, None, 0] - v[:-1, 0]) >= 0, axis=1)
    return bool(inside.any())
