"""Can the vehicle drive this path?  A drivability report for any path or smoothed curve.

Paper 000's robot is an Ackermann car: its steering limit (eq. 7), six-direction
IA* and quasi-uniform B-spline all exist to make paths drivable.  This module
measures whether they are, under a :class:`~hybridplan.world.vehicle.Vehicle`:

* **curvature** against the car's limit ``1 / min_turning_radius``: where and
  how often the path is tighter than the car can steer (the first violating
  point, and how many points violate);
* **cusps**: reversals of the direction of motion (a Reeds-Shepp car may make
  them, a car that cannot reverse may not);
* **turns in place**: heading changes without motion (a differential drive may
  make them, a car may not);
* **the footprint** (the vehicle's disc, rectangle or polygon about its
  reference point) against the real obstacles along the whole curve, by the
  one collision model (:mod:`hybridplan.world.collision`), with the clearance
  it keeps.

How the points are read depends on what they are (``kind``):

``"polyline"``
    the vertices of straight segments (grid paths, waypoints, OMPL's geometric
    paths): a corner is a corner, of infinite curvature, which no car drives;
``"samples"``
    samples along the curve the robot drives (potential-field trajectories,
    car-like planners, tracked runs): with the headings known, the curvature of
    each step is that of the arc from one pose to the next (``2 sin(dh / 2)``
    over the chord, exact for arcs); without them, that of the circle through
    each sample and its neighbours (exact for points on a circle).

A :class:`~hybridplan.smoothing.Curve` is measured exactly, from its derivatives.

Examples
--------
>>> import numpy as np
>>> from hybridplan.world.vehicle import Vehicle
>>> from hybridplan.driving.feasibility import feasibility
>>> car = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 2.0})
>>> t = np.linspace(0, np.pi / 2, 50)
>>> arc = np.column_stack([3 * np.sin(t), 3 - 3 * np.cos(t)])      # radius 3 m: drivable
>>> r = feasibility(arc, car, kind="samples")
>>> r["feasible"], round(r["max_curvature"], 4), r["violations"]
(True, 0.3333, 0)
>>> corner = feasibility([(0, 0), (5, 0), (5, 5)], car)              # a polyline's right angle
>>> corner["feasible"], corner["max_curvature"], corner["first_violation"]
(False, inf, [5.0, 0.0])
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import choice, number
from ..exceptions import ParameterError
from ..paths import menger_curvature, sample_polyline
from ..world.collision import CollisionModel, dense_poses
from ..world.dilation import point_clearance
from ..world.vehicle import Vehicle

__all__ = ["feasibility", "KINDS", "CUSP_DEG"]

#: How a point array is read.
KINDS = ("polyline", "samples")
#: A change of motion direction by at least this much (degrees) is a reversal: a cusp.
CUSP_DEG = 170.0
_MOVE = 1e-9      # metres: a step shorter than this is no motion
_TURN = 1e-6      # radians: a heading change larger than this is a turn


def _curve_samples(curve, samples: int):
    """Points and exact curvature of a :class:`~hybridplan.smoothing.Curve` (corners infinite)."""
    if curve.fn is None:
        return np.asarray(curve.vertices, dtype=float), None
    u = curve.parameters(samples)
    pts = np.asarray(curve.fn(u), dtype=float)
    kappa = curve.curvature(u)
    if len(curve.kinks):  # a tangent jump: infinite curvature where the chord direction jumps most
        turn = np.abs(np.diff(np.arctan2(*np.diff(pts, axis=0).T[::-1])))
        turn = np.minimum(turn, 2 * math.pi - turn)
        kappa = kappa.copy()
        for j in np.argsort(turn)[::-1][: len(curve.kinks)]:
            kappa[j + 1] = math.inf
    return pts, kappa


def _motion(pts: np.ndarray, headings):
    """Per step: length, chord direction, and the direction of travel relative to the heading (+1, -1)."""
    d = np.diff(pts, axis=0)
    step = np.hypot(d[:, 0], d[:, 1])
    chord = np.arctan2(d[:, 1], d[:, 0])
    if headings is None:
        return step, chord, np.ones(len(step))
    h = np.asarray(headings, dtype=float)[: len(step)]
    sense = np.where(np.cos(chord - h) >= 0, 1.0, -1.0)
    return step, chord, sense


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def _footprint(pts, poses_heading, vehicle: Vehicle, clearance_fn, collision_grid, collision):
    """(collides or None, min clearance of the reference point, first colliding point or None, min clearance of the
    footprint), by the collision model (:mod:`hybridplan.world.collision`) on poses every tenth of a cell."""
    if collision is None and collision_grid is not None:
        collision = CollisionModel(collision_grid, vehicle.footprint)
    grid = collision.grid if collision is not None else None
    res = grid.resolution if grid is not None else 0.1
    dense = sample_polyline(pts, res / 10) if len(pts) > 1 else pts
    if clearance_fn is not None:
        clearance = float(np.min(clearance_fn(dense)))
    elif grid is not None:
        clearance = float(np.min(point_clearance(grid, dense)))
    else:
        return None, math.nan, None, math.nan
    if collision is None:
        return None, clearance, None, math.nan
    poses, _ = dense_poses(pts, poses_heading, res / 10)
    k = collision.first_collision(poses)
    if k >= 0:
        return True, clearance, poses[k, :2].tolist(), 0.0
    return False, clearance, None, collision.min_clearance(poses)


def feasibility(path, vehicle: Vehicle, *, kind: str = "polyline", headings=None, clearance_fn=None,
                collision_grid=None, collision: CollisionModel | None = None, rel_tol: float = 1e-3,
                samples: int = 2001) -> dict:
    """Whether ``vehicle`` can drive ``path``, and where it cannot.

    Parameters
    ----------
    path : (N, 2) or (N, 3) array, or Curve
        World points (a third column is the heading), or a fitted curve.
    vehicle : Vehicle
    kind : {"polyline", "samples"}
        How to read a point array (module docstring).
    headings : (N,) array, optional
        The heading (rad) at each point, if known; it tells forward from
        reverse motion and reveals turns in place.
    clearance_fn : callable, optional
        World points -> distance to the real obstacles (exact against a
        scene's shapes): the path's ``min_clearance``.
    collision_grid : GridMap, optional
        The real obstacles as cells: the vehicle's footprint is checked
        against them by the collision model
        (:class:`~hybridplan.world.collision.CollisionModel`) at poses every
        tenth of a cell along the path.  Without it (or ``collision``) the
        footprint is not checked.
    collision : CollisionModel, optional
        The model to check with instead (for a footprint other than the
        vehicle's, or a safety margin).
    rel_tol : float
        Curvature within this fraction above the limit still passes (sampling).
    samples : int
        Parameter values a Curve is evaluated at.

    Returns
    -------
    dict
        ``feasible``; ``max_curvature`` (1/m, of the path; ``inf`` at a
        corner); ``min_turning_radius`` (the vehicle's, m) and
        ``curvature_limit`` (1/m); ``violations`` (points tighter than the
        limit) and ``first_violation`` (the first, ``[x, y]``, or ``None``);
        ``cusps`` (reversals of motion); ``reverse_m`` (metres driven
        backwards); ``turns_in_place``; ``footprint_collides`` (``None`` when
        no obstacles were given), ``first_collision`` (the reference point
        ``[x, y]`` of the first pose whose footprint collides),
        ``min_clearance`` (of the reference point) and
        ``footprint_clearance`` (the smallest distance from the footprint to
        an obstacle along the path: 0 when it collides).
        ``feasible`` holds only when the curvature stays within the limit, no
        cusp or backing up is needed unless the vehicle may reverse, no turn
        in place is needed unless it can turn in place, and the footprint
        stays clear.
    """
    if not isinstance(vehicle, Vehicle):
        raise ParameterError(f"vehicle must be a Vehicle, got {type(vehicle).__name__}")
    choice(kind, KINDS, "kind")
    rel_tol = number(rel_tol, "rel_tol", low=0)
    if hasattr(path, "kinks") and hasattr(path, "fn"):
        pts, kappa = _curve_samples(path, samples)
        kind = "curve" if kappa is not None else "polyline"
    else:
        arr = np.asarray(path, dtype=float)
        if arr.ndim != 2 or arr.shape[1] not in (2, 3) or len(arr) < 1 or not np.isfinite(arr).all():
            raise ParameterError(f"path must be a finite (N, 2) or (N, 3) array, got shape {arr.shape}")
        if arr.shape[1] == 3 and headings is None:
            headings = arr[:, 2]
        pts, kappa = arr[:, :2], None
    if headings is not None:
        headings = np.asarray(headings, dtype=float).ravel()
        if len(headings) == len(pts) - 1:  # a heading per step: the last point keeps the last one
            headings = np.r_[headings, headings[-1:]]
        if len(headings) != len(pts) or not np.isfinite(headings).all():
            raise ParameterError(f"headings must give one finite heading per point ({len(pts)}), "
                                 f"got {len(headings)}")
    step, chord, sense = _motion(pts, headings)
    moving = step > _MOVE
    # turns in place: a step without motion whose heading changes
    turns_in_place = 0
    if headings is not None:
        dh = np.abs(_wrap(np.diff(headings)))
        turns_in_place = int(((~moving) & (dh > _TURN)).sum())
    # cusps: the direction of travel flips (heading known) or the chord turns back on itself
    mv = np.flatnonzero(moving)
    if headings is not None:
        cusp_at = mv[1:][sense[mv][1:] != sense[mv][:-1]]
    else:
        back = np.abs(_wrap(np.diff(chord[mv]))) >= math.radians(CUSP_DEG)
        cusp_at = mv[1:][back]
    reverse_m = float(step[moving & (sense < 0)].sum())
    # curvature at each point between two moving steps, cusps left out
    limit = vehicle.max_curvature
    if kind == "curve":
        where, k = pts, kappa
    elif len(mv) >= 2:
        turn = np.abs(_wrap(np.diff(chord[mv])))
        vertex = mv[1:]  # the point where step mv[i] ends and mv[i + 1] starts
        if kind == "polyline":
            k = np.where(turn > _TURN, math.inf, 0.0)
        else:
            k = menger_curvature(pts)  # one value per interior point of the de-duplicated path
        k = np.where(np.isin(vertex, cusp_at), 0.0, k[: len(vertex)])
        where = pts[vertex]
        if kind == "samples" and headings is not None:
            # the arc from each pose to the next: turning by dh over the chord c has curvature 2 sin(dh/2) / c
            dh = np.abs(_wrap(headings[mv + 1] - headings[mv]))
            k, where = 2.0 * np.sin(dh / 2) / step[mv], pts[mv + 1]
            # a step that straddles a reversal goes to the cusp and back: its chord says nothing of the arc
            near_cusp = np.isin(mv, cusp_at) | np.isin(np.r_[mv[1:], -1], cusp_at)
            k = np.where(near_cusp, 0.0, k)
    else:
        where, k = pts[:0], np.zeros(0)
    bad = np.flatnonzero(k > limit * (1 + rel_tol))
    pose_heading = headings if headings is not None else np.r_[chord, chord[-1:]] if len(chord) else np.zeros(1)
    collides, clearance, first_hit, body_clearance = _footprint(pts, pose_heading, vehicle, clearance_fn,
                                                                collision_grid, collision)
    feasible = (len(bad) == 0 and (vehicle.reverse or (len(cusp_at) == 0 and reverse_m == 0))
                and (vehicle.can_turn_in_place or turns_in_place == 0) and not collides)
    return {
        "feasible": bool(feasible),
        "max_curvature": float(k.max()) if len(k) else 0.0,
        "min_turning_radius": vehicle.min_turning_radius,
        "curvature_limit": limit,
        "violations": int(len(bad)),
        "first_violation": [float(v) for v in where[bad[0]]] if len(bad) else None,
        "cusps": int(len(cusp_at)),
        "reverse_m": reverse_m,
        "turns_in_place": turns_in_place,
        "footprint_collides": collides,
        "first_collision": first_hit,
        "min_clearance": clearance,
        "footprint_clearance": body_clearance,
    }
