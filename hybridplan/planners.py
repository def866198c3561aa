"""Planners by name, run on a :class:`~hybridplan.scene.Scene`.

This is the layer the command line and the notebooks share: it turns a scene
into a planning grid (dilated by the scene's radius), runs the named planner
between the scene's start and goal, and adds the clearance to the real
obstacles to the result.  New planner families register here.
"""

from __future__ import annotations

from typing import Callable

from .exceptions import ParameterError
from .metrics import path_metrics
from .result import PlanResult
from .scene import Scene
from .baselines import OMPL_PLANNERS, ompl_plan
from .dstar import dstar
from .hybrid import astar_apf, astar_apf_search, iapf_ia_star
from .potential import apf, apf_grid, iapf
from .search import astar, jps

__all__ = ["PLANNERS", "plan_scene", "register", "planner_defaults"]

#: name -> callable(scene, grid, start_cell, goal_cell, **params) -> PlanResult
PLANNERS: dict[str, Callable[..., PlanResult]] = {}


def register(name: str):
    """Decorator adding a planner to :data:`PLANNERS`."""

    def deco(fn):
        PLANNERS[name] = fn
        return fn

    return deco


@register("astar")
def _astar(scene: Scene, grid, start, goal, moves=8, heuristic="octile", weight=1.0,
           corner_cutting=False, six="steer"):
    return astar(grid, start, goal, moves=moves, heuristic=heuristic, weight=weight,
                 corner_cutting=corner_cutting, six=six, start_heading=scene.start_heading)


@register("jps")
def _jps(scene: Scene, grid, start, goal):
    return jps(grid, start, goal)


@register("dstar")
def _dstar(scene: Scene, grid, start, goal):
    return dstar(grid, start, goal)


@register("apf")
def _apf(scene: Scene, grid, start, goal, **params):
    return apf(grid, scene.start, scene.goal, collision_grid=scene.grid, moving=scene.moving, **params)


@register("iapf")
def _iapf(scene: Scene, grid, start, goal, **params):
    return iapf(grid, scene.start, scene.goal, collision_grid=scene.grid, moving=scene.moving, **params)


@register("iapf-ia*")
def _iapf_ia_star(scene: Scene, grid, start, goal, moves=6, heuristic="manhattan", six="steer", **params):
    return iapf_ia_star(grid, scene.start, scene.goal, apf_params=params,
                        moves=moves, heuristic=heuristic, six=six)


@register("astar-apf")
def _astar_apf(scene: Scene, grid, start, goal, **params):
    return astar_apf(grid, scene.start, scene.goal, collision_grid=scene.grid, moving=scene.moving, **params)


@register("astar-apf-search")
def _astar_apf_search(scene: Scene, grid, start, goal, **params):
    return astar_apf_search(grid, start, goal, **params)


@register("apf-grid")
def _apf_grid(scene: Scene, grid, start, goal, **params):
    return apf_grid(grid, start, goal, **params)


def _register_ompl(name):
    @register(name)
    def _ompl(scene: Scene, grid, start, goal, **params):
        return ompl_plan(grid, scene.start_xy, scene.goal_xy, name, **params)


for _name in OMPL_PLANNERS:
    _register_ompl(_name)


def planner_defaults(scene: Scene, planner: str) -> dict:
    """Parameters the scene file suggests for a planner (its ``planner:`` mapping)."""
    table = scene.extra.get("planner") or {}
    if not isinstance(table, dict):
        raise ParameterError("a scene's 'planner:' key must map planner names to parameter mappings")
    return dict(table.get(planner) or {})


def plan_scene(scene: Scene, planner: str = "astar", *, dilation: float | None = None, **params) -> PlanResult:
    """Plan on ``scene`` with the named planner.

    The grid is the scene's obstacles dilated by ``dilation`` (default: the
    scene's own ``dilation``, normally its robot radius).  Potential-field
    planners sense that grid and check each step against the real obstacles.
    Parameters come from the scene's ``planner:`` mapping, overridden by
    ``params``.  The result's
    ``info`` gains ``min_clearance`` (metres from the path to the nearest real
    obstacle, sampled every tenth of a cell), ``turning_points``,
    ``max_turn_deg``, ``dilation`` and ``scene``.

    Examples
    --------
    >>> from hybridplan import data_path, load_scene
    >>> from hybridplan.planners import plan_scene
    >>> res = plan_scene(load_scene(data_path("patrol-100x50.yaml")), "astar", moves=8)
    >>> res.reached, res.info["min_clearance"] >= 1.5
    (True, True)
    """
    if planner not in PLANNERS:
        raise ParameterError(f"unknown planner {planner!r}; choose from {sorted(PLANNERS)}")
    grid = scene.planning_grid(dilation)
    start, goal = scene.endpoint_cells(grid, dilation)
    params = {**planner_defaults(scene, planner), **params}
    try:
        res = PLANNERS[planner](scene, grid, start, goal, **params)
    except TypeError as e:  # an unknown keyword: name it, do not show a traceback from deep inside
        raise ParameterError(f"planner {planner!r}: {e}") from None
    m = path_metrics(res, scene.clearance, step=grid.resolution / 10)
    res.info.update(scene=scene.name, dilation=scene.dilation if dilation is None else float(dilation),
                    min_clearance=m["min_clearance"], turning_points=m["turning_points"],
                    max_turn_deg=m["max_turn_deg"], heading_reversals=m["heading_reversals"])
    return res
