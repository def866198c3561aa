"""The world: grid maps, scene files, map readers, dilation and clearance.

The first stages of the data path: a scene (:mod:`.scene`, shapes in
:mod:`.shapes`, random ones in :mod:`.random_scenes`) or a map file
(:mod:`.formats`) becomes a :class:`~.grid.GridMap`, which :mod:`.dilation`
grows by the robot's radius.
"""

from .dilation import clearance_field, dilate, dilate_square, inflation_cost, point_clearance
from .formats import Scenario, read_map, read_movingai_map, read_movingai_scen, read_ros_map
from .grid import GridMap, random_free_pairs
from .random_scenes import random_scene, random_scene_dict
from .scene import Scene, load_scene, scene_from_dict
from .shapes import Circle, MovingDisc, Polygon, Rect
from .vehicle import Vehicle

__all__ = ["GridMap", "random_free_pairs", "clearance_field", "dilate", "dilate_square", "inflation_cost",
           "point_clearance", "Scene", "load_scene", "scene_from_dict", "random_scene", "random_scene_dict",
           "Rect", "Circle", "Polygon", "MovingDisc", "Scenario", "read_map", "read_movingai_map",
           "read_movingai_scen", "read_ros_map", "Vehicle"]
