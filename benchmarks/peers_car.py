"""PythonRobotics' Hybrid A* as a benchmark peer, run from a copy of its source.

PythonRobotics (A. Sakai et al., https://github.com/AtsushiSakai/PythonRobotics) is not on PyPI; its planner
is ``PathPlanning/HybridAStar/hybrid_a_star.py``, a pure-Python Hybrid A* over a 2 m x 15 degree lattice with
Reeds-Shepp analytic expansions, for a rectangular car whose dimensions are module constants of ``car.py``.
:class:`PythonRoboticsHybridAStar` imports it from a checkout (``--pythonrobotics PATH``), sets its car to the
scene's, turns its obstacles into the points its planner takes, and times one call.

Nothing of it is copied here; the adapter only calls it.  Its car constants (``WB``, ``W``, ``LF``, ``LB``,
``MAX_STEER`` and what ``car.py`` derives from them) are module globals that ``hybrid_a_star.py`` imports by
name, so both modules are patched.
"""

from __future__ import annotations

import importlib
import math
import sys
import time
from pathlib import Path

import numpy as np

#: The demo world of PythonRobotics' Hybrid A* (its ``main()``), as facts: a 60 m square of walls with obstacle
#: points a metre apart, a wall along x = 20 m for y < 40 m and one along x = 40 m for y > 20 m.
DEMO_START, DEMO_GOAL = (10.0, 10.0, math.pi / 2), (50.0, 50.0, -math.pi / 2)


def demo_obstacles() -> tuple[list, list]:
    """The demo world's obstacle points (x list, y list)."""
    ox, oy = [], []
    for i in range(61):
        ox += [float(i), 60.0, float(i), 0.0]
        oy += [0.0, float(i), 60.0, float(i)]
    for i in range(40):
        ox += [20.0, 40.0]
        oy += [float(i), 60.0 - i]
    return ox, oy


def scene_obstacles(scene) -> tuple[list, list]:
    """A scene's obstacles as points: the centres of its obstacle cells that touch free space, and, on a walled
    map, points along its edge a cell apart."""
    grid = scene.grid
    occ = grid.occupancy
    pad = np.pad(~occ, 1, constant_values=True)
    edge = occ & (pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:])
    pts = grid.cell_to_world(np.argwhere(edge)).reshape(-1, 2)
    if grid.border == "wall":
        x0, x1, y0, y1 = grid.extent
        xs = np.arange(x0, x1 + 1e-9, grid.resolution)
        ys = np.arange(y0, y1 + 1e-9, grid.resolution)
        border = np.vstack([np.column_stack([xs, np.full_like(xs, y0)]), np.column_stack([xs, np.full_like(xs, y1)]),
                            np.column_stack([np.full_like(ys, x0), ys]), np.column_stack([np.full_like(ys, x1), ys])])
        pts = np.vstack([pts, border])
    return pts[:, 0].tolist(), pts[:, 1].tolist()


class PythonRoboticsHybridAStar:
    """PythonRobotics' planner from the checkout at ``root``; :meth:`plan` runs it for one vehicle and query."""

    def __init__(self, root):
        root = Path(root)
        here = root / "PathPlanning" / "HybridAStar"
        if not (here / "hybrid_a_star.py").is_file():
            raise FileNotFoundError(f"{root} is not a PythonRobotics checkout (no {here / 'hybrid_a_star.py'})")
        for p in (str(root), str(root / "PathPlanning"), str(here)):
            if p not in sys.path:
                sys.path.insert(0, p)
        import matplotlib

        matplotlib.use("Agg")
        self.car = importlib.import_module("car")
        self.ha = importlib.import_module("hybrid_a_star")
        self.ha.show_animation = False
        self.root = root

    def set_car(self, vehicle) -> None:
        """PythonRobotics' car made the scene's (a rectangular body about the rear axle)."""
        if not vehicle.has_rectangle:
            raise ValueError("PythonRobotics' car is a rectangle: give the vehicle length and width")
        wb = vehicle.wheelbase if vehicle.wheelbase is not None else 0.6 * vehicle.length
        steer = math.atan(wb / vehicle.min_turning_radius)
        c = self.car
        c.WB, c.W, c.LF, c.LB, c.MAX_STEER = wb, vehicle.width, vehicle.length - vehicle.rear_overhang, \
            vehicle.rear_overhang, steer
        c.BUBBLE_DIST = (c.LF - c.LB) / 2.0
        c.BUBBLE_R = math.hypot((c.LF + c.LB) / 2.0, c.W / 2.0)
        c.VRX = [c.LF, c.LF, -c.LB, -c.LB, c.LF]
        c.VRY = [c.W / 2, -c.W / 2, -c.W / 2, c.W / 2, c.W / 2]
        self.ha.MAX_STEER, self.ha.WB, self.ha.BUBBLE_R = c.MAX_STEER, c.WB, c.BUBBLE_R

    def plan(self, start, goal, ox, oy) -> dict:
        """One planning call: ``time_s``, ``reached``, ``points`` ``(N, 2)``, ``heading``, ``direction``,
        ``length`` (m)."""
        t = time.perf_counter()
        path = self.ha.hybrid_a_star_planning(list(start), list(goal), ox, oy, self.ha.XY_GRID_RESOLUTION,
                                              self.ha.YAW_GRID_RESOLUTION)
        dt = time.perf_counter() - t
        if path is None or not getattr(path, "x_list", None):
            return {"time_s": dt, "reached": False, "length": math.nan}
        pts = np.column_stack([path.x_list, path.y_list])
        length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
        end_ok = math.hypot(pts[-1, 0] - goal[0], pts[-1, 1] - goal[1]) < 0.5
        return {"time_s": dt, "reached": bool(end_ok), "points": pts, "heading": np.asarray(path.yaw_list),
                "direction": np.asarray(path.direction_list, dtype=float), "length": length}
