"""A* grid search with 4, 6 or 8 directions, several heuristics and a weight.

One entry point, :func:`astar`, covers

* traditional A* with eight directions (paper 001, eq. 1, Fig. 2) and the
  weighted Euclidean heuristic ``h = gamma * d`` (paper 001, eq. 2);
* Dijkstra (``heuristic="zero"``) and four-direction search;
* paper 000's IA* (section 3.2): six search directions and the Manhattan
  heuristic (eq. 12).

Six directions
--------------
Paper 000 says only that the eight directions are reduced to six "to make the
A* algorithm more suitable for the steering design" of a car-like robot.  Two
readings are implemented:

``six="steer"`` (default, the reading taken as most faithful)
    The allowed moves depend on the previous move: of the eight, the two that
    turn by +-135 degrees are dropped, leaving straight on, +-45, +-90 and
    reversing.  The path then never makes a turn sharper than a right angle;
    a car turns round by backing up.  The search runs over (cell, heading)
    states, so the result is the shortest path under that rule.
``six="hex"``
    A fixed neighbourhood: the four orthogonal moves and the NW/SE diagonals
    (NE and SW dropped).  This is the hexagonal grid drawn on squares.

Any other set of relative turns can be given with ``allowed_turns`` (for
instance ``(0, 45, -45, 135, -135, 180)`` drops the +-90 degree turns).

Moves, costs and the corner rule
--------------------------------
A straight step costs one cell, a diagonal ``sqrt(2)``; lengths are reported
in metres.  A diagonal move is taken only where both orthogonal cells beside
it are free (the MovingAI rule), unless ``corner_cutting=True``.

The expansion loop is compiled with numba (``cache=True``); its working arrays
are kept between queries and invalidated by a stamp, so a query allocates no
whole-map buffer.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..exceptions import InvalidEndpointError, ParameterError
from ..world.grid import GridMap
from ..paths import cells_length, polyline_length
from .result import PlanResult
from .warmup import register_warmup, warm_up
from ._search_kernel import (DIRECTIONS, HEURISTICS, SIX_MODES, EMPTY, HEURISTIC_ALIASES, TIE, Workspace,
                             astar_kernel, trace, workspace)

__all__ = ["astar", "jps", "exact_endpoints", "HEURISTICS", "DIRECTIONS", "SIX_MODES", "move_masks",
           "heading_index"]


# ---------------------------------------------------------------------------
# Python entry point
# ---------------------------------------------------------------------------
def _as_grid(grid) -> GridMap:
    return grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))


def _mask(dirs) -> int:
    m = 0
    for d in dirs:
        m |= 1 << d
    return m


def _turn_mask(allowed_turns) -> int:
    m = 0
    for deg in allowed_turns:
        q = float(deg) / 45.0
        if abs(q - round(q)) > 1e-9:
            raise ParameterError(f"allowed turns must be multiples of 45 degrees, got {deg!r}")
        m |= 1 << (int(round(q)) % 8)
    if not m & 1:
        raise ParameterError("allowed_turns must include 0 (going straight on)")
    return m


def heading_index(heading: float) -> int:
    """The move direction (0..7, counter-clockwise from +x) nearest a heading in radians."""
    return int(round(float(heading) / (math.pi / 4))) % 8


def astar(grid, start, goal, *, moves=8, heuristic="octile", weight=1.0, corner_cutting=False,
          six="steer", allowed_turns=None, start_heading=None, f_bias=None, cell_cost=None,
          record_searched=False, name="astar") -> PlanResult:
    """Shortest grid path from ``start`` to ``goal`` by A*.

    Parameters
    ----------
    grid : GridMap or array_like of bool
        Obstacles (``True``), indexed ``[row, col]``.  Plan on a dilated map
        (:func:`hybridplan.world.dilation.dilate`) to keep the robot's radius clear.
    start, goal : (int, int)
        Cells ``(row, col)``.
    moves : {4, 6, 8}
        Neighbourhood.  For 6, see ``six``.
    heuristic : {"octile", "euclidean", "manhattan", "chebyshev", "zero"}
        ``h(n)``; ``"zero"`` is Dijkstra.  Octile, Euclidean and Chebyshev are
        admissible for every neighbourhood here; Manhattan only for 4 moves
        (with diagonals it overestimates, and the path may be longer than the
        shortest: paper 000's IA* accepts that, eq. 12).
    weight : float
        The factor gamma on the heuristic (paper 001, eq. 2); ``>= 0``.
        Above 1 the search expands fewer nodes and may return longer paths.
    corner_cutting : bool
        Allow a diagonal move past an obstacle corner.
    six : {"steer", "hex"}
        Which six-direction reading (module docstring); used when ``moves=6``.
    allowed_turns : iterable of float, optional
        Relative turns in degrees (multiples of 45) allowed after each move;
        overrides ``moves``/``six`` and searches over (cell, heading) states
        with all eight directions.
    start_heading : float, optional
        Heading at the start in radians, for heading-dependent search; the
        first move is then a turn relative to it.  Ignored otherwise.
    f_bias : ndarray, shape (H, W), optional
        Added to ``f(n)`` of each cell but not accumulated in ``g`` (a
        potential term such as paper 001's ``P(n)``, eq. 12).
    cell_cost : ndarray, shape (H, W), optional
        Non-negative extra cost: entering a cell costs ``step * (1 + cost)``.
    record_searched : bool
        Keep the cells the search expanded, as ``result.arrays["searched"]``
        (``(K, 2)`` of ``(row, col)``), for plots.

    Returns
    -------
    PlanResult
        ``reached`` False and ``outcome="no_path"`` when the goal cannot be
        reached; ``length`` in metres.  ``info`` holds the settings.

    Raises
    ------
    InvalidEndpointError
        Start or goal off the map or inside an obstacle.
    ParameterError
        A bad ``moves``, ``heuristic``, ``weight`` or ``six``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.planners.grid_search import astar
    >>> occ = np.zeros((5, 5), dtype=bool); occ[1:4, 2] = True
    >>> res = astar(occ, (2, 0), (2, 4))        # round the wall, no corner cutting: 4 + 2 sqrt 2
    >>> res.reached, round(res.length, 3), len(res.cells)
    (True, 6.828, 7)
    >>> round(astar(occ, (2, 0), (2, 4), corner_cutting=True).length, 3)
    5.657
    >>> astar(occ, (2, 0), (2, 4), moves=4).length
    8.0
    """
    warm_up("grid search")
    t0 = time.perf_counter()
    grid = _as_grid(grid)
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    hname = HEURISTIC_ALIASES.get(str(heuristic).lower(), str(heuristic).lower())
    if hname not in HEURISTICS:
        raise ParameterError(f"unknown heuristic {heuristic!r}; choose from {sorted(HEURISTICS)}")
    weight = float(weight)
    if not math.isfinite(weight) or weight < 0:
        raise ParameterError(f"heuristic weight must be a finite number >= 0, got {weight!r}")
    turn_mask = 0xFF
    n_head = 1
    if allowed_turns is not None:
        dir_mask = 0xFF
        turn_mask = _turn_mask(allowed_turns)
        n_head = 9
    elif moves == 8:
        dir_mask = 0xFF
    elif moves == 4:
        dir_mask = _mask((0, 2, 4, 6))
    elif moves == 6:
        if six == "steer":
            dir_mask = 0xFF
            turn_mask = _turn_mask((0, 45, -45, 90, -90, 180))
            n_head = 9
        elif six == "hex":
            dir_mask = _mask((0, 2, 3, 4, 6, 7))
        else:
            raise ParameterError(f"six must be one of {SIX_MODES}, got {six!r}")
    else:
        raise ParameterError(f"moves must be 4, 6 or 8, got {moves!r}")
    bias = _cell_array(f_bias, grid.shape, "f_bias")
    cost = _cell_array(cell_cost, grid.shape, "cell_cost")
    if cost.size and (cost < 0).any():
        raise ParameterError("cell_cost must be >= 0 everywhere")
    head0 = 8 if (n_head == 1 or start_heading is None) else heading_index(start_heading)
    ws, goal_state, expanded = _search(grid, start, goal, move_masks(grid, corner_cutting), n_head, head0, dir_mask,
                                       turn_mask, HEURISTICS[hname], weight + TIE, bias, cost, False)
    w, g_idx = grid.width, goal[0] * grid.width + goal[1]
    info = {"moves": 8 if allowed_turns is not None else moves, "heuristic": hname, "weight": weight,
            "corner_cutting": bool(corner_cutting)}
    if n_head > 1:
        info["six"] = six if allowed_turns is None else "custom"
    arrays = {}
    if record_searched:
        # Closed states: stamped by this query and no longer in the heap (the goal is popped, not expanded).
        closed = np.flatnonzero(ws.stamp == -ws.cur)
        cells_closed = np.unique(closed // n_head)
        if goal_state >= 0:
            cells_closed = cells_closed[cells_closed != g_idx]
        arrays["searched"] = _unflatten(cells_closed, w)
    if goal_state < 0:
        return PlanResult(name, False, "no_path", expanded=int(expanded),
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)
    cells = _unflatten(trace(ws.parent, goal_state, n_head), w)
    points = grid.cell_to_world(cells)
    # g is the path's step sum unless cell costs were added to it
    length = (cells_length(cells) if cost.size else float(ws.g[goal_state])) * grid.resolution
    return PlanResult(name, True, "reached", cells=cells, points=points, length=length,
                      expanded=int(expanded), time_ms=(time.perf_counter() - t0) * 1e3, info=info,
                      arrays=arrays)


def jps(grid, start, goal, *, record_searched=False, name="jps") -> PlanResult:
    """Shortest eight-direction path by jump point search (no corner cutting).

    Jump point search (D. Harabor and A. Grastien, AAAI 2011; the
    no-corner-cutting variant of their 2014 paper) finds the same shortest
    length as :func:`astar` with ``moves=8``, the octile heuristic and
    ``corner_cutting=False``, but expands only "jump points": cells where an
    optimal path may turn.  It is usually many times faster on open maps.
    The returned path is filled in cell by cell; ``expanded`` counts jump
    points, so it is not comparable with A*'s count.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.planners.grid_search import astar, jps
    >>> occ = np.zeros((30, 30), dtype=bool); occ[5:25, 15] = True
    >>> a, j = astar(occ, (15, 2), (15, 28)), jps(occ, (15, 2), (15, 28))
    >>> round(a.length, 6) == round(j.length, 6), j.expanded < a.expanded
    (True, True)
    """
    warm_up("grid search")
    t0 = time.perf_counter()
    grid = _as_grid(grid)
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    ws, goal_state, expanded = _search(grid, start, goal, move_masks(grid, False), 1, 8, 0xFF, 0xFF,
                                       HEURISTICS["octile"], 1.0 + TIE, EMPTY, EMPTY, True)
    w, g_idx = grid.width, goal[0] * grid.width + goal[1]
    info = {"moves": 8, "heuristic": "octile", "weight": 1.0, "corner_cutting": False, "method": "jps"}
    arrays = {}
    if record_searched:
        closed = np.flatnonzero(ws.stamp == -ws.cur)
        arrays["searched"] = _unflatten(closed[closed != g_idx], w)
    if goal_state < 0:
        return PlanResult(name, False, "no_path", expanded=int(expanded),
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)
    jumps = _unflatten(trace(ws.parent, goal_state, 1), w)
    cells = _fill_rays(jumps)
    return PlanResult(name, True, "reached", cells=cells, points=grid.cell_to_world(cells),
                      length=float(ws.g[goal_state]) * grid.resolution, expanded=int(expanded),
                      time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)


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
    grid = _as_grid(grid)
    cells = np.asarray(result.cells, dtype=np.int64)
    s, g = (np.asarray(p, dtype=float).reshape(2) for p in (start_xy, goal_xy))
    for p, cell, what in ((s, cells[0], "start"), (g, cells[-1], "goal")):
        if tuple(grid.world_to_cell(p)) != tuple(int(v) for v in cell):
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
    same = np.all(steps == steps[0], axis=1)
    k = int(np.argmin(same)) if not same.all() else len(steps)  # cells[k] ends the first run
    dr, dc = (int(v) for v in steps[0])
    if max(abs(dr), abs(dc)) == 1 and (not (dr and dc) or all(
            grid.is_free((int(r) + dr, int(c))) and grid.is_free((int(r), int(c) + dc)) for r, c in cells[:k])):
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


def _search(grid, start, goal, moves_ok, n_head, head0, dir_mask, turn_mask, hcode, weight, bias, cost, jump):
    """Run the compiled search in this thread's workspace, growing its heap when full; (workspace, goal state, expanded)."""
    w = grid.width
    ws = workspace(grid.height * w * n_head)
    s_idx, g_idx = start[0] * w + start[1], goal[0] * w + goal[1]
    cur = ws.next_stamp()
    size = expanded = 0
    while True:
        goal_state, expanded, size = astar_kernel(
            moves_ok, w, s_idx, g_idx, n_head, head0, dir_mask, turn_mask, hcode, weight, bias, cost, jump,
            ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state, cur, size, expanded)
        if goal_state != -2:  # -2: the heap is full; grow it and resume where the search stopped
            return ws, goal_state, expanded
        ws.grow_heap()


def _fill_rays(points: np.ndarray) -> np.ndarray:
    """Cells of a path given by its turning cells, each leg straight or diagonal."""
    if len(points) < 2:
        return points.astype(np.int64)
    legs = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        n = int(np.abs(b - a).max())
        legs.append(a + np.arange(1, n + 1)[:, None] * np.sign(b - a))
    return np.vstack(legs).astype(np.int64)


@register_warmup("grid search")
def _warm_kernels():
    """Load (or compile) the A* and JPS kernels, so no query's time includes the JIT."""
    moves_ok = move_masks(GridMap(np.zeros((1, 2), dtype=bool)), False)
    ws = Workspace(2)
    for jump_points in (False, True):
        gs, _, _ = astar_kernel(moves_ok, 2, 0, 1, 1, 8, 0xFF, 0xFF, 3, 1.0, EMPTY, EMPTY, jump_points,
                                 ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state,
                                 ws.next_stamp(), 0, 0)
    trace(ws.parent, gs, 1)


def move_masks(grid: GridMap, corner_cutting: bool = False) -> np.ndarray:
    """Per cell, a bit mask of the legal moves (bit ``d`` for ``DIRECTIONS[d]``), flattened.

    A move is legal when it stays on the map and enters a free cell, and, for
    a diagonal without ``corner_cutting``, when both orthogonal cells beside
    it are free.  Computed once per map and kept on it (the map is read-only).
    """
    def build():
        occ = grid.occupancy
        h, w = occ.shape
        free = np.pad(~occ, 1, constant_values=False)

        def shifted(dr, dc):
            return free[1 + dr:h + 1 + dr, 1 + dc:w + 1 + dc]

        m = np.zeros((h, w), dtype=np.uint8)
        for d, (dr, dc) in enumerate(DIRECTIONS):
            ok = shifted(dr, dc)
            if dr and dc and not corner_cutting:
                ok = ok & shifted(dr, 0) & shifted(0, dc)
            m |= ok.astype(np.uint8) << d
        m[occ] = 0
        masks = m.ravel()
        masks.setflags(write=False)
        return masks

    return grid.cached(("move_masks", bool(corner_cutting)), build)


def _unflatten(flat: np.ndarray, width: int) -> np.ndarray:
    """Flat cell indices to an ``(N, 2)`` array of ``(row, col)``."""
    cells = np.empty((len(flat), 2), dtype=np.int64)
    cells[:, 0] = flat // width
    cells[:, 1] = flat - cells[:, 0] * width
    return cells


def _cell_array(a, shape, what):
    if a is None:
        return np.empty(0, dtype=np.float64)
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape != shape:
        raise ParameterError(f"{what} must have the map's shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ParameterError(f"{what} must be finite everywhere")
    return np.ascontiguousarray(arr).ravel()
