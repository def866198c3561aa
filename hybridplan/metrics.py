"""Path quality: length, turns, turning angles and clearance.

All functions take plain ``(N, 2)`` arrays of world points (metres), so they
serve grid paths, potential-field trajectories and smoothed curves alike.
"""

from __future__ import annotations

import math

import numpy as np

from .result import PlanResult, polyline_length

__all__ = ["turn_angles", "count_turns", "max_turn_deg", "heading_reversals", "point_to_polyline_distance", "sample_polyline", "min_clearance",
           "path_metrics", "polyline_length"]


def _segments(points) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {p.shape}")
    d = np.diff(p, axis=0)
    return d[np.hypot(d[:, 0], d[:, 1]) > 1e-12]


def turn_angles(points) -> np.ndarray:
    """Absolute heading change (radians, in ``[0, pi]``) at each interior vertex.

    Repeated points are skipped, so a vertex is where two non-degenerate
    segments meet.

    Examples
    --------
    >>> from hybridplan.metrics import turn_angles
    >>> import numpy as np
    >>> np.degrees(turn_angles([(0, 0), (1, 0), (2, 1), (2, 2)])).round(1).tolist()
    [45.0, 45.0]
    """
    d = _segments(points)
    if len(d) < 2:
        return np.zeros(0)
    a = np.arctan2(d[:, 1], d[:, 0])
    return np.abs((np.diff(a) + np.pi) % (2 * np.pi) - np.pi)


def count_turns(points, tol_deg: float = 1e-3) -> int:
    """Number of vertices where the heading changes by more than ``tol_deg`` degrees.

    On a grid path these are paper 001's "inflection points" (turning nodes).
    """
    return int((turn_angles(points) > math.radians(tol_deg)).sum())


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
    >>> from hybridplan.metrics import heading_reversals
    >>> heading_reversals([(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)])
    2
    """
    d = _segments(points)
    if len(d) < 3:
        return 0
    a = np.arctan2(d[:, 1], d[:, 0])
    t = (np.diff(a) + np.pi) % (2 * np.pi) - np.pi
    t = t[np.abs(t) > math.radians(min_deg)]
    return int((np.sign(t[1:]) != np.sign(t[:-1])).sum())


def sample_polyline(points, step: float) -> np.ndarray:
    """Points along the polyline no further than ``step`` apart, vertices included."""
    p = np.asarray(points, dtype=float)
    if step <= 0:
        raise ValueError(f"sampling step must be positive, got {step}")
    if len(p) < 2:
        return p.copy()
    seg = np.diff(p, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(np.int64), 1)
    # sample j of segment i sits at fraction (j + 1) / n[i] along it: one vectorised pass
    i = np.repeat(np.arange(len(seg)), n)
    j = np.arange(len(i)) - np.repeat(np.cumsum(n) - n, n)
    t = ((j + 1) / n[i])[:, None]
    return np.vstack([p[:1], p[:-1][i] + t * seg[i]])


def min_clearance(points, clearance_fn, step: float) -> float:
    """Smallest obstacle distance along a polyline, sampled every ``step`` metres.

    ``clearance_fn`` maps an ``(N, 2)`` array of world points to distances,
    e.g. :meth:`hybridplan.scene.Scene.clearance` or
    ``functools.partial(hybridplan.maps.point_clearance, grid)``.
    """
    p = np.asarray(points, dtype=float)
    if len(p) == 0:
        return math.nan
    return float(np.min(clearance_fn(sample_polyline(p, step))))


def point_to_polyline_distance(points, polyline) -> np.ndarray:
    """Distance from each of ``points`` to the nearest point of ``polyline`` (both ``(N, 2)``, metres).

    Examples
    --------
    >>> from hybridplan.metrics import point_to_polyline_distance
    >>> point_to_polyline_distance([(1, 1), (3, 0)], [(0, 0), (2, 0)]).tolist()
    [1.0, 1.0]
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    line = np.asarray(polyline, dtype=float)
    if len(line) == 1:
        return np.hypot(*(p - line[0]).T)
    a, b = line[:-1], line[1:]
    ab = b - a
    den = np.maximum((ab * ab).sum(axis=1), 1e-300)
    t = np.clip(((p[:, None, :] - a) * ab).sum(axis=2) / den, 0.0, 1.0)
    near = a + t[..., None] * ab
    return np.linalg.norm(p[:, None, :] - near, axis=2).min(axis=1)


def path_metrics(result_or_points, clearance_fn=None, step: float = 0.05) -> dict:
    """The standard report of a path: length, turns, largest turn, clearance.

    Parameters
    ----------
    result_or_points : PlanResult or (N, 2) array
    clearance_fn : callable, optional
        Distance to the real obstacles (``Scene.clearance``); if given,
        ``min_clearance`` is measured every ``step`` metres along the path.

    Returns
    -------
    dict
        ``length``, ``turning_points``, ``max_turn_deg``, ``heading_reversals``, ``min_clearance``
        (``nan`` without ``clearance_fn`` or path).
    """
    pts = result_or_points.points if isinstance(result_or_points, PlanResult) else result_or_points
    pts = np.asarray(pts, dtype=float)
    if len(pts) == 0:
        return {"length": math.nan, "turning_points": 0, "max_turn_deg": math.nan, "heading_reversals": 0,
                "min_clearance": math.nan}
    return {
        "length": polyline_length(pts),
        "turning_points": count_turns(pts),
        "max_turn_deg": max_turn_deg(pts),
        "heading_reversals": heading_reversals(pts),
        "min_clearance": min_clearance(pts, clearance_fn, step) if clearance_fn is not None else math.nan,
    }
