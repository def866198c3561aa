"""OMPL baselines: valid paths, repeatable runs, no slipping through corners."""

from __future__ import annotations

import numpy as np
import pytest

from hybridplan import data_path, load_scene
from hybridplan.baselines import ompl_plan
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.maps import GridMap
from hybridplan.metrics import sample_polyline
from hybridplan.planners import plan_scene

FAST = {"rrt": {}, "rrtconnect": {}, "rrtstar": {"iterations": 1500}, "bitstar": {"iterations": 1500}}


def touches_obstacle(grid, pts):
    dense = sample_polyline(np.asarray(pts), grid.resolution / 50)
    rc = grid.world_to_cell(dense)
    off = (rc[:, 0] < 0) | (rc[:, 0] >= grid.height) | (rc[:, 1] < 0) | (rc[:, 1] >= grid.width)
    return bool(off.any() or grid.occupancy[rc[:, 0], rc[:, 1]].any())


@pytest.mark.parametrize("planner", sorted(FAST))
def test_ompl_paths_are_valid_and_repeat_with_the_seed(planner):
    s = load_scene(data_path("u-trap.yaml"))
    a = plan_scene(s, planner, **FAST[planner])
    b = plan_scene(s, planner, **FAST[planner])
    assert a.reached and np.allclose(a.points[0], s.start_xy) and np.allclose(a.points[-1], s.goal_xy)
    grid = s.planning_grid()
    assert not touches_obstacle(grid, a.points)
    assert not touches_obstacle(grid, np.array(a.info["simplified_path"]))
    assert a.length == b.length and a.info["simplified_length"] <= a.length + 1e-9
    other = plan_scene(s, planner, seed=7, **FAST[planner])
    assert other.reached


def test_prm_finds_a_valid_path():
    s = load_scene(data_path("u-trap.yaml"))
    res = plan_scene(s, "prm", time_limit=0.3)
    assert res.reached and not touches_obstacle(s.planning_grid(), res.points)


def test_no_slipping_between_cells_that_touch_at_a_corner():
    occ = np.zeros((20, 20), dtype=bool)
    occ[:10, 10] = True   # a wall down to the middle ...
    occ[10:, 9] = True    # ... continued one column over: the halves meet only at a corner point
    grid = GridMap(occ)
    for planner in ("rrt", "rrtconnect"):
        res = ompl_plan(grid, (3.0, 3.0), (17.0, 3.0), planner, iterations=3000)
        assert not res.reached and res.outcome == "no_path", planner


def test_bad_input_is_named():
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    with pytest.raises(ParameterError, match="unknown OMPL planner"):
        ompl_plan(grid, (1, 1), (8, 8), "rrt-sharp")
    with pytest.raises(InvalidEndpointError, match="goal"):
        ompl_plan(grid, (1, 1), (18, 8), "rrt")
