"""The one collision model: a robot's footprint against the real obstacles, exactly.

Every stage that asks "does the robot touch an obstacle here?" asks it here:
the car-like planners' primitives and shots, the OMPL car planners' validity
checks, the drivability report, smoothing's checks, the tracker and the
closed loop.  So a planner's answer and the report's can never disagree.

The model
---------
* **Obstacles** are the occupied cells of the map of the *real* obstacles
  (a scene's :attr:`~hybridplan.world.scene.Scene.grid`: its shapes
  rasterised conservatively, so the cells cover them), each a closed square.
  On a map whose ``border`` is ``"wall"`` everything beyond the outer edge is
  an obstacle too.  On a ``"free"`` map the body may overhang the edge, but
  the reference point must stay on the map (a planner cannot leave it).
* **Footprints** (:class:`Footprint`) are given about the robot's reference
  point (a car's rear axle), in its own frame (x forward, y to the left): a
  disc, a rectangle ``length`` x ``width`` reaching ``rear_overhang`` behind
  the reference point, or any convex polygon.
* **A pose collides** when its footprint meets an obstacle square: exactly,
  by rows of cells (:mod:`._collision_kernel`), not by sampling the body.
* **Clearance** is the exact distance from the footprint to the nearest
  obstacle square (and to a wall border); 0 for a pose that collides.
* **Motion between poses.**  Where a body point moves at most ``delta``
  between two checked poses, every point it passes lies within ``delta / 2``
  of one of them, so checking the footprint grown by ``delta / 2``
  (:meth:`Footprint.grown`) at both covers the whole motion.  The car-like
  planners check that way (:func:`sweep_margin`), so the curves they return
  are free everywhere, not only at their samples; the report and the tracker
  check the poses they are given (dense samples), which the planners' curves
  then pass.

Examples
--------
>>> import numpy as np
>>> from hybridplan.world.grid import GridMap
>>> from hybridplan.world.collision import CollisionModel, Footprint
>>> occ = np.zeros((10, 20), dtype=bool); occ[4:6, 10] = True          # a post at x = 10 m
>>> car = Footprint.rectangle(4.0, 1.8, rear_overhang=0.8)
>>> model = CollisionModel(GridMap(occ, border="wall"), car)
>>> model.free([[5.0, 5.0, 0.0], [7.0, 5.0, 0.0], [8.0, 2.0, np.pi / 2]]).tolist()
[True, False, True]
>>> [round(float(v), 3) for v in model.clearance([[5.0, 5.0, 0.0], [8.0, 2.0, np.pi / 2]])]
[1.8, 1.1]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import number
from ..exceptions import ParameterError
from ._collision_kernel import DISC, POLYGON, first_collision, poses_clearance, poses_free
from ._shapes_kernel import poses_shapes_distance, poses_shapes_free
from .dilation import boundary_buckets
from .grid import GridMap

__all__ = ["Footprint", "CollisionModel", "FOOTPRINT_KINDS", "sweep_margin", "dense_poses"]

#: The footprint shapes.
FOOTPRINT_KINDS = ("disc", "rectangle", "polygon")


def _convex_ccw(vertices) -> np.ndarray:
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.isfinite(v).all():
        raise ParameterError(f"a polygon footprint needs 3 or more finite (x, y) vertices, got shape {v.shape}")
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
        """A footprint holding every point within ``margin`` of this one (a disc's radius plus ``margin``; a
        polygon's edges moved out by ``margin``, its corners mitred)."""
        m = number(margin, "margin", low=0, unit=" of metres")
        if m == 0:
            return self
        if self.kind == "disc":
            return Footprint("disc", radius=self.radius + m)
        if self.kind == "rectangle":
            return Footprint.rectangle(self.length + 2 * m, self.width + 2 * m, self.rear_overhang + m)
        v = self.corners
        e = np.roll(v, -1, axis=0) - v
        nrm = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]
        p = v + m * nrm  # each edge's line moved out, through its moved start
        out = []
        for k in range(len(v)):  # vertex k joins edge k - 1 and edge k
            a, da, b, db = p[k - 1], e[k - 1], p[k], e[k]
            den = da[0] * db[1] - da[1] * db[0]
            t = ((b[0] - a[0]) * db[1] - (b[1] - a[1]) * db[0]) / den
            out.append(a + t * da)
        return Footprint("polygon", vertices=tuple(map(tuple, np.asarray(out).tolist())))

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


class CollisionModel:
    """A footprint against the real obstacles (see the module notes).

    Parameters
    ----------
    grid : GridMap
        The map of the real obstacles (not dilated); its ``border`` says
        whether leaving the map is a collision.  Without ``shapes`` its
        occupied cells are the obstacles.
    footprint : Footprint
    margin : float
        Metres added around the footprint (:meth:`Footprint.grown`).
    shapes : sequence of Rect, Circle or Polygon, optional
        A scene's geometric obstacles: then these, exactly, and the occupied
        cells of ``base`` are the obstacles, and ``grid`` (their conservative
        raster, which covers them) only answers the easy poses first.
    base : GridMap, optional
        With ``shapes``: a base map's cells (same placement as ``grid``).

    Use :meth:`of_scene` for a scene's exact model and :meth:`conservative` for
    the cells-only model the planners search with: the cells cover the shapes,
    so a pose free for it is free for the exact one.
    """

    def __init__(self, grid: GridMap, footprint: Footprint, margin: float = 0.0, *, shapes=None,
                 base: GridMap | None = None):
        if not isinstance(grid, GridMap):
            raise ParameterError(f"grid must be a GridMap, got {type(grid).__name__}")
        if not isinstance(footprint, Footprint):
            raise ParameterError(f"footprint must be a Footprint, got {type(footprint).__name__}")
        self.grid = grid
        self.base = footprint
        self.margin = number(margin, "margin", low=0, unit=" of metres")
        self.footprint = footprint.grown(self.margin)
        f = self.footprint
        self._kind = DISC if f.kind == "disc" else POLYGON
        self._verts = np.ascontiguousarray(f.corners, dtype=np.float64)
        self.inner, self.outer = f.inscribed_radius, f.circumscribed_radius
        self.shapes = tuple(shapes) if shapes else ()
        self.base_map = None
        if self.shapes or base is not None:
            b = base if base is not None else grid.replace(occupancy=np.zeros(grid.shape, dtype=bool))
            if b.shape != grid.shape or b.resolution != grid.resolution or b.origin != grid.origin:
                raise ParameterError("the base map must have the grid's shape, resolution and origin")
            self.base_map = b.replace(border=grid.border)
            self._packed = pack_shapes(self.shapes)

    @classmethod
    def of_scene(cls, scene, footprint: Footprint | None = None, margin: float = 0.0) -> "CollisionModel":
        """The exact model of a :class:`~hybridplan.world.scene.Scene`: its shapes and base map's cells."""
        return cls(scene.grid, scene.vehicle.footprint if footprint is None else footprint, margin,
                   shapes=scene.shapes, base=scene.base)

    @property
    def exact_shapes(self) -> bool:
        """The obstacles include shapes checked exactly (not only cells)."""
        return self.base_map is not None

    def conservative(self) -> "CollisionModel":
        """The same footprint against the cells of ``grid`` only (the raster covers the shapes)."""
        if not self.exact_shapes:
            return self
        return CollisionModel(self.grid, self.base, self.margin)

    def __repr__(self):
        what = f", {len(self.shapes)} shapes exactly" if self.exact_shapes else ""
        return f"CollisionModel({self.grid.name or 'map'} {self.grid.shape}, {self.footprint.to_dict()}{what})"

    # -- what compiled callers pass -------------------------------------------
    def kernel_args(self) -> tuple:
        """``(prefix, clearance, wall, res, ox, oy, inner, outer, kind, radius, verts)``: the leading arguments of
        the compiled cell check (``pose_free`` and ``first_collision`` of ``hybridplan.world._collision_kernel``),
        for ``grid``'s cells."""
        return self._cell_args(self.grid)

    def _cell_args(self, g: GridMap) -> tuple:
        return (row_prefix(g), g.clearance, g.border == "wall", g.resolution, g.origin[0], g.origin[1],
                self.inner, self.outer, self._kind, self.footprint.radius, self._verts)

    # -- questions ---------------------------------------------------------------
    def _poses(self, poses) -> np.ndarray:
        p = np.asarray(poses, dtype=float)
        if p.ndim == 1:
            p = p[None, :]
        if p.ndim != 2 or p.shape[1] not in (2, 3):
            raise ParameterError(f"poses must have shape (N, 3) (x, y, heading) or (N, 2), got {np.shape(poses)}")
        if p.shape[1] == 2:
            if self._kind != DISC:
                raise ParameterError("a polygonal footprint needs headings: poses of shape (N, 3)")
            p = np.column_stack([p, np.zeros(len(p))])
        if not np.isfinite(p).all():
            raise ParameterError("poses must be finite")
        return np.ascontiguousarray(p)

    def free(self, poses) -> np.ndarray:
        """For each pose: its footprint touches no obstacle (and its reference point is on the map)."""
        p = self._poses(poses)
        out = np.empty(len(p), dtype=bool)
        poses_free(*self.kernel_args(), p, out)
        if self.exact_shapes and not out.all():  # the raster's answer stands where it is free; the rest exactly
            rest = np.flatnonzero(~out)
            q = np.ascontiguousarray(p[rest])
            ok = np.empty(len(q), dtype=bool)
            poses_free(*self._cell_args(self.base_map), q, ok)
            on_shapes = np.empty(len(q), dtype=bool)
            poses_shapes_free(*self._packed, self._kind, self.footprint.radius, self.outer, self._verts, q,
                              on_shapes)
            out[rest] = ok & on_shapes
        return out

    def first_collision(self, poses) -> int:
        """The index of the first pose whose footprint collides, or -1."""
        if not self.exact_shapes:
            return int(first_collision(*self.kernel_args(), self._poses(poses)))
        bad = np.flatnonzero(~self.free(poses))
        return int(bad[0]) if len(bad) else -1

    def clearance(self, poses, cap: float = math.inf, running: bool = False) -> np.ndarray:
        """For each pose, the distance (m) from its footprint to the nearest obstacle (0 where it collides).

        Values at or above ``cap`` come out as ``cap``; with ``running``, each
        pose's search stops at the smallest distance found so far, so only the
        minimum over the poses is exact (:meth:`min_clearance`).
        """
        p = self._poses(poses)
        g = self.base_map if self.exact_shapes else self.grid
        d = self._cell_clearance(g, p, float(cap), running)
        if self.shapes:  # each pose's shape search stops at what the cells already gave (or their minimum)
            bound = np.full(len(p), float(d.min())) if (running and len(d)) else d.copy()
            out = bound.copy()
            poses_shapes_distance(*self._packed, self._kind, self.footprint.radius, self.outer, self._verts, p,
                                  bound, out)
            d = np.minimum(d, out)
        d[~self.free(p)] = 0.0
        return d

    def _cell_clearance(self, g: GridMap, p: np.ndarray, cap: float, running: bool) -> np.ndarray:
        b = boundary_buckets(g)
        if b is None:
            centres, start, bx0, by0, size, nx, ny = np.zeros((0, 2)), np.zeros(1, np.int64), 0.0, 0.0, 1.0, 0, 0
        else:
            centres, start, (bx0, by0), size, nx, ny = b.centres, b.start, b.origin, b.size, b.nx, b.ny
        return poses_clearance(centres, start, bx0, by0, size, nx, ny, g.resolution / 2, g.border == "wall",
                               np.asarray(g.extent, dtype=float), self._kind, self.footprint.radius, self.outer,
                               self._verts, p, cap, bool(running))

    def min_clearance(self, poses) -> float:
        """The smallest footprint clearance over the poses (``inf`` with no obstacle and no wall)."""
        p = self._poses(poses)
        return float(self.clearance(p, running=True).min()) if len(p) else math.nan


def pack_shapes(shapes) -> tuple:
    """Rectangles, discs and polygons as the arrays of :mod:`._shapes_kernel`: ``(rects, circles, pv, poff, pbox)``."""
    rects, circles, verts, off, box = [], [], [], [0], []
    for s in shapes:
        kind = type(s).__name__
        if kind == "Rect":
            rects.append((s.x + s.width / 2, s.y + s.height / 2, s.width / 2, s.height / 2))
        elif kind == "Circle":
            circles.append((s.cx, s.cy, s.radius))
        elif kind == "Polygon":
            v = np.asarray(s.vertices, dtype=float)
            verts.append(v)
            off.append(off[-1] + len(v))
            box.append((*v.min(axis=0), *v.max(axis=0)))
        else:
            raise ParameterError(f"an obstacle shape must be a Rect, Circle or Polygon, got {kind}")
    return (np.array(rects, dtype=float).reshape(-1, 4), np.array(circles, dtype=float).reshape(-1, 3),
            np.ascontiguousarray(np.vstack(verts) if verts else np.zeros((0, 2))), np.array(off, dtype=np.int64),
            np.array(box, dtype=float).reshape(-1, 4))


def row_prefix(grid: GridMap) -> np.ndarray:
    """Per row, the running count of obstacle cells: ``prefix[r, c]`` cells of row ``r`` left of column ``c``
    (``(H, W + 1)`` int32; cached on the map)."""

    def build():
        out = np.zeros((grid.height, grid.width + 1), dtype=np.int32)
        np.cumsum(grid.occupancy, axis=1, dtype=np.int32, out=out[:, 1:])
        out.setflags(write=False)
        return out

    return grid.cached("collision row prefix", build)
