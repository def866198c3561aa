"""Path smoothing: polyline, Bezier, quasi-uniform B-spline and polynomial fitting, each with a report.

Every smoother takes the planned waypoints (an ``(N, 2)`` array, world
metres).  :func:`fit_curve` returns the fitted :class:`Curve`, a parametric
curve ``p(u)``, ``0 <= u <= 1``, that knows its own derivatives; the
``*_curve`` functions return it sampled.  :func:`smooth` adds the report that
says what the curve does to the path: length, exact curvature, turning
points, how far it leaves the path, its clearance, and whether it collides
with the dilated map (with the first colliding point).  A colliding curve is
reported as such, never as safe.

* :func:`polyline` drops the redundant collinear nodes (paper 001's
  "inflection points" are what remains).  Its corners have no finite
  curvature, and the report says so (``max_curvature = inf``).
* :func:`bezier_curve`: one Bezier curve with the waypoints as control points
  (:class:`Bezier`, its Bernstein basis evaluated directly), or with
  ``segment=m`` a chain of Bezier pieces of degree ``m`` that share their end
  points, through ``scipy.interpolate.BPoly`` (only C0 where pieces meet: a
  corner there stays a corner).
* :func:`bspline_curve`: a quasi-uniform (clamped) B-spline of order ``k``
  (paper 000, eqs. 13-15: ``B_{i,1}`` is piecewise constant, so the degree is
  ``k - 1``) through ``scipy.interpolate.BSpline``, with the waypoints as
  control points, or fitted to them by least squares (``make_lsq_spline``).
* :func:`polynomial_curve`: paper 004's least-squares polynomials (eqs. 2-7).
  By default ``x`` and ``y`` are each fitted as a polynomial of the
  chord-length parameter; ``parameter="x"`` fits the single ``y = f(x)`` of
  eq. 2, which cannot follow a path that turns back in ``x``.  The
  coefficients come from the normal equations as the paper writes them
  (eq. 6, :func:`normal_equations`) or from ``numpy.polynomial`` (the checked
  implementation), and the fit is repeated ``refits`` times on the fitted
  curve, the paper's iterative optimisation (section 4).
"""

from __future__ import annotations

import math
import numbers
import warnings

import numpy as np
from numpy.polynomial import Polynomial
from scipy.interpolate import BPoly, BSpline, make_lsq_spline

from ..checks import whole
from ..exceptions import ParameterError
from ..paths import menger_curvature, polyline_length, signed_turn_angles
from .bezier import Bezier, elevate
from ..text import excerpt

__all__ = ["Curve", "polyline", "bezier_curve", "bspline_curve", "polynomial_curve", "fit_curve", "normal_equations",
           "least_squares_fit", "chord_parameter", "curvature", "waypoint_influence", "waypoints", "SMOOTHERS"]

_KINK_TOL = 1e-7
#: The most points a curve is sampled at (or its curvature checked at).
MAX_SAMPLES = 1_000_000
#: The most times a polynomial is fitted again to itself (each refit is a whole fit).
MAX_REFITS = 1000
#: Heading changes (radians) per sample below this count as straight.
_STRAIGHT_TOL = 1e-9


def _whole(value, what: str, low: int, note: str = "", high: int | None = None) -> int:
    """``value`` as an int of at least ``low`` (and at most ``high``), else a ParameterError: NaN, infinity, text,
    truth values and fractions alike (``int()`` of them raised ValueError or OverflowError)."""
    ok = (isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))) or (
        isinstance(value, (float, np.floating)) and math.isfinite(value) and value == int(value))
    if not ok or value < low or (high is not None and value > high):
        span = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ParameterError(f"{what} must be a whole number {span}{note}, got {excerpt(value)}")
    return int(value)


def waypoints(points) -> np.ndarray:
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"waypoints must be a finite (N >= 2, 2) array of coordinates, got "
                             f"{excerpt(points)}") from None
    # bounded like the shapes' coordinates: the fits square differences of them, which must not overflow
    if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all() or (p.size and np.abs(p).max() > 1e12):
        raise ParameterError(f"waypoints must be a finite (N >= 2, 2) array of coordinates of at most 1e12 m, "
                             f"got shape {p.shape}")
    keep = np.r_[True, np.hypot(*np.diff(p, axis=0).T) > 1e-12][:len(p)]  # repeated points carry no direction
    if keep.sum() < 2:
        what = "none" if not len(p) else "1 point" if len(p) == 1 else f"{len(p)} copies of one point"
        raise ParameterError(f"waypoints must be at least 2 distinct points, got {what}"
                             + (" (a path of length 0: nothing to smooth)" if len(p) else ""))
    return p[keep]

class Curve:
    """A fitted planar curve ``p(u)``, ``0 <= u <= 1``, with its derivatives.

    Parameters
    ----------
    fn : callable, optional
        ``u -> (len(u), 2)`` points with a ``derivative(nu)`` method
        (:class:`Bezier`, ``BPoly``, ``BSpline`` or a polynomial pair).  ``None`` makes the
        curve the polyline through ``vertices``.
    vertices : (N, 2) array, optional
        The polyline's vertices when ``fn`` is ``None``.
    kinks : array, optional
        Tangent jumps (radians) where pieces of ``fn`` meet with only C0
        continuity.
    """

    def __init__(self, fn=None, vertices=None, kinks=()):
        if (fn is None) == (vertices is None):
            raise ParameterError("a Curve is either a function of u or a polyline's vertices")
        self.fn = fn
        self.vertices = None if vertices is None else np.asarray(vertices, dtype=float)
        k = np.abs(np.asarray(kinks, dtype=float))
        self.kinks = k[k > _KINK_TOL]
        if fn is None:
            self.pieces = len(self.vertices) - 1
        elif isinstance(fn, BSpline):
            self.pieces = len(np.unique(fn.t)) - 1
        else:
            self.pieces = len(getattr(fn, "x", (0, 1))) - 1

    def parameters(self, samples: int) -> np.ndarray:
        """At least ``samples`` evenly spaced ``u``, and at least 16 on every polynomial piece."""
        samples = whole(samples, "samples", low=2, high=MAX_SAMPLES)
        return np.linspace(0.0, 1.0, max(samples, 16 * self.pieces + 1))

    @classmethod
    def polyline(cls, vertices) -> "Curve":
        """The polyline through ``vertices``; its kinks are its turning angles."""
        v = waypoints(vertices)
        turn = signed_turn_angles(v)
        return cls(vertices=v, kinks=turn)

    def sample(self, samples: int = 400) -> np.ndarray:
        """``samples`` points at evenly spaced ``u`` (a polyline: its vertices, which are the curve exactly)."""
        if self.fn is None:
            return self.vertices.copy()
        samples = whole(samples, "samples", low=2, high=MAX_SAMPLES)
        pts = np.asarray(self.fn(np.linspace(0.0, 1.0, samples)), dtype=float)
        if not np.isfinite(pts).all():
            raise ParameterError("the curve cannot be evaluated in floating point (a Bezier of too high a degree?"
                                 " use segment=)")
        return pts

    def _cross_speed(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``|x'y'' - y'x''|`` and ``|p'|`` at ``u``."""
        d1, d2 = self.fn.derivative(1)(u), self.fn.derivative(2)(u)
        return np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]), np.hypot(d1[:, 0], d1[:, 1])

    def curvature(self, u) -> np.ndarray:
        """Exact curvature (1/m) at parameters ``u``: ``|x'y'' - y'x''| / |p'|^3`` (0 on a polyline's segments)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        if self.fn is None:
            return np.zeros(len(u))
        cross, speed = self._cross_speed(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(speed > 0, cross / speed**3, np.where(cross > 0, np.inf, 0.0))

    def bending(self, samples: int = 2001) -> tuple[float, float]:
        """The largest curvature (1/m) and the total absolute turning (rad), exactly.

        The largest curvature is taken over ``samples`` evenly spaced ``u``
        (more if needed for 16 on each polynomial piece);
        it is infinite where the tangent jumps (a corner).  The total turning
        is ``integral |kappa| ds``, the sum of the corners' angles plus the
        integral of ``|x'y'' - y'x''| / |p'|^2 du`` along the smooth pieces.
        """
        corner = float(self.kinks.sum())
        kmax = math.inf if len(self.kinks) else 0.0
        if self.fn is None:
            return kmax, corner
        u = self.parameters(samples)
        cross, speed = self._cross_speed(u)
        if (speed <= 0).any():  # a cusp: the tangent turns without the curve moving
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # the where() drops those
                bend = np.where(speed > 0, cross / np.maximum(speed, 1e-300) ** 2, 0.0)
            return math.inf, corner + float(np.trapezoid(np.nan_to_num(bend, posinf=0.0), u))
        k = cross / speed**3
        return max(kmax, float(k.max())), corner + float(np.trapezoid(cross / speed**2, u))


class _PolyPair:
    """``u -> (x(u), y(u))`` for two ``numpy.polynomial.Polynomial`` in ``u``, closed under ``derivative``."""

    def __init__(self, px: Polynomial, py: Polynomial):
        self.px, self.py = px, py

    def __call__(self, u):
        u = np.asarray(u, dtype=float)
        return np.stack([self.px(u), self.py(u)], axis=-1)

    def derivative(self, nu: int = 1) -> "_PolyPair":
        return _PolyPair(self.px.deriv(nu), self.py.deriv(nu))


def polyline(points, tol: float = 1e-9) -> np.ndarray:
    """The waypoints without the interior nodes that lie on a straight line between their neighbours."""
    p = waypoints(points)
    if len(p) < 3:
        return p
    xs, ys = p[:, 0].tolist(), p[:, 1].tolist()  # plain floats: a loop over numpy scalars costs ten times more
    keep = [0]
    for i in range(1, len(p) - 1):
        a = keep[-1]
        abx, aby = xs[i] - xs[a], ys[i] - ys[a]
        acx, acy = xs[i + 1] - xs[a], ys[i + 1] - ys[a]
        cross = abx * acy - aby * acx
        forward = abx * (xs[i + 1] - xs[i]) + aby * (ys[i + 1] - ys[i]) > 0
        if abs(cross) > tol * max(math.hypot(acx, acy), 1.0) or not forward:
            keep.append(i)
    keep.append(len(p) - 1)
    return p[keep]


def chord_parameter(points) -> np.ndarray:
    """Cumulative chord length of the points, scaled to ``[0, 1]``: the path parameter the fits use."""
    p = np.asarray(points, dtype=float)
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]
    return s / s[-1]


def _bezier(points, segment: int | None = None) -> Curve:
    """One Bezier curve through the waypoints as control points, or a chain of degree-``segment`` pieces."""
    p = waypoints(points)
    m = None if segment is None else _whole(segment, "Bezier segment degree", 1)
    if m is None or m >= len(p) - 1:
        return Curve(Bezier(p))
    starts = list(range(0, len(p) - 1, m))
    pieces = [elevate(p[i:min(i + m, len(p) - 1) + 1], m) for i in starts]
    kinks = []
    for a, b in zip(pieces[:-1], pieces[1:]):  # tangent out of one piece against into the next
        ta, tb = a[-1] - a[-2], b[1] - b[0]
        kinks.append(math.atan2(ta[0] * tb[1] - ta[1] * tb[0], float(np.dot(ta, tb))))
    lengths = [polyline_length(c) for c in pieces]
    x = np.r_[0.0, np.cumsum(lengths)] / sum(lengths)  # pieces share u in proportion to their length
    return Curve(BPoly(np.stack(pieces, axis=1), x), kinks=kinks)


def bezier_curve(points, samples: int = 400, segment: int | None = None) -> np.ndarray:
    """Bezier curve with the waypoints as control points, sampled at ``samples`` points.

    Parameters
    ----------
    points : (N, 2) array
        Control points (paper 000 compares the Bezier with the B-spline on
        the planned waypoints, Figs. 13-16).
    samples : int
        Points returned, at evenly spaced ``u``.
    segment : int, optional
        ``None``: one curve of degree ``N - 1``.  ``m``: consecutive pieces of
        degree ``m`` on ``m + 1`` waypoints each, sharing end points (the last
        piece's degree is raised to ``m``).
    """
    return _bezier(points, segment).sample(samples)


def _bspline(points, order: int = 4, fit: str = "control", n_control: int | None = None) -> Curve:
    p = waypoints(points)
    order = _whole(order, "B-spline order", 2, " (degree order - 1)")
    k = order - 1
    if fit == "control":
        n = len(p)
        if n < order:
            raise ParameterError(f"a B-spline of order {excerpt(order)} needs at least {excerpt(order)} control "
                                 f"points, got {n}")
        inner = np.linspace(0.0, 1.0, n - k + 1)[1:-1]
        knots = np.r_[[0.0] * (k + 1), inner, [1.0] * (k + 1)]
        spline = BSpline(knots, p, k)
    elif fit == "lsq":
        u = chord_parameter(p)
        n = max(order, len(p) // 3) if n_control is None else _whole(n_control, "n_control", 1)
        if not order <= n <= len(p):
            raise ParameterError(f"n_control must be between the order ({excerpt(order)}) and the waypoints "
                                 f"({len(p)}), got {excerpt(n)}")
        inner = np.quantile(u, np.linspace(0.0, 1.0, n - k + 1)[1:-1])  # Schoenberg-Whitney: knots follow the data
        knots = np.r_[[0.0] * (k + 1), inner, [1.0] * (k + 1)]
        spline = make_lsq_spline(u, p, knots, k)
    else:
        raise ParameterError(f"fit must be 'control' or 'lsq', got {excerpt(fit)}")
    if k == 1:  # order 2: the curve is the polygon of its control points, corners and all
        return Curve.polyline(spline.c)
    return Curve(spline)


def bspline_curve(points, order: int = 4, fit: str = "control", n_control: int | None = None,
                  samples: int = 400) -> np.ndarray:
    """Quasi-uniform (clamped) B-spline of order ``order`` (degree ``order - 1``), paper 000 eqs. 13-15.

    ``fit="control"`` uses the waypoints as control points (the curve starts
    and ends on the path's ends and stays in the control polygon's convex
    hull); ``fit="lsq"`` fits ``n_control`` control points (default: a third
    of the waypoints, at least ``order``) by least squares on the chord-length
    parameter.  The knot vector (eq. 15) repeats 0 and 1 ``order`` times and
    spaces the inner knots evenly (``"control"``) or at quantiles of the data
    (``"lsq"``).
    """
    return _bspline(points, order, fit, n_control).sample(samples)


def normal_equations(t, y, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """The matrix and right-hand side of paper 004's normal equations (eq. 6) for ``y ~ sum theta_i t^i``.

    ``M[i, j] = sum_k t_k^(i + j)`` and ``rhs[i] = sum_k t_k^i y_k``; the
    coefficients solve ``M theta = rhs``, i.e. ``theta = (X'X)^-1 X'y`` with
    the Vandermonde matrix ``X`` of eq. 7.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    powers = t[None, :] ** np.arange(2 * degree + 1)[:, None]  # sum_k t_k^m for m = 0..2n
    s = powers.sum(axis=1)
    m = s[np.arange(degree + 1)[:, None] + np.arange(degree + 1)[None, :]]
    return m, powers[:degree + 1] @ y


def least_squares_fit(t, y, degree: int, solver: str = "numpy") -> Polynomial:
    """The degree-``degree`` polynomial that minimises ``H^2 = sum (f(t_i) - y_i)^2`` (paper 004, eq. 3).

    ``solver="normal"`` solves eq. 6 (:func:`normal_equations`) as written;
    ``"numpy"`` is ``Polynomial.fit``, which scales ``t`` to ``[-1, 1]`` and
    solves by an orthogonal factorisation.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if solver not in ("numpy", "normal"):
        raise ParameterError(f"solver must be 'numpy' or 'normal', got {excerpt(solver)}")
    if solver == "numpy":
        with warnings.catch_warnings():  # a rank-deficient fit is an error below, not a warning
            warnings.simplefilter("ignore", np.exceptions.RankWarning)
            f, (_, rank, _, _) = Polynomial.fit(t, y, degree, full=True)
        if rank < degree + 1:
            raise ParameterError(f"degree {degree} is too high for these {len(t)} points: the least-squares "
                                 f"fit is rank-deficient (rank {rank}); lower the degree")
        return f
    m, rhs = normal_equations(t, y, degree)
    try:  # eq. 6 as written: ill-conditioned at high degrees (what paper 004's notebook shows), singular at worst
        return Polynomial(np.linalg.solve(m, rhs))
    except np.linalg.LinAlgError:
        raise ParameterError(f"degree {degree}: the normal equations are singular; lower the degree or use "
                             f"solver='numpy'") from None


def _poly(points, degree: int = 5, refits: int = 0, solver: str = "numpy", parameter: str = "chord",
          reparametrise: bool = True) -> Curve:
    p = waypoints(points)
    if not isinstance(reparametrise, (bool, np.bool_)):
        raise ParameterError(f"reparametrise must be True or False, got {excerpt(reparametrise)}")
    degree = _whole(degree, "polynomial degree", 1)
    if degree >= len(p):
        raise ParameterError(f"degree {excerpt(degree)} needs more than {excerpt(degree)} waypoints, got {len(p)}")
    refits = _whole(refits, "refits", 0, high=MAX_REFITS)
    if parameter == "x":  # eq. 2 as written: y = f(x), sampled from the first waypoint's x to the last's
        x = p[:, 0]
        if len(np.unique(x)) <= degree:
            raise ParameterError(f"y = f(x) of degree {degree} needs more than {degree} distinct x values")
        if x[-1] == x[0]:
            raise ParameterError("y = f(x) cannot join two ends with the same x")
        f = least_squares_fit(x, p[:, 1], degree, solver)
        for _ in range(refits):  # the same abscissae: refitting a fitted polynomial returns it
            f = least_squares_fit(x, f(x), degree, solver)
        xu = Polynomial([x[0], x[-1] - x[0]])
        return Curve(_PolyPair(xu, f(xu)))
    if parameter != "chord":
        raise ParameterError(f"parameter must be 'chord' or 'x', got {excerpt(parameter)}")
    u = chord_parameter(p)
    polys = [least_squares_fit(u, p[:, j], degree, solver) for j in range(2)]
    for _ in range(refits):  # fit again to the fitted curve, on its own chord-length parameter
        target = np.stack([q(u) for q in polys], axis=1)
        if reparametrise and polyline_length(target) > 0:
            u = chord_parameter(target)
        polys = [least_squares_fit(u, target[:, j], degree, solver) for j in range(2)]
    return Curve(_PolyPair(*polys))


def polynomial_curve(points, degree: int = 5, refits: int = 0, solver: str = "numpy", parameter: str = "chord",
                     samples: int = 400, reparametrise: bool = True) -> np.ndarray:
    """Least-squares polynomial fit of the path (paper 004, eqs. 2-7), sampled at ``samples`` points.

    Parameters
    ----------
    points : (N, 2) array
        The A* path's waypoints (paper 004's "control points").
    degree : int
        Degree ``n`` of the polynomial(s), ``n < N``.
    refits : int
        How many times the fitted curve is fitted again (paper 004, section
        4: the path is replaced by the fitted curve and fitted once more).
        With ``parameter="chord"`` each pass fits to the curve's values at the
        waypoints' parameters, re-measured as the chord length of the fitted
        points; with ``"x"`` the abscissae do not move and a refit returns the
        same polynomial (a least-squares fit is a projection).
    reparametrise : bool
        With ``parameter="chord"``: re-measure the chord parameter of the
        fitted points before each refit (the default, paper 004's "fitted
        again" on the new curve).  ``False`` keeps the first abscissae, and
        then a refit returns the same curve up to rounding: refitting moves
        the curve only through the re-measured parameter.
    solver : {"numpy", "normal"}
        ``"normal"`` solves eq. 6 as the paper writes it
        (:func:`normal_equations`); ``"numpy"`` uses
        ``numpy.polynomial.Polynomial.fit`` (scaled, far better conditioned;
        the two agree to rounding for moderate degrees).
    parameter : {"chord", "x"}
        ``"chord"``: ``x(s)`` and ``y(s)`` of the chord-length parameter
        ``s`` in ``[0, 1]``.  ``"x"``: the single ``y = f(x)`` of eq. 2, in
        metres; it cannot follow a path that turns back in ``x``.
    samples : int
        Points returned.
    """
    return _poly(points, degree, refits, solver, parameter, reparametrise).sample(samples)


def _polyline_curve(points) -> Curve:
    return Curve.polyline(polyline(points))


SMOOTHERS = {"polyline": _polyline_curve, "bezier": _bezier, "bspline": _bspline, "poly": _poly}


def fit_curve(points, method: str, **params) -> Curve:
    """The :class:`Curve` a smoother fits to the waypoints (``polyline``, ``bezier``, ``bspline``, ``poly``)."""
    if method not in SMOOTHERS:
        raise ParameterError(f"unknown smoother {method!r}; choose from {sorted(SMOOTHERS)}")
    try:
        return SMOOTHERS[method](points, **params)
    except TypeError as e:
        raise ParameterError(f"smoother {method!r}: {e}") from None


def curvature(curve) -> np.ndarray:
    """Menger curvature (1/m) at each interior sample (:func:`hybridplan.paths.menger_curvature`).

    An estimate for dense samples of a smooth curve; :meth:`Curve.curvature`
    is exact.
    """
    return menger_curvature(curve)


def waypoint_influence(points, index: int, offset, method: str, samples: int = 2001, tol: float = 1e-9,
                       **params) -> dict:
    """How a curve answers when one waypoint moves: how local a smoother is.

    Waypoint ``index`` is shifted by ``offset`` (metres, ``(dx, dy)``) and the
    curve fitted again.  A clamped B-spline of order ``k`` on ``n`` control
    points moves on ``k`` of its ``n - k + 1`` knot spans (less the tails
    below ``tol`` at their ends) and nowhere else.  A Bezier moves everywhere
    in exact arithmetic, but the weight of one control point in a Bezier of
    high degree ``n`` is a bump of width about ``sqrt(u (1 - u) / n)`` around
    its own parameter, and no higher than about ``1 / sqrt(2 pi n u (1 - u))``.

    Returns
    -------
    dict
        ``share``: the fraction of ``samples`` evenly spaced parameter values
        at which the curve moves by more than ``tol`` metres; ``largest``: the
        largest move (m).
    """
    p = waypoints(points)
    moved = p.copy()
    moved[index] += np.asarray(offset, dtype=float)
    a = fit_curve(p, method, **params).sample(samples)
    b = fit_curve(moved, method, **params).sample(samples)
    if a.shape != b.shape:
        raise ParameterError(f"smoother {method!r} gave curves of different size; use a sampled smoother")
    d = np.hypot(*(a - b).T)
    return {"share": float(np.mean(d > tol)), "largest": float(d.max())}


