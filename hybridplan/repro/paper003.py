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
  library's :func:`~hybridplan.world.dilation.dilate`) or by a square (Chebyshev,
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
obstacle cell, start and goal on the cells that contain them; a grid path
runs from the exact start pose to the exact goal pose, not between those cells'
centres (:func:`~hybridplan.planners.grid_search.exact_endpoints`).  When
``2 / resolution`` is not whole the world is rounded up to whole cells.
"""

from __future__ import annotations

import copy
import functools
import math
import os

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ..analysis.runner import run_experiment
from ..checks import choice, number, number_list
from ..exceptions import InvalidEndpointError, ParameterError, SceneError
from ..planners.problem import Problem
from ..planners.registry import plan
from ..smoothing import polyline, smooth
from ..world.dilation import dilate_square
from ..world.grid import GridMap
from ..world.scene import Scene, scene_from_dict
from .exact_length import SHAPES, largest_dilation, shortest_length_around_rect

__all__ = ["world_2m", "world_2m_dict", "planning_grid_2m", "smooth_path", "astar_2m", "astar_lengths",
           "apf_lengths", "exact_length_2m", "dilation_for_length"]

_TOL = 1e-9


def _radius(value, what="dilation") -> float:
    return number(value, what, low=0, unit=" of metres")


def _resolution(value, what="resolution") -> float:
    return number(value, what, low=0, low_open=True, unit=" of metres per cell")


def _scene_data(scene_file) -> dict:
    from .. import data_path

    path = data_path("ucsd-2m.yaml") if scene_file is None else scene_file
    try:
        stat = os.stat(path)
    except FileNotFoundError:
        raise SceneError(f"scene file not found: {path}") from None
    # a sweep asks for the same file thousands of times: parse it once per version of it
    data = _parsed(os.path.abspath(path), stat.st_mtime_ns, stat.st_size)
    if not isinstance(data, dict) or "size" not in data:
        raise SceneError(f"{path}: a 2 m world scene needs at least 'size', 'resolution' and one rect obstacle")
    return copy.deepcopy(data)


@functools.lru_cache(maxsize=16)
def _parsed(path: str, mtime_ns: int, size: int):
    import yaml

    try:
        with open(path) as fh:
            return yaml.safe_load(fh)
    except FileNotFoundError:
        raise SceneError(f"scene file not found: {path}") from None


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
    >>> from hybridplan.repro.paper003 import world_2m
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
    >>> from hybridplan.repro.paper003 import world_2m_dict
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



def planning_grid_2m(scene: Scene, dilation: float, shape: str = "disc") -> GridMap:
    """The planning grid of a :func:`world_2m` scene dilated by ``dilation`` with a disc or a square."""
    r = _radius(dilation)
    choice(shape, SHAPES, "shape")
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
    >>> from hybridplan import plan
    >>> from hybridplan.repro.paper003 import smooth_path, world_2m
    >>> s = world_2m(0.05)
    >>> res = plan(s, "astar", heuristic="euclidean")
    >>> sm = smooth_path(res.points, s, s.planning_grid())
    >>> round(sm.report["length"], 3) < round(res.length, 3), sm.report["collides"]
    (True, False)
    """
    pts = polyline(points) if simplify else np.asarray(points, dtype=float)
    if method == "bspline":
        params = {**params, "order": min(int(params.get("order", 4)), len(pts))}
    return smooth(pts, method, collision_grid=grid, clearance_fn=scene.clearance, **params)


def _astar_rows(scenes, dilations, shape: str, moves: int, heuristic: str, smoothing, smoothing_params) -> list:
    """A* on each scene at each dilation (through the experiment runner), with the studies' columns."""
    problems, keys = [], []
    for scene in scenes:
        for r in dilations:
            grid = planning_grid_2m(scene, r, shape)
            problems.append(Problem(grid=grid, collision_grid=scene.grid, start=scene.start, goal=scene.goal,
                                    robot_radius=scene.robot_radius, dilation=r, clearance_fn=scene.clearance,
                                    name=scene.name, scene=scene))
            keys.append((scene, r))
    table = run_experiment({"A*": ("astar", {"moves": moves, "heuristic": heuristic})}, problems, keep_results=True)
    rows = []
    for (scene, r), problem, (_, run) in zip(keys, problems, table.iterrows()):
        row = {"shape": shape, "dilation": r, "resolution": scene.grid.resolution}
        if run["outcome"] == "error":
            if not run["error"].startswith("InvalidEndpointError"):
                raise ParameterError(f"A* in {scene.name} at dilation {r:g}: {run['error']}")
            rows.append({**row, "outcome": "endpoint_blocked", "reached": False, "length": math.nan,
                         "min_clearance": math.nan, "cells": 0})
            continue
        res = run["result"]
        row.update(outcome=res.outcome, reached=res.reached, length=res.length, cells=len(res.cells),
                   min_clearance=res.metrics.min_clearance)
        if smoothing and res.reached:
            report = smooth_path(res.points, scene, problem.grid, smoothing, **(smoothing_params or {})).report
            row.update(smoothed_length=report["length"], smoothed_clearance=report["min_clearance"],
                       smoothed_collides=report["collides"])
        rows.append(row)
    return rows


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
        Passed to :func:`hybridplan.planners.grid_search.astar` (the paper: Euclidean).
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
    >>> from hybridplan.repro.paper003 import astar_2m
    >>> row = astar_2m(0.05, 0.3)
    >>> row["outcome"], round(row["length"], 3), row["min_clearance"] >= 0.3
    ('reached', 1.841, True)
    """
    scene = world_2m(resolution, scene_file=scene_file)
    return _astar_rows([scene], [_radius(dilation)], choice(shape, SHAPES, "shape"), moves, heuristic, smoothing,
                       smoothing_params)[0]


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
    >>> from hybridplan.repro.paper003 import astar_lengths
    >>> df = astar_lengths([0.0, 0.3], [0.05, 0.025])
    >>> df[["dilation", "resolution", "length", "exact"]].round(3).values.tolist()
    [[0.0, 0.05, 1.57, 1.459], [0.3, 0.05, 1.841, 1.731], [0.0, 0.025, 1.565, 1.459], [0.3, 0.025, 1.816, 1.731]]
    """
    shape = choice(shape, SHAPES, "shape")
    radii = number_list(dilations, "dilations", _radius)
    ress = number_list(resolutions, "resolutions", _resolution)
    exact = {r: _exact_or_nan(r, shape, "euclidean", scene_file) for r in radii}
    octile = {r: _exact_or_nan(r, shape, "octile", scene_file) for r in radii}
    scenes = [world_2m(res, scene_file=scene_file) for res in ress]
    rows = _astar_rows(scenes, radii, shape, moves, heuristic, smoothing, smoothing_params)
    return pd.DataFrame([{**row, "exact": exact[row["dilation"]], "octile_limit": octile[row["dilation"]]}
                         for row in rows])


def apf_lengths(k_reps, d0s, *, resolution: float = 0.05, dilation: float = 0.0, k_att: float = 1.0,
                scene_file=None) -> pd.DataFrame:
    """Paper 003's grid APF (eqs. 3-4, :func:`hybridplan.planners.grid_potential.apf_grid`) over repulsion gains and ranges.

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
    >>> from hybridplan.repro.paper003 import apf_lengths
    >>> df = apf_lengths([0.01, 1.0], [0.3])
    >>> df[["k_rep", "outcome", "length"]].round(3).values.tolist()
    [[0.01, 'reached', 1.706], [1.0, 'reached', 1.877]]
    """
    gains = number_list(k_reps, "k_reps", lambda v, w: number(v, w, low=0))
    ranges = number_list(d0s, "d0s", lambda v, w: number(v, w, low=0, low_open=True, unit=" of metres"))
    scene = world_2m(resolution, scene_file=scene_file)
    r = _radius(dilation)
    scene.endpoint_cells(scene.planning_grid(r))  # both endpoints free at this dilation, or an error naming them
    goal = np.asarray(scene.goal_xy, dtype=float)
    rows = []
    for k in gains:
        for d0 in ranges:
            res = plan(scene, "apf-grid", dilation=r, k_att=k_att, k_rep=k, d0=d0)
            rows.append({"k_rep": k, "d0": d0, "outcome": res.outcome, "reached": res.reached,
                         "length": res.length, "min_clearance": res.metrics.min_clearance,
                         "goal_distance": float(np.hypot(*(res.points[-1] - goal)))})
    return pd.DataFrame(rows)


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
    >>> from hybridplan.repro.paper003 import exact_length_2m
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
    >>> from hybridplan.repro.paper003 import dilation_for_length, exact_length_2m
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
    r_max = largest_dilation(start, goal, rect, shape) - 1e-7

    def f(r):
        return exact_length_2m(r, shape=shape, metric=metric, scene_file=scene_file) - target

    f0, f1 = f(0.0), f(r_max)
    if not (math.isfinite(target) and f0 <= 0 <= f1):
        raise ParameterError(f"no dilation gives {target:g} m with a {shape} dilation ({metric}): "
                             f"the exact length runs from {f0 + target:.3f} to {f1 + target:.3f} m")
    return float(brentq(f, 0.0, r_max, xtol=1e-12))
