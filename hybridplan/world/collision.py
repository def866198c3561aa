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

import numpy as np

from ..checks import number
from ..exceptions import ParameterError
from ._collision_kernel import DISC, POLYGON, first_collision, one_pose_free, poses_clearance, poses_free
from ._shapes_kernel import poses_shapes_distance, poses_shapes_free
from .dilation import boundary_buckets
from .footprint import FOOTPRINT_KINDS, Footprint, curve_margin, dense_poses, sweep_margin
from .grid import GridMap

__all__ = ["Footprint", "CollisionModel", "ShapesCollision", "FOOTPRINT_KINDS", "sweep_margin", "curve_margin",
           "dense_poses"]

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
        # the raster covers the shapes on the map only: on a free border, a shape reaching past the edge is
        # checked exactly for every body that reaches past it too
        self._outside = grid.border != "wall" and _reach_past(self.shapes, grid.extent)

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
        """The same footprint against the cells of ``grid`` only: the raster covers the shapes on the map, and a map
        with a free border that some shape reaches past is walled, so this never calls free what the exact model
        does not."""
        if not self.exact_shapes:
            return self
        g = self.grid.replace(border="wall") if self._outside else self.grid  # walled: the raster sees no further
        return CollisionModel(g, self.base, self.margin)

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
        doubt = ~out
        if self._outside:
            x0, x1, y0, y1 = self.grid.extent
            r = self.outer
            doubt |= (p[:, 0] - r < x0) | (p[:, 0] + r > x1) | (p[:, 1] - r < y0) | (p[:, 1] + r > y1)
        if self.exact_shapes and doubt.any():  # the raster's answer stands where it is free; the rest exactly
            rest = np.flatnonzero(doubt)
            q = np.ascontiguousarray(p[rest])
            ok = np.empty(len(q), dtype=bool)
            poses_free(*self._cell_args(self.base_map), q, ok)
            on_shapes = np.empty(len(q), dtype=bool)
            poses_shapes_free(*self._packed, self._kind, self.footprint.radius, self.outer, self._verts, q,
                              on_shapes)
            out[rest] = ok & on_shapes
        return out

    def checker(self):
        """A fast ``f(x, y, heading) -> bool`` (free) for one pose at a time against ``grid``'s cells, for callers
        outside compiled code (OMPL's validity checks)."""
        args = self.kernel_args()

        def free(x: float, y: float, heading: float) -> bool:
            return bool(one_pose_free(*args, float(x), float(y), float(heading)))

        return free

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



class ShapesCollision:
    """A footprint against a few shapes alone, exactly, with no map: what a closed loop asks of each appearing
    obstacle.  It costs the shapes' own work, where a :class:`CollisionModel` of a map with the shape painted on
    costs a copy of the map and its clearance field (a distance transform of every cell) for each shape.

    >>> from hybridplan.world.shapes import Circle
    >>> m = ShapesCollision(Footprint.disc(0.5), [Circle(5, 0, 1)])
    >>> m.free([(0, 0, 0), (4, 0, 0)]).tolist(), m.min_clearance([(0, 0, 0), (2, 0, 0)])
    ([True, False], 1.5)
    """

    def __init__(self, footprint: Footprint, shapes):
        if not isinstance(footprint, Footprint):
            raise ParameterError(f"footprint must be a Footprint, got {type(footprint).__name__}")
        self.footprint = footprint
        self._kind = DISC if footprint.kind == "disc" else POLYGON
        self._verts = np.ascontiguousarray(footprint.corners, dtype=np.float64)
        self.outer = footprint.circumscribed_radius
        self.shapes = tuple(shapes)
        self._packed = pack_shapes(self.shapes)

    _poses = CollisionModel._poses

    def free(self, poses) -> np.ndarray:
        """For each pose: its footprint meets none of the shapes."""
        p = self._poses(poses)
        out = np.empty(len(p), dtype=bool)
        poses_shapes_free(*self._packed, self._kind, self.footprint.radius, self.outer, self._verts, p, out)
        return out

    def min_clearance(self, poses) -> float:
        """The smallest distance from the footprint to the shapes over the poses (0 if it meets one; ``inf`` with no
        shape; ``nan`` with no pose)."""
        p = self._poses(poses)
        if not len(p):
            return math.nan
        if not self.free(p).all():
            return 0.0
        out = np.full(len(p), math.inf)
        poses_shapes_distance(*self._packed, self._kind, self.footprint.radius, self.outer, self._verts, p,
                              np.full(len(p), math.inf), out)
        return float(out.min())

def _reach_past(shapes, extent) -> bool:
    """Some shape's bounding box reaches past the map's ``(xmin, xmax, ymin, ymax)``."""
    x0, x1, y0, y1 = extent
    for s in shapes:
        kind = type(s).__name__
        if kind == "Rect":
            box = (s.x, s.x + s.width, s.y, s.y + s.height)
        elif kind == "Circle":
            box = (s.cx - s.radius, s.cx + s.radius, s.cy - s.radius, s.cy + s.radius)
        else:
            v = np.asarray(s.vertices, dtype=float)
            box = (v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max())
        if box[0] < x0 or box[1] > x1 or box[2] < y0 or box[3] > y1:
            return True
    return False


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
