"""The drivability report, checked against shapes whose answer is known: arcs, corners, S-curves, Reeds-Shepp paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridplan import GridMap, data_path
from hybridplan.driving import feasibility
from hybridplan.exceptions import ParameterError, SceneError
from hybridplan.smoothing import fit_curve
from hybridplan.world.vehicle import Vehicle

CAR = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 2.0})
RS_CAR = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 2.0, "reverse": True})
DIFF = Vehicle.from_dict({"model": "diff-drive"}, radius=0.5)


def arc(radius, sweep, n=200, start=(0.0, 0.0), heading=0.0, left=True):
    """Points on a circular arc leaving ``start`` along ``heading``, and their headings."""
    s = 1.0 if left else -1.0
    t = np.linspace(0.0, sweep, n)
    cx, cy = start[0] - s * radius * math.sin(heading), start[1] + s * radius * math.cos(heading)
    h = heading + s * t
    return np.column_stack([cx + s * radius * np.sin(h), cy - s * radius * np.cos(h)]), h


@settings(max_examples=40, deadline=None)
@given(radius=st.floats(0.5, 20.0), sweep=st.floats(0.3, 3.0), heading=st.floats(-math.pi, math.pi))
def test_an_arc_has_its_radius_and_is_drivable_exactly_when_the_car_turns_that_tightly(radius, sweep, heading):
    pts, h = arc(radius, sweep, heading=heading)
    r = feasibility(pts, CAR, kind="samples", headings=h)
    assert r["max_curvature"] == pytest.approx(1 / radius, rel=1e-6)
    assert r["feasible"] == (radius >= 2.0 * (1 - 1e-3))
    assert r["violations"] == (0 if radius >= 2.0 * (1 - 1e-3) else len(pts) - 1)   # every step of the arc
    no_headings = feasibility(pts, CAR, kind="samples")                                # the circle through three
    assert no_headings["max_curvature"] == pytest.approx(1 / radius, rel=1e-6)
    assert no_headings["violations"] == (0 if radius >= 2.0 * (1 - 1e-3) else len(pts) - 2)
    assert r["cusps"] == 0 and r["turns_in_place"] == 0 and r["reverse_m"] == 0


def test_a_polyline_corner_has_infinite_curvature_at_the_corner():
    r = feasibility([(0, 0), (4, 0), (4, 3), (8, 3)], CAR)
    assert r["max_curvature"] == math.inf and r["violations"] == 2 and r["first_violation"] == [4.0, 0.0]
    assert not r["feasible"]
    straight = feasibility([(0, 0), (4, 0), (9, 0)], CAR)
    assert straight["feasible"] and straight["max_curvature"] == 0.0
    assert feasibility([(0, 0), (4, 0), (4, 3)], DIFF)["feasible"]       # a robot that turns in place has no limit


def test_an_s_curve_turns_both_ways_without_a_cusp():
    a, ha = arc(3.0, math.pi / 2)
    b, hb = arc(3.0, math.pi / 2, start=tuple(a[-1]), heading=ha[-1], left=False)
    pts, h = np.vstack([a, b[1:]]), np.r_[ha, hb[1:]]
    r = feasibility(pts, CAR, kind="samples", headings=h)
    assert r["feasible"] and r["cusps"] == 0 and r["max_curvature"] == pytest.approx(1 / 3, rel=1e-3)
    tight = feasibility(pts * 0.5, CAR, kind="samples")   # the same S at half the size: radius 1.5 m < 2 m
    assert not tight["feasible"] and tight["violations"] > 0


def reeds_shepp_samples(radius, a, b, n=400):
    ob = pytest.importorskip("ompl.base")
    space = ob.ReedsSheppStateSpace(radius)
    s, g, out = space.allocState(), space.allocState(), space.allocState()
    for st_, (x, y, yaw) in ((s, a), (g, b)):
        st_.setX(x), st_.setY(y), st_.setYaw(yaw)
    pts = []
    for t in np.linspace(0, 1, n):
        space.interpolate(s, g, float(t), out)
        pts.append((out.getX(), out.getY(), out.getYaw()))
    return np.array(pts), space.distance(s, g)


def test_a_reeds_shepp_path_is_feasible_for_a_car_that_may_reverse_and_not_for_one_that_may_not():
    pts, dist = reeds_shepp_samples(2.0, (0.0, 0.0, 0.0), (0.5, 1.0, 0.0))   # sideways: needs backing up
    r = feasibility(pts, RS_CAR, kind="samples")
    assert r["feasible"] and r["cusps"] >= 1 and r["reverse_m"] > 0
    assert r["max_curvature"] <= 0.5 * (1 + 1e-3)
    forward_only = feasibility(pts, CAR, kind="samples")
    assert not forward_only["feasible"] and forward_only["cusps"] == r["cusps"]
    # the path's length is OMPL's Reeds-Shepp distance, so the samples trace it
    assert np.hypot(*np.diff(pts[:, :2], axis=0).T).sum() == pytest.approx(dist, rel=1e-2)  # chords: a bit short


def test_turning_in_place_is_allowed_for_a_differential_drive_only():
    pts = np.array([[0, 0], [1, 0], [1, 0], [1, 1]], dtype=float)
    h = np.array([0.0, 0.0, math.pi / 2, math.pi / 2])
    car, diff = feasibility(pts, CAR, headings=h), feasibility(pts, DIFF, headings=h)
    assert car["turns_in_place"] == diff["turns_in_place"] == 1
    assert diff["feasible"] and not car["feasible"]


def test_backing_up_is_reverse_motion():
    pts = np.array([[0, 0], [1, 0], [2, 0]], dtype=float)
    r = feasibility(pts, CAR, headings=[math.pi, math.pi, math.pi])   # facing west, moving east
    assert r["reverse_m"] == pytest.approx(2.0) and r["cusps"] == 0 and not r["feasible"]
    assert feasibility(pts, RS_CAR, headings=[math.pi] * 3)["feasible"]


def test_the_footprint_disc_and_rectangle_against_the_obstacles():
    occ = np.zeros((20, 40), dtype=bool)
    occ[12:, :] = True                                   # a wall from y = 12 m up
    grid = GridMap(occ)
    from hybridplan.world.dilation import point_clearance

    def clearance(p):
        return point_clearance(grid, p)

    path = [(4.0, 10.5), (36.0, 10.5)]                   # 1.5 m below the wall (a 4 m car stays on the map)
    disc = Vehicle.from_dict({"model": "diff-drive"}, radius=1.0)
    fat = Vehicle.from_dict({"model": "diff-drive"}, radius=2.0)
    ok = feasibility(path, disc, collision_grid=grid)
    assert not ok["footprint_collides"] and ok["footprint_clearance"] == pytest.approx(0.5)
    r = feasibility(path, fat, collision_grid=grid, clearance_fn=clearance)
    assert r["footprint_collides"] and r["first_collision"] == [4.0, 10.5] and r["min_clearance"] == pytest.approx(1.5)
    assert r["footprint_clearance"] == 0.0
    narrow = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 3, "length": 4, "width": 2})
    wide = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 3, "length": 4, "width": 3.4})
    assert feasibility(path, narrow, collision_grid=grid)["footprint_clearance"] == pytest.approx(0.5)
    assert feasibility(path, wide, collision_grid=grid)["footprint_collides"]
    # heading the car north along the path makes its length stick out across the wall
    assert feasibility(path, narrow, collision_grid=grid, headings=[math.pi / 2] * 2)["footprint_collides"]
    # without the obstacles' cells the footprint is not checked: a clearance function alone gives the path's
    unknown = feasibility(path, fat, clearance_fn=clearance)
    assert unknown["footprint_collides"] is None and unknown["feasible"] and unknown["min_clearance"] == 1.5
    assert feasibility(path, disc)["footprint_collides"] is None


def test_the_reports_footprint_verdict_is_the_brute_force_one_along_the_path():
    """Against probing the body point by point at every pose the report checks: free means no probe touches an
    obstacle; the first collision it names is the first pose where a probe of the body (grown by a tenth of a cell,
    the probe's own spacing) does, and no probe of the body itself touches one before."""
    from oracles import brute_force_collides

    from hybridplan.world.collision import dense_poses

    rng = np.random.default_rng(21)
    car = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 3.0, "length": 3.0, "width": 1.6,
                             "rear_overhang": 0.5}, radius=1.8)
    fp = car.footprint
    seen = set()
    for _ in range(12):
        occ = rng.random((40, 60)) < 0.01
        grid = GridMap(occ, resolution=0.5)
        t = np.linspace(0, 1, 60)
        a, b = rng.uniform([2, 2], [28, 18], (2, 2))
        pts = a + np.outer(t, b - a) + np.outer(np.sin(np.pi * t), rng.normal(0, 3, 2))
        heading = np.r_[np.arctan2(*np.diff(pts, axis=0)[:, ::-1].T), 0.0]
        heading[-1] = heading[-2]
        rep = feasibility(pts, car, kind="samples", headings=heading, collision_grid=grid)
        poses, _ = dense_poses(pts, heading, grid.resolution / 10)
        step = grid.resolution / 10
        if not rep["footprint_collides"]:
            assert not any(brute_force_collides(grid, fp, p, step) for p in poses[::3])
        else:
            k = next(i for i, p in enumerate(poses) if p[:2].tolist() == rep["first_collision"])
            assert brute_force_collides(grid, fp.grown(step), poses[k], step / 2)
            assert not any(brute_force_collides(grid, fp, p, step) for p in poses[:k][::3])
        seen.add(bool(rep["footprint_collides"]))
    assert seen == {True, False}


def test_a_fitted_curve_is_measured_exactly():
    pts = np.array([(0, 0), (6, 0), (6, 6), (12, 6)], dtype=float)
    spline = fit_curve(pts, "bspline", order=4)
    kmax, _ = spline.bending()
    r = feasibility(spline, CAR)
    assert r["max_curvature"] == pytest.approx(kmax, rel=1e-3)
    assert r["feasible"] == (kmax <= 0.5 * (1 + 1e-3))
    chained = fit_curve(pts, "bezier", segment=1)          # pieces of degree 1: the corners stay corners
    assert feasibility(chained, CAR)["max_curvature"] == math.inf


def test_bad_input_is_named():
    with pytest.raises(ParameterError, match="kind"):
        feasibility([(0, 0), (1, 0)], CAR, kind="smooth")
    with pytest.raises(ParameterError, match="path must be"):
        feasibility([(0, 0, 0, 0)], CAR)
    with pytest.raises(ParameterError, match="headings"):
        feasibility([(0, 0), (1, 0), (2, 0)], CAR, headings=[0.0])
    with pytest.raises(ParameterError, match="Vehicle"):
        feasibility([(0, 0), (1, 0)], {"model": "ackermann"})


@pytest.mark.parametrize("data, match", [
    ({"model": "ackermann"}, "needs wheelbase"),
    ({"model": "ackermann", "wheelbase": 0, "max_steer_deg": 30}, "wheelbase"),
    ({"model": "ackermann", "wheelbase": 1, "max_steer_deg": 90}, "max_steer_deg"),
    ({"model": "ackermann", "wheelbase": 1, "max_steer_deg": 0}, "max_steer_deg"),
    ({"model": "ackermann", "wheelbase": 1}, "both"),
    ({"model": "ackermann", "wheelbase": 1, "max_steer_deg": 30, "min_turning_radius": 2}, "not both"),
    ({"model": "diff-drive", "wheelbase": 1}, "Ackermann"),
    ({"model": "tank"}, "model"),
    ({"model": "point", "length": 2}, "both length and width"),
    ({"model": "ackermann", "min_turning_radius": 2, "reverse": "yes"}, "reverse"),
    ({"model": "ackermann", "min_turning_radius": 2, "colour": "red"}, "unknown"),
    ("ackermann", "mapping"),
])
def test_vehicle_keys_are_checked(data, match):
    with pytest.raises(SceneError, match=match):
        Vehicle.from_dict(data)


def test_a_scene_reads_its_vehicle_and_plan_reports_it():
    from hybridplan import plan, scene_from_dict

    base = {"name": "t", "size": [30, 10], "robot_radius": 0.5, "start": [2, 5, 0.0], "goal": [28, 5]}
    s = scene_from_dict({**base, "vehicle": {"model": "ackermann", "wheelbase": 1.0, "max_steer_deg": 45}})
    assert s.vehicle.min_turning_radius == pytest.approx(1.0) and s.vehicle.radius == 0.5
    assert scene_from_dict(base).vehicle == Vehicle(radius=0.5)   # no key: a point robot of the radius
    with pytest.raises(SceneError, match="max_steer_deg"):
        scene_from_dict({**base, "vehicle": {"model": "ackermann", "wheelbase": 1.0, "max_steer_deg": 120}})
    res = plan(s, "astar")
    assert res.feasibility["feasible"]                               # a straight corridor
    assert res.metrics.feasible and res.metrics.max_curvature == 0.0


# ------------------------------------------------------------------ plan, smooth, check, track (analysis.drivability)

def test_the_drivability_table_judges_each_curve_from_the_query_pose():
    from hybridplan import scene_from_dict
    from hybridplan.analysis.drivability import DRIVABILITY_COLUMNS, drivability
    from hybridplan.paths import start_turn_deg
    import yaml

    data = yaml.safe_load(open(data_path("u-trap.yaml")))
    s = scene_from_dict({**data, "vehicle": {"model": "ackermann", "min_turning_radius": 2.0}})
    queries = [((10, 25, 0.0), (85, 25)), ((10, 20, 1.0), (85, 30)), ((10, 40, 0.0), (20, 45))]
    t = drivability(s, {"A*": "astar", "HA": ("hybrid-astar", {"time_budget": 10.0})}, queries=queries,
                    smoothers=("bspline",), keep_results=True)
    assert list(t.columns[: len(DRIVABILITY_COLUMNS)]) == list(DRIVABILITY_COLUMNS)
    for (q, _planner), g in t.groupby(["query", "planner"]):
        res = g["result"].iloc[0]
        assert list(g["curve"]) == (["raw", "bspline"] if res.reached else ["raw"])
        raw = g.iloc[0]
        assert raw["feasible"] == res.feasibility["feasible"]
        assert raw["start_turn_deg"] == pytest.approx(start_turn_deg(res.points, queries[q][0][2]), nan_ok=True)
        for _, row in g.iterrows():   # a curve judged tighter than the limit has violating points, and only then
            assert (row["max_curvature"] > row["curvature_limit"] * (1 + 1e-9)) == (row["violations"] > 0)
            if row["tracked"] == "reached":
                end = row["tracking"]["trajectory"][-1, :2]
                assert math.dist(end, queries[q][1]) <= 1.0
    ha = t[(t["planner"] == "HA") & (t["curve"] == "raw")]
    assert ha["feasible"].all() and (ha["tracked"] == "reached").all()    # Hybrid A* plans for the car
    a = t[(t["planner"] == "A*") & (t["curve"] == "raw")]
    assert not a["feasible"].any()                                       # a grid path's corners
