"""Hybrid A*'s search: the collision walk against dense sampling, the free radius against exact clearance, the time
budget over the whole call, the weighted search against the exact one, the cost of the analytic part, and
drivable paths over random scenes (hypothesis)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybridplan import data_path, load_scene, plan
from hybridplan.planners._hybrid_astar_kernel import segment_free
from hybridplan.planners._reeds_shepp import LEFT, RIGHT, STRAIGHT
from hybridplan.planners.car_paths import CarPath
from hybridplan.planners.hybrid_astar import free_radius, holonomic_distance, hybrid_astar
from hybridplan.planners.problem import Problem
from hybridplan.world.dilation import point_clearance
from hybridplan.world.grid import GridMap
from hybridplan.world.random_scenes import random_scene
from hybridplan.world.vehicle import Vehicle



def _drivable(pb, res, radius):
    """The driven curve, rebuilt from the result's segments, is collision-free at a twentieth of a cell, ends where
    the samples end, and the drivability report finds its curvature within 1 / R."""
    segs = res.info["segments"]
    curve = CarPath((pb.start.x, pb.start.y, res.info["start_heading"]), radius, "reeds-shepp",
                    tuple(t for t, _ in segs), tuple(v for _, v in segs))
    fine = curve.sample(pb.grid.resolution / 20)
    xy = np.column_stack([fine["x"], fine["y"]])
    assert not pb.grid.blocked(xy).any() and not pb.grid.blocked(res.points).any()
    assert np.allclose(xy[-1], res.points[-1], atol=1e-9)
    rep = res.feasibility
    assert rep["feasible"] and not rep["footprint_collides"], rep
    assert rep["max_curvature"] <= (1 + 1e-6) / radius


def _dense(x, y, th, ty, l, radius, n=400):
    """``n + 1`` points along a straight or an arc of signed length ``l`` (the same geometry as the kernel's
    ``advance``, written again in NumPy: the oracle does not lean on the code it checks)."""
    s = l * np.arange(n + 1) / n
    if ty == STRAIGHT:
        return np.column_stack([x + s * np.cos(th), y + s * np.sin(th)])
    a = s / radius if ty == LEFT else -s / radius
    side = 1.0 if ty == LEFT else -1.0
    return np.column_stack([x + side * radius * (np.sin(th + a) - np.sin(th)),
                            y - side * radius * (np.cos(th + a) - np.cos(th))])


def _true_clearance(grid, pts):
    """Exact distance to the nearest obstacle square or the map's edge (the search never leaves the map)."""
    d = point_clearance(grid, pts)
    return np.minimum(d, grid.edge_distance(pts))


def test_the_collision_walk_is_sound_and_no_more_cautious_than_a_step():
    rng = np.random.default_rng(12)
    checked = free_seen = 0
    for trial in range(12):
        occ = rng.random((40, 50)) < 0.08
        grid = GridMap(occ, resolution=0.5)
        clr = free_radius(grid)
        step = grid.resolution / 8
        for _ in range(150):
            x, y = rng.uniform(0, 25), rng.uniform(0, 20)
            if grid.blocked([(x, y)])[0]:
                continue
            th = rng.uniform(-math.pi, math.pi)
            ty = int(rng.choice([LEFT, STRAIGHT, RIGHT]))
            l = rng.uniform(-6, 6)
            radius = rng.uniform(0.5, 4)
            ok = segment_free(occ, clr, x, y, th, ty, l, radius, step, grid.resolution, 0.0, 0.0, False)
            pts = _dense(x, y, th, ty, l, radius)
            checked += 1
            if ok:   # sound: every point of the curve is on the map and in a free cell
                free_seen += 1
                assert not grid.blocked(pts).any(), (trial, x, y, th, ty, l, radius)
            else:    # not over-cautious: a curve it refuses comes within a step of an obstacle or the edge
                assert _true_clearance(grid, pts).min() <= step, (trial, x, y, th, ty, l, radius)
    assert checked > 1000 and 0.2 < free_seen / checked < 0.95   # both outcomes were exercised


def test_the_free_radius_is_a_lower_bound_of_the_clearance_of_every_point_of_its_cell():
    rng = np.random.default_rng(3)
    occ = rng.random((30, 35)) < 0.1
    grid = GridMap(occ, resolution=0.4)
    clr = free_radius(grid)
    cells = np.argwhere(~occ)
    pts = grid.cell_to_world(cells) + rng.uniform(-0.2, 0.2, (len(cells), 2))
    true = _true_clearance(grid, pts)
    assert (clr[cells[:, 0], cells[:, 1]] <= true + 1e-12).all()
    assert (clr[occ] == 0).all()
    # and it is not vacuous: within two cell diagonals of the exact value
    assert (true - clr[cells[:, 0], cells[:, 1]] <= 2 * math.sqrt(2) * grid.resolution + 1e-9).all()
    assert free_radius(grid) is clr       # cached


def test_the_time_budget_covers_the_heuristic_of_a_new_goal():
    grid = GridMap(np.zeros((1400, 1400), dtype=bool), resolution=0.1)
    a, b = (5.0, 5.0, 0.0), (135.0, 135.0, 0.0)
    hybrid_astar(GridMap(np.zeros((5, 5), dtype=bool)), (1, 1, 0), (4, 4, 0), 1.0)   # kernels loaded first
    t = time.perf_counter()
    res = hybrid_astar(grid, a, b, 2.0, heading_bins=16, time_budget=0.01)
    wall = time.perf_counter() - t
    assert not res.reached and res.outcome == "timeout" and res.expanded == 0
    # the 2-million-cell Dijkstra search was cut short (had it finished, it would be cached) ...
    assert holonomic_distance(grid, grid.world_to_cell(b[:2]), deadline=-1.0) is None
    assert wall < 2.0 and res.time_ms < 2000            # ... well before it could have (a loose bound: CI is busy)
    done = hybrid_astar(grid, a, b, 2.0, heading_bins=16, time_budget=60)
    assert done.reached


def _scene_problem(seed, reverse, radius=2.0):
    scene = random_scene(seed)
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": radius, "reverse": reverse},
                                   radius=scene.robot_radius)
    return pb.with_endpoints((*pb.start.xy, 0.0), (*pb.goal.xy, math.pi))


def test_the_weighted_search_expands_less_and_stays_near_the_exact_search():
    ratios, exp_w, exp_1 = [], 0, 0
    for seed in range(8):
        pb = _scene_problem(seed, reverse=seed % 2 == 0)
        exact = plan(pb, "hybrid-astar", heuristic_weight=1.0, heading_bins=36, time_budget=30)
        fast = plan(pb, "hybrid-astar", heading_bins=36, time_budget=30)   # the default weight, 1.05
        assert exact.reached == fast.reached
        if exact.reached:
            ratios.append(fast.info["cost"] / exact.info["cost"])
            exp_w, exp_1 = exp_w + fast.expanded, exp_1 + exact.expanded
    assert len(ratios) >= 6
    assert exp_w < 0.8 * exp_1
    assert np.median(ratios) <= 1.05 and max(ratios) <= 1.15


def _cost_from_segments(res):
    """The search's cost rule applied to the returned segments: length, times the reverse penalty backwards and
    the arc penalty on arcs, plus (change_penalty - 1) primitive lengths per change of direction."""
    info = res.info
    cost, last = 0.0, 0.0
    for ty, v in info["segments"]:
        if abs(v) < 1e-12:
            continue
        d = 1.0 if v > 0 else -1.0
        cost += abs(v) * (info["reverse_penalty"] if d < 0 else 1.0) * (
            info["non_straight_penalty"] if ty != "S" else 1.0)
        if last != 0.0 and d != last:
            cost += (info["change_penalty"] - 1.0) * info["primitive_length"]
        last = d
    return cost


@pytest.mark.parametrize("seed", range(6))
def test_the_analytic_part_pays_the_same_penalties_and_keeps_the_same_clearance(seed):
    pb = _scene_problem(seed, reverse=True)
    res = plan(pb, "hybrid-astar", reverse_penalty=3.0, change_penalty=2.5, non_straight_penalty=1.3,
               heading_bins=36)
    assert res.reached and res.info["analytic"]
    assert res.info["cost"] == pytest.approx(_cost_from_segments(res), rel=1e-9)
    # every sample, the analytic part's included, lies in free cells of the planning grid
    assert not pb.grid.blocked(res.points).any()
    assert res.metrics.min_clearance >= pb.robot_radius - 1e-9


def test_the_reverse_penalty_steers_the_analytic_shot():
    grid = GridMap(np.zeros((30, 40), dtype=bool))
    a, b = (25.0, 15.0, 0.0), (17.0, 15.0, 0.0)
    cheap = hybrid_astar(grid, a, b, 2.0, reverse_penalty=1.0, change_penalty=1.0)
    dear = hybrid_astar(grid, a, b, 2.0, reverse_penalty=20.0, change_penalty=1.0)
    assert cheap.info["word"] == "S-" and cheap.info["reverse_length"] == pytest.approx(8.0)
    # at twenty times the price, backing 8 m costs 160: the shot drives forward round a loop instead
    assert dear.info["analytic"] and dear.info["reverse_length"] < 8.0 and dear.info["cost"] < 160.0
    assert dear.info["cost"] == pytest.approx(_cost_from_segments(dear), rel=1e-9)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), reverse=st.booleans(), radius=st.floats(1.0, 4.0),
       goal_heading=st.one_of(st.none(), st.floats(-math.pi, math.pi)))
def test_returned_paths_are_always_drivable(seed, reverse, radius, goal_heading):
    scene = random_scene(seed)
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": radius, "reverse": reverse},
                                   radius=scene.robot_radius)
    goal = pb.goal.xy if goal_heading is None else (*pb.goal.xy, goal_heading)
    pb = pb.with_endpoints((*pb.start.xy, 0.0), goal)
    res = plan(pb, "hybrid-astar", heading_bins=36, time_budget=5.0)
    if not res.reached:
        assert res.outcome in ("no_path", "timeout") and not len(res.points)
        return
    _drivable(pb, res, radius)
    if not reverse:
        assert res.feasibility["cusps"] == 0 and (res.arrays["direction"] == 1).all()


def test_the_pythonrobotics_world_is_solved_drivably():
    scene = load_scene(data_path("pythonrobotics-60m.yaml"))
    pb = Problem.from_scene(scene)
    res = plan(pb, "hybrid-astar")
    assert res.reached and res.info["goal_error_m"] < 1e-9
    assert abs(math.remainder(res.arrays["heading"][-1] + math.pi / 2, 2 * math.pi)) < 1e-9
    # the S through both wall gaps is at least the 2-D shortest path long
    d2 = holonomic_distance(pb.grid, pb.goal_cell)
    assert res.length >= d2[pb.start_cell] / 1.0275 - 0.3
    rep = res.feasibility
    assert rep["feasible"] and not rep["footprint_collides"], rep    # the 4.3 m x 2 m body, on the raw map


def test_a_kept_shot_is_never_worse_than_the_first_free_one():
    """The search runs the same way up to its first free shot, and then only replaces it by cheaper ones: in rooms
    with doors, where a first shot through a door is often the long way round, they are cheaper."""
    from hybridplan.world.dilation import dilate
    from hybridplan.world.grid import random_free_pairs
    from hybridplan.world.map_families import room_map

    compared = better = 0
    for seed in range(2):
        grid = dilate(room_map((80, 80), room=20, door=6, seed=seed), 1.0)
        for s, t in random_free_pairs(grid, 12, seed=seed):
            a, b = (*grid.cell_to_world(tuple(s)), 0.0), grid.cell_to_world(tuple(t))
            first = hybrid_astar(grid, a, b, 2.0, shot_tolerance=1e6)
            kept = hybrid_astar(grid, a, b, 2.0)
            assert first.reached == kept.reached
            if first.reached and first.info["analytic"]:
                compared += 1
                assert kept.info["cost"] <= first.info["cost"] + 1e-9
                better += kept.info["cost"] < 0.97 * first.info["cost"]
    assert compared >= 15 and better >= 3


@pytest.mark.parametrize("reverse", [True, False])
def test_a_free_goal_heading_is_reached_by_the_shortest_path_to_the_point(reverse):
    """On an empty map, a goal more than 4 R away at any heading: the first shot from the start is as short as the
    best of 720 goal headings by OMPL's distance (the oracle)."""
    from oracles import ompl_car_distance

    grid = GridMap(np.zeros((60, 60), dtype=bool))
    rng = np.random.default_rng(8 + reverse)
    R = 2.0
    n = 0
    while n < 6:
        a = (*rng.uniform(10, 50, 2), rng.uniform(-math.pi, math.pi))
        b = tuple(rng.uniform(10, 50, 2))
        if math.dist(a[:2], b) < 4 * R:
            continue
        n += 1
        res = hybrid_astar(grid, a, b, R, reverse=reverse, reverse_penalty=1.0, change_penalty=1.0)
        assert res.reached and res.info["analytic"] and res.expanded == 1
        best = min(ompl_car_distance(reverse, R, a, (*b, t)) for t in np.linspace(-math.pi, math.pi, 720,
                                                                                  endpoint=False))
        assert res.length <= best + 1e-6
        assert res.length >= best - 2 * R * math.pi / 720 - 1e-6   # the oracle's heading grid is 0.5 deg
