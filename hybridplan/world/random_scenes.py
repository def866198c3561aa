"""Random scenes of rectangles and circles, for sweeps and property tests."""

from __future__ import annotations

import math

import numpy as np

from ..checks import number, numbers, seed_value, whole
from ..exceptions import ParameterError
from .dilation import dilate
from .grid import GridMap, check_cells
from .scene import Scene, scene_from_dict
from .shapes import Circle, Rect
from ..text import excerpt

__all__ = ["random_scene_dict", "random_scene", "random_queries"]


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
    >>> from hybridplan.world.random_scenes import random_scene_dict
    >>> from hybridplan.world.scene import scene_from_dict
    >>> d = random_scene_dict(7, size=(40, 20), density=0.1)
    >>> scene = scene_from_dict(d)
    >>> float(scene.grid.occupancy.mean()) >= 0.1
    True
    >>> random_scene_dict(7, size=(40, 20), density=0.1) == d
    True
    """
    from scipy import ndimage

    w, h = numbers(size, 2, "size")
    if not (w >= 2 and h >= 2 and float(w).is_integer() and float(h).is_integer()):
        raise ParameterError(f"size must be two whole numbers of cells >= 2, got {excerpt(size)}")
    w, h = check_cells(w, h, "size")
    resolution = number(resolution, "resolution", low=0, low_open=True, unit=" of metres per cell")
    density = number(density, "density", low=0, high=0.7)
    robot_radius = number(robot_radius, "robot_radius", low=0, unit=" of metres")
    circle_fraction = number(circle_fraction, "circle_fraction", low=0, high=1)
    min_separation = number(min_separation, "min_separation", low=0, high=1)
    dilation = robot_radius if dilation is None else number(dilation, "dilation", low=0, unit=" of metres")
    lo, hi = numbers(obstacle_size, 2, "obstacle_size")
    if not 0 < lo <= hi <= 1:
        raise ParameterError(f"obstacle_size must be 0 < low <= high <= 1, got {excerpt(obstacle_size)}")
    attempts = whole(attempts, "attempts", low=1)
    rng = np.random.default_rng(seed_value(seed))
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
            shape.paint(occ, grid)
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


def random_queries(scene, n: int, *, seed=0, min_separation: float = 0.5, heading_spread_deg: float = 45.0,
                   dilation: float | None = None) -> list[tuple]:
    """``n`` random start-goal queries on a scene, for running a claim over perturbed instances.

    Both ends are cell centres of the largest 4-connected free region of the
    dilated grid (so a grid planner can join them), at least
    ``min_separation`` times the map's diagonal apart.  The start's heading
    faces the goal, turned by a uniform random angle of at most
    ``heading_spread_deg``.  The same ``seed`` gives the same queries.

    Returns
    -------
    list of ((x, y, heading), (x, y))
        As :func:`hybridplan.analysis.compare` takes them.

    Examples
    --------
    >>> from hybridplan import data_path, load_scene
    >>> from hybridplan.world.random_scenes import random_queries
    >>> scene = load_scene(data_path("u-trap.yaml"))
    >>> qs = random_queries(scene, 3, seed=1)
    >>> len(qs), bool(scene.planning_grid().blocked([q[0][:2] for q in qs] + [q[1] for q in qs]).any())
    (3, False)
    >>> qs == random_queries(scene, 3, seed=1)
    True
    """
    from scipy import ndimage

    n = whole(n, "n", low=1)
    min_separation = number(min_separation, "min_separation", low=0, high=1)
    spread = math.radians(number(heading_spread_deg, "heading_spread_deg", low=0, high=180))
    planning = scene.planning_grid(dilation)
    labels, count = ndimage.label(~planning.occupancy)
    if count == 0:
        raise ParameterError(f"scene {scene.name!r} has no free cell once dilated")
    sizes = np.bincount(labels.ravel())[1:]
    cells = np.argwhere(labels == 1 + int(np.argmax(sizes)))
    pts = planning.origin + (cells[:, ::-1] + 0.5) * planning.resolution
    diag = math.hypot(planning.width, planning.height) * planning.resolution
    rng = np.random.default_rng(seed_value(seed))
    out = []
    for _ in range(1000 * n):
        if len(out) == n:
            return out
        a, b = rng.choice(len(cells), size=2)
        if math.dist(pts[a], pts[b]) < max(min_separation * diag, 1e-9):
            continue
        facing = math.atan2(pts[b][1] - pts[a][1], pts[b][0] - pts[a][0]) + rng.uniform(-spread, spread)
        heading = round((facing + math.pi) % (2 * math.pi) - math.pi, 4)
        out.append(((float(pts[a][0]), float(pts[a][1]), heading), (float(pts[b][0]), float(pts[b][1]))))
    raise ParameterError(f"found only {len(out)} of {n} queries {min_separation:g} x diagonal apart in the largest "
                         f"free region of scene {scene.name!r}; lower min_separation")


def random_scene(seed, **options) -> Scene:
    """A random :class:`Scene`; see :func:`random_scene_dict` for the options.

    Examples
    --------
    >>> from hybridplan.world.random_scenes import random_scene
    >>> from hybridplan import plan
    >>> plan(random_scene(3, density=0.2), "astar").reached
    True
    """
    return scene_from_dict(random_scene_dict(seed, **options))
