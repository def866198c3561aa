"""Scenarios the notebooks stage on top of the planners (D* Lite replanning round a new obstacle)."""

from __future__ import annotations

import math

import numpy as np

from ..planners.dstar import DStarLite

__all__ = ["replan_with_obstacle_ahead"]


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
