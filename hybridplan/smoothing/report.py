"""What a smoothed curve does to the path it smooths: the report behind :func:`smooth`.

Length, exact curvature (from the curve's derivatives; a corner is infinite),
turning points (bends of at least ``turn_deg``), how far the curve leaves the
path and the path the curve, its clearance to the real obstacles, and whether
it collides with the dilated map, with the first colliding point.  A colliding
curve is reported as such, never as safe.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from ..checks import number
from ..exceptions import ParameterError
from ..paths import point_to_polyline_distance, sample_polyline, signed_turn_angles
from ..world.grid import GridMap
from .curves import Curve, curvature, fit_curve, polyline, waypoints

__all__ = ["curve_report", "smooth", "SmoothResult"]

#: Heading changes (radians) per sample below this count as straight.
_STRAIGHT_TOL = 1e-9


def _bends(points: np.ndarray, turn_deg: float) -> int:
    """Turning points of a densely sampled curve (or a polyline): bends of at least ``turn_deg`` degrees.

    A bend is a maximal run of samples that turn the same way, with no
    straight stretch between them: the arc a smooth curve rounds a corner
    with is one bend, and so is an arc that rounds two corners of the same
    sense at once.  Bends below ``turn_deg`` are not counted.  (On a
    polyline, whose corners are apart by straight segments, every corner is
    a turning point of its own; :func:`curve_report` counts them so.)
    """
    turn = signed_turn_angles(points)
    sign = np.where(np.abs(turn) > _STRAIGHT_TOL, np.sign(turn), 0.0)
    if not sign.any():
        return 0
    starts = np.flatnonzero(np.r_[True, sign[1:] != sign[:-1]])
    total = np.add.reduceat(turn, starts)
    return int(((sign[starts] != 0) & (np.abs(total) >= math.radians(turn_deg) - 1e-12)).sum())


def _max_miss(path: np.ndarray, dense: np.ndarray, step: float) -> float:
    """Largest distance from the path (sampled every ``step``) to the polyline through ``dense``.

    Each path point is measured against the two segments at its nearest
    sample of ``dense`` (found with a k-d tree), so the result is within half
    a sample spacing of the exact distance, and exact where the nearest
    point of the curve lies on those segments.
    """
    pts = sample_polyline(path, step)
    if len(dense) < 2:
        return float(np.hypot(*(pts - dense[0]).T).max())
    _, j = cKDTree(dense).query(pts)
    best = np.full(len(pts), np.inf)
    for lo in (j - 1, j):  # the segment before and the segment after the nearest sample
        lo = np.clip(lo, 0, len(dense) - 2)
        a, b = dense[lo], dense[lo + 1]
        ab = b - a
        t = np.clip(((pts - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-300), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(pts - a - t[:, None] * ab).T))
    return float(best.max())


def curve_report(curve, path, *, collision_grid: GridMap | None = None, clearance_fn=None,
                 turn_deg: float = 10.0, samples: int = 2001) -> dict:
    """What a smoothed curve does to the path it smooths.

    Parameters
    ----------
    curve : Curve or (M, 2) array
        A :class:`Curve` is measured exactly (curvature from its derivatives,
        corners as infinite curvature); an array is taken as dense samples of
        a smooth curve, and its curvature is estimated from them (Menger).
    path : (N, 2) array
        The planned path the curve smooths.
    collision_grid : GridMap, optional
        Normally the dilated map; a curve point in an occupied cell or off the
        map is a collision.
    clearance_fn : callable, optional
        World points -> distance to the real obstacles (``Scene.clearance``).
    turn_deg : float
        The smallest bend counted as a turning point, degrees.
    samples : int
        Parameter values a :class:`Curve` is evaluated at.

    Returns
    -------
    dict
        ``length`` (m); ``max_curvature`` (1/m, ``inf`` at a corner);
        ``mean_curvature`` (1/m, the total absolute turning over the length,
        ``integral |kappa| ds / L``); ``total_turning_deg``; ``kinks``
        (corners, where the tangent jumps); ``turning_points`` (bends of at
        least ``turn_deg``: runs of the curve that turn the same way with no
        straight stretch between them; each corner of a polyline is one);
        ``max_deviation`` (m, the
        largest distance from the curve to the path); ``max_miss`` (m, the
        other way round: the largest distance from the path to the curve,
        within half a sample spacing, a twentieth of a cell; a curve that
        skips part of the path shows here); ``end_error`` (m, how
        far the curve's ends are from the path's start and goal; a
        least-squares fit need not pass through them); ``min_clearance`` (m);
        ``collides`` and ``first_collision`` (the first point, from the start,
        in an occupied cell of ``collision_grid``).
    """
    path = waypoints(path)
    if collision_grid is not None and not isinstance(collision_grid, GridMap):
        raise ParameterError(f"collision_grid must be a GridMap or None, got {type(collision_grid).__name__}")
    if clearance_fn is not None and not callable(clearance_fn):
        raise ParameterError(f"clearance_fn must be a function of world points or None, got "
                             f"{type(clearance_fn).__name__}")
    turn_deg = number(turn_deg, "turn_deg", low=0, high=180, unit=" of degrees")
    if isinstance(curve, Curve):
        c = curve.sample(len(curve.parameters(samples)))
        kmax, turning = curve.bending(samples)
        kinks = len(curve.kinks)
    else:
        c = np.asarray(curve, dtype=float)
        k = curvature(c)
        kmax = float(k.max()) if len(k) else 0.0
        turning = float(np.abs(signed_turn_angles(c)).sum()) if len(c) > 2 else 0.0
        kinks = 0
    if isinstance(curve, Curve) and curve.fn is None:  # a polyline: each corner is a turning point of its own
        turns = int((curve.kinks >= math.radians(turn_deg) - 1e-12).sum())
    else:
        turns = _bends(c, turn_deg)
    res = collision_grid.resolution if collision_grid is not None else 0.5
    chords = np.hypot(*np.diff(c, axis=0).T)
    length = float(chords.sum())
    if len(chords) and 0 < chords.max() <= res / 10:  # dense already: keep every j-th, still res/10 apart
        dense = np.vstack([c[::max(1, int(res / 10 // chords.max()))], c[-1:]])
    else:
        dense = sample_polyline(c, res / 10)
    out = {
        "length": length,
        "max_curvature": kmax,
        "mean_curvature": turning / length if length > 0 else 0.0,
        "total_turning_deg": math.degrees(turning),
        "kinks": kinks,
        "turning_points": turns,
        "max_deviation": float(point_to_polyline_distance(dense, polyline(path)).max()),  # corners: same line
        "max_miss": _max_miss(path, dense, res / 10),
        "end_error": float(max(np.hypot(*(c[0] - path[0])), np.hypot(*(c[-1] - path[-1])))),
        "min_clearance": float(np.min(clearance_fn(dense))) if clearance_fn is not None else math.nan,
        "collides": False,
        "first_collision": None,
    }
    if collision_grid is not None:
        hit = collision_grid.blocked(dense)
        if hit.any():
            out["collides"] = True
            out["first_collision"] = [float(v) for v in dense[int(np.argmax(hit))]]
    return out


@dataclass
class SmoothResult:
    """A smoothed curve (sampled), its :func:`curve_report` and the fitted :class:`Curve`."""

    method: str
    curve: np.ndarray
    report: dict
    params: dict = field(default_factory=dict)
    fitted: Curve | None = None


def smooth(points, method: str, *, collision_grid: GridMap | None = None, clearance_fn=None,
           turn_deg: float = 10.0, samples: int = 400, **params) -> SmoothResult:
    """Smooth waypoints with the named method (``polyline``, ``bezier``, ``bspline``, ``poly``) and report.

    ``params`` go to the smoother (``segment``; ``order``, ``fit``,
    ``n_control``; ``degree``, ``refits``, ``solver``, ``parameter``, ``reparametrise``).  The
    returned ``curve`` has ``samples`` points (a polyline: its vertices); the
    report measures the fitted :class:`Curve` itself (:func:`curve_report`).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.smoothing import smooth
    >>> path = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [4, 3]], dtype=float)
    >>> r = smooth(path, "polyline")
    >>> len(r.curve), r.report["turning_points"], r.report["max_curvature"]
    (4, 2, inf)
    >>> b = smooth(path, "bspline", order=3).report
    >>> b["length"] < r.report["length"], b["max_curvature"] < 2
    (True, True)
    """
    fitted = fit_curve(points, method, **params)
    report = curve_report(fitted, waypoints(points), collision_grid=collision_grid, clearance_fn=clearance_fn,
                          turn_deg=turn_deg)
    return SmoothResult(method, fitted.sample(samples), report, params, fitted)


