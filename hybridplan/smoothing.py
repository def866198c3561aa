"""Path smoothing: polyline, Bezier, quasi-uniform B-spline and polynomial fitting, each with a report.

Every smoother takes the planned waypoints (an ``(N, 2)`` array, world
metres) and returns a densely sampled curve; :func:`smooth` adds the report
that says what the curve does to the path: length, curvature, turning points,
how far it leaves the path, its clearance, and whether it collides with the
dilated map (with the first colliding point).  A colliding curve is reported
as such, never as safe.

* :func:`polyline` drops the redundant collinear nodes (paper 001's
  "inflection points" are what remains).
* :func:`bezier_curve`: one Bezier curve with the waypoints as control points,
  through ``scipy.interpolate.BPoly`` (Bernstein basis).
* :func:`bspline_curve`: a quasi-uniform (clamped) B-spline of order ``k``
  (paper 000, eqs. 13-15: ``B_{i,1}`` is piecewise constant, so the degree is
  ``k - 1``) through ``scipy.interpolate.BSpline``, with the waypoints as
  control points, or fitted to them by least squares (``make_lsq_spline``).
* :func:`polynomial_curve`: paper 004's least-squares polynomials; ``x`` and
  ``y`` are each fitted as a polynomial of the chord-length parameter (a single
  ``y = f(x)`` cannot follow a path that turns back), by the normal equations
  as the paper writes them (eqs. 4-7) or by ``numpy.polynomial`` (the checked
  implementation), and refitted ``refits`` times on the fitted curve's own
  chord-length parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import Polynomial
from scipy.interpolate import BPoly, BSpline, make_lsq_spline

from .exceptions import ParameterError
from .maps import GridMap
from .metrics import point_to_polyline_distance, polyline_length, sample_polyline

__all__ = ["polyline", "bezier_curve", "bspline_curve", "polynomial_curve", "smooth", "curve_report",
           "SmoothResult", "curvature", "SMOOTHERS"]


def _waypoints(points) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2 or not np.isfinite(p).all():
        raise ParameterError(f"waypoints must be a finite (N >= 2, 2) array, got shape {p.shape}")
    keep = np.r_[True, np.hypot(*np.diff(p, axis=0).T) > 1e-12]  # repeated points carry no direction
    return p[keep]


def polyline(points, tol: float = 1e-9) -> np.ndarray:
    """The waypoints without the interior nodes that lie on a straight line between their neighbours."""
    p = _waypoints(points)
    if len(p) < 3:
        return p
    keep = [0]
    for i in range(1, len(p) - 1):
        a, b, c = p[keep[-1]], p[i], p[i + 1]
        cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        forward = np.dot(b - a, c - b) > 0
        if abs(cross) > tol * max(np.hypot(*(c - a)), 1.0) or not forward:
            keep.append(i)
    keep.append(len(p) - 1)
    return p[keep]


def _chord_parameter(p: np.ndarray) -> np.ndarray:
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
    return s / s[-1]


def bezier_curve(points, samples: int = 400) -> np.ndarray:
    """One Bezier curve of degree ``N - 1`` with the ``N`` waypoints as control points."""
    p = _waypoints(points)
    curve = BPoly(p[:, None, :], [0.0, 1.0])
    return curve(np.linspace(0.0, 1.0, samples))


def bspline_curve(points, order: int = 4, fit: str = "control", n_control: int | None = None,
                  samples: int = 400) -> np.ndarray:
    """Quasi-uniform (clamped) B-spline of order ``order`` (degree ``order - 1``), paper 000 eqs. 13-15.

    ``fit="control"`` uses the waypoints as control points (the curve starts
    and ends on the path's ends and stays in the control polygon's convex
    hull); ``fit="lsq"`` fits ``n_control`` control points (default: a third
    of the waypoints, at least ``order``) by least squares on the chord-length
    parameter.
    """
    p = _waypoints(points)
    if int(order) != order or order < 2:
        raise ParameterError(f"B-spline order must be a whole number >= 2 (degree order - 1), got {order!r}")
    k = int(order) - 1
    if fit == "control":
        n = len(p)
        if n < order:
            raise ParameterError(f"a B-spline of order {order} needs at least {order} control points, got {n}")
        inner = np.linspace(0.0, 1.0, n - k + 1)[1:-1]
        knots = np.r_[[0.0] * (k + 1), inner, [1.0] * (k + 1)]
        return BSpline(knots, p, k)(np.linspace(0.0, 1.0, samples))
    if fit == "lsq":
        u = _chord_parameter(p)
        n = max(order, len(p) // 3) if n_control is None else int(n_control)
        if not order <= n <= len(p):
            raise ParameterError(f"n_control must be between the order ({order}) and the waypoints ({len(p)})")
        inner = np.quantile(u, np.linspace(0.0, 1.0, n - k + 1)[1:-1])  # Schoenberg-Whitney: knots follow the data
        knots = np.r_[[0.0] * (k + 1), inner, [1.0] * (k + 1)]
        return make_lsq_spline(u, p, knots, k)(np.linspace(0.0, 1.0, samples))
    raise ParameterError(f"fit must be 'control' or 'lsq', got {fit!r}")


def _normal_equations(u: np.ndarray, y: np.ndarray, degree: int) -> np.ndarray:
    """Coefficients theta_0..theta_n from (X'X) theta = X'y, the matrix method of paper 004 (eqs. 6-7)."""
    x = np.vander(u, degree + 1, increasing=True)
    return np.linalg.solve(x.T @ x, x.T @ y)


def polynomial_curve(points, degree: int = 5, refits: int = 0, solver: str = "numpy",
                     samples: int = 400) -> np.ndarray:
    """Least-squares polynomials ``x(s)``, ``y(s)`` of the chord-length parameter (paper 004).

    ``solver="normal"`` solves the normal equations as the paper writes them;
    ``"numpy"`` uses ``numpy.polynomial.Polynomial.fit`` (scaled, better
    conditioned; the two agree to rounding for moderate degrees).  Each of
    the ``refits`` passes fits again to the curve's values at the waypoints,
    on the fitted curve's own chord-length parameter.
    """
    p = _waypoints(points)
    if int(degree) != degree or degree < 1:
        raise ParameterError(f"polynomial degree must be a whole number >= 1, got {degree!r}")
    if degree >= len(p):
        raise ParameterError(f"degree {degree} needs more than {degree} waypoints, got {len(p)}")
    if int(refits) != refits or refits < 0:
        raise ParameterError(f"refits must be a whole number >= 0, got {refits!r}")
    if solver not in ("numpy", "normal"):
        raise ParameterError(f"solver must be 'numpy' or 'normal', got {solver!r}")

    def fit(u, y):
        if solver == "numpy":
            return [Polynomial.fit(u, y[:, j], degree) for j in range(2)]
        return [Polynomial(_normal_equations(u, y[:, j], degree)) for j in range(2)]

    u = _chord_parameter(p)
    target = p
    polys = fit(u, target)
    for _ in range(int(refits)):
        target = np.stack([q(u) for q in polys], axis=1)
        u = _chord_parameter(target) if polyline_length(target) > 0 else u
        polys = fit(u, target)
    s = np.linspace(0.0, 1.0, samples)
    return np.stack([q(s) for q in polys], axis=1)


def curvature(curve) -> np.ndarray:
    """Menger curvature (1/m) at each interior sample: 4 * area / (product of the three sides)."""
    c = np.asarray(curve, dtype=float)
    if len(c) < 3:
        return np.zeros(0)
    a, b, d = c[:-2], c[1:-1], c[2:]
    area2 = np.abs((b[:, 0] - a[:, 0]) * (d[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (d[:, 0] - a[:, 0]))
    sides = np.hypot(*(b - a).T) * np.hypot(*(d - b).T) * np.hypot(*(d - a).T)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(sides > 0, 2.0 * area2 / sides, 0.0)
    return k


def _turning_points(curve, tol: float) -> int:
    """Vertices left after Ramer-Douglas-Peucker simplification at ``tol`` metres, minus the ends."""
    c = np.asarray(curve, dtype=float)
    keep = np.zeros(len(c), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(c) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        d = point_to_polyline_distance(c[i + 1:j], c[[i, j]])
        k = int(np.argmax(d))
        if d[k] > tol:
            keep[i + 1 + k] = True
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return int(keep.sum()) - 2


def curve_report(curve, path, *, collision_grid: GridMap | None = None, clearance_fn=None,
                 turn_tol: float | None = None) -> dict:
    """What a smoothed curve does to the path it smooths.

    Returns ``length``, ``max_curvature`` and ``mean_curvature`` (1/m, on the
    curve resampled every tenth of a grid cell or 5 cm), ``turning_points``
    (vertices of the curve simplified to within ``turn_tol``, default a
    quarter cell), ``max_deviation`` (m, from the path), ``min_clearance`` (m,
    ``clearance_fn``), ``collides`` and ``first_collision`` (against
    ``collision_grid``, normally the dilated map).
    """
    c = np.asarray(curve, dtype=float)
    res = collision_grid.resolution if collision_grid is not None else 0.5
    dense = sample_polyline(c, res / 10)
    k = curvature(sample_polyline(c, max(res / 10, polyline_length(c) / 4000)))
    out = {
        "length": polyline_length(c),
        "max_curvature": float(k.max()) if len(k) else 0.0,
        "mean_curvature": float(k.mean()) if len(k) else 0.0,
        "turning_points": _turning_points(c, res / 4 if turn_tol is None else turn_tol),
        "max_deviation": float(point_to_polyline_distance(dense, path).max()),
        "min_clearance": float(np.min(clearance_fn(dense))) if clearance_fn is not None else math.nan,
        "collides": False,
        "first_collision": None,
    }
    if collision_grid is not None:
        rc = collision_grid.world_to_cell(dense)
        off = (rc[:, 0] < 0) | (rc[:, 0] >= collision_grid.height) | (rc[:, 1] < 0) | (rc[:, 1] >= collision_grid.width)
        hit = off.copy()
        hit[~off] = collision_grid.occupancy[rc[~off, 0], rc[~off, 1]]
        if hit.any():
            out["collides"] = True
            out["first_collision"] = [float(v) for v in dense[int(np.argmax(hit))]]
    return out


SMOOTHERS = {"polyline": polyline, "bezier": bezier_curve, "bspline": bspline_curve, "poly": polynomial_curve}


@dataclass
class SmoothResult:
    """A smoothed curve and its :func:`curve_report`."""

    method: str
    curve: np.ndarray
    report: dict
    params: dict = field(default_factory=dict)


def smooth(points, method: str, *, collision_grid: GridMap | None = None, clearance_fn=None, **params) -> SmoothResult:
    """Smooth waypoints with the named method (``polyline``, ``bezier``, ``bspline``, ``poly``) and report.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.smoothing import smooth
    >>> path = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [4, 3]], dtype=float)
    >>> r = smooth(path, "polyline")
    >>> len(r.curve), r.report["turning_points"]
    (4, 2)
    >>> smooth(path, "bspline", order=3).report["length"] < r.report["length"]
    True
    """
    if method not in SMOOTHERS:
        raise ParameterError(f"unknown smoother {method!r}; choose from {sorted(SMOOTHERS)}")
    try:
        curve = SMOOTHERS[method](points, **params)
    except TypeError as e:
        raise ParameterError(f"smoother {method!r}: {e}") from None
    path = _waypoints(points)
    return SmoothResult(method, curve, curve_report(curve, path, collision_grid=collision_grid,
                                                    clearance_fn=clearance_fn), params)
