"""OMPL baselines: valid paths, repeatable runs, no slipping through corners."""

from __future__ import annotations

import numpy as np
import pytest

from hybridplan import data_path, load_scene
from hybridplan.planners.sampling import ompl_plan
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.world.grid import GridMap
from hybridplan.paths import sample_polyline
from hybridplan import plan

FAST = {"rrt": {}, "rrtconnect": {}, "rrtstar": {"iterations": 1500}, "bitstar": {"iterations": 1500}}


def touches_obstacle(grid, pts):
    dense = sample_polyline(np.asarray(pts), grid.resolution / 50)
    rc = grid.world_to_cell(dense)
    off = (rc[:, 0] < 0) | (rc[:, 0] >= grid.height) | (rc[:, 1] < 0) | (rc[:, 1] >= grid.width)
    return bool(off.any() or grid.occupancy[rc[:, 0], rc[:, 1]].any())


@pytest.mark.parametrize("planner", sorted(FAST))
def test_ompl_paths_are_valid_and_repeat_with_the_seed(planner):
    s = load_scene(data_path("u-trap.yaml"))
    a = plan(s, planner, **FAST[planner])
    b = plan(s, planner, **FAST[planner])
    assert a.reached and np.allclose(a.points[0], s.start_xy) and np.allclose(a.points[-1], s.goal_xy)
    grid = s.planning_grid()
    assert not touches_obstacle(grid, a.points)
    assert not touches_obstacle(grid, np.array(a.info["simplified_path"]))
    assert a.length == b.length and a.info["simplified_length"] <= a.length + 1e-9
    other = plan(s, planner, seed=7, **FAST[planner])
    assert other.reached


def test_prm_finds_a_valid_path():
    s = load_scene(data_path("u-trap.yaml"))
    res = plan(s, "prm", time_limit=0.3)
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


def test_validity_checks_count_the_work_and_repeat_with_the_seed():
    s = load_scene(data_path("u-trap.yaml"))
    a, b, c = (plan(s, "rrt", seed=k) for k in (4, 4, 9))
    assert a.info["validity_checks"] == b.info["validity_checks"] > 0
    assert a.info["validity_checks"] != c.info["validity_checks"]
    # every state of the raw path was checked, and each edge needs at least its end states checked
    assert a.info["validity_checks"] >= len(a.points)
    star = plan(s, "rrtstar", seed=4, iterations=300)
    assert star.info["validity_checks"] > a.info["validity_checks"]   # RRT* keeps sampling after the first path


@pytest.mark.parametrize("half", [0.0, 0.125, 0.25, 0.5, 0.7])
def test_square_check_equals_a_slice_of_the_map(half):
    # Oracle: the cells the square's corners fall in, as a NumPy slice of the occupancy (off the map: not free).
    import math

    from hybridplan.planners.sampling import square_checker, square_free

    rng = np.random.default_rng(11)
    grid = GridMap(rng.random((23, 31)) < 0.3, resolution=0.5, origin=(-2.0, 1.0))
    fast = square_checker(grid, half)
    x0, x1, y0, y1 = grid.extent

    def by_slice(x, y):
        c0, c1 = (math.floor((v - x0) / 0.5) for v in (x - half, x + half))
        r0, r1 = (math.floor((v - y0) / 0.5) for v in (y - half, y + half))
        inside = r0 >= 0 and c0 >= 0 and r1 < grid.height and c1 < grid.width
        return inside and not grid.occupancy[r0:r1 + 1, c0:c1 + 1].any()

    pts = np.column_stack([rng.uniform(x0 - 1, x1 + 1, 4000), rng.uniform(y0 - 1, y1 + 1, 4000)])
    # points on cell edges and corners too, where the floor of a boundary decides
    edges = np.column_stack([x0 + 0.5 * rng.integers(-1, 64, 500) + half, y0 + 0.5 * rng.integers(-1, 48, 500) - half])
    answers = set()
    for x, y in np.vstack([pts, edges]):
        expected = by_slice(float(x), float(y))
        assert fast(float(x), float(y)) == expected
        assert square_free(grid.occupancy, grid, float(x), float(y), half) == expected
        answers.add(expected)
    assert answers == {True, False}


@pytest.mark.parametrize("half", [0.0, 0.125, 0.3])
def test_compiled_motion_check_answers_and_counts_as_ompls_own(half):
    # Oracle: OMPL's default discrete motion validator over the Python state check, on random segments
    # (many crossing obstacles, some ending off the map) of a random map, as many states checked each time.
    ob = pytest.importorskip("ompl.base")
    from hybridplan.planners.sampling import extent_bounds, segment_validator, square_checker

    rng = np.random.default_rng(5)
    grid = GridMap(rng.random((37, 29)) < 0.15, resolution=0.5, origin=(-3.0, 2.0))
    space = ob.RealVectorStateSpace(2)
    space.setBounds(extent_bounds(grid))
    si = ob.SpaceInformation(space)
    free_at, calls = square_checker(grid, half), [0]

    def valid(s):
        calls[0] += 1
        return free_at(s[0], s[1])

    si.setStateValidityChecker(valid)
    si.setStateValidityCheckingResolution(0.3 / space.getMaximumExtent())
    si.setup()  # OMPL's own discrete validator
    counted = [0]
    ours = segment_validator(ob, si, space, grid, half, counted)
    x0, x1, y0, y1 = grid.extent
    a, b = space.allocState(), space.allocState()
    answers = set()
    for _ in range(600):
        a[0], a[1] = rng.uniform(x0, x1), rng.uniform(y0, y1)
        b[0], b[1] = rng.uniform(x0 - 1, x1 + 1), rng.uniform(y0 - 1, y1 + 1)
        if rng.random() < 0.3:  # short motions too: no interior state, or a few
            b[0], b[1] = a[0] + rng.normal(0, 0.4), a[1] + rng.normal(0, 0.4)
        calls[0] = counted[0] = 0
        expected = si.checkMotion(a, b)
        assert ours.checkMotion(a, b) == expected
        assert counted[0] == calls[0]
        answers.add(expected)
    assert answers == {True, False}


def test_time_leaves_out_the_simplification():
    s = load_scene(data_path("u-trap.yaml"))
    res = plan(s, "rrt", seed=2)
    assert res.info["simplify_ms"] > 0 and res.time_ms >= res.info["solve_ms"]
    assert "simplify_ms" not in plan(s, "rrt", seed=2, simplify=False).info
