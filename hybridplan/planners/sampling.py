"""Sampling-based baselines from OMPL (RRT, RRTConnect, RRT*, PRM, BIT*) on the same grid maps.

Uses the ``ompl`` wheel's nanobind API (OMPL 2.0).  What makes the runs
trustworthy and repeatable:

* the state validity check looks at the whole square of half-width ``d/2``
  around a state, where ``d`` is the motion-checking step, so two consecutive
  checked states cover the segment between them and no motion slips through
  an obstacle corner between checks;
* a straight motion is checked by one compiled call
  (:func:`~hybridplan.planners._motion_kernel.segment_checks`) that checks the
  very states OMPL's own discrete motion check would, in its order, instead of
  a Python call per state: the same answers, paths and counts (RRT* solves
  about four times faster on the shipped scenes);
* OMPL's log is set to warnings, so its Info lines do not land in notebooks;
* the RNG is seeded, and the optimizing planners (RRT*, BIT*) stop after a
  fixed number of termination checks rather than after a time, which makes
  them repeat exactly; PRM does not repeat (OMPL's roadmap grows in a thread)
  and is stopped by time;
* every returned path is checked again, independently, against the grid.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..checks import number, whole
from ..exceptions import InvalidEndpointError, ParameterError
from ..optional import require
from ..world.grid import GridMap
from ..paths import sample_polyline
from ..paths import polyline_length
from .result import PlanResult
from .warmup import register_warmup, warm_up
from ._motion_kernel import segment_checks, square_free as _square_free

#: A start this close to the goal (m) is the goal: the path is the point, of length 0.
START_IS_GOAL = 1e-9

__all__ = ["ompl_plan", "OMPL_PLANNERS", "square_free", "square_checker", "extent_bounds", "Budget",
           "set_check_step"]

OMPL_PLANNERS = {"rrt": "RRT", "rrtconnect": "RRTConnect", "rrtstar": "RRTstar", "prm": "PRM", "bitstar": "BITstar"}
_OPTIMIZING = {"rrtstar", "bitstar"}


def extent_bounds(grid: GridMap):
    """OMPL ``RealVectorBounds`` of the map's extent in x and y."""
    ob = require("ompl.base", "ompl", "OMPL's state space")

    x0, x1, y0, y1 = grid.extent
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0)
    bounds.setHigh(0, x1)
    bounds.setLow(1, y0)
    bounds.setHigh(1, y1)
    return bounds


def set_check_step(si, space, step: float) -> None:
    """OMPL's state-validity checking resolution for a motion-checking ``step`` in metres: a fraction of the
    space's largest extent, which OMPL takes only below 1 (a step as long as the map was a ``RuntimeError``)."""
    extent = float(space.getMaximumExtent())
    if not step < extent:
        raise ParameterError(f"check_step must be shorter than the state space's largest extent ({extent:.4g} m, "
                             f"the map's diagonal), got {step:g} m")
    si.setStateValidityCheckingResolution(step / extent)


def square_free(occ: np.ndarray, grid: GridMap, x: float, y: float, half: float) -> bool:
    """The axis-aligned square of half-width ``half`` about ``(x, y)`` is on the map and touches no cell set in ``occ``.

    ``occ`` has ``grid``'s shape, resolution and origin; the check is the compiled
    :func:`~hybridplan.planners._motion_kernel.square_free`, which the motion check and Hybrid A* use too.
    """
    ox, oy = grid.origin
    return bool(_square_free(occ, float(x), float(y), float(half), float(grid.resolution), float(ox), float(oy)))


def square_checker(grid: GridMap, half: float):
    """``(x, y) -> bool``: :func:`square_free` on ``grid``'s obstacles with this ``half``, the rest bound once.

    OMPL calls the state check thousands of times a solve, so the map's arguments are not looked up each time.
    """
    occ, half, res = grid.occupancy, float(half), float(grid.resolution)
    ox, oy = (float(v) for v in grid.origin)
    check = _square_free
    return lambda x, y: check(occ, x, y, half, res, ox, oy)


def segment_validator(ob, si, space, grid: GridMap, half: float, checks: list):
    """An OMPL motion validator for straight motions in ``space`` (2-D real vectors) on ``grid``.

    It answers as OMPL's default discrete validator with the state check
    :func:`square_free` of half-width ``half`` would, checking the same
    states in the same order (:func:`~hybridplan.planners._motion_kernel.segment_checks`),
    and adds the states it checked to ``checks[0]``, as the Python state
    check counts its calls.
    """
    occ = np.ascontiguousarray(grid.occupancy)
    ox, oy = (float(v) for v in grid.origin)
    res = float(grid.resolution)
    count = space.validSegmentCount

    class SegmentValidator(ob.MotionValidator):
        def checkMotion(self, a, b):  # noqa: N802 (OMPL's name)
            ok, n = segment_checks(occ, a[0], a[1], b[0], b[1], count(a, b), half, res, ox, oy)
            checks[0] += n
            return ok

    return SegmentValidator(si)


@register_warmup("motion check")
def _warm_segment_checks():
    occ = np.zeros((2, 2), dtype=bool)
    occ.setflags(write=False)  # as a GridMap's occupancy: numba compiles read-only arrays apart
    segment_checks(occ, 0.5, 0.5, 1.5, 1.5, 4, 0.1, 1.0, 0.0, 0.0)
    _square_free(occ, 0.5, 0.5, 0.1, 1.0, 0.0, 0.0)  # the state check, called on its own


def _path_valid(grid: GridMap, pts: np.ndarray) -> bool:
    return not grid.blocked(sample_polyline(pts, grid.resolution / 20)).any()



class Budget:
    """OMPL's termination condition for a run: at most ``iterations`` checks, and ``time_budget`` seconds
    whatever the iterations (``timed_out`` says the clock ended it)."""

    def __init__(self, iterations: int, time_budget: float):
        self.iterations, self.checks, self.timed_out = int(iterations), 0, False
        self.deadline = time.perf_counter() + float(time_budget)

    def stop(self) -> bool:
        self.checks += 1
        if self.checks > self.iterations:
            return True
        self.timed_out = time.perf_counter() > self.deadline
        return self.timed_out

    @property
    def stopped_by(self) -> str:
        return "time_budget" if self.timed_out else "iterations"


def ompl_plan(grid: GridMap, start, goal, planner: str = "rrt", *, seed: int = 1, iterations: int = 20000,
              time_limit: float = 1.0, range_: float | None = None, simplify: bool = True,
              check_step: float | None = None, time_budget: float = 60.0) -> PlanResult:
    """Plan with an OMPL planner between world points ``start`` and ``goal`` on ``grid``.

    Parameters
    ----------
    planner : {"rrt", "rrtconnect", "rrtstar", "prm", "bitstar"}
    seed : int
        OMPL's RNG seed (RRT, RRTConnect, RRT*, BIT* then repeat exactly).
    iterations : int
        Termination checks before an optimizing planner (RRT*, BIT*) stops,
        and the cap for RRT and RRTConnect.
    time_limit : float
        Seconds, for PRM only.
    range_ : float, optional
        The planners' step (OMPL's ``range``), metres.
    simplify : bool
        Also report OMPL's simplified path (``info["simplified_length"]``);
        ``points`` stay the raw path.
    check_step : float, optional
        Motion-checking step in metres (default a quarter cell).
    time_budget : float
        Seconds RRT, RRTConnect, RRT* and BIT* may solve for, whatever
        ``iterations`` says; a run stopped by it without a path has outcome
        ``"timeout"`` (and ``info["stopped_by"]`` says which limit ended the solve).

    Returns
    -------
    PlanResult
        ``reached`` only for an exact solution whose path passes the
        independent check; ``info`` holds ``raw_length``,
        ``simplified_length``, ``simplified_path``, ``solve_ms`` (OMPL's own
        planning time), ``simplify_ms`` (the simplification's time, which
        ``time_ms`` leaves out: it is post-processing), ``validity_checks`` (how many states the planner
        checked while solving, motion checks included: a measure of its work
        that, unlike the time, repeats exactly with the seed) and ``seed``.
    """
    ob = require("ompl.base", "ompl", f"the OMPL planner {planner!r}")
    og, ou = require("ompl.geometric", "ompl", "OMPL"), require("ompl.util", "ompl", "OMPL")

    name = str(planner).lower()
    if name not in OMPL_PLANNERS:
        raise ParameterError(f"unknown OMPL planner {planner!r}; choose from {sorted(OMPL_PLANNERS)}")
    seed = whole(seed, "seed", low=1, high=2**32 - 1)
    iterations = whole(iterations, "iterations", low=1)
    time_limit = number(time_limit, "time_limit", low=0, low_open=True, unit=" of seconds")
    time_budget = number(time_budget, "time_budget", low=0, low_open=True, unit=" of seconds")
    warm_up("motion check")
    t0 = time.perf_counter()
    occ = grid.occupancy
    step = grid.resolution / 4 if check_step is None else number(check_step, "check_step", low=0, low_open=True,
                                                                 unit=" of metres")
    half = step / 2
    for what, p in (("start", start), ("goal", goal)):
        if not square_free(occ, grid, float(p[0]), float(p[1]), 0.0):
            raise InvalidEndpointError(f"{what} ({p[0]:g}, {p[1]:g}) is off the map or inside an obstacle")
    if math.dist((float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))) <= START_IS_GOAL:
        # the start already is the goal: RRTConnect did not look, and joined its two trees by a detour (8.9 m)
        pts = np.array([[float(start[0]), float(start[1])], [float(goal[0]), float(goal[1])]])
        info = {"seed": int(seed), "solve_ms": 0.0, "ompl_planner": OMPL_PLANNERS[name], "validity_checks": 0,
                "stopped_by": "start_is_goal", "raw_length": 0.0}
        if simplify:
            info.update(simplify_ms=0.0, simplified_length=0.0, simplified_path=pts.tolist(), simplified_valid=True)
        return PlanResult(name, True, "reached", points=pts, length=0.0, expanded=0,
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    # re-seeding once OMPL's RNG exists works but logs an Error line: silence the log around it
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed))
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    space = ob.RealVectorStateSpace(2)
    space.setBounds(extent_bounds(grid))
    ss = og.SimpleSetup(space)
    checks = [0]
    free_at = square_checker(grid, half)

    def valid(s):
        checks[0] += 1
        return free_at(s[0], s[1])

    ss.setStateValidityChecker(valid)
    a = space.allocState()
    a[0], a[1] = float(start[0]), float(start[1])
    b = space.allocState()
    b[0], b[1] = float(goal[0]), float(goal[1])
    ss.setStartAndGoalStates(a, b)
    si = ss.getSpaceInformation()
    set_check_step(si, space, step)
    validator = segment_validator(ob, si, space, grid, half, checks)
    si.setMotionValidator(validator)
    p = getattr(og, OMPL_PLANNERS[name])(si)
    if range_ is not None and hasattr(p, "setRange"):
        p.setRange(float(range_))
    ss.setPlanner(p)
    budget = Budget(iterations, time_budget)
    if name == "prm":
        solved = ss.solve(float(time_limit))
    else:
        solved = ss.solve(ob.PlannerTerminationCondition(budget.stop))
    info = {"seed": int(seed), "solve_ms": ss.getLastPlanComputationTime() * 1e3, "ompl_planner": OMPL_PLANNERS[name],
            "validity_checks": checks[0], "stopped_by": "time_limit" if name == "prm" else budget.stopped_by}
    if not (bool(solved) and ss.haveExactSolutionPath()):
        return PlanResult(name, False, "timeout" if budget.timed_out else "no_path", expanded=checks[0],
                          time_ms=(time.perf_counter() - t0) * 1e3, info=info)
    path = ss.getSolutionPath()
    pts = np.array([[s[0], s[1]] for s in path.getStates()])
    info["raw_length"] = polyline_length(pts)
    ok = _path_valid(grid, pts)
    plan_ms = (time.perf_counter() - t0) * 1e3  # the simplification below is post-processing, not planning
    if simplify:
        t1 = time.perf_counter()
        ss.simplifySolution()
        simple = np.array([[s[0], s[1]] for s in ss.getSolutionPath().getStates()])
        info["simplify_ms"] = (time.perf_counter() - t1) * 1e3
        info["simplified_length"] = polyline_length(simple)
        info["simplified_path"] = simple.tolist()
        info["simplified_valid"] = _path_valid(grid, simple)
    return PlanResult(name, ok, "reached" if ok else "collided", points=pts, length=info["raw_length"],
                      expanded=info["validity_checks"], time_ms=plan_ms, info=info)
