"""Hybrids of potential fields and grid search.

* :func:`iapf_ia_star` is paper 000's IAPF-IA* (section 3 and the
  Experiment's steps 1-9): the improved APF drives the robot until it stops
  making progress (a U-shaped trap, say); from where it stands, IA* (six
  directions, Manhattan heuristic) plans the rest, and the two parts are joined.
* :func:`astar_apf_search` is paper 001's A*_APF search (eqs. 12-13): A* whose
  evaluation adds the potential ``P(n)``.
* :func:`astar_apf` is paper 001's fusion in a trap (Fig. 7a): the global A*
  path's inflection points serve the APF as virtual goals, one after another.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..exceptions import ParameterError
from ..world.grid import GridMap
from ..paths import sample_polyline
from ..planners.potential import iapf
from ..paths import max_turn_deg, polyline_length, turning_point_indices
from .result import PlanResult
from .warmup import warm_up
from ..planners.grid_search import astar
from ..text import excerpt

__all__ = ["iapf_ia_star", "nearest_free_cell", "astar_apf", "astar_apf_search", "apf_potential_cost"]


def nearest_free_cell(grid: GridMap, point) -> tuple[int, int] | None:
    """The free cell of ``grid`` whose centre is nearest the world ``point`` (None if there is none)."""
    free = ~grid.occupancy
    if not free.any():
        return None
    r, c = grid.world_to_cell(point)
    if grid.in_bounds((r, c)) and free[r, c]:
        return (r, c)
    from scipy import ndimage  # imported when used: half a second of every start
    _, idx = ndimage.distance_transform_edt(grid.occupancy, return_indices=True)
    r = min(max(r, 0), grid.height - 1)
    c = min(max(c, 0), grid.width - 1)
    return (int(idx[0][r, c]), int(idx[1][r, c]))


def iapf_ia_star(grid: GridMap, start, goal, *, collision_grid=None, moves=6, heuristic="manhattan", six="steer",
                 **iapf_params) -> PlanResult:
    """IAPF first; IA* for the rest once the robot no longer moves (paper 000, section 3, Fig. 12).

    Parameters
    ----------
    grid : GridMap
        The dilated grid both parts plan on.
    start, goal : (x, y) or (x, y, heading)
        World points.
    collision_grid : GridMap, optional
        The cells the IAPF steps must not enter; default ``grid`` itself, so
        the joined path keeps out of the dilated layer everywhere, as the IA*
        part does.  A step that would enter it ends the IAPF part
        (``switch_reason = "collided"``) and IA* plans on from the last safe
        point.  Passing the real obstacles instead lets the IAPF part cut
        through the layer (closer than the robot's radius).
    moves, heuristic, six
        The IA* settings (paper 000: six directions, Manhattan, eq. 12).
    **iapf_params
        Passed to :func:`hybridplan.planners.potential.iapf` (``k_att``,
        ``rho0``, ...).  The virtual target is off by default here: the
        hybrid's answer to a trap is the switch.

    Returns
    -------
    PlanResult
        ``info["switched"]`` tells whether IA* took over (``info["apf_stopped_steps"]``: the steps a braking
        car's IAPF part stood still before); then
        ``info["switch_point"]`` (world), ``info["switch_step"]``,
        ``info["switch_reason"]`` (the IAPF outcome that caused it),
        ``info["astar_expanded"]``, and at the joint ``info["switch_heading"]``
        (the robot's heading when IAPF stopped) and ``info["joint_turn_deg"]``
        (the largest heading change from it into IA*'s path)
        with ``info["joint_drivable"]``: false when the joint is a corner and
        the robot is a car (``max_curvature`` given), which cannot drive one.
        IA* starts from the robot's heading; where no path under the
        six-direction steering rule leaves from it, it starts from the cell
        alone (a turn on the spot) and ``info["switch_heading_kept"]`` is false.
        ``reached`` only if the joined path ends at the goal.
    """
    warm_up("grid search", "grid search heap", "potential field")
    t0 = time.perf_counter()
    params = {"virtual_target": False, **iapf_params}
    collision_grid = grid if collision_grid is None else collision_grid
    part1 = iapf(grid, start, goal, collision_grid=collision_grid, **params)
    info = {"apf_outcome": part1.outcome, "apf_steps": part1.info["steps"], "switched": False,
            "apf_stopped_steps": part1.info.get("stopped_steps", 0)}
    if part1.reached:
        return PlanResult("iapf-ia*", True, "reached", points=part1.points, length=part1.length,
                          expanded=part1.expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                          info={**part1.info, **info})
    here = part1.points[-1]
    cell = nearest_free_cell(grid, here)
    # the heading IAPF left the robot with: after a turn in place it differs from the last step's direction
    heading = _last_heading(part1, start)
    goal_cell = grid.world_to_cell(goal[:2])
    part2 = None
    heading_kept = True
    if cell is not None:
        part2 = astar(grid, cell, goal_cell, moves=moves, heuristic=heuristic, six=six, start_heading=heading)
        if not part2.reached and moves == 6 and six == "steer":
            # No path under the steering rule from that heading (a dead end the robot faces at a slant, where
            # neither a turn of at most 90 degrees nor backing up is free): plan from the cell alone, so the
            # robot turns on the spot first; info and the joint's drivability say so.
            heading_kept = False
            part2 = astar(grid, cell, goal_cell, moves=moves, heuristic=heuristic, six=six)
    info.update(switched=True, switch_point=[float(here[0]), float(here[1])], switch_step=part1.info["steps"],
                switch_reason=part1.outcome, astar_expanded=part2.expanded if part2 is not None else 0,
                astar_moves=moves, astar_heuristic=heuristic, switch_heading_kept=heading_kept)
    if part2 is None or not part2.reached:
        return PlanResult("iapf-ia*", False, "no_path", points=part1.points, length=part1.length,
                          expanded=part1.expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    tail = part2.points
    if collision_grid is not None and _segment_blocked(collision_grid, here, tail[0]):
        return PlanResult("iapf-ia*", False, "collided", points=part1.points, length=part1.length,
                          expanded=part1.expanded, time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    pts = np.vstack([part1.points, tail, [np.asarray(goal[:2], dtype=float)]])
    # the robot's heading when IAPF stops (it may have turned in place), the link to IA*'s first cell, its first move
    info["switch_heading"] = heading
    joint = np.vstack([here - [math.cos(info["switch_heading"]), math.sin(info["switch_heading"])], here, tail[:2]])
    info["joint_turn_deg"] = max_turn_deg(joint)
    info["joint_drivable"] = bool(info["joint_turn_deg"] < 1e-6 or iapf_params.get("max_curvature") is None)
    return PlanResult("iapf-ia*", True, "reached", cells=part2.cells, points=pts, length=polyline_length(pts),
                      expanded=part1.expanded + part2.expanded, time_ms=(time.perf_counter() - t0) * 1e3,
                      info=info)


def _last_heading(part1, start):
    heading = part1.arrays.get("heading")
    if heading is not None and len(heading):
        return float(heading[-1])
    points = part1.points
    if len(points) >= 2:
        d = points[-1] - points[-2]
        if np.hypot(*d) > 0:
            return math.atan2(d[1], d[0])
    return float(start[2]) if len(start) > 2 else 0.0


def _segment_blocked(grid: GridMap, a, b) -> bool:
    return bool(grid.blocked(sample_polyline(np.array([a, b], dtype=float), 0.25 * grid.resolution)).any())


def _repulsion_cost(grid: GridMap, k_rep: float, min_distance: float | None = None) -> np.ndarray:
    """``k_rep / d(n, b)^2`` on every cell, ``d`` from the map's cached clearance field (at least ``min_distance``)."""
    d_obs = np.maximum(grid.clearance, grid.resolution / 2 if min_distance is None else min_distance)
    return k_rep / d_obs**2


def apf_potential_cost(grid: GridMap, goal_cell, k_att: float, k_rep: float, min_distance: float = None):
    """Paper 001's ``P(n) = k_att d(n, g) + k_rep / d(n, b)^2`` (eq. 13) on every cell.

    ``d(n, g)`` is the Euclidean distance (m) to the goal cell's centre and
    ``d(n, b)`` the distance to the nearest obstacle from the exact clearance
    field: the nearest obstacle point stands for the sum over obstacles,
    whose other terms are smaller.  ``min_distance`` (default half a cell)
    keeps the term finite next to obstacles; obstacle cells get ``inf``.
    """
    rows, cols = np.indices(grid.shape)
    gr, gc = goal_cell
    d_goal = np.hypot(rows - gr, cols - gc) * grid.resolution
    p = k_att * d_goal + _repulsion_cost(grid, k_rep, min_distance)
    p[grid.occupancy] = np.inf
    return p


def astar_apf_search(grid: GridMap, start, goal, *, k_att=0.0, k_rep=1.0, moves=8, heuristic="euclidean",
                     accumulate=False) -> PlanResult:
    """A* guided by the potential field (paper 001, eqs. 12-13): ``f(n) = g(n) + H_new(n) + P(n)``.

    As the paper writes it, ``P(n)`` is added to ``f`` only (``accumulate=False``),
    which reorders the search without changing what a path costs.  With
    ``accumulate=True`` the repulsive part ``k_rep / d(n, b)^2`` is a cost of
    entering each cell instead, which the path's length has to pay.  ``start``
    and ``goal`` are cells.  The result's ``info["potential"]`` names the mode.
    """
    goal = tuple(int(v) for v in goal)
    free = ~grid.occupancy
    if accumulate:
        rep = np.where(free, _repulsion_cost(grid, k_rep), 0.0)
        res = astar(grid, start, goal, moves=moves, heuristic=heuristic, cell_cost=rep, name="astar-apf-search")
    else:
        p = apf_potential_cost(grid, goal, k_att, k_rep)
        res = astar(grid, start, goal, moves=moves, heuristic=heuristic, f_bias=np.where(free, p, 0.0),
                    name="astar-apf-search")
    res.info.update(k_att=k_att, k_rep=k_rep, potential="cost" if accumulate else "f")
    return res


def astar_apf(grid: GridMap, start, goal, *, collision_grid=None, k_att=15.0, k_rep=50.0, rho0=2.5, step=0.2,
              waypoint_tolerance=None, max_steps=5000, moves=8, repulsion="boundary", window=40, moving=(),
              sigma=15.0, speed=1.0, force_law="paper000", eta=2.0, k_virtual=None) -> PlanResult:
    """Global A*, local APF: the A* path's inflection points are the APF's goals in turn (paper 001, Fig. 7).

    A* plans on ``grid``; its turning cells become virtual goals, and the
    classic APF drives the robot to each in turn (within
    ``waypoint_tolerance``, default ``rho0``: a waypoint hugs the obstacle it
    turns round, where repulsion would stall the robot) and finally to the goal.  The
    defaults are paper 001's Table 1 (m = 15, k = 50, influence distance 2.5,
    step 0.2).  ``force_law`` picks the APF of the legs: ``"paper000"``, the
    classic law of :func:`~hybridplan.planners.potential.apf`, or
    ``"paper001"``, paper 001's own (:func:`~hybridplan.planners.potential.apf_goal`,
    eqs. 7-10), whose repulsion vanishes at each leg's goal, with the power
    ``eta`` (eq. 7: 2; Tables 2-3: 0.5).  ``k_virtual`` is the attraction
    gain of the legs to the inflection points (Tables 2-3's "virtual point
    gravity coefficient", 0.5; default ``k_att``); the last leg, to the real
    goal, keeps ``k_att``.  A leg that fails ends the run with that leg's
    outcome; ``info["legs"]`` lists each leg's outcome.

    Examples
    --------
    >>> from hybridplan import data_path, load_scene
    >>> from hybridplan.planners.hybrids import astar_apf
    >>> s = load_scene(data_path("u-trap.yaml")).with_border("wall")
    >>> [astar_apf(s.planning_grid(), s.start_xy, s.goal_xy, collision_grid=s.grid, force_law=law).outcome
    ...  for law in ("paper000", "paper001")]
    ['reached', 'reached']

    With ``moving`` obstacles (:class:`hybridplan.world.shapes.MovingDisc`) the
    global path is planned on the static map only; the APF re-reads the
    moving discs at every step, on one clock across the legs, and they also
    repel by their closing speed times ``sigma`` (Table 1: 15).  Running
    into one ends the run as ``"collided"``.
    """
    warm_up("grid search", "grid search heap", "potential field")
    t0 = time.perf_counter()
    from ..planners.potential import FORCE_LAWS, apf, apf_goal

    if force_law not in FORCE_LAWS:
        raise ParameterError(f"force_law must be one of {', '.join(FORCE_LAWS)}, got {excerpt(force_law)}")
    s_cell = grid.world_to_cell(start[:2])
    g_cell = grid.world_to_cell(goal[:2])
    glob = astar(grid, s_cell, g_cell, moves=moves)
    info = {"global_length": glob.length, "global_expanded": glob.expanded, "k_att": k_att, "k_rep": k_rep,
            "rho0": rho0, "step": step, "force_law": force_law, "legs": []}
    if force_law == "paper001":
        info["eta"] = eta
    if k_virtual is not None:
        info["k_virtual"] = k_virtual
    if not glob.reached:
        return PlanResult("astar-apf", False, "no_path", expanded=glob.expanded,
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    turns = glob.points[turning_point_indices(glob.cells)]
    targets = [*turns, np.asarray(goal[:2], dtype=float)]
    info["waypoints"] = [[float(x), float(y)] for x, y in turns]
    tol = rho0 if waypoint_tolerance is None else float(waypoint_tolerance)
    here = (float(start[0]), float(start[1]))
    legs = [np.asarray([here])]
    steps = 0
    outcome = "reached"
    clock = [0.0]
    moving_trace = []
    for i, target in enumerate(targets):
        last = i == len(targets) - 1
        gain = k_att if last or k_virtual is None else k_virtual
        common = dict(collision_grid=collision_grid, rho0=rho0, step=step, max_steps=max_steps,
                      goal_tolerance=None if last else tol, repulsion=repulsion, window=window, moving=moving,
                      sigma=sigma, speed=speed, time_offset=steps * step / speed)
        if force_law == "paper001":
            leg = apf_goal(grid, here, target, m=gain, k=k_rep, eta=eta, **common)
        else:
            leg = apf(grid, here, target, k_att=gain, k_rep=k_rep, **common)
        info["legs"].append(leg.outcome)
        if "collided_with" in leg.info:
            info["collided_with"] = leg.info["collided_with"]
        steps += leg.info["steps"]
        clock.extend(leg.arrays["time"][1:])
        moving_trace.append(leg.arrays["moving"][1:] if moving_trace else leg.arrays["moving"])
        pts = leg.points if last and leg.reached else leg.points[: leg.info["steps"] + 1]
        legs.append(pts[1:])
        if not leg.reached:
            outcome = leg.outcome
            break
        here = tuple(pts[-1])
    path = np.vstack(legs)
    info.update(steps=steps, global_path=glob.points.tolist())
    arrays = {"time": np.asarray(clock[: len(path)])}
    if len(moving):
        arrays["moving"] = np.concatenate(moving_trace)[: len(path)]
    return PlanResult("astar-apf", outcome == "reached", outcome, cells=glob.cells, points=path,
                      length=polyline_length(path), expanded=steps, time_ms=(time.perf_counter() - t0) * 1e3,
                      info=info, arrays=arrays)
