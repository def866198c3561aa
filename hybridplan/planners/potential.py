"""Artificial potential fields: the classic APF, its traps, and the improved APF (IAPF).

Continuous-position planners (paper 000, section 3.1)
----------------------------------------------------
The robot is a point moving in fixed steps of ``step`` metres along the
resultant force

* attraction, eq. 2: ``F_att = k_att * (x_goal - x)`` (magnitude ``k_att * d``);
* repulsion, eqs. 3-5: from each obstacle boundary point ``i`` closer than
  the influence radius ``rho0``, ``F_rep_i = 1/2 k_rep (1/rho_i - 1/rho0)^2``
  along the unit vector from the point to the robot; eq. 4 sums them
  (``repulsion="boundary"``; each term is weighted by the cell size in
  metres, so the sum approximates a line integral along the obstacle edge and
  does not grow when the grid is refined), or ``repulsion="nearest"`` keeps
  only the nearest point (the textbook variant);
* eq. 6: ``F = F_att + F_rep``.

Obstacle boundary points are the centres of the obstacle squares of the grid
the robot senses (normally the dilated grid), measured to the nearest point of
each square; a bucket grid of cell size ``rho0`` finds the ones in range, so
no step loops over every obstacle cell.

The improved APF adds (paper 000, eqs. 7-10, Figs. 4-6):

* a steering limit ``theta1``: each step's heading change is clipped to
  ``+-theta1`` (an Ackermann car's front-wheel limit); the vehicle starts
  parallel to the x axis unless a start heading is given.  The paper allows
  "turning in place" besides normal driving: when the force points more than
  90 degrees away from the heading the robot turns by ``theta1`` without
  moving, instead of driving on into what repels it;
* the distance factor ``k_d`` in ``1/(k_d rho_i) - 1/rho0`` (eqs. 8-9):
  ``k_d = sin(phi) + m_d`` for ``phi`` in ``(0, theta)``, ``1 + m_d``
  otherwise.  The paper does not define ``phi`` or ``theta``.  Here ``phi`` is
  the angle between the repulsion's direction (obstacle to robot) and the
  attraction's (robot to goal), and ``theta = pi/2``: an obstacle behind the
  robot (``phi < theta``) pushes it on towards the goal with a factor below
  ``1 + m_d``, while an obstacle ahead of it or beside the goal gets
  ``k_d = 1 + m_d``, which shrinks its reach to ``rho0 / k_d`` so that a goal
  next to an obstacle stays reachable;
* a virtual target (Figs. 5-6): when the robot stops making progress, a
  temporary goal ``virtual_distance`` metres to the *left* of the direction
  to the goal attracts it instead, until it gets there (or ``window`` steps
  pass); then the real goal takes over again.

Every step is checked against the real obstacles (``collision_grid``):
a step whose segment enters an obstacle cell, or leaves the map, ends the run
as ``"collided"``.  The other outcomes are ``"reached"`` (within
``goal_tolerance`` of the goal, never otherwise), ``"stalled"`` (the force
vanishes, or no progress for ``window`` steps while the robot stays put or
wanders), ``"oscillating"`` (no progress while the heading keeps reversing over
a spread of several steps) and ``"max_steps"``.

Grid potentials (paper 003, eqs. 3-4)
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..checks import choice, number, whole
from ..exceptions import InvalidEndpointError, ParameterError
from ..world.grid import GridMap
from ..paths import polyline_length
from .result import PlanResult
from .warmup import register_warmup, warm_up
from ._potential_kernel import OUTCOMES, boundary_points, repulsion_force, run_field, segment_hits

__all__ = ["apf", "iapf", "apf_goal", "force_field", "OUTCOMES", "MAX_APF_STEPS", "FORCE_LAWS"]

#: The repulsion laws by the compiled core's codes: paper 000's (eqs. 3-5, 8-10) and paper 001's (eqs. 7, 10).
FORCE_LAWS = ("paper000", "paper001")


# ---------------------------------------------------------------------------
# Python entry points
# ---------------------------------------------------------------------------
def _check_point(grid: GridMap, occ: np.ndarray, p, what):
    try:
        x, y = (float(v) for v in p[:2])
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be a world point (x, y), got {p!r}") from None
    r, c = grid.world_to_cell((x, y))
    if not grid.in_bounds((r, c)):
        raise InvalidEndpointError(f"{what} ({x:g}, {y:g}) is off the map (extent {grid.extent})")
    if occ[r, c]:
        raise InvalidEndpointError(f"{what} ({x:g}, {y:g}) is inside an obstacle")
    return x, y


@register_warmup("potential field")
def _warm_kernels():
    """Load (or compile) the stepping core, so no run's time includes the JIT."""
    occ = np.zeros((2, 4), dtype=bool)
    occ[0, 0] = True
    g = GridMap(occ)
    for kw in ({}, {"theta1": 0.5, "m_d": 0.6, "n_virtual": 1}, {"max_curvature": 1.0}, {"law": 1, "eta": 0.5}):
        _potential_run("warm-up", g, (1.5, 1.5), (3.5, 1.5), **{**_WARM_ARGS, **kw})


#: The improved APF's default steering limit per step (eq. 7), radians.
THETA1 = math.radians(30)

#: The shortest step a continuous potential field may take (m), as for every motion-checking step.
MIN_STEP = 1e-3

#: The most steps a continuous potential-field run may take: its trajectory (and each moving obstacle's track)
#: is allocated for ``max_steps + 1`` poses before the run, so the bound is the memory bound.
MAX_APF_STEPS = 200_000

_WARM_ARGS = dict(k_att=1.0, k_rep=1.0, rho0=1.0, step=0.5, max_steps=4, goal_tolerance=None, repulsion="boundary",
                  collision_grid=None, window=2, start_heading=None, theta1=0.0, m_d=-1.0, theta=1.0,
                  n_virtual=0, virtual_distance=1.0, moving=(), max_curvature=None, law=0, eta=2.0,
                  brake=True, reverse=False)


def _potential_run(name, grid, start, goal, *, k_att, k_rep, rho0, step, max_steps, goal_tolerance,
                   repulsion, collision_grid, window, start_heading, theta1, m_d, theta, n_virtual,
                   virtual_distance, moving=(), sigma=0.0, speed=1.0, time_offset=0.0, max_curvature=None, law=0,
                   eta=2.0, brake=True, reverse=False):
    if name != "warm-up":
        warm_up("potential field")
    t0 = time.perf_counter()
    grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
    coll = grid if collision_grid is None else collision_grid
    if coll.shape != grid.shape or coll.resolution != grid.resolution or coll.origin != grid.origin:
        raise ParameterError("collision_grid must have the planning grid's shape, resolution and origin")
    for what, v in (("k_att", k_att), ("rho0", rho0), ("speed", speed)):
        number(v, what, low=0, low_open=True)
    number(step, "step", low=MIN_STEP, unit=" m")   # a step of 1e-300 m would move nowhere and call it a stall
    number(k_rep, "k_rep", low=0)
    number(sigma, "sigma", low=0)
    max_steps = whole(max_steps, "max_steps", low=1, high=MAX_APF_STEPS)   # the trajectory is allocated up front
    window = whole(window, "window", low=2)
    choice(repulsion, ("boundary", "nearest"), "repulsion")
    tol = step if goal_tolerance is None else number(goal_tolerance, "goal_tolerance", low=0, low_open=True)
    sx, sy = _check_point(grid, grid.occupancy, start, "start")
    gx, gy = _check_point(grid, grid.occupancy, goal, "goal")
    _check_point(grid, coll.occupancy, start, "start")
    _check_point(grid, coll.occupancy, goal, "goal")
    heading0 = float(start_heading) if start_heading is not None else (
        float(start[2]) if len(start) > 2 else 0.0)
    b = boundary_points(grid, rho0)
    traj = np.empty((int(max_steps) + 1, 3))
    virt = np.empty((max(int(n_virtual), 1), 2))
    times = float(time_offset) + np.arange(int(max_steps) + 1) * (step / speed)
    mpos = np.zeros((len(times), len(moving), 2))
    mvel = np.zeros_like(mpos)
    for j, m in enumerate(moving):
        mpos[:, j], mvel[:, j] = m.state(times)
    mrad = np.array([m.radius for m in moving], dtype=float)
    for j, m in enumerate(moving):
        if math.hypot(sx - mpos[0, j, 0], sy - mpos[0, j, 1]) <= m.radius:
            raise InvalidEndpointError(f"start ({sx:g}, {sy:g}) is inside moving obstacle {j} at time {times[0]:g} s")
    kappa = 0.0 if max_curvature is None else number(max_curvature, "max_curvature", low=0, low_open=True)
    stats = np.zeros(6, dtype=np.int64)
    code, n, used, hit = run_field(
        sx, sy, gx, gy, heading0, float(k_att), float(k_rep), float(rho0), float(step), int(max_steps), tol,
        int(window), repulsion == "nearest", float(theta1), float(m_d), float(theta), int(n_virtual),
        float(virtual_distance), b.points, b.start, b.origin[0], b.origin[1], b.bucket, b.nx, b.ny,
        grid.resolution / 2.0, grid.resolution, coll.occupancy, coll.origin[0], coll.origin[1],
        coll.resolution, traj, virt, mpos, mvel, mrad, float(sigma), float(speed), kappa, stats, int(law), float(eta),
        bool(brake), bool(reverse))
    pts = traj[: n + 1, :2]
    outcome = OUTCOMES[code]
    if outcome == "reached" and kappa == 0:
        # a point robot steps onto the goal; a car stops where it is, within the tolerance (a last
        # straight hop to the goal could be a corner or a reversal that it cannot drive).  The hop is a step like
        # any other, checked against the real obstacles: a goal tolerance of 40 m hopped through a wall
        if segment_hits(coll.occupancy, coll.origin[0], coll.origin[1], coll.resolution, traj[n, 0], traj[n, 1],
                        gx, gy):
            outcome, hit = "collided", 0
        else:
            pts = np.vstack([pts, [[gx, gy]]])
    info = {"k_att": k_att, "k_rep": k_rep, "rho0": rho0, "step": step, "repulsion": repulsion,
            "steps": int(n), "end": [float(pts[-1, 0]), float(pts[-1, 1])],
            "goal_distance": float(math.hypot(gx - traj[n, 0], gy - traj[n, 1])),
            "end_time": float(times[n]), "turns_in_place": int(stats[0]), "steps_at_steering_limit": int(stats[1]),
            "steps_with_force_behind": int(stats[2])}
    if law:
        info.update(force_law=FORCE_LAWS[int(law)], eta=eta)
    if kappa > 0:
        info.update(car=True, max_curvature=kappa, brake=bool(brake), reverse=bool(reverse),
                    braked_steps=int(stats[3]), stopped_steps=int(stats[4]), reversing_steps=int(stats[5]))
    if hit >= 0:
        info["collided_with"] = "static obstacle" if hit == 0 else f"moving obstacle {hit - 1}"
    if len(moving):
        info["moving_obstacles"] = len(moving)
        info["sigma"] = sigma
    if theta1 > 0 or m_d >= 0 or n_virtual > 0:
        info.update(theta1=theta1, m_d=m_d if m_d >= 0 else None, theta=theta,
                    virtual_targets=virt[:used].tolist())
    return PlanResult(name, outcome == "reached", outcome, points=pts, length=polyline_length(pts),
                      expanded=int(n), time_ms=(time.perf_counter() - t0) * 1e3, info=info,
                      arrays={"heading": traj[: n + 1, 2].copy(), "time": times[: n + 1],
                              "moving": mpos[: n + 1]})


def apf(grid, start, goal, *, k_att=1.0, k_rep=100.0, rho0=5.0, step=0.5, max_steps=2000,
        goal_tolerance=None, repulsion="boundary", collision_grid=None, window=40, moving=(), sigma=0.0,
        speed=1.0, time_offset=0.0) -> PlanResult:
    """Classic artificial potential field (paper 000, eqs. 2-6).

    Parameters
    ----------
    grid : GridMap
        The obstacles the robot senses (normally dilated by its radius).
    start, goal : (x, y)
        World points, metres.  A third number of ``start`` is ignored.
    k_att, k_rep : float
        Attraction and repulsion gains.
    rho0 : float
        Influence radius of an obstacle point, metres.
    step : float
        Metres per step; ``goal_tolerance`` defaults to one step.
    repulsion : {"boundary", "nearest"}
        Sum over the boundary points in range (eq. 4) or the nearest one only.
    collision_grid : GridMap, optional
        The real obstacles each step is checked against (default: ``grid``).
    window : int
        Steps without progress (the distance to the target not falling by a
        quarter step) after which the run ends as stalled or oscillating.
    moving : list of :class:`hybridplan.world.shapes.MovingDisc`
        Obstacles that move; their positions are re-read at every step, and
        running into one is the outcome ``"collided"`` (``info["collided_with"]``).
    sigma : float
        Gain of the relative-velocity repulsion of moving obstacles (paper 001, eq. 9).
    speed, time_offset : float
        The robot's speed (m/s; a step lasts ``step / speed`` s) and the clock at the start.

    Returns
    -------
    PlanResult
        ``points`` is the trajectory; ``expanded`` the number of steps;
        ``outcome`` one of :data:`OUTCOMES`; ``arrays["heading"]`` the
        heading (radians) after each step.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.planners.potential import apf
    >>> res = apf(GridMap(np.zeros((20, 40), dtype=bool)), (2.0, 10.0), (35.0, 10.0))
    >>> res.outcome, round(res.length, 2)
    ('reached', 33.0)
    """
    return _potential_run("apf", grid, start, goal, k_att=k_att, k_rep=k_rep, rho0=rho0, step=step,
                          max_steps=max_steps, goal_tolerance=goal_tolerance, repulsion=repulsion,
                          collision_grid=collision_grid, window=window, start_heading=None, theta1=0.0,
                          m_d=-1.0, theta=math.pi / 2, n_virtual=0, virtual_distance=0.0, moving=moving,
                          sigma=sigma, speed=speed, time_offset=time_offset)


def iapf(grid, start, goal, *, k_att=1.0, k_rep=100.0, rho0=5.0, step=0.5, max_steps=2000,
         goal_tolerance=None, repulsion="boundary", collision_grid=None, window=40,
         theta1=THETA1, m_d=0.6, theta=math.pi / 2, virtual_target=True, max_virtual=5,
         virtual_distance=None, start_heading=None, moving=(), sigma=0.0, speed=1.0,
         time_offset=0.0, max_curvature=None, brake=True, reverse=False) -> PlanResult:
    """Improved APF (paper 000, section 3.1): steering limit, distance factor, virtual target.

    Parameters are those of :func:`apf`, plus

    theta1 : float
        Largest heading change per step, radians (eq. 7); ``None`` or 0 for none.
    m_d : float
        The distance factor's constant (eq. 9; the paper takes 0.6); ``None``
        for the classic repulsion.
    theta : float
        Upper end of the angle range in which ``k_d = sin(phi) + m_d``.
    virtual_target : bool
        Set a virtual target on the robot's left when it stops making progress.
    max_virtual : int
        How many virtual targets a run may set.
    virtual_distance : float
        How far to the left, metres (default ``2 * rho0``).
    start_heading : float, optional
        Initial heading in radians (default: the start's third number, else 0,
        parallel to the x axis as the paper has it).
    max_curvature : float, optional
        Drive as an Ackermann car of this largest curvature (``1 / R_min``,
        1/m): each step is an arc of length ``step`` turning by at most
        ``step * max_curvature`` (the steering limit of eq. 7 then follows from
        the car: ``theta1`` is kept only where it is tighter, and since the
        bicycle model turns by ``step * tan(delta) / L`` per step,
        ``theta1 = step * tan(max_steer) / wheelbase``), and the car never
        turns in place: when the force points behind it, it drives on at full
        lock towards the force's side (``info["steps_with_force_behind"]``).
        A car's run that reaches the goal ends at its last arc, within
        ``goal_tolerance`` of the goal (``info["goal_distance"]``), so the
        whole path is drivable; a point robot's path ends on the goal.
        ``None`` (default): a point robot, which turns in place when the force
        points backwards (``info["turns_in_place"]`` counts them).
    brake : bool
        A car (``max_curvature`` given) drives, each step, only the part of
        its arc that keeps clear of ``collision_grid`` and the moving discs
        (in eighths of ``step``), and stops where none is: it makes no
        progress then, so the run ends ``"stalled"`` after ``window`` steps
        unless the way clears or a virtual target turns it (the paper's robot
        stops where its forces balance; a car that cannot brake, ``False``,
        drives every step in full and ends ``"collided"`` there instead).
        ``info`` counts ``braked_steps`` and ``stopped_steps``.
    reverse : bool
        A car that may back up (a Reeds-Shepp car): when the force points
        behind it, it reverses along an arc towards the force instead of
        driving on at full lock (``info["reversing_steps"]``).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.planners.potential import iapf
    >>> res = iapf(GridMap(np.zeros((20, 40), dtype=bool)), (2.0, 10.0, np.pi / 2), (35.0, 10.0))
    >>> res.outcome, res.length > 33.0          # it starts facing north and may turn 30 degrees a step
    ('reached', True)
    """
    theta1 = 0.0 if not theta1 else float(theta1)
    if theta1 < 0 or theta1 > math.pi:
        raise ParameterError(f"theta1 must be in [0, pi] radians, got {theta1!r}")
    if m_d is not None:
        number(m_d, "m_d (None for the classic repulsion)", low=0)
    vd = 2.0 * rho0 if virtual_distance is None else float(virtual_distance)
    if virtual_target:
        number(vd, "virtual_distance", low=0, low_open=True)
    return _potential_run("iapf", grid, start, goal, k_att=k_att, k_rep=k_rep, rho0=rho0, step=step,
                          max_steps=max_steps, goal_tolerance=goal_tolerance, repulsion=repulsion,
                          collision_grid=collision_grid, window=window, start_heading=start_heading,
                          theta1=theta1, m_d=-1.0 if m_d is None else float(m_d), theta=float(theta),
                          n_virtual=int(max_virtual) if virtual_target else 0, virtual_distance=vd,
                          moving=moving, sigma=sigma, speed=speed, time_offset=time_offset,
                          max_curvature=max_curvature, brake=brake, reverse=reverse)



def apf_goal(grid, start, goal, *, m=15.0, k=50.0, rho0=2.5, eta=2.0, step=0.2, max_steps=5000,
             goal_tolerance=None, repulsion="boundary", collision_grid=None, window=40, moving=(), sigma=15.0,
             speed=1.0, time_offset=0.0) -> PlanResult:
    """Paper 001's APF, whose repulsion fades with the distance to the goal (section 3.1, eqs. 3-10).

    The robot steps ``step`` metres along the resultant of

    * the attraction of eq. 4, ``m * rho_g`` towards the goal (``rho_g`` the
      robot's distance to it; the velocity term ``k_v1`` has no value in the
      paper's tables and is left out, the goal being still);
    * for each obstacle point at distance ``rho < rho0``, the force ``-grad U``
      of eq. 7's potential ``U = k/2 (1/rho - 1/rho0)^2 rho_g^eta``: eq. 10's
      two terms, ``k (1/rho - 1/rho0) rho_g^eta / rho^2`` away from the
      obstacle and ``eta/2 k (1/rho - 1/rho0)^2 rho_g^(eta-1)`` towards the
      goal.  Eq. 7 prints ``eta = 2``; Tables 2 and 3 give "the eta-th power of
      the robot and the target point" as 0.5.  Both terms vanish at the goal
      (for ``eta > 1``; for ``eta < 1`` the second grows and pulls towards it),
      so a goal beside an obstacle is the field's minimum, which the classic
      law (:func:`apf`) moves away from it;
    * for a moving obstacle that closes in (``alpha`` in ``(-pi/2, pi/2)``,
      eqs. 8-9), also ``sigma`` times its closing speed, away from it
      (``sigma`` is eq. 9's ``k_v2``, Table 1's "relative velocity repulsion
      constant").

    The defaults are paper 001's Table 1 (m = 15, k = 50, influence distance 2.5,
    sigma = 15, step 0.2).  Obstacle points, their bucketing and the sum over
    them (``repulsion``), the collision checks and the outcomes are those of
    :func:`apf`, which shares the compiled stepping core.

    Parameters
    ----------
    grid : GridMap
        The obstacles the robot senses (normally dilated by its radius).
    start, goal : (x, y)
        World points, metres.
    m : float
        Gravitational gain (eqs. 3-4; Table 1's m).
    k : float
        Repulsive field constant (eqs. 7 and 10; Table 1's k).
    rho0 : float
        Obstacle influence distance, metres (Table 1 calls it gamma).
    eta : float
        Power of the robot-goal distance in the repulsion (eq. 7: 2; Tables 2-3: 0.5).
    step, max_steps, goal_tolerance, repulsion, collision_grid, window, moving, speed, time_offset
        As in :func:`apf`.
    sigma : float
        Gain of the closing-speed repulsion of moving obstacles (eq. 9's ``k_v2``).

    Returns
    -------
    PlanResult
        As :func:`apf`'s; ``info["force_law"]`` is ``"paper001"`` and ``info["eta"]`` the power.

    Examples
    --------
    A goal 0.5 m in front of a wall: paper 001's law reaches it, the classic one stops short.

    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.planners.potential import apf, apf_goal
    >>> occ = np.zeros((20, 40), dtype=bool); occ[:, 30:] = True
    >>> g = GridMap(occ)
    >>> apf_goal(g, (5.0, 10.0), (29.5, 10.5)).outcome, apf(g, (5.0, 10.0), (29.5, 10.5), k_att=15, k_rep=50,
    ...                                                     rho0=2.5, step=0.2).outcome
    ('reached', 'stalled')
    """
    number(eta, "eta", low=0, low_open=True)
    return _potential_run("apf-goal", grid, start, goal, k_att=m, k_rep=k, rho0=rho0, step=step,
                          max_steps=max_steps, goal_tolerance=goal_tolerance, repulsion=repulsion,
                          collision_grid=collision_grid, window=window, start_heading=None, theta1=0.0,
                          m_d=-1.0, theta=math.pi / 2, n_virtual=0, virtual_distance=0.0, moving=moving,
                          sigma=sigma, speed=speed, time_offset=time_offset, law=1, eta=eta)


def force_field(grid: GridMap, goal, points, *, k_att=1.0, k_rep=100.0, rho0=5.0, repulsion="boundary",
                m_d=None, theta=math.pi / 2, law="paper000", eta=2.0):
    """The resultant force ``F_att + F_rep`` at world points, shape ``(N, 2)``, for arrows in figures.

    ``law="paper001"`` is the repulsion of :func:`apf_goal` (paper 001, eqs. 7 and 10) with the power ``eta``.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> occ = np.zeros((10, 10), dtype=bool); occ[5, 5] = True      # the square [5, 6] x [5, 6]
    >>> force_field(GridMap(occ), (7.0, 8.5), [(7.0, 5.5)], k_att=15, k_rep=50, rho0=2.5, repulsion="nearest",
    ...             law="paper001").round(6).tolist()              # 50*0.6*9 away, 50*0.36*3 + 15*3 towards the goal
    [[270.0, 99.0]]
    """
    choice(law, FORCE_LAWS, "law")
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    b = boundary_points(grid, rho0)
    gx, gy = float(goal[0]), float(goal[1])
    out = np.empty_like(pts)
    for i, (px, py) in enumerate(pts):
        rx, ry = repulsion_force(px, py, gx, gy, b.points, b.start, b.origin[0], b.origin[1], b.bucket, b.nx, b.ny,
                            grid.resolution / 2.0, grid.resolution, float(k_rep), float(rho0),
                            repulsion == "nearest", -1.0 if m_d is None else float(m_d), float(theta),
                            FORCE_LAWS.index(law), float(eta))
        out[i] = (k_att * (gx - px) + rx, k_att * (gy - py) + ry)
    return out

