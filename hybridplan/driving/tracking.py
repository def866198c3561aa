"""Does the car get there when it follows the path?  Path tracking on the kinematic bicycle model.

A planner's polyline or a smoothed curve's samples is followed by a feedback
controller steering a simulated vehicle at constant speed: does it reach the
goal, does its footprint hit a real obstacle, how far off the path does it run.

The model (rear-axle reference point, wheelbase ``L``, steering angle ``delta``,
speed ``v``; the kinematic bicycle model of Rajamani, *Vehicle Dynamics and
Control*, sec. 2.2, with the slip angle at the rear axle zero)::

    x' = v cos(theta),   y' = v sin(theta),   theta' = v tan(delta) / L,   |delta| <= max_steer

is integrated with a fixed step ``dt``, the steering held constant over each
step (zero-order hold), by the **exact arc step**: with ``kappa = tan(delta) /
L`` the rear axle moves along a circular arc of length ``v dt`` (a straight
line when ``kappa = 0``), so the integrator adds no error of its own.

Vehicles (:class:`~hybridplan.world.vehicle.Vehicle`):

* an Ackermann car given by ``wheelbase`` and ``max_steer_deg`` uses them;
* an Ackermann car given by ``min_turning_radius`` only gets a **nominal
  wheelbase** (``0.6 * length`` with a rectangular footprint, else ``1.2 *
  radius`` -- a car about as long as its footprint disc, its axles 60 % of
  that apart -- else 1 m; or the ``wheelbase=`` keyword) and ``max_steer =
  atan(L / R_min)``, so that its turning radius is exactly ``R_min``.  The
  driven path depends on ``L`` only through the controllers (Stanley's front
  axle); the curvature limit is ``1 / R_min`` whatever ``L`` is;
* a point or differential-drive robot is a **unicycle**: no steering limit
  (the equivalent steering is capped at 89 degrees only to keep ``tan``
  finite), its turn rate ``|theta'|`` limited to ``max_turn_rate`` (default
  ``2 pi`` rad/s: one full turn a second, "very large" for a robot at walking
  speed); the nominal wheelbase is only the controllers' lever arm.

Controllers (both clipped to the steering limit):

``"pure-pursuit"`` (Coulter 1992)
    look-ahead ``L_d = min(lookahead_gain * v + lookahead_min,
    lookahead_max)``; the target is the first point along the path, ahead of
    the rear axle's progress, at distance ``L_d`` from the rear axle; the
    steering puts the car on the circle through it, ``delta = atan(2 L
    sin(alpha) / L_d)`` (``alpha``: the target's bearing from the heading; for
    a target behind the car, ``|alpha| > 90 deg``, the full turn towards it).
    On a circle the car can drive, the circle through the target *is* the
    path: no steady-state offset.
``"stanley"`` (Hoffmann et al. 2007; Thrun et al. 2006)
    ``delta = psi + atan(gain * e / (v + softening))``, ``psi`` the path's
    heading at the point nearest the *front* axle minus the car's heading,
    ``e`` the front axle's cross-track error (positive to the right of the
    path).  On a circle of radius ``R`` it settles with the front axle on the
    path, the rear axle inside it by ``R - sqrt(R^2 - L^2)``.

The path is extended past its goal along its last segment (for look-ahead
only).  The run ends when the rear axle crosses the goal line (through the
goal, across the last segment): within ``goal_tolerance`` of the goal
("reached"), farther ("missed": the car got to the end off the path, and only
drives away from it after); when the footprint touches a real obstacle
("collided"); or at ``max_time`` ("timeout").  Forward driving only: a path
with cusps is not tracked backwards.

Examples
--------
>>> from hybridplan.world.vehicle import Vehicle
>>> from hybridplan.driving.tracking import track
>>> car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=1.0)
>>> run = track([(0, 0), (10, 0)], car, speed=2.0, dt=0.05)
>>> run["outcome"], round(run["time_s"], 2), run["max_lateral_error"] < 1e-9, run["trajectory"].shape
('reached', 5.0, True, (101, 3))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import choice, number
from ..exceptions import ParameterError
from ..world.collision import CollisionModel
from ..world.dilation import point_clearance
from ..world.vehicle import Vehicle
from ._tracking_kernel import TIMEOUT, bicycle_step, drive

__all__ = ["track", "bicycle_model", "bicycle_step", "BicycleModel", "CONTROLLERS", "GAINS",
           "DEFAULT_GOAL_TOLERANCE", "lateral_errors"]

#: The controllers :func:`track` knows.
CONTROLLERS = ("pure-pursuit", "stanley")
#: Each controller's gains: name -> (default, unit, allowed range as ``number()`` keywords).
GAINS = {
    "pure-pursuit": {"lookahead_gain": (0.5, "s", {"low": 0}),
                     "lookahead_min": (1.5, "m", {"low": 0, "low_open": True}),
                     "lookahead_max": (10.0, "m", {"low": 0, "low_open": True})},
    "stanley": {"gain": (1.0, "1/s", {"low": 0, "low_open": True}),
                "softening": (0.1, "m/s", {"low": 0, "low_open": True})},
}
#: Metres: the default distance from the goal within which crossing the goal line counts as reaching it.
DEFAULT_GOAL_TOLERANCE = 0.5
_UNICYCLE_STEER = math.radians(89.0)
_CHUNK = 256         # poses checked at once for a collision
_MAX_STEPS = 2_000_000


@dataclass(frozen=True)
class BicycleModel:
    """The kinematic model a :class:`Vehicle` is simulated with: ``wheelbase`` (m; ``nominal`` when chosen
    here), ``max_steer`` (rad), ``max_turn_rate`` (rad/s, ``inf`` for a car), ``unicycle`` (point, diff-drive)."""

    wheelbase: float
    max_steer: float
    max_turn_rate: float
    unicycle: bool
    nominal: bool

    def to_dict(self) -> dict:
        return {"model": "unicycle" if self.unicycle else "bicycle", "wheelbase": self.wheelbase,
                "nominal_wheelbase": self.nominal, "max_steer_deg": math.degrees(self.max_steer),
                "max_turn_rate": None if math.isinf(self.max_turn_rate) else self.max_turn_rate,
                "integrator": "exact arc (zero-order hold on the steering)"}


def bicycle_model(vehicle: Vehicle, *, wheelbase=None, max_turn_rate=None) -> BicycleModel:
    """The :class:`BicycleModel` of ``vehicle`` (nominal wheelbase rule in the module docstring).

    Examples
    --------
    >>> from hybridplan.world.vehicle import Vehicle
    >>> m = bicycle_model(Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 2.0}, radius=1.0))
    >>> round(m.wheelbase, 3), round(m.wheelbase / math.tan(m.max_steer), 3), m.nominal
    (1.2, 2.0, True)
    """
    if not isinstance(vehicle, Vehicle):
        raise ParameterError(f"vehicle must be a hybridplan Vehicle, got {type(vehicle).__name__}")
    if wheelbase is not None:
        wheelbase = number(wheelbase, "wheelbase", low=0, low_open=True, unit=" of metres")
        if vehicle.wheelbase is not None and wheelbase != vehicle.wheelbase:
            raise ParameterError(f"wheelbase={wheelbase!r}: the vehicle has its own wheelbase "
                                 f"({vehicle.wheelbase:g} m); leave wheelbase out")
    nominal = vehicle.wheelbase is None and wheelbase is None
    if vehicle.wheelbase is not None:
        L = vehicle.wheelbase
    elif wheelbase is not None:
        L = wheelbase
    elif vehicle.has_rectangle:
        L = 0.6 * vehicle.length
    elif vehicle.radius > 0:
        L = 1.2 * vehicle.radius
    else:
        L = 1.0
    if vehicle.model == "ackermann":
        if max_turn_rate is not None:
            raise ParameterError("max_turn_rate applies to point and diff-drive robots; "
                                 "an Ackermann car is limited by its steering")
        steer = math.radians(vehicle.max_steer_deg) if vehicle.max_steer_deg is not None \
            else math.atan(L / vehicle.min_turning_radius)
        return BicycleModel(L, steer, math.inf, False, nominal)
    rate = 2 * math.pi if max_turn_rate is None else number(max_turn_rate, "max_turn_rate", low=0, low_open=True,
                                                            unit=" of rad/s")
    return BicycleModel(L, _UNICYCLE_STEER, rate, True, nominal)


def _segments(pts: np.ndarray, extension: float) -> np.ndarray:
    """The path's segments plus a straight extension past the goal, one row each for the kernel's queries:
    start x, y; direction x, y (the whole segment); length; arc length at the start."""
    last = pts[-1] - pts[-2]
    ext = np.vstack([pts, pts[-1] + extension * last / np.hypot(*last)])
    d = np.diff(ext, axis=0)
    n = np.hypot(d[:, 0], d[:, 1])
    return np.column_stack([ext[:-1], d, n, np.r_[0.0, np.cumsum(n)[:-1]]])


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest of the segments ``a[k] b[k]``."""
    ab = b - a
    den = np.maximum((ab * ab).sum(axis=1), 1e-300)
    t = np.clip(((p[:, None, :] - a) * ab).sum(axis=2) / den, 0.0, 1.0)
    near = a + t[..., None] * ab
    return np.hypot(p[:, None, 0] - near[..., 0], p[:, None, 1] - near[..., 1]).min(axis=1)


def lateral_errors(points, path, upper=None, chunk: int = 64) -> np.ndarray:
    """Distance from each point to the polyline ``path`` (exact; only nearby segments are measured).

    ``upper`` (optional) bounds each distance from above (e.g. the distance
    to some point of the path); segments whose bounding box lies farther than
    it from a chunk of points cannot be nearest and are skipped.

    Examples
    --------
    >>> lateral_errors([(1, 1), (3, 0)], [(0, 0), (2, 0)]).tolist()
    [1.0, 1.0]
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))[:, :2]
    line = np.asarray(path, dtype=float)[:, :2]
    a, b = line[:-1], line[1:]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    if upper is None:
        upper = np.hypot(*(p - line[0]).T)
    out = np.empty(len(p))
    for k in range(0, len(p), chunk):
        q, r = p[k:k + chunk], float(np.max(upper[k:k + chunk]))
        near = np.all((hi >= q.min(axis=0) - r) & (lo <= q.max(axis=0) + r), axis=1)
        out[k:k + chunk] = _segment_distance(q, a[near], b[near])
    return out


def _path_points(path) -> np.ndarray:
    if hasattr(path, "points") and not isinstance(path, np.ndarray):   # a PlanResult
        path = path.points
    elif hasattr(path, "curve") and not isinstance(path, np.ndarray):  # a SmoothResult
        path = path.curve
    try:
        arr = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"path must be an (N, 2) array of world points, got {type(path).__name__}") from None
    if arr.ndim != 2 or arr.shape[1] < 2 or not np.isfinite(arr[:, :2]).all():
        raise ParameterError(f"path must be a finite (N, 2) array of world points, got shape {arr.shape}")
    pts = arr[:, :2][np.r_[True, np.hypot(*np.diff(arr[:, :2], axis=0).T) > 1e-12]] if len(arr) else arr[:, :2]
    if len(pts) < 2:
        raise ParameterError(f"path must have at least 2 distinct points, got {len(pts)}")
    return pts


def _gains(controller: str, gains: dict) -> dict:
    table = GAINS[controller]
    other = {k for c, t in GAINS.items() if c != controller for k in t}
    out = {}
    for k in gains:
        if k not in table:
            why = "is a gain of another controller" if k in other else "is not an argument of track()"
            raise ParameterError(f"{k!r} {why}; {controller} takes {', '.join(table)}")
    for k, (default, unit, rng) in table.items():
        out[k] = number(gains.get(k, default), k, unit=f" of {unit}", **rng)
    if controller == "pure-pursuit" and out["lookahead_max"] < out["lookahead_min"]:
        raise ParameterError(f"lookahead_max must be >= lookahead_min ({out['lookahead_min']:g} m), "
                             f"got {out['lookahead_max']!r}")
    return out


def _collision_checker(vehicle: Vehicle, clearance_fn, collision_grid, collision=None):
    """A function of (M, 3) poses -> index of the first colliding pose or -1; None without obstacles."""
    if collision is not None:
        if not isinstance(collision, CollisionModel):
            raise ParameterError(f"collision must be a CollisionModel, got {type(collision).__name__}")
        return collision.first_collision
    if clearance_fn is None and collision_grid is None:
        return None
    if clearance_fn is not None and not callable(clearance_fn):
        raise ParameterError(f"clearance_fn must be callable (points -> distances), got {clearance_fn!r}")
    if collision_grid is not None and not hasattr(collision_grid, "blocked"):
        raise ParameterError(f"collision_grid must be a GridMap, got {type(collision_grid).__name__}")
    if collision_grid is not None:  # the collision model: the footprint against the real obstacle squares
        model = CollisionModel(collision_grid, vehicle.footprint)
        return model.first_collision
    if vehicle.footprint.kind != "disc":
        raise ParameterError("a rectangular or polygonal footprint is checked against a collision grid; pass "
                             "collision_grid")
    fn = clearance_fn if clearance_fn is not None else (lambda pts: point_clearance(collision_grid, pts))
    r = vehicle.radius

    def check(poses):
        d = np.asarray(fn(poses[:, :2]), dtype=float)
        hit = (d <= 0) | (d < r - 1e-9)   # inside an obstacle, or the disc overlapping it
        return int(np.argmax(hit)) if hit.any() else -1
    return check


def track(path, vehicle: Vehicle, *, controller: str = "pure-pursuit", speed: float = 1.0, dt: float = 0.05,
          clearance_fn=None, collision_grid=None, goal_tolerance=None, max_time=None, start_heading=None,
          wheelbase=None, max_turn_rate=None, collision=None, **gains) -> dict:
    """Drive ``vehicle`` along ``path`` with a path-tracking controller; report where it went.

    Parameters
    ----------
    path : (N, 2) array, PlanResult or SmoothResult
        World points: a planner's polyline or a curve's samples (extra
        columns, e.g. headings, are ignored; repeated points dropped).
    vehicle : Vehicle
        :class:`~hybridplan.world.vehicle.Vehicle` (``scene.vehicle``).
    controller : {"pure-pursuit", "stanley"}
    speed : float
        Constant forward speed, m/s (> 0).
    dt : float
        Time step, s (in (0, 1]).
    clearance_fn : callable, optional
        ``(N, 2)`` points -> distance to the real obstacles (``scene.clearance``):
        the footprint disc collides where it is below ``vehicle.radius``.
    collision_grid : GridMap, optional
        The real obstacles as cells: a rectangular footprint is checked by
        sampling it (boundary and inside, every half cell) against
        :meth:`GridMap.blocked` (off the map counts as blocked).  Without either
        map no collision is checked.
    goal_tolerance : float, optional
        Metres (default :data:`DEFAULT_GOAL_TOLERANCE`).
    max_time : float, optional
        Seconds (default ``3 * path_length / speed + 10``).
    start_heading : float, optional
        Radians (default: the first segment's direction).  The run starts at the path's first point.
    wheelbase : float, optional
        Nominal wheelbase for a vehicle without one.
    max_turn_rate : float, optional
        rad/s, for point and diff-drive robots (default ``2 pi``).
    **gains
        Pure pursuit: ``lookahead_gain`` (s, 0.5), ``lookahead_min`` (m, 1.5),
        ``lookahead_max`` (m, 10); Stanley: ``gain`` (1/s, 1.0),
        ``softening`` (m/s, 0.1).

    Returns
    -------
    dict
        ``reached``, ``collided`` (bool), ``outcome`` (``"reached"``,
        ``"collided"``, ``"missed"``, ``"timeout"``); ``max_lateral_error`` and
        ``mean_lateral_error`` (m: rear axle to the path polyline, over every
        state); ``time_s``; ``trajectory`` ((N, 3): x, y, heading; row 0 the
        start; the last step cut short to end on the goal line); ``steering``
        ((N - 1,) rad: each step's steering, for a unicycle ``atan(L kappa)``);
        ``curvature`` ((N - 1,) 1/m); ``lateral_error`` ((N,) m);
        ``first_collision`` (``[x, y]`` of the rear axle, or ``None``);
        ``path_length`` (m); ``controller``; ``gains``; ``model``
        (:meth:`BicycleModel.to_dict`); ``footprint``.
    """
    pts = _path_points(path)
    model = bicycle_model(vehicle, wheelbase=wheelbase, max_turn_rate=max_turn_rate)
    choice(controller, CONTROLLERS, "controller")
    g = _gains(controller, gains)
    v = number(speed, "speed", low=0, low_open=True, unit=" of m/s")
    dt = number(dt, "dt", low=0, high=1, low_open=True, unit=" of seconds")
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    tol = DEFAULT_GOAL_TOLERANCE if goal_tolerance is None else number(
        goal_tolerance, "goal_tolerance", low=0, low_open=True, unit=" of metres")
    t_max = 3 * length / v + 10 if max_time is None else number(max_time, "max_time", low=0, low_open=True,
                                                                unit=" of seconds")
    n_steps = int(math.ceil(t_max / dt - 1e-9))
    if n_steps > _MAX_STEPS:
        raise ParameterError(f"max_time / dt must be at most {_MAX_STEPS} steps, got {n_steps}")
    first = pts[1] - pts[0]
    th0 = math.atan2(first[1], first[0]) if start_heading is None else number(start_heading, "start_heading",
                                                                              unit=" of radians")
    checker = _collision_checker(vehicle, clearance_fn, collision_grid, collision)
    L, limit = model.wheelbase, model.max_steer
    Ld = min(g["lookahead_gain"] * v + g["lookahead_min"], g["lookahead_max"]) if controller == "pure-pursuit" \
        else 0.0
    seg = _segments(pts, extension=2 * (Ld + L) + 4 * v * dt + 1.0)
    # arc searched ahead of the last progress point: enough to follow the car, short enough for loops
    window = max(Ld, L, 1.0) + 10 * v * dt
    goal = np.r_[pts[-1], seg[len(pts) - 2, 2:4] / seg[len(pts) - 2, 4]]
    traj, steer, curv, upper, end, t_last = drive(
        seg, len(pts) - 1, goal, np.array([pts[0, 0], pts[0, 1], th0]), controller == "pure-pursuit", Ld,
        g.get("gain", 0.0), g.get("softening", 0.0), L, limit, model.max_turn_rate, v, dt, window, n_steps)
    outcome = "timeout" if end == TIMEOUT else "reached" if math.hypot(*(traj[-1, :2] - pts[-1])) <= tol \
        else "missed"
    hit_at = -1
    if checker is not None:  # the controller does not see obstacles: the run ends at the first hit
        for k in range(0, len(traj), _CHUNK):
            j = checker(traj[k:k + _CHUNK])
            if j >= 0:
                hit_at, outcome = k + j, "collided"
                traj, steer, curv, upper = traj[: hit_at + 1], steer[:hit_at], curv[:hit_at], upper[: hit_at + 1]
                break
    lateral = lateral_errors(traj, pts, upper + 1e-9)
    fp = vehicle.footprint.to_dict()
    return {
        "reached": outcome == "reached", "collided": outcome == "collided", "outcome": outcome,
        "max_lateral_error": float(lateral.max()), "mean_lateral_error": float(lateral.mean()),
        "time_s": (len(traj) - 2) * dt + t_last if hit_at < 0 and len(traj) > 1 else (len(traj) - 1) * dt,
        "trajectory": traj, "steering": steer,
        "curvature": curv, "lateral_error": lateral,
        "first_collision": traj[hit_at, :2].tolist() if hit_at >= 0 else None, "path_length": length,
        "controller": controller, "speed": v, "dt": dt, "goal_tolerance": tol,
        "gains": dict(g, lookahead=Ld) if controller == "pure-pursuit" else g,
        "model": model.to_dict(), "footprint": fp,
    }
