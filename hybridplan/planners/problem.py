"""The planning problem every registered planner takes.

A :class:`Problem` carries what any planner needs: the planning grid (the
obstacles dilated by the robot's radius), the collision map (the real
obstacles), the start and goal poses in world coordinates, the robot and the
moving obstacles.  Grid planners read :attr:`Problem.start_cell` and
:attr:`Problem.goal_cell`; continuous ones read the poses; both are checked the
same way before any planner runs.

Examples
--------
>>> from hybridplan import data_path, load_scene
>>> from hybridplan.planners.problem import Problem
>>> p = Problem.from_scene(load_scene(data_path("u-trap.yaml")))
>>> p.start, p.start_cell, p.dilation
(Pose(x=10.0, y=25.0, heading=0.0), (25, 10), 1.5)
>>> p.with_endpoints((12, 25), (90, 25)).goal
Pose(x=90.0, y=25.0, heading=None)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..checks import number, point
from ..exceptions import ParameterError
from ..world.collision import CollisionModel, Footprint
from ..world.dilation import point_clearance
from ..world.grid import GridMap
from ..world.scene import Scene, endpoint_cell
from ..world.vehicle import Vehicle

__all__ = ["Pose", "Problem", "cell_queries"]


@dataclass(frozen=True)
class Pose:
    """A world pose: ``x``, ``y`` in metres and an optional ``heading`` in radians (counter-clockwise from +x)."""

    x: float
    y: float
    heading: float | None = None

    def __post_init__(self):
        # built directly (not through Pose.of), the numbers are checked the same way
        object.__setattr__(self, "x", number(self.x, "pose x"))
        object.__setattr__(self, "y", number(self.y, "pose y"))
        if self.heading is not None:
            object.__setattr__(self, "heading", number(self.heading, "pose heading"))

    @classmethod
    def of(cls, value, what: str = "pose") -> "Pose":
        """A pose from ``(x, y)``, ``(x, y, heading)`` or another :class:`Pose`."""
        if isinstance(value, Pose):
            return value
        v = point(value, what)
        return cls(v[0], v[1], v[2] if len(v) > 2 else None)

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)

    def as_tuple(self) -> tuple:
        """``(x, y)``, or ``(x, y, heading)`` when there is a heading."""
        return self.xy if self.heading is None else (self.x, self.y, self.heading)


@dataclass(eq=False)
class Problem:
    """A start, a goal and the maps between them.

    Attributes
    ----------
    grid : GridMap
        The planning grid: obstacles dilated by ``dilation``.
    collision_grid : GridMap
        The real obstacles, which every step of a continuous planner is checked against.
    start, goal : Pose
    robot_radius, dilation : float
        Metres.
    moving : tuple of MovingDisc
        Obstacles that move (:class:`hybridplan.world.shapes.MovingDisc`).
    vehicle : Vehicle
        How the robot steers and its footprint (:class:`hybridplan.world.vehicle.Vehicle`;
        default a point robot of ``robot_radius``).
    clearance_fn : callable
        Maps ``(N, 2)`` world points to their distance to the real obstacles
        (exact against a scene's shapes); default: against ``collision_grid``'s cells.
    name : str
    scene : Scene or None
        The scene the problem was made from, if any (for its suggested parameters).
    """

    grid: GridMap
    collision_grid: GridMap
    start: Pose
    goal: Pose
    robot_radius: float = 0.0
    dilation: float = 0.0
    moving: tuple = ()
    vehicle: Vehicle | None = None
    clearance_fn: Callable | None = None
    name: str = ""
    scene: Scene | None = field(default=None, repr=False)

    def __post_init__(self):
        self.start = Pose.of(self.start, "start")
        self.goal = Pose.of(self.goal, "goal")
        self.robot_radius = number(self.robot_radius, "robot_radius", low=0, unit=" of metres")
        self.dilation = number(self.dilation, "dilation", low=0, unit=" of metres")
        g, c = self.grid, self.collision_grid
        for what, m in (("grid", g), ("collision_grid", c)):
            if not isinstance(m, GridMap):  # a bare array or list was an AttributeError further in
                raise ParameterError(f"{what} must be a GridMap (hybridplan.world.grid), got {type(m).__name__}")
        if c.shape != g.shape or c.resolution != g.resolution or c.origin != g.origin:
            raise ParameterError("the collision grid must have the planning grid's shape, resolution and origin")
        self.moving = tuple(self.moving)
        if self.vehicle is None:
            self.vehicle = Vehicle(radius=self.robot_radius)
        if self.clearance_fn is None:
            self.clearance_fn = lambda pts: point_clearance(self.collision_grid, pts)

    # -- construction ------------------------------------------------------
    @classmethod
    def from_scene(cls, scene: Scene, *, dilation: float | None = None, start=None, goal=None) -> "Problem":
        """The problem of a scene: its grid dilated by ``dilation`` (default the scene's), its endpoints."""
        r = scene.dilation if dilation is None else number(dilation, "dilation", low=0, unit=" of metres")
        return cls(grid=scene.planning_grid(r), collision_grid=scene.grid,
                   start=scene.start if start is None else start, goal=scene.goal if goal is None else goal,
                   robot_radius=scene.robot_radius, dilation=r, moving=tuple(scene.moving), vehicle=scene.vehicle,
                   clearance_fn=scene.clearance, name=scene.name, scene=scene)

    @classmethod
    def from_grid(cls, grid: GridMap, start, goal, *, collision_grid: GridMap | None = None, cells: bool = False,
                  name: str = "") -> "Problem":
        """A problem on a bare grid; with ``cells=True`` the endpoints are ``(row, col)`` cells (their centres)."""
        if not isinstance(grid, GridMap):
            raise ParameterError(f"grid must be a GridMap (hybridplan.world.grid), got {type(grid).__name__}")
        if cells:
            start, goal = (grid.cell_to_world(grid.check_free(tuple(c[:2]), what)) for c, what in ((start, "start"), (goal, "goal")))
        return cls(grid=grid, collision_grid=grid if collision_grid is None else collision_grid,
                   start=start, goal=goal, name=name or grid.name)

    def with_endpoints(self, start, goal) -> "Problem":
        """The same maps with another start and goal (world ``(x, y)`` or ``(x, y, heading)``)."""
        return replace(self, start=Pose.of(start, "start"), goal=Pose.of(goal, "goal"))

    # -- what planners read --------------------------------------------------
    @property
    def footprint(self) -> Footprint:
        """The robot's body (:attr:`Vehicle.footprint <hybridplan.world.vehicle.Vehicle.footprint>`)."""
        return self.vehicle.footprint

    def collision(self, margin: float = 0.0) -> CollisionModel:
        """The collision model of this problem: the footprint (grown by ``margin`` m) against the real obstacles.

        Made from a scene whose map this problem keeps, it judges the scene's
        shapes exactly (:meth:`CollisionModel.of_scene`); otherwise the cells
        of ``collision_grid``.  Planners search with its
        :meth:`~hybridplan.world.collision.CollisionModel.conservative` form.

        >>> from hybridplan import data_path, load_scene
        >>> p = Problem.from_scene(load_scene(data_path("u-trap.yaml")))
        >>> p.collision().footprint.to_dict(), bool(p.collision().free([p.start.as_tuple()])[0])
        ({'kind': 'disc', 'radius': 1.0}, True)
        >>> p.collision().exact_shapes, p.collision().conservative().exact_shapes
        (True, False)
        """
        key = float(margin)
        models = self.__dict__.setdefault("_collision_models", {})
        m = models.get(key)
        if m is None or m.grid is not self.collision_grid or m.base != self.footprint:
            if self.scene is not None and self.collision_grid is self.scene.grid:
                m = CollisionModel(self.collision_grid, self.footprint, key, shapes=self.scene.shapes,
                                   base=self.scene.base)
            else:
                m = CollisionModel(self.collision_grid, self.footprint, key)
            models[key] = m
        return m

    @property
    def start_cell(self) -> tuple[int, int]:
        """The start's cell on the planning grid; an error if it is off the map or not free."""
        return endpoint_cell(self.grid, self.collision_grid, self.start.xy, "start", self.dilation)

    @property
    def goal_cell(self) -> tuple[int, int]:
        """The goal's cell on the planning grid; an error if it is off the map or not free."""
        return endpoint_cell(self.grid, self.collision_grid, self.goal.xy, "goal", self.dilation)

    def clearance(self, points) -> np.ndarray:
        """Distance (m) from world points to the nearest real obstacle."""
        return self.clearance_fn(np.atleast_2d(np.asarray(points, dtype=float)))

    def suggested(self, planner: str) -> dict:
        """Parameters the scene file suggests for ``planner`` (its ``planner:`` mapping), else ``{}``."""
        return {} if self.scene is None else self.scene.suggested_params(planner)

    @property
    def start_heading(self) -> float | None:
        return self.start.heading

    def __repr__(self):
        return (f"Problem(name={self.name!r}, grid={self.grid.shape}, start={self.start.as_tuple()}, "
                f"goal={self.goal.as_tuple()}, dilation={self.dilation:g}, moving={len(self.moving)})")



def cell_queries(grid: GridMap, pairs) -> list[tuple]:
    """``(start, goal)`` world queries at the centres of ``(row, col)`` cell pairs (shape ``(N, 2, 2)``).

    What :func:`hybridplan.compare` takes as ``queries`` for many cell-to-cell
    searches on one grid, e.g. the pairs of
    :func:`hybridplan.world.grid.random_free_pairs`.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan import GridMap, Problem, compare
    >>> from hybridplan.planners.problem import cell_queries
    >>> grid = GridMap(np.zeros((6, 6), dtype=bool))
    >>> pairs = [[[0, 0], [5, 5]], [[0, 0], [0, 5]]]
    >>> qs = cell_queries(grid, pairs)
    >>> qs[0]
    ((0.5, 0.5), (5.5, 5.5))
    >>> df = compare(Problem.from_grid(grid, *qs[0]), ["astar"], queries=qs, runs=1)
    >>> df["length"].round(3).tolist()
    [7.071, 5.0]
    """
    cells = np.asarray(pairs, dtype=np.int64)
    if cells.ndim != 3 or cells.shape[1:] != (2, 2):
        raise ParameterError(f"pairs must have shape (N, 2, 2) of (row, col) cells, got {cells.shape}")
    return [(grid.cell_to_world(tuple(s)), grid.cell_to_world(tuple(g))) for s, g in cells]
