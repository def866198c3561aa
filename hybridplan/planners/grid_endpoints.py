"""A grid path joined to the exact start and goal poses instead of their cells' centres.

A grid search runs from cell centre to cell centre; :func:`exact_endpoints`
makes its path start and end at the poses themselves without adding a turn
(see its docstring), which matters on fine grids (paper 003's 5 cm cells).
"""

from __future__ import annotations

import numpy as np

from ..exceptions import InvalidEndpointError
from ..paths import polyline_length
from ..world.grid import GridMap
from .result import PlanResult

__all__ = ["exact_endpoints"]


def exact_endpoints(result: PlanResult, grid, start_xy, goal_xy) -> PlanResult:
    """The grid path of ``result`` made to start and end at the exact poses instead of their cells' centres.

    A grid search runs from cell to cell, so its path starts at the centre
    of the start pose's cell and ends at the centre of the goal's; on
    paper 003's 5 cm grid that shortens the 0.3 m optimum by 2.5 %.  Here
    the path's first straight run (the cells up to its first turning
    point) is replaced by the straight segment from the start pose to that
    turning point's centre, and likewise its last run by the segment to the
    goal pose.  The run's cells keep one vertex each, spread evenly on the
    segment, so ``points`` stays aligned with ``cells``; the segment bends
    only at a vertex that was a turning point already, so no turn and no
    zig-zag is added (joining the pose to its cell's centre would add a
    hook back to the centre; replacing only the first centre would add a
    bend of up to 45 degrees at the second cell).

    The segment crosses free cells only: along a row or a column it stays
    in the run's own cells; along a diagonal, in the run's cells and the
    cells beside each diagonal step, which are checked free (the
    no-corner-cutting rule guarantees them).  When they are not (corner
    cutting), only the end centre is replaced if the step to the next cell
    is safe, else the pose is joined in front of the centre (always free:
    the pose lies in its cell), and ``points`` then has one vertex more
    than ``cells``.

    The cells are left as the search gave them; ``length`` becomes the
    length of the new polyline (metres) and ``info["grid_length"]`` keeps
    the search's cell-centre length, the number that oracles (Dijkstra,
    MovingAI optima, all cell to cell) compare with.  A result without a
    path is returned unchanged.

    Parameters
    ----------
    result : PlanResult
        A grid planner's result (``cells`` and ``points``).
    grid : GridMap
        The map it was planned on.
    start_xy, goal_xy : (float, float)
        The exact start and goal positions (world metres), inside the first
        and last cells.

    Returns
    -------
    PlanResult
        The same object, its ``points`` and ``length`` updated.

    Raises
    ------
    InvalidEndpointError
        A pose not in its path end's cell.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.planners.grid_search import astar, exact_endpoints
    >>> g = GridMap(np.zeros((3, 6), dtype=bool))
    >>> r = exact_endpoints(astar(g, (0, 0), (2, 5)), g, (0.1, 0.2), (5.9, 2.5))
    >>> r.points[[0, -1]].tolist(), round(r.length, 3), round(r.info["grid_length"], 3)
    ([[0.1, 0.2], [5.9, 2.5]], 6.724, 5.828)
    """
    if not result.reached or not len(result.cells):
        return result
    grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
    cells = np.asarray(result.cells, dtype=np.int64)
    s, g = (np.asarray(p, dtype=float).reshape(2) for p in (start_xy, goal_xy))
    for p, cell, what in ((s, cells[0], "start"), (g, cells[-1], "goal")):
        if grid.world_to_cell((float(p[0]), float(p[1]))) != (int(cell[0]), int(cell[1])):
            raise InvalidEndpointError(f"{what} {tuple(p)} is not in the path's {what} cell {tuple(cell)}")
    centres = np.asarray(grid.cell_to_world(cells), dtype=float).reshape(-1, 2)
    if len(cells) == 1:  # start and goal share a cell, which is convex and free
        pts = np.array([s, g])
    else:
        pts = _taut_end(grid, cells, centres, s)
        pts = _taut_end(grid, cells[::-1], pts[::-1], g)[::-1]
    result.info["grid_length"] = float(result.length)
    result.points = np.ascontiguousarray(pts, dtype=float)
    result.length = polyline_length(result.points)
    return result


def _taut_end(grid: GridMap, cells: np.ndarray, pts: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """``pts`` with its first straight run replaced by the segment from ``pose`` (see :func:`exact_endpoints`)."""
    steps = np.diff(cells[: len(pts)], axis=0)
    same = (steps[:, 0] == steps[0, 0]) & (steps[:, 1] == steps[0, 1])
    k = int(np.argmin(same)) if not same.all() else len(steps)  # cells[k] ends the first run
    dr, dc = int(steps[0, 0]), int(steps[0, 1])
    run = cells[:k]
    if max(abs(dr), abs(dc)) == 1 and (not (dr and dc) or not (
            grid.blocked_cells(run + (dr, 0)).any() or grid.blocked_cells(run + (0, dc)).any())):
        out = pts.copy()
        end = pts[k]
        out[: k + 1] = pose + (end - pose) * (np.arange(k + 1) / k)[:, None]
        return out
    if _safe_step(grid, cells[0], cells[1]):
        out = pts.copy()
        out[0] = pose
        return out
    return np.vstack([pose[None, :], pts])


def _safe_step(grid: GridMap, a, b) -> bool:
    """Every segment from a point of cell ``a`` to the centre of neighbour ``b`` crosses free cells only."""
    dr, dc = int(b[0] - a[0]), int(b[1] - a[1])
    if max(abs(dr), abs(dc)) != 1:
        return False
    if dr and dc:
        return grid.is_free((int(a[0]) + dr, int(a[1]))) and grid.is_free((int(a[0]), int(a[1]) + dc))
    return True
