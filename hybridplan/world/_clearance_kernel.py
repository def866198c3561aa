"""The compiled core of :func:`hybridplan.world.dilation.point_clearance`: nearest obstacle square by bucket rings.

The centres of the obstacle squares that touch free space are sorted into
square buckets; a point's search visits the buckets in Chebyshev rings round
its own and stops once no square in a further ring can be nearer than the best
found, so each point costs a few dozen distance evaluations, not one per
obstacle cell, and the answer is exact.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["Buckets", "nearest_square_distance", "rect_circle_distance"]


class Buckets:
    """Square centres ``(N, 2)`` sorted into buckets of ``size`` metres from ``origin``."""

    def __init__(self, centres: np.ndarray, origin, size: float, extent):
        self.size = float(size)
        self.origin = (float(origin[0]), float(origin[1]))
        self.nx = max(1, int(math.ceil((extent[0]) / size)))
        self.ny = max(1, int(math.ceil((extent[1]) / size)))
        bx = np.clip(((centres[:, 0] - self.origin[0]) // size).astype(np.int64), 0, self.nx - 1)
        by = np.clip(((centres[:, 1] - self.origin[1]) // size).astype(np.int64), 0, self.ny - 1)
        key = by * self.nx + bx
        order = np.argsort(key, kind="stable")
        self.centres = np.ascontiguousarray(centres[order], dtype=np.float64)
        self.start = np.searchsorted(key[order], np.arange(self.nx * self.ny + 1)).astype(np.int64)


@nb.njit(cache=True, error_model="numpy")
def nearest_square_distance(pts, centres, start, ox, oy, size, nx, ny, half):
    """For each point, the exact distance to the nearest square of half-side ``half`` centred in ``centres``."""
    n = pts.shape[0]
    out = np.empty(n)
    reach = half * math.sqrt(2.0)
    for i in range(n):
        px = pts[i, 0]
        py = pts[i, 1]
        cx = int(math.floor((px - ox) / size))
        cy = int(math.floor((py - oy) / size))
        best = np.inf
        r = max(0, -cx, cx - (nx - 1), -cy, cy - (ny - 1))  # the first ring that meets the bucket grid
        while True:
            # every centre in ring r is at least (r - 1) buckets away along some axis
            if (r - 1) * size - reach > best:
                break
            if cx - r < 0 and cx + r > nx - 1 and cy - r < 0 and cy + r > ny - 1:
                break  # this ring and every later one lie wholly off the bucket grid
            for by in range(cy - r, cy + r + 1):
                if by < 0 or by >= ny:
                    continue
                edge = by == cy - r or by == cy + r
                step = 1 if edge else 2 * r
                bx = cx - r
                while bx <= cx + r:
                    if 0 <= bx < nx:
                        b = by * nx + bx
                        for j in range(start[b], start[b + 1]):
                            dx = abs(centres[j, 0] - px) - half
                            dy = abs(centres[j, 1] - py) - half
                            if dx < 0.0:
                                dx = 0.0
                            if dy < 0.0:
                                dy = 0.0
                            d = math.sqrt(dx * dx + dy * dy)
                            if d < best:
                                best = d
                    bx += step
            r += 1
        out[i] = best
    return out


@nb.njit(cache=True)
def rect_circle_distance(pts, rects, circles):
    """For each point, the exact distance to the nearest of the rectangles (rows: centre x, y, half width,
    half height) and discs (rows: centre x, y, radius); 0 inside one, inf with none."""
    out = np.empty(pts.shape[0])
    for k in range(pts.shape[0]):
        px, py = pts[k, 0], pts[k, 1]
        best = np.inf
        for j in range(rects.shape[0]):
            dx = max(abs(px - rects[j, 0]) - rects[j, 2], 0.0)
            dy = max(abs(py - rects[j, 1]) - rects[j, 3], 0.0)
            best = min(best, math.hypot(dx, dy))
        for j in range(circles.shape[0]):
            best = min(best, max(math.hypot(px - circles[j, 0], py - circles[j, 1]) - circles[j, 2], 0.0))
        out[k] = best
    return out
