"""The compiled core of the collision model (numba): a footprint's pose against the obstacle squares.

:mod:`hybridplan.world.collision` describes the model; this module answers its
two questions for one pose at a time, so that a planner's compiled search can
ask them too:

* :func:`pose_free`: does the footprint at ``(x, y, th)`` touch no obstacle
  square (and, on a walled map, stay on the map)?  Each row of cells the
  footprint spans is a horizontal band; the footprint is convex, so its part
  inside a band is convex too and meets exactly the cells of that row whose
  columns its x-extent covers (a cell spans the whole band's height).  One
  prefix sum of the occupancy per row answers "is any of those cells an
  obstacle" at once, so a pose costs a few operations per row, exactly.
* :func:`pose_clearance`: the distance from the footprint to the nearest
  obstacle square, exactly: two disjoint convex polygons are nearest at a
  vertex of one of them, so the distance to a square is the smallest of its
  corners' distances to the footprint and of the footprint's vertices'
  distances to it; the squares come from the buckets of
  :func:`hybridplan.world.dilation.boundary_buckets`, nearest rings first.

Footprints: ``kind`` 0 is a disc of ``radius`` about the reference point;
``kind`` 1 a convex polygon whose vertices ``verts`` (``(n, 2)``, counter-
clockwise, body frame: x forward, y left) are turned by ``th`` and moved to
``(x, y)``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

DISC, POLYGON = 0, 1


@nb.njit(cache=True, inline="always")
def place(verts, x, y, th, wx, wy):
    """The footprint's vertices at pose ``(x, y, th)``, into ``wx``, ``wy``."""
    c, s = math.cos(th), math.sin(th)
    for k in range(verts.shape[0]):
        wx[k] = x + c * verts[k, 0] - s * verts[k, 1]
        wy[k] = y + s * verts[k, 0] + c * verts[k, 1]


@nb.njit(cache=True)
def band_extent(wx, wy, n, yb, yt):
    """``(lo, hi)``: the x-extent of the convex polygon's part with ``yb <= y <= yt`` (``lo > hi``: none)."""
    lo, hi = np.inf, -np.inf
    for k in range(n):
        if yb <= wy[k] <= yt:
            lo = min(lo, wx[k])
            hi = max(hi, wx[k])
        j = k + 1 if k + 1 < n else 0
        ay, by = wy[k], wy[j]
        if ay == by:
            continue
        for yl in (yb, yt):
            if min(ay, by) <= yl <= max(ay, by):
                x = wx[k] + (yl - ay) * (wx[j] - wx[k]) / (by - ay)
                lo = min(lo, x)
                hi = max(hi, x)
    return lo, hi


@nb.njit(cache=True, inline="always")
def _row_hit(prefix, r, lo, hi, res, ox, W, wall):
    """Does the extent ``[lo, hi]`` of row ``r`` meet an obstacle square (or leave a walled map)?"""
    c0 = int(math.floor((lo - ox) / res))
    c1 = int(math.floor((hi - ox) / res))
    if c0 < 0 or c1 >= W:
        if wall:
            return True
        c0 = max(c0, 0)
        c1 = min(c1, W - 1)
        if c0 > c1:
            return False
    return prefix[r, c1 + 1] - prefix[r, c0] > 0


@nb.njit(cache=True)
def pose_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, wx, wy, x, y, th):
    """The footprint at ``(x, y, th)`` touches no obstacle square; its reference point lies on the map.

    ``clr`` holds each cell centre's exact clearance (the map's
    :attr:`~hybridplan.world.grid.GridMap.clearance`): a point of the cell is
    within half a cell diagonal of it, so a pose whose cell keeps more than the
    footprint's ``outer`` (circumscribed) radius is free at once, and one whose
    cell keeps less than its ``inner`` (inscribed) radius collides at once;
    between the two the bands decide.  ``wx``, ``wy`` are scratch arrays of the
    polygon's length.
    """
    H = prefix.shape[0]
    W = prefix.shape[1] - 1
    c = int(math.floor((x - ox) / res)) if abs(x - ox) < 1e300 else -1
    r = int(math.floor((y - oy) / res)) if abs(y - oy) < 1e300 else -1
    if r < 0 or c < 0 or r >= H or c >= W:
        return False
    half = res * 0.7071067811865476
    d = clr[r, c]
    if d - half >= outer:
        return True
    if d + half < inner:
        return False
    if kind == DISC:
        r0 = int(math.floor((y - radius - oy) / res))
        r1 = int(math.floor((y + radius - oy) / res))
        if wall and (r0 < 0 or r1 >= H):
            return False
        for row in range(max(r0, 0), min(r1, H - 1) + 1):
            yb = oy + row * res
            yt = yb + res
            dy = 0.0 if yb <= y <= yt else min(abs(y - yb), abs(y - yt))
            if dy > radius:
                continue
            w = math.sqrt(radius * radius - dy * dy)
            if _row_hit(prefix, row, x - w, x + w, res, ox, W, wall):
                return False
        return True
    place(verts, x, y, th, wx, wy)
    return polygon_free(prefix, wall, res, ox, oy, wx, wy, verts.shape[0])


@nb.njit(cache=True, inline="always")
def _chain_x(wx, wy, a, b, y):
    """x where the edge from vertex ``a`` up to vertex ``b`` reaches height ``y`` (``a``'s own x on a flat one)."""
    dy = wy[b] - wy[a]
    if dy <= 0.0:
        return wx[a]
    t = min(max((y - wy[a]) / dy, 0.0), 1.0)
    return wx[a] + t * (wx[b] - wx[a])


@nb.njit(cache=True)
def polygon_free(prefix, wall, res, ox, oy, wx, wy, n):
    """The convex polygon (vertices ``wx``, ``wy``, counter-clockwise) meets no obstacle cell (nor a wall).

    Its left and right chains run from the lowest vertex up to the highest;
    walking both up one row band at a time, a band's x-extent is the left
    chain's least x and the right chain's greatest there, found at the band's
    ends or at a vertex inside it (the left chain's x is convex in y, the
    right's concave).
    """
    H = prefix.shape[0]
    W = prefix.shape[1] - 1
    ib, it = 0, 0
    for k in range(1, n):
        if wy[k] < wy[ib]:
            ib = k
        if wy[k] > wy[it]:
            it = k
    ymin, ymax = wy[ib], wy[it]
    r0 = int(math.floor((ymin - oy) / res)) if abs(ymin - oy) < 1e300 else -(1 << 62)
    r1 = int(math.floor((ymax - oy) / res)) if abs(ymax - oy) < 1e300 else 1 << 62
    if wall and (r0 < 0 or r1 >= H):
        return False
    rs, re = max(r0, 0), min(r1, H - 1)
    if rs > re:
        return True
    ra, rb = ib, (ib + 1) % n        # the right chain: counter-clockwise from the lowest vertex
    la, lb = ib, (ib - 1 + n) % n    # the left chain: clockwise
    ylo = max(ymin, oy + rs * res)
    while ra != it and wy[rb] < ylo:
        ra, rb = rb, (rb + 1) % n
    while la != it and wy[lb] < ylo:
        la, lb = lb, (lb - 1 + n) % n
    for row in range(rs, re + 1):
        yhi = min(oy + (row + 1) * res, ymax)
        lo = wx[it] if la == it else _chain_x(wx, wy, la, lb, ylo)
        hi = wx[it] if ra == it else _chain_x(wx, wy, ra, rb, ylo)
        while ra != it and wy[rb] <= yhi:
            hi = max(hi, wx[rb])
            ra, rb = rb, (rb + 1) % n
        while la != it and wy[lb] <= yhi:
            lo = min(lo, wx[lb])
            la, lb = lb, (lb - 1 + n) % n
        lo = min(lo, wx[it] if la == it else _chain_x(wx, wy, la, lb, yhi))
        hi = max(hi, wx[it] if ra == it else _chain_x(wx, wy, ra, rb, yhi))
        if _row_hit(prefix, row, lo, hi, res, ox, W, wall):
            return False
        ylo = yhi
    return True


@nb.njit(cache=True)
def one_pose_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, x, y, th):
    """:func:`pose_free` for one pose, with its own scratch arrays (for callers outside compiled code)."""
    n = max(verts.shape[0], 1)
    return pose_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, np.empty(n), np.empty(n), x, y,
                     th)


@nb.njit(cache=True)
def first_collision(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, poses):
    """The index of the first pose (row ``x, y, th``) whose footprint collides, or -1."""
    wx = np.empty(max(verts.shape[0], 1))
    wy = np.empty(max(verts.shape[0], 1))
    for i in range(poses.shape[0]):
        if not pose_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, wx, wy, poses[i, 0],
                         poses[i, 1], poses[i, 2]):
            return i
    return -1


@nb.njit(cache=True)
def poses_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, poses, out):
    """``out[i]``: the footprint at pose ``i`` is free."""
    wx = np.empty(max(verts.shape[0], 1))
    wy = np.empty(max(verts.shape[0], 1))
    for i in range(poses.shape[0]):
        out[i] = pose_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, wx, wy, poses[i, 0],
                           poses[i, 1], poses[i, 2])


@nb.njit(cache=True, inline="always")
def _box_point(px, py, cx, cy, h):
    dx = max(abs(px - cx) - h, 0.0)
    dy = max(abs(py - cy) - h, 0.0)
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def segment_point(px, py, ax, ay, bx, by):
    """The distance from point ``(px, py)`` to the segment from ``(ax, ay)`` to ``(bx, by)``."""
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0 if den == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / den, 0.0), 1.0)
    return math.hypot(px - ax - t * dx, py - ay - t * dy)


@nb.njit(cache=True)
def polygon_square_distance(wx, wy, n, cx, cy, h):
    """Distance from the convex polygon to the square of half-side ``h`` about ``(cx, cy)``; 0 when they meet."""
    # separating axes: x, y and the polygon's edge normals
    xlo, xhi, ylo, yhi = wx[0], wx[0], wy[0], wy[0]
    for k in range(1, n):
        xlo, xhi = min(xlo, wx[k]), max(xhi, wx[k])
        ylo, yhi = min(ylo, wy[k]), max(yhi, wy[k])
    if xlo > cx + h or xhi < cx - h or ylo > cy + h or yhi < cy - h:
        sep = True
    else:
        sep = False
        for k in range(n):
            j = k + 1 if k + 1 < n else 0
            nx_, ny_ = wy[j] - wy[k], wx[k] - wx[j]  # outward for counter-clockwise vertices
            edge = nx_ * wx[k] + ny_ * wy[k]
            # the square's lowest projection on the normal
            low = nx_ * cx + ny_ * cy - h * (abs(nx_) + abs(ny_))
            if low > edge:
                sep = True
                break
    if not sep:
        return 0.0
    best = np.inf
    for k in range(n):
        best = min(best, _box_point(wx[k], wy[k], cx, cy, h))
    for sx in (-h, h):
        for sy in (-h, h):
            for k in range(n):
                j = k + 1 if k + 1 < n else 0
                best = min(best, segment_point(cx + sx, cy + sy, wx[k], wy[k], wx[j], wy[j]))
    return best


@nb.njit(cache=True)
def pose_clearance(centres, start, bx0, by0, size, nx, ny, half, kind, radius, outer, verts, wx, wy, x, y, th,
                   cap):
    """The distance from the footprint at ``(x, y, th)`` to the nearest obstacle square, exact below ``cap``.

    ``centres`` / ``start``: the obstacle squares' centres in buckets of
    ``size`` metres from ``(bx0, by0)``, ``nx`` by ``ny`` of them (a square's
    half side is ``half``).  The rings of buckets round the reference point's
    are visited nearest first; a square in ring ``r`` lies at least ``(r - 1)
    size`` minus its half diagonal from the point, so at least that less
    ``outer`` from the footprint, and the search stops once that exceeds the
    best distance found (or ``cap``: the answer is then ``cap`` or more).
    """
    n = verts.shape[0]
    if kind == POLYGON:
        place(verts, x, y, th, wx, wy)
    cx = int(math.floor((x - bx0) / size))
    cy = int(math.floor((y - by0) / size))
    reach = half * math.sqrt(2.0) + outer
    best = cap
    r = max(0, -cx, cx - (nx - 1), -cy, cy - (ny - 1))
    while True:
        if (r - 1) * size - reach > best:
            break
        if cx - r < 0 and cx + r > nx - 1 and cy - r < 0 and cy + r > ny - 1:
            break
        for by in range(cy - r, cy + r + 1):
            if by < 0 or by >= ny:
                continue
            step = 1 if (by == cy - r or by == cy + r) else 2 * r
            bx = cx - r
            while bx <= cx + r:
                if 0 <= bx < nx:
                    b = by * nx + bx
                    for j in range(start[b], start[b + 1]):
                        if kind == DISC:
                            d = max(_box_point(x, y, centres[j, 0], centres[j, 1], half) - radius, 0.0)
                        else:
                            d = polygon_square_distance(wx, wy, n, centres[j, 0], centres[j, 1], half)
                        if d < best:
                            best = d
                bx += step
        r += 1
    return best


@nb.njit(cache=True)
def edge_clearance(x0, x1, y0, y1, kind, radius, verts, wx, wy, x, y, th):
    """The distance from the footprint to the outside of the map ``[x0, x1] x [y0, y1]`` (0 when it leaves)."""
    if kind == DISC:
        return max(min(x - x0, x1 - x, y - y0, y1 - y) - radius, 0.0)
    place(verts, x, y, th, wx, wy)
    best = np.inf
    for k in range(verts.shape[0]):
        best = min(best, wx[k] - x0, x1 - wx[k], wy[k] - y0, y1 - wy[k])
    return max(best, 0.0)


@nb.njit(cache=True)
def poses_clearance(centres, start, bx0, by0, size, nx, ny, half, wall, extent, kind, radius, outer, verts,
                    poses, cap, running):
    """Each pose's footprint clearance (below ``cap``); with ``running`` each search stops at the smallest so far
    (the path's minimum is then exact, the other values only bounds)."""
    wx = np.empty(max(verts.shape[0], 1))
    wy = np.empty(max(verts.shape[0], 1))
    out = np.empty(poses.shape[0])
    best = cap
    for i in range(poses.shape[0]):
        x, y, th = poses[i, 0], poses[i, 1], poses[i, 2]
        lim = best if running else cap
        d = lim
        if nx > 0:
            d = pose_clearance(centres, start, bx0, by0, size, nx, ny, half, kind, radius, outer, verts, wx, wy, x,
                               y, th, lim)
        if wall:
            d = min(d, edge_clearance(extent[0], extent[1], extent[2], extent[3], kind, radius, verts, wx, wy, x,
                                      y, th))
        out[i] = d
        best = min(best, d)
    return out
