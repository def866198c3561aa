"""Hybrid A* for a car: search over (x, y, heading) with arcs of the minimum turning radius.

The planner of D. Dolgov, S. Thrun, M. Montemerlo and J. Diebel ("Path
planning for autonomous vehicles in unknown semi-structured environments",
IJRR 29(5), 2010) as Nav2's Smac Hybrid-A* runs it:

* **Lattice.** States are (cell of the planning grid, heading bin); each keeps
  the continuous pose of the cheapest way found into it.  Headings are
  ``start heading + k * 2 pi / heading_bins``, so every node's heading lies
  exactly on a bin.
* **Motion primitives.** Arcs of the vehicle's minimum turning radius ``R``
  left and right, and a straight, forward (and in reverse when the vehicle may
  back up).  An arc turns by ``k`` bins, the smallest ``k`` whose chord is at
  least one cell diagonal; the straight is as long as that chord.  A primitive
  thus always ends in another cell (two points of one cell are less than a
  diagonal apart).  When ``2 R`` is shorter than a diagonal no arc can reach
  that far; the arcs then turn by half a circle.
* **Costs.** A primitive costs its length, times ``reverse_penalty`` when it
  is driven in reverse, times ``non_straight_penalty`` when it is an arc; each
  change between forward and reverse adds ``(change_penalty - 1)`` primitive
  lengths, which is ``change_penalty`` times the length of the primitive the
  change happens on (Nav2's defaults: 2.0, 2.0 and 1.2; here
  ``non_straight_penalty`` defaults to 1, so that the cost is the driven length
  when the car does not reverse).  Every penalty is at least 1, so the cost is
  at least the length and the heuristic below stays a lower bound.
* **Collision.** A curve must lie in free cells of the planning grid
  (obstacles dilated by the robot's radius: the point robot there is the
  footprint disc in the real map).  The check walks along it by arc length:
  where the cell under the walk has a free radius ``d`` of at least an eighth
  of a cell (:func:`free_radius`: no obstacle square and no map edge within
  ``d`` of any point of that cell), the next ``d`` metres of curve are free and
  the walk jumps there, since an arc is never shorter than its chord; closer
  to obstacles it moves an eighth of a cell at a time, and the square of
  half-width a sixteenth of a cell around each sample must be free, which
  covers the curve between samples.  A primitive that starts in a cell whose
  free radius exceeds its length needs no walk at all.
* **Heuristic.** ``max(car, grid)``: ``car`` is the Reeds-Shepp length from the
  node to the goal when the vehicle may reverse, Dubins' otherwise, computed
  per node (no precomputed table; when the 2-D distance already exceeds the
  straight-line distance by more than any car path can, ``2 pi R`` for
  Reeds-Shepp and ``14 pi R / 3`` for Dubins, it is skipped); ``grid`` is the
  distance through the dilated grid from a 16-move Dijkstra search from the
  goal cell (cached per grid and goal cell), divided by its worst free-space
  excess ``sqrt(10 - 4 sqrt 5) = 1.0275`` and less one cell diagonal for the
  positions inside the cells.
* **Analytic expansion.** The start is tried first, then a node every
  ``analytic_every`` expansions; within ``2 analytic_every`` primitive lengths
  of the goal (by the heuristic) the interval shrinks in proportion, down to
  every expansion, and every node in the goal cell is tried.  A try (a shot)
  takes the cheapest Reeds-Shepp (or Dubins) word to the goal under the same
  penalties as the primitives and counts it only if every point of it passes
  the same collision check (the goal itself as a point).  The cheapest shot so
  far, node's cost plus word's, is kept, and it ends the search once it costs
  at most ``shot_tolerance`` times the smallest ``f`` still open (so, in the
  weighted-A* sense, at most ``shot_tolerance * heuristic_weight`` times the
  best path), or once the search has run twice as long as it took to find it
  (and 1,000 expansions more) without beating it.  Nav2 takes the first free
  shot (``shot_tolerance`` very large here), which can be a long way round: a
  shot from the start that skirts an obstacle is free, but not short.
* **Goal.** When no shot is free, a node in the goal cell (and heading bin)
  ends the search; the path then ends within the goal cell and bin, not
  exactly at the goal (``info["goal_error_m"]``, ``info["goal_error_rad"]``).
  Without a goal heading any heading is accepted at the goal: the car
  heuristic becomes the straight-line distance, and the shots aim at the
  bearing to the goal, the node's own heading and the end headings of the
  arc-then-straight paths through the goal from either turning circle (the
  shortest paths to a point far enough away), forwards and, for a car that
  may reverse, backwards.  Without a start heading the car starts facing the
  goal (``info["start_heading"]``).
* **Search order.** ``f = g + w h`` with ``w = heuristic_weight`` (weighted
  A*; default 1.05).  With ``w = 1`` the lattice part is an A* search in the
  usual sense, but the heuristic above is loose on long, winding routes (the
  car's arcs and the penalties are not in it) and the search then expands
  most of the corridor in every heading; a weight just above 1 settles that
  (on PythonRobotics' demo world 100,000 expansions become under 1,000, see
  ``benchmarks/bench_car.py``), and in the weighted A* sense the lattice's cost
  stays within ``w`` times its best.
* **Time.** ``time_budget`` seconds bound the whole call, the 2-D Dijkstra
  search of a new goal included; when they run out the result is
  ``reached=False, outcome="timeout"``.
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict

import numpy as np

from ..checks import number, point, whole
from ..exceptions import ParameterError
from ..world.grid import GridMap
from ._hybrid_astar_kernel import (C_EXPANDED, C_FOUND, C_HEAP, C_NODES, C_TRIES, EXHAUSTED, FOUND_ANALYTIC,
    FULL, F_ARC, F_BIN, F_BOUND, F_CUSP, F_HW, F_SHOT, F_GTH, F_GX, F_GY, F_OX, F_OY, F_PRIM, F_R, F_RES, F_REV, F_STEP,
    F_TH0, GRID16_EXCESS, N_DIR, N_G, N_H, N_PARENT, N_PRIM, N_STATE, RUNNING, DIJKSTRA_DONE, DIJKSTRA_FULL,
    grid_distance_run as dijkstra_run, grid_distance_start as dijkstra_start,
    heuristic as node_heuristic, search as search_chunk)
from ._reeds_shepp import (EMPTY_SEGMENT, LEFT, MAX_SEGMENTS, RIGHT, STRAIGHT, sample_word,
    warm as warm_car_kernels)
from .result import PlanResult
from .warmup import register_warmup, warm_up

__all__ = ["hybrid_astar", "primitive_set", "holonomic_distance", "free_radius", "run_hybrid_astar", "DEFAULTS"]

#: Defaults of the parameters (Nav2's reverse and change penalties).
DEFAULTS = {"heading_bins": 72, "reverse_penalty": 2.0, "change_penalty": 2.0, "non_straight_penalty": 1.0,
            "analytic_every": 10, "heuristic_weight": 1.05, "shot_tolerance": 1.1, "time_budget": 5.0, "step": None}
_LETTER = {LEFT: "L", STRAIGHT: "S", RIGHT: "R"}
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


def holonomic_distance(grid: GridMap, goal_cell, deadline: float = math.inf):
    """Metres from each cell to ``goal_cell`` through free cells over 16 moves (inf where cut off); cached per grid.

    The search runs in slices of cells and stops when ``time.perf_counter()``
    passes ``deadline``; it then returns None and caches nothing.
    """
    key = (int(goal_cell[0]), int(goal_cell[1]))
    store = grid.cached("hybrid-astar holonomic distance", OrderedDict)
    with _LOCK:
        if key in store:
            store.move_to_end(key)
            return store[key]
    occ = grid.occupancy
    d, hk, hs, size = dijkstra_start(occ, key[0], key[1])
    while True:
        state = dijkstra_run(occ, grid.resolution, d, hk, hs, size, 1 << 12)
        if state == DIJKSTRA_DONE:
            break
        if state == DIJKSTRA_FULL:
            hk, hs = np.resize(hk, 2 * len(hk)), np.resize(hs, 2 * len(hs))
        elif time.perf_counter() > deadline:
            return None
    d.setflags(write=False)
    with _LOCK:
        store[key] = d
        while len(store) > _CACHED_GOALS:
            store.popitem(last=False)
    return d


def free_radius(grid: GridMap) -> np.ndarray:
    """Per cell, metres around any point of it that hold no obstacle square and stay on the map; cached per grid.

    The distance from the cell's centre to the nearest obstacle cell's centre
    (one ``scipy.ndimage.distance_transform_edt``, with a ring of obstacle
    cells around the map because the search never leaves it) less a cell
    diagonal: half of it for the point's offset from its centre, half for the
    obstacle square's reach beyond its own.  The collision check jumps along a
    curve by this much.
    """
    def build():
        ring = np.pad(grid.occupancy, 1, constant_values=True)
        from scipy import ndimage  # imported when used: half a second of every start
        d = ndimage.distance_transform_edt(~ring)[1:-1, 1:-1] * grid.resolution
        d = np.maximum(d - grid.resolution * math.sqrt(2.0), 0.0)
        d.setflags(write=False)
        return d

    return grid.cached("hybrid-astar free radius", build)


def _slots(grid: GridMap, bins: int) -> np.ndarray:
    n = grid.height * grid.width * bins
    if n >= 2**31:
        raise ParameterError(f"{grid.height} x {grid.width} cells x {bins} heading bins is {n} states; "
                             f"at most 2**31 - 1 are supported: use fewer heading_bins")
    return grid.cached(("hybrid-astar slots", bins, threading.get_ident()), lambda: np.zeros(n, np.int32))  # zeroed pages cost nothing until touched


def hybrid_astar(grid: GridMap, start, goal, turning_radius: float, *, reverse: bool = True,
                 heading_bins: int = 72, reverse_penalty: float = 2.0, change_penalty: float = 2.0,
                 non_straight_penalty: float = 1.0, analytic_every: int = 10, heuristic_weight: float = 1.05, shot_tolerance: float = 1.1, time_budget: float = 5.0,
                 step: float | None = None, name: str = "hybrid-astar") -> PlanResult:
    """Plan a car's path from ``start`` to ``goal`` (world ``(x, y)`` or ``(x, y, heading)``) on ``grid``.

    Parameters
    ----------
    grid : GridMap
        The planning grid (obstacles dilated by the robot's radius).
    turning_radius : float
        The vehicle's minimum turning radius, metres.
    reverse : bool
        The car may back up (Reeds-Shepp car); otherwise forward only (Dubins car).
    heading_bins : int
        Heading bins of the lattice.
    reverse_penalty, change_penalty, non_straight_penalty : float
        Cost multipliers (>= 1), see the module notes.
    analytic_every : int
        Expansions between analytic-expansion tries (0: never).
    heuristic_weight : float
        ``w`` in ``f = g + w h`` (>= 1; 1 is plain A* over the lattice).
    shot_tolerance : float
        A shot at the goal ends the search once it costs at most this times
        the smallest open ``f`` (>= 1; very large: the first free shot).
    time_budget : float
        Seconds for the whole call.
    step : float, optional
        Spacing of the returned samples along the path (default a quarter cell).

    Returns
    -------
    PlanResult
        ``points``: samples every ``step`` metres driven (cusps included);
        ``arrays["heading"]``, ``arrays["direction"]`` (+1 / -1),
        ``arrays["s"]`` (metres driven); ``length``: metres driven;
        ``expanded``: states expanded; ``info``: ``analytic`` (the path ends
        with an analytic expansion), ``word`` (its segments), ``cusps``,
        ``heading_bins``, ``cost``, ``reverse_length``, ``goal_error_m``,
        ``timed_out`` (the budget ran out; a shot in hand is then returned),
        ``goal_error_rad``, the primitives' angle and lengths.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> grid = GridMap(np.zeros((20, 30), dtype=bool))
    >>> from hybridplan.planners.car_paths import reeds_shepp_length
    >>> res = hybrid_astar(grid, (3, 5, 0.0), (25, 15, 0.0), 3.0)
    >>> res.reached, res.info["analytic"], res.info["word"]   # nothing in the way: the first analytic expansion
    (True, True, 'L+S+R+')
    >>> round(res.length, 9) == round(reeds_shepp_length((3, 5, 0.0), (25, 15, 0.0), 3.0), 9)
    True
    """
    warm_up("hybrid astar")
    t0 = time.perf_counter()
    R = number(turning_radius, "turning_radius", low=0, low_open=True, unit=" of metres")
    B = whole(heading_bins, "heading_bins", low=8, high=720)
    rev_p = number(reverse_penalty, "reverse_penalty", low=1)
    chg_p = number(change_penalty, "change_penalty", low=1)
    arc_p = number(non_straight_penalty, "non_straight_penalty", low=1)
    every = whole(analytic_every, "analytic_every", low=0)
    hw = number(heuristic_weight, "heuristic_weight", low=1)
    shot = number(shot_tolerance, "shot_tolerance", low=1)
    budget = number(time_budget, "time_budget", low=0, low_open=True, unit=" of seconds")
    res_m = grid.resolution
    step = res_m / 4 if step is None else number(step, "step", low=0, low_open=True, unit=" of metres")
    start = point(start, "start")
    goal = point(goal, "goal")
    s_cell = grid.check_free(grid.world_to_cell(start[:2]), "start")
    g_cell = grid.check_free(grid.world_to_cell(goal[:2]), "goal")
    th0 = start[2] if len(start) > 2 and start[2] is not None else math.atan2(goal[1] - start[1], goal[0] - start[0])
    g_th = goal[2] if len(goal) > 2 and goal[2] is not None else None
    ptype, plen, pshift, angle = primitive_set(R, res_m, B, bool(reverse))
    prim = float(np.abs(plen).sum(axis=1).max())
    w = 2 * math.pi / B
    info = {"heading_bins": B, "turning_radius": R, "reverse": bool(reverse), "primitive_angle_deg": math.degrees(angle),
            "primitive_length": prim, "primitive_turns_bins": sorted({abs(int(v)) for v in pshift} - {0}),
            "start_heading": th0,
            "goal_heading": g_th, "reverse_penalty": rev_p, "change_penalty": chg_p,
            "non_straight_penalty": arc_p, "analytic_every": every, "analytic": False, "analytic_tries": 0,
            "timed_out": False}

    d2 = holonomic_distance(grid, g_cell, t0 + budget)
    if d2 is None:
        info["timed_out"] = True
        return PlanResult(name, False, "timeout", expanded=0, time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    if not np.isfinite(d2[s_cell]):
        return PlanResult(name, False, "no_path", expanded=0, time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    hol = np.maximum(d2 / GRID16_EXCESS - math.sqrt(2.0) * res_m, 0.0)
    bound = (2 * math.pi if reverse else 14 * math.pi / 3) * R + 1e-9
    fp = np.zeros(17)
    fp[[F_RES, F_OX, F_OY, F_R, F_BIN, F_TH0, F_REV, F_CUSP, F_ARC, F_PRIM,
        F_STEP, F_GX, F_GY, F_GTH, F_BOUND, F_HW, F_SHOT]] = (
        res_m, grid.origin[0], grid.origin[1], R, w, th0, rev_p, (chg_p - 1.0) * prim, arc_p, prim, res_m / 8,
        goal[0], goal[1], 0.0 if g_th is None else g_th, bound, hw, shot)
    g_bin = 0 if g_th is None else int(round((g_th - th0) / w)) % B
    ip = np.array([B, int(bool(reverse)), int(g_th is not None), g_cell[0], g_cell[1], g_bin, every, len(ptype)],
                  dtype=np.int64)
    occ, clr = grid.occupancy, free_radius(grid)
    slot = _slots(grid, B)
    cap = 1 << 14
    nf, ni = np.empty((cap, 5)), np.empty((cap, 5), dtype=np.int64)
    closed = np.zeros(cap, dtype=np.bool_)
    hf, hn = np.empty(cap), np.empty(cap, dtype=np.int64)
    cnt = np.zeros(7, dtype=np.int64)
    best = np.full(1, np.inf)  # the cost of the cheapest shot at the goal so far
    an_t, an_l = np.zeros(MAX_SEGMENTS, dtype=np.int64), np.zeros(MAX_SEGMENTS)
    # the start node
    s_state = (s_cell[0] * grid.width + s_cell[1]) * B
    nf[0] = (start[0], start[1], th0, 0.0, 0.0)
    nf[0, N_H] = node_heuristic(start[0], start[1], th0, fp, ip, hol, np.zeros((4, 5)), an_t.copy(), an_l.copy())
    ni[0] = (-1, -1, 0, s_state, 0)
    slot[s_state] = 1  # record 0, plus one
    hf[0], hn[0] = nf[0, N_H], 0
    cnt[C_NODES], cnt[C_HEAP] = 1, 1
    status, chunk = RUNNING, 256
    try:
        while True:
            if time.perf_counter() - t0 > budget:
                status = -1
                break
            status = search_chunk(occ, clr, hol, fp, ip, ptype, plen, pshift, nf, ni, closed, hf, hn, slot, cnt, best, an_t,
                               an_l, chunk)
            if status == FULL:
                n = cnt[C_NODES]
                if n + len(ptype) >= len(nf):
                    nf, ni = np.resize(nf, (2 * len(nf), 5)), np.resize(ni, (2 * len(ni), 5))
                    closed = np.resize(closed, 2 * len(closed))
                if cnt[C_HEAP] + len(ptype) >= len(hf):
                    hf, hn = np.resize(hf, 2 * len(hf)), np.resize(hn, 2 * len(hn))
            elif status != RUNNING:
                break
            chunk = min(2 * chunk, 1024)  # a few milliseconds: the budget is overrun by no more
    finally:
        slot[ni[:cnt[C_NODES], N_STATE]] = 0  # leave the shared slot array clean for the next query
    n_nodes = int(cnt[C_NODES])
    info.update(analytic_tries=int(cnt[C_TRIES]), nodes=n_nodes)
    expanded = int(cnt[C_EXPANDED])
    arrays = {"expanded_poses": nf[:n_nodes][closed[:n_nodes], :3].copy()}
    info["timed_out"] = status == -1
    if status == -1 and best[0] < np.inf:  # out of time with a shot in hand: the cheapest one
        status = FOUND_ANALYTIC
    if status == -1:
        return PlanResult(name, False, "timeout", expanded=expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                          info=info, arrays=arrays)
    if status == EXHAUSTED:
        return PlanResult(name, False, "no_path", expanded=expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                          info=info, arrays=arrays)
    return _result(name, start[:2] + (th0,), goal, g_th, status, int(cnt[C_FOUND]), nf, ni, ptype, plen, an_t,
                   an_l, R, step, expanded, t0, info, arrays)


def _result(name, start, goal, g_th, status, found, nf, ni, ptype, plen, an_t, an_l, R, step, expanded, t0, info,
            arrays):
    prims = []
    k = found
    while ni[k, N_PARENT] >= 0:
        prims.append(int(ni[k, N_PRIM]))
        k = int(ni[k, N_PARENT])
    prims.reverse()
    types, lens = [], []
    for p in prims:
        for j in range(2):
            if abs(plen[p, j]) > 0:
                types.append(int(ptype[p, j]))
                lens.append(float(plen[p, j]))
    n_lattice = len(lens)
    analytic = status == FOUND_ANALYTIC
    if analytic:
        word = [(int(t), float(v)) for t, v in zip(an_t, an_l) if abs(v) >= EMPTY_SEGMENT * R]
        types += [t for t, _ in word]
        lens += [v for _, v in word]
        info["word"] = "".join(f"{_LETTER[t]}{'+' if v > 0 else '-'}" for t, v in word)
    t_arr, l_arr = np.array(types, dtype=np.int64), np.array(lens, dtype=np.float64)
    out = sample_word(start[0], start[1], start[2], R, t_arr, l_arr, len(t_arr), step)
    end = out[-1, :3] if len(lens) else np.array(start[:3])
    signs = np.sign(l_arr[np.abs(l_arr) >= EMPTY_SEGMENT * R])
    err_th = 0.0 if g_th is None else abs(math.remainder(float(end[2]) - g_th, 2 * math.pi))
    info.update(analytic=analytic, lattice_primitives=len(prims), cusps=int((np.diff(signs) != 0).sum()),
                reverse_length=float(-l_arr[l_arr < 0].sum()), length_analytic=float(np.abs(l_arr[n_lattice:]).sum()),
                cost=float(nf[found, N_G]) + (0.0 if not analytic else _word_cost(t_arr[n_lattice:],
                                                                                     l_arr[n_lattice:], info,
                                                                                     ni[found, N_DIR])),
                goal_error_m=float(math.hypot(end[0] - goal[0], end[1] - goal[1])), goal_error_rad=err_th,
                segments=[[_LETTER[int(t)], float(v)] for t, v in zip(t_arr, l_arr)])
    heading = np.remainder(out[:, 2] + math.pi, 2 * math.pi) - math.pi
    arrays.update(heading=heading, direction=out[:, 3].astype(np.int8), s=out[:, 4])
    return PlanResult(name, True, "reached", points=out[:, :2].copy(), length=float(np.abs(l_arr).sum()),
                      expanded=expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)


def _word_cost(types, lens, info, last_dir) -> float:
    """The analytic part's cost under the search's penalties (as :func:`._hybrid_astar_kernel.try_analytic`)."""
    cost, last = 0.0, float(last_dir)
    cusp = (info["change_penalty"] - 1.0) * info["primitive_length"]
    for t, v in zip(types, lens):
        d = 1.0 if v > 0 else -1.0
        cost += abs(v) * (info["reverse_penalty"] if d < 0 else 1.0) * (info["non_straight_penalty"] if t != STRAIGHT
                                                                         else 1.0)
        if last != 0.0 and d != last:
            cost += cusp
        last = d
    return cost


def run_hybrid_astar(problem, **params) -> PlanResult:
    """The registry's adapter: the problem's planning grid, poses and vehicle."""
    v = problem.vehicle
    if v is None or not v.min_turning_radius > 0:
        model = "none" if v is None else v.model
        raise ParameterError(f"hybrid-astar plans for a car-like vehicle with a minimum turning radius > 0; the "
                             f"problem's vehicle is {model!r} with min_turning_radius "
                             f"{0 if v is None else v.min_turning_radius:g} (a robot that turns in place: use a grid "
                             f"or sampling planner, or give the scene an ackermann vehicle)")
    return hybrid_astar(problem.grid, problem.start.as_tuple(), problem.goal.as_tuple(), v.min_turning_radius,
                        reverse=v.reverse, **params)


@register_warmup("hybrid astar")
def _warm():
    """Compile (or load) the car-path and search kernels once, on a tiny map."""
    warm_car_kernels()
    grid = GridMap(np.zeros((6, 8), dtype=bool))
    for rev in (True, False):
        hybrid_astar(grid, (1.0, 3.0, 0.0), (7.0, 3.0, math.pi / 2), 1.0, reverse=rev, analytic_every=0,
                     heading_bins=8)
        hybrid_astar(grid, (1.0, 3.0, 0.0), (7.0, 3.0), 1.0, reverse=rev)
