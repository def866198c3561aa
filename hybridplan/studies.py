"""Paper 003's 2 m world as a study: path lengths over dilation, resolution and APF gains.

Paper 003 (UCSD CSE276A HW4, section 1, Fig. 1, Table 1) plans in a 2.0 m x
2.0 m world with a 0.3 m x 0.3 m obstacle at its centre, from (1.5, 0.5) to
(0.55, 1.55); A* runs on the obstacle dilated by the robot radius (0.3 m,
section 2.1) and reports 1.582 m, the grid APF (eqs. 3-4) 1.740 m.  The grid
resolution is not given.  This module rebuilds the world at any resolution
and dilation and measures what the planners give, next to exact continuous
answers:

* :func:`world_2m` builds the scene (from ``data/ucsd-2m.yaml``) at any
  resolution; :func:`planning_grid_2m` dilates it by a disc (Euclidean, the
  library's :func:`~hybridplan.maps.dilate`) or by a square (Chebyshev,
  :func:`dilate_square`: the obstacle grown by the radius on each side).
* :func:`astar_lengths` and :func:`apf_lengths` sweep the planners and return
  one DataFrame row per setting.
* :func:`shortest_length_around_rect` is the exact length of the shortest
  path around a rectangle grown by a disc (tangent segments and arcs) or by a
  square (straight segments): the taut string, i.e. the shorter chain of the
  convex hull of the grown obstacle and the two endpoints.  It is the
  shortest path in the octile norm too (in any norm, no path round one side
  of a convex obstacle is shorter than its hull chain), so with
  ``metric="octile"`` it is the limit of eight-direction grid A* as the
  resolution shrinks, and with ``metric="euclidean"`` a lower bound for any
  path, smoothed or not, that keeps the clearance.

Grid conventions are the library's: cells of ``resolution`` metres from the
origin, shapes rasterised conservatively (every cell the obstacle overlaps is
blocked), a cell dilated when its centre is closer than the radius to an
obstacle cell, start and goal on the cells that contain them.  When
``2 / resolution`` is not whole the world is rounded up to whole cells.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import ndimage
from scipy.optimize import brentq

from .exceptions import InvalidEndpointError, ParameterError, SceneError
from .maps import GridMap
from .metrics import path_metrics
from .planners import plan_scene
from .scene import Scene, scene_from_dict
from .search import astar
from .smoothing import polyline, smooth

__all__ = ["SHAPES", "METRICS", "world_2m", "world_2m_dict", "dilate_square", "planning_grid_2m", "astar_2m", "astar_lengths",
           "apf_lengths", "smooth_path", "shortest_length_around_rect", "exact_length_2m", "dilation_for_length", "octile_norm"]

#: Dilation shapes: ``"disc"`` (Euclidean, rounded corners) and ``"square"`` (Chebyshev, square corners).
SHAPES = ("disc", "square")
#: Length metrics of :func:`shortest_length_around_rect`.
METRICS = ("euclidean", "octile")

_SQRT2 = math.sqrt(2.0)
_TOL = 1e-9
_OCTANT = math.pi / 4
_OCTANT_INTEGRAL = 2.0 * (_SQRT2 - 1.0)  # integral of the octile norm of a unit tangent over 45 degrees


# ---------------------------------------------------------------------------
# Checks
# ---------------------------------------------------------------------------
def _number(value, what, *, positive=False, unit=" metres") -> float:
    """``value`` as a finite float ``>= 0`` (``> 0`` if ``positive``), or a ParameterError naming ``what``."""
    want = f"a finite number{unit} {'> 0' if positive else '>= 0'}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be {want}, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise ParameterError(f"{what} must be {want}, got {value!r}")
    return v


def _radius(value, what="dilation") -> float:
    return _number(value, what)


def _resolution(value, what="resolution") -> float:
    return _number(value, what, positive=True, unit=" of metres per cell")


def _choice(value, allowed, what):
    if value not in allowed:
        raise ParameterError(f"{what} must be one of {allowed}, got {value!r}")
    return value


def _point(p, what) -> np.ndarray:
    try:
        a = np.asarray(p, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be a point (x, y), got {p!r}") from None
    if a.shape not in ((2,), (3,)) or not np.isfinite(a).all():
        raise ParameterError(f"{what} must be a finite point (x, y), got {p!r}")
    return a[:2]


def _values(values, what, check) -> list[float]:
    """A non-empty 1-D list of numbers, each passed through ``check(value, what)``."""
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be a non-empty list of numbers, got {values!r}") from None
    if arr.ndim != 1 or len(arr) == 0:
        raise ParameterError(f"{what} must be a non-empty list of numbers, got {values!r}")
    return [check(v, what) for v in arr.tolist()]


# ---------------------------------------------------------------------------
# The world on a grid
# ---------------------------------------------------------------------------
def _scene_data(scene_file) -> dict:
    import yaml

    from . import data_path

    path = data_path("ucsd-2m.yaml") if scene_file is None else scene_file
    try:
        with open(path) as fh:
            data = yaml.safe_load(fh)
    except FileNotFoundError:
        raise SceneError(f"scene file not found: {path}") from None
    if not isinstance(data, dict) or "size" not in data:
        raise SceneError(f"{path}: a 2 m world scene needs at least 'size', 'resolution' and one rect obstacle")
    return data


def world_2m(resolution: float = 0.05, dilation: float | None = None, *, scene_file=None) -> Scene:
    """Paper 003's world (section 1, Fig. 1) at any grid resolution.

    Parameters
    ----------
    resolution : float
        Metres per cell, ``> 0`` and at most half the world's width.  The
        world (2.0 m in ``data/ucsd-2m.yaml``) is covered by
        ``ceil(2.0 / resolution)`` cells a side.
    dilation : float, optional
        The scene's dilation radius in metres (default: the file's, the robot
        radius 0.3 m).
    scene_file : path, optional
        Another scene file with the same layout (default ``data/ucsd-2m.yaml``).

    Returns
    -------
    Scene

    Raises
    ------
    ParameterError
        A resolution that is not positive or leaves fewer than two cells, or
        a negative dilation.

    Examples
    --------
    >>> from hybridplan.studies import world_2m
    >>> s = world_2m(0.1)                 # the 0.3 m obstacle covers 4 x 4 cells of 0.1 m (conservative)
    >>> s.grid.shape, int(s.grid.occupancy.sum()), s.start_xy, s.goal_xy
    ((20, 20), 16, (1.5, 0.5), (0.55, 1.55))
    >>> world_2m(0.0)
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: resolution must be a finite number of metres per cell > 0, got 0.0
    """
    return scene_from_dict(world_2m_dict(resolution, dilation, scene_file=scene_file))


def world_2m_dict(resolution: float = 0.05, dilation: float | None = None, *, scene_file=None) -> dict:
    """The scene mapping behind :func:`world_2m`, named ``2m@<resolution>`` (what a sweep takes as a scene).

    Examples
    --------
    >>> from hybridplan.studies import world_2m_dict
    >>> d = world_2m_dict(0.025)
    >>> d["name"], d["size"], d["resolution"]
    ('ucsd-2m@0.025', [80, 80], 0.025)
    """
    res = _resolution(resolution)
    data = _scene_data(scene_file)
    width, height = (float(v) * float(data.get("resolution", 1.0)) for v in data["size"])
    if res > min(width, height) / 2:
        raise ParameterError(f"resolution {res:g} m leaves fewer than two cells across the {width:g} m world")
    size = [math.ceil(width / res - _TOL), math.ceil(height / res - _TOL)]
    data = {**data, "size": size, "resolution": res, "name": f"{data.get('name', '2m')}@{res:g}"}
    if dilation is not None:
        data["dilation"] = _radius(dilation)
    return data


def dilate_square(grid: GridMap, radius: float) -> GridMap:
    """Grow the obstacles by a square of half-width ``radius`` (the Chebyshev dilation).

    A free cell becomes an obstacle when its centre is closer than ``radius``
    in the Chebyshev (max-coordinate) distance to an obstacle cell's square:
    an axis-aligned obstacle grows by ``radius`` on each side and keeps square
    corners, the literal reading of "dilate the obstacle size by the robot
    radius" (paper 003, section 2.1).  The disc counterpart is
    :func:`hybridplan.maps.dilate`.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.maps import GridMap, dilate
    >>> from hybridplan.studies import dilate_square
    >>> occ = np.zeros((7, 7), dtype=bool); occ[3, 3] = True
    >>> int(dilate_square(GridMap(occ), 2.0).occupancy.sum()), int(dilate(GridMap(occ), 2.0).occupancy.sum())
    (25, 21)
    """
    r = _radius(radius, "dilation radius")
    occ = grid.occupancy
    if r == 0 or not occ.any():
        return grid
    # chessboard distance k between cell centres: the centre is k*res - res/2 from the obstacle square
    k = ndimage.distance_transform_cdt(~occ, metric="chessboard")
    near = (k * grid.resolution - grid.resolution / 2.0) < r
    return grid.replace(occupancy=occ | near, name=f"{grid.name}+square({r:g})")


def planning_grid_2m(scene: Scene, dilation: float, shape: str = "disc") -> GridMap:
    """The planning grid of a :func:`world_2m` scene dilated by ``dilation`` with a disc or a square."""
    r = _radius(dilation)
    _choice(shape, SHAPES, "shape")
    return scene.planning_grid(r) if shape == "disc" else dilate_square(scene.grid, r)


def smooth_path(points, scene: Scene, grid: GridMap, method: str = "bspline", *, simplify: bool = True, **params):
    """Smooth a planned path (paper 003, section 2.3) and report on it against ``scene`` and the dilated ``grid``.

    With ``simplify`` the cells that lie on straight runs are dropped first
    (:func:`hybridplan.smoothing.polyline`), so a B-spline or Bezier curve
    is controlled by the path's turning points and rounds its corners,
    instead of retracing every cell.  A B-spline's ``order`` (default 4,
    cubic) is lowered to the number of points left when there are fewer.

    Returns
    -------
    SmoothResult
        From :func:`hybridplan.smoothing.smooth`: the curve and its report
        (``length``, ``min_clearance`` to the real obstacles, ``collides``
        with ``grid``, ...).

    Examples
    --------
    >>> from hybridplan.planners import plan_scene
    >>> from hybridplan.studies import smooth_path, world_2m
    >>> s = world_2m(0.05)
    >>> res = plan_scene(s, "astar", heuristic="euclidean")
    >>> sm = smooth_path(res.points, s, s.planning_grid())
    >>> round(sm.report["length"], 3) < round(res.length, 3), sm.report["collides"]
    (True, False)
    """
    pts = polyline(points) if simplify else np.asarray(points, dtype=float)
    if method == "bspline":
        params = {**params, "order": min(int(params.get("order", 4)), len(pts))}
    return smooth(pts, method, collision_grid=grid, clearance_fn=scene.clearance, **params)


def _smoothed(points, scene: Scene, grid: GridMap, smoothing: str, smoothing_params: dict) -> dict:
    report = smooth_path(points, scene, grid, smoothing, **smoothing_params).report
    return {"smoothed_length": report["length"], "smoothed_clearance": report["min_clearance"],
            "smoothed_collides": report["collides"]}


def _astar_row(scene: Scene, dilation: float, shape: str, moves: int, heuristic: str, smoothing, smoothing_params):
    grid = planning_grid_2m(scene, dilation, shape)
    row = {"shape": shape, "dilation": dilation, "resolution": scene.grid.resolution}
    try:
        start, goal = scene.endpoint_cells(grid)
    except InvalidEndpointError:
        return {**row, "outcome": "endpoint_blocked", "reached": False, "length": math.nan,
                "min_clearance": math.nan, "cells": 0}
    res = astar(grid, start, goal, moves=moves, heuristic=heuristic)
    row.update(outcome=res.outcome, reached=res.reached, length=res.length, cells=len(res.cells),
               min_clearance=path_metrics(res, scene.clearance, step=grid.resolution / 10)["min_clearance"])
    if smoothing and res.reached:
        row.update(_smoothed(res.points, scene, grid, smoothing, smoothing_params or {}))
    return row


def astar_2m(resolution: float = 0.05, dilation: float = 0.3, *, shape: str = "disc", moves: int = 8,
             heuristic: str = "euclidean", smoothing: str | None = None, smoothing_params: dict | None = None,
             scene_file=None) -> dict:
    """A* (paper 003, section 2.1) in the 2 m world at one resolution and dilation.

    Parameters
    ----------
    resolution : float
        Metres per cell.
    dilation : float
        Dilation radius, metres (paper 003: the robot radius, 0.3 m).
    shape : {"disc", "square"}
        Euclidean or Chebyshev dilation (:func:`planning_grid_2m`).
    moves, heuristic
        Passed to :func:`hybridplan.search.astar` (the paper: Euclidean).
    smoothing : str, optional
        A :func:`hybridplan.smoothing.smooth` method (``"bspline"``, ...) to
        apply to the path through :func:`smooth_path`, with ``smoothing_params``.
    scene_file : path, optional
        See :func:`world_2m`.

    Returns
    -------
    dict
        ``shape``, ``dilation``, ``resolution``, ``outcome`` (``"reached"``,
        ``"no_path"`` or ``"endpoint_blocked"`` when the dilation covers the
        start or goal), ``reached``, ``length`` (m), ``min_clearance`` (m, to
        the real obstacle), ``cells``; with ``smoothing`` also
        ``smoothed_length``, ``smoothed_clearance`` and ``smoothed_collides``
        (against the dilated grid).

    Examples
    --------
    >>> from hybridplan.studies import astar_2m
    >>> row = astar_2m(0.05, 0.3)
    >>> row["outcome"], round(row["length"], 3), row["min_clearance"] >= 0.3
    ('reached', 1.824, True)
    """
    scene = world_2m(resolution, scene_file=scene_file)
    return _astar_row(scene, _radius(dilation), _choice(shape, SHAPES, "shape"), moves, heuristic, smoothing,
                      smoothing_params)


def astar_lengths(dilations, resolutions, *, shape: str = "disc", moves: int = 8, heuristic: str = "euclidean",
                  smoothing: str | None = None, smoothing_params: dict | None = None, scene_file=None) -> pd.DataFrame:
    """A* path length over every (dilation, resolution) pair, with the exact continuous lengths.

    Parameters
    ----------
    dilations : sequence of float
        Dilation radii, metres, ``>= 0``.
    resolutions : sequence of float
        Metres per cell, ``> 0``.
    shape, moves, heuristic, smoothing, smoothing_params, scene_file
        As in :func:`astar_2m`.

    Returns
    -------
    DataFrame
        One row per pair (dilations vary fastest): the columns of
        :func:`astar_2m`, plus ``exact`` (the Euclidean shortest length around
        the obstacle grown by the same radius and shape,
        :func:`exact_length_2m`) and ``octile_limit`` (the same path measured
        in the octile norm: what eight-direction A* tends to as the resolution
        shrinks).

    Examples
    --------
    >>> from hybridplan.studies import astar_lengths
    >>> df = astar_lengths([0.0, 0.3], [0.05, 0.025])
    >>> df[["dilation", "resolution", "length", "exact"]].round(3).values.tolist()
    [[0.0, 0.05, 1.561, 1.459], [0.3, 0.05, 1.824, 1.731], [0.0, 0.025, 1.561, 1.459], [0.3, 0.025, 1.81, 1.731]]
    """
    shape = _choice(shape, SHAPES, "shape")
    radii = _values(dilations, "dilations", _radius)
    ress = _values(resolutions, "resolutions", _resolution)
    exact = {r: _exact_or_nan(r, shape, "euclidean", scene_file) for r in radii}
    octile = {r: _exact_or_nan(r, shape, "octile", scene_file) for r in radii}
    rows = []
    for res in ress:
        scene = world_2m(res, scene_file=scene_file)
        for r in radii:
            row = _astar_row(scene, r, shape, moves, heuristic, smoothing, smoothing_params)
            rows.append({**row, "exact": exact[r], "octile_limit": octile[r]})
    return pd.DataFrame(rows)


def apf_lengths(k_reps, d0s, *, resolution: float = 0.05, dilation: float = 0.0, k_att: float = 1.0,
                scene_file=None) -> pd.DataFrame:
    """Paper 003's grid APF (eqs. 3-4, :func:`hybridplan.potential.apf_grid`) over repulsion gains and ranges.

    Parameters
    ----------
    k_reps : sequence of float
        Repulsion gains ``k_rep`` (``>= 0``).
    d0s : sequence of float
        Influence ranges ``d_0`` (m, ``> 0``).
    resolution : float
        Metres per cell.
    dilation : float
        Radius the obstacle is dilated by before the potential is computed
        (default 0: the paper buys safety with the repulsion, not the dilation).
    k_att : float
        Attraction gain.

    Returns
    -------
    DataFrame
        One row per ``(k_rep, d0)`` (``d0`` varies fastest): ``k_rep``,
        ``d0``, ``outcome`` (``"reached"``, or ``"stalled"`` in a local
        minimum), ``reached``, ``length`` (m, of the descent, also when it
        stalls), ``min_clearance`` (m, to the real obstacle) and
        ``goal_distance`` (m, from where the descent ends to the goal cell's centre).

    Examples
    --------
    >>> from hybridplan.studies import apf_lengths
    >>> df = apf_lengths([0.01, 1.0], [0.3])
    >>> df[["k_rep", "outcome", "length"]].round(3).values.tolist()
    [[0.01, 'reached', 1.678], [1.0, 'reached', 1.849]]
    """
    gains = _values(k_reps, "k_reps", lambda v, w: _number(v, w, unit=""))
    ranges = _values(d0s, "d0s", lambda v, w: _number(v, w, positive=True))
    scene = world_2m(resolution, scene_file=scene_file)
    r = _radius(dilation)
    goal = np.asarray(scene.grid.cell_to_world(scene.endpoint_cells(scene.planning_grid(r))[1]))
    rows = []
    for k in gains:
        for d0 in ranges:
            res = plan_scene(scene, "apf-grid", dilation=r, k_att=k_att, k_rep=k, d0=d0)
            rows.append({"k_rep": k, "d0": d0, "outcome": res.outcome, "reached": res.reached,
                         "length": res.length, "min_clearance": res.info["min_clearance"],
                         "goal_distance": float(np.hypot(*(res.points[-1] - goal)))})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------
# The exact continuous shortest path round a grown rectangle
# ---------------------------------------------------------------------------
def octile_norm(v) -> float:
    """The octile norm ``max(|x|, |y|) + (sqrt 2 - 1) min(|x|, |y|)``: a length as eight-direction moves measure it.

    Examples
    --------
    >>> from hybridplan.studies import octile_norm
    >>> octile_norm((3.0, -1.0)) == 2.0 + 2 ** 0.5
    True
    """
    ax, ay = abs(float(v[0])), abs(float(v[1]))
    return max(ax, ay) + (_SQRT2 - 1.0) * min(ax, ay)


def _octile_turning(theta: float) -> float:
    """Integral from 0 to ``theta`` of the octile norm of the unit tangent ``(-sin t, cos t)``.

    The norm repeats every 45 degrees (in each octant it is ``cos u + (sqrt 2 - 1) sin u`` of the angle
    ``u`` into the octant), so whole octants add ``2 (sqrt 2 - 1)`` each.
    """
    k = math.floor(theta / _OCTANT)
    u = theta - k * _OCTANT
    return k * _OCTANT_INTEGRAL + math.sin(u) - (_SQRT2 - 1.0) * (math.cos(u) - 1.0)


def _boundary_position(t: np.ndarray, lo: np.ndarray, hi: np.ndarray, rho: float, metric: str):
    """Arc length along the rounded box's boundary to the boundary point ``t``, and the boundary's length.

    The boundary runs anticlockwise from the left end of the bottom side:
    bottom side, the arc at the lower-right corner, right side, upper-right
    arc, top, upper-left arc, left side, lower-left arc.
    """
    w, h = (hi - lo).tolist()
    quarter = rho * (math.pi / 2 if metric == "euclidean" else 2 * _OCTANT_INTEGRAL)
    left, right = t[0] <= lo[0] + _TOL, t[0] >= hi[0] - _TOL
    below, above = t[1] <= lo[1] + _TOL, t[1] >= hi[1] - _TOL
    total = 2 * (w + h) + 4 * quarter
    arcs = {(False, False): (w, hi[0], lo[1], -math.pi / 2),         # (left?, above?): start, corner x, y, normal
            (False, True): (w + h + quarter, hi[0], hi[1], 0.0),
            (True, True): (2 * w + h + 2 * quarter, lo[0], hi[1], math.pi / 2),
            (True, False): (2 * w + 2 * h + 3 * quarter, lo[0], lo[1], math.pi)}
    if (left or right) and (below or above):
        start, cx, cy, theta0 = arcs[(left, above)]
        if rho == 0:
            return start, total
        theta = theta0 + (math.atan2(t[1] - cy, t[0] - cx) - theta0) % (2 * math.pi)
        theta = min(theta, theta0 + math.pi / 2)
        turned = theta - theta0 if metric == "euclidean" else _octile_turning(theta) - _octile_turning(theta0)
        return start + rho * turned, total
    if below:
        return t[0] - lo[0], total
    if right:
        return w + quarter + (t[1] - lo[1]), total
    if above:
        return w + h + 2 * quarter + (hi[0] - t[0]), total
    return 2 * w + h + 3 * quarter + (hi[1] - t[1]), total


def _rect_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    return float(np.hypot(*np.maximum(np.maximum(lo - p, p - hi), 0.0)))


def _segment_point_distance(p, q, c) -> float:
    d = q - p
    t = 0.0 if not d.any() else float(np.clip(np.dot(c - p, d) / np.dot(d, d), 0.0, 1.0))
    return float(np.hypot(*(p + t * d - c)))


def _segment_enters(p, q, lo, hi) -> bool:
    """Whether the segment ``p``-``q`` meets the open box ``(lo, hi)`` (Liang-Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    d = q - p
    for axis in range(2):
        for side, bound in ((-1.0, lo[axis] + _TOL), (1.0, hi[axis] - _TOL)):
            num = side * (bound - p[axis])  # inside: side * (x - bound) < 0
            den = side * d[axis]
            if den == 0:
                if num <= 0:
                    return False
            elif den > 0:
                t1 = min(t1, num / den)
            else:
                t0 = max(t0, num / den)
    return t1 - t0 > _TOL


def _blocked(p, q, lo, hi, corners, rho) -> bool:
    if _segment_enters(p, q, lo, hi):
        return True
    if rho == 0:
        return False
    near = min(_rect_distance(p, lo, hi), _rect_distance(q, lo, hi),
               *(_segment_point_distance(p, q, c) for c in corners))
    return near < rho - _TOL


def _tangent_point(p: np.ndarray, corners: np.ndarray, rho: float, side: int) -> np.ndarray:
    """Where the tangent from ``p`` touches the rounded box: ``side=+1`` leaves the box on the ray's right, ``-1`` on its left."""
    ref = math.atan2(*(corners.mean(axis=0) - p)[::-1])
    best = None
    for c in corners:
        v = c - p
        d = float(np.hypot(*v))
        if d <= _TOL:  # the point is this (sharp) corner: the tangent runs to another one
            continue
        alpha = math.asin(min(1.0, rho / d))
        phi = (math.atan2(v[1], v[0]) - ref + math.pi) % (2 * math.pi) - math.pi
        score = side * phi + alpha  # how far the ray turns away from the box's centre to touch this corner's circle
        if best is None or score > best[0]:
            best = (score, c, phi + side * alpha)
    _, c, ang = best
    u = np.array([math.cos(ref + ang), math.sin(ref + ang)])
    return c + rho * side * np.array([-u[1], u[0]])


def shortest_length_around_rect(start, goal, rect, radius: float = 0.0, *, shape: str = "disc",
                                metric: str = "euclidean") -> float:
    """Exact length of the shortest path from ``start`` to ``goal`` round a dilated rectangle.

    The obstacle is the axis-aligned rectangle ``rect = (x, y, width,
    height)`` grown by ``radius``: by a disc (``shape="disc"``, the
    configuration space of a round robot: rounded corners, paper 003's
    dilation by the robot radius) or by a square (``"square"``, every side
    pushed out by ``radius``).  If the straight segment does not enter the
    grown obstacle's interior the answer is its length; otherwise the
    shortest path is the taut string round one side: a tangent segment, the
    obstacle's boundary (arcs of radius ``radius`` at the corners and straight
    sides) and a tangent segment, the shorter of the two sides.  The same
    curve is shortest in any norm, so ``metric="octile"`` gives the shortest
    length as eight-direction grid moves measure it (the limit of grid A*).

    The world's border is not an obstacle here.

    Parameters
    ----------
    start, goal : (float, float)
        World points, metres, outside the grown obstacle (touching is allowed).
    rect : (float, float, float, float)
        Lower-left corner, width, height, metres.
    radius : float
        Dilation radius, metres, ``>= 0``.
    shape : {"disc", "square"}
    metric : {"euclidean", "octile"}

    Returns
    -------
    float
        Metres.

    Raises
    ------
    ParameterError
        A negative radius, a degenerate rectangle, an unknown shape or metric.
    InvalidEndpointError
        ``start`` or ``goal`` inside the grown obstacle.

    Examples
    --------
    Round the corner of a unit square: two straight pieces, or two tangents
    and a quarter arc when the square is grown by a disc.

    >>> from hybridplan.studies import shortest_length_around_rect
    >>> round(shortest_length_around_rect((0.5, -0.5), (1.5, 0.75), (0.0, 0.0, 1.0, 1.0)), 6)  # via the corner (1, 0)
    1.608495
    >>> round(shortest_length_around_rect((1.0, -1.0), (2.0, 0.0), (0.0, 0.0, 1.0, 1.0), 1.0), 6)  # quarter circle
    1.570796
    >>> shortest_length_around_rect((0.0, 2.0), (1.0, 2.0), (0.0, 0.0, 1.0, 1.0))   # not in the way
    1.0
    """
    p, q = _point(start, "start"), _point(goal, "goal")
    r = _radius(radius, "radius")
    shape = _choice(shape, SHAPES, "shape")
    metric = _choice(metric, METRICS, "metric")
    try:
        x, y, w, h = (float(v) for v in rect)
    except (TypeError, ValueError):
        raise ParameterError(f"rect must be four numbers (x, y, width, height), got {rect!r}") from None
    if not all(math.isfinite(v) for v in (x, y, w, h)) or w <= 0 or h <= 0:
        raise ParameterError(f"rect must be finite with width and height > 0, got {rect!r}")
    grow, rho = (0.0, r) if shape == "disc" else (r, 0.0)
    lo, hi = np.array([x - grow, y - grow]), np.array([x + w + grow, y + h + grow])
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])  # counter-clockwise
    for what, pt in (("start", p), ("goal", q)):
        if bool(np.all((pt > lo + _TOL) & (pt < hi - _TOL))) or _rect_distance(pt, lo, hi) < rho - _TOL:
            raise InvalidEndpointError(f"{what} {tuple(pt.tolist())} is inside the obstacle grown by {r:g} m")
    norm = (lambda v: float(np.hypot(*v))) if metric == "euclidean" else octile_norm
    if not _blocked(p, q, lo, hi, corners, rho):
        return norm(q - p)
    best = math.inf
    for turn in (-1, 1):  # -1: clockwise round the obstacle (it stays on the path's right), +1: anticlockwise
        tp, tq = _tangent_point(p, corners, rho, -turn), _tangent_point(q, corners, rho, turn)
        (sp, total), (sq, _) = (_boundary_position(t, lo, hi, rho, metric) for t in (tp, tq))
        along = (turn * (sq - sp)) % total
        if along > total - _TOL:  # the two tangents meet at one boundary point
            along = 0.0
        best = min(best, norm(tp - p) + along + norm(q - tq))
    return best


def _world_geometry(scene_file):
    data = _scene_data(scene_file)
    obstacles = data.get("obstacles") or []
    if len(obstacles) != 1 or not isinstance(obstacles[0], dict) or "rect" not in obstacles[0]:
        raise ParameterError("the exact length needs a scene whose only obstacle is one rect")
    return data["start"][:2], data["goal"][:2], obstacles[0]["rect"]


def exact_length_2m(dilation: float, *, shape: str = "disc", metric: str = "euclidean", scene_file=None) -> float:
    """:func:`shortest_length_around_rect` for paper 003's world (its start, goal and obstacle).

    Examples
    --------
    >>> from hybridplan.studies import exact_length_2m
    >>> [round(exact_length_2m(r), 3) for r in (0.0, 0.3)]
    [1.459, 1.731]
    >>> round(exact_length_2m(0.3, shape="square"), 3), round(exact_length_2m(0.0, metric="octile"), 3)
    (1.857, 1.561)
    """
    start, goal, rect = _world_geometry(scene_file)
    return shortest_length_around_rect(start, goal, rect, dilation, shape=shape, metric=metric)


def _exact_or_nan(r, shape, metric, scene_file) -> float:
    try:
        return exact_length_2m(r, shape=shape, metric=metric, scene_file=scene_file)
    except InvalidEndpointError:
        return math.nan


def dilation_for_length(length: float, *, shape: str = "disc", metric: str = "euclidean", scene_file=None) -> float:
    """The dilation radius at which the exact shortest length in paper 003's world equals ``length``.

    The exact length grows continuously with the radius, from the length
    round the bare obstacle to the largest radius that leaves the start and
    goal free; a length outside that range has no radius.

    Examples
    --------
    >>> from hybridplan.studies import dilation_for_length, exact_length_2m
    >>> r = dilation_for_length(1.6)
    >>> round(r, 4), round(exact_length_2m(r), 6)
    (0.188, 1.6)
    >>> dilation_for_length(1.0)
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: no dilation gives 1 m with a disc dilation (euclidean): the exact length runs from 1.459 to 2.085 m
    """
    target = float(length)
    start, goal, rect = _world_geometry(scene_file)
    x, y, w, h = (float(v) for v in rect)
    lo, hi = np.array([x, y]), np.array([x + w, y + h])
    if shape == "disc":
        r_max = min(_rect_distance(np.asarray(pt, float), lo, hi) for pt in (start, goal))
    else:
        r_max = min(float(np.max(np.maximum(lo - pt, np.asarray(pt, float) - hi))) for pt in (start, goal))
    r_max -= 1e-7

    def f(r):
        return exact_length_2m(r, shape=shape, metric=metric, scene_file=scene_file) - target

    f0, f1 = f(0.0), f(r_max)
    if not (math.isfinite(target) and f0 <= 0 <= f1):
        raise ParameterError(f"no dilation gives {target:g} m with a {shape} dilation ({metric}): "
                             f"the exact length runs from {f0 + target:.3f} to {f1 + target:.3f} m")
    return float(brentq(f, 0.0, r_max, xtol=1e-12))
