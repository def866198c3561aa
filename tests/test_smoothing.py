"""Smoothers against hand-written oracles, and their reports."""

from __future__ import annotations

import json
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay

from hybridplan import data_path, load_scene
from hybridplan.cli import main
from hybridplan.exceptions import ParameterError
from hybridplan.maps import GridMap
from hybridplan.metrics import point_to_polyline_distance, polyline_length
from hybridplan.planners import plan_scene
from hybridplan.smoothing import bezier_curve, bspline_curve, curvature, polyline, polynomial_curve, smooth

waypoint_sets = st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=4, max_size=12).map(
    lambda v: np.array(v, dtype=float)).filter(lambda p: (np.hypot(*np.diff(p, axis=0).T) > 1e-3).all())


def test_polyline_keeps_only_the_corners():
    path = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [4, 3], [4, 4]], dtype=float)
    assert polyline(path).tolist() == [[0, 0], [2, 0], [4, 2], [4, 4]]
    assert polyline_length(polyline(path)) == pytest.approx(polyline_length(path))


@settings(max_examples=60, deadline=None)
@given(p=waypoint_sets, t=st.floats(0, 1))
def test_bezier_matches_a_bernstein_sum_by_hand(p, t):
    n = len(p) - 1
    curve = bezier_curve(p, samples=1001)
    i = int(round(t * 1000))  # the sample nearest t, evaluated by the Bernstein sum written out
    u = i / 1000
    by_hand = sum(comb(n, j) * u**j * (1 - u) ** (n - j) * p[j] for j in range(n + 1))
    assert np.allclose(curve[i], by_hand, atol=1e-7 * (1 + np.abs(p).max()))
    assert np.allclose(curve[0], p[0]) and np.allclose(curve[-1], p[-1])


@settings(max_examples=60, deadline=None)
@given(p=waypoint_sets, order=st.integers(2, 4))
def test_clamped_bspline_starts_and_ends_on_the_path_and_stays_in_the_hull(p, order):
    curve = bspline_curve(p, order=order)
    assert np.allclose(curve[0], p[0]) and np.allclose(curve[-1], p[-1])
    try:
        hull = Delaunay(p)
    except Exception:  # degenerate (collinear) control points: nothing to check against
        return
    # allow for rounding on the hull's edge
    shrink = curve + 1e-9 * (p.mean(axis=0) - curve)
    assert (hull.find_simplex(shrink, tol=1e-9) >= 0).all()


def test_order_two_bspline_is_the_control_polygon():
    p = np.array([[0, 0], [3, 0], [3, 4], [7, 4]], dtype=float)
    curve = bspline_curve(p, order=2, samples=300)
    assert point_to_polyline_distance(curve, p).max() < 1e-9


def test_lsq_bspline_with_as_many_control_points_as_waypoints_of_order_two_interpolates():
    p = np.array([[0, 0], [1, 2], [3, 3], [6, 3], [8, 1]], dtype=float)
    curve = bspline_curve(p, order=2, fit="lsq", n_control=len(p), samples=2001)
    assert point_to_polyline_distance(p, curve).max() < 1e-2


@pytest.mark.parametrize("degree", [1, 3, 5])
def test_normal_equations_agree_with_numpy_polynomial(degree):
    rng = np.random.default_rng(degree)
    p = np.cumsum(rng.normal(size=(20, 2)), axis=0)
    a = polynomial_curve(p, degree, solver="normal")
    b = polynomial_curve(p, degree, solver="numpy")
    assert np.allclose(a, b, atol=1e-6 * (1 + np.abs(p).max()))


def test_polynomial_of_degree_n_minus_1_interpolates_and_refits_change_the_curve():
    p = np.array([[0, 0], [2, 1], [3, 3], [5, 4], [7, 4]], dtype=float)
    curve = polynomial_curve(p, degree=len(p) - 1, samples=4001)
    assert point_to_polyline_distance(p, curve).max() < 1e-2
    once = polynomial_curve(p, degree=2)
    twice = polynomial_curve(p, degree=2, refits=2)
    assert not np.allclose(once, twice) and point_to_polyline_distance(twice, p).max() < 5


def test_curvature_of_a_circle_is_one_over_its_radius():
    t = np.linspace(0, np.pi, 500)
    circle = 4.0 * np.stack([np.cos(t), np.sin(t)], axis=1)
    assert np.allclose(curvature(circle), 0.25, rtol=1e-4)


def test_a_bezier_that_cuts_a_corner_is_reported_as_colliding():
    occ = np.zeros((20, 20), dtype=bool)
    occ[0:14, 6:20] = True  # the path goes up the left and across the top, round this block
    grid = GridMap(occ)
    path = np.array([[2.5, 0.5], [2.5, 17.5], [19.5, 17.5]])
    safe = smooth(path, "polyline", collision_grid=grid)
    assert not safe.report["collides"]
    cut = smooth(path, "bezier", collision_grid=grid)
    assert cut.report["collides"]
    x, y = cut.report["first_collision"]
    assert occ[int(y), int(x)]
    assert cut.report["max_deviation"] > 1.0


def test_bspline_shortens_paper_000s_path_and_stays_clear():
    s = load_scene(data_path("patrol-100x50.yaml"))
    res = plan_scene(s, "astar")
    r = smooth(res.points, "bspline", order=4, collision_grid=s.planning_grid(), clearance_fn=s.clearance).report
    assert r["length"] < res.length and not r["collides"] and r["min_clearance"] >= s.robot_radius


@pytest.mark.parametrize("call, match", [
    (lambda p: polynomial_curve(p, degree=10), "degree"),
    (lambda p: bspline_curve(p, order=1), "order"),
    (lambda p: bspline_curve(p, fit="spline"), "fit"),
    (lambda p: smooth(p, "clothoid"), "unknown smoother"),
    (lambda p: smooth(p, "bezier", order=3), "bezier"),
    (lambda p: polyline(p[:1]), "waypoints"),
])
def test_bad_smoothing_input_is_named(call, match):
    p = np.array([[0, 0], [1, 0], [2, 1], [3, 1]], dtype=float)
    with pytest.raises(ParameterError, match=match):
        call(p)


def test_cli_smoothing_json_and_exit_status(capsys):
    scene = str(data_path("patrol-100x50.yaml"))
    assert main(["plan", scene, "--smooth", "bspline", "--degree", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["smoothing"]
    for key in ("length", "max_curvature", "mean_curvature", "turning_points", "max_deviation", "min_clearance",
                "collides", "first_collision", "curve"):
        assert key in d
    assert d["collides"] is False and d["order"] == 4
    code = main(["plan", scene, "--smooth", "bezier", "--json"])
    d = json.loads(capsys.readouterr().out)["smoothing"]
    assert code == (1 if d["collides"] else 0)
