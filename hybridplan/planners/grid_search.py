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

from ..exceptions import ParameterError
from ..world.grid import GridMap
from ..paths import cells_length
from .result import PlanResult
from .warmup import register_warmup, warm_up
from .grid_endpoints import exact_endpoints  # noqa: F401  (re-exported: the grid planners' post-step)
from .grid_auto import auto_choice, auto_method, use_searches  # noqa: F401  (auto_method re-exported)
from ..checks import choice
from ._search_kernel import (DIRECTIONS, EXPANDED, HEURISTICS, SIX_MODES, EMPTY, HEURISTIC_ALIASES, TIE,
                             astar_kernel, bucket_astar_kernel, trace, trace_jumps, trace_tags)
from ._search_workspace import Workspace, workspace
from ..text import excerpt

#: What ``astar(method=...)`` runs, and which open list A* uses (``open_list=...``).
METHODS = ("astar", "jps", "auto")
OPEN_LISTS = ("auto", "buckets", "heap")

__all__ = ["astar", "jps", "auto_method", "exact_endpoints", "HEURISTICS", "DIRECTIONS", "SIX_MODES", "move_masks",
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
            raise ParameterError(f"allowed turns must be multiples of 45 degrees, got {excerpt(deg)}")
        m |= 1 << (int(round(q)) % 8)
    if not m & 1:
        raise ParameterError("allowed_turns must include 0 (going straight on)")
    return m


#: The error of ``method="jps"`` on a search it does not answer.
JPS_NEEDS = ("method='jps' needs the plain search: moves=8, the octile heuristic, weight 1, no corner cutting, "
             "turn rule, f_bias or cell_cost")


def plain_search(moves, hname, weight, corner_cutting, allowed_turns=None, f_bias=None, cell_cost=None) -> bool:
    """Whether the settings are the plain search, the one jump point search answers too: eight moves, the octile
    heuristic, weight 1, no corner cutting, turn rule, ``f_bias`` or ``cell_cost``."""
    return (moves == 8 and allowed_turns is None and hname == "octile" and weight == 1 and not corner_cutting
            and f_bias is None and cell_cost is None)


def heuristic_name(heuristic) -> str:
    """The heuristic's name in :data:`HEURISTICS` (aliases resolved), or :class:`ParameterError`."""
    hname = HEURISTIC_ALIASES.get(str(heuristic).lower(), str(heuristic).lower())
    if hname not in HEURISTICS:
        raise ParameterError(f"unknown heuristic {heuristic!r}; choose from {sorted(HEURISTICS)}")
    return hname


def checked_weight(weight) -> float:
    """The heuristic weight gamma as a float, or :class:`ParameterError` unless finite and ``>= 0``."""
    weight = float(weight)
    if not math.isfinite(weight) or weight < 0:
        raise ParameterError(f"heuristic weight must be a finite number >= 0, got {excerpt(weight)}")
    return weight


def neighbourhood(moves, six="steer", allowed_turns=None) -> tuple[int, int, int]:
    """``(direction mask, turn mask, headings per cell)`` of :func:`astar`'s ``moves``, ``six`` and ``allowed_turns``.

    Examples
    --------
    >>> from hybridplan.planners.grid_search import neighbourhood
    >>> neighbourhood(4), neighbourhood(8), neighbourhood(6, "steer")[2]
    ((85, 255, 1), (255, 255, 1), 9)
    """
    if allowed_turns is not None:
        return 0xFF, _turn_mask(allowed_turns), 9
    if moves == 8:
        return 0xFF, 0xFF, 1
    if moves == 4:
        return _mask((0, 2, 4, 6)), 0xFF, 1
    if moves == 6:
        if six == "steer":
            return 0xFF, _turn_mask((0, 45, -45, 90, -90, 180)), 9
        if six == "hex":
            return _mask((0, 2, 3, 4, 6, 7)), 0xFF, 1
        raise ParameterError(f"six must be one of {SIX_MODES}, got {excerpt(six)}")
    raise ParameterError(f"moves must be 4, 6 or 8, got {excerpt(moves)}")


def uses_buckets(open_list, hname, weight, dir_mask, n_head, extra_costs=False) -> bool:
    """Whether A* runs on the bucketed open list: ``open_list`` checked against what the settings allow
    (a consistent ``weight * h``, one state per cell, no ``f_bias`` or ``cell_cost``: ``extra_costs``)."""
    open_list = choice(open_list, OPEN_LISTS, "open_list")
    apply = (n_head == 1 and weight <= 1.0 and not extra_costs
             and (hname != "manhattan" or dir_mask == _mask((0, 2, 4, 6))))
    if open_list == "buckets" and not apply:
        raise ParameterError("open_list='buckets' needs a consistent weight * h: weight <= 1, no heading rule "
                             "(moves 6 'steer', allowed_turns), no f_bias or cell_cost, no Manhattan with diagonals")
    return apply and open_list != "heap"


def heading_index(heading: float) -> int:
    """The move direction (0..7, counter-clockwise from +x) nearest a heading in radians."""
    return int(round(float(heading) / (math.pi / 4))) % 8


def astar(grid, start, goal, *, moves=8, heuristic="octile", weight=1.0, corner_cutting=False,
          six="steer", allowed_turns=None, start_heading=None, f_bias=None, cell_cost=None,
          method="astar", open_list="auto", record_searched=False, name="astar") -> PlanResult:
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
    method : {"astar", "jps", "auto"}
        ``"jps"`` answers by :func:`jps` (same shortest length, fewer
        expansions on open maps); ``"auto"`` picks A* or JPS by the map
        (:func:`auto_method`).  Both need the plain search: eight moves, no
        corner cutting, the octile heuristic, weight 1, no turn rule, bias
        or cost; ``"auto"`` falls back to A* otherwise.  ``info["method"]``
        says which ran.
    open_list : {"auto", "buckets", "heap"}
        ``"buckets"``: the bucketed open list
        (:func:`~hybridplan.planners._search_kernel.bucket_astar_kernel`),
        two to three times faster than the binary-heap-like ``"heap"`` and
        as exact, but it needs a consistent ``weight * h``: ``weight <= 1``,
        one state per cell (no heading rule), no ``f_bias`` or ``cell_cost``
        and not Manhattan with diagonal moves.  ``"auto"`` (default) takes
        buckets where they apply.  The two may return different paths of the
        same length, and count expansions slightly differently (buckets
        count a reopened cell again).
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
    t0 = time.perf_counter()
    grid = _as_grid(grid)
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    # the common names looked up directly: what auto adds to a short JPS query is these lines
    hname = heuristic if type(heuristic) is str and heuristic in HEURISTICS else heuristic_name(heuristic)
    if type(method) is not str or method not in METHODS:
        method = choice(method, METHODS, "method")
    # the search JPS answers too (decided before the other arguments are read: JPS needs none of them)
    plain = plain_search(moves, hname, weight, corner_cutting, allowed_turns, f_bias, cell_cost)
    picked, auto_costs = auto_choice(grid) if method == "auto" and plain else ("astar", None)
    if method == "jps" or picked == "jps":
        if not plain:
            raise ParameterError(JPS_NEEDS)
        res = _jps(grid, start, goal, record_searched, name)
        res.info["method_asked"] = method
        if auto_costs is not None:
            res.info["auto_costs"] = auto_costs
        return res
    if plain:  # the default search: nothing more to read (3 of a short query's 25 us otherwise)
        weight, dir_mask, turn_mask, n_head, bias, cost = 1.0, 0xFF, 0xFF, 1, EMPTY, EMPTY
        use_buckets = open_list == "auto" or uses_buckets(open_list, hname, weight, dir_mask, n_head)
    else:
        weight = checked_weight(weight)
        dir_mask, turn_mask, n_head = neighbourhood(moves, six, allowed_turns)
        bias = _cell_array(f_bias, grid.shape, "f_bias")
        cost = _cell_array(cell_cost, grid.shape, "cell_cost")
        if cost.size and (cost < 0).any():
            raise ParameterError("cell_cost must be >= 0 everywhere")
        use_buckets = uses_buckets(open_list, hname, weight, dir_mask, n_head, bool(bias.size or cost.size))
    # only the kernel this query runs, and not on its clock: a first call's compile is not the query's time
    w0 = time.perf_counter()
    warm_up("grid search" if use_buckets else "grid search heap")
    t0 += time.perf_counter() - w0
    head0 = 8 if (n_head == 1 or start_heading is None) else heading_index(start_heading)
    masks = move_masks(grid, corner_cutting)
    if use_buckets:
        ws, goal_state, expanded = _bucket_search(grid, start, goal, masks, dir_mask, HEURISTICS[hname], weight)
    else:
        ws, goal_state, expanded = _search(grid, start, goal, masks, n_head, head0, dir_mask, turn_mask,
                                           HEURISTICS[hname], weight + TIE, bias, cost, False)
    w, g_idx = grid.width, goal[0] * grid.width + goal[1]
    info = {"moves": 8 if allowed_turns is not None else moves, "heuristic": hname, "weight": weight,
            "corner_cutting": bool(corner_cutting), "method": "astar",
            "open_list": "buckets" if use_buckets else "heap"}
    if auto_costs is not None:
        info["auto_costs"] = auto_costs
    if n_head > 1:
        info["six"] = six if allowed_turns is None else "custom"
    arrays = {}
    if record_searched and use_buckets:
        searched = np.flatnonzero((ws.tag >= ws.base) & ((ws.tag - ws.base) & EXPANDED > 0))
        arrays["searched"] = _unflatten(searched, w)
    elif record_searched:
        # Closed states: stamped by this query and no longer in the heap (the goal is popped, not expanded).
        closed = np.flatnonzero(ws.stamp == -ws.cur)
        cells_closed = np.unique(closed // n_head)
        if goal_state >= 0:
            cells_closed = cells_closed[cells_closed != g_idx]
        arrays["searched"] = _unflatten(cells_closed, w)
    if goal_state < 0:
        return PlanResult(name, False, "no_path", expanded=int(expanded),
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)
    cells = (trace_tags(ws.tag, goal_state, w, ws.base) if use_buckets
             else _unflatten(trace(ws.parent, goal_state, n_head), w))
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
    grid = _as_grid(grid)
    return _jps(grid, grid.check_free(start, "start"), grid.check_free(goal, "goal"), record_searched, name)


def _jps(grid: GridMap, start, goal, record_searched, name) -> PlanResult:
    """:func:`jps` on a checked map and endpoints (``astar(method=...)`` checks them first)."""
    warm_up("grid search heap")
    t0 = time.perf_counter()
    ws, goal_state, expanded = _search(grid, start, goal, move_masks(grid, False), 1, 8, 0xFF, 0xFF,
                                       HEURISTICS["octile"], 1.0 + TIE, EMPTY, EMPTY, True)
    w, g_idx = grid.width, goal[0] * grid.width + goal[1]
    info = {"moves": 8, "heuristic": "octile", "weight": 1.0, "corner_cutting": False, "method": "jps",
            "scanned": int(ws.scanned[0])}
    arrays = {}
    if record_searched:
        closed = np.flatnonzero(ws.stamp == -ws.cur)
        arrays["searched"] = _unflatten(closed[closed != g_idx], w)
    if goal_state < 0:
        return PlanResult(name, False, "no_path", expanded=int(expanded),
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)
    cells = trace_jumps(ws.parent, goal_state, w)
    return PlanResult(name, True, "reached", cells=cells, points=grid.cell_to_world(cells),
                      length=float(ws.g[goal_state]) * grid.resolution, expanded=int(expanded),
                      time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)


def _search(grid, start, goal, moves_ok, n_head, head0, dir_mask, turn_mask, hcode, weight, bias, cost, jump):
    """Run the compiled search in this thread's workspace, growing its heap when full; (workspace, goal state, expanded)."""
    w = grid.width
    ws = workspace(grid.height * w * n_head)
    s_idx, g_idx = start[0] * w + start[1], goal[0] * w + goal[1]
    cur = ws.next_stamp()
    size = expanded = 0
    ws.scanned[0] = 0
    while True:
        goal_state, expanded, size = astar_kernel(
            moves_ok, w, s_idx, g_idx, n_head, head0, dir_mask, turn_mask, hcode, weight, bias, cost, jump,
            ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state, cur, size, expanded, ws.scanned)
        if goal_state != -2:  # -2: the heap is full; grow it and resume where the search stopped
            return ws, goal_state, expanded
        ws.grow_heap()


def _bucket_search(grid, start, goal, moves_ok, dir_mask, hcode, weight):
    """Run the bucketed kernel in this thread's workspace, growing its entry pool when full."""
    w = grid.width
    ws = workspace(grid.height * w)
    s_idx, g_idx = start[0] * w + start[1], goal[0] * w + goal[1]
    while True:
        goal_state, expanded = bucket_astar_kernel(moves_ok, w, s_idx, g_idx, dir_mask, hcode, weight, ws.g,
                                                   ws.tag, ws.e_state, ws.e_g, ws.e_next, ws.head, ws.next_base())
        if goal_state != -2:
            return ws, goal_state, expanded
        ws.grow_pool()  # and search again from the start: rare, the pool only doubles


def _tiny_search():
    return move_masks(GridMap(np.zeros((1, 2), dtype=bool)), False), Workspace(2)


@register_warmup("grid search")
def _warm_kernels():
    """Load (or compile) the kernels of A*'s default, bucketed search, so no query's time includes the JIT."""
    moves_ok, ws = _tiny_search()
    base = ws.next_base()
    gs, _ = bucket_astar_kernel(moves_ok, 2, 0, 1, 0xFF, 3, 1.0, ws.g, ws.tag, ws.e_state, ws.e_g, ws.e_next,
                                ws.head, base)
    trace_tags(ws.tag, gs, 2, base)


@register_warmup("grid search heap")
def _warm_heap_kernels():
    """The same for the heap search: A* with a heading rule, bias, cost or ``open_list="heap"``, and JPS (its
    compile takes twice the bucketed one's, so a process that plans only plain A* never pays it)."""
    moves_ok, ws = _tiny_search()
    for jump_points in (False, True):
        gs, _, _ = astar_kernel(moves_ok, 2, 0, 1, 1, 8, 0xFF, 0xFF, 3, 1.0, EMPTY, EMPTY, jump_points,
                                 ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state,
                                 ws.next_stamp(), 0, 0, ws.scanned)
    trace(ws.parent, gs, 1)
    trace_jumps(ws.parent, gs, 2)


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


# the auto choice compares the work of these two searches: hand them to it
use_searches(astar, jps)
