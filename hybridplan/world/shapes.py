"""Obstacle shapes of a scene: rectangles, circles, simple polygons and moving discs.

Each shape rasterises itself conservatively onto a :class:`~hybridplan.world.grid.GridMap`
(every cell whose square overlaps it with positive area) and measures the exact
distance from world points to itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..checks import number, numbers
from ..exceptions import SceneError
from ..text import excerpt
from . import raster
from .grid import GridMap

__all__ = ["Rect", "Circle", "Polygon", "MovingDisc", "shape_from_dict", "moving_from_dict", "shapes_distance",
           "MAX_POLYGON_VERTICES",
           "MAX_MOVING", "MAX_SPEED", "MAX_COORDINATE", "MAX_PHASE", "moving_gaps", "min_moving_clearance"]

_EPS = 1e-9

#: The largest coordinate or size of a shape, in metres (a billion kilometres): far beyond any map, and small
#: enough that the simplicity and area tests (products of two coordinates) cannot overflow.
MAX_COORDINATE = 1e12


def _bounded(values, what: str) -> None:
    """A :class:`SceneError` unless every value is finite and at most :data:`MAX_COORDINATE` in size."""
    if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in values):
        raise SceneError(f"{what} must be finite numbers of at most {MAX_COORDINATE:g} m in size, got "
                         f"{excerpt(list(values))}")


def _rasterised(shape, grid: GridMap) -> np.ndarray:
    """The whole-map mask of the cells ``shape`` overlaps (:mod:`.raster` paints only the shape's own cells)."""
    out = np.zeros(grid.shape, dtype=bool)
    shape.paint(out, grid)
    return out


@dataclass(frozen=True)
class Rect:
    """Axis-aligned rectangle: lower-left corner ``(x, y)``, ``width``, ``height`` (m)."""

    x: float
    y: float
    width: float
    height: float

    def __post_init__(self):
        _bounded((self.x, self.y, self.width, self.height), "rect")
        if not (self.width > 0 and self.height > 0):
            raise SceneError(f"rect width and height must be positive, got {self.width} x {self.height}")

    def rasterise(self, grid: GridMap) -> np.ndarray:
        return _rasterised(self, grid)

    def paint(self, occ: np.ndarray, grid: GridMap) -> None:
        """Mark the cells this shape overlaps in ``occ`` (``grid``'s shape), in place."""
        raster.paint_rect(occ, grid, self.x, self.y, self.width, self.height)

    def box(self) -> tuple:
        return (self.x, self.x + self.width, self.y, self.y + self.height)

    def distance(self, pts: np.ndarray) -> np.ndarray:
        cx, cy = self.x + self.width / 2, self.y + self.height / 2
        d = np.abs(pts - [cx, cy]) - [self.width / 2, self.height / 2]
        return np.hypot(np.maximum(d[:, 0], 0), np.maximum(d[:, 1], 0))

    def to_dict(self):
        return {"rect": [self.x, self.y, self.width, self.height]}


@dataclass(frozen=True)
class Circle:
    """Disc: centre ``(cx, cy)`` and ``radius`` (m)."""

    cx: float
    cy: float
    radius: float

    def __post_init__(self):
        _bounded((self.cx, self.cy, self.radius), "circle")
        if not self.radius > 0:
            raise SceneError(f"circle radius must be positive, got {self.radius}")

    def rasterise(self, grid: GridMap) -> np.ndarray:
        return _rasterised(self, grid)

    def paint(self, occ: np.ndarray, grid: GridMap) -> None:
        """Mark the cells this shape overlaps in ``occ`` (``grid``'s shape), in place."""
        raster.paint_circle(occ, grid, self.cx, self.cy, self.radius)

    def box(self) -> tuple:
        return (self.cx - self.radius, self.cx + self.radius, self.cy - self.radius, self.cy + self.radius)

    def distance(self, pts: np.ndarray) -> np.ndarray:
        return np.maximum(np.hypot(pts[:, 0] - self.cx, pts[:, 1] - self.cy) - self.radius, 0.0)

    def to_dict(self):
        return {"circle": [self.cx, self.cy, self.radius]}


#: The most vertices a polygon may have (the simplicity check compares every pair of edges).
MAX_POLYGON_VERTICES = 1000


@dataclass(frozen=True)
class Polygon:
    """Simple polygon given by its vertices ``[(x, y), ...]`` (m), either winding.

    Simple means no vertex repeated and no two edges meeting except
    neighbours at their shared vertex; anything else is a :class:`SceneError`.

    Examples
    --------
    >>> from hybridplan.world.shapes import Polygon
    >>> Polygon(((0, 0), (2, 0), (2, 2), (0, 2))).vertices[2]
    (2.0, 2.0)
    >>> Polygon(((0, 0), (2, 2), (2, 0), (0, 2)))
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.SceneError: polygon is not simple: edges 0 and 2 cross or touch
    """

    vertices: tuple

    def __post_init__(self):
        try:
            v = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise SceneError("polygon needs a list of [x, y] vertices") from None
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise SceneError("polygon needs at least three [x, y] vertices")
        if len(v) > MAX_POLYGON_VERTICES:
            raise SceneError(f"polygon has {len(v)} vertices, more than the {MAX_POLYGON_VERTICES} allowed")
        if not np.isfinite(v).all() or np.abs(v).max() > MAX_COORDINATE:
            raise SceneError(f"polygon vertices must be finite numbers of at most {MAX_COORDINATE:g} m in size")
        _check_simple(v)
        if abs(_signed_area(v)) < _EPS:
            raise SceneError("polygon has zero area")
        object.__setattr__(self, "vertices", tuple(map(tuple, v.tolist())))

    @property
    def _v(self) -> np.ndarray:
        return np.asarray(self.vertices, dtype=float)

    def contains(self, pts: np.ndarray) -> np.ndarray:
        from matplotlib.path import Path as MplPath

        return MplPath(self._v).contains_points(pts)

    def rasterise(self, grid: GridMap) -> np.ndarray:
        return _rasterised(self, grid)

    def paint(self, occ: np.ndarray, grid: GridMap) -> None:
        """Mark the cells this shape overlaps in ``occ`` (``grid``'s shape), in place."""
        raster.paint_polygon(occ, grid, self._v)

    def box(self) -> tuple:
        v = self._v
        return (v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max())

    def distance(self, pts: np.ndarray) -> np.ndarray:
        v = self._v
        a, b = v, np.roll(v, -1, axis=0)
        ab = b - a
        t = np.clip(((pts[:, None, :] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
        near = a + t[..., None] * ab
        d = np.linalg.norm(pts[:, None, :] - near, axis=-1).min(axis=1)
        d[self.contains(pts)] = 0.0
        return d

    def to_dict(self):
        return {"polygon": [list(p) for p in self.vertices]}


@dataclass(frozen=True)
class MovingDisc:
    """A disc obstacle that moves: on a straight line, or back and forth along a segment.

    ``centre`` is its position at time 0 and ``radius`` its size (m).  Either
    ``velocity`` ``(vx, vy)`` (m/s, straight on for ever) or ``track``, two
    points it shuttles between at ``speed`` m/s, starting at the first one.
    ``phase`` (s) shifts its clock: the disc is at time ``t`` where it would
    be at ``t + phase`` (perturbed instances of one scene).
    """

    radius: float
    centre: tuple = (0.0, 0.0)
    velocity: tuple | None = None
    track: tuple | None = None
    speed: float = 0.0
    phase: float = 0.0

    def __post_init__(self):
        if not self.radius > 0:
            raise SceneError(f"moving obstacle radius must be positive, got {self.radius}")
        _bounded((self.radius, *self.centre, *(self.velocity or ()), *(c for p in self.track or () for c in p)),
                 "moving obstacle")
        if not abs(self.phase) <= MAX_PHASE:
            raise SceneError(f"moving obstacle phase must be at most {MAX_PHASE:g} s in size, got {self.phase}")
        if (self.velocity is None) == (self.track is None):
            raise SceneError("a moving obstacle needs exactly one of velocity: [vx, vy] or track: [[x0, y0], [x1, y1]]")
        if self.track is not None and not self.speed > 0:
            raise SceneError(f"a tracked obstacle needs speed > 0, got {self.speed}")

    def grown(self, margin: float) -> "MovingDisc":
        """The same motion with the radius grown by ``margin`` (m): the disc a robot of that radius must
        keep its centre out of (the footprint's configuration-space obstacle).

        >>> MovingDisc(0.3, (0.0, 0.0), (1.0, 0.0)).grown(0.2).radius
        0.5
        """
        margin = number(margin, "margin", low=0, unit=" of metres")
        return replace(self, radius=self.radius + margin)

    def shifted(self, phase: float) -> "MovingDisc":
        """The same disc with its clock ``phase`` seconds later (added to its own phase)."""
        return replace(self, phase=self.phase + number(phase, "phase", unit=" of seconds"))

    def state(self, times) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at ``times`` (s): two ``(T, 2)`` arrays."""
        t = np.asarray(times, dtype=float)[:, None] + self.phase
        if self.velocity is not None:
            v = np.asarray(self.velocity, dtype=float)
            return np.asarray(self.centre, dtype=float) + t * v, np.broadcast_to(v, (len(t), 2)).copy()
        a, b = (np.asarray(p, dtype=float) for p in self.track)
        length = float(np.hypot(*(b - a)))
        if length == 0:
            return np.broadcast_to(a, (len(t), 2)).copy(), np.zeros((len(t), 2))
        u = (b - a) / length
        s = (t[:, 0] * self.speed) % (2 * length)  # a triangle wave along the segment
        forward = s <= length
        d = np.where(forward, s, 2 * length - s)
        vel = np.where(forward[:, None], u, -u) * self.speed
        return a + d[:, None] * u, vel

    def to_dict(self):
        out = {"circle": [*self.centre, self.radius]}
        if self.velocity is not None:
            out["velocity"] = list(self.velocity)
        else:
            out.update(track=[list(p) for p in self.track], speed=self.speed)
        if self.phase:
            out["phase"] = self.phase
        return out


#: The largest clock shift of a moving obstacle, in seconds (about 30 years).
MAX_PHASE = 1e9
#: The most moving obstacles a scene may have (potential-field planners keep each one's track per step).
MAX_MOVING = 32
#: The fastest a moving obstacle may go, m/s.
MAX_SPEED = 100.0


def shapes_distance(shapes, pts: np.ndarray) -> np.ndarray:
    """Exact distance from each point of ``(N, 2)`` ``pts`` to the nearest of ``shapes`` (0 inside; inf with none).

    Rectangles and discs go to one compiled loop (the same formulas as their
    ``distance``); polygons use their own.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.shapes import Circle, Rect, shapes_distance
    >>> shapes_distance([Rect(0, 0, 2, 1), Circle(5, 0, 1)], np.array([[3.0, 0.5], [1.0, 0.5]])).tolist()
    [1.0, 0.0]
    """
    from ._clearance_kernel import rect_circle_distance

    pts = np.ascontiguousarray(pts, dtype=float)
    rects = np.array([(s.x + s.width / 2, s.y + s.height / 2, s.width / 2, s.height / 2) for s in shapes
                      if isinstance(s, Rect)], dtype=float).reshape(-1, 4)
    circles = np.array([(s.cx, s.cy, s.radius) for s in shapes if isinstance(s, Circle)], dtype=float).reshape(-1, 3)
    d = rect_circle_distance(pts, rects, circles)
    for s in shapes:
        if not isinstance(s, (Rect, Circle)):
            d = np.minimum(d, s.distance(pts))
    return d


def appearing_from_list(items, room: int) -> list:
    """``appearing_obstacles:`` as ``(time, shape)`` pairs, sorted by time (each item a shape and ``at:``); at most
    ``room`` of them (what the scene's obstacle limit leaves).

    >>> [(at, type(s).__name__) for at, s in appearing_from_list([{"at": 5, "circle": [1, 1, 1]}], 10)]
    [(5.0, 'Circle')]
    """
    if items is None:
        return []
    if not isinstance(items, list):
        raise SceneError("appearing_obstacles must be a list of shapes, each with an 'at:' time in seconds")
    if len(items) > room:
        raise SceneError(f"appearing_obstacles: {len(items)} more obstacles than the scene's limit leaves room for "
                         f"({room})")
    out = []
    for k, item in enumerate(items):
        if not isinstance(item, dict) or "at" not in item:
            raise SceneError(f"appearing_obstacles[{k}] must be a shape with an 'at:' time, got {excerpt(item)}")
        at = number(item["at"], f"appearing_obstacles[{k}].at", low=0, high=1e6, unit=" of seconds",
                    error=SceneError)
        shape = {key: v for key, v in item.items() if key != "at"}
        try:
            out.append((at, shape_from_dict(shape)))
        except SceneError as e:
            raise SceneError(f"appearing_obstacles[{k}]: {e}") from None
    return sorted(out, key=lambda p: p[0])


def moving_from_dict(item) -> MovingDisc:
    """A :class:`MovingDisc` from a scene's ``moving_obstacles:`` entry; speeds are at most :data:`MAX_SPEED` m/s."""
    if not isinstance(item, dict) or "circle" not in item:
        raise SceneError(f"a moving obstacle needs circle: [x, y, r] and a velocity or track, got {excerpt(item)}")
    unknown = set(item) - {"circle", "velocity", "track", "speed", "phase"}
    if unknown:
        raise SceneError(f"unknown moving-obstacle key(s) {sorted(unknown)}")
    x, y, r = numbers(item["circle"], 3, "moving circle", error=SceneError)
    phase = number(item.get("phase", 0.0), "phase", unit=" of seconds", error=SceneError)
    if ("track" in item) == ("velocity" in item):
        raise SceneError("a moving obstacle needs exactly one of velocity: [vx, vy] or track: [[x0, y0], [x1, y1]]")
    if "track" in item:
        track = item["track"]
        if not isinstance(track, list) or len(track) != 2:
            raise SceneError("track must be two points [[x0, y0], [x1, y1]]")
        pts = tuple(tuple(numbers(p, 2, "track point", error=SceneError)) for p in track)
        speed = number(item.get("speed"), "speed", low=0, high=MAX_SPEED, low_open=True, unit=" of m/s",
                       error=SceneError)
        return MovingDisc(r, pts[0], None, pts, speed, phase)
    if "speed" in item:
        raise SceneError("speed goes with track:; a velocity: [vx, vy] carries its own speed")
    v = tuple(numbers(item.get("velocity"), 2, "velocity", error=SceneError))
    if math.hypot(*v) > MAX_SPEED:
        raise SceneError(f"velocity {list(v)} is faster than {MAX_SPEED:g} m/s")
    return MovingDisc(r, (x, y), v, None, phase=phase)


def moving_gaps(points, times, moving, robot_radius: float = 0.0) -> np.ndarray:
    """Body edge to disc edge (m) at each pose: ``(T, M)`` for ``T`` poses and ``M`` moving discs.

    ``points`` are the robot's centres ``(T, 2)`` at ``times`` ``(T,)``
    seconds; a robot of ``robot_radius`` overlaps disc ``j`` at pose ``i``
    when the gap is negative (paper 001, Figs. 7b and 9: the robot is a body,
    not a point).

    Examples
    --------
    >>> import numpy as np
    >>> disc = MovingDisc(0.3, (0.0, 0.0), (1.0, 0.0))
    >>> moving_gaps([[1.0, 0.5], [1.0, 0.5]], [0.0, 1.0], [disc], robot_radius=0.2).round(3).tolist()
    [[0.618], [0.0]]
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 2 or t.shape != (len(pts),):
        raise SceneError(f"points must be (T, 2) and times (T,), got {pts.shape} and {t.shape}")
    r = number(robot_radius, "robot_radius", low=0, unit=" of metres", error=SceneError)
    out = np.empty((len(pts), len(moving)))
    for j, m in enumerate(moving):
        centres, _ = m.state(t)
        out[:, j] = np.hypot(*(pts - centres).T) - m.radius - r
    return out


def min_moving_clearance(points, times, moving, robot_radius: float = 0.0, substeps: int = 4) -> float:
    """The least body-edge to disc-edge distance (m) along a timed trajectory; negative when they overlap.

    Between two poses the robot moves straight at constant speed; each step
    is checked at ``substeps`` instants (the discs where they really are
    then), so a disc that crosses the step between two poses is seen.
    ``nan`` without moving discs or poses.

    Examples
    --------
    >>> disc = MovingDisc(0.3, (2.0, 0.0), (0.0, 0.0))
    >>> round(min_moving_clearance([[0.0, 0.0], [4.0, 0.0]], [0.0, 4.0], [disc], robot_radius=0.2), 3)
    -0.5
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if not len(moving) or not len(pts):
        return float("nan")
    k = max(1, int(substeps))
    f = np.arange(k) / k
    if len(pts) > 1:
        fine_p = (pts[:-1, None, :] + f[None, :, None] * (pts[1:] - pts[:-1])[:, None, :]).reshape(-1, 2)
        fine_t = (t[:-1, None] + f[None, :] * (t[1:] - t[:-1])[:, None]).ravel()
        pts, t = np.vstack([fine_p, pts[-1:]]), np.concatenate([fine_t, t[-1:]])
    return float(moving_gaps(pts, t, moving, robot_radius).min())


def _orient(p, q, r) -> np.ndarray:
    """Sign of the turn p -> q -> r: +1 left, -1 right, 0 collinear (rows of (N, 2) arrays)."""
    return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))


def _check_simple(v: np.ndarray) -> None:
    """A :class:`SceneError` unless the closed polygon ``v`` is simple (see :class:`Polygon`)."""
    n = len(v)
    uniq, first = np.unique(v, axis=0, return_index=True)
    if len(uniq) != n:
        dup = sorted(set(range(n)) - set(first.tolist()))[0]
        raise SceneError(f"polygon is not simple: vertex {dup} {tuple(v[dup].tolist())} is repeated")
    a, b = v, np.roll(v, -1, axis=0)
    e, f = b - a, np.roll(b - a, -1, axis=0)  # each edge and the next one
    folds = (np.abs(e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0]) == 0) & ((e * f).sum(axis=1) < 0)
    if folds.any():
        k = (int(np.argmax(folds)) + 1) % n
        raise SceneError(f"polygon is not simple: it folds back on itself at vertex {k}")
    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))  # the last edge and the first are neighbours
    i, j = i[keep], j[keep]
    p1, q1, p2, q2 = a[i], b[i], a[j], b[j]
    o1, o2, o3, o4 = _orient(p1, q1, p2), _orient(p1, q1, q2), _orient(p2, q2, p1), _orient(p2, q2, q1)
    meet = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0)
    overlap = np.all(np.maximum(np.minimum(p1, q1), np.minimum(p2, q2))
                     <= np.minimum(np.maximum(p1, q1), np.maximum(p2, q2)), axis=1)
    meet = np.where(collinear, overlap, meet)
    if meet.any():
        k = int(np.argmax(meet))
        raise SceneError(f"polygon is not simple: edges {int(i[k])} and {int(j[k])} cross or touch")


def _signed_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def shape_from_dict(item) -> Rect | Circle | Polygon:
    if not isinstance(item, dict) or len(item) != 1:
        raise SceneError(f"each obstacle must be one of rect:, circle:, polygon:, got {excerpt(item)}")
    (kind, value), = item.items()
    if kind == "rect":
        return Rect(*numbers(value, 4, "rect", error=SceneError))
    if kind == "circle":
        return Circle(*numbers(value, 3, "circle", error=SceneError))
    if kind == "polygon":
        if not isinstance(value, list):
            raise SceneError("polygon must be a list of [x, y] vertices")
        return Polygon(tuple(tuple(numbers(p, 2, "polygon vertex", error=SceneError)) for p in value))
    raise SceneError(f"unknown obstacle kind {excerpt(kind)} (expected rect, circle or polygon)")

