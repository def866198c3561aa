"""The compiled cores of :func:`~hybridplan.paths.point_to_polyline_distance` and
:func:`~hybridplan.paths.sample_polyline` (numba)."""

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


@nb.njit(cache=True)
def fill_polyline(p, seg, n):
    """The vertex ``p[0]``, then for each segment ``i`` (``seg[i] = p[i + 1] - p[i]``) its points ``(j + 1) / n[i]``
    of the way along, ``j = 0 .. n[i] - 1``: the samples of :func:`~hybridplan.paths.sample_polyline`."""
    dims = p.shape[1]
    out = np.empty((n.sum() + 1, dims))
    for d in range(dims):
        out[0, d] = p[0, d]
    k = 1
    for i in range(seg.shape[0]):
        m = n[i]
        for j in range(m):
            t = (j + 1) / m
            for d in range(dims):
                out[k, d] = p[i, d] + t * seg[i, d]
            k += 1
    return out
