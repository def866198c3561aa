"""A robot's footprint about its reference point, and the margins that make checks at poses cover the motion.

A footprint is given in the robot's own frame (x forward, y to the left, the
reference point at the origin: a car's rear axle): a disc, a rectangle
``length`` x ``width`` reaching ``rear_overhang`` behind the reference point,
or any convex polygon.  :class:`~hybridplan.world.collision.CollisionModel`
checks it against the obstacles.

>>> from hybridplan.world.footprint import Footprint
>>> car = Footprint.rectangle(4.0, 1.8, rear_overhang=0.8)
>>> round(car.circumscribed_radius, 3), round(car.inscribed_radius, 3)
(3.324, 0.8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import number
from ..exceptions import ParameterError
from ..text import excerpt

__all__ = ["Footprint", "FOOTPRINT_KINDS", "sweep_margin", "curve_margin", "dense_poses"]

#: Sides of the polygon a polygonal footprint is swept by to grow it (:meth:`Footprint.grown`).
_SWEEP_SIDES = 8
#: The footprint shapes.
FOOTPRINT_KINDS = ("disc", "rectangle", "polygon")
#: The largest coordinate of a polygon footprint's vertex, metres (as a scene shape's: products stay finite).
MAX_VERTEX = 1e12


def _convex_ccw(vertices) -> np.ndarray:
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.isfinite(v).all():
        raise ParameterError(f"a polygon footprint needs 3 or more finite (x, y) vertices, got shape {v.shape}")
    if not np.abs(v).max() <= MAX_VERTEX:  # its area and turns multiply two coordinates (1e300 overflowed them)
        raise ParameterError(f"a polygon footprint's vertices must be at most {MAX_VERTEX:g} m from the reference "
                             f"point, got one at {float(np.abs(v).max()):g} m")
    area = 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if area < 0:
        v = v[::-1]
    if not abs(area) > 1e-12:
        raise ParameterError("a polygon footprint must enclose an area")
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    if (cross < -1e-12 * max(1.0, float(np.abs(v).max()) ** 2)).any():
        raise ParameterError("a polygon footprint must be convex (split a concave body into convex parts)")
    return np.ascontiguousarray(v)


@dataclass(frozen=True)
class Footprint:
    """A robot's body about its reference point, in its own frame (x forward, y to the left), metres.

    Build one with :meth:`disc`, :meth:`rectangle` or :meth:`polygon`.

    Attributes
    ----------
    kind : {"disc", "rectangle", "polygon"}
    radius : float
        A disc's radius (0 otherwise).
    vertices : tuple of (x, y)
        A rectangle's or polygon's corners, counter-clockwise (empty for a disc).
    length, width, rear_overhang : float
        A rectangle's (0 otherwise).

    Examples
    --------
    >>> f = Footprint.rectangle(4.3, 2.0, rear_overhang=1.0)
    >>> round(f.inscribed_radius, 3), round(f.circumscribed_radius, 3)
    (1.0, 3.448)
    >>> Footprint.disc(0.5).grown(0.1).radius
    0.6
    """

    kind: str
    radius: float = 0.0
    vertices: tuple = ()
    length: float = 0.0
    width: float = 0.0
    rear_overhang: float = 0.0

    @classmethod
    def disc(cls, radius: float) -> "Footprint":
        return cls("disc", radius=number(radius, "radius", low=0, unit=" of metres"))

    @classmethod
    def rectangle(cls, length: float, width: float, rear_overhang: float | None = None) -> "Footprint":
        """``length`` x ``width``, its back ``rear_overhang`` behind the reference point (default: centred)."""
        length = number(length, "length", low=0, low_open=True, unit=" of metres")
        width = number(width, "width", low=0, low_open=True, unit=" of metres")
        back = length / 2 if rear_overhang is None else number(rear_overhang, "rear_overhang", low=0, high=length,
                                                               unit=" of metres")
        front, w = length - back, width / 2
        corners = ((-back, -w), (front, -w), (front, w), (-back, w))
        return cls("rectangle", vertices=corners, length=length, width=width, rear_overhang=back)

    @classmethod
    def polygon(cls, vertices) -> "Footprint":
        """Any convex polygon (its vertices in either order) about the reference point."""
        v = _convex_ccw(vertices)
        return cls("polygon", vertices=tuple(map(tuple, v.tolist())))

    # -- derived ---------------------------------------------------------------
    @property
    def corners(self) -> np.ndarray:
        """The vertices as an ``(n, 2)`` array (``(0, 2)`` for a disc)."""
        return np.asarray(self.vertices, dtype=float).reshape(-1, 2)

    @property
    def circumscribed_radius(self) -> float:
        """The farthest body point from the reference point."""
        if self.kind == "disc":
            return self.radius
        return float(np.hypot(*self.corners.T).max())

    @property
    def inscribed_radius(self) -> float:
        """The largest disc about the reference point inside the body (0 if the point is on its edge or outside)."""
        if self.kind == "disc":
            return self.radius
        v = self.corners
        e = np.roll(v, -1, axis=0) - v
        # signed distance of the origin inside each edge (counter-clockwise: inside is to the left)
        d = (e[:, 0] * (0 - v[:, 1]) - e[:, 1] * (0 - v[:, 0])) / np.hypot(e[:, 0], e[:, 1])
        return max(float(d.min()), 0.0)

    def grown(self, margin: float) -> "Footprint":
        """A footprint holding every point within ``margin`` of this one: a disc's radius plus ``margin``; a
        rectangle ``margin`` larger all round; a polygon swept by the regular octagon circumscribing a disc of
        radius ``margin`` (its convex hull: exact along the edges, at most 8 % more than ``margin`` at the
        corners, however sharp; mitred corners would reach ``margin / sin(angle / 2)`` out of a sliver's tip)."""
        m = number(margin, "margin", low=0, unit=" of metres")
        if m == 0:
            return self
        if self.kind == "disc":
            return Footprint("disc", radius=self.radius + m)
        if self.kind == "rectangle":
            return Footprint.rectangle(self.length + 2 * m, self.width + 2 * m, self.rear_overhang + m)
        from scipy.spatial import ConvexHull

        a = (np.arange(_SWEEP_SIDES) + 0.5) * (2 * math.pi / _SWEEP_SIDES)
        ring = (m / math.cos(math.pi / _SWEEP_SIDES)) * np.column_stack([np.cos(a), np.sin(a)])
        pts = (self.corners[:, None, :] + ring[None, :, :]).reshape(-1, 2)
        hull = pts[ConvexHull(pts).vertices]
        return Footprint("polygon", vertices=tuple(map(tuple, hull.tolist())))

    def shrunk(self, margin: float) -> "Footprint | None":
        """The points at least ``margin`` inside this footprint (``None`` when none are): a disc's radius less
        ``margin``; a polygon's edges moved in by ``margin``.

        >>> Footprint.rectangle(4.0, 2.0, 1.0).shrunk(0.5).corners.tolist()
        [[-0.5, -0.5], [2.5, -0.5], [2.5, 0.5], [-0.5, 0.5]]
        >>> Footprint.disc(0.3).shrunk(0.5) is None
        True
        """
        m = number(margin, "margin", low=0, unit=" of metres")
        if self.kind == "disc":
            return Footprint("disc", radius=self.radius - m) if self.radius > m else None
        v = self.corners
        e = np.roll(v, -1, axis=0) - v
        nrm = np.column_stack([-e[:, 1], e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]   # inward
        p = v + m * nrm
        out = []
        for k in range(len(v)):
            a, da, b, db = p[k - 1], e[k - 1], p[k], e[k]
            den = da[0] * db[1] - da[1] * db[0]
            t = ((b[0] - a[0]) * db[1] - (b[1] - a[1]) * db[0]) / den
            out.append(a + t * da)
        out = np.asarray(out)
        f = np.roll(out, -1, axis=0) - out
        if not ((f * e).sum(axis=1) > 1e-12).all():  # an edge turned round: the shrunk body is gone
            return None
        return Footprint("polygon", vertices=tuple(map(tuple, out.tolist())))

    def outline(self, pose, samples: int = 32) -> np.ndarray:
        """The body's outline at world ``pose`` ``(x, y, heading)``, closed, for plots."""
        x, y = float(pose[0]), float(pose[1])
        th = float(pose[2]) if len(pose) > 2 else 0.0
        if self.kind == "disc":
            t = np.linspace(0, 2 * math.pi, samples + 1)
            return np.column_stack([x + self.radius * np.cos(t), y + self.radius * np.sin(t)])
        v = np.vstack([self.corners, self.corners[:1]])
        c, s = math.cos(th), math.sin(th)
        return np.column_stack([x + c * v[:, 0] - s * v[:, 1], y + s * v[:, 0] + c * v[:, 1]])

    @classmethod
    def from_dict(cls, data: dict) -> "Footprint":
        """The footprint :meth:`to_dict` wrote (``kind`` and its dimensions)."""
        if not isinstance(data, dict) or data.get("kind") not in FOOTPRINT_KINDS:
            raise ParameterError(f"a footprint is a mapping with kind one of {FOOTPRINT_KINDS}, got {excerpt(data)}")
        if data["kind"] == "disc":
            return cls.disc(data.get("radius", 0.0))
        if data["kind"] == "rectangle":
            return cls.rectangle(data["length"], data["width"], data.get("rear_overhang"))
        return cls.polygon(data["vertices"])

    def to_dict(self) -> dict:
        if self.kind == "disc":
            return {"kind": "disc", "radius": self.radius}
        if self.kind == "rectangle":
            return {"kind": "rectangle", "length": self.length, "width": self.width,
                    "rear_overhang": self.rear_overhang}
        return {"kind": "polygon", "vertices": [list(v) for v in self.vertices]}


def sweep_margin(step: float, reach: float, curvature: float) -> float:
    """Half the farthest any body point moves while the reference point runs ``step`` metres with at most
    ``curvature`` (1/m): ``step (1 + reach curvature) / 2``, ``reach`` the circumscribed radius.

    Grown by it, a footprint checked at poses ``step`` apart along a curve covers the whole motion.

    >>> round(sweep_margin(0.05, 3.0, 0.25), 6)
    0.04375
    """
    if not math.isfinite(curvature):
        raise ParameterError("a motion of unbounded curvature has no sweep margin")
    return 0.5 * step * (1.0 + reach * curvature)


def curve_margin(check_step: float, footprint: Footprint, turning_radius: float, sample_step: float) -> float:
    """How much a car planner grows the footprint: the sweep margin of ``check_step`` at the car's curvature, and the
    sagitta of its returned samples (``sample_step`` apart along arcs of ``turning_radius``), since the report
    interpolates straight between them.

    >>> round(curve_margin(0.025, Footprint.rectangle(4.0, 1.8, 0.8), 3.57, 0.025), 4)
    0.0242
    """
    reach = footprint.circumscribed_radius
    return sweep_margin(check_step, reach, 1.0 / turning_radius) + sample_step ** 2 / (8 * turning_radius) + 1e-9


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def dense_poses(points, headings, step: float):
    """Poses every ``step`` metres (at most) along a polyline, the heading turning evenly along each segment.

    Returns ``(poses (M, 3), source (M,))``: ``source[i]`` is the segment the
    pose lies on (its start point's index).

    >>> poses, src = dense_poses([[0, 0], [1, 0]], [0.0, 0.0], 0.25)
    >>> poses[:, 0].tolist(), src.tolist()
    ([0.0, 0.25, 0.5, 0.75, 1.0], [0, 0, 0, 0, 0])
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    h = np.asarray(headings, dtype=float).reshape(-1)
    if len(pts) < 2:
        return np.column_stack([pts, h[: len(pts)]]), np.zeros(len(pts), dtype=np.int64)
    seg = np.diff(pts, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(np.int64), 1)
    i = np.repeat(np.arange(len(seg)), n)
    frac = (np.arange(len(i)) - np.repeat(np.cumsum(n) - n, n)) / n[i]
    turn = _wrap(np.diff(h))
    xy = np.vstack([pts[:-1][i] + frac[:, None] * seg[i], pts[-1:]])
    th = np.r_[h[:-1][i] + frac * turn[i], h[-1]]
    return np.column_stack([xy, th]), np.r_[i, len(seg) - 1]
