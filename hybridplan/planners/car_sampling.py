"""Car-like sampling baselines: OMPL's RRT* and RRTConnect in Dubins and Reeds-Shepp space.

A car with a smallest turning radius ``R`` plans in SE(2), the poses
``(x, y, heading)``.  Two OMPL state spaces join two poses by the shortest
path such a car can drive on an empty plane:

* Dubins (:class:`ompl.base.DubinsStateSpace`): forward only, made of arcs of
  radius ``R`` and straight lines (Dubins, *Amer. J. Math.* 79, 1957);
* Reeds-Shepp (:class:`ompl.base.ReedsSheppStateSpace`): forward and backward,
  so a path may have cusps where the car stops and reverses (Reeds and Shepp,
  *Pacific J. Math.* 145, 1990).

RRT* and RRTConnect then grow trees whose edges are these curves, so every
path they return keeps its curvature at or below ``1 / R``.  The validity
check is the car's own body: the collision model
(:mod:`hybridplan.world.collision`) checks the footprint (disc, rectangle or
polygon about the rear axle) at each state against the real obstacles, grown
by the sweep margin of OMPL's motion-checking step, so the whole curve between
checked states is free.  As in :mod:`hybridplan.planners.sampling` the RNG is
seeded, the log is quiet, and both planners stop after a fixed number of
termination checks so that runs repeat exactly.  The path is then sampled
densely and its footprint checked again, independently, by the model without
the margin.

Missing headings: a start without a heading starts facing the goal (the
bearing from the start to the goal); a goal without a heading may be reached
at any of :data:`ANY_HEADINGS` evenly spaced headings (an OMPL ``GoalStates``
goal), the first of them that bearing.

Examples
--------
>>> import numpy as np
>>> from hybridplan.world.grid import GridMap
>>> from hybridplan.planners.car_sampling import car_plan
>>> grid = GridMap(np.zeros((20, 20), dtype=bool))
>>> res = car_plan(grid, (5, 5, 0), (12, 12, 1.5708), "rrtconnect", turning_radius=2.0, iterations=2000)
>>> res.reached, res.info["space"], res.points[0].tolist(), round(float(res.arrays["heading"][-1]), 4)
(True, 'dubins', [5.0, 5.0], 1.5708)
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..checks import choice, number, point, whole
from ..exceptions import InvalidEndpointError, ParameterError
from ..optional import require
from ..world.collision import CollisionModel, Footprint, curve_margin, dense_poses
from ..world.grid import GridMap
from .result import PlanResult
from .sampling import START_IS_GOAL, Budget, extent_bounds, set_check_step

__all__ = ["car_plan", "car_plan_problem", "CAR_PLANNERS", "CAR_SPACES", "ANY_HEADINGS", "motion_directions"]

#: Planner names -> OMPL class names.
CAR_PLANNERS = {"rrtstar": "RRTstar", "rrtconnect": "RRTConnect"}
#: State-space names -> OMPL class names.
CAR_SPACES = {"dubins": "DubinsStateSpace", "reeds-shepp": "ReedsSheppStateSpace"}
#: How many goal headings stand for "any heading" when the goal has none.
ANY_HEADINGS = 16


def _wrap(angle: float) -> float:
    """``angle`` in ``[-pi, pi)``: OMPL's SO(2) bounds reject ``pi`` itself."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def motion_directions(points, headings) -> np.ndarray:
    """+1 where the car drives forward from a sample to the next, -1 where it backs up.

    The sign of the step ``points[i+1] - points[i]`` along the heading
    ``headings[i]``; the last sample takes its predecessor's sign, and a step
    too short to have a direction takes the previous one.

    Examples
    --------
    >>> motion_directions([[0, 0], [1, 0], [0.5, 0]], [0.0, 0.0, 0.0]).tolist()
    [1, -1, -1]
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    h = np.asarray(headings, dtype=float).reshape(-1)
    if len(p) < 2:
        return np.ones(len(p), dtype=np.int64)
    d = np.diff(p, axis=0)
    along = d[:, 0] * np.cos(h[:-1]) + d[:, 1] * np.sin(h[:-1])
    sign = np.sign(along).astype(np.int64)
    last = 1
    for i, s in enumerate(sign):  # carry the previous direction over steps without one
        if s == 0 or abs(along[i]) < 1e-12:
            sign[i] = last
        last = sign[i]
    return np.append(sign, sign[-1])


def _edge_poses(space, a, b, ts, out) -> np.ndarray:
    rows = []
    for t in ts:
        space.interpolate(a, b, float(t), out)
        rows.append((out.getX(), out.getY(), out.getYaw()))
    return np.array(rows)


_DT = 1e-9  # a step in an edge's parameter short enough to tell the way the car moves there


def _sense(space, a, b, t: float, out) -> int:
    """+1 if the car moves forward at parameter ``t`` of the edge from ``a`` to ``b``, else -1."""
    t0, t1 = (t, t + _DT) if t + _DT <= 1.0 else (t - _DT, t)
    p = _edge_poses(space, a, b, (t0, t1), out)
    return int(motion_directions(p[:, :2], p[:, 2])[0])


def _cusp_at(space, a, b, lo: float, hi: float, first: int, out) -> float:
    """The parameter in ``(lo, hi)`` where the motion stops being ``first`` (+1 / -1), by bisection."""
    for _ in range(48):
        mid = 0.5 * (lo + hi)
        if _sense(space, a, b, mid, out) == first:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _sample_path(space, states, step: float, reverses: bool):
    """Poses every ``step`` metres or closer along each edge of OMPL's path, its states and cusps included.

    ``space.interpolate`` is linear in arc length along an edge's curve.  When
    the car ``reverses`` (Reeds-Shepp), the way it moves is read at every
    sample, and each change between two samples (a cusp, where the car stops)
    is found by bisection and added as a sample of its own, so the samples'
    polyline keeps the curve's length and the drivability report sees the stop
    where it is.  Two cusps closer than ``step`` may hide each other.
    """
    out = space.allocState()
    poses = [np.array([[states[0].getX(), states[0].getY(), states[0].getYaw()]])]
    for a, b in zip(states[:-1], states[1:]):
        n = max(1, math.ceil(space.distance(a, b) / step))
        ts = np.linspace(0.0, 1.0, n + 1)
        if reverses:
            sense = [_sense(space, a, b, t, out) for t in ts]
            cusps = [_cusp_at(space, a, b, ts[j], ts[j + 1], sense[j], out)
                     for j in np.flatnonzero(np.diff(sense))]
            if cusps:
                ts = np.union1d(ts, cusps)
                ts = ts[np.r_[True, np.diff(ts) > 1e-9]]
        poses.append(_edge_poses(space, a, b, ts, out)[1:])
    return np.vstack(poses)


def car_plan(grid: GridMap, start, goal, planner: str = "rrtstar", *, turning_radius: float | None = None,
             space: str = "dubins", seed: int = 1, iterations: int = 500, check_step: float | None = None,
             samples_step: float | None = None, time_budget: float = 60.0,
             footprint: Footprint | None = None) -> PlanResult:
    """Plan a car's path of bounded curvature with OMPL on ``grid``.

    Parameters
    ----------
    grid : GridMap
        The real obstacles, which ``footprint`` is checked against (for a
        point robot on a dilated map, pass that map and no footprint); the
        state space's bounds are its extent.
    start, goal : (x, y) or (x, y, heading)
        World poses, heading in radians counter-clockwise from +x.  A start
        without a heading faces the goal; a goal without one may be reached at
        any of :data:`ANY_HEADINGS` headings.
    planner : {"rrtstar", "rrtconnect"}
    turning_radius : float
        The car's smallest turning radius, metres (required: ``None`` is refused).
    space : {"dubins", "reeds-shepp"}
        Forward only, or forward and backward.
    seed : int
        OMPL's RNG seed: a run repeats exactly with it.
    iterations : int
        Termination checks: RRT*'s whole budget (it keeps improving until
        then) and RRTConnect's cap (it stops at its first path).
    check_step : float, optional
        Motion-checking step along the curve, metres (default a quarter cell).
    samples_step : float, optional
        Largest spacing of the returned samples along the curve, metres
        (default a quarter of the smaller of a cell and ``turning_radius``).
    time_budget : float
        Seconds the solve may take, whatever ``iterations`` says; a run
        stopped by it without a path has outcome ``"timeout"``
        (``info["stopped_by"]`` says which limit ended the solve).
    footprint : Footprint, optional
        The car's body about its rear axle (default: a point).

    Returns
    -------
    PlanResult
        ``points``: samples of the curve, start and goal included;
        ``arrays["heading"]`` each sample's heading and ``arrays["direction"]``
        +1 forward / -1 backward (:func:`motion_directions`); ``length`` is
        OMPL's ``path.length()`` (the curve's length); ``expanded`` the
        validity checks.  ``info``: ``seed``, ``solve_ms``, ``turning_radius``,
        ``space``, ``ompl_planner``, ``validity_checks``, ``cusps`` (reversals
        along the path, always 0 in Dubins space), ``has_cusps``,
        ``start_heading`` and ``goal_heading`` (used and reached),
        ``goal_heading_given``, ``samples_length`` (the samples' polyline
        length, a check of ``length``) and ``path_states`` (OMPL's states
        before sampling).  ``reached`` only for an exact solution whose samples
        all pass the independent check (else ``outcome`` is ``"no_path"`` or
        ``"collided"``).

    Notes
    -----
    OMPL warns that RRT* wants a symmetric distance, which Dubins' is not
    (going from A to B is not as long as from B to A); the warning is
    silenced.  Its paths still pass the independent check and are never
    shorter than OMPL's Dubins optimum (the tests check both).

    RRT*'s time grows faster than its iterations: almost all of it goes into
    OMPL's Dubins / Reeds-Shepp distance computations, and their number grows
    with the tree.  On the u-trap scene (100 m x 50 m, ``R`` = 2.08 m),
    measured on a shared two-core machine: 300 iterations about 1 s, 500
    about 3-5 s, 1000 about 10-14 s.  RRTConnect takes milliseconds.

    ``time_ms`` covers the whole call (setup, solve, sampling, the check);
    ``info["solve_ms"]`` is OMPL's solve alone.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> grid = GridMap(np.zeros((20, 20), dtype=bool))
    >>> car_plan(grid, (5, 5, 0), (9, 5, 0), "rrtstar", space="dubins")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: turning_radius must be a finite number of metres > 0, got None
    """
    ob = require("ompl.base", "ompl", f"the car-like OMPL planner {planner!r}")
    og, ou = require("ompl.geometric", "ompl", "OMPL"), require("ompl.util", "ompl", "OMPL")

    name = choice(str(planner).lower(), tuple(CAR_PLANNERS), "planner")
    kind = choice(space, tuple(CAR_SPACES), "space")
    radius = number(turning_radius, "turning_radius", low=0, low_open=True, unit=" of metres")
    seed = whole(seed, "seed", low=1, high=2**32 - 1)  # OMPL turns a seed of 0 into 1
    iterations = whole(iterations, "iterations", low=1)
    time_budget = number(time_budget, "time_budget", low=0, low_open=True, unit=" of seconds")
    res = grid.resolution
    step = res / 4 if check_step is None else number(check_step, "check_step", low=0, low_open=True,
                                                     unit=" of metres")
    sample_step = (min(res, radius) / 4 if samples_step is None
                   else number(samples_step, "samples_step", low=0, low_open=True, unit=" of metres"))
    s_pose, g_pose = point(start, "start"), point(goal, "goal")
    fp = Footprint.disc(0.0) if footprint is None else footprint
    if not isinstance(fp, Footprint):
        raise ParameterError(f"footprint must be a Footprint, got {type(fp).__name__}")
    bare = CollisionModel(grid, fp)
    grown = CollisionModel(grid, fp, curve_margin(step, fp, radius, sample_step))
    free_at = grown.checker()
    free_at(0.0, 0.0, 0.0)  # the compiled state check, before the clock starts
    t0 = time.perf_counter()
    bearing = math.atan2(g_pose[1] - s_pose[1], g_pose[0] - s_pose[0])
    start_heading = _wrap(s_pose[2] if len(s_pose) > 2 else bearing)
    goal_given = len(g_pose) > 2
    goal_headings = [_wrap(g_pose[2])] if goal_given else [
        _wrap(bearing + 2 * math.pi * k / ANY_HEADINGS) for k in range(ANY_HEADINGS)]
    if not bare.free([(s_pose[0], s_pose[1], start_heading)])[0]:
        raise InvalidEndpointError(f"start ({s_pose[0]:g}, {s_pose[1]:g}): the {fp.kind} footprint is off the map or "
                                   f"touches an obstacle")
    ok_goal = bare.free([(g_pose[0], g_pose[1], h) for h in goal_headings])
    if not ok_goal.any():
        raise InvalidEndpointError(f"goal ({g_pose[0]:g}, {g_pose[1]:g}): the {fp.kind} footprint is off the map or "
                                   f"touches an obstacle")
    goal_headings = [h for h, ok in zip(goal_headings, ok_goal) if ok]
    turn = min(abs(_wrap(h - start_heading)) for h in goal_headings)
    if math.dist(s_pose[:2], g_pose[:2]) <= START_IS_GOAL and (not goal_given or turn <= START_IS_GOAL):
        # the car already stands on the goal: RRTConnect did not look, and joined its two trees by a loop (35 m)
        pts = np.array([s_pose[:2], s_pose[:2]], dtype=float)
        headings = np.full(2, start_heading)
        info = {"seed": seed, "solve_ms": 0.0, "turning_radius": radius, "space": kind,
                "ompl_planner": CAR_PLANNERS[name], "validity_checks": 0, "start_heading": start_heading,
                "goal_heading_given": goal_given, "termination_checks": 0, "stopped_by": "start_is_goal", "cusps": 0,
                "has_cusps": False, "goal_heading": start_heading, "path_states": 2, "samples_length": 0.0}
        return PlanResult(f"{kind}-{name}", True, "reached", points=pts, length=0.0, expanded=0,
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info,
                          arrays={"heading": headings, "direction": np.ones(2, dtype=np.int64)})

    # re-seeding once OMPL's RNG exists works but logs an Error line: silence the log around it
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(seed)
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    sp = ob.DubinsStateSpace(radius, False) if kind == "dubins" else ob.ReedsSheppStateSpace(radius)
    sp.setBounds(extent_bounds(grid))
    ss = og.SimpleSetup(sp)
    checks = [0]

    def valid(s):
        checks[0] += 1
        return free_at(s.getX(), s.getY(), s.getYaw())

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()

    def pose(x, y, h):
        s = sp.allocState()
        s.setX(float(x))
        s.setY(float(y))
        s.setYaw(float(h))
        return s

    a = pose(s_pose[0], s_pose[1], start_heading)
    ss.setStartState(a)
    goals = ob.GoalStates(si)
    targets = [pose(g_pose[0], g_pose[1], h) for h in goal_headings]
    for g in targets:
        goals.addState(g)
    ss.setGoal(goals)
    # the step is in metres along the curve: OMPL's resolution is a fraction of the maximum extent
    set_check_step(si, sp, step)
    ss.setPlanner(getattr(og, CAR_PLANNERS[name])(si))
    budget = Budget(iterations, time_budget)
    quiet = kind == "dubins" and name == "rrtstar"  # OMPL's known symmetric-distance warning (see Notes)
    if quiet:
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)
    try:
        solved = ss.solve(ob.PlannerTerminationCondition(budget.stop))
    finally:
        ou.setLogLevel(ou.LogLevel.LOG_WARN)
    info = {"seed": seed, "solve_ms": ss.getLastPlanComputationTime() * 1e3, "turning_radius": radius,
            "space": kind, "ompl_planner": CAR_PLANNERS[name], "validity_checks": checks[0],
            "start_heading": start_heading, "goal_heading_given": goal_given,
            "termination_checks": min(budget.checks, iterations), "stopped_by": budget.stopped_by}
    label = f"{kind}-{name}"
    if not (bool(solved) and ss.haveExactSolutionPath()):
        info.update(cusps=0, has_cusps=False)
        return PlanResult(label, False, "timeout" if budget.timed_out else "no_path", expanded=checks[0], time_ms=(time.perf_counter() - t0) * 1e3,
                          info=info)
    path = ss.getSolutionPath()
    states = [path.getState(i) for i in range(path.getStateCount())]
    length = path.length()
    poses = _sample_path(sp, states, sample_step, kind == "reeds-shepp")
    pts, headings = poses[:, :2], poses[:, 2]
    direction = motion_directions(pts, headings)
    cusps = int(np.count_nonzero(np.diff(direction)))
    seg = np.diff(pts, axis=0)
    info.update(cusps=cusps, has_cusps=cusps > 0, goal_heading=float(headings[-1]), path_states=len(states),
                samples_length=float(np.hypot(seg[:, 0], seg[:, 1]).sum()))
    # independent check: the footprint along the sampled curve, densified, by the model without the margin
    ok = bare.first_collision(dense_poses(pts, headings, res / 10)[0]) < 0
    return PlanResult(label, ok, "reached" if ok else "collided", points=pts, length=length, expanded=checks[0],
                      time_ms=(time.perf_counter() - t0) * 1e3, info=info,
                      arrays={"heading": headings, "direction": direction})


def car_plan_problem(problem, planner: str, space: str, *, turning_radius: float | None = None,
                     name: str = "", **params) -> PlanResult:
    """:func:`car_plan` on a :class:`~hybridplan.planners.problem.Problem`: what the registered car planners run.

    Reads ``problem.collision_grid`` (the real obstacles), the vehicle's
    footprint, ``problem.start``, ``problem.goal`` and, when
    ``turning_radius`` is ``None``, ``problem.vehicle.min_turning_radius``.
    A vehicle that turns in place (a point or differential-drive robot,
    ``min_turning_radius`` 0) has no turning radius to plan with: that is a
    :class:`~hybridplan.exceptions.ParameterError` naming the vehicle, unless
    ``turning_radius`` is given.

    Examples
    --------
    >>> from hybridplan import data_path, load_scene, Problem
    >>> car_plan_problem(Problem.from_scene(load_scene(data_path("u-trap.yaml"))), "rrtstar", "dubins",
    ...                  name="dubins-rrtstar")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: dubins-rrtstar plans for a car, but the problem's vehicle (model 'point') has min_turning_radius 0: it turns in place; give the scene an Ackermann vehicle or pass turning_radius > 0
    """
    if turning_radius is None:
        vehicle = problem.vehicle
        turning_radius = vehicle.min_turning_radius
        if not turning_radius > 0:
            raise ParameterError(
                f"{name or space + '-' + planner} plans for a car, but the problem's vehicle (model "
                f"{vehicle.model!r}) has min_turning_radius {turning_radius:g}: it turns in place; give the scene "
                f"an Ackermann vehicle or pass turning_radius > 0")
    return car_plan(problem.collision_grid, problem.start.as_tuple(), problem.goal.as_tuple(), planner,
                    turning_radius=turning_radius, space=space, footprint=problem.footprint, **params)
