"""Paths as plain arrays: length, turns and turning points, sampling, distances.

One place for the primitives every stage needs.  Functions take ``(N, 2)``
arrays of world points in metres (or ``(N, 2)`` grid cells, where a turn is a
change of move direction), so they serve grid paths, potential-field
trajectories and smoothed curves alike.  Repeated points carry no direction
and are skipped when turns are measured.
"""

from __future__ import annotations

import math

import numpy as np

from ._paths_kernel import fill_polyline, point_to_segments
from .world.grid import cell_floor

__all__ = ["polyline_length", "cells_length", "signed_turn_angles", "turn_angles", "turning_point_indices",
           "count_turns", "menger_curvature", "max_turn_deg", "heading_reversals", "turn_stats", "start_turn_deg", "sample_polyline", "min_clearance",
           "point_to_polyline_distance", "moving_segments", "sign_reversals", "segment_free", "redundant_turning_points"]

#: Segments shorter than this (m or cells) are repeated points.
_REPEAT = 1e-12


def polyline_length(points) -> float:
    """Sum of the segment lengths of an ``(N, 2)`` polyline (0 for fewer than two points).

    Examples
    --------
    >>> from hybridplan.paths import polyline_length
    >>> polyline_length([(0, 0), (3, 4), (3, 5)])
    6.0
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 2:
        return 0.0
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def cells_length(cells) -> float:
    """Length in cells of a path of 8-neighbour steps (1 or sqrt 2 each); multiply by the resolution for metres.

    Examples
    --------
    >>> from hybridplan.paths import cells_length
    >>> round(cells_length([(0, 0), (0, 1), (1, 2)]), 6)
    2.414214
    """
    c = np.asarray(cells)
    if len(c) < 2:
        return 0.0
    d = np.abs(np.diff(c, axis=0)).sum(axis=1)
    return float((d == 1).sum() + math.sqrt(2.0) * (d == 2).sum())


def moving_segments(points) -> tuple[np.ndarray, np.ndarray]:
    """The non-degenerate segments of a path and the index of the vertex each starts at."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {p.shape}")
    d = np.diff(p, axis=0)
    keep = np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) > _REPEAT)
    return d[keep], keep


def signed_turn_angles(points) -> np.ndarray:
    """Signed heading change (radians, in ``[-pi, pi)``, left positive) at each interior vertex.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.paths import signed_turn_angles
    >>> np.degrees(signed_turn_angles([(0, 0), (1, 0), (1, 1), (2, 1)])).round(1).tolist()
    [90.0, -90.0]
    """
    d, _ = moving_segments(points)
    if len(d) < 2:
        return np.zeros(0)
    a = np.arctan2(d[:, 1], d[:, 0])
    return (np.diff(a) + np.pi) % (2 * np.pi) - np.pi


def turn_angles(points) -> np.ndarray:
    """Absolute heading change (radians, in ``[0, pi]``) at each interior vertex.

    Repeated points are skipped, so a vertex is where two non-degenerate
    segments meet.

    Examples
    --------
    >>> from hybridplan.paths import turn_angles
    >>> import numpy as np
    >>> np.degrees(turn_angles([(0, 0), (1, 0), (2, 1), (2, 2)])).round(1).tolist()
    [45.0, 45.0]
    """
    return np.abs(signed_turn_angles(points))


def turning_point_indices(points, tol_deg: float = 1e-3) -> np.ndarray:
    """Indices (into ``points``) of the vertices where the heading changes by more than ``tol_deg`` degrees.

    On a grid path (cells or their centres) these are paper 001's
    "inflection points": the cells where the move direction changes.

    Examples
    --------
    >>> from hybridplan.paths import turning_point_indices
    >>> turning_point_indices([(0, 0), (0, 1), (0, 2), (1, 3), (2, 3)]).tolist()
    [2, 3]
    """
    d, start = moving_segments(points)
    if len(d) < 2:
        return np.zeros(0, dtype=np.int64)
    return start[1:][turn_angles(points) > math.radians(tol_deg)].astype(np.int64)


def menger_curvature(points) -> np.ndarray:
    """Curvature (1/m) at each interior point: of the circle through it and its two neighbours.

    ``4 * area / (product of the three sides)``; exact for points on a circle,
    an estimate for dense samples of any smooth curve.  Repeated points are
    skipped, as everywhere in this module.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.paths import menger_curvature
    >>> t = np.linspace(0, 1, 5)
    >>> menger_curvature(np.column_stack([2 * np.cos(t), 2 * np.sin(t)])).round(6).tolist()
    [0.5, 0.5, 0.5]
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {p.shape}")
    _, keep = moving_segments(p)
    c = np.vstack([p[keep], p[-1:]]) if len(keep) else p[:1]
    if len(c) < 3:
        return np.zeros(0)
    a, b, d = c[:-2], c[1:-1], c[2:]
    area2 = np.abs((b[:, 0] - a[:, 0]) * (d[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (d[:, 0] - a[:, 0]))
    sides = np.hypot(*(b - a).T) * np.hypot(*(d - b).T) * np.hypot(*(d - a).T)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(sides > 0, 2.0 * area2 / sides, 0.0)


def count_turns(points, tol_deg: float = 1e-3) -> int:
    """Number of vertices where the heading changes by more than ``tol_deg`` degrees (turning points)."""
    return len(turning_point_indices(points, tol_deg))


def max_turn_deg(points) -> float:
    """Largest heading change at one vertex, in degrees (0 for a straight path)."""
    t = turn_angles(points)
    return float(np.degrees(t.max())) if len(t) else 0.0


def heading_reversals(points, min_deg: float = 10.0) -> int:
    """How often the path swings the other way: sign changes between successive turns above ``min_deg``.

    A path that weaves from side to side (paper 001, Fig. 5b) scores high;
    a smooth bend scores 0.

    Examples
    --------
    >>> from hybridplan.paths import heading_reversals
    >>> heading_reversals([(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)])
    2
    """
    return sign_reversals(signed_turn_angles(points), min_deg)


def sign_reversals(turns: np.ndarray, min_deg: float) -> int:
    """How often consecutive turns sharper than ``min_deg`` (turns in radians, signed) change side."""
    t = turns[np.abs(turns) > math.radians(min_deg)]
    return int((np.sign(t[1:]) != np.sign(t[:-1])).sum())


def turn_stats(points, sharp_deg: float = 30.0, tol_deg: float = 1e-3) -> dict:
    """The turn measures of a path from one pass: ``turning_points``, ``sharp_turns``, ``max_turn_deg``, ``heading_reversals``.

    The same numbers as :func:`count_turns` (at ``tol_deg`` and at
    ``sharp_deg``), :func:`max_turn_deg` and :func:`heading_reversals`.

    Examples
    --------
    >>> from hybridplan.paths import turn_stats
    >>> turn_stats([(0, 0), (1, 0), (2, 1), (2, 2)])
    {'turning_points': 2, 'sharp_turns': 2, 'max_turn_deg': 45.0, 'heading_reversals': 0}
    """
    signed = signed_turn_angles(points)
    a = np.abs(signed)
    return {"turning_points": int((a > math.radians(tol_deg)).sum()),
            "sharp_turns": int((a > math.radians(sharp_deg)).sum()),
            "max_turn_deg": float(np.degrees(a.max())) if len(a) else 0.0,
            "heading_reversals": sign_reversals(signed, 10.0)}





def start_turn_deg(points, heading) -> float:
    """Heading change (degrees, in ``[0, 180]``) from ``heading`` (radians) to the path's first move.

    NaN when there is no heading or the path does not move.

    Examples
    --------
    >>> from hybridplan.paths import start_turn_deg
    >>> start_turn_deg([(0, 0), (0, 0), (0, 1), (1, 1)], 0.0)
    90.0
    """
    if heading is None:
        return math.nan
    d, _ = moving_segments(np.asarray(points, dtype=float).reshape(-1, 2))
    if not len(d):
        return math.nan
    a = math.atan2(d[0, 1], d[0, 0]) - float(heading)
    return abs(math.degrees((a + math.pi) % (2 * math.pi) - math.pi))


def sample_polyline(points, step: float) -> np.ndarray:
    """Points along the polyline no further than ``step`` apart, vertices included."""
    p = np.ascontiguousarray(points, dtype=float)
    if step <= 0:
        raise ValueError(f"sampling step must be positive, got {step}")
    if len(p) < 2:
        return p.copy()
    seg = np.diff(p, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(np.int64), 1)
    # sample j of segment i sits at fraction (j + 1) / n[i] along it; compiled, as a vectorised pass of a few
    # hundred points spent most of its time in NumPy's per-call overhead
    return fill_polyline(p, seg, n)


def min_clearance(points, clearance_fn, step: float) -> float:
    """Smallest obstacle distance along a polyline, sampled every ``step`` metres.

    ``clearance_fn`` maps an ``(N, 2)`` array of world points to distances,
    e.g. :meth:`hybridplan.scene.Scene.clearance` or
    ``functools.partial(hybridplan.world.dilation.point_clearance, grid)``.
    """
    p = np.asarray(points, dtype=float)
    if len(p) == 0:
        return math.nan
    return float(np.min(clearance_fn(sample_polyline(p, step))))


def point_to_polyline_distance(points, polyline) -> np.ndarray:
    """Distance from each of ``points`` to the nearest point of ``polyline`` (both ``(N, 2)``, metres).

    Examples
    --------
    >>> from hybridplan.paths import point_to_polyline_distance
    >>> point_to_polyline_distance([(1, 1), (3, 0)], [(0, 0), (2, 0)]).tolist()
    [1.0, 1.0]
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    line = np.asarray(polyline, dtype=float)
    if len(line) == 1:
        return np.hypot(*(p - line[0]).T)
    c = np.ascontiguousarray
    return point_to_segments(c(p[:, 0]), c(p[:, 1]), c(line[:-1, 0]), c(line[:-1, 1]), c(line[1:, 0]), c(line[1:, 1]))


def segment_free(grid, a, b) -> bool:
    """True when the straight segment from world point ``a`` to ``b`` touches no obstacle cell of ``grid``.

    Exact for square cells: every cell whose square meets the segment (a
    corner touched counts) is checked, not samples along it; a segment
    leaving the map is not free.  ``grid`` is a
    :class:`~hybridplan.world.grid.GridMap`.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.paths import segment_free
    >>> g = GridMap(np.array([[False, False], [True, False]]))   # cell (row 1, col 0) blocked
    >>> segment_free(g, (0.5, 0.5), (1.5, 0.9)), segment_free(g, (0.5, 0.5), (0.9, 1.5))
    (True, False)
    >>> segment_free(g, (0.5, 0.5), (1.5, 1.5))        # through the blocked cell's corner
    False
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    res, (ox, oy) = grid.resolution, grid.origin
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    c0, c1 = cell_floor(lo[0], ox, res), cell_floor(hi[0], ox, res)
    r0, r1 = cell_floor(lo[1], oy, res), cell_floor(hi[1], oy, res)
    if c0 < 0 or r0 < 0 or c1 >= grid.width or r1 >= grid.height:
        return False
    rows, cols = np.nonzero(grid.occupancy[r0:r1 + 1, c0:c1 + 1])
    if not len(rows):
        return True
    x0 = ox + (cols + c0) * res
    y0 = oy + (rows + r0) * res
    d = b - a
    # the segment's line against each blocked square's corners: all strictly on one side -> no contact
    side = np.stack([d[0] * (y - a[1]) - d[1] * (x - a[0])
                     for x, y in ((x0, y0), (x0 + res, y0), (x0, y0 + res), (x0 + res, y0 + res))])
    eps = 1e-12 * res * max(1.0, float(np.hypot(*d)))
    apart = (side > eps).all(axis=0) | (side < -eps).all(axis=0)
    return bool(apart.all())


def redundant_turning_points(points, grid, tol_deg: float = 1e-3) -> np.ndarray:
    """Indices of the turning points of a path that can be deleted without a collision.

    The path is reduced to its vertices that matter (start, turning points,
    goal: :func:`turning_point_indices`, so a cell inside a straight run is
    never counted); a turning point is redundant when the straight segment
    from the vertex before it to the vertex after it is free on ``grid``
    (:func:`segment_free`).  Deleting one shortens the path, by the triangle
    inequality.  This is the test behind paper 001's "redundant nodes"
    (section 2.1, Fig. 2), taken one node at a time.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.paths import redundant_turning_points
    >>> open_map = GridMap(np.zeros((4, 4), dtype=bool))
    >>> redundant_turning_points([(0.5, 0.5), (1.5, 1.5), (3.5, 1.5)], open_map).tolist()
    [1]
    >>> walled = GridMap(np.array([[0, 0, 0, 0], [0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]], dtype=bool))
    >>> redundant_turning_points([(0.5, 0.5), (0.5, 3.5), (3.5, 3.5)], walled).tolist()
    []
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 3:
        return np.zeros(0, dtype=np.int64)
    idx = turning_point_indices(p, tol_deg)
    verts = np.concatenate([[0], idx, [len(p) - 1]])
    keep = [verts[i] for i in range(1, len(verts) - 1) if segment_free(grid, p[verts[i - 1]], p[verts[i + 1]])]
    return np.asarray(keep, dtype=np.int64)
