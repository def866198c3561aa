"""Scenarios the notebooks stage on top of the planners (D* Lite replanning round a new obstacle).

Paper 000 (Fig. 8) says D*'s path turns too sharply for its car; on a fixed map
D* Lite's path is an optimal eight-direction one, so the notebooks also stage the
case D* Lite exists for: an obstacle appears ahead of the robot and the plan is
repaired (:func:`replan_with_obstacle_ahead`, and :func:`replanning_cases` for a
batch of them set beside A* and IA* from the same cell).
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import ParameterError
from ..paths import max_turn_deg
from ..planners.dstar import DStarLite

__all__ = ["replan_with_obstacle_ahead", "replanning_cases"]


def replan_with_obstacle_ahead(grid, start, goal, *, at: float = 0.3, ahead: int = 3, half_width: int = 1) -> dict:
    """Drive part of D* Lite's path, let an obstacle appear on the path ahead, and replan.

    The robot follows the first plan for the fraction ``at`` of its moves.
    Then every free cell within ``half_width`` cells (a square) of the path
    cell ``ahead`` moves further on becomes blocked, except the robot's cell
    and the goal, and D* Lite replans from where the robot stands.

    Parameters
    ----------
    grid : GridMap or array_like of bool
    start, goal : (int, int)
        Cells ``(row, col)``.
    at : float
        Fraction of the first path driven before the obstacle appears, in ``[0, 1)``.
    ahead : int
        How many path cells ahead of the robot the obstacle is centred (>= 1).
    half_width : int
        The obstacle is a square of ``2 * half_width + 1`` cells a side.

    Returns
    -------
    dict
        ``first`` and ``replanned`` (:class:`PlanResult`), ``driven`` (the
        cells driven, start to robot), ``robot`` (its cell), ``heading`` (of
        its last move, radians, world frame), ``blocked`` (the new obstacle
        cells), ``executed`` (world points: the driven part, then the new
        plan), ``edited`` (a :class:`GridMap` of the edited map) and
        ``planner`` (the :class:`DStarLite`, for further edits).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.repro.scenarios import replan_with_obstacle_ahead
    >>> out = replan_with_obstacle_ahead(np.zeros((9, 20), dtype=bool), (4, 0), (4, 19), at=0.25, ahead=3)
    >>> out["robot"], len(out["blocked"]), round(out["first"].length, 3), round(out["replanned"].length, 3)
    ((4, 4), 9, 19.0, 17.243)
    """
    if not 0 <= at < 1:
        raise ValueError(f"at must be in [0, 1), got {at!r}")
    if int(ahead) != ahead or ahead < 1 or int(half_width) != half_width or half_width < 0:
        raise ValueError(f"ahead must be a whole number >= 1 and half_width >= 0, got {ahead!r}, {half_width!r}")
    d = DStarLite(grid, start, goal)
    first = d.plan()
    out = {"first": first, "planner": d}
    if not first.reached:
        raise ValueError("the first plan found no path; nothing to drive along")
    k = min(int(at * (len(first.cells) - 1)), len(first.cells) - 2)
    driven = first.cells[: k + 1]
    robot = (int(driven[-1][0]), int(driven[-1][1]))
    d.move_to(robot)
    cr, cc = first.cells[min(k + int(ahead), len(first.cells) - 1)]
    blocked = [(r, c) for r in range(cr - half_width, cr + half_width + 1)
               for c in range(cc - half_width, cc + half_width + 1)
               if d.grid.in_bounds((r, c)) and not d.blocked[r, c] and (r, c) not in (robot, d.goal)]
    replanned = d.set_blocked(blocked).plan()
    step = driven[-1] - driven[-2] if len(driven) > 1 else np.array([0, 1])
    executed = np.vstack([d.grid.cell_to_world(driven), replanned.points[1:]]) if replanned.reached else \
        d.grid.cell_to_world(driven)
    out.update(replanned=replanned, driven=driven, robot=robot, heading=math.atan2(step[0], step[1]),
               blocked=blocked, executed=executed, edited=d.grid.replace(occupancy=d.blocked.copy()))
    return out


def replanning_cases(grid, endpoints, *, at=(0.1, 0.3, 0.5, 0.7), ahead=(1, 2, 3, 5), half_width: int = 1):
    """Every (query, driven share, distance ahead) case of :func:`replan_with_obstacle_ahead`, with its controls.

    For each case the D* Lite repair is set beside a fresh eight-direction A*
    on the edited map (an optimal repair has its length) and beside IA*
    (paper 000, eq. 12: six directions, Manhattan heuristic) replanned from the
    robot's cell with the robot's heading.  The largest turn is measured on
    the path the robot drives: the part already driven, then the new plan.

    Parameters
    ----------
    grid : GridMap
        The (dilated) planning grid.
    endpoints : sequence of ((int, int), (int, int))
        Start and goal cells ``(row, col)`` of each query.
    at, ahead, half_width
        As in :func:`replan_with_obstacle_ahead`; every combination is run.

    Returns
    -------
    rows : list of dict
        One per case: ``query``, ``driven share``, ``cells ahead``,
        ``robot cell``, the lengths of the repair, of the fresh A* and of IA*
        (m), ``equal`` (repair as short as the fresh A*), the nodes D* Lite
        expanded in the repair and A* in its fresh search, and the largest
        driven turn of D* and of IA* (degrees, rounded).
    cases : dict
        ``(query, at, ahead)`` -> (the :func:`replan_with_obstacle_ahead`
        output, IA*'s driven path as world points), for figures.

    Raises
    ------
    ParameterError
        No queries.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan import GridMap
    >>> from hybridplan.repro.scenarios import replanning_cases
    >>> rows, cases = replanning_cases(GridMap(np.zeros((9, 20), dtype=bool)), [((4, 0), (4, 19))], at=[0.25], ahead=[1, 3])
    >>> [(r["cells ahead"], r["equal"], r["D* largest turn (deg)"], r["IA* largest turn (deg)"]) for r in rows]  # a block right ahead: back out
    [(1, True, 180, 180), (3, True, 90, 90)]
    """
    from ..planners import astar

    endpoints = list(endpoints)
    if not endpoints:
        raise ParameterError("replanning_cases needs at least one (start, goal) pair of cells")
    rows, cases = [], {}
    for q, (a_cell, b_cell) in enumerate(endpoints):
        for share in at:
            for k in ahead:
                o = replan_with_obstacle_ahead(grid, a_cell, b_cell, at=share, ahead=k, half_width=half_width)
                fresh = astar(o["edited"], o["robot"], b_cell)
                ia = astar(o["edited"], o["robot"], b_cell, moves=6, heuristic="manhattan", start_heading=o["heading"])
                ia_exec = np.vstack([grid.cell_to_world(o["driven"]), ia.points[1:]])
                rep = o["replanned"]
                cases[(q, share, k)] = (o, ia_exec)
                rows.append({"query": q, "driven share": share, "cells ahead": k, "robot cell": o["robot"],
                             "D* replanned (m)": round(rep.length, 3), "fresh A* (m)": round(fresh.length, 3),
                             "equal": bool(abs(rep.length - fresh.length) < 1e-9),
                             "D* expanded, replan": rep.info["expanded_this_plan"], "A* expanded": fresh.expanded,
                             "D* largest turn (deg)": round(max_turn_deg(o["executed"])),
                             "IA* largest turn (deg)": round(max_turn_deg(ia_exec)),
                             "IA* length (m)": round(ia.length, 3)})
    return rows, cases
