"""Scenes: a map, obstacles, a robot radius, a start and a goal, read from YAML.

A scene file (read with ``yaml.safe_load``)::

    name: patrol-100x50
    size: [100, 50]          # width, height in cells
    resolution: 1.0          # metres per cell
    origin: [0, 0]           # optional: world x, y of the map's lower-left corner
    robot_radius: 1.5        # metres
    dilation: 2.0            # optional: dilation radius in metres (default robot_radius)
    map: base.map            # optional: MovingAI .map or ROS map_server .yaml, relative to this file
    obstacles:               # world coordinates, metres
      - rect: [10, 5, 8, 20]     # x, y of the lower-left corner, width, height
      - circle: [40, 25, 6]      # centre x, centre y, radius
      - polygon: [[60, 5], [75, 5], [75, 30]]
    start: [5, 25]           # x, y; a third number is a heading in radians
    goal: [95, 25]
    moving_obstacles:        # optional: discs on straight or back-and-forth tracks
      - circle: [50, 10, 1]      # position at time 0, radius
        velocity: [0, 0.5]       # m/s, straight on
      - circle: [70, 40, 1]
        track: [[70, 40], [70, 10]]
        speed: 0.8               # m/s, back and forth between the two points

Shapes are rasterised conservatively: every cell whose square overlaps a
shape with positive area becomes an obstacle, so the obstacle cells cover the
real shapes and any clearance measured against the cells is a lower bound of
the clearance to the shapes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .exceptions import InvalidEndpointError, ParameterError, SceneError
from .maps import GridMap, dilate, point_clearance

__all__ = ["Rect", "Circle", "Polygon", "MovingDisc", "Scene", "load_scene", "scene_from_dict",
           "random_scene", "random_scene_dict"]

_EPS = 1e-9


def _cell_bounds(grid: GridMap):
    """Lower-left corners (x0, y0) of all cells as (H, W) arrays."""
    ox, oy = grid.origin
    res = grid.resolution
    x0 = ox + np.arange(grid.width) * res
    y0 = oy + np.arange(grid.height) * res
    return np.meshgrid(x0, y0)


@dataclass(frozen=True)
class Rect:
    """Axis-aligned rectangle: lower-left corner ``(x, y)``, ``width``, ``height`` (m)."""

    x: float
    y: float
    width: float
    height: float

    def __post_init__(self):
        if not (self.width > 0 and self.height > 0):
            raise SceneError(f"rect width and height must be positive, got {self.width} x {self.height}")

    def rasterise(self, grid: GridMap) -> np.ndarray:
        x0, y0 = _cell_bounds(grid)
        res = grid.resolution
        return ((x0 < self.x + self.width - _EPS) & (x0 + res > self.x + _EPS)
                & (y0 < self.y + self.height - _EPS) & (y0 + res > self.y + _EPS))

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
        if not self.radius > 0:
            raise SceneError(f"circle radius must be positive, got {self.radius}")

    def rasterise(self, grid: GridMap) -> np.ndarray:
        x0, y0 = _cell_bounds(grid)
        res = grid.resolution
        dx = np.maximum(np.maximum(x0 - self.cx, self.cx - (x0 + res)), 0.0)
        dy = np.maximum(np.maximum(y0 - self.cy, self.cy - (y0 + res)), 0.0)
        return np.hypot(dx, dy) < self.radius - _EPS

    def distance(self, pts: np.ndarray) -> np.ndarray:
        return np.maximum(np.hypot(pts[:, 0] - self.cx, pts[:, 1] - self.cy) - self.radius, 0.0)

    def to_dict(self):
        return {"circle": [self.cx, self.cy, self.radius]}


@dataclass(frozen=True)
class Polygon:
    """Simple polygon given by its vertices ``[(x, y), ...]`` (m), either winding."""

    vertices: tuple

    def __post_init__(self):
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise SceneError("polygon needs at least three [x, y] vertices")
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
        res = grid.resolution
        centres = grid.cell_to_world(np.argwhere(np.ones(grid.shape, dtype=bool)))
        out = self.contains(centres).reshape(grid.shape)
        v = self._v
        ox, oy = grid.origin
        # Cells whose open square an edge crosses (separating-axis test).
        for p, q in zip(v, np.roll(v, -1, axis=0)):
            c0 = max(int(math.floor((min(p[0], q[0]) - ox) / res)), 0)
            c1 = min(int(math.floor((max(p[0], q[0]) - ox) / res)), grid.width - 1)
            r0 = max(int(math.floor((min(p[1], q[1]) - oy) / res)), 0)
            r1 = min(int(math.floor((max(p[1], q[1]) - oy) / res)), grid.height - 1)
            if c0 > c1 or r0 > r1:
                continue
            cols, rows = np.meshgrid(np.arange(c0, c1 + 1), np.arange(r0, r1 + 1))
            x0, y0 = ox + cols * res, oy + rows * res
            sep = ((x0 >= max(p[0], q[0]) - _EPS) | (x0 + res <= min(p[0], q[0]) + _EPS)
                   | (y0 >= max(p[1], q[1]) - _EPS) | (y0 + res <= min(p[1], q[1]) + _EPS))
            n = np.array([q[1] - p[1], p[0] - q[0]])
            s = n @ p
            proj = np.stack([n[0] * (x0 + dx) + n[1] * (y0 + dy) for dx in (0, res) for dy in (0, res)])
            scale = _EPS * max(np.abs(n).max(), 1.0)
            sep |= (proj.min(axis=0) >= s - scale) | (proj.max(axis=0) <= s + scale)
            out[r0:r1 + 1, c0:c1 + 1] |= ~sep
        return out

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
    """

    radius: float
    centre: tuple = (0.0, 0.0)
    velocity: tuple | None = None
    track: tuple | None = None
    speed: float = 0.0

    def __post_init__(self):
        if not self.radius > 0:
            raise SceneError(f"moving obstacle radius must be positive, got {self.radius}")
        if (self.velocity is None) == (self.track is None):
            raise SceneError("a moving obstacle needs exactly one of velocity: [vx, vy] or track: [[x0, y0], [x1, y1]]")
        if self.track is not None and not self.speed > 0:
            raise SceneError(f"a tracked obstacle needs speed > 0, got {self.speed}")

    def state(self, times) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at ``times`` (s): two ``(T, 2)`` arrays."""
        t = np.asarray(times, dtype=float)[:, None]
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
        return out


def _moving_from_dict(item) -> MovingDisc:
    if not isinstance(item, dict) or "circle" not in item:
        raise SceneError(f"a moving obstacle needs circle: [x, y, r] and a velocity or track, got {item!r}")
    unknown = set(item) - {"circle", "velocity", "track", "speed"}
    if unknown:
        raise SceneError(f"unknown moving-obstacle key(s) {sorted(unknown)}")
    x, y, r = _numbers(item["circle"], 3, "moving circle")
    if ("track" in item) == ("velocity" in item):
        raise SceneError("a moving obstacle needs exactly one of velocity: [vx, vy] or track: [[x0, y0], [x1, y1]]")
    if "track" in item:
        track = item["track"]
        if not isinstance(track, list) or len(track) != 2:
            raise SceneError("track must be two points [[x0, y0], [x1, y1]]")
        pts = tuple(tuple(_numbers(p, 2, "track point")) for p in track)
        speed = _numbers([item.get("speed", 0.0)], 1, "speed")[0]
        return MovingDisc(r, pts[0], None, pts, speed)
    return MovingDisc(r, (x, y), tuple(_numbers(item.get("velocity"), 2, "velocity")), None)


def _signed_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _numbers(value, n, what, at_least=None):
    try:
        vals = [float(v) for v in value]
    except (TypeError, ValueError):
        raise SceneError(f"{what} must be a list of numbers, got {value!r}") from None
    ok = len(vals) == n if at_least is None else at_least <= len(vals) <= n
    if not ok or not all(math.isfinite(v) for v in vals):
        want = f"{n}" if at_least is None else f"{at_least} to {n}"
        raise SceneError(f"{what} must be {want} finite numbers, got {value!r}")
    return vals


def _shape_from_dict(item) -> Rect | Circle | Polygon:
    if not isinstance(item, dict) or len(item) != 1:
        raise SceneError(f"each obstacle must be one of rect:, circle:, polygon:, got {item!r}")
    (kind, value), = item.items()
    if kind == "rect":
        return Rect(*_numbers(value, 4, "rect"))
    if kind == "circle":
        return Circle(*_numbers(value, 3, "circle"))
    if kind == "polygon":
        if not isinstance(value, list):
            raise SceneError("polygon must be a list of [x, y] vertices")
        return Polygon(tuple(tuple(_numbers(p, 2, "polygon vertex")) for p in value))
    raise SceneError(f"unknown obstacle kind {kind!r} (expected rect, circle or polygon)")


@dataclass(eq=False)
class Scene:
    """A planning problem: the real obstacles, the robot and its endpoints.

    Attributes
    ----------
    grid : GridMap
        The real obstacles rasterised (base map plus shapes), not dilated.
    robot_radius : float
        Metres.
    dilation : float
        Radius (m) by which :meth:`planning_grid` grows the obstacles.
    start, goal : tuple
        World ``(x, y)`` or ``(x, y, heading)``.
    shapes : list
        The geometric obstacles, for exact clearance.
    moving : list of MovingDisc
        Obstacles that move (``moving_obstacles:``); planners that know about
        time re-read them every step.
    base : GridMap or None
        The base occupancy from a ``map:`` file, if any.
    """

    name: str
    grid: GridMap
    robot_radius: float
    dilation: float
    start: tuple
    goal: tuple
    shapes: list = field(default_factory=list)
    base: GridMap | None = None
    source: Path | None = None
    extra: dict = field(default_factory=dict)
    moving: list = field(default_factory=list)

    def __post_init__(self):
        for what, v in (("robot_radius", self.robot_radius), ("dilation", self.dilation)):
            if not math.isfinite(v) or v < 0:
                raise ParameterError(f"{what} must be a finite number >= 0 metres, got {v!r}")
        self._planning = {}

    @property
    def start_xy(self) -> tuple[float, float]:
        return (float(self.start[0]), float(self.start[1]))

    @property
    def goal_xy(self) -> tuple[float, float]:
        return (float(self.goal[0]), float(self.goal[1]))

    @property
    def start_heading(self) -> float | None:
        return float(self.start[2]) if len(self.start) > 2 else None

    def planning_grid(self, dilation: float | None = None) -> GridMap:
        """The grid the planners use: obstacles grown by ``dilation`` (default: the scene's)."""
        r = self.dilation if dilation is None else float(dilation)
        if r not in self._planning:
            self._planning[r] = dilate(self.grid, r) if r > 0 else self.grid
        return self._planning[r]

    def endpoint_cells(self, grid: GridMap | None = None, dilation: float | None = None
                       ) -> tuple[tuple[int, int], tuple[int, int]]:
        """Start and goal cells on ``grid`` (default the planning grid), checked free.

        ``dilation`` is the radius ``grid`` was dilated by (default the
        scene's), named in the error when an endpoint lies within it.
        """
        grid = self.planning_grid(dilation) if grid is None else grid
        radius = self.dilation if dilation is None else float(dilation)
        cells = []
        for what, p in (("start", self.start_xy), ("goal", self.goal_xy)):
            cell = grid.world_to_cell(p)
            if not grid.in_bounds(cell):
                raise InvalidEndpointError(f"{what} {p} is off the map (extent {grid.extent})")
            if self.grid.occupancy[cell]:
                raise InvalidEndpointError(f"{what} {p} is inside an obstacle")
            if grid.occupancy[cell]:
                raise InvalidEndpointError(
                    f"{what} {p} is within the dilation radius ({radius:g} m) of an obstacle"
                )
            cells.append(cell)
        return cells[0], cells[1]

    def clearance(self, points) -> np.ndarray:
        """Distance (m) from world points to the nearest *real* obstacle.

        Exact against the geometric shapes; against the cells of a base map
        (``map:`` key) it is the distance to those cells' squares.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        d = np.full(len(pts), np.inf)
        if self.base is not None:
            d = np.minimum(d, point_clearance(self.base, pts))
        for s in self.shapes:
            d = np.minimum(d, s.distance(pts))
        return d


def scene_from_dict(data: dict, base_dir: Path | None = None) -> Scene:
    """Build a :class:`Scene` from the mapping a scene YAML file holds."""
    from .io import read_map

    if not isinstance(data, dict):
        raise SceneError("a scene must be a mapping of keys (name, size, resolution, ...)")
    known = {"name", "size", "resolution", "origin", "robot_radius", "dilation", "map", "obstacles",
             "start", "goal", "description", "paper", "moving_obstacles", "planner"}
    unknown = set(data) - known
    if unknown:
        raise SceneError(f"unknown scene key(s) {sorted(unknown)}; known keys: {sorted(known)}")
    for key in ("start", "goal"):
        if key not in data:
            raise SceneError(f"scene lacks {key!r}")
    res = float(_numbers([data.get("resolution", 1.0)], 1, "resolution")[0])
    if res <= 0:
        raise ParameterError(f"resolution must be positive, got {res}")
    origin = tuple(_numbers(data.get("origin", [0.0, 0.0]), 2, "origin"))
    base = None
    if "map" in data:
        mp = Path(str(data["map"]))
        if not mp.is_absolute() and base_dir is not None:
            mp = base_dir / mp
        base = read_map(mp, resolution=res if mp.suffix == ".map" else None)
        if mp.suffix == ".map":
            base = GridMap(base.occupancy, res, origin, base.name)
        res, origin = base.resolution, base.origin
        if "size" in data and list(data["size"]) != [base.width, base.height]:
            raise SceneError(f"size {data['size']} disagrees with the map file ({base.width} x {base.height})")
        occ = base.occupancy.copy()
    else:
        if "size" not in data:
            raise SceneError("scene needs 'size: [width, height]' (cells) or a 'map:' file")
        size = _numbers(data["size"], 2, "size")
        if not all(s >= 1 and float(s).is_integer() for s in size):
            raise SceneError(f"size must be two positive whole numbers of cells, got {data['size']!r}")
        occ = np.zeros((int(size[1]), int(size[0])), dtype=bool)
    grid = GridMap(occ, res, origin)
    obstacles = data.get("obstacles") or []
    if not isinstance(obstacles, list):
        raise SceneError("obstacles must be a list")
    shapes = [_shape_from_dict(o) for o in obstacles]
    for s in shapes:
        occ |= s.rasterise(grid)
    name = str(data.get("name", "scene"))
    radius = float(_numbers([data.get("robot_radius", 0.0)], 1, "robot_radius")[0])
    dilation = float(_numbers([data.get("dilation", radius)], 1, "dilation")[0])
    extra = {k: data[k] for k in ("description", "paper", "planner") if k in data}
    moving = data.get("moving_obstacles") or []
    if not isinstance(moving, list):
        raise SceneError("moving_obstacles must be a list")
    return Scene(
        name=name,
        grid=GridMap(occ, res, origin, name),
        robot_radius=radius,
        dilation=dilation,
        start=tuple(_numbers(data["start"], 3, "start", at_least=2)),
        goal=tuple(_numbers(data["goal"], 3, "goal", at_least=2)),
        shapes=shapes,
        base=base,
        extra=extra,
        moving=[_moving_from_dict(m) for m in moving],
    )


def load_scene(path) -> Scene:
    """Read a scene YAML file (see the module docstring for its keys).

    Examples
    --------
    >>> from hybridplan import data_path, load_scene
    >>> scene = load_scene(data_path("patrol-100x50.yaml"))
    >>> scene.grid.shape
    (50, 100)
    """
    import yaml

    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise SceneError(f"scene file not found: {path}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise SceneError(f"{path}: invalid YAML: {e}") from None
    try:
        scene = scene_from_dict(data, base_dir=path.parent)
    except SceneError as e:
        raise SceneError(f"{path}: {e}") from None
    scene.source = path
    return scene


def random_scene_dict(seed, *, size=(100, 50), resolution: float = 1.0, density: float = 0.15,
                      robot_radius: float = 1.0, dilation: float | None = None,
                      obstacle_size=(0.05, 0.2), circle_fraction: float = 0.5,
                      min_separation: float = 0.5, attempts: int = 20) -> dict:
    """A random scene of rectangles and circles, as the mapping a scene file holds.

    Shapes are dropped at uniformly random places until at least ``density``
    of the cells are obstacles.  The start and goal are then drawn from the
    same 4-connected free region of the *dilated* grid, so a grid planner that
    does not cut corners can always join them, at least ``min_separation``
    times the map's diagonal apart.  The same ``seed`` gives the same scene.

    Parameters
    ----------
    seed : int or sequence of int
        Seed of ``numpy.random.default_rng``.
    size : (int, int)
        Width and height in cells.
    resolution : float
        Metres per cell.
    density : float
        Target fraction of obstacle cells, in ``[0, 0.7]``.
    robot_radius, dilation : float
        As in a scene file; ``dilation`` defaults to the radius.
    obstacle_size : (float, float)
        Range of a rectangle's side (a circle's diameter), as fractions of
        the map's shorter side.
    circle_fraction : float
        Probability that a shape is a circle rather than a rectangle.
    min_separation : float
        Least start-goal distance as a fraction of the map's diagonal.
    attempts : int
        Obstacle layouts tried before giving up (a layout fails when no free
        pair of cells is far enough apart).

    Returns
    -------
    dict
        Keys ``name``, ``size``, ``resolution``, ``robot_radius``,
        ``dilation``, ``obstacles``, ``start``, ``goal``, ``description``;
        :func:`scene_from_dict` reads it, ``yaml.safe_dump`` writes it.

    Raises
    ------
    ParameterError
        Out-of-range arguments, or no layout with a usable start and goal.

    Examples
    --------
    >>> from hybridplan.scene import random_scene_dict, scene_from_dict
    >>> d = random_scene_dict(7, size=(40, 20), density=0.1)
    >>> scene = scene_from_dict(d)
    >>> float(scene.grid.occupancy.mean()) >= 0.1
    True
    >>> random_scene_dict(7, size=(40, 20), density=0.1) == d
    True
    """
    from scipy import ndimage

    w, h = _numbers(size, 2, "size")
    if not (w >= 2 and h >= 2 and float(w).is_integer() and float(h).is_integer()):
        raise ParameterError(f"size must be two whole numbers of cells >= 2, got {size!r}")
    w, h = int(w), int(h)
    checks = (("resolution", resolution, 0, None, False), ("density", density, 0, 0.7, True),
              ("robot_radius", robot_radius, 0, None, True), ("circle_fraction", circle_fraction, 0, 1, True),
              ("min_separation", min_separation, 0, 1, True))
    for what, v, lo, hi, lo_ok in checks:
        if not (isinstance(v, (int, float)) and math.isfinite(v)) or v < lo or (v == lo and not lo_ok) \
                or (hi is not None and v > hi):
            rng_text = f"in [{lo}, {hi}]" if hi is not None else (f">= {lo}" if lo_ok else f"> {lo}")
            raise ParameterError(f"{what} must be a number {rng_text}, got {v!r}")
    dilation = robot_radius if dilation is None else dilation
    if not (math.isfinite(dilation) and dilation >= 0):
        raise ParameterError(f"dilation must be a finite number >= 0 metres, got {dilation!r}")
    lo, hi = _numbers(obstacle_size, 2, "obstacle_size")
    if not 0 < lo <= hi <= 1:
        raise ParameterError(f"obstacle_size must be 0 < low <= high <= 1, got {obstacle_size!r}")
    if int(attempts) != attempts or attempts < 1:
        raise ParameterError(f"attempts must be a whole number >= 1, got {attempts!r}")
    rng = np.random.default_rng(seed)
    grid = GridMap(np.zeros((h, w), dtype=bool), float(resolution))
    W, H, short = w * resolution, h * resolution, min(w, h) * resolution
    diag = math.hypot(W, H)

    def r3(v):  # short, exact-enough numbers in the YAML
        return round(float(v), 3)

    for _ in range(int(attempts)):
        occ = np.zeros((h, w), dtype=bool)
        obstacles = []
        for _ in range(100 * w * h):
            if occ.mean() >= density:
                break
            if rng.random() < circle_fraction:
                r = rng.uniform(lo, hi) * short / 2
                shape = Circle(r3(rng.uniform(0, W)), r3(rng.uniform(0, H)), max(r3(r), 1e-3))
            else:
                sw, sh = rng.uniform(lo, hi, size=2) * short
                shape = Rect(r3(rng.uniform(0, W - sw)), r3(rng.uniform(0, H - sh)), max(r3(sw), 1e-3),
                             max(r3(sh), 1e-3))
            occ |= shape.rasterise(grid)
            obstacles.append(shape.to_dict())
        planning = dilate(GridMap(occ, float(resolution)), dilation) if dilation > 0 else GridMap(occ, resolution)
        labels, count = ndimage.label(~planning.occupancy)
        if count == 0:
            continue
        sizes = np.bincount(labels.ravel())[1:]
        cells = np.argwhere(labels == 1 + int(np.argmax(sizes)))  # the largest free region
        pts = grid.origin + (cells[:, ::-1] + 0.5) * resolution
        for _ in range(200):
            a, b = rng.choice(len(cells), size=2)
            if math.dist(pts[a], pts[b]) >= min_separation * diag:
                return {"name": f"random-{seed if np.isscalar(seed) else '-'.join(map(str, seed))}",
                        "description": f"random scene: density {density}, seed {seed!r}",
                        "size": [w, h], "resolution": float(resolution), "robot_radius": float(robot_radius),
                        "dilation": float(dilation), "obstacles": obstacles,
                        "start": [r3(v) for v in pts[a]], "goal": [r3(v) for v in pts[b]]}
    raise ParameterError(f"no layout in {attempts} attempts left a free start and goal "
                         f"{min_separation:g} x diagonal apart at density {density}; lower the density, "
                         f"the radius or min_separation")


def random_scene(seed, **options) -> Scene:
    """A random :class:`Scene`; see :func:`random_scene_dict` for the options.

    Examples
    --------
    >>> from hybridplan.scene import random_scene
    >>> from hybridplan.planners import plan_scene
    >>> plan_scene(random_scene(3, density=0.2), "astar").reached
    True
    """
    return scene_from_dict(random_scene_dict(seed, **options))
