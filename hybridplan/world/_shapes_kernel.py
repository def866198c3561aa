"""The compiled core of the collision model against a scene's shapes, exactly (numba).

A scene's obstacles are shapes (axis-aligned rectangles, discs, simple
polygons) and the cells of a base map.  :mod:`._collision_kernel` answers for
cells; this module answers for the shapes, so that the drivability report and
the tracker judge a footprint against the real geometry, not its raster.

Shapes are packed in arrays: ``rects`` rows ``(cx, cy, hx, hy)`` (centre and
half sides), ``circles`` rows ``(cx, cy, radius)``, and the polygons'
vertices ``pv`` with ``poff[k] .. poff[k + 1]`` the rows of polygon ``k`` and
``pbox[k]`` its bounding box ``(xmin, ymin, xmax, ymax)``.  The footprint is a
disc (``kind`` 0, ``radius`` about ``(x, y)``) or a convex polygon placed in
``wx``, ``wy`` (``n`` vertices, counter-clockwise).

Two closed convex sets that do not meet are nearest at a vertex of one of
them; a simple polygon and a convex one meet when two of their edges cross or
one holds a vertex of the other.  Distances are 0 for shapes that meet.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._collision_kernel import DISC, place, segment_point


@nb.njit(cache=True, inline="always")
def _orient(ax, ay, bx, by, cx, cy):
    v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    return 0 if v == 0.0 else (1 if v > 0 else -1)


@nb.njit(cache=True)
def segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
    """Do the closed segments ``ab`` and ``cd`` share a point?"""
    o1, o2 = _orient(ax, ay, bx, by, cx, cy), _orient(ax, ay, bx, by, dx, dy)
    o3, o4 = _orient(cx, cy, dx, dy, ax, ay), _orient(cx, cy, dx, dy, bx, by)
    if o1 != o2 and o3 != o4:
        return True

    return ((o1 == 0 and _on(ax, ay, bx, by, cx, cy)) or (o2 == 0 and _on(ax, ay, bx, by, dx, dy))
            or (o3 == 0 and _on(cx, cy, dx, dy, ax, ay)) or (o4 == 0 and _on(cx, cy, dx, dy, bx, by)))


@nb.njit(cache=True, inline="always")
def _on(px, py, qx, qy, rx, ry):
    """``r`` lies on the segment ``pq``, given that the three are collinear."""
    return min(px, qx) <= rx <= max(px, qx) and min(py, qy) <= ry <= max(py, qy)


@nb.njit(cache=True)
def segments_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between the closed segments ``ab`` and ``cd``."""
    if segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(segment_point(ax, ay, cx, cy, dx, dy), segment_point(bx, by, cx, cy, dx, dy),
               segment_point(cx, cy, ax, ay, bx, by), segment_point(dx, dy, ax, ay, bx, by))


@nb.njit(cache=True)
def convex_point_distance(wx, wy, n, px, py):
    """Distance from a point to the convex polygon (0 inside or on it)."""
    inside = True
    best = np.inf
    for k in range(n):
        j = k + 1 if k + 1 < n else 0
        if (wx[j] - wx[k]) * (py - wy[k]) - (wy[j] - wy[k]) * (px - wx[k]) < 0.0:
            inside = False
        best = min(best, segment_point(px, py, wx[k], wy[k], wx[j], wy[j]))
    return 0.0 if inside else best


@nb.njit(cache=True)
def polygon_contains(pv, a, b, px, py):
    """The point lies inside the simple polygon ``pv[a:b]`` or on its edge."""
    inside = False
    j = b - 1
    for i in range(a, b):
        xi, yi, xj, yj = pv[i, 0], pv[i, 1], pv[j, 0], pv[j, 1]
        if segment_point(px, py, xj, yj, xi, yi) == 0.0:
            return True
        if (yi > py) != (yj > py) and px < (xj - xi) * (py - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside


@nb.njit(cache=True)
def _rect_distance(wx, wy, n, kind, radius, x, y, cx, cy, hx, hy):
    if kind == DISC:
        dx, dy = max(abs(x - cx) - hx, 0.0), max(abs(y - cy) - hy, 0.0)
        return max(math.sqrt(dx * dx + dy * dy) - radius, 0.0)
    xlo, xhi, ylo, yhi = wx[0], wx[0], wy[0], wy[0]
    for k in range(1, n):
        xlo, xhi = min(xlo, wx[k]), max(xhi, wx[k])
        ylo, yhi = min(ylo, wy[k]), max(yhi, wy[k])
    sep = xlo > cx + hx or xhi < cx - hx or ylo > cy + hy or yhi < cy - hy
    if not sep:
        for k in range(n):
            j = k + 1 if k + 1 < n else 0
            nx_, ny_ = wy[j] - wy[k], wx[k] - wx[j]
            if nx_ * cx + ny_ * cy - hx * abs(nx_) - hy * abs(ny_) > nx_ * wx[k] + ny_ * wy[k]:
                sep = True
                break
    if not sep:
        return 0.0
    best = np.inf
    for k in range(n):
        dx, dy = max(abs(wx[k] - cx) - hx, 0.0), max(abs(wy[k] - cy) - hy, 0.0)
        best = min(best, math.sqrt(dx * dx + dy * dy))
    for sx in (-hx, hx):
        for sy in (-hy, hy):
            best = min(best, convex_point_distance(wx, wy, n, cx + sx, cy + sy))
    return best


@nb.njit(cache=True)
def _polygon_distance(pv, a, b, wx, wy, n, kind, radius, x, y):
    if kind == DISC:
        if polygon_contains(pv, a, b, x, y):
            return 0.0
        best = np.inf
        j = b - 1
        for i in range(a, b):
            best = min(best, segment_point(x, y, pv[j, 0], pv[j, 1], pv[i, 0], pv[i, 1]))
            j = i
        return max(best - radius, 0.0)
    if polygon_contains(pv, a, b, wx[0], wy[0]) or convex_point_distance(wx, wy, n, pv[a, 0], pv[a, 1]) == 0.0:
        return 0.0
    best = np.inf
    j = b - 1
    for i in range(a, b):
        for k in range(n):
            m = k + 1 if k + 1 < n else 0
            d = segments_distance(pv[j, 0], pv[j, 1], pv[i, 0], pv[i, 1], wx[k], wy[k], wx[m], wy[m])
            if d < best:
                best = d
                if d == 0.0:
                    return 0.0
        j = i
    return best


@nb.njit(cache=True)
def shapes_distance(rects, circles, pv, poff, pbox, kind, radius, outer, wx, wy, n, x, y, cap):
    """The distance from the footprint to the nearest shape (0 when one meets it), exact below ``cap``."""
    best = cap
    for k in range(rects.shape[0]):
        cx, cy, hx, hy = rects[k, 0], rects[k, 1], rects[k, 2], rects[k, 3]
        dx, dy = max(abs(x - cx) - hx, 0.0), max(abs(y - cy) - hy, 0.0)
        if math.sqrt(dx * dx + dy * dy) - outer >= best:  # cannot be nearer than the best
            continue
        best = min(best, _rect_distance(wx, wy, n, kind, radius, x, y, cx, cy, hx, hy))
    for k in range(circles.shape[0]):
        cx, cy, rho = circles[k, 0], circles[k, 1], circles[k, 2]
        if math.hypot(x - cx, y - cy) - rho - outer >= best:
            continue
        if kind == DISC:
            d = max(math.hypot(x - cx, y - cy) - rho - radius, 0.0)
        else:
            d = max(convex_point_distance(wx, wy, n, cx, cy) - rho, 0.0)
        best = min(best, d)
    for k in range(poff.shape[0] - 1):
        dx = max(pbox[k, 0] - x, 0.0, x - pbox[k, 2])
        dy = max(pbox[k, 1] - y, 0.0, y - pbox[k, 3])
        if math.sqrt(dx * dx + dy * dy) - outer >= best:
            continue
        best = min(best, _polygon_distance(pv, poff[k], poff[k + 1], wx, wy, n, kind, radius, x, y))
    return best


@nb.njit(cache=True)
def shapes_free(rects, circles, pv, poff, pbox, kind, radius, outer, wx, wy, n, x, y):
    """The footprint meets no shape (a disc may touch one: its centre at least ``radius - 1e-9`` from every
    shape, the tolerance the point clearances have)."""
    if kind == DISC:
        return _disc_clear(rects, circles, pv, poff, pbox, radius - 1e-9, x, y)
    return shapes_distance(rects, circles, pv, poff, pbox, kind, radius, outer, wx, wy, n, x, y, np.inf) > 0.0


@nb.njit(cache=True)
def _disc_clear(rects, circles, pv, poff, pbox, lim, x, y):
    for k in range(rects.shape[0]):
        dx, dy = max(abs(x - rects[k, 0]) - rects[k, 2], 0.0), max(abs(y - rects[k, 1]) - rects[k, 3], 0.0)
        if math.sqrt(dx * dx + dy * dy) < lim:
            return False
    for k in range(circles.shape[0]):
        if math.hypot(x - circles[k, 0], y - circles[k, 1]) - circles[k, 2] < lim:
            return False
    for k in range(poff.shape[0] - 1):
        if max(pbox[k, 0] - x, x - pbox[k, 2]) >= lim or max(pbox[k, 1] - y, y - pbox[k, 3]) >= lim:
            continue
        a, b = poff[k], poff[k + 1]
        if polygon_contains(pv, a, b, x, y):
            return False
        j = b - 1
        for i in range(a, b):
            if segment_point(x, y, pv[j, 0], pv[j, 1], pv[i, 0], pv[i, 1]) < lim:
                return False
            j = i
    return True


@nb.njit(cache=True)
def poses_shapes_free(rects, circles, pv, poff, pbox, kind, radius, outer, verts, poses, out):
    """``out[i]``: the footprint at pose ``i`` meets no shape."""
    n = verts.shape[0]
    wx = np.empty(max(n, 1))
    wy = np.empty(max(n, 1))
    for i in range(poses.shape[0]):
        if kind != DISC:
            place(verts, poses[i, 0], poses[i, 1], poses[i, 2], wx, wy)
        out[i] = shapes_free(rects, circles, pv, poff, pbox, kind, radius, outer, wx, wy, n, poses[i, 0], poses[i, 1])


@nb.njit(cache=True)
def poses_shapes_distance(rects, circles, pv, poff, pbox, kind, radius, outer, verts, poses, cap, out):
    """``out[i]``: the footprint's distance to the nearest shape, exact below ``min(cap[i], out[i])`` (the caller's
    bound so far)."""
    n = verts.shape[0]
    wx = np.empty(max(n, 1))
    wy = np.empty(max(n, 1))
    for i in range(poses.shape[0]):
        if kind != DISC:
            place(verts, poses[i, 0], poses[i, 1], poses[i, 2], wx, wy)
        out[i] = shapes_distance(rects, circles, pv, poff, pbox, kind, radius, outer, wx, wy, n, poses[i, 0],
                                 poses[i, 1], min(cap[i], out[i]))
