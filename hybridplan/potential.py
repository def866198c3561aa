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
-------------------------------------
:func:`apf_grid` computes ``U = 1/2 k_att d_goal^2 + 1/2 k_rep (1/d_obs -
1/d0)^2`` on every cell (``d_obs`` from the exact clearance field) and walks
from the start to the lowest of the eight neighbours until the goal, or a cell
with no lower neighbour (a local minimum: ``"stalled"``).
"""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

from .exceptions import InvalidEndpointError, ParameterError
from .maps import GridMap
from .result import PlanResult, polyline_length

__all__ = ["apf", "iapf", "apf_grid", "attractive_potential", "repulsive_potential", "OUTCOMES",
           "force_field"]

#: Outcome names by the compiled core's codes.
OUTCOMES = ("reached", "stalled", "oscillating", "collided", "max_steps")
_REACHED, _STALLED, _OSCILLATING, _COLLIDED, _MAX_STEPS = range(5)


# ---------------------------------------------------------------------------
# The obstacle points the robot senses, binned for range queries
# ---------------------------------------------------------------------------
class _Boundary:
    """Centres of obstacle squares with a free 8-neighbour, in buckets of side ``bucket``."""

    def __init__(self, grid: GridMap, bucket: float):
        occ = grid.occupancy
        pad = np.pad(occ, 1, constant_values=True)
        free_nb = np.zeros(occ.shape, dtype=bool)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr or dc:
                    free_nb |= ~pad[1 + dr:1 + dr + occ.shape[0], 1 + dc:1 + dc + occ.shape[1]]
        cells = np.argwhere(occ & free_nb)
        pts = grid.cell_to_world(cells) if len(cells) else np.zeros((0, 2))
        x0, x1, y0, y1 = grid.extent
        self.bucket = float(max(bucket, grid.resolution))
        self.origin = (x0 - self.bucket, y0 - self.bucket)  # one bucket of margin all round
        self.nx = int(math.ceil((x1 - x0) / self.bucket)) + 2
        self.ny = int(math.ceil((y1 - y0) / self.bucket)) + 2
        bx = np.floor((pts[:, 0] - self.origin[0]) / self.bucket).astype(np.int64)
        by = np.floor((pts[:, 1] - self.origin[1]) / self.bucket).astype(np.int64)
        key = by * self.nx + bx
        order = np.argsort(key, kind="stable")
        self.points = np.ascontiguousarray(pts[order])
        self.start = np.searchsorted(key[order], np.arange(self.nx * self.ny + 1)).astype(np.int64)


def _boundary(grid: GridMap, rho0: float) -> _Boundary:
    key = ("apf_boundary", float(rho0))
    b = grid._cache.get(key)
    if b is None:
        b = grid._cache[key] = _Boundary(grid, rho0)
    return b


# ---------------------------------------------------------------------------
# Compiled core
# ---------------------------------------------------------------------------
@nb.njit(cache=True, error_model="numpy")
def _repulsion(px, py, gx, gy, pts, bstart, box, boy, bsize, nbx, nby, half, weight, k_rep, rho0,
               nearest, m_d, theta):
    """Repulsive force at (px, py): eqs. 3-5 (``m_d < 0``) or eqs. 8-10 (``m_d >= 0``)."""
    fx = 0.0
    fy = 0.0
    ix = int(math.floor((px - box) / bsize))
    iy = int(math.floor((py - boy) / bsize))
    best = rho0
    bex = 0.0
    bey = 0.0
    ax = gx - px
    ay = gy - py
    an = math.hypot(ax, ay)
    for by in range(max(iy - 1, 0), min(iy + 2, nby)):
        for bx in range(max(ix - 1, 0), min(ix + 2, nbx)):
            b = by * nbx + bx
            for k in range(bstart[b], bstart[b + 1]):
                # nearest point of the obstacle square centred at pts[k]
                qx = min(max(px, pts[k, 0] - half), pts[k, 0] + half)
                qy = min(max(py, pts[k, 1] - half), pts[k, 1] + half)
                dx = px - qx
                dy = py - qy
                rho = math.hypot(dx, dy)
                if rho >= rho0 or rho <= 0.0:
                    continue
                ex = dx / rho
                ey = dy / rho
                if nearest:
                    if rho < best:
                        best = rho
                        bex = ex
                        bey = ey
                    continue
                fx, fy = _add_term(fx, fy, ex, ey, rho, ax, ay, an, weight, k_rep, rho0, m_d, theta)
    if nearest and best < rho0:
        fx, fy = _add_term(fx, fy, bex, bey, best, ax, ay, an, 1.0, k_rep, rho0, m_d, theta)
    return fx, fy


@nb.njit(cache=True, inline="always")
def _add_term(fx, fy, ex, ey, rho, ax, ay, an, weight, k_rep, rho0, m_d, theta):
    kd = 1.0
    if m_d >= 0.0:  # distance factor, eq. 9: phi between repulsion and attraction
        cphi = (ex * ax + ey * ay) / an if an > 0.0 else 1.0
        phi = math.acos(min(max(cphi, -1.0), 1.0))
        kd = math.sin(phi) + m_d if 0.0 < phi < theta else 1.0 + m_d
    inv = 1.0 / (kd * rho) - 1.0 / rho0
    if inv <= 0.0:
        return fx, fy
    mag = 0.5 * k_rep * inv * inv * weight
    return fx + mag * ex, fy + mag * ey


@nb.njit(cache=True, error_model="numpy")
def _segment_hits(occ, ox, oy, res, x0, y0, x1, y1):
    """True if the segment enters an obstacle cell or leaves the map (sampled every res/4)."""
    h, w = occ.shape
    n = max(int(math.ceil(math.hypot(x1 - x0, y1 - y0) / (0.25 * res))), 1)
    for i in range(1, n + 1):
        t = i / n
        c = int(math.floor((x0 + t * (x1 - x0) - ox) / res))
        r = int(math.floor((y0 + t * (y1 - y0) - oy) / res))
        if r < 0 or r >= h or c < 0 or c >= w or occ[r, c]:
            return True
    return False


@nb.njit(cache=True, error_model="numpy")
def _run(sx, sy, gx, gy, heading0, k_att, k_rep, rho0, step, max_steps, tol, window, nearest,
         theta1, m_d, theta, n_virtual, virtual_distance,
         pts, bstart, box, boy, bsize, nbx, nby, half, weight,
         occ, ox, oy, res, traj, virt, mpos, mvel, mrad, sigma, speed):
    """Step the robot; returns (outcome, steps, virtual targets used, what was hit).

    ``mpos``/``mvel`` hold the moving discs' positions and velocities at
    each step (``(max_steps + 1, M, 2)``), ``mrad`` their radii; they repel
    like static points, plus ``sigma`` times the speed at which they close in
    (paper 001, eqs. 6 and 9).  The robot moves at ``speed`` m/s, so a step
    lasts ``step / speed`` seconds.  "What was hit": -1 nothing, 0 a static
    obstacle or the map's edge, ``j + 1`` moving disc ``j``.

    ``theta1 <= 0`` means no steering limit; ``m_d < 0`` the classic
    repulsion; ``n_virtual`` how many virtual targets may be set.
    ``traj`` receives the positions and headings (row 0 is the start),
    ``virt`` the virtual target points.
    """
    px = sx
    py = sy
    hd = heading0
    traj[0, 0] = px
    traj[0, 1] = py
    traj[0, 2] = hd
    tx = gx  # the point attracting the robot: the goal or a virtual target
    ty = gy
    used = 0
    on_virtual = False
    best = math.hypot(tx - px, ty - py)
    last_gain = 0
    n_moving = mrad.shape[0]
    vx = 0.0  # the robot's velocity, for the relative-velocity repulsion
    vy = 0.0
    for it in range(1, max_steps + 1):
        if math.hypot(gx - px, gy - py) <= tol:
            return _REACHED, it - 1, used, -1
        if on_virtual and (math.hypot(tx - px, ty - py) <= step or it - last_gain >= window):
            on_virtual = False  # the real goal takes over again
            tx = gx
            ty = gy
            best = math.hypot(tx - px, ty - py)
            last_gain = it
        fx = k_att * (tx - px)
        fy = k_att * (ty - py)
        rx, ry = _repulsion(px, py, tx, ty, pts, bstart, box, boy, bsize, nbx, nby, half, weight, k_rep,
                            rho0, nearest, m_d, theta)
        fx += rx
        fy += ry
        for j in range(n_moving):  # the moving discs where they are now
            dx = px - mpos[it - 1, j, 0]
            dy = py - mpos[it - 1, j, 1]
            dc = math.hypot(dx, dy)
            rho = dc - mrad[j]
            if rho >= rho0 or rho <= 0.0:
                continue
            ex = dx / dc
            ey = dy / dc
            fx, fy = _add_term(fx, fy, ex, ey, rho, tx - px, ty - py, math.hypot(tx - px, ty - py), 1.0,
                               k_rep, rho0, m_d, theta)
            closing = (mvel[it - 1, j, 0] - vx) * ex + (mvel[it - 1, j, 1] - vy) * ey
            if closing > 0.0:
                fx += sigma * closing * ex
                fy += sigma * closing * ey
        fn = math.hypot(fx, fy)
        stuck = fn <= 1e-12 * max(k_att, 1.0)
        if not stuck and it - last_gain >= window:
            stuck = True
        if stuck:
            if used < n_virtual and not on_virtual:
                # virtual target on the robot's left of the line to the goal (Fig. 5)
                ux = gx - px
                uy = gy - py
                un = math.hypot(ux, uy)
                tx = px - uy / un * virtual_distance
                ty = py + ux / un * virtual_distance
                virt[used, 0] = tx
                virt[used, 1] = ty
                used += 1
                on_virtual = True
                best = math.hypot(tx - px, ty - py)
                last_gain = it
                fx = k_att * (tx - px)
                fy = k_att * (ty - py)
                fn = math.hypot(fx, fy)
            else:
                return _classify(traj, it - 1, window, step), it - 1, used, -1
        want = math.atan2(fy, fx)
        move = step
        if theta1 > 0.0:  # steering limit, eq. 7
            turn = (want - hd + math.pi) % (2.0 * math.pi) - math.pi
            if abs(turn) > 0.5 * math.pi:
                move = 0.0  # the force points backwards: turn in place rather than drive on
            turn = min(max(turn, -theta1), theta1)
            hd = hd + turn
        else:
            hd = want
        nx = px + move * math.cos(hd)
        ny = py + move * math.sin(hd)
        if _segment_hits(occ, ox, oy, res, px, py, nx, ny):
            return _COLLIDED, it - 1, used, 0
        for j in range(n_moving):
            for f in (0.5, 1.0):  # midpoint and end of the step, the disc moving meanwhile
                cx = mpos[it - 1, j, 0] + f * (mpos[it, j, 0] - mpos[it - 1, j, 0])
                cy = mpos[it - 1, j, 1] + f * (mpos[it, j, 1] - mpos[it - 1, j, 1])
                if math.hypot(px + f * (nx - px) - cx, py + f * (ny - py) - cy) <= mrad[j]:
                    return _COLLIDED, it - 1, used, j + 1
        vx = (nx - px) / step * speed
        vy = (ny - py) / step * speed
        px = nx
        py = ny
        traj[it, 0] = px
        traj[it, 1] = py
        traj[it, 2] = hd
        d = math.hypot(tx - px, ty - py)
        if d < best - 0.25 * step:
            best = d
            last_gain = it
    if math.hypot(gx - px, gy - py) <= tol:
        return _REACHED, max_steps, used, -1
    return _MAX_STEPS, max_steps, used, -1


@nb.njit(cache=True)
def _classify(traj, n, window, step):
    """No progress for ``window`` steps: oscillating if the heading keeps reversing over a spread, else stalled."""
    lo = max(n - window, 0)
    cx = 0.0
    cy = 0.0
    for i in range(lo, n + 1):
        cx += traj[i, 0]
        cy += traj[i, 1]
    cx /= n + 1 - lo
    cy /= n + 1 - lo
    spread = 0.0
    for i in range(lo, n + 1):
        spread = max(spread, math.hypot(traj[i, 0] - cx, traj[i, 1] - cy))
    flips = 0
    for i in range(lo + 2, n + 1):
        ax = traj[i - 1, 0] - traj[i - 2, 0]
        ay = traj[i - 1, 1] - traj[i - 2, 1]
        bx = traj[i, 0] - traj[i - 1, 0]
        by = traj[i, 1] - traj[i - 1, 1]
        if ax * bx + ay * by < 0.0:  # the heading turned by more than 90 degrees
            flips += 1
    if spread >= 2.0 * step and flips * 4 >= window:
        return _OSCILLATING
    return _STALLED


# ---------------------------------------------------------------------------
# Python entry points
# ---------------------------------------------------------------------------
def _check_positive(**kw):
    for name, v in kw.items():
        if not (isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be a positive number, got {v!r}")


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


_WARM = False


def _warm_up():
    """Load (or compile) the stepping core once, so no run's time includes the JIT."""
    global _WARM
    if not _WARM:
        _WARM = True
        occ = np.zeros((2, 4), dtype=bool)
        occ[0, 0] = True
        g = GridMap(occ)
        for kw in ({}, {"theta1": 0.5, "m_d": 0.6, "n_virtual": 1}):
            _potential_run("warm-up", g, (1.5, 1.5), (3.5, 1.5), **{**_WARM_ARGS, **kw})


_WARM_ARGS = dict(k_att=1.0, k_rep=1.0, rho0=1.0, step=0.5, max_steps=4, goal_tolerance=None, repulsion="boundary",
                  collision_grid=None, window=2, start_heading=None, theta1=0.0, m_d=-1.0, theta=1.0,
                  n_virtual=0, virtual_distance=1.0, moving=())


def _potential_run(name, grid, start, goal, *, k_att, k_rep, rho0, step, max_steps, goal_tolerance,
                   repulsion, collision_grid, window, start_heading, theta1, m_d, theta, n_virtual,
                   virtual_distance, moving=(), sigma=0.0, speed=1.0, time_offset=0.0):
    if name != "warm-up":
        _warm_up()
    t0 = time.perf_counter()
    grid = grid if isinstance(grid, GridMap) else GridMap(np.asarray(grid))
    coll = grid if collision_grid is None else collision_grid
    if coll.shape != grid.shape or coll.resolution != grid.resolution or coll.origin != grid.origin:
        raise ParameterError("collision_grid must have the planning grid's shape, resolution and origin")
    _check_positive(k_att=k_att, rho0=rho0, step=step)
    if not (math.isfinite(k_rep) and k_rep >= 0):
        raise ParameterError(f"k_rep must be a number >= 0, got {k_rep!r}")
    if int(max_steps) != max_steps or max_steps < 1:
        raise ParameterError(f"max_steps must be a positive whole number, got {max_steps!r}")
    if int(window) != window or window < 2:
        raise ParameterError(f"window must be a whole number of steps >= 2, got {window!r}")
    if repulsion not in ("boundary", "nearest"):
        raise ParameterError(f"repulsion must be 'boundary' or 'nearest', got {repulsion!r}")
    tol = step if goal_tolerance is None else float(goal_tolerance)
    _check_positive(goal_tolerance=tol)
    sx, sy = _check_point(grid, grid.occupancy, start, "start")
    gx, gy = _check_point(grid, grid.occupancy, goal, "goal")
    _check_point(grid, coll.occupancy, start, "start")
    _check_point(grid, coll.occupancy, goal, "goal")
    heading0 = float(start_heading) if start_heading is not None else (
        float(start[2]) if len(start) > 2 else 0.0)
    _check_positive(speed=speed)
    if not (math.isfinite(sigma) and sigma >= 0):
        raise ParameterError(f"sigma must be a number >= 0, got {sigma!r}")
    b = _boundary(grid, rho0)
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
    code, n, used, hit = _run(
        sx, sy, gx, gy, heading0, float(k_att), float(k_rep), float(rho0), float(step), int(max_steps), tol,
        int(window), repulsion == "nearest", float(theta1), float(m_d), float(theta), int(n_virtual),
        float(virtual_distance), b.points, b.start, b.origin[0], b.origin[1], b.bucket, b.nx, b.ny,
        grid.resolution / 2.0, grid.resolution, coll.occupancy, coll.origin[0], coll.origin[1],
        coll.resolution, traj, virt, mpos, mvel, mrad, float(sigma), float(speed))
    pts = traj[: n + 1, :2]
    outcome = OUTCOMES[code]
    if outcome == "reached":
        pts = np.vstack([pts, [[gx, gy]]])
    info = {"k_att": k_att, "k_rep": k_rep, "rho0": rho0, "step": step, "repulsion": repulsion,
            "steps": int(n), "end": [float(pts[-1, 0]), float(pts[-1, 1])],
            "goal_distance": float(math.hypot(gx - traj[n, 0], gy - traj[n, 1])),
            "end_time": float(times[n])}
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
    moving : list of :class:`hybridplan.scene.MovingDisc`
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
    >>> from hybridplan.maps import GridMap
    >>> from hybridplan.potential import apf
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
         theta1=math.radians(30), m_d=0.6, theta=math.pi / 2, virtual_target=True, max_virtual=5,
         virtual_distance=None, start_heading=None, moving=(), sigma=0.0, speed=1.0,
         time_offset=0.0) -> PlanResult:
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

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap
    >>> from hybridplan.potential import iapf
    >>> res = iapf(GridMap(np.zeros((20, 40), dtype=bool)), (2.0, 10.0, np.pi / 2), (35.0, 10.0))
    >>> res.outcome, res.length > 33.0          # it starts facing north and may turn 30 degrees a step
    ('reached', True)
    """
    theta1 = 0.0 if not theta1 else float(theta1)
    if theta1 < 0 or theta1 > math.pi:
        raise ParameterError(f"theta1 must be in [0, pi] radians, got {theta1!r}")
    if m_d is not None and not (math.isfinite(m_d) and m_d >= 0):
        raise ParameterError(f"m_d must be a number >= 0 (or None for the classic repulsion), got {m_d!r}")
    vd = 2.0 * rho0 if virtual_distance is None else float(virtual_distance)
    if virtual_target:
        _check_positive(virtual_distance=vd)
    return _potential_run("iapf", grid, start, goal, k_att=k_att, k_rep=k_rep, rho0=rho0, step=step,
                          max_steps=max_steps, goal_tolerance=goal_tolerance, repulsion=repulsion,
                          collision_grid=collision_grid, window=window, start_heading=start_heading,
                          theta1=theta1, m_d=-1.0 if m_d is None else float(m_d), theta=float(theta),
                          n_virtual=int(max_virtual) if virtual_target else 0, virtual_distance=vd,
                          moving=moving, sigma=sigma, speed=speed, time_offset=time_offset)


# ---------------------------------------------------------------------------
# Paper 003: potentials on the grid
# ---------------------------------------------------------------------------
def attractive_potential(grid: GridMap, goal, k_att: float) -> np.ndarray:
    """``U_att = 1/2 k_att d_goal^2`` at every cell centre (paper 003, eq. 3)."""
    rows, cols = np.indices(grid.shape)
    xy = grid.cell_to_world(np.stack([rows.ravel(), cols.ravel()], axis=1))
    d2 = ((xy - np.asarray(goal[:2], dtype=float)) ** 2).sum(axis=1)
    return (0.5 * k_att * d2).reshape(grid.shape)


def repulsive_potential(grid: GridMap, k_rep: float, d0: float) -> np.ndarray:
    """``U_rep = 1/2 k_rep (1/d_obs - 1/d0)^2`` within ``d0`` of an obstacle (paper 003, eq. 4).

    ``d_obs`` is the exact clearance field; obstacle cells get ``inf``.
    """
    d = grid.clearance
    with np.errstate(divide="ignore"):
        u = np.where(d <= d0, 0.5 * k_rep * (1.0 / d - 1.0 / d0) ** 2, 0.0)
    u[grid.occupancy] = np.inf
    return u


def force_field(grid: GridMap, goal, points, *, k_att=1.0, k_rep=100.0, rho0=5.0, repulsion="boundary",
                m_d=None, theta=math.pi / 2):
    """The resultant force ``F_att + F_rep`` at world points, shape ``(N, 2)``, for arrows in figures."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    b = _boundary(grid, rho0)
    gx, gy = float(goal[0]), float(goal[1])
    out = np.empty_like(pts)
    for i, (px, py) in enumerate(pts):
        rx, ry = _repulsion(px, py, gx, gy, b.points, b.start, b.origin[0], b.origin[1], b.bucket, b.nx, b.ny,
                            grid.resolution / 2.0, grid.resolution, float(k_rep), float(rho0),
                            repulsion == "nearest", -1.0 if m_d is None else float(m_d), float(theta))
        out[i] = (k_att * (gx - px) + rx, k_att * (gy - py) + ry)
    return out


@nb.njit(cache=True)
def _descend(u, start, goal, max_steps):
    h, w = u.shape
    r, c = start
    path = np.empty((max_steps + 1, 2), dtype=np.int64)
    path[0, 0] = r
    path[0, 1] = c
    for it in range(1, max_steps + 1):
        if r == goal[0] and c == goal[1]:
            return path[:it], _REACHED
        best = u[r, c]
        br = -1
        bc = -1
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr = r + dr
                nc = c + dc
                if (dr or dc) and 0 <= nr < h and 0 <= nc < w and u[nr, nc] < best:
                    if dr and dc and (not np.isfinite(u[r, nc]) or not np.isfinite(u[nr, c])):
                        continue  # no corner cutting
                    best = u[nr, nc]
                    br = nr
                    bc = nc
        if br < 0:
            return path[:it], _STALLED
        r = br
        c = bc
        path[it, 0] = r
        path[it, 1] = c
    if r == goal[0] and c == goal[1]:
        return path, _REACHED
    return path, _MAX_STEPS


_WARM_DESCEND = False


def _warm_descend():
    global _WARM_DESCEND
    _WARM_DESCEND = True
    _descend(np.array([[1.0, 0.0]]), np.array([0, 0]), np.array([0, 1]), 2)


def apf_grid(grid: GridMap, start, goal, *, k_att=1.0, k_rep=1.0, d0=0.5, max_steps=100000) -> PlanResult:
    """Steepest descent on the grid potential of paper 003 (eqs. 3-4).

    ``start`` and ``goal`` are cells ``(row, col)``.  Each step goes to the
    eight-neighbour with the lowest ``U_att + U_rep`` (no corner cutting); a
    cell with no lower neighbour that is not the goal ends the run as
    ``"stalled"``.  The potential is ``result.arrays["potential"]``.
    """
    if not _WARM_DESCEND:
        _warm_descend()
    t0 = time.perf_counter()
    start = grid.check_free(start, "start")
    goal = grid.check_free(goal, "goal")
    _check_positive(k_att=k_att, d0=d0)
    if not (math.isfinite(k_rep) and k_rep >= 0):
        raise ParameterError(f"k_rep must be a number >= 0, got {k_rep!r}")
    u = attractive_potential(grid, grid.cell_to_world(goal), k_att) + repulsive_potential(grid, k_rep, d0)
    cells, code = _descend(u, np.array(start), np.array(goal), int(max_steps))
    pts = grid.cell_to_world(cells)
    outcome = OUTCOMES[code]
    return PlanResult("apf-grid", outcome == "reached", outcome, cells=cells, points=pts,
                      length=polyline_length(pts), expanded=len(cells) - 1,
                      time_ms=(time.perf_counter() - t0) * 1e3,
                      info={"k_att": k_att, "k_rep": k_rep, "d0": d0}, arrays={"potential": u})
