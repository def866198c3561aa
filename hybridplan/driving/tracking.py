"""Does the car get there when it follows the path?  Path tracking on the kinematic bicycle model.

A planner's path or a smoothed curve is followed by a feedback controller
steering a simulated vehicle, forward and in reverse: does it reach the goal,
does its footprint hit a real obstacle, how far off the path does it run.

The model (rear-axle reference point, wheelbase ``L``, steering angle ``delta``,
signed speed ``v``; the kinematic bicycle model of Rajamani, *Vehicle Dynamics
and Control*, sec. 2.2, with the slip angle at the rear axle zero)::

    x' = v cos(theta),   y' = v sin(theta),   theta' = v tan(delta) / L,   |delta| <= max_steer

is integrated with a fixed step ``dt``, the steering held constant over each
step (zero-order hold), by the **exact arc step**: with ``kappa = tan(delta) /
L`` the rear axle moves along a circular arc of signed length ``s`` (a
straight line when ``kappa = 0``), so the integrator adds no error of its own.
The speed is a state too: it changes at most by ``max_accel`` / ``max_decel``
(m/s^2), constant over a step, so ``s = (v_0 + v_1) dt / 2`` exactly; it comes
to rest at each cusp and pulls away again.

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

The path is cut at its cusps into pieces (:mod:`.path_pieces`: from the
directions a car-like planner gives, else the headings, else the geometry);
each is driven in its direction, by the controller of :mod:`.controllers`
(pure pursuit, Stanley, Regulated Pure Pursuit; what each does in reverse is
derived there).  A piece is extended past its end along its last segment (for
look-ahead only).  At the end of a piece that is not the last the car stops
(:func:`~hybridplan.driving._tracking_kernel.speed_step` brakes it to rest on
the cusp) and goes on with the next one once it is at rest within
``cusp_tolerance`` of the cusp, or past the cusp's line.  The run ends when
the rear axle crosses the goal line (through the goal, across the last
segment): within ``goal_tolerance`` of the goal ("reached"), farther
("missed": the car got to the end off the path); when the footprint touches a
real obstacle ("collided"); when Regulated Pure Pursuit's look-ahead arc met
one and the car stopped before it ("blocked"); or at ``max_time``
("timeout").

The footprint along the driven trajectory is judged by the one collision model
(:class:`~hybridplan.world.collision.CollisionModel`): the first state whose
footprint collides ends the run there, and the report gives the footprint's
clearance at every state.

Examples
--------
>>> from hybridplan.world.vehicle import Vehicle
>>> from hybridplan.driving.tracking import track
>>> car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=1.0)
>>> run = track([(0, 0), (10, 0)], car, speed=2.0, dt=0.05)
>>> run["outcome"], round(run["time_s"], 2), run["max_lateral_error"] < 1e-9, run["trajectory"].shape
('reached', 5.0, True, (101, 3))
>>> back = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True})
>>> run = track([(0, 0), (4, 0), (8, 0), (4, 0.2), (0, 0.2)], back, controller="stanley")   # out, then back
>>> run["outcome"], run["cusps_passed"], round(run["reverse_m"], 1), bool(run["velocity"].min() < 0)
('reached', 1, 8.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import number
from ..exceptions import ParameterError
from ..world.collision import CollisionModel
from ..world.vehicle import Vehicle
from ._tracking_kernel import (BLOCKED, NEED_WORLD, TIMEOUT, answered, bicycle_step, drive, new_state,
                               outcome_state, pack_params, polyline_distances, question_rows)
from .controllers import CONSTANT_SPEED, CONTROLLERS, GAINS, controller_gains
from .path_pieces import piece_table, read_path
from ..text import excerpt

__all__ = ["track", "bicycle_model", "bicycle_step", "BicycleModel", "CONTROLLERS", "GAINS",
           "DEFAULT_GOAL_TOLERANCE", "DEFAULT_CUSP_TOLERANCE", "MAX_SPEED", "MAX_ACCEL", "lateral_errors"]

#: Metres: the default distance from the goal within which crossing the goal line counts as reaching it.
DEFAULT_GOAL_TOLERANCE = 0.5
#: Metres: at rest this close to a cusp the car turns round (default ``cusp_tolerance``).
DEFAULT_CUSP_TOLERANCE = 0.1
_UNICYCLE_STEER = math.radians(89.0)
_CHUNK = 256         # poses checked at once for a collision
_MAX_STEPS = 2_000_000
_MAX_ARC_POSES = 4096   # poses on a look-ahead arc checked at once
#: The largest ``speed`` (m/s) and ``max_accel`` / ``max_decel`` (m/s^2) :func:`track` takes.
MAX_SPEED = MAX_ACCEL = 1000.0
_END = {TIMEOUT: "timeout", BLOCKED: "blocked"}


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
    if not vehicle.can_turn_in_place:  # an Ackermann car
        if max_turn_rate is not None:
            raise ParameterError("max_turn_rate applies to point and diff-drive robots; "
                                 "an Ackermann car is limited by its steering")
        steer = math.radians(vehicle.max_steer_deg) if vehicle.max_steer_deg is not None \
            else math.atan(L / vehicle.min_turning_radius)
        return BicycleModel(L, steer, math.inf, False, nominal)
    rate = 2 * math.pi if max_turn_rate is None else number(max_turn_rate, "max_turn_rate", low=0, low_open=True,
                                                            unit=" of rad/s")
    return BicycleModel(L, _UNICYCLE_STEER, rate, True, nominal)


def lateral_errors(points, path, upper=None) -> np.ndarray:
    """Distance from each point to the polyline ``path`` (exact, compiled).

    ``upper`` (optional) bounds each distance from above (e.g. the distance
    to some point of the path); segments whose bounding box lies farther than
    it cannot be nearest and are skipped.

    Examples
    --------
    >>> lateral_errors([(1, 1), (3, 0)], [(0, 0), (2, 0)]).tolist()
    [1.0, 1.0]
    """
    p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=float))[:, :2])
    line = np.ascontiguousarray(np.asarray(path, dtype=float).reshape(len(path), -1)[:, :2])
    if len(line) == 1:
        return np.hypot(*(p - line[0]).T)
    bound = np.hypot(*(p - line[0]).T) if upper is None else np.ascontiguousarray(upper, dtype=float)
    return polyline_distances(p, line, bound)


class _Obstacles:
    """The obstacles as the tracker asks about them: ``first_collision(poses)`` (index or -1) and
    ``clearance(poses)`` (footprint to obstacle, m), from a :class:`CollisionModel`, or (the older arguments) a
    disc footprint against ``clearance_fn``."""

    def __init__(self, vehicle: Vehicle, clearance_fn, collision_grid, collision):
        self.model = None
        if collision is not None:
            if not isinstance(collision, CollisionModel):
                raise ParameterError(f"collision must be a CollisionModel, got {type(collision).__name__}")
            self.model = collision
        if clearance_fn is not None and not callable(clearance_fn):
            raise ParameterError(f"clearance_fn must be callable (points -> distances), got {excerpt(clearance_fn)}")
        if collision_grid is not None and not hasattr(collision_grid, "blocked"):
            raise ParameterError(f"collision_grid must be a GridMap, got {type(collision_grid).__name__}")
        if self.model is None and collision_grid is not None:  # the footprint against the real obstacle squares
            self.model = CollisionModel(collision_grid, vehicle.footprint)
        self.fn = None
        if self.model is not None:
            self.cells = self.model.conservative()
            self.reach = self.model.footprint.circumscribed_radius
            self.step = min(self.model.grid.resolution / 2, 0.1)
        elif clearance_fn is not None:
            if vehicle.footprint.kind != "disc":
                raise ParameterError("a rectangular or polygonal footprint is checked against a collision grid; "
                                     "pass collision_grid or collision")
            self.fn, self.radius, self.reach, self.step = clearance_fn, vehicle.radius, vehicle.radius, 0.05

    @property
    def known(self) -> bool:
        return self.model is not None or self.fn is not None

    def _centre(self, poses) -> np.ndarray:
        return np.asarray(self.fn(np.ascontiguousarray(poses[:, :2])), dtype=float).reshape(-1)

    def first_collision(self, poses) -> int:
        if self.model is not None:
            # the cells of a scene's model cover its shapes: where they are free the shapes are too, and the
            # exact check starts at the cells' first hit
            j = self.cells.first_collision(poses)
            if j < 0 or self.cells is self.model:
                return j
            k = self.model.first_collision(poses[j:])
            return j + k if k >= 0 else -1
        d = self._centre(poses)
        hit = (d <= 0) | (d < self.radius - 1e-9)   # inside an obstacle, or the disc overlapping it
        return int(np.argmax(hit)) if hit.any() else -1

    def clearance(self, poses) -> np.ndarray:
        if self.model is not None:
            return self.model.clearance(poses)
        return np.maximum(self._centre(poses) - self.radius, 0.0)


def _start_heading(pieces, start_heading):
    if start_heading is not None:
        return number(start_heading, "start_heading", unit=" of radians")
    if pieces.headings is not None:
        return float(pieces.headings[0])
    first = pieces.points[1] - pieces.points[0]
    return math.atan2(first[1], first[0]) + (math.pi if pieces.directions[0] < 0 else 0.0)


def track(path, vehicle: Vehicle, *, controller: str = "pure-pursuit", speed: float = 1.0, dt: float = 0.05,
          clearance_fn=None, collision_grid=None, goal_tolerance=None, max_time=None, start_heading=None,
          wheelbase=None, max_turn_rate=None, collision=None, headings=None, directions=None,
          max_accel: float = 2.5, max_decel: float = 2.5, cusp_tolerance=None, start_speed=None, **gains) -> dict:
    """Drive ``vehicle`` along ``path`` with a path-tracking controller, forward and in reverse; report the run.

    Parameters
    ----------
    path : (N, 2) array, PlanResult or SmoothResult
        World points: a planner's result (its ``arrays["direction"]`` and
        ``["heading"]`` tell reverse from forward), a polyline or a curve's
        samples (extra columns are ignored; repeated points dropped).
    vehicle : Vehicle
        :class:`~hybridplan.world.vehicle.Vehicle` (``scene.vehicle``).  One
        that may not reverse is refused a path with reverse pieces.
    controller : {"pure-pursuit", "stanley", "regulated-pure-pursuit"}
        :mod:`hybridplan.driving.controllers`.
    speed : float
        The cruise speed, m/s (in (0, :data:`MAX_SPEED`]; Nav2's ``desired_linear_vel``).
    dt : float
        Time step, s (in (0, 1]).
    clearance_fn : callable, optional
        ``(N, 2)`` points -> distance to the real obstacles (``scene.clearance``):
        a disc footprint collides where it is below ``vehicle.radius``.
    collision_grid : GridMap, optional
        The real obstacles as cells, judged by a :class:`CollisionModel` of the vehicle's footprint.
    collision : CollisionModel, optional
        The collision model to judge the footprint with (``CollisionModel.of_scene(scene)``,
        ``problem.collision()``); it takes the place of the two above.  Without any, no obstacle is checked.
    goal_tolerance : float, optional
        Metres (default :data:`DEFAULT_GOAL_TOLERANCE`).
    max_time : float, optional
        Seconds (default ``3 * path_length / v + 10 + 10`` per cusp, ``v``
        the cruise speed, for Regulated Pure Pursuit the smaller of it and
        ``regulated_linear_scaling_min_speed``).
    start_heading : float, optional
        Radians (default: the path's first heading, else its first segment's
        direction, turned round for a reverse first piece).  The run starts at the path's first point.
    wheelbase : float, optional
        Nominal wheelbase for a vehicle without one.
    max_turn_rate : float, optional
        rad/s, for point and diff-drive robots (default ``2 pi``).
    headings, directions : (N,) arrays, optional
        The car's heading (rad) and direction of motion (+1 / -1) at each
        point, in place of a result's own (:mod:`.path_pieces`).
    max_accel, max_decel : float
        m/s^2 (in (0, :data:`MAX_ACCEL`]; default 2.5 each).
    cusp_tolerance : float, optional
        Metres (default :data:`DEFAULT_CUSP_TOLERANCE`).
    start_speed : float, optional
        m/s, in ``[0, speed]`` (default: ``speed`` for pure pursuit and Stanley, 0 for Regulated Pure Pursuit).
    **gains
        The controller's (:data:`GAINS`, with defaults and units).

    Returns
    -------
    dict
        ``outcome`` (``"reached"``, ``"collided"``, ``"missed"``, ``"blocked"``,
        ``"timeout"``), ``reached``, ``collided``, ``blocked`` (bool);
        ``time_s``; per state: ``trajectory`` ((N, 3): x, y, heading; row 0
        the start), ``velocity`` (signed m/s), ``direction`` (+1 / -1: the
        piece driven), ``time`` (s), ``lateral_error`` (m: the rear axle to the
        piece being driven), ``footprint_clearance`` (m, by the collision
        model; ``None`` without obstacles) and ``states`` ((N, 5): x, y,
        heading, velocity, direction); per step: ``steering`` (rad) and
        ``curvature`` (1/m), ``speed_command`` (m/s: the controller's, before
        the car's limits); ``max_lateral_error``, ``mean_lateral_error``;
        ``pieces`` (per piece: direction, length, lateral errors, first and
        last state); ``cusps`` (in the path), ``cusps_passed``,
        ``cusp_stops`` (where the car came to rest at each); ``reverse_m``
        (metres driven backwards); ``min_speed`` (the smallest ``|v|`` held
        where the car ran at the controller's command: not braking for a stop
        or pulling away), ``mean_speed``; ``min_footprint_clearance``;
        ``stopped_at`` (the last pose), ``first_collision`` (the rear axle
        ``[x, y]`` of the first colliding state, or ``None``), ``blocked_at``
        (the pose on the look-ahead arc that would have collided, or ``None``);
        ``path_length``, ``controller``, ``speed``, ``dt``,
        ``goal_tolerance``, ``gains``, ``model``, ``footprint``.
    """
    model = bicycle_model(vehicle, wheelbase=wheelbase, max_turn_rate=max_turn_rate)
    pieces = read_path(path, headings=headings, directions=directions, reverse_ok=vehicle.reverse)
    if not vehicle.reverse and -1 in pieces.directions:
        raise ParameterError(f"the path backs up ({pieces.describe()}) but the vehicle may not reverse "
                             f"(vehicle reverse: false)")
    g = controller_gains(controller, gains)
    v = number(speed, "speed", low=0, low_open=True, high=MAX_SPEED, unit=" of m/s")
    dt = number(dt, "dt", low=0, high=1, low_open=True, unit=" of seconds")
    accel = number(max_accel, "max_accel", low=0, low_open=True, high=MAX_ACCEL, unit=" of m/s^2")
    decel = number(max_decel, "max_decel", low=0, low_open=True, high=MAX_ACCEL, unit=" of m/s^2")
    tol = DEFAULT_GOAL_TOLERANCE if goal_tolerance is None else number(
        goal_tolerance, "goal_tolerance", low=0, low_open=True, unit=" of metres")
    cusp_tol = DEFAULT_CUSP_TOLERANCE if cusp_tolerance is None else number(
        cusp_tolerance, "cusp_tolerance", low=0, low_open=True, unit=" of metres")
    regulated = controller not in CONSTANT_SPEED
    u_start = (0.0 if regulated else v) if start_speed is None else number(
        start_speed, "start_speed", low=0, high=v, unit=" of m/s (at most speed)")
    length = float(np.hypot(*np.diff(pieces.points, axis=0).T).sum())
    slow = min(v, max(g["regulated_linear_scaling_min_speed"], 0.05 * v)) if regulated else v
    t_max = 3 * length / slow + 10 + 10 * pieces.cusps if max_time is None else number(
        max_time, "max_time", low=0, low_open=True, unit=" of seconds")
    n_steps = t_max / dt
    if not n_steps <= _MAX_STEPS:   # a float: an absurdly slow speed must not build a 300-digit integer
        why = "" if max_time is not None else f" (the default max_time, {t_max:.3g} s, comes from the speed {v:.3g} m/s)"
        raise ParameterError(f"max_time / dt must be at most {_MAX_STEPS} steps, got {n_steps:.3g}{why}")
    n_steps = int(math.ceil(n_steps - 1e-9))
    th0 = _start_heading(pieces, start_heading)
    obstacles = _Obstacles(vehicle, clearance_fn, collision_grid, collision)
    L, limit = model.wheelbase, model.max_steer
    if controller == "pure-pursuit":
        Ld = min(g["lookahead_gain"] * v + g["lookahead_min"], g["lookahead_max"])
    else:
        Ld = g.get("max_lookahead_dist", 0.0)
    seg, first, last = piece_table(pieces, extension=2 * (Ld + L) + 4 * v * dt + 1.0, window=L / 2)
    tails = seg[last, 2:4] / seg[last, 4:5]           # the direction each piece ends in: its extension's
    pend = np.ascontiguousarray(np.column_stack([seg[last, :2], tails]))
    pdir = np.array(pieces.directions, dtype=np.int64)
    prm = pack_params(
        L=L, steer=limit, rate=model.max_turn_rate, speed=v, dt=dt, tmax=t_max, window=max(Ld, L, 1.0) + 10 * v * dt,
        accel=accel, decel=decel, cusp_tol=cusp_tol, ld=Ld, gain=g.get("gain", 0.0), soft=g.get("softening", 0.0),
        la_time=g.get("lookahead_time", 0.0), la_min=g.get("min_lookahead_dist", 0.0),
        la_max=g.get("max_lookahead_dist", 0.0), r_reg=g.get("regulated_linear_scaling_min_radius", 0.0),
        v_min=g.get("regulated_linear_scaling_min_speed", 0.0), cost_dist=g.get("cost_scaling_dist", 0.0),
        cost_gain=g.get("cost_scaling_gain", 0.0), v_approach=g.get("min_approach_linear_velocity", 0.0),
        d_approach=g.get("approach_velocity_scaling_dist", 0.0),
        t_collision=g.get("max_allowed_time_to_collision_up_to_carrot", 0.0),
        arc_step=obstacles.step if obstacles.known else 0.1, reach=obstacles.reach if obstacles.known else 0.0,
        world=1.0 if obstacles.known and regulated else 0.0)
    run = _simulate(seg, first, last, pdir, pend, prm, pieces, th0, u_start, n_steps, controller, obstacles, gains=g,
                    v=v, dt=dt, decel=decel, step=obstacles.step if obstacles.known else 0.1)
    return _report(run, pieces, obstacles, vehicle, model, controller, g, v, dt, tol, length, Ld)


def _simulate(seg, first, last, pdir, pend, prm, pieces, th0, u_start, n_steps, controller, obstacles, *, gains, v,
              dt, decel, step) -> dict:
    """Run the compiled loop, answering its questions with the collision model."""
    cap = 2 * n_steps + 2 * len(first) + 8
    traj, spd, tim, upper = np.empty((cap, 3)), np.empty(cap), np.empty(cap), np.empty(cap)
    steer, curv, cmd, piece = np.empty(cap), np.empty(cap), np.empty(cap), np.zeros(cap, dtype=np.int64)
    cusp_log = np.full((len(first), 4), np.nan)
    x0, y0 = pieces.points[0]
    d0 = pieces.directions[0]
    traj[0], spd[0], tim[0] = (x0, y0, th0), d0 * u_start, 0.0
    st, ist = new_state(x0, y0, th0, d0 * u_start, CONTROLLERS.index(controller))
    la_max, t_coll = gains.get("max_lookahead_dist", 0.0), gains.get("max_allowed_time_to_collision_up_to_carrot", 0)
    reach = la_max + v * (t_coll + dt) + v * v / (2 * decel)
    rows = int(math.ceil(min(reach / step, _MAX_ARC_POSES))) + 3   # (a longer arc is checked at wider spacing)
    query, answer = np.zeros((rows, 3)), np.zeros(2)
    questions = 0
    while True:
        end = drive(seg, first, last, pdir, pend, prm, st, ist, traj, spd, steer, curv, cmd, tim, piece, upper,
                    cusp_log, query, answer)
        if end != NEED_WORLD:
            break
        m = question_rows(ist)
        answer[0] = float(obstacles.clearance(query[:1])[0])
        answer[1] = obstacles.first_collision(query[1:m]) if m > 1 else -1
        answered(ist)
        questions += 1
    n, blocked = outcome_state(st, ist)
    return {"end": end, "traj": traj[:n].copy(), "velocity": spd[:n].copy(), "time": tim[:n].copy(),
            "upper": upper[:n].copy(), "steer": steer[:n - 1].copy(), "curv": curv[:n - 1].copy(),
            "cmd": cmd[:n - 1].copy(),
            "piece": piece[:n].copy(), "cusp_log": cusp_log, "blocked": blocked, "questions": questions}


def _report(run, pieces, obstacles, vehicle, model, controller, g, v, dt, tol, length, Ld) -> dict:
    traj, vel, tim, piece = run["traj"], run["velocity"], run["time"], run["piece"]
    steer, curv, cmd, upper = run["steer"], run["curv"], run["cmd"], run["upper"]
    end = run["end"]
    goal = pieces.points[-1]
    at_goal = math.hypot(*(traj[-1, :2] - goal)) <= tol
    outcome = _END.get(end) or ("reached" if at_goal else "missed")
    if outcome == "blocked" and at_goal and piece[-1] == len(pieces.bounds) - 1:
        outcome = "reached"   # at rest within the tolerance of the goal, before an obstacle past it
    hit_at = -1
    if obstacles.known:  # the run ends at the first state whose footprint collides
        for k in range(0, len(traj), _CHUNK):
            j = obstacles.first_collision(traj[k:k + _CHUNK])
            if j >= 0:
                hit_at, outcome = k + j, "collided"
                n = hit_at + 1
                traj, vel, tim, piece, upper = traj[:n], vel[:n], tim[:n], piece[:n], upper[:n]
                steer, curv, cmd = steer[:hit_at], curv[:hit_at], cmd[:hit_at]
                break
    lateral = np.empty(len(traj))
    rows = []
    for k in range(len(pieces.bounds)):
        at = np.flatnonzero(piece == k)
        if len(at):
            lateral[at] = lateral_errors(traj[at], pieces.piece_points(k), upper[at])
        rows.append({"direction": pieces.directions[k], "length": pieces.piece_length(k),
                     "max_lateral_error": float(lateral[at].max()) if len(at) else None,
                     "mean_lateral_error": float(lateral[at].mean()) if len(at) else None,
                     "states": [int(at[0]), int(at[-1])] if len(at) else None})
    direction = np.asarray(pieces.directions, dtype=float)[piece]
    clearance = obstacles.clearance(traj) if obstacles.known else None
    ds = np.hypot(*np.diff(traj[:, :2], axis=0).T)
    # the lowest speed held: at states that run at what the controller asked (not braking for a stop or
    # pulling away)
    held = np.r_[False, (np.abs(vel[1:]) >= cmd - 1e-9) & (np.abs(vel[1:]) > 0) & (cmd > 0)]
    moving = held if held.any() else np.abs(vel) > 0
    stops = [{"x": float(c[0]), "y": float(c[1]), "time_s": float(c[2]), "distance_m": float(c[3])}
             for c in run["cusp_log"] if np.isfinite(c[0]) and c[2] <= tim[-1]]
    gains = dict(g, lookahead=Ld) if controller == "pure-pursuit" else g
    return {
        "reached": outcome == "reached", "collided": outcome == "collided", "blocked": outcome == "blocked",
        "outcome": outcome, "max_lateral_error": float(lateral.max()), "mean_lateral_error": float(lateral.mean()),
        "time_s": float(tim[-1]), "trajectory": traj, "velocity": vel, "direction": direction, "time": tim,
        "states": np.column_stack([traj, vel, direction]), "steering": steer, "curvature": curv,
        "speed_command": cmd,
        "lateral_error": lateral, "footprint_clearance": clearance,
        "min_footprint_clearance": float(clearance.min()) if clearance is not None else None,
        "pieces": rows, "piece": piece, "cusps": pieces.cusps, "cusps_passed": len(stops), "cusp_stops": stops,
        "reverse_m": float(ds[(direction[1:] < 0)].sum()) if len(ds) else 0.0,
        "min_speed": float(np.abs(vel[moving]).min()) if moving.any() else 0.0,
        "mean_speed": float(ds.sum() / tim[-1]) if tim[-1] > 0 else 0.0,
        "stopped_at": traj[-1].tolist(),
        "first_collision": traj[hit_at, :2].tolist() if hit_at >= 0 else None,
        "blocked_at": run["blocked"] if outcome == "blocked" else None,
        "path_length": length, "direction_source": pieces.source, "world_questions": run["questions"],
        "controller": controller, "speed": v, "dt": dt, "goal_tolerance": tol, "gains": gains,
        "model": model.to_dict(), "footprint": vehicle.footprint.to_dict(),
    }
