"""The path-tracking controllers, their gains, and how each drives a piece in reverse.

Every controller steers the kinematic bicycle model of
:mod:`hybridplan.driving.tracking` (rear-axle reference point, wheelbase
``L``, steering ``delta`` within the limit) along one **piece** of the path
at a time (:mod:`hybridplan.driving.path_pieces`), forward or in reverse.

Reverse driving: the frame of motion
-----------------------------------
With signed speed ``v`` the model is ``x' = v cos(theta)``, ``y' = v
sin(theta)``, ``theta' = v tan(delta) / L``.  Backing up at ``v = -u``
(``u > 0``), write ``phi = theta + pi`` for the direction the car moves in;
then ``x' = u cos(phi)``, ``y' = u sin(phi)`` and ``phi' = theta' = u
tan(-delta) / L``.  So a reversing car **is a forward car with heading phi
and steering -delta**, whose reference point (the rear axle) now leads and
whose steered axle trails.  Each law below is written in this frame (``phi``,
the steering ``delta_m``) and the car is given ``delta = d * delta_m`` with
``d = +1`` forward and ``-1`` in reverse.

``"pure-pursuit"`` (Coulter, "Implementation of the Pure Pursuit Path
Tracking Algorithm", CMU-RI-TR-92-01, 1992)
    Look-ahead ``L_d = min(lookahead_gain * v + lookahead_min,
    lookahead_max)`` (``v`` the cruise speed); the target is the first point
    past the rear axle's progress at distance ``L_d`` from it, and the car
    steers onto the circle through it tangent to its heading, ``delta_m =
    atan(2 L sin(alpha) / L_d)``.  The rear axle moves on a circle of
    curvature ``tan(delta) / L`` whichever way it drives, so in reverse the
    same law with the target **behind** the car (ahead in the frame of motion)
    puts the rear axle on the circle through it: no change but the frame.
``"stanley"`` (Hoffmann, Tomlin, Montemerlo and Thrun, "Autonomous Automobile
Trajectory Tracking for Off-Road Driving", ACC 2007; Thrun et al. 2006)
    Forward: ``delta = psi + atan(gain * e / (v + softening))`` at the
    **front** axle (``psi`` the path's heading there minus the car's, ``e``
    the axle's cross-track error).  The steered axle's velocity points along
    its wheel, ``e' = v sin(psi_e + delta)``, so the law sets the error's rate
    directly.  In reverse the front axle trails: linearised on a straight
    path (``y`` the rear axle's offset, ``psi`` the heading error, ``k`` the
    gain) the front-axle law gives ``y'' - (u/L - k) y' - (u k / L) y = 0``,
    whose roots' product ``-u k / L`` is negative: **unstable** for every
    gain (the jack-knife of pushing a trailer).  Written at the *rear* axle
    (leading in reverse) the same law gives ``y'' + (u / L) y' + (u k / L) y
    = 0``: stable for every ``k > 0`` (damping ``sqrt(u / (4 k L))``).  So in
    reverse Stanley steers by the rear axle's heading and cross-track error in
    the frame of motion, plus the path's curvature fed forward, ``delta_m =
    psi + atan(gain * e / (u + softening)) + atan(L kappa_path)``: the rear
    axle's heading is tangent to the circle it drives, so without the feed
    forward a circle of radius ``R`` would leave an offset ``(u + softening)
    L / (gain R)``.  ``kappa_path`` is the piece's curvature averaged over
    ``L / 2`` of arc either side (exact on a sampled circle).
``"regulated-pure-pursuit"`` (Macenski, Singh, Martin and Gines, "Regulated
Pure Pursuit for Robot Path Tracking", Autonomous Robots 47, 2023; Nav2's
``nav2_regulated_pure_pursuit_controller``)
    Pure pursuit whose look-ahead follows the speed, ``L_d = clamp(|v|
    lookahead_time, min_lookahead_dist, max_lookahead_dist)`` (the current
    speed), and whose speed is regulated: ``v = speed * R /
    regulated_linear_scaling_min_radius`` where the commanded radius ``R =
    1 / |kappa|`` is smaller; ``v = speed * cost_scaling_gain * c /
    cost_scaling_dist`` where the footprint's clearance ``c`` (the collision
    model's: Nav2 reads the centre's distance from its inflation layer) is
    below ``cost_scaling_dist``; the smaller of the two, not below
    ``regulated_linear_scaling_min_speed``; then within
    ``approach_velocity_scaling_dist`` of path left before the piece's end
    (the goal, or a cusp) the speed scales with the straight distance to it,
    not below ``min_approach_linear_velocity``.  Before each command the arc
    it would drive (its curvature, in its direction, up to the carrot and for
    at most ``max_allowed_time_to_collision_up_to_carrot`` at the commanded
    speed) is checked with the collision model; where the footprint would
    touch an obstacle the car brakes; the block lifts when a later arc is
    clear, and a car at rest still blocked ends the run ``"blocked"`` (or
    ``"reached"`` within the goal tolerance).  Unlike Nav2 the checked arc is
    never shorter than the distance the car needs to stop (``v^2 / (2
    max_decel) + v dt``), so a stop before the obstacle is always possible,
    and never runs past the piece's end (the car stops at a cusp; the run
    ends at the goal line).  The speed starts from rest.
    A value of 0 turns a regulation off (``regulated_linear_scaling_min_radius``,
    ``cost_scaling_dist``, ``approach_velocity_scaling_dist``,
    ``max_allowed_time_to_collision_up_to_carrot``).

Near a cusp both pure pursuits aim at the cusp itself, as Nav2 does
(``L_d = min(L_d, distance to the cusp)``), but not closer than half the
wheelbase; before the goal, and past a cusp they are too close to, the
target runs onto the piece's straight extension, which brings the car in
lined up with the path's last segment.  (On four Reeds-Shepp paths with 0-2
cusps, aiming at the cusp cut pure pursuit's largest error from 0.50 to
0.36 m, and Regulated Pure Pursuit's mean error by up to a third.)

Pure pursuit and Stanley cruise at the constant ``speed`` from the start; all
three stop at each cusp and pull away again within ``max_accel`` /
``max_decel`` (defaults 2.5 m/s^2 each: Nav2's ``nav2_velocity_smoother``).

Examples
--------
>>> from hybridplan.driving.controllers import GAINS, controller_gains
>>> sorted(GAINS)
['pure-pursuit', 'regulated-pure-pursuit', 'stanley']
>>> g = controller_gains("regulated-pure-pursuit", {"cost_scaling_dist": 1.0})
>>> g["cost_scaling_dist"], g["lookahead_time"], g["regulated_linear_scaling_min_speed"]
(1.0, 1.5, 0.25)
"""

from __future__ import annotations

from ..checks import choice, number
from ..exceptions import ParameterError
from ..text import excerpt

__all__ = ["CONTROLLERS", "GAINS", "GAIN_NOTES", "CONSTANT_SPEED", "controller_gains", "gains_text",
           "MAX_CONTROLLER_GAIN"]

#: The controllers :func:`~hybridplan.driving.tracking.track` knows.
CONTROLLERS = ("pure-pursuit", "stanley", "regulated-pure-pursuit")
#: The controllers that cruise at a constant speed (stopping only at cusps).
CONSTANT_SPEED = ("pure-pursuit", "stanley")

#: The largest gain of any controller (metres, seconds, m/s or none): a look-ahead of 1e308 m made the tracker's
#: piece table infinite (NaN poses, with numpy's warning before the error).
MAX_CONTROLLER_GAIN = 1e4
_POS = {"low": 0, "low_open": True, "high": MAX_CONTROLLER_GAIN}
_NONNEG = {"low": 0, "high": MAX_CONTROLLER_GAIN}
#: Each controller's gains: name -> (default, unit ("" for a pure number), allowed range as ``number()``
#: keywords).  Regulated Pure Pursuit's carry Nav2's names; where the default is not Nav2's (sized for its indoor
#: robots at 0.5 m/s), :data:`GAIN_NOTES` says why.
GAINS = {
    "pure-pursuit": {"lookahead_gain": (0.5, "s", _NONNEG),
                     "lookahead_min": (1.5, "m", _POS),
                     "lookahead_max": (10.0, "m", _POS)},
    "stanley": {"gain": (1.0, "1/s", _POS),
                "softening": (0.1, "m/s", _POS)},
    "regulated-pure-pursuit": {
        "lookahead_time": (1.5, "s", _NONNEG),
        "min_lookahead_dist": (0.3, "m", _POS),
        "max_lookahead_dist": (0.9, "m", _POS),
        "regulated_linear_scaling_min_radius": (3.0, "m", _NONNEG),
        "regulated_linear_scaling_min_speed": (0.25, "m/s", _NONNEG),
        "cost_scaling_dist": (0.6, "m", _NONNEG),
        "cost_scaling_gain": (1.0, "", _POS),
        "approach_velocity_scaling_dist": (0.6, "m", _NONNEG),
        "min_approach_linear_velocity": (0.05, "m/s", _POS),
        "max_allowed_time_to_collision_up_to_carrot": (1.0, "s", _NONNEG),
    },
}
#: Where a default differs from Nav2's, and why.
GAIN_NOTES = {
    "regulated_linear_scaling_min_radius": "Nav2 0.9 m, below any car's turning radius; 3 m slows the shipped "
                                           "patrol car (2.08 m) to 69 % at full lock",
}
#: (Nav2's look-ahead of 0.3-0.9 m is kept for cars too: on the exact kinematic model a look-ahead shorter than the
#: wheelbase does not oscillate, and over 8 Hybrid A* paths in a yard, 4 Reeds-Shepp paths with cusps, 6 reversals
#: into a bay, PythonRobotics' world and 3 arcs it reached all 22 at 1 m/s (a largest lateral error of 0.18 m) and
#: 20 at 2 m/s; a look-ahead of 1-5 m at 1.5 s reached 15 at 1 m/s and 13 at 2 m/s: the yard's paths keep only
#: 0.04-0.07 m from the obstacles, and 7 of the 8 ended "blocked".)


def controller_gains(controller: str, gains: dict) -> dict:
    """``controller``'s gains: the defaults with ``gains`` checked over them (a :class:`ParameterError` names any
    that is out of range or belongs to another controller)."""
    choice(controller, CONTROLLERS, "controller")
    table = GAINS[controller]
    other = {k for c, t in GAINS.items() if c != controller for k in t}
    for k in gains:
        if k not in table:
            why = "is a gain of another controller" if k in other else "is not an argument of track()"
            raise ParameterError(f"{k!r} {why}; {controller} takes {', '.join(table)}")
    out = {k: number(gains.get(k, default), k, unit=f" of {unit}" if unit else "", **rng)
           for k, (default, unit, rng) in table.items()}
    for lo, hi in (("lookahead_min", "lookahead_max"), ("min_lookahead_dist", "max_lookahead_dist")):
        if lo in out and out[hi] < out[lo]:
            raise ParameterError(f"{hi} must be >= {lo} ({out[lo]:g} m), got {excerpt(out[hi])}")
    return out


def gains_text() -> str:
    """One line per controller: its gains with their defaults and units (for ``--help``)."""
    return "; ".join(f"{c}: " + ", ".join(f"{k} ({d:g}{' ' + u if u else ''})" for k, (d, u, _) in t.items())
                     for c, t in GAINS.items())
