"""Rasterising shapes onto an occupancy array in place, in bounded memory, at a cost of the shape's own cells.

Every cell whose square overlaps a shape with positive area is marked (the shapes keep the 1e-9 m tolerances
of :mod:`hybridplan.world.shapes`).  A shape only touches the cells of its bounding box, clipped to the map,
and those in row chunks of at most :data:`CHUNK_CELLS`, so neither a shape as large as the map nor many small
shapes cost more than their cells (the old way allocated a whole-map mask per shape: 300,000 circles on a
1000 x 1000 map took minutes).  A rectangle's test separates into a test of its columns and one of its rows; a
circle's into a distance along each; a polygon fills the cells whose centres are inside by counting edge
crossings along each row (not a point-in-polygon test per cell, which costs cells x vertices), then marks the
cells each edge crosses, found column by column along the edge rather than over the edge's bounding box.

:func:`raster_work` is the number of cell tests a shape costs, which :func:`hybridplan.world.scene.scene_from_dict`
bounds.
"""

from __future__ import annotations

import numpy as np

from .grid import GridMap, cell_floor

__all__ = ["block", "paint_rect", "paint_circle", "paint_polygon", "raster_work", "CHUNK_CELLS"]

#: The most cells one step of a shape's rasterising works on at once (bounds its temporary arrays).
CHUNK_CELLS = 1 << 20
EPS = 1e-9


def block(grid: GridMap, xmin, xmax, ymin, ymax) -> tuple[slice, slice]:
    """The rows and columns (as slices) of the cells that may meet the box, one cell of margin each side."""
    ox, oy = grid.origin
    res = grid.resolution

    def span(lo, hi, o, n):
        a = max(cell_floor(lo, o, res) - 1, 0)
        b = min(cell_floor(hi, o, res) + 2, n)
        return slice(a, max(a, b))

    return span(ymin, ymax, oy, grid.height), span(xmin, xmax, ox, grid.width)


def _cells(sl: slice) -> int:
    return max(0, sl.stop - sl.start)


def raster_work(grid: GridMap, box, edges: int = 0) -> int:
    """The cell tests a shape of bounding box ``box`` (and ``edges`` polygon edges) costs on ``grid``."""
    rows, cols = block(grid, *box)
    return _cells(rows) * _cells(cols) + _cells(rows) * edges


def _row_chunks(rows: slice, width: int, per_row: int = 1):
    step = max(1, CHUNK_CELLS // max(1, width * per_row))
    for a in range(rows.start, rows.stop, step):
        yield a, min(a + step, rows.stop)


def paint_rect(occ: np.ndarray, grid: GridMap, x, y, w, h) -> None:
    """Mark the cells overlapping the rectangle ``[x, x + w] x [y, y + h]``."""
    rows, cols = block(grid, x, x + w, y, y + h)
    if not (_cells(rows) and _cells(cols)):
        return
    ox, oy = grid.origin
    res = grid.resolution
    x0 = ox + np.arange(cols.start, cols.stop) * res
    y0 = oy + np.arange(rows.start, rows.stop) * res
    in_x = (x0 < x + w - EPS) & (x0 + res > x + EPS)
    in_y = (y0 < y + h - EPS) & (y0 + res > y + EPS)
    if in_x.any() and in_y.any():
        c = np.flatnonzero(in_x) + cols.start  # the test is monotone: one run of columns, one of rows
        r = np.flatnonzero(in_y) + rows.start
        occ[r[0]:r[-1] + 1, c[0]:c[-1] + 1] = True


def paint_circle(occ: np.ndarray, grid: GridMap, cx, cy, radius) -> None:
    """Mark the cells whose square comes closer than ``radius`` to ``(cx, cy)``."""
    rows, cols = block(grid, cx - radius, cx + radius, cy - radius, cy + radius)
    if not (_cells(rows) and _cells(cols)):
        return
    ox, oy = grid.origin
    res = grid.resolution
    x0 = ox + np.arange(cols.start, cols.stop) * res
    dx = np.maximum(np.maximum(x0 - cx, cx - (x0 + res)), 0.0)
    for a, b in _row_chunks(rows, len(x0)):
        y0 = oy + np.arange(a, b) * res
        dy = np.maximum(np.maximum(y0 - cy, cy - (y0 + res)), 0.0)
        occ[a:b, cols] |= np.hypot(dx[None, :], dy[:, None]) < radius - EPS


def _fill_centres(occ, grid, v, rows: slice, cols: slice) -> None:
    """Mark the cells of the block whose centres are inside the polygon (even-odd crossings along each row)."""
    ox, oy = grid.origin
    res = grid.resolution
    p, q = v, np.roll(v, -1, axis=0)
    xs = ox + (np.arange(cols.start, cols.stop) + 0.5) * res
    width = len(xs)
    dy_edge = q[:, 1] - p[:, 1]
    slope = np.divide(q[:, 0] - p[:, 0], dy_edge, out=np.zeros(len(v)), where=dy_edge != 0)
    for a, b in _row_chunks(rows, width + len(v)):
        yc = (oy + (np.arange(a, b) + 0.5) * res)[:, None]
        crosses = (p[:, 1] > yc) != (q[:, 1] > yc)  # a horizontal edge never crosses
        xc = np.where(crosses, p[:, 0] + (yc - p[:, 1]) * slope, np.inf)
        first = np.searchsorted(xs, xc.ravel(), side="right").reshape(xc.shape)  # first centre right of it
        n = b - a
        toggles = np.bincount((np.arange(n)[:, None] * (width + 1) + first).ravel(),
                              minlength=n * (width + 1)).reshape(n, width + 1)
        occ[a:b, cols] |= (np.cumsum(toggles[:, :width], axis=1) & 1).astype(bool)


def _floor_cells(coord, origin: float, res: float, n: int) -> np.ndarray:
    """Cell indices of coordinates, held within [-1, n] (the coordinates are bounded, so no int64 overflow)."""
    return np.clip(np.floor((coord - origin) / res), -1, n).astype(np.int64)


def _runs(starts, counts):
    """``starts[i], starts[i] + 1, ..., starts[i] + counts[i] - 1`` for every ``i``, concatenated; and ``i``."""
    owner = np.repeat(np.arange(len(counts)), counts)
    offset = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    return np.repeat(starts, counts) + offset, owner


def _edge_cells(occ, grid, v) -> None:
    """Mark the cells whose open square an edge of the polygon crosses (separating-axis test), visiting only
    the cells near each edge: per column of its span, the rows it passes there and one more each side.  All
    edges at once, in groups of at most about :data:`CHUNK_CELLS` candidate cells."""
    ox, oy = grid.origin
    res = grid.resolution
    p, q = v, np.roll(v, -1, axis=0)
    lo_xy, hi_xy = np.minimum(p, q), np.maximum(p, q)
    c0 = np.maximum(_floor_cells(lo_xy[:, 0], ox, res, grid.width), 0)
    c1 = np.minimum(_floor_cells(hi_xy[:, 0], ox, res, grid.width), grid.width - 1)
    r0 = np.maximum(_floor_cells(lo_xy[:, 1], oy, res, grid.height), 0)
    r1 = np.minimum(_floor_cells(hi_xy[:, 1], oy, res, grid.height), grid.height - 1)
    ncol = np.where((c0 <= c1) & (r0 <= r1), c1 - c0 + 1, 0)
    normal = np.stack([q[:, 1] - p[:, 1], p[:, 0] - q[:, 0]], axis=1)
    offset = (normal * p).sum(axis=1)
    scale = EPS * np.maximum(np.abs(normal).max(axis=1), 1.0)
    dx = q[:, 0] - p[:, 0]
    slope = np.divide(q[:, 1] - p[:, 1], dx, out=np.zeros(len(v)), where=dx != 0)
    estimate = 3 * ncol + np.where(ncol > 0, r1 - r0 + 1, 0)
    group = np.cumsum(estimate) // CHUNK_CELLS
    for g in np.unique(group[ncol > 0]):
        edges = np.flatnonzero((group == g) & (ncol > 0))
        cols, owner = _runs(c0[edges], ncol[edges])
        e = edges[owner]
        xa = np.clip(ox + cols * res, lo_xy[e, 0], hi_xy[e, 0])
        xb = np.clip(ox + (cols + 1) * res, lo_xy[e, 0], hi_xy[e, 0])
        ya, yb = p[e, 1] + (xa - p[e, 0]) * slope[e], p[e, 1] + (xb - p[e, 0]) * slope[e]
        vertical = dx[e] == 0
        lo = np.where(vertical, lo_xy[e, 1], np.minimum(ya, yb))
        hi = np.where(vertical, hi_xy[e, 1], np.maximum(ya, yb))
        rlo = np.clip(_floor_cells(lo, oy, res, grid.height) - 1, r0[e], r1[e])
        rhi = np.clip(_floor_cells(hi, oy, res, grid.height) + 1, r0[e], r1[e])
        rr, k = _runs(rlo, rhi - rlo + 1)
        cc, e = cols[k], e[k]
        x0, y0 = ox + cc * res, oy + rr * res
        sep = ((x0 >= hi_xy[e, 0] - EPS) | (x0 + res <= lo_xy[e, 0] + EPS)
               | (y0 >= hi_xy[e, 1] - EPS) | (y0 + res <= lo_xy[e, 1] + EPS))
        n0, n1 = normal[e, 0], normal[e, 1]
        proj = np.stack([n0 * (x0 + ddx) + n1 * (y0 + ddy) for ddx in (0, res) for ddy in (0, res)])
        sep |= (proj.min(axis=0) >= offset[e] - scale[e]) | (proj.max(axis=0) <= offset[e] + scale[e])
        occ[rr[~sep], cc[~sep]] = True


def paint_polygon(occ: np.ndarray, grid: GridMap, v: np.ndarray) -> None:
    """Mark the cells a simple polygon of vertices ``v`` ``(N, 2)`` overlaps: centres inside, and the cells its
    edges cross."""
    rows, cols = block(grid, v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max())
    if _cells(rows) and _cells(cols):
        _fill_centres(occ, grid, v, rows, cols)
    _edge_cells(occ, grid, v)
