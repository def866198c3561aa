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
from .planners import (PLANNERS, Param, PathMetrics, PlannerSpec, PlanResult, Pose, Problem, astar, get_spec, plan,
                       register)
from .smoothing import smooth
from .analysis import compare, run_experiment, summarise, sweep
from .world.catalog import data_path

__version__ = "0.1.0"

def __getattr__(name):
    # the explorer pulls in ipywidgets and ipympl: only when asked for
    if name == "explore":
        from .viz.explorer import explore

        return explore
    raise AttributeError(f"module 'hybridplan' has no attribute {name!r}")


__all__ = [
    "load_scene", "scene_from_dict", "plan", "explore", "smooth", "compare", "summarise", "sweep", "run_experiment",
    "Problem", "Pose", "PlanResult", "PathMetrics", "PLANNERS", "PlannerSpec", "Param", "register", "get_spec",
    "GridMap", "Scene", "astar", "dilate", "clearance_field", "point_clearance", "read_map", "read_movingai_map",
    "read_movingai_scen", "read_ros_map", "data_path", "HybridPlanError", "MapError", "SceneError",
    "InvalidEndpointError", "ParameterError",
]
