"""hybridplan: grid path planning for mobile robots, reproducing four papers.

The data path: scene (:mod:`hybridplan.scene`) -> grid and dilation
(:mod:`hybridplan.maps`) -> planner (:mod:`hybridplan.search`) -> path and
metrics (:mod:`hybridplan.metrics`) -> figure (:mod:`hybridplan.plotting`)
and report (:mod:`hybridplan.report`).
"""

from pathlib import Path

from .exceptions import HybridPlanError, InvalidEndpointError, MapError, ParameterError, SceneError
from .io import read_map, read_movingai_map, read_movingai_scen, read_ros_map
from .maps import GridMap, clearance_field, dilate, inflation_cost, point_clearance
from .result import PlanResult
from .scene import Scene, load_scene
from .search import astar, turning_points

__version__ = "0.1.0"

_ROOT = Path(__file__).resolve().parent.parent


def data_path(name: str = "") -> Path:
    """Path of a file in the project's ``data/`` folder."""
    return _ROOT / "data" / name


__all__ = [
    "GridMap", "Scene", "PlanResult", "astar", "dilate", "clearance_field", "point_clearance",
    "inflation_cost", "load_scene", "read_map", "read_movingai_map", "read_movingai_scen",
    "read_ros_map", "turning_points", "data_path", "HybridPlanError", "MapError", "SceneError",
    "InvalidEndpointError", "ParameterError",
]
