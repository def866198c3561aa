"""Hybrid A*'s search: the footprint walk along curves against brute force, the collision memo against exact checks,
the time budget, the weighted search and its shortcuts against the exact search, the cost accounting, the clearance
cost, and paths whose body is free over random scenes, discs and rectangles (hypothesis)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oracles import outline_collides
from hybridplan import plan
from hybridplan.planners._car_check_kernel import ALL_FREE, ALL_HIT, pose_ok, scratch, segment_walk
from hybridplan.planners._reeds_shepp import LEFT, RIGHT, STRAIGHT
from hybridplan.planners.hybrid_astar import collision_memo, holonomic_distance, hybrid_astar
from hybridplan.planners.problem import Problem
from hybridplan.world.car_scenes import random_car, yard
from hybridplan.world.collision import CollisionModel, Footprint, curve_margin
from hybridplan.world.grid import GridMap
from hybridplan.world.random_scenes import random_scene
from hybridplan.world.scene import scene_from_dict
from hybridplan.world.vehicle import Vehicle

from test_hybrid_astar import check_body_free


def _dense(x, y, th, ty, seg_len, radius, n=200):
    """``n + 1`` poses along a straight or an arc of signed length ``seg_len`` (the same geometry as the kernel's
    ``advance``, written again in NumPy: the oracle does not lean on the code it checks)."""
    s = seg_len * np.arange(n + 1) / n
    if ty == STRAIGHT:
        return np.column_stack([x + s * np.cos(th), y + s * np.sin(th), np.full(n + 1, th)])
    side = 1.0 if ty == LEFT else -1.0
    h = th + side * s / radius
    return np.column_stack([x + side * radius * (np.sin(h) - np.sin(th)), y - side * radius * (np.cos(h) - np.cos(th)),
                            h])


def test_the_footprint_walk_is_sound_and_no_more_cautious_than_its_margin():
    """A curve the walk passes: the body probed by brute force along it touches nothing.  A curve it refuses: the
    bare body somewhere along it keeps less than the margin (plus a probe's step) from an obstacle."""
    rng = np.random.default_rng(12)
    checked = free_seen = 0
    car = Footprint.rectangle(1.6, 0.8, 0.3)
    for _ in range(8):
        occ = rng.random((40, 50)) < 0.02
        grid = GridMap(occ, resolution=0.25)
        ds, radius = 0.1, 2.0
        margin = curve_margin(ds, car, radius, ds)
        model = CollisionModel(grid, car, margin)
        bare = CollisionModel(grid, car)
        cm = model.kernel_args()
        memo = collision_memo(model)
        field = np.zeros(grid.shape)
        field.setflags(write=False)
        field = (field, np.zeros((1, 2)))
        wx, wy = scratch(cm)
        for _ in range(80):
            x, y, th = rng.uniform(1, 11.5), rng.uniform(1, 9), rng.uniform(-math.pi, math.pi)
            if not model.free([(x, y, th)])[0]:
                continue
            ty = int(rng.choice([LEFT, STRAIGHT, RIGHT]))
            seg_len = rng.uniform(-3, 3)
            ok, _ = segment_walk(cm, cm, memo, field, wx, wy, x, y, th, ty, seg_len, radius, ds, False, False, False)
            poses = _dense(x, y, th, ty, seg_len, radius)
            checked += 1
            if ok:
                free_seen += 1
                assert not any(outline_collides(grid, car, p, grid.resolution / 10) for p in poses[::4])
            else:
                # the walk's pose lies between two probes: the body moves (1 + reach / R) times a probe's step
                assert bare.clearance(poses).min() <= margin + abs(seg_len) / 200 * (1 + 1.37 / radius) + 1e-6
    assert checked > 200 and 0.2 < free_seen / checked < 0.95   # both outcomes were exercised


def test_the_memo_answers_only_what_the_exact_check_would():
    """Every (cell, bin) the memo calls all-free (all-colliding) holds only free (colliding) poses: checked at random
    poses inside the cell, at headings within the bin."""
    rng = np.random.default_rng(4)
    occ = rng.random((60, 60)) < 0.004
    grid = GridMap(occ, resolution=0.2)
    model = CollisionModel(grid, Footprint.rectangle(3.0, 1.5, 0.6), 0.02)
    memo = collision_memo(model)
    table, bins = memo[0], memo[1]
    cm = model.kernel_args()
    wx, wy = scratch(cm)
    poses = np.column_stack([rng.uniform(0, 12, 4000), rng.uniform(0, 12, 4000), rng.uniform(-4, 4, 4000)])
    for p in poses:
        pose_ok(cm, memo, wx, wy, *p)
    assert (table == ALL_FREE).sum() > 100 and (table == ALL_HIT).sum() > 10
    w = 2 * math.pi / bins
    for state, want in ((ALL_FREE, True), (ALL_HIT, False)):
        ks = np.flatnonzero(table == state)
        ks = ks[rng.permutation(len(ks))[:150]]
        b, cell = ks % bins, ks // bins
        r, c = cell // grid.width, cell % grid.width
        for _ in range(4):
            x = (c + rng.uniform(0, 1, len(ks))) * grid.resolution
            y = (r + rng.uniform(0, 1, len(ks))) * grid.resolution
            th = (b + rng.uniform(-0.5, 0.5, len(ks))) * w
            assert (model.free(np.column_stack([x, y, th])) == want).all()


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


def test_the_weighted_search_expands_less_and_its_shortcut_path_stays_near_the_exact_one():
    ratios, exp_w, exp_1 = [], 0, 0
    for seed in range(8):
        pb = _scene_problem(seed, reverse=seed % 2 == 0)
        exact = plan(pb, "hybrid-astar", heuristic_weight=1.0, time_budget=30)
        fast = plan(pb, "hybrid-astar", time_budget=30)   # the default weight, 1.5, then shortcuts
        assert exact.reached == fast.reached
        if exact.reached:
            ratios.append(fast.info["cost"] / exact.info["cost"])
            exp_w, exp_1 = exp_w + fast.expanded, exp_1 + exact.expanded
            assert fast.info["cost_found"] <= 1.5 * exact.info["cost_found"] * 1.1 + 1e-9   # w, and the shot's 1.1
    assert len(ratios) >= 6
    assert exp_w < 0.5 * exp_1
    assert np.median(ratios) <= 1.05 and max(ratios) <= 1.25


def _cost_from_segments(res):
    """The search's cost rule applied to the returned segments (no clearance cost): length, times the reverse
    penalty backwards and the arc penalty on arcs, plus (change_penalty - 1) primitive lengths per cusp."""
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
def test_the_shot_and_the_shortcuts_pay_the_same_penalties(seed):
    """The reported cost of the returned path, shortcuts and shot included, is the search's cost rule applied to its
    segments; the shortcuts only ever lower it."""
    pb = _scene_problem(seed, reverse=True)
    res = plan(pb, "hybrid-astar", reverse_penalty=3.0, change_penalty=2.5, non_straight_penalty=1.3,
               cost_penalty=0.0)
    assert res.reached and res.info["analytic"]
    assert res.info["cost"] == pytest.approx(_cost_from_segments(res), rel=1e-9)
    assert res.info["cost"] <= res.info["cost_found"] + 1e-9
    assert res.feasibility["feasible"] and res.metrics.min_clearance >= pb.robot_radius - 1e-9


def test_the_reverse_penalty_steers_the_analytic_shot():
    grid = GridMap(np.zeros((30, 40), dtype=bool))
    a, b = (25.0, 15.0, 0.0), (17.0, 15.0, 0.0)
    cheap = hybrid_astar(grid, a, b, 2.0, reverse_penalty=1.0, change_penalty=1.0)
    dear = hybrid_astar(grid, a, b, 2.0, reverse_penalty=20.0, change_penalty=1.0)
    assert cheap.info["word"] == "S-" and cheap.info["reverse_length"] == pytest.approx(8.0)
    # at twenty times the price, backing 8 m costs 160: the shot drives forward round a loop instead
    assert dear.info["analytic"] and dear.info["reverse_length"] < 8.0 and dear.info["cost"] < 160.0
    assert dear.info["cost"] == pytest.approx(_cost_from_segments(dear), rel=1e-9)


def _random_car_problem(seed, rect, reverse):
    car = random_car(seed, reverse=reverse, scale=0.6)
    if not rect:
        car = {k: car[k] for k in ("model", "wheelbase", "max_steer_deg", "reverse")}
    radius = None if rect else float(np.random.default_rng(seed).uniform(0.3, 1.2))
    return Problem.from_scene(scene_from_dict(yard(seed, car=car, robot_radius=radius, obstacles=8,
                                                   resolution=0.2)))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), rect=st.booleans(), reverse=st.booleans())
def test_returned_paths_keep_the_body_free_and_are_drivable(seed, rect, reverse):
    """Random yards, random cars (rectangles about the rear axle, or discs), forward only or reversing: whatever is
    returned, the drivability report calls feasible and the independent probe finds the body clear along the exact
    curve; a car that may not reverse never does."""
    try:
        pb = _random_car_problem(seed, rect, reverse)
    except Exception:  # a yard the car fits nowhere twice
        return
    res = plan(pb, "hybrid-astar", time_budget=5.0)
    if not res.reached:
        assert res.outcome in ("no_path", "timeout") and not len(res.points)
        return
    rep = res.feasibility
    assert rep["feasible"] and rep["footprint_collides"] is False, rep
    check_body_free(pb.collision_grid, pb.footprint, res, pb.start.as_tuple(), pb.vehicle.min_turning_radius)
    if not reverse:
        assert rep["cusps"] == 0 and (res.arrays["direction"] == 1).all()


def _clearance_profile(pb, res):
    """The body's clearance along a path, away from its two ends (a car length each, where the poses are given):
    its 10th percentile, capped at 3 m."""
    poses = np.column_stack([res.points, res.arrays["heading"]])
    s, length = res.arrays["s"], pb.footprint.length
    inner = poses[(s > length) & (s < s[-1] - length)]
    return float(np.percentile(pb.collision().clearance(inner, cap=3.0), 10)) if len(inner) else math.nan


def test_the_clearance_cost_keeps_paths_off_obstacles_where_there_is_room():
    """Over random yards, paired: the body's clearance along the path (its 10th percentile away from the given
    poses) with the default cost against none, on the same queries; it keeps more on most, by a median of more
    than 0.1 m, and never fails a query the plain search solves."""
    gains = []
    for seed in range(12):
        pb = _random_car_problem(seed, rect=True, reverse=True)
        plain = plan(pb, "hybrid-astar", cost_penalty=0.0)
        costed = plan(pb, "hybrid-astar")
        if not plain.reached:
            continue
        assert costed.reached and costed.feasibility["feasible"]
        a, b = _clearance_profile(pb, plain), _clearance_profile(pb, costed)
        if not math.isnan(a + b):
            gains.append(b - a)
    gains = np.array(gains)
    assert len(gains) >= 8 and (gains > 1e-6).sum() >= 0.6 * len(gains) and np.median(gains) > 0.1


def test_a_gap_barely_wider_than_the_car_is_still_taken_with_the_clearance_cost():
    occ = np.zeros((100, 200), dtype=bool)   # 20 m x 10 m at 0.1 m
    occ[:, 95:105] = True                    # a wall across at x = 9.5 .. 10.5 m ...
    occ[45:70, 95:105] = False               # ... with a 2.5 m gap
    grid = GridMap(occ, resolution=0.1, border="wall")
    car = Footprint.rectangle(3.0, 1.8, 0.6)  # 0.35 m each side in the gap
    res = hybrid_astar(grid, (3.0, 5.75, 0.0), (17.0, 5.75, 0.0), 4.0, footprint=car)
    assert res.reached
    body = CollisionModel(grid, car)
    assert body.first_collision(np.column_stack([res.points, res.arrays["heading"]])) == -1
    mid = np.abs(res.points[:, 0] - 10.0) < 0.4
    assert np.abs(res.points[mid, 1] - 5.75).max() < 0.1   # through the middle of the gap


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
            plain = {"shortcuts": False, "cost_penalty": 0.0, "heuristic_weight": 1.0}
            first = hybrid_astar(grid, a, b, 2.0, shot_tolerance=1e6, **plain)
            kept = hybrid_astar(grid, a, b, 2.0, **plain)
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
