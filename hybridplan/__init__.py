"""hybridplan: grid path planning for mobile robots, reproducing four papers.

The package tree follows the data path::

    scene -> grid -> dilated grid -> planner -> path -> smoother -> metrics, drivability -> figure and report
    world/                           planners/  paths   smoothing/  driving/, analysis/     viz/, repro/

What notebooks use is here at the top:

>>> from hybridplan import data_path, load_scene, plan, smooth
>>> scene = load_scene(data_path("patrol-100x50.yaml"))
>>> res = plan(scene, "astar", moves=6, heuristic="manhattan")       # paper 000's IA*
>>> res.reached, res.metrics.effort_unit, res.metrics.max_turn_deg <= 90
(True, 'states', True)
>>> smooth(res.points, "bspline", collision_grid=scene.planning_grid()).report["collides"]
False
"""

from .exceptions import HybridPlanError, InvalidEndpointError, MapError, ParameterError, SceneError
from .world import (GridMap, Scene, clearance_field, dilate, load_scene, point_clearance, read_map,
                    read_movingai_map, read_movingai_scen, read_ros_map, scene_from_dict)
from .planners import (PLANNERS, Param, PathMetrics, PlannerSpec, PlanResult, Pose, Problem, astar, astar_many, get_spec,
                       plan, register)
from .world.catalog import data_path

__version__ = "0.1.0"

# Imported when first asked for: the smoothers pull in scipy.interpolate, the analysis pandas, the explorer
# ipywidgets and ipympl; a command that needs none of them starts a second or more sooner.
_LAZY = {"smooth": ".smoothing", "compare": ".analysis", "run_experiment": ".analysis", "summarise": ".analysis",
         "sweep": ".analysis", "explore": ".viz.explorer"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'hybridplan' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "load_scene", "scene_from_dict", "plan", "explore", "smooth", "compare", "summarise", "sweep", "run_experiment",
    "Problem", "Pose", "PlanResult", "PathMetrics", "PLANNERS", "PlannerSpec", "Param", "register", "get_spec",
    "GridMap", "Scene", "astar", "astar_many", "dilate", "clearance_field", "point_clearance", "read_map", "read_movingai_map",
    "read_movingai_scen", "read_ros_map", "data_path", "HybridPlanError", "MapError", "SceneError",
    "InvalidEndpointError", "ParameterError",
]
