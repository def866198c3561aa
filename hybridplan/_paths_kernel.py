"""The compiled core of :func:`hybridplan.paths.point_to_polyline_distance` (numba)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, error_model="numpy")
def point_to_segments(px, py, ax, ay, bx, by):
    """For each point ``(px[i], py[i])``, the distance to the nearest segment ``(ax[k], ay[k]) - (bx[k], by[k])``.

    The projection onto each segment is clamped to it, so the nearest point
    is on the segment; the loop keeps one running minimum a point instead of
    a points-by-segments array.
    """
    out = np.empty(px.shape[0])
    for i in range(px.shape[0]):
        best = math.inf
        x, y = px[i], py[i]
        for k in range(ax.shape[0]):
            dx, dy = bx[k] - ax[k], by[k] - ay[k]
            den = max(dx * dx + dy * dy, 1e-300)
            t = ((x - ax[k]) * dx + (y - ay[k]) * dy) / den
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            d = math.hypot(x - (ax[k] + t * dx), y - (ay[k] + t * dy))
            if d < best:
                best = d
        out[i] = best
    return out
