"""Grid paths start and end at the exact poses (exact_endpoints), and the segment and redundancy tests they use."""

import numpy as np
import pytest

from hybridplan import Problem, plan
from hybridplan.exceptions import InvalidEndpointError
from hybridplan.paths import count_turns, polyline_length, redundant_turning_points, segment_free
from hybridplan.planners.grid_search import astar, exact_endpoints
from hybridplan.world.grid import GridMap


def _walls(seed=0, shape=(30, 40), share=0.18):
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < share
    return GridMap(occ)


def _free_point(grid, rng):
    while True:
        cell = (int(rng.integers(grid.height)), int(rng.integers(grid.width)))
        if grid.is_free(cell):
            return (cell[1] + rng.random()) * grid.resolution, (cell[0] + rng.random()) * grid.resolution


def _all_segments_free(grid, pts):
    return all(segment_free(grid, a, b) for a, b in zip(pts[:-1], pts[1:]))


@pytest.mark.parametrize("planner", ["astar", "jps", "dstar"])
def test_grid_paths_run_from_the_exact_start_to_the_exact_goal_without_collision(planner):
    grid = _walls(1)
    rng = np.random.default_rng(2)
    done = 0
    while done < 15:
        s, g = _free_point(grid, rng), _free_point(grid, rng)
        res = plan(Problem.from_grid(grid, s, g), planner)
        if not res.reached:
            continue
        done += 1
        assert np.allclose(res.points[0], s) and np.allclose(res.points[-1], g)
        assert res.length == pytest.approx(polyline_length(res.points))
        assert _all_segments_free(grid, res.points)
        assert len(res.points) == len(res.cells)  # no corner cutting: every end run is replaced, none joined
        # no turn is added: the polyline turns at most where the cell path does
        assert res.metrics.turning_points <= count_turns(res.cells)


def test_the_search_length_is_kept_for_the_oracles():
    grid = _walls(3)
    rng = np.random.default_rng(4)
    s, g = _free_point(grid, rng), _free_point(grid, rng)
    pb = Problem.from_grid(grid, s, g)
    res = plan(pb, "astar")
    cell = astar(grid, pb.start_cell, pb.goal_cell)
    assert res.reached == cell.reached
    if res.reached:
        assert res.info["grid_length"] == pytest.approx(cell.length)
        assert (res.cells == cell.cells).all()


def test_at_cell_centres_nothing_changes():
    grid = _walls(5)
    pairs = [((2, 3), (27, 35)), ((10, 1), (12, 38))]
    for sc, gc in pairs:
        if not (grid.is_free(sc) and grid.is_free(gc)):
            continue
        pb = Problem.from_grid(grid, sc, gc, cells=True)
        res = plan(pb, "astar")
        if res.reached:
            assert np.allclose(res.points, grid.cell_to_world(res.cells))
            assert res.length == pytest.approx(res.info["grid_length"])


def test_a_diagonal_past_a_blocked_corner_joins_the_pose_instead():
    occ = np.zeros((4, 4), dtype=bool)
    occ[0, 1] = True                      # beside the first diagonal step (0,0) -> (1,1)
    grid = GridMap(occ)
    cut = astar(grid, (0, 0), (3, 3), corner_cutting=True)
    res = exact_endpoints(cut, grid, (0.9, 0.1), (3.5, 3.5))
    assert np.allclose(res.points[0], (0.9, 0.1)) and np.allclose(res.points[1], (0.5, 0.5))
    assert len(res.points) == len(res.cells) + 1
    assert segment_free(grid, res.points[0], res.points[1])  # the joined piece stays in the start cell
    assert np.allclose(res.points[1:], grid.cell_to_world(res.cells))  # the corner cut itself is A*'s


def test_a_pose_outside_its_cell_is_refused():
    grid = GridMap(np.zeros((3, 3), dtype=bool))
    res = astar(grid, (0, 0), (2, 2))
    with pytest.raises(InvalidEndpointError, match="start"):
        exact_endpoints(res, grid, (1.5, 0.5), (2.5, 2.5))


def test_one_cell_path_is_the_straight_segment():
    grid = GridMap(np.zeros((2, 2), dtype=bool))
    res = exact_endpoints(astar(grid, (0, 0), (0, 0)), grid, (0.1, 0.1), (0.9, 0.9))
    assert res.points.tolist() == [[0.1, 0.1], [0.9, 0.9]] and res.length == pytest.approx(0.8 * np.sqrt(2))


def test_segment_free_agrees_with_dense_sampling():
    grid = _walls(7, (20, 20), 0.25)
    rng = np.random.default_rng(8)
    for _ in range(300):
        a, b = rng.uniform(0, 20, 2), rng.uniform(0, 20, 2)
        t = np.linspace(0, 1, 4001)[:, None]
        sampled_free = not grid.blocked(a + t * (b - a)).any()
        exact = segment_free(grid, a, b)
        if exact:
            assert sampled_free          # exact free -> no sample lands in a blocked cell
        elif sampled_free:               # blocked, yet no sample hit: the segment must graze a blocked square
            t = np.linspace(0, 1, 40001)[:, None]
            p = a + t * (b - a)
            assert any(grid.blocked(p + off).any() for off in ((1e-3, 0), (-1e-3, 0), (0, 1e-3), (0, -1e-3)))


def test_redundant_turning_points_can_fail_and_can_hold():
    open_map = GridMap(np.zeros((10, 10), dtype=bool))
    res = astar(open_map, (0, 0), (3, 9), heuristic="euclidean")
    pts = open_map.cell_to_world(res.cells)
    assert len(redundant_turning_points(pts, open_map)) >= 1  # on an open map every turn can go
    occ = np.zeros((5, 5), dtype=bool)
    occ[1:, 1:4] = True
    walled = GridMap(occ)
    res = astar(walled, (4, 0), (4, 4))  # up, across and down round the block: every turn is forced
    pts = walled.cell_to_world(res.cells)
    assert count_turns(res.cells) >= 2 and len(redundant_turning_points(pts, walled)) == 0
