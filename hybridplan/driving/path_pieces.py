"""A path to track, read and cut at its cusps into pieces each driven one way (forward or in reverse).

:func:`~hybridplan.driving.tracking.track` follows a path piece by piece: the
car drives a piece in its direction, stops at its end (a **cusp**), and drives
the next piece the other way.  This module reads what it is given and finds
the pieces.

Where the direction of each step comes from, in this order:

1. ``directions`` (+1 forward, -1 reverse, one per point: the direction in
   which the car moves to *reach* that point, as the car-like planners give it
   in ``PlanResult.arrays["direction"]``; the first point's value is not used);
2. ``headings`` (radians, one per point: the car's orientation, also when it
   backs up): a step runs forward when its chord points along the car, that is
   when ``cos(chord - h_i) + cos(chord - h_{i+1}) >= 0``;
3. the geometry alone, for a vehicle that may reverse: the path starts
   forward, and a chord that turns back on the previous one by at least
   :data:`~hybridplan.driving.feasibility.CUSP_DEG` (170 degrees) is a cusp.
   A vehicle that may not reverse drives such a path forward throughout (a
   turn back is a U-turn it has to make), as the tracker always did.

A :class:`~hybridplan.planners.result.PlanResult` brings its ``points`` and,
when they have one entry per point, its ``arrays["direction"]`` and
``arrays["heading"]``; a :class:`~hybridplan.smoothing.report.SmoothResult`
its sampled ``curve``.  Repeated points are dropped (with their entries).

Examples
--------
>>> import numpy as np
>>> from hybridplan.driving.path_pieces import read_path
>>> there_and_back = [(0, 0), (1, 0), (2, 0), (1, 0.05), (0, 0.05)]
>>> read_path(there_and_back, reverse_ok=True).describe()
'2 pieces (+1 -1) from the geometry, 1 cusp, 2.00 m in reverse'
>>> read_path(there_and_back, directions=[1, 1, 1, -1, -1], reverse_ok=True).bounds
((0, 2), (2, 4))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError
from .feasibility import CUSP_DEG

__all__ = ["PathPieces", "read_path", "piece_table"]

_SAME = 1e-12   # metres: a point this close to the previous one repeats it
_TAIL = 1e-3    # metres: the shortest chord a piece's extension is taken along


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class PathPieces:
    """The path's points and its pieces.

    Attributes
    ----------
    points : (N, 2) ndarray
        World points, repeated points dropped.
    headings : (N,) ndarray or None
        The car's orientation at each point, when known.
    bounds : tuple of (int, int)
        Each piece's first and last point index (a piece ends where the next starts).
    directions : tuple of int
        +1 (forward) or -1 (reverse) per piece.
    source : {"directions", "headings", "geometry"}
        Where the directions came from.
    """

    points: np.ndarray
    headings: np.ndarray | None
    bounds: tuple
    directions: tuple
    source: str

    @property
    def cusps(self) -> int:
        return len(self.bounds) - 1

    def piece_points(self, k: int) -> np.ndarray:
        a, b = self.bounds[k]
        return self.points[a: b + 1]

    def piece_length(self, k: int) -> float:
        return float(np.hypot(*np.diff(self.piece_points(k), axis=0).T).sum())

    @property
    def reverse_m(self) -> float:
        """Metres of the path driven backwards."""
        return float(sum(self.piece_length(k) for k, d in enumerate(self.directions) if d < 0))

    def describe(self) -> str:
        signs = " ".join(f"{d:+d}" for d in self.directions)
        n = self.cusps
        return (f"{len(self.bounds)} piece{'s' * (len(self.bounds) != 1)} ({signs}) from the {self.source}, "
                f"{n} cusp{'s' * (n != 1)}, {self.reverse_m:.2f} m in reverse")


def _points(path):
    """``(points, headings, directions)`` of whatever ``path`` is (arrays only where a result brings them)."""
    headings = directions = None
    if hasattr(path, "points") and hasattr(path, "arrays") and not isinstance(path, np.ndarray):  # a PlanResult
        pts = np.asarray(path.points, dtype=float)
        arrays = path.arrays or {}
        n = len(pts)
        h, d = arrays.get("heading"), arrays.get("direction")
        headings = np.asarray(h, dtype=float).ravel() if h is not None and np.size(h) == n else None
        directions = np.asarray(d, dtype=float).ravel() if d is not None and np.size(d) == n else None
        return pts, headings, directions
    if hasattr(path, "curve") and not isinstance(path, np.ndarray):  # a SmoothResult
        path = path.curve
    try:
        arr = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"path must be an (N, 2) array of world points, got {type(path).__name__}") from None
    return arr, None, None


def _per_point(values, n: int, what: str) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be a sequence of numbers, one per path point") from None
    if len(arr) != n or not np.isfinite(arr).all():
        raise ParameterError(f"{what} must give one finite value per path point ({n}), got {len(arr)}")
    return arr


def read_path(path, *, headings=None, directions=None, reverse_ok: bool = True) -> PathPieces:
    """The :class:`PathPieces` of ``path`` (rules in the module docstring).

    ``headings`` and ``directions`` given here take the place of a result's
    own.  With ``reverse_ok`` false a path without headings or directions is
    one forward piece; whether a vehicle may drive reverse pieces is the
    caller's question.
    """
    arr, own_h, own_d = _points(path)
    if arr.ndim != 2 or arr.shape[1] < 2 or not np.isfinite(arr[:, :2]).all():
        raise ParameterError(f"path must be a finite (N, 2) array of world points, got shape {arr.shape}")
    n = len(arr)
    h = _per_point(headings, n, "headings") if headings is not None else own_h
    d = _per_point(directions, n, "directions") if directions is not None else own_d
    if d is not None and (d == 0).any():
        raise ParameterError("directions must be +1 (forward) or -1 (reverse), never 0")
    pts = arr[:, :2]
    moves = np.hypot(*np.diff(pts, axis=0).T) > _SAME if n else np.zeros(0, dtype=bool)
    keep = np.r_[True, moves] if n else moves
    if keep.sum() < 2:
        raise ParameterError(f"path must have at least 2 distinct points, got {int(keep.sum())}")
    # each step that moves, read on the given points: its start's last repeat (the heading it leaves with, after
    # any turn in place) and its end's first
    j = np.flatnonzero(moves)
    chord = np.arctan2(pts[j + 1, 1] - pts[j, 1], pts[j + 1, 0] - pts[j, 0])
    if d is not None:
        step, source = np.where(d[j + 1] > 0, 1, -1), "directions"
    elif h is not None:
        along = np.cos(chord - h[j]) + np.cos(chord - h[j + 1])
        step, source = np.where(along >= -1e-9, 1, -1), "headings"
    else:
        step, source = np.ones(len(chord), dtype=np.int64), "geometry"
        if reverse_ok and len(chord) > 1:
            back = np.abs(_wrap(np.diff(chord))) >= math.radians(CUSP_DEG)
            step = np.where(np.cumsum(np.r_[0, back]) % 2 == 0, 1, -1)
    flips = np.flatnonzero(step[1:] != step[:-1]) + 1          # the step index where a new piece starts
    starts = np.r_[0, flips]
    ends = np.r_[flips, len(step)]
    bounds = tuple((int(a), int(b)) for a, b in zip(starts, ends))
    return PathPieces(pts[keep], h[keep] if h is not None else None, bounds, tuple(int(step[a]) for a in starts),
                      source)


def _smoothed_curvature(piece: np.ndarray, window: float) -> np.ndarray:
    """Per segment, the signed curvature of the piece in its direction of motion, averaged over ``window`` m of
    arc either side of the segment's middle (the heading's change over the window, divided by its length): exact
    on a sampled circle, and a corner's turn spread over the window instead of a spike."""
    d = np.diff(piece, axis=0)
    n = np.hypot(d[:, 0], d[:, 1])
    theta = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    if len(n) < 2:
        return np.zeros(len(n))
    s0 = np.r_[0.0, np.cumsum(n)]                 # arc at each vertex
    mid = (s0[:-1] + s0[1:]) / 2
    # the heading as a function of arc: theta[j] on segment j; the turn at vertex j spread over nothing.  The
    # heading at arc s is interpolated between the segment middles, so its change over [a, b] is the sum of the
    # vertex turns in between, linearly weighted.
    a = np.clip(mid - window, mid[0], mid[-1])
    b = np.clip(mid + window, mid[0], mid[-1])
    ta, tb = np.interp(a, mid, theta), np.interp(b, mid, theta)
    span = b - a
    return np.where(span > 1e-12, (tb - ta) / np.maximum(span, 1e-12), 0.0)


def piece_table(pieces: PathPieces, extension: float, window: float):
    """The kernel's path: every piece's segments plus a straight extension past its end.

    The extension continues the chord from the last point at least a
    millimetre before the end.  Returns ``(seg, first, last)``: ``seg`` rows
    are start x, y; direction x, y (the whole segment); length; arc length
    from the piece's start; signed curvature in the direction of motion
    (:func:`_smoothed_curvature`, 0 on the extension).  Piece ``k``'s rows are
    ``first[k] .. last[k]`` (its extension, the last row, included).
    """
    rows, first, last = [], [], []
    at = 0
    for k in range(len(pieces.bounds)):
        p = pieces.piece_points(k)
        # the extension runs along the piece's last millimetre at least (a sampled path's last step can be far
        # shorter than the others, its direction then only rounding)
        back = np.hypot(*(p[-1] - p[:-1]).T)
        j = np.flatnonzero(back >= _TAIL)
        tail = p[-1] - p[j[-1] if len(j) else 0]
        ext = np.vstack([p, p[-1] + extension * tail / np.hypot(*tail)])
        d = np.diff(ext, axis=0)
        n = np.hypot(d[:, 0], d[:, 1])
        kappa = np.r_[_smoothed_curvature(p, window), 0.0]
        rows.append(np.column_stack([ext[:-1], d, n, np.r_[0.0, np.cumsum(n)[:-1]], kappa]))
        first.append(at)
        at += len(d)
        last.append(at - 1)
    return np.ascontiguousarray(np.vstack(rows)), np.array(first, dtype=np.int64), np.array(last, dtype=np.int64)
