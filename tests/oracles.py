"""Oracles shared by several test modules."""

from __future__ import annotations

import pytest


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
