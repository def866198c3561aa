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
import threading
import time

import numba as nb
import numpy as np

from .exceptions import ParameterError
from .maps import GridMap
from .result import PlanResult

__all__ = ["astar", "jps", "HEURISTICS", "DIRECTIONS", "SIX_MODES", "turning_points"]

#: The eight moves ``(drow, dcol)`` counter-clockwise from east; index = heading.
DIRECTIONS = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)], dtype=np.int64)

#: Heuristic names and the codes the kernel uses.
HEURISTICS = {"zero": 0, "manhattan": 1, "euclidean": 2, "octile": 3, "chebyshev": 4}
_HEURISTIC_ALIASES = {"dijkstra": "zero", "none": "zero", "euclid": "euclidean", "diagonal": "octile"}

SIX_MODES = ("steer", "hex")
_SQRT2 = math.sqrt(2.0)
_EMPTY = np.empty(0, dtype=np.float64)


# ---------------------------------------------------------------------------
# Compiled kernel
# ---------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _heuristic(code, r, c, gr, gc):
    dr = abs(r - gr)
    dc = abs(c - gc)
    if code == 3:  # octile first: the default
        lo = min(dr, dc)
        return float(max(dr, dc) - lo) + 1.4142135623730951 * lo
    if code == 0:
        return 0.0
    if code == 1:
        return float(dr + dc)
    if code == 2:
        return math.sqrt(float(dr * dr + dc * dc))
    return float(max(dr, dc))


#: Heuristic inflation that breaks the many ties of grid costs towards the goal.  With a
#: consistent heuristic the path is within a factor (1 + 1e-9) of the optimum (weighted A*).
_TIE = 1e-9

_STEP = np.array([math.sqrt(2.0) if dr and dc else 1.0 for dr, dc in DIRECTIONS])
DIR_R = DIRECTIONS[:, 0].copy()
DIR_C = DIRECTIONS[:, 1].copy()
# For each 8-bit move mask, its set bits in order: the expansion loop visits legal moves only.
_BIT_COUNT = np.array([bin(m).count("1") for m in range(256)], dtype=np.int64)
_BIT_LIST = np.array([[d for d in range(8) if m >> d & 1] + [0] * (8 - bin(m).count("1")) for m in range(256)],
                     dtype=np.int64)


@nb.njit(cache=True, error_model="numpy")
def _jump_straight(moves_ok, off, cell, d, goal):
    """Walk straight in direction ``d`` from ``cell``; the first jump point, or -1.

    A cell is a jump point when it is the goal or has a forced neighbour: a
    side cell that is free here but blocked beside the previous cell, so the
    corner rule kept the diagonal from reaching it more cheaply.
    """
    left = (d + 2) & 7
    right = (d + 6) & 7
    while (moves_ok[cell] >> d) & 1:
        back = cell
        cell += off[d]
        if cell == goal:
            return cell
        m = moves_ok[cell]
        mb = moves_ok[back]
        if ((m >> left) & 1 and not (mb >> left) & 1) or ((m >> right) & 1 and not (mb >> right) & 1):
            return cell
    return -1


@nb.njit(cache=True, error_model="numpy")
def _jump(moves_ok, off, cell, d, goal):
    """The first jump point from ``cell`` in direction ``d`` (straight or diagonal), or -1."""
    if d & 1 == 0:
        return _jump_straight(moves_ok, off, cell, d, goal)
    a = (d + 7) & 7
    b = (d + 1) & 7
    while (moves_ok[cell] >> d) & 1:
        cell += off[d]
        if cell == goal:
            return cell
        # a diagonal step stops where one of its straight components finds something
        if _jump_straight(moves_ok, off, cell, a, goal) >= 0 or _jump_straight(moves_ok, off, cell, b, goal) >= 0:
            return cell
    return -1


@nb.njit(cache=True, error_model="numpy")
def _jps_directions(moves_ok, off, cell, d_in):
    """Directions jump point search keeps at ``cell`` after arriving in direction ``d_in``."""
    if d_in & 1:  # diagonal arrival: the diagonal and its two straight components
        return (1 << d_in) | (1 << ((d_in + 1) & 7)) | (1 << ((d_in + 7) & 7))
    keep = 1 << d_in  # straight arrival: straight on, and each forced side with its diagonal
    m = moves_ok[cell]
    mb = moves_ok[cell - off[d_in]]
    left = (d_in + 2) & 7
    right = (d_in + 6) & 7
    if (m >> left) & 1 and not (mb >> left) & 1:
        keep |= (1 << left) | (1 << ((d_in + 1) & 7))
    if (m >> right) & 1 and not (mb >> right) & 1:
        keep |= (1 << right) | (1 << ((d_in + 7) & 7))
    return keep


@nb.njit(cache=True, error_model="numpy")
def _astar_kernel(moves_ok, width, start, goal, n_head, start_heading, dir_mask, turn_mask,
                  hcode, h_weight, f_bias, cell_cost, jump_points, g, parent, stamp, came,
                  heap_key, heap_state, cur, size, expanded):
    """A* over states ``cell * n_head + heading`` (``n_head`` 1: cells only; 9: with heading).

    ``moves_ok[cell]`` has bit ``d`` set where move ``d`` (``DIRECTIONS``) from
    the cell is legal (on the map, free, corner rule applied), so the loop
    makes no bounds or obstacle test.  Heading 8 is "no previous move".
    ``stamp[s] == cur`` marks an open state (``g``, ``parent`` valid),
    ``-cur`` a closed one.  The heap is lazy: a state improved while open is
    pushed again and its stale entry skipped when popped.  Returns
    ``(goal_state, expanded, heap_size)``: ``goal_state`` is -1 when the open
    list runs dry, -2 when the heap is full (grow it and call again with the
    returned size and count to resume).  The heap is 4-ary (fewer levels than
    a binary heap, for the same comparisons).

    With ``jump_points`` the successors of a cell are not its neighbours but
    the jump points found along the directions that survive pruning (jump
    point search, Harabor and Grastien): straight on, plus each forced side
    and its diagonal, after a straight arrival; the diagonal and its two
    components after a diagonal one.  ``came[cell]`` keeps the arrival
    direction; ``n_head`` must be 1 and the heuristic octile.
    """
    off = DIR_R * width + DIR_C
    gr = goal // width
    gc = goal - gr * width
    inv_width = 1.0 / width
    use_bias = f_bias.shape[0] > 0
    use_cost = cell_cost.shape[0] > 0
    if size == 0:  # a new search; otherwise resume one whose heap was grown
        s0 = start * n_head + start_heading if n_head > 1 else start
        stamp[s0] = cur
        g[s0] = 0.0
        parent[s0] = -1
        came[s0] = 8
        sr = start // width
        heap_key[0] = h_weight * _heuristic(hcode, sr, start - sr * width, gr, gc)
        heap_state[0] = s0
        size = 1
    while size > 0:
        if size + 8 > heap_key.shape[0]:  # an expansion pushes at most 8 entries
            return -2, expanded, size
        # pop the 4-ary heap, written out: as a function call it costs a quarter of the run time
        s = heap_state[0]
        size -= 1
        if size > 0:  # move the last entry down from the root
            key = heap_key[size]
            st = heap_state[size]
            i = 0
            while True:
                child = 4 * i + 1
                if child >= size:
                    break
                best = child
                bk = heap_key[child]
                last = min(child + 4, size)
                for j in range(child + 1, last):
                    if heap_key[j] < bk:
                        bk = heap_key[j]
                        best = j
                if bk < key:
                    heap_key[i] = bk
                    heap_state[i] = heap_state[best]
                    i = best
                else:
                    break
            heap_key[i] = key
            heap_state[i] = st
        if stamp[s] != cur:  # a stale entry of a state already closed
            continue
        stamp[s] = -cur
        if n_head == 1:
            cell = s
            head = 8
        else:
            cell = s // n_head
            head = s - cell * n_head
        if cell == goal:
            return s, expanded, size
        expanded += 1
        m = moves_ok[cell] & dir_mask
        if head < 8:  # heading-relative rule: rotate the allowed turns onto this heading
            m &= ((turn_mask << head) | (turn_mask >> (8 - head))) & 0xFF
        if jump_points and came[cell] < 8:
            m &= _jps_directions(moves_ok, off, cell, came[cell])
        if m == 0:
            continue
        r = int((cell + 0.5) * inv_width)  # exact, and cheaper than an integer division
        c = cell - r * width
        gs = g[s]
        for k in range(_BIT_COUNT[m]):
            d = _BIT_LIST[m, k]
            if jump_points:
                ncell = _jump(moves_ok, off, cell, d, goal)
                if ncell < 0:
                    continue
                n_steps = (ncell - cell) // off[d]
                nr = r + n_steps * DIR_R[d]
                nc = c + n_steps * DIR_C[d]
                step = n_steps * _STEP[d]
            else:
                nr = r + DIR_R[d]
                nc = c + DIR_C[d]
                ncell = nr * width + nc
                step = _STEP[d]
            ns = ncell if n_head == 1 else ncell * n_head + d
            if stamp[ns] == -cur:
                continue
            if use_cost:
                step *= 1.0 + cell_cost[ncell]
            ng = gs + step
            if stamp[ns] == cur and ng >= g[ns]:
                continue
            stamp[ns] = cur
            g[ns] = ng
            parent[ns] = s
            if jump_points:
                came[ns] = d
            key = ng + h_weight * _heuristic(hcode, nr, nc, gr, gc)
            if use_bias:
                key += f_bias[ncell]
            i = size  # push: sift the new entry up
            size += 1
            while i > 0:
                p = (i - 1) >> 2
                if key < heap_key[p]:
                    heap_key[i] = heap_key[p]
                    heap_state[i] = heap_state[p]
                    i = p
                else:
                    break
            heap_key[i] = key
            heap_state[i] = ns
    return -1, expanded, size


@nb.njit(cache=True)
def _trace(parent, goal_state, n_head):
    n = 0
    s = goal_state
    while s >= 0:
        n += 1
        s = parent[s]
    cells = np.empty(n, dtype=np.int64)
    s = goal_state
    for i in range(n - 1, -1, -1):
        cells[i] = s // n_head
        s = parent[s]
    return cells


class _Workspace:
    """Per-thread search arrays for one state count, reused across queries."""

    def __init__(self, n_states):
        if n_states >= 2**31:
            raise ParameterError(f"the search would have {n_states} states; at most 2**31 - 1 are supported")
        self.g = np.empty(n_states, dtype=np.float64)
        self.parent = np.empty(n_states, dtype=np.int32)
        self.stamp = np.zeros(n_states, dtype=np.int32)
        self.came = np.empty(n_states, dtype=np.int8)  # arrival direction (jump point search)
        cap = min(n_states, 1 << 14) + 16
        self.heap_key = np.empty(cap, dtype=np.float64)
        self.heap_state = np.empty(cap, dtype=np.int32)
        self.cur = 0

    def grow_heap(self):
        self.heap_key = np.concatenate((self.heap_key, np.empty_like(self.heap_key)))
        self.heap_state = np.concatenate((self.heap_state, np.empty_like(self.heap_state)))

    def next_stamp(self):
        self.cur += 1
        if self.cur >= 2**31 - 1:
            self.stamp[:] = 0
            self.cur = 1
        return self.cur


_local = threading.local()


def _workspace(n_states) -> _Workspace:
    cache = getattr(_local, "ws", None)
    if cache is None:
        cache = _local.ws = {}
    ws = cache.get(n_states)
    if ws is None:
        if len(cache) >= 4:
            cache.clear()
        ws = cache[n_states] = _Workspace(n_states)
    return ws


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
        (:func:`hybridplan.maps.dilate`) to keep the robot's radius clear.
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
    >>> from hybridplan.search import astar
    >>> occ = np.zeros((5, 5), dtype=bool); occ[1:4, 2] = True
    >>> res = astar(occ, (2, 0), (2, 4))        # round the wall, no corner cutting: 4 + 2 sqrt 2
    >>> res.reached, round(res.length, 3), len(res.cells)
    (True, 6.828, 7)
    >>> round(astar(occ, (2, 0), (2, 4), corner_cutting=True).length, 3)
    5.657
    >>> astar(occ, (2, 0), (2, 4), moves=4).length
    8.0
    """
    _warm_up()
    t0 = time.perf_counter()
    grid = _as_grid(grid)
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    hname = _HEURISTIC_ALIASES.get(str(heuristic).lower(), str(heuristic).lower())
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
    h, w = grid.shape
    bias = _cell_array(f_bias, grid.shape, "f_bias")
    cost = _cell_array(cell_cost, grid.shape, "cell_cost")
    if cost.size and (cost < 0).any():
        raise ParameterError("cell_cost must be >= 0 everywhere")
    head0 = 8 if (n_head == 1 or start_heading is None) else heading_index(start_heading)
    moves_ok = move_masks(grid, corner_cutting)
    ws = _workspace(h * w * n_head)
    s_idx = start[0] * w + start[1]
    g_idx = goal[0] * w + goal[1]
    cur = ws.next_stamp()
    size = expanded = 0
    while True:
        goal_state, expanded, size = _astar_kernel(
            moves_ok, w, s_idx, g_idx, n_head, head0, dir_mask, turn_mask,
            HEURISTICS[hname], weight + _TIE, bias, cost, False,
            ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state, cur, size, expanded,
        )
        if goal_state != -2:
            break
        ws.grow_heap()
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
    cells = _unflatten(_trace(ws.parent, goal_state, n_head), w)
    points = grid.cell_to_world(cells)
    # g is the path's step sum unless cell costs were added to it
    length = (_cells_length(cells) if cost.size else float(ws.g[goal_state])) * grid.resolution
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
    >>> from hybridplan.search import astar, jps
    >>> occ = np.zeros((30, 30), dtype=bool); occ[5:25, 15] = True
    >>> a, j = astar(occ, (15, 2), (15, 28)), jps(occ, (15, 2), (15, 28))
    >>> round(a.length, 6) == round(j.length, 6), j.expanded < a.expanded
    (True, True)
    """
    _warm_up()
    t0 = time.perf_counter()
    grid = _as_grid(grid)
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    h, w = grid.shape
    moves_ok = move_masks(grid, False)
    ws = _workspace(h * w)
    s_idx = start[0] * w + start[1]
    g_idx = goal[0] * w + goal[1]
    cur = ws.next_stamp()
    size = expanded = 0
    while True:
        goal_state, expanded, size = _astar_kernel(
            moves_ok, w, s_idx, g_idx, 1, 8, 0xFF, 0xFF, HEURISTICS["octile"], 1.0 + _TIE, _EMPTY, _EMPTY, True,
            ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state, cur, size, expanded)
        if goal_state != -2:
            break
        ws.grow_heap()
    info = {"moves": 8, "heuristic": "octile", "weight": 1.0, "corner_cutting": False, "method": "jps"}
    arrays = {}
    if record_searched:
        closed = np.flatnonzero(ws.stamp == -cur)
        arrays["searched"] = _unflatten(closed[closed != g_idx], w)
    if goal_state < 0:
        return PlanResult(name, False, "no_path", expanded=int(expanded),
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)
    jumps = _unflatten(_trace(ws.parent, goal_state, 1), w)
    cells = _fill_rays(jumps)
    return PlanResult(name, True, "reached", cells=cells, points=grid.cell_to_world(cells),
                      length=float(ws.g[goal_state]) * grid.resolution, expanded=int(expanded),
                      time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)


def _fill_rays(points: np.ndarray) -> np.ndarray:
    """Cells of a path given by its turning cells, each leg straight or diagonal."""
    if len(points) < 2:
        return points.astype(np.int64)
    legs = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        n = int(np.abs(b - a).max())
        legs.append(a + np.arange(1, n + 1)[:, None] * np.sign(b - a))
    return np.vstack(legs).astype(np.int64)


_WARM = False


def _warm_up():
    """Load (or compile) the kernels once, so no query's time includes the JIT."""
    global _WARM
    if _WARM:
        return
    _WARM = True
    moves_ok = move_masks(GridMap(np.zeros((1, 2), dtype=bool)), False)
    ws = _Workspace(2)
    for jump_points in (False, True):
        gs, _, _ = _astar_kernel(moves_ok, 2, 0, 1, 1, 8, 0xFF, 0xFF, 3, 1.0, _EMPTY, _EMPTY, jump_points,
                                 ws.g, ws.parent, ws.stamp, ws.came, ws.heap_key, ws.heap_state,
                                 ws.next_stamp(), 0, 0)
    _trace(ws.parent, gs, 1)


def move_masks(grid: GridMap, corner_cutting: bool = False) -> np.ndarray:
    """Per cell, a bit mask of the legal moves (bit ``d`` for ``DIRECTIONS[d]``), flattened.

    A move is legal when it stays on the map and enters a free cell, and, for
    a diagonal without ``corner_cutting``, when both orthogonal cells beside
    it are free.  Computed once per map and kept on it (the map is read-only).
    """
    key = ("move_masks", bool(corner_cutting))
    masks = grid._cache.get(key)
    if masks is None:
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
        grid._cache[key] = masks
    return masks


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


def _cells_length(cells: np.ndarray) -> float:
    """Length in cells of a path of 8-neighbour steps (1 or sqrt 2 each)."""
    if len(cells) < 2:
        return 0.0
    d = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    return float((d == 1).sum() + _SQRT2 * (d == 2).sum())


def turning_points(cells) -> int:
    """Number of interior path cells where the move direction changes (paper 001's inflection points)."""
    c = np.asarray(cells)
    if len(c) < 3:
        return 0
    d = np.diff(c, axis=0)
    return int(np.any(d[1:] != d[:-1], axis=1).sum())
