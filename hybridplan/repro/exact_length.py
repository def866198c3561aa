"""Exact shortest lengths round a dilated rectangle: the geometry oracle for paper 003's world.

:func:`shortest_length_around_rect` is the exact length of the shortest path
around a rectangle grown by a disc (tangent segments and arcs) or by a square
(straight segments): the taut string, i.e. the shorter chain of the convex hull
of the grown obstacle and the two endpoints.  It is the shortest path in the
octile norm too (in any norm, no path round one side of a convex obstacle is
shorter than its hull chain), so with ``metric="octile"`` it is the limit of
eight-direction grid A* as the resolution shrinks, and with
``metric="euclidean"`` a lower bound for any path, smoothed or not, that keeps
the clearance.  The tests check it against a visibility graph solved with
``scipy.sparse.csgraph.dijkstra``.
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import choice, number, point
from ..exceptions import InvalidEndpointError, ParameterError

__all__ = ["shortest_length_around_rect", "largest_dilation", "octile_norm", "SHAPES", "METRICS"]

#: Dilation shapes: a disc (Euclidean) or a square (Chebyshev).
SHAPES = ("disc", "square")
#: Path metrics: Euclidean, or the octile norm of eight-direction moves.
METRICS = ("euclidean", "octile")

_SQRT2 = math.sqrt(2.0)
_OCTANT = math.pi / 4
_TOL = 1e-9
_OCTANT_INTEGRAL = 2.0 * (_SQRT2 - 1.0)  # integral of the octile norm of a unit tangent over 45 degrees


def octile_norm(v) -> float:
    """The octile norm ``max(|x|, |y|) + (sqrt 2 - 1) min(|x|, |y|)``: a length as eight-direction moves measure it.

    Examples
    --------
    >>> from hybridplan.repro.exact_length import octile_norm
    >>> octile_norm((3.0, -1.0)) == 2.0 + 2 ** 0.5
    True
    """
    ax, ay = abs(float(v[0])), abs(float(v[1]))
    return max(ax, ay) + (_SQRT2 - 1.0) * min(ax, ay)


def _octile_turning(theta: float) -> float:
    """Integral from 0 to ``theta`` of the octile norm of the unit tangent ``(-sin t, cos t)``.

    The norm repeats every 45 degrees (in each octant it is ``cos u + (sqrt 2 - 1) sin u`` of the angle
    ``u`` into the octant), so whole octants add ``2 (sqrt 2 - 1)`` each.
    """
    k = math.floor(theta / _OCTANT)
    u = theta - k * _OCTANT
    return k * _OCTANT_INTEGRAL + math.sin(u) - (_SQRT2 - 1.0) * (math.cos(u) - 1.0)


def _boundary_position(t: np.ndarray, lo: np.ndarray, hi: np.ndarray, rho: float, metric: str):
    """Arc length along the rounded box's boundary to the boundary point ``t``, and the boundary's length.

    The boundary runs anticlockwise from the left end of the bottom side:
    bottom side, the arc at the lower-right corner, right side, upper-right
    arc, top, upper-left arc, left side, lower-left arc.
    """
    w, h = (hi - lo).tolist()
    quarter = rho * (math.pi / 2 if metric == "euclidean" else 2 * _OCTANT_INTEGRAL)
    left, right = t[0] <= lo[0] + _TOL, t[0] >= hi[0] - _TOL
    below, above = t[1] <= lo[1] + _TOL, t[1] >= hi[1] - _TOL
    total = 2 * (w + h) + 4 * quarter
    arcs = {(False, False): (w, hi[0], lo[1], -math.pi / 2),         # (left?, above?): start, corner x, y, normal
            (False, True): (w + h + quarter, hi[0], hi[1], 0.0),
            (True, True): (2 * w + h + 2 * quarter, lo[0], hi[1], math.pi / 2),
            (True, False): (2 * w + 2 * h + 3 * quarter, lo[0], lo[1], math.pi)}
    if (left or right) and (below or above):
        start, cx, cy, theta0 = arcs[(left, above)]
        if rho == 0:
            return start, total
        theta = theta0 + (math.atan2(t[1] - cy, t[0] - cx) - theta0) % (2 * math.pi)
        theta = min(theta, theta0 + math.pi / 2)
        turned = theta - theta0 if metric == "euclidean" else _octile_turning(theta) - _octile_turning(theta0)
        return start + rho * turned, total
    if below:
        return t[0] - lo[0], total
    if right:
        return w + quarter + (t[1] - lo[1]), total
    if above:
        return w + h + 2 * quarter + (hi[0] - t[0]), total
    return 2 * w + h + 3 * quarter + (hi[1] - t[1]), total


def _rect_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    return float(np.hypot(*np.maximum(np.maximum(lo - p, p - hi), 0.0)))


def _segment_point_distance(p, q, c) -> float:
    d = q - p
    t = 0.0 if not d.any() else float(np.clip(np.dot(c - p, d) / np.dot(d, d), 0.0, 1.0))
    return float(np.hypot(*(p + t * d - c)))


def _segment_enters(p, q, lo, hi) -> bool:
    """Whether the segment ``p``-``q`` meets the open box ``(lo, hi)`` (Liang-Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    d = q - p
    for axis in range(2):
        for side, bound in ((-1.0, lo[axis] + _TOL), (1.0, hi[axis] - _TOL)):
            num = side * (bound - p[axis])  # inside: side * (x - bound) < 0
            den = side * d[axis]
            if den == 0:
                if num <= 0:
                    return False
            elif den > 0:
                t1 = min(t1, num / den)
            else:
                t0 = max(t0, num / den)
    return t1 - t0 > _TOL


def _blocked(p, q, lo, hi, corners, rho) -> bool:
    if _segment_enters(p, q, lo, hi):
        return True
    if rho == 0:
        return False
    near = min(_rect_distance(p, lo, hi), _rect_distance(q, lo, hi),
               *(_segment_point_distance(p, q, c) for c in corners))
    return near < rho - _TOL


def _tangent_point(p: np.ndarray, corners: np.ndarray, rho: float, side: int) -> np.ndarray:
    """Where the tangent from ``p`` touches the rounded box: ``side=+1`` leaves the box on the ray's right, ``-1`` on its left."""
    ref = math.atan2(*(corners.mean(axis=0) - p)[::-1])
    best = None
    for c in corners:
        v = c - p
        d = float(np.hypot(*v))
        if d <= _TOL:  # the point is this (sharp) corner: the tangent runs to another one
            continue
        alpha = math.asin(min(1.0, rho / d))
        phi = (math.atan2(v[1], v[0]) - ref + math.pi) % (2 * math.pi) - math.pi
        score = side * phi + alpha  # how far the ray turns away from the box's centre to touch this corner's circle
        if best is None or score > best[0]:
            best = (score, c, phi + side * alpha)
    _, c, ang = best
    u = np.array([math.cos(ref + ang), math.sin(ref + ang)])
    return c + rho * side * np.array([-u[1], u[0]])


def shortest_length_around_rect(start, goal, rect, radius: float = 0.0, *, shape: str = "disc",
                                metric: str = "euclidean") -> float:
    """Exact length of the shortest path from ``start`` to ``goal`` round a dilated rectangle.

    The obstacle is the axis-aligned rectangle ``rect = (x, y, width,
    height)`` grown by ``radius``: by a disc (``shape="disc"``, the
    configuration space of a round robot: rounded corners, paper 003's
    dilation by the robot radius) or by a square (``"square"``, every side
    pushed out by ``radius``).  If the straight segment does not enter the
    grown obstacle's interior the answer is its length; otherwise the
    shortest path is the taut string round one side: a tangent segment, the
    obstacle's boundary (arcs of radius ``radius`` at the corners and straight
    sides) and a tangent segment, the shorter of the two sides.  The same
    curve is shortest in any norm, so ``metric="octile"`` gives the shortest
    length as eight-direction grid moves measure it (the limit of grid A*).

    The world's border is not an obstacle here.

    Parameters
    ----------
    start, goal : (float, float)
        World points, metres, outside the grown obstacle (touching is allowed).
    rect : (float, float, float, float)
        Lower-left corner, width, height, metres.
    radius : float
        Dilation radius, metres, ``>= 0``.
    shape : {"disc", "square"}
    metric : {"euclidean", "octile"}

    Returns
    -------
    float
        Metres.

    Raises
    ------
    ParameterError
        A negative radius, a degenerate rectangle, an unknown shape or metric.
    InvalidEndpointError
        ``start`` or ``goal`` inside the grown obstacle.

    Examples
    --------
    Round the corner of a unit square: two straight pieces, or two tangents
    and a quarter arc when the square is grown by a disc.

    >>> from hybridplan.repro.exact_length import shortest_length_around_rect
    >>> round(shortest_length_around_rect((0.5, -0.5), (1.5, 0.75), (0.0, 0.0, 1.0, 1.0)), 6)  # via the corner (1, 0)
    1.608495
    >>> round(shortest_length_around_rect((1.0, -1.0), (2.0, 0.0), (0.0, 0.0, 1.0, 1.0), 1.0), 6)  # quarter circle
    1.570796
    >>> shortest_length_around_rect((0.0, 2.0), (1.0, 2.0), (0.0, 0.0, 1.0, 1.0))   # not in the way
    1.0
    """
    p, q = (np.array(point(v, w, heading=False)) for v, w in ((start, "start"), (goal, "goal")))
    r = number(radius, "radius", low=0, unit=" of metres")
    shape = choice(shape, SHAPES, "shape")
    metric = choice(metric, METRICS, "metric")
    try:
        x, y, w, h = (float(v) for v in rect)
    except (TypeError, ValueError):
        raise ParameterError(f"rect must be four numbers (x, y, width, height), got {rect!r}") from None
    if not all(math.isfinite(v) for v in (x, y, w, h)) or w <= 0 or h <= 0:
        raise ParameterError(f"rect must be finite with width and height > 0, got {rect!r}")
    grow, rho = (0.0, r) if shape == "disc" else (r, 0.0)
    lo, hi = np.array([x - grow, y - grow]), np.array([x + w + grow, y + h + grow])
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])  # counter-clockwise
    for what, pt in (("start", p), ("goal", q)):
        if bool(np.all((pt > lo + _TOL) & (pt < hi - _TOL))) or _rect_distance(pt, lo, hi) < rho - _TOL:
            raise InvalidEndpointError(f"{what} {tuple(pt.tolist())} is inside the obstacle grown by {r:g} m")
    norm = (lambda v: float(np.hypot(*v))) if metric == "euclidean" else octile_norm
    if not _blocked(p, q, lo, hi, corners, rho):
        return norm(q - p)
    best = math.inf
    for turn in (-1, 1):  # -1: clockwise round the obstacle (it stays on the path's right), +1: anticlockwise
        tp, tq = _tangent_point(p, corners, rho, -turn), _tangent_point(q, corners, rho, turn)
        (sp, total), (sq, _) = (_boundary_position(t, lo, hi, rho, metric) for t in (tp, tq))
        along = (turn * (sq - sp)) % total
        if along > total - _TOL:  # the two tangents meet at one boundary point
            along = 0.0
        best = min(best, norm(tp - p) + along + norm(q - tq))
    return best


def largest_dilation(start, goal, rect, shape: str = "disc") -> float:
    """The largest radius by which ``rect`` can grow (disc or square) and leave ``start`` and ``goal`` outside it.

    Examples
    --------
    >>> from hybridplan.repro.exact_length import largest_dilation
    >>> round(largest_dilation((0, 0), (5, 0), (1, -1, 2, 2)), 6)
    1.0
    """
    choice(shape, SHAPES, "shape")
    x, y, w, h = (float(v) for v in rect)
    lo, hi = np.array([x, y]), np.array([x + w, y + h])
    pts = [np.array(point(v, what, heading=False)) for v, what in ((start, "start"), (goal, "goal"))]
    if shape == "disc":
        return min(_rect_distance(pt, lo, hi) for pt in pts)
    return min(float(np.max(np.maximum(lo - pt, pt - hi))) for pt in pts)
