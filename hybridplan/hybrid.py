"""Hybrids of potential fields and grid search.

:func:`iapf_ia_star` is paper 000's IAPF-IA* (section 3 and the Experiment's
steps 1-9): the improved APF drives the robot until it stops making progress
(a U-shaped trap, say); from where it stands, IA* (six directions, Manhattan
heuristic) plans the rest, and the two parts are joined.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy import ndimage

from .maps import GridMap
from .potential import iapf
from .result import PlanResult, polyline_length
from .search import astar

__all__ = ["iapf_ia_star", "nearest_free_cell"]


def nearest_free_cell(grid: GridMap, point) -> tuple[int, int] | None:
    """The free cell of ``grid`` whose centre is nearest the world ``point`` (None if there is none)."""
    free = ~grid.occupancy
    if not free.any():
        return None
    r, c = grid.world_to_cell(point)
    if grid.in_bounds((r, c)) and free[r, c]:
        return (r, c)
    _, idx = ndimage.distance_transform_edt(grid.occupancy, return_indices=True)
    r = min(max(r, 0), grid.height - 1)
    c = min(max(c, 0), grid.width - 1)
    return (int(idx[0][r, c]), int(idx[1][r, c]))


def iapf_ia_star(grid: GridMap, start, goal, *, collision_grid=None, apf_params=None, moves=6,
                 heuristic="manhattan", six="steer") -> PlanResult:
    """IAPF first; IA* for the rest once the robot no longer moves (paper 000, section 3, Fig. 12).

    Parameters
    ----------
    grid : GridMap
        The dilated grid both parts plan on.
    start, goal : (x, y) or (x, y, heading)
        World points.
    collision_grid : GridMap, optional
        The real obstacles the IAPF steps are checked against.
    apf_params : dict, optional
        Passed to :func:`hybridplan.potential.iapf` (``k_att``, ``rho0``, ...).
        The virtual target is off by default here: the hybrid's answer to a
        trap is the switch.
    moves, heuristic, six
        The IA* settings (paper 000: six directions, Manhattan, eq. 12).

    Returns
    -------
    PlanResult
        ``info["switched"]`` tells whether IA* took over; then
        ``info["switch_point"]`` (world), ``info["switch_step"]``,
        ``info["switch_reason"]`` (the IAPF outcome that caused it) and
        ``info["astar_expanded"]``.  ``reached`` only if the joined path ends
        at the goal.
    """
    t0 = time.perf_counter()
    params = {"virtual_target": False, **(apf_params or {})}
    part1 = iapf(grid, start, goal, collision_grid=collision_grid, **params)
    info = {"apf_outcome": part1.outcome, "apf_steps": part1.info["steps"], "switched": False}
    if part1.reached:
        return PlanResult("iapf-ia*", True, "reached", points=part1.points, length=part1.length,
                          expanded=part1.expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                          info={**part1.info, **info})
    here = part1.points[-1]
    cell = nearest_free_cell(grid, here)
    heading = _last_heading(part1.points, start)
    goal_cell = grid.world_to_cell(goal[:2])
    part2 = None
    if cell is not None:
        part2 = astar(grid, cell, goal_cell, moves=moves, heuristic=heuristic, six=six, start_heading=heading)
    info.update(switched=True, switch_point=[float(here[0]), float(here[1])], switch_step=part1.info["steps"],
                switch_reason=part1.outcome, astar_expanded=part2.expanded if part2 else 0,
                astar_moves=moves, astar_heuristic=heuristic)
    if part2 is None or not part2.reached:
        return PlanResult("iapf-ia*", False, "no_path", points=part1.points, length=part1.length,
                          expanded=part1.expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    tail = part2.points
    if collision_grid is not None and _segment_blocked(collision_grid, here, tail[0]):
        return PlanResult("iapf-ia*", False, "collided", points=part1.points, length=part1.length,
                          expanded=part1.expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    pts = np.vstack([part1.points, tail, [np.asarray(goal[:2], dtype=float)]])
    return PlanResult("iapf-ia*", True, "reached", cells=part2.cells, points=pts, length=polyline_length(pts),
                      expanded=part1.expanded + part2.expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                      info=info)


def _last_heading(points, start):
    if len(points) >= 2:
        d = points[-1] - points[-2]
        if np.hypot(*d) > 0:
            return math.atan2(d[1], d[0])
    return float(start[2]) if len(start) > 2 else 0.0


def _segment_blocked(grid: GridMap, a, b) -> bool:
    n = max(int(np.ceil(np.hypot(*(np.asarray(b) - a)) / (0.25 * grid.resolution))), 1)
    pts = np.asarray(a) + np.linspace(0, 1, n + 1)[:, None] * (np.asarray(b) - np.asarray(a))
    rc = grid.world_to_cell(pts)
    inside = (rc[:, 0] >= 0) & (rc[:, 0] < grid.height) & (rc[:, 1] >= 0) & (rc[:, 1] < grid.width)
    return bool((~inside).any() or grid.occupancy[rc[:, 0], rc[:, 1]].any())
