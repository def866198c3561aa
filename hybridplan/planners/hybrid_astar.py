"""Hybrid A* for a car: search over (x, y, heading) with arcs of the minimum turning radius, for the real body.

The planner of D. Dolgov, S. Thrun, M. Montemerlo and J. Diebel ("Path
planning for autonomous vehicles in unknown semi-structured environments",
IJRR 29(5), 2010) as Nav2's Smac Hybrid-A* runs it, with the car's footprint:

* **Lattice.** States are (lattice cell, heading bin); each keeps the
  continuous pose of the cheapest way found into it.  Lattice cells are
  ``lattice_resolution`` metres (by default chosen from the car, see
  :func:`auto_lattice`), independent of the map's cells, which the collision
  checks keep using.  Headings are ``start heading + k * 2 pi /
  heading_bins``, so every node's heading lies exactly on a bin.
* **Motion primitives.** Arcs of the vehicle's minimum turning radius ``R``
  left and right, and a straight, forward (and in reverse when the vehicle may
  back up).  An arc turns by ``k`` bins, the smallest ``k`` whose chord is at
  least one lattice-cell diagonal, or by one bin followed by a straight; the
  straight is as long as that chord.  A primitive thus always ends in another
  lattice cell.  When ``2 R`` is shorter than a diagonal no arc can reach
  that far; the arcs then turn by half a circle.
* **Collision: the car's body.**  Every primitive and every analytic shot is
  walked at poses ``check_step`` apart with the footprint (disc, rectangle or
  polygon about the rear axle) grown by the sweep margin of that step, against
  the real obstacles (:mod:`hybridplan.world.collision`, the model the
  drivability report uses): free at two such poses means free at every pose
  between them, so the returned curve is free everywhere and the report
  agrees.  No dilated map is involved; a car fits wherever its body fits,
  within the margin (a few centimetres: :func:`~hybridplan.world.collision.curve_margin`).
* **Costs.** A primitive costs its length, times ``non_straight_penalty``
  when it is an arc, plus ``cost_penalty`` times the integral along it of
  the **inflation field** (below), all times ``reverse_penalty`` when it is
  driven in reverse; each change between forward and reverse adds
  ``(change_penalty - 1)`` primitive lengths (Nav2's defaults for the three
  penalties: 2.0, 2.0 and 1.2; here ``non_straight_penalty`` defaults to 1, so
  that the cost is the driven length in the open).  Every term is at least
  the length, so the heuristic below stays a lower bound.
* **Clearance.**  The inflation field is Nav2's inflation layer made
  continuous: ``exp(-cost_scaling_factor (d - rho))`` where a cell's centre
  keeps ``d`` metres from the obstacles, 1 closer than ``rho``, 0 more than
  ``inflation_radius`` beyond it.  It is read under the centres of the discs
  of radius ``rho`` that cover the body (:func:`body_discs`), and the largest
  value counts: the part of the body nearest an obstacle sets the cost, not
  the rear axle.  With the default ``cost_penalty`` a metre of path with the
  body at an obstacle costs three metres in the open: paths keep away from
  obstacles where there is room and still pass where there is not.
* **Heuristic.** ``max(car, grid)``: ``car`` is the Reeds-Shepp length from the
  node to the goal when the vehicle may reverse, Dubins' otherwise, computed
  per node; ``grid`` is the distance from a 16-move Dijkstra search from the
  goal through the cells the reference point can use (those whose centre keeps
  at least ``r_in`` less half a cell diagonal), divided by its worst free-space
  excess ``sqrt(10 - 4 sqrt 5) = 1.0275`` and less one cell diagonal.
* **Analytic expansion.** The start is tried first, then a node every
  ``analytic_every`` expansions; within ``2 analytic_every`` primitive lengths
  of the goal (by the heuristic) the interval shrinks in proportion, down to
  every expansion, and every node in the goal's lattice cell is tried.  A shot
  takes the cheapest Reeds-Shepp (or Dubins) word to the goal under the
  penalties, walked like a primitive, its cost the same integral.  The
  cheapest shot so far ends the search once it costs at most
  ``shot_tolerance`` times the smallest ``f`` still open, or once the search
  has run twice as long as it took to find it (and 1,000 expansions more)
  without beating it.
* **Goal.** When no shot is free, a node in the goal's lattice cell (and
  heading bin) ends the search; the path then ends there, not exactly at the
  goal (``info["goal_error_m"]``, ``info["goal_error_rad"]``).  Without a goal
  heading any heading is accepted at the goal and the shots aim at the headings
  of the shortest paths to the point; without a start heading the car starts
  facing the goal (``info["start_heading"]``).
* **Search order.** ``f = g + w h`` with ``w = heuristic_weight`` (weighted
  A*, default 1.5): the cost found is at most ``w`` times the lattice's best.
  The greedier search leaves kinks, which a **shortcut** pass then removes:
  from each node of the found path, single Reeds-Shepp (Dubins) words to
  later nodes at halving distances from the goal are walked like shots, and
  the first free one cheaper than the stretch it replaces is kept
  (``info["shortcuts"]``).  Over the benchmark's scenes this keeps the median
  path as long as an unweighted search's at a fraction of its expansions
  (``benchmarks/bench_car.py``).
* **Padding.** The body is grown by ``footprint_padding`` (5 cm) for the
  search, room for the tracker's error; only where that finds no path does
  the bare body answer.  ``time_budget`` bounds the whole call (``"timeout"``).
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np

from ..checks import number, point, whole
from ..exceptions import InvalidEndpointError, ParameterError
from ..world.collision import CollisionModel, Footprint, curve_margin
from ..world.grid import GridMap
from ..world.vehicle import MIN_LENGTH
from ._car_check_kernel import FINE
from ._holonomic_kernel import GRID16_EXCESS
from ._hybrid_astar_kernel import (C_EXPANDED, C_FOUND, C_HEAP, C_NODES, C_TRIES, EXHAUSTED, FOUND_ANALYTIC, FULL,
                                   F_ARC, F_BIN, F_BOUND, F_CUSP, F_DS, F_GTH, F_GX, F_GY, F_HW, F_MRES, F_OX, F_OY,
                                   F_PEN, F_PRIM, F_R, F_RES, F_REV, F_SHOT, F_TH0, I_B, I_EVERY, I_GBIN, I_GC,
                                   I_GOAL_HEADING, I_GR, I_LH, I_LW, I_NPRIM, I_REOPEN, I_REVERSE, I_START_FINE, N_DIR, N_FLOAT,
                                   N_G, N_H, N_INT, N_PARENT, N_PRIM, N_STATE, RUNNING, heuristic as node_heuristic,
                                   search as search_chunk, shortcut as shortcut_path)
from ._reeds_shepp import (EMPTY_SEGMENT, LEFT, MAX_SEGMENTS, RIGHT, STRAIGHT, advance, sample_word,
                           warm as warm_car_kernels)
from .hybrid_fields import (auto_lattice, body_discs, collision_memo, heuristic_weights, holonomic_distance,
                            inflation_field, primitive_set, zeros_field)
from .result import PlanResult
from .warmup import register_warmup, warm_up

__all__ = ["hybrid_astar", "primitive_set", "holonomic_distance", "inflation_field", "body_discs", "auto_lattice",
           "collision_memo", "run_hybrid_astar", "DEFAULTS"]

#: Defaults of the parameters (Nav2's reverse and change penalties).
DEFAULTS = {"footprint_padding": 0.05, "heading_bins": 24, "lattice_resolution": None, "reverse_penalty": 2.0, "change_penalty": 2.0,
            "non_straight_penalty": 1.0, "cost_penalty": 2.0, "inflation_radius": 1.5, "cost_scaling_factor": 2.0,
            "analytic_every": 10, "heuristic_weight": 1.5, "shot_tolerance": 1.1, "time_budget": 5.0, "step": None,
            "check_step": None}
#: The default check step: half a map cell, at most this (metres), so the footprint's margin stays a few cm.
MAX_CHECK_STEP = 0.1
_LETTER = {LEFT: "L", STRAIGHT: "S", RIGHT: "R"}
#: The most lattice states (cells x heading bins) one search may address.
MAX_STATES = 2**31 - 1


def _slots(cells: int, bins: int, owner: GridMap) -> np.ndarray:
    n = cells * bins
    if n > MAX_STATES:
        raise ParameterError(f"{cells} lattice cells x {bins} heading bins is {n} states; at most {MAX_STATES} are "
                             f"supported: use fewer heading_bins or a coarser lattice_resolution")
    # zeroed pages cost nothing until touched; kept per map, size and thread
    return owner.cached(("hybrid-astar slots", n, threading.get_ident()), lambda: np.zeros(n, np.int32))


def _heading(value, what: str) -> float:
    """A finite heading, wrapped to (-pi, pi] (1e300 rad is a heading, not a hang)."""
    h = number(value, f"{what} heading", unit=" of radians")
    return math.remainder(h, 2 * math.pi)


def hybrid_astar(grid: GridMap, start, goal, turning_radius: float, *, footprint: Footprint | None = None,
                 footprint_padding: float = 0.05, reverse: bool = True, heading_bins: int = 24, lattice_resolution: float | None = None,
                 reverse_penalty: float = 2.0, change_penalty: float = 2.0, non_straight_penalty: float = 1.0,
                 cost_penalty: float = 2.0, inflation_radius: float = 1.5, cost_scaling_factor: float = 2.0,
                 analytic_every: int = 10, heuristic_weight: float = 1.5, shot_tolerance: float = 1.1,
                 time_budget: float = 5.0, step: float | None = None, check_step: float | None = None,
                 reopen: bool = False, shortcuts: bool = True, name: str = "hybrid-astar") -> PlanResult:
    """Plan a car's path from ``start`` to ``goal`` (world ``(x, y)`` or ``(x, y, heading)``) on ``grid``.

    Parameters
    ----------
    grid : GridMap
        The real obstacles (not dilated): the footprint is checked against
        them (for a point robot on a dilated map, pass that map and no footprint).
    turning_radius : float
        The vehicle's minimum turning radius, metres.
    footprint : Footprint, optional
        The car's body about its rear axle (default: a point).
    footprint_padding : float
        Metres the body is grown by for the search (Nav2's ``footprint_padding``): room for the tracker's error.
        Where the padded body finds no path, the bare body's search has the time left (``info["padding"]``).
    reverse : bool
        The car may back up (Reeds-Shepp car); otherwise forward only (Dubins car).
    heading_bins : int
        Heading bins of the lattice.
    lattice_resolution : float, optional
        Metres per lattice cell (default :func:`auto_lattice`).
    reverse_penalty, change_penalty, non_straight_penalty : float
        Cost multipliers (>= 1), see the module notes.
    cost_penalty, inflation_radius, cost_scaling_factor : float
        The clearance cost: the penalty on the inflation field's integral
        (0: none), how far beyond the inscribed radius the field reaches
        (m), and its decay (1/m).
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
        Spacing of the returned samples along the path (default a quarter of a map cell).
    check_step : float, optional
        Spacing of the footprint checks along curves (default half a map cell, at most
        :data:`MAX_CHECK_STEP`): the footprint is grown by the motion between two checks.

    Returns
    -------
    PlanResult
        ``points``: samples every ``step`` metres driven (cusps included);
        ``arrays["heading"]``, ``arrays["direction"]`` (+1 / -1),
        ``arrays["s"]`` (metres driven); ``length``: metres driven;
        ``expanded``: states expanded; ``info``: ``analytic`` (the path ends
        with an analytic expansion), ``word`` (its segments), ``cusps``,
        ``heading_bins``, ``lattice_resolution``, ``margin`` (how much the
        footprint was grown), ``cost``, ``reverse_length``, ``goal_error_m``,
        ``goal_error_rad``, ``timed_out`` (the budget ran out; a shot in hand
        is then returned), the primitives' angle and lengths.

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
    pad = number(footprint_padding, "footprint_padding", low=0, high=10, unit=" of metres")
    if footprint is not None and pad > 0:
        if not isinstance(footprint, Footprint):
            raise ParameterError(f"footprint must be a Footprint, got {type(footprint).__name__}")
        kw = dict(reverse=reverse, heading_bins=heading_bins, lattice_resolution=lattice_resolution,
                  reverse_penalty=reverse_penalty, change_penalty=change_penalty,
                  non_straight_penalty=non_straight_penalty, cost_penalty=cost_penalty,
                  inflation_radius=inflation_radius, cost_scaling_factor=cost_scaling_factor,
                  analytic_every=analytic_every, heuristic_weight=heuristic_weight, shot_tolerance=shot_tolerance,
                  step=step, check_step=check_step, reopen=reopen, shortcuts=shortcuts, name=name)
        return _padded_then_bare(grid, start, goal, turning_radius, footprint, pad, time_budget, kw)
    t0 = time.perf_counter()
    if not isinstance(grid, GridMap):
        raise ParameterError(f"grid must be a GridMap, got {type(grid).__name__}")
    R = number(turning_radius, "turning_radius", low=MIN_LENGTH, unit=" of metres")
    B = whole(heading_bins, "heading_bins", low=8, high=720)
    rev_p = number(reverse_penalty, "reverse_penalty", low=1)
    chg_p = number(change_penalty, "change_penalty", low=1)
    arc_p = number(non_straight_penalty, "non_straight_penalty", low=1)
    pen = number(cost_penalty, "cost_penalty", low=0)
    infl = number(inflation_radius, "inflation_radius", low=0, unit=" of metres")
    decay = number(cost_scaling_factor, "cost_scaling_factor", low=0, unit=" of 1/m")
    every = whole(analytic_every, "analytic_every", low=0)
    hw = number(heuristic_weight, "heuristic_weight", low=1)
    shot = number(shot_tolerance, "shot_tolerance", low=1)
    budget = number(time_budget, "time_budget", low=0, low_open=True, unit=" of seconds")
    res_m = grid.resolution
    step = res_m / 4 if step is None else number(step, "step", low=0, low_open=True, unit=" of metres")
    ds = min(res_m / 2, MAX_CHECK_STEP) if check_step is None else number(check_step, "check_step", low=0,
                                                                           low_open=True, unit=" of metres")
    lat = auto_lattice(res_m, R, B) if lattice_resolution is None else number(
        lattice_resolution, "lattice_resolution", low=res_m, unit=" of metres (at least a map cell)")
    fp = Footprint.disc(0.0) if footprint is None else footprint
    if not isinstance(fp, Footprint):
        raise ParameterError(f"footprint must be a Footprint, got {type(fp).__name__}")
    start, goal = point(start, "start"), point(goal, "goal")
    th0 = (_heading(start[2], "start") if len(start) > 2 and start[2] is not None
           else math.atan2(goal[1] - start[1], goal[0] - start[0]))
    g_th = _heading(goal[2], "goal") if len(goal) > 2 and goal[2] is not None else None
    bare = CollisionModel(grid, fp)
    margin = curve_margin(ds, fp, R, step)
    grown = CollisionModel(grid, fp, margin)
    fine = CollisionModel(grid, fp, curve_margin(ds / FINE, fp, R, step))
    s_pose = (start[0], start[1], th0)
    if not bare.free([s_pose])[0]:
        raise InvalidEndpointError(f"start {tuple(round(v, 6) for v in s_pose)}: the footprint "
                                   f"({fp.kind}) is off the map or touches an obstacle")
    for h in ([g_th] if g_th is not None else [None]):
        if h is not None and not bare.free([(goal[0], goal[1], h)])[0]:
            raise InvalidEndpointError(f"goal {(goal[0], goal[1], round(h, 6))}: the footprint ({fp.kind}) is off the "
                                       f"map or touches an obstacle")
    if g_th is None and not CollisionModel(grid, Footprint.disc(fp.inscribed_radius)).free([goal[:2]])[0]:
        raise InvalidEndpointError(f"goal {goal[:2]}: no heading fits the footprint there")
    ptype, plen, pshift, angle = primitive_set(R, lat, B, bool(reverse))
    prim = float(np.abs(plen).sum(axis=1).max())
    w = 2 * math.pi / B
    inner = fp.inscribed_radius
    info = {"heading_bins": B, "lattice_resolution": lat, "turning_radius": R, "reverse": bool(reverse),
            "footprint": fp.to_dict(), "margin": margin, "primitive_angle_deg": math.degrees(angle),
            "primitive_length": prim, "primitive_turns_bins": sorted({abs(int(v)) for v in pshift} - {0}),
            "start_heading": th0, "goal_heading": g_th, "reverse_penalty": rev_p, "change_penalty": chg_p,
            "non_straight_penalty": arc_p, "cost_penalty": pen, "inflation_radius": infl,
            "cost_scaling_factor": decay, "analytic_every": every, "analytic": False, "analytic_tries": 0,
            "timed_out": False}

    def failed(outcome, expanded=0, arrays=None):
        info["timed_out"] = outcome == "timeout"
        return PlanResult(name, False, outcome, expanded=expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                          info=info, arrays=arrays or {})

    g_cell = grid.world_to_cell((goal[0], goal[1]))
    s_cell = grid.world_to_cell((start[0], start[1]))
    probes, rho = body_discs(fp)
    field = inflation_field(grid, rho, infl, decay) if pen > 0 else zeros_field(grid)
    d2 = holonomic_distance(grid, g_cell, t0 + budget, inner, heuristic_weights(grid, inflation_field(grid, inner, infl, decay)
                                                                        if pen > 0 else field, pen))
    if d2 is None:
        return failed("timeout")
    if not np.isfinite(d2[s_cell]):
        return failed("no_path")
    hol = np.maximum(d2 / GRID16_EXCESS - math.sqrt(2.0) * res_m, 0.0)
    lw, lh = int(math.ceil(grid.width * res_m / lat - 1e-9)), int(math.ceil(grid.height * res_m / lat - 1e-9))
    slot = _slots(lw * lh, B, grid)
    bound = (2 * math.pi if reverse else 14 * math.pi / 3) * R + 1e-9
    fpar = np.zeros(N_FLOAT)
    fpar[[F_RES, F_OX, F_OY, F_R, F_BIN, F_TH0, F_REV, F_CUSP, F_ARC, F_PRIM, F_DS, F_GX, F_GY, F_GTH, F_BOUND, F_HW,
          F_SHOT, F_PEN, F_MRES]] = (
        lat, grid.origin[0], grid.origin[1], R, w, th0, rev_p, (chg_p - 1.0) * prim, arc_p, prim, ds, goal[0],
        goal[1], 0.0 if g_th is None else g_th, bound, hw, shot, pen, res_m)
    g_bin = 0 if g_th is None else int(round((g_th - th0) / w)) % B
    gr = int(math.floor((goal[1] - grid.origin[1]) / lat))
    gc = int(math.floor((goal[0] - grid.origin[0]) / lat))
    ipar = np.zeros(N_INT, dtype=np.int64)
    ipar[[I_B, I_REVERSE, I_GOAL_HEADING, I_GR, I_GC, I_GBIN, I_EVERY, I_NPRIM, I_LW, I_LH, I_START_FINE,
          I_REOPEN]] = (B, int(bool(reverse)), int(g_th is not None), gr, gc, g_bin, every, len(ptype), lw, lh,
                        int(not grown.free([s_pose])[0]), int(bool(reopen)))
    cm, cm_fine, memo = grown.kernel_args(), fine.kernel_args(), collision_memo(grown)
    clearance_cost = (field, probes)
    cap = 1 << 14
    nf, ni = np.empty((cap, 5)), np.empty((cap, 5), dtype=np.int64)
    closed = np.zeros(cap, dtype=np.bool_)
    hf, hn = np.empty(cap), np.empty(cap, dtype=np.int64)
    cnt = np.zeros(7, dtype=np.int64)
    best = np.full(1, np.inf)  # the cost of the cheapest shot at the goal so far
    an_t, an_l = np.zeros(MAX_SEGMENTS, dtype=np.int64), np.zeros(MAX_SEGMENTS)
    s_state = ((int(math.floor((start[1] - grid.origin[1]) / lat)) * lw
                + int(math.floor((start[0] - grid.origin[0]) / lat))) * B)
    nf[0] = (start[0], start[1], th0, 0.0, 0.0)
    nf[0, N_H] = node_heuristic(start[0], start[1], th0, fpar, ipar, hol, np.zeros((4, 5)), an_t.copy(), an_l.copy())
    ni[0] = (-1, -1, 0, s_state, 0)
    slot[s_state] = 1  # record 0, plus one
    hf[0], hn[0] = nf[0, N_H], 0
    cnt[C_NODES], cnt[C_HEAP] = 1, 1
    status, chunk = RUNNING, 64
    try:
        while True:
            if time.perf_counter() - t0 > budget:
                status = -1
                break
            status = search_chunk(cm, cm_fine, memo, clearance_cost, hol, fpar, ipar, ptype, plen, pshift, nf, ni, closed, hf,
                                  hn, slot, cnt, best, an_t, an_l, chunk)
            if status == FULL:
                n = cnt[C_NODES]
                if n + len(ptype) >= len(nf):
                    nf, ni = np.resize(nf, (2 * len(nf), 5)), np.resize(ni, (2 * len(ni), 5))
                    closed = np.resize(closed, 2 * len(closed))
                if cnt[C_HEAP] + len(ptype) >= len(hf):
                    hf, hn = np.resize(hf, 2 * len(hf)), np.resize(hn, 2 * len(hn))
            elif status != RUNNING:
                break
            chunk = min(2 * chunk, 512)  # a few milliseconds: the budget is overrun by no more
    finally:
        slot[ni[:cnt[C_NODES], N_STATE]] = 0  # leave the shared slot array clean for the next query
    n_nodes = int(cnt[C_NODES])
    st = memo[5]
    info.update(analytic_tries=int(cnt[C_TRIES]), nodes=n_nodes, pose_checks=int(st[0]), memo_answers=int(st[1]),
                exact_checks=int(st[2]), memo_fills=int(st[3]))
    expanded = int(cnt[C_EXPANDED])
    arrays = {"expanded_poses": nf[:n_nodes][closed[:n_nodes], :3].copy()}
    if status == -1 and best[0] < np.inf:  # out of time with a shot in hand: the cheapest one
        info["timed_out"] = True
        status = FOUND_ANALYTIC
    if status == -1:
        return failed("timeout", expanded, arrays)
    if status == EXHAUSTED:
        return failed("no_path", expanded, arrays)
    cost = float(best[0]) if status == FOUND_ANALYTIC else float(nf[int(cnt[C_FOUND]), N_G])
    return _result(name, start[:2] + (th0,), goal, g_th, status, int(cnt[C_FOUND]), nf, ni, ptype, plen, an_t,
                   an_l, R, step, expanded, t0, info, arrays, cost, lat,
                   (cm, cm_fine, memo, clearance_cost, fpar, ipar) if shortcuts else None)


def _path_nodes(found, nf, ni, ptype, plen, status, an_t, an_l, best, goal, R):
    """The path as nodes (poses, costs, directions into them) and the pieces joining them (lists of segments)."""
    chain = []
    k = found
    while k >= 0:
        chain.append(k)
        k = int(ni[k, N_PARENT])
    chain.reverse()
    poses = [tuple(nf[k, :3]) for k in chain]
    g = [float(nf[k, N_G]) for k in chain]
    dirs = [int(ni[k, N_DIR]) for k in chain]
    pieces = []
    for k in chain[1:]:
        p = int(ni[k, N_PRIM])
        pieces.append([(int(ptype[p, j]), float(plen[p, j])) for j in range(2) if abs(plen[p, j]) > 0])
    if status == FOUND_ANALYTIC:
        word = [(int(t), float(v)) for t, v in zip(an_t, an_l) if abs(v) >= EMPTY_SEGMENT * R]
        if word:
            x, y, th = poses[-1]
            for t, v in word:
                x, y, th = advance(x, y, th, t, v, R)
            poses.append((goal[0], goal[1], float(th)))
            g.append(float(best))
            dirs.append(1 if word[-1][1] > 0 else -1)
            pieces.append(word)
    return np.array(poses, dtype=float).reshape(-1, 3), np.array(g), np.array(dirs, dtype=np.int64), pieces


def _shortcut(poses, g, dirs, pieces, args, tries: int = 12):
    """The pieces with stretches replaced by cheaper free words (:func:`._hybrid_astar_kernel.shortcut`), how many,
    and the cost they save."""
    n = len(poses)
    if n < 3:
        return pieces, 0, 0.0
    cm, cm_fine, memo, field, fpar, ipar = args
    out_i, out_j, save = np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n)
    out_t, out_l = np.zeros((n, MAX_SEGMENTS), np.int64), np.zeros((n, MAX_SEGMENTS))
    m = shortcut_path(cm, cm_fine, memo, field, fpar, ipar, np.ascontiguousarray(poses), g, dirs, n, tries, out_i,
                      out_j, out_t, out_l, save)
    if m == 0:
        return pieces, 0, 0.0
    cuts = {int(out_i[q]): q for q in range(m)}
    out, k = [], 0
    while k < n - 1:
        if k in cuts:
            q = cuts[k]
            out.append([(int(t), float(v)) for t, v in zip(out_t[q], out_l[q]) if abs(v) > 0])
            k = int(out_j[q])
        else:
            out.append(pieces[k])
            k += 1
    return out, m, float(save[:m].sum())


def _result(name, start, goal, g_th, status, found, nf, ni, ptype, plen, an_t, an_l, R, step, expanded, t0, info,
            arrays, cost, lat, shortcut_args):
    poses, g, dirs, pieces = _path_nodes(found, nf, ni, ptype, plen, status, an_t, an_l, cost, goal, R)
    n_prims = len(pieces) - (status == FOUND_ANALYTIC)
    pieces, cuts, saved = (_shortcut(poses, g, dirs, pieces, shortcut_args) if shortcut_args is not None
                           else (pieces, 0, 0.0))
    analytic = status == FOUND_ANALYTIC
    if analytic and pieces:
        info["word"] = "".join(f"{_LETTER[t]}{'+' if v > 0 else '-'}" for t, v in pieces[-1])
    types = [t for piece in pieces for t, _ in piece]
    lens = [v for piece in pieces for _, v in piece]
    t_arr, l_arr = np.array(types, dtype=np.int64), np.array(lens, dtype=np.float64)
    out = sample_word(start[0], start[1], start[2], R, t_arr, l_arr, len(t_arr), step)
    end = out[-1, :3] if len(lens) else np.array(start[:3])
    signs = np.sign(l_arr[np.abs(l_arr) >= EMPTY_SEGMENT * R])
    err_m = float(math.hypot(end[0] - goal[0], end[1] - goal[1]))
    err_th = 0.0 if g_th is None else abs(math.remainder(float(end[2]) - g_th, 2 * math.pi))
    info.update(analytic=analytic, lattice_primitives=n_prims, shortcuts=cuts, cusps=int((np.diff(signs) != 0).sum()),
                reverse_length=float(-l_arr[l_arr < 0].sum()),
                length_analytic=float(sum(abs(v) for _, v in pieces[-1])) if analytic and pieces else 0.0,
                cost=cost - saved, cost_found=cost, goal_error_m=err_m, goal_error_rad=err_th,
                segments=[[_LETTER[int(t)], float(v)] for t, v in zip(t_arr, l_arr)])
    heading = np.remainder(out[:, 2] + math.pi, 2 * math.pi) - math.pi
    arrays.update(heading=heading, direction=out[:, 3].astype(np.int8), s=out[:, 4])
    # a path ends at the goal: exactly after a shot, within the goal's lattice cell and bin after the lattice
    if err_m > (1e-6 if analytic else lat * math.sqrt(2.0) + 1e-9) or err_th > (1e-6 if analytic else
                                                                             math.pi / info["heading_bins"] + 1e-9):
        return PlanResult(name, False, "missed_goal", points=out[:, :2].copy(), length=float(np.abs(l_arr).sum()),
                          expanded=expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)
    return PlanResult(name, True, "reached", points=out[:, :2].copy(), length=float(np.abs(l_arr).sum()),
                      expanded=expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info, arrays=arrays)


def _padded_then_bare(grid, start, goal, R, fp: Footprint, pad: float, time_budget, kw) -> PlanResult:
    """The search with the body grown by ``pad``; where that finds no path (or an endpoint does not fit it), the bare
    body's with the budget left.  The result names the footprint and padding that answered."""
    t0 = time.perf_counter()
    budget = number(time_budget, "time_budget", low=0, low_open=True, unit=" of seconds")
    first, why = None, None
    try:
        first = hybrid_astar(grid, start, goal, R, footprint=fp.grown(pad), footprint_padding=0.0,
                             time_budget=budget, **kw)
    except InvalidEndpointError as e:  # a start or goal closer than the padding to an obstacle
        why = str(e)
    left = budget - (time.perf_counter() - t0)
    if first is not None and (first.reached or first.outcome == "timeout" or left <= 0):
        res, used = first, pad
    else:
        res, used = hybrid_astar(grid, start, goal, R, footprint=fp, footprint_padding=0.0, time_budget=left,
                                 **kw), 0.0
        res.expanded += first.expanded if first is not None else 0
        res.info["padded_outcome"] = first.outcome if first is not None else f"endpoint: {why}"
    res.info.update(padding=used, footprint=fp.to_dict())
    res.time_ms = (time.perf_counter() - t0) * 1e3
    return res


def run_hybrid_astar(problem, **params) -> PlanResult:
    """The registry's adapter: the problem's real obstacles (its shapes' raster), poses and vehicle's footprint."""
    v = problem.vehicle
    if v is None or not v.min_turning_radius > 0:
        model = "none" if v is None else v.model
        raise ParameterError(f"hybrid-astar plans for a car-like vehicle with a minimum turning radius > 0; the "
                             f"problem's vehicle is {model!r} with min_turning_radius "
                             f"{0 if v is None else v.min_turning_radius:g} (a robot that turns in place: use a grid "
                             f"or sampling planner, or give the scene an ackermann vehicle)")
    return hybrid_astar(problem.collision_grid, problem.start.as_tuple(), problem.goal.as_tuple(),
                        v.min_turning_radius, footprint=problem.footprint, reverse=v.reverse, **params)


@register_warmup("hybrid astar")
def _warm():
    """Compile (or load) the car-path and search kernels once, on a tiny map, for a point and a rectangle."""
    warm_car_kernels()
    grid = GridMap(np.zeros((12, 16), dtype=bool))
    for fp in (None, Footprint.rectangle(1.0, 0.6, 0.2)):
        for rev in (True, False):
            hybrid_astar(grid, (3.0, 6.0, 0.0), (13.0, 6.0, math.pi / 2), 1.0, footprint=fp, reverse=rev,
                         analytic_every=0, heading_bins=8)
            hybrid_astar(grid, (3.0, 6.0, 0.0), (13.0, 6.0), 1.0, footprint=fp, reverse=rev)
