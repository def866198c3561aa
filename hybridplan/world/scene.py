"""Scenes: a map, obstacles, a robot radius, a start and a goal, read from YAML.

A scene file (YAML 1.2, read by :func:`~hybridplan.world.yaml12.load_yaml`)::

    name: patrol-100x50
    size: [100, 50]          # width, height in cells
    resolution: 1.0          # metres per cell
    origin: [0, 0]           # optional: world x, y of the map's lower-left corner
    robot_radius: 1.5        # metres
    border: wall             # optional: the map's outer edge is a wall (a room); default free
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
    appearing_obstacles:     # optional: static shapes that are there only from a time on (a closed loop's
      - at: 5.0                  # surprise: hybridplan drive senses them within its sensor range)
        rect: [40, 20, 4, 4]

``border: wall`` makes everything beyond the map's outer edge an obstacle: the
dilation grows from the edge, the clearance is measured to it, and the
potential fields are repelled by it, as by the wall of a room.  With the
default ``border: free`` the map simply ends (a planner cannot leave it, but
its paths may run along the edge).

A moving disc's track (the segment it shuttles along, or for a ``velocity:``
the line it follows until it has left the map) must keep the disc clear of the
static obstacles, the wall included; a track that crosses one is an error.

Shapes are rasterised conservatively: every cell whose square overlaps a
shape with positive area becomes an obstacle, so the obstacle cells cover the
real shapes and any clearance measured against the cells is a lower bound of
the clearance to the shapes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path


import numpy as np

from ..checks import as_path, is_finite, number, numbers
from ..exceptions import InvalidEndpointError, MapError, ParameterError, SceneError
from ..text import excerpt
from .dilation import dilate, point_clearance
from .formats import MAX_YAML_BYTES, load_yaml, read_map, read_text
from .grid import BORDERS, MIN_RESOLUTION, GridMap, check_cells, max_cells
from .raster import raster_work
from .shapes import MAX_MOVING, Polygon, appearing_from_list, moving_from_dict, shape_from_dict, shapes_distance
from .vehicle import MAX_LENGTH, Vehicle

__all__ = ["Scene", "load_scene", "scene_from_dict", "endpoint_cell", "scene_inputs", "MAX_OBSTACLES",
           "MAX_TOTAL_VERTICES", "RASTER_WORK_PER_CELL", "raster_limit"]

#: The most static obstacles a scene may have (each costs its own rasterising and clearance terms).
MAX_OBSTACLES = 10_000
#: The most polygon vertices a scene may have in all: each polygon's simplicity test compares its edges pairwise
#: (0.2-0.3 s for one of 1000 vertices), so this bounds it to a few seconds.
MAX_TOTAL_VERTICES = 10_000
#: Cell tests the rasterising of a scene's shapes may make, per cell of the map-size limit.
RASTER_WORK_PER_CELL = 4


def raster_limit() -> int:
    """The most cell tests rasterising a scene's shapes may make: :data:`RASTER_WORK_PER_CELL` times the
    map-size limit (:func:`~hybridplan.world.grid.max_cells`)."""
    return RASTER_WORK_PER_CELL * max_cells()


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
    vehicle : Vehicle
        How the robot steers (``vehicle:``; default a point robot of ``robot_radius``).
    appearing : list of (float, shape)
        Static obstacles that are there from a time (s) on (``appearing_obstacles:``), sorted by time; not in
        ``grid`` or ``shapes`` (:meth:`with_obstacles` adds them).
    base : GridMap or None
        The base occupancy from a ``map:`` file, if any.
    border : str
        ``"wall"`` if the map's outer edge is an obstacle (``border:``), else
        ``"free"``; it is ``grid.border``.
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
    vehicle: Vehicle | None = None
    appearing: list = field(default_factory=list)

    def __post_init__(self):
        for what, v in (("robot_radius", self.robot_radius), ("dilation", self.dilation)):
            if not math.isfinite(v) or v < 0:
                raise ParameterError(f"{what} must be a finite number >= 0 metres, got {excerpt(v)}")
        if self.vehicle is None:  # a point robot of the scene's radius unless the file says otherwise
            self.vehicle = Vehicle(radius=self.robot_radius)
        self._planning = {}

    @property
    def border(self) -> str:
        return self.grid.border

    def with_obstacles(self, shapes) -> "Scene":
        """The same scene with more static obstacles (rasterised onto its grid, judged exactly by the collision
        model); the appearing ones are kept as they are.

        Examples
        --------
        >>> from hybridplan import data_path, load_scene
        >>> from hybridplan.world.shapes import Rect
        >>> s = load_scene(data_path("u-trap.yaml"))
        >>> t = s.with_obstacles([Rect(0, 0, 2, 2)])
        >>> len(t.shapes) - len(s.shapes), int(t.grid.occupancy.sum() - s.grid.occupancy.sum())
        (1, 4)
        """
        shapes = list(shapes)
        if not shapes:
            return self
        occ = self.grid.occupancy.copy()
        for sh in shapes:
            sh.paint(occ, self.grid)
        scene = replace(self, grid=self.grid.replace(occupancy=occ), shapes=list(self.shapes) + shapes)
        scene.source = self.source
        return scene

    def with_border(self, border: str) -> "Scene":
        """The same scene with another ``border`` (``"wall"``: the outer edge is an obstacle).

        Examples
        --------
        >>> from hybridplan import data_path, load_scene
        >>> room = load_scene(data_path("u-trap.yaml")).with_border("wall")
        >>> room.border, float(room.clearance([[1.0, 25.0]])[0])
        ('wall', 1.0)
        """
        if border not in BORDERS:
            raise SceneError(f"border must be one of {', '.join(BORDERS)}, got {excerpt(border)}")
        scene = replace(self, grid=self.grid.replace(border=border))
        scene.source = self.source
        return scene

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
        return (endpoint_cell(grid, self.grid, self.start_xy, "start", radius),
                endpoint_cell(grid, self.grid, self.goal_xy, "goal", radius))

    def suggested_params(self, planner: str) -> dict:
        """Parameters the scene file suggests for ``planner`` (its ``planner:`` mapping), else ``{}``."""
        table = self.extra.get("planner") or {}
        if not isinstance(table, dict):
            raise SceneError(f"{self.name}: 'planner:' must map planner names to parameter mappings")
        entry = table.get(planner) or {}
        if not isinstance(entry, dict):
            raise SceneError(f"{self.name}: 'planner: {planner}:' must be a mapping of parameters")
        return dict(entry)

    def clearance(self, points) -> np.ndarray:
        """Distance (m) from world points to the nearest *real* obstacle.

        Exact against the geometric shapes; against the cells of a base map
        (``map:`` key) it is the distance to those cells' squares; with
        ``border: wall``, the distance to the map's outer edge counts too.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        d = self.grid.edge_distance(pts) if self.border == "wall" else np.full(len(pts), np.inf)
        if self.base is not None:
            d = np.minimum(d, point_clearance(self.base, pts))
        if self.shapes:
            d = np.minimum(d, shapes_distance(self.shapes, pts))
        return d


def endpoint_cell(grid: GridMap, real: GridMap, point, what: str, radius: float) -> tuple[int, int]:
    """The cell of ``grid`` (the dilated map) holding world ``point``, or an error saying why it is unusable.

    ``real`` holds the real obstacles; the message tells apart a point off the
    map, inside a real obstacle, and within ``radius`` (the dilation) of one.
    """
    p = (float(point[0]), float(point[1]))
    cell = grid.world_to_cell(p)
    if not grid.in_bounds(cell):
        raise InvalidEndpointError(f"{what} {p} is off the map (extent {grid.extent})")
    if real.occupancy[cell]:
        raise InvalidEndpointError(f"{what} {p} is inside an obstacle")
    if grid.occupancy[cell]:
        raise InvalidEndpointError(f"{what} {p} is within the dilation radius ({radius:g} m) of an obstacle")
    return cell


def _scene_size(value) -> tuple[int, int]:
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, (list, tuple)) or len(value) != 2 \
            or not all(is_finite(v) and v >= 1 and float(v).is_integer() for v in value):
        raise SceneError(f"size must be [width, height], two whole numbers of cells >= 1, got {excerpt(value)}")
    return check_cells(value[0], value[1], "size")


def scene_from_dict(data: dict, base_dir: Path | None = None) -> Scene:
    """Build a :class:`Scene` from the mapping a scene YAML file holds.

    Every value is checked (a number is a number: ``"25"`` and ``true`` are
    not; sizes are whole numbers; lists have their length); the first bad one
    is a :class:`~hybridplan.exceptions.SceneError` naming its key.

    Examples
    --------
    >>> from hybridplan.world.scene import scene_from_dict
    >>> scene_from_dict({"size": [10, 5], "start": "25", "goal": [8, 2]})
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.SceneError: start must be a list of 2 to 3 finite numbers, got '25'
    """
    if not isinstance(data, dict):
        raise SceneError("a scene must be a mapping of keys (name, size, resolution, ...)")
    known = {"name", "size", "resolution", "origin", "robot_radius", "dilation", "map", "obstacles",
             "start", "goal", "description", "paper", "moving_obstacles", "planner", "vehicle", "border",
             "appearing_obstacles"}
    unknown = set(map(str, data)) - known
    if unknown:
        raise SceneError(f"unknown scene key(s) {sorted(unknown)}; known keys: {sorted(known)}")
    for key in ("start", "goal"):
        if key not in data:
            raise SceneError(f"scene lacks {excerpt(key)}")
    for key in ("name", "description", "paper"):
        if isinstance(data.get(key), (dict, list)):
            raise SceneError(f"{key} must be text, got {excerpt(data[key])}")
    res = number(data.get("resolution", 1.0), "resolution", low=MIN_RESOLUTION, unit=" of metres per cell",
                 error=SceneError)
    origin = tuple(numbers(data.get("origin", [0.0, 0.0]), 2, "origin", error=SceneError))
    base = None
    if "map" in data:
        if not isinstance(data["map"], str) or not data["map"].strip():
            raise SceneError(f"map must be a file name, got {excerpt(data['map'])}")
        size = _scene_size(data["size"]) if "size" in data else None
        mp = Path(data["map"])
        if not mp.is_absolute() and base_dir is not None:
            mp = base_dir / mp
        movingai = mp.suffix.lower() == ".map"  # as read_map tells the formats apart: m.MAP is a MovingAI map
        base = read_map(mp, resolution=res if movingai else None)
        if movingai:
            base = GridMap(base.occupancy, res, origin, base.name)
        elif "origin" in data or "resolution" in data:
            raise SceneError("a map_server map brings its own resolution and origin; drop them from the scene")
        res, origin = base.resolution, base.origin
        if size is not None and size != (base.width, base.height):
            raise SceneError(f"size {list(size)} disagrees with the map file ({base.width} x {base.height})")
        occ = base.occupancy.copy()
    else:
        if "size" not in data:
            raise SceneError("scene needs 'size: [width, height]' (cells) or a 'map:' file")
        w, h = _scene_size(data["size"])
        occ = np.zeros((h, w), dtype=bool)
    grid = GridMap(occ, res, origin)
    obstacles = data.get("obstacles")
    obstacles = [] if obstacles is None else obstacles
    if not isinstance(obstacles, list):
        raise SceneError("obstacles must be a list")
    if len(obstacles) > MAX_OBSTACLES:
        raise SceneError(f"obstacles: {len(obstacles)} is more than the {MAX_OBSTACLES} a scene may have")
    # counted before any polygon is built: each one's simplicity test compares its edges pairwise
    vertices = sum(len(o["polygon"]) for o in obstacles if isinstance(o, dict) and isinstance(o.get("polygon"), list))
    if vertices > MAX_TOTAL_VERTICES:
        raise SceneError(f"obstacles: the polygons have {vertices} vertices in all, more than the "
                         f"{MAX_TOTAL_VERTICES} a scene may have")
    shapes = [shape_from_dict(o) for o in obstacles]
    work = sum(raster_work(grid, s.box(), len(s.vertices) if isinstance(s, Polygon) else 0) for s in shapes)
    if work > raster_limit():
        raise SceneError(f"obstacles: rasterising them would test {work} cells, more than the {raster_limit()} "
                         f"allowed ({RASTER_WORK_PER_CELL} per cell of the map-size limit; the sum over the shapes "
                         f"of the map cells under each one's bounding box)")
    for s in shapes:
        s.paint(occ, grid)
    name = str(data.get("name", "scene"))
    border = data.get("border", "free")
    if not isinstance(border, str) or border not in BORDERS:
        raise SceneError(f"border must be one of {', '.join(BORDERS)}, got {excerpt(border)}")
    radius = number(data.get("robot_radius", 0.0), "robot_radius", low=0, high=MAX_LENGTH, unit=" of metres",
                    error=SceneError)
    dilation = number(data.get("dilation", radius), "dilation", low=0, unit=" of metres", error=SceneError)
    extra = {k: data[k] for k in ("description", "paper", "planner") if k in data}
    if "planner" in data:
        _check_planner_table(data["planner"])
    vehicle = Vehicle.from_dict(data["vehicle"], radius=radius) if "vehicle" in data else Vehicle(radius=radius)
    moving = data.get("moving_obstacles")
    moving = [] if moving is None else moving
    if not isinstance(moving, list):
        raise SceneError("moving_obstacles must be a list")
    if len(moving) > MAX_MOVING:
        raise SceneError(f"moving_obstacles: {len(moving)} is more than the {MAX_MOVING} a scene may have")
    appearing = appearing_from_list(data.get("appearing_obstacles"), MAX_OBSTACLES - len(obstacles))
    scene = Scene(
        name=name,
        grid=GridMap(occ, res, origin, name, border),
        robot_radius=radius,
        dilation=dilation,
        start=tuple(numbers(data["start"], 3, "start", at_least=2, error=SceneError)),
        goal=tuple(numbers(data["goal"], 3, "goal", at_least=2, error=SceneError)),
        shapes=shapes,
        base=base,
        extra=extra,
        moving=[moving_from_dict(m) for m in moving],
        vehicle=vehicle,
        appearing=appearing,
    )
    check_tracks(scene)
    return scene


#: The most samples :func:`check_tracks` takes along one moving obstacle's track.
MAX_TRACK_SAMPLES = 1_000_000


def check_tracks(scene: Scene) -> None:
    """A :class:`SceneError` if a moving disc's track makes it overlap a static obstacle (or the wall).

    A tracked disc is checked along its whole segment; a disc with a
    ``velocity`` along its line until it has left the map (with ``border:
    wall`` it meets the wall first, which is an error).  The track is sampled
    every quarter of the smaller of the disc's radius and a cell, and a
    sample whose clearance (:meth:`Scene.clearance`) is below the radius is
    the place named in the message.

    Examples
    --------
    >>> from hybridplan.world.scene import scene_from_dict
    >>> scene_from_dict({"size": [20, 10], "start": [1, 1], "goal": [18, 1], "obstacles": [{"rect": [9, 0, 2, 6]}],
    ...                  "moving_obstacles": [{"circle": [5, 3, 0.5], "track": [[5, 3], [15, 3]], "speed": 1}]})
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.SceneError: moving obstacle 0's track crosses a static obstacle at (8.625, 3)
    """
    x0, x1, y0, y1 = scene.grid.extent
    for j, m in enumerate(scene.moving):
        h = min(m.radius, scene.grid.resolution) / 4
        c = m.state([0.0])[0][0]
        if m.track is not None:
            a, b = (np.asarray(p, dtype=float) for p in m.track)
            span = float(np.hypot(*(b - a)))
        else:
            v = np.asarray(m.velocity, dtype=float)
            speed = float(np.hypot(*v))
            if speed == 0:
                a, b, span = c, c, 0.0
            else:  # until the disc is wholly off the map
                corners = np.array([[x0, y0], [x0, y1], [x1, y0], [x1, y1]])
                span = max(0.0, float(((corners - c) @ (v / speed)).max())) + m.radius
                a, b = c, c + v / speed * span
        if not span / h <= MAX_TRACK_SAMPLES:  # also an infinite quotient (a radius or a cell of 1e-300 m)
            raise SceneError(f"moving obstacle {j}: its track of {span:.4g} m, checked every {h:.4g} m (a quarter of "
                             f"the smaller of its radius and a cell), would take more than {MAX_TRACK_SAMPLES:,} "
                             f"samples")
        n = max(2, int(math.ceil(span / h)) + 1)
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        if m.velocity is not None and scene.border != "wall":
            # off the map there is nothing to cross (and no wall)
            on = (pts[:, 0] > x0 - m.radius) & (pts[:, 0] < x1 + m.radius) & (pts[:, 1] > y0 - m.radius) \
                & (pts[:, 1] < y1 + m.radius)
            pts = pts[on]
        if not len(pts):
            continue
        bad = np.flatnonzero(scene.clearance(pts) < m.radius - 1e-9)
        if len(bad):
            x, y = pts[bad[0]]
            raise SceneError(f"moving obstacle {j}'s track crosses a static obstacle at ({x:.4g}, {y:.4g})"
                             + (" (the wall of border: wall)" if scene.border == "wall"
                                and scene.grid.edge_distance([[x, y]])[0] < m.radius - 1e-9 else ""))


def _check_planner_table(table):
    """``planner:`` maps planner names to mappings of parameter names (the values are checked when planning)."""
    if table is None:
        return
    if not isinstance(table, dict):
        raise SceneError(f"'planner:' must map planner names to parameter mappings, got {excerpt(table)}")
    for name, entry in table.items():
        if entry is not None and (not isinstance(entry, dict) or not all(isinstance(k, str) for k in entry)):
            raise SceneError(f"'planner: {name}:' must be a mapping of parameter names to values, got {excerpt(entry)}")


def load_scene(path) -> Scene:
    """Read a scene YAML file (see the module docstring for its keys).

    Examples
    --------
    >>> from hybridplan import data_path, load_scene
    >>> scene = load_scene(data_path("patrol-100x50.yaml"))
    >>> scene.grid.shape
    (50, 100)
    """
    path = Path(as_path(path, "scene file", error=SceneError))
    data = load_yaml(read_text(path, "scene file", error=SceneError, max_bytes=MAX_YAML_BYTES), str(path),
                     error=SceneError)
    try:
        scene = scene_from_dict(data, base_dir=path.parent)
    except (SceneError, MapError, ParameterError) as e:  # every error says which file it is about
        raise type(e)(f"{path}: {e}") from None
    scene.source = path
    return scene


def scene_inputs(source, base_dir: Path | None = None) -> list[Path]:
    """The files a scene reads: the scene file itself (when ``source`` is a path), its ``map:`` file and, for a
    map_server map, the image.  What a cache of runs on the scene must hash; a file that cannot be read or
    parsed ends the list (loading the scene then fails with the reason).

    Examples
    --------
    >>> from hybridplan import data_path
    >>> [p.name for p in scene_inputs(data_path("warehouse.yaml"))]
    ['warehouse.yaml', 'warehouse.yaml', 'warehouse.pgm']
    """
    files = []
    try:
        if isinstance(source, dict):
            data, folder = source, base_dir
        else:
            path = Path(source)
            files.append(path)
            data = load_yaml(read_text(path, "scene file", error=SceneError, max_bytes=MAX_YAML_BYTES), str(path))
            folder = path.parent
        mp = data.get("map") if isinstance(data, dict) else None
        if not isinstance(mp, str) or not mp.strip():
            return files
        mp = Path(mp)
        if not mp.is_absolute() and folder is not None:
            mp = folder / mp
        files.append(mp)
        if mp.suffix.lower() in (".yaml", ".yml"):
            meta = load_yaml(read_text(mp, "map file", max_bytes=MAX_YAML_BYTES), str(mp))
            image = meta.get("image") if isinstance(meta, dict) else None
            if isinstance(image, str) and image.strip():
                files.append(Path(image) if Path(image).is_absolute() else mp.parent / image)
    except (MapError, ValueError, OSError):
        pass
    return files

