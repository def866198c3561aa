"""D* Lite: after any edit its path is as long as a fresh A* on the edited map."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybridplan import data_path, load_scene
from hybridplan.planners.dstar import DStarLite
from hybridplan.repro.scenarios import replan_with_obstacle_ahead
from hybridplan.world.grid import GridMap
from hybridplan import plan
from hybridplan.planners.grid_search import astar


def check_same_as_astar(d: DStarLite, res):
    fresh = astar(GridMap(d.blocked), d.start, d.goal)
    assert res.reached == fresh.reached
    if fresh.reached:
        assert res.length == pytest.approx(fresh.length, rel=1e-9)
        cells = res.cells
        assert tuple(cells[0]) == d.start and tuple(cells[-1]) == d.goal
        assert not d.blocked[cells[:, 0], cells[:, 1]].any()
        steps = np.abs(np.diff(cells, axis=0))
        assert (steps.max(axis=1) == 1).all()
        for (r, c), (dr, dc) in zip(cells[:-1], np.diff(cells, axis=0)):
            if dr and dc:
                assert not d.blocked[r + dr, c] and not d.blocked[r, c + dc]


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), h=st.integers(3, 18), w=st.integers(3, 18), density=st.floats(0, 0.35),
       rounds=st.integers(1, 4), move=st.booleans())
def test_replanning_after_edits_matches_a_fresh_astar(seed, h, w, density, rounds, move):
    rng = np.random.default_rng(seed)
    occ = rng.random((h, w)) < density
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    s, g = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, replace=False))
    d = DStarLite(GridMap(occ), s, g)
    res = d.plan()
    check_same_as_astar(d, res)
    for _ in range(rounds):
        if move and res.reached and len(res.cells) > 2:
            d.move_to(tuple(res.cells[len(res.cells) // 2]))  # the robot drives half way first
        # obstacles appear, preferably on the current path, and some old ones vanish
        cand = [tuple(c) for c in (res.cells[1:-1] if res.reached else [])] + [tuple(c) for c in np.argwhere(~d.blocked)]
        cand = [c for c in cand if c not in (d.start, d.goal)]
        if cand:
            pick = [cand[i] for i in rng.choice(len(cand), min(3, len(cand)), replace=False)]
            d.set_blocked(pick)
        gone = np.argwhere(d.blocked)
        if len(gone) and rng.random() < 0.5:
            d.set_blocked([tuple(gone[rng.integers(len(gone))])], blocked=False)
        res = d.plan()
        check_same_as_astar(d, res)


def test_incremental_replanning_expands_less_than_planning_from_scratch():
    s = load_scene(data_path("patrol-100x50.yaml"))
    grid = s.planning_grid()
    a, b = s.endpoint_cells(grid)
    d = DStarLite(grid, a, b)
    first = d.plan()
    # the robot drives a quarter of the way; then an obstacle appears a few cells ahead of it
    k = len(first.cells) // 4
    d.move_to(tuple(first.cells[k]))
    d.set_blocked([tuple(first.cells[k + 3])])
    again = d.plan()
    fresh = astar(GridMap(d.blocked), d.start, d.goal, heuristic="zero")
    assert again.reached and again.length == pytest.approx(fresh.length, rel=1e-9)
    assert again.info["expanded_this_plan"] < first.info["expanded_this_plan"] / 2


def test_walled_off_goal_is_no_path_and_edits_are_checked():
    occ = np.zeros((5, 5), dtype=bool)
    d = DStarLite(GridMap(occ), (2, 0), (2, 4))
    assert d.plan().reached
    res = d.set_blocked([(r, 3) for r in range(5)]).plan()
    assert not res.reached and res.outcome == "no_path" and math.isnan(res.length)
    assert d.set_blocked([(0, 3)], blocked=False).plan().reached
    with pytest.raises(ValueError, match="goal"):
        d.set_blocked([(2, 4)])
    with pytest.raises(ValueError, match="off the map"):
        d.set_blocked([(9, 9)])


def test_dstar_planner_on_a_scene_equals_astar():
    s = load_scene(data_path("u-trap.yaml"))
    # the searches' cell-to-cell optimum: two equally short cell paths may end their runs differently at the poses
    d, a = plan(s, "dstar"), plan(s, "astar")
    assert d.info["grid_length"] == pytest.approx(a.info["grid_length"], rel=1e-9)


@pytest.mark.parametrize("at, ahead, half", [(0.0, 1, 0), (0.3, 2, 1), (0.5, 3, 1), (0.8, 5, 2)])
def test_obstacle_ahead_replans_to_the_fresh_astar_length(at, ahead, half):
    s = load_scene(data_path("patrol-100x50.yaml"))
    grid = s.planning_grid()
    a, b = s.endpoint_cells(grid)
    out = replan_with_obstacle_ahead(grid, a, b, at=at, ahead=ahead, half_width=half)
    first, rep, robot = out["first"], out["replanned"], out["robot"]
    # the robot stands on the first path, having driven its first part
    assert tuple(first.cells[len(out["driven"]) - 1]) == robot and tuple(out["driven"][0]) == a
    # the new obstacle covers the path cell `ahead` moves further on, within the square, on free cells only
    centre = first.cells[len(out["driven"]) - 1 + ahead]
    assert tuple(centre) in out["blocked"] or tuple(centre) == b
    assert all(max(abs(r - centre[0]), abs(c - centre[1])) <= half for r, c in out["blocked"])
    assert not grid.occupancy[tuple(np.array(out["blocked"]).T)].any()
    assert out["edited"].occupancy.sum() == grid.occupancy.sum() + len(out["blocked"])
    fresh = astar(out["edited"], robot, b)
    assert rep.reached and rep.length == pytest.approx(fresh.length, rel=1e-9)
    assert not out["edited"].occupancy[rep.cells[:, 0], rep.cells[:, 1]].any()
    ex = out["executed"]
    assert np.allclose(ex[0], grid.cell_to_world(a)) and np.allclose(ex[-1], grid.cell_to_world(b))
    assert len(ex) == len(out["driven"]) + len(rep.cells) - 1


def test_obstacle_ahead_checks_its_arguments():
    occ = np.zeros((5, 9), dtype=bool)
    for kw in ({"at": 1.0}, {"at": -0.1}, {"ahead": 0}, {"half_width": -1}, {"ahead": 1.5}):
        with pytest.raises(ValueError):
            replan_with_obstacle_ahead(occ, (2, 0), (2, 8), **kw)
    occ[:, 4] = True
    with pytest.raises(ValueError, match="no path"):
        replan_with_obstacle_ahead(occ, (2, 0), (2, 8))


def test_the_open_list_grows_and_the_search_resumes():
    # an open 150 x 150 map keeps thousands of vertices open at once: the heap starts at 1,024 entries, so
    # the compiled search stops with FULL, the heap is doubled and the search goes on where it stopped
    occ = np.zeros((150, 150), dtype=bool)
    occ[20:130, 75] = True
    d = DStarLite(occ, (75, 0), (75, 149))
    res = d.plan()
    assert len(d._q[2]) > 1024
    assert res.reached and res.length == pytest.approx(astar(occ, (75, 0), (75, 149)).length, abs=1e-9)
    d.set_blocked([(r, 74) for r in range(10, 20)])
    assert d.plan().length == pytest.approx(astar(d.blocked, d.start, (75, 149)).length, abs=1e-9)
