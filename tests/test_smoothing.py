"""Smoothers against hand-written oracles, and their reports."""

from __future__ import annotations

import json
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BPoly
from scipy.spatial import Delaunay

from hybridplan import data_path, load_scene
from hybridplan.cli import main
from hybridplan.exceptions import ParameterError
from hybridplan.world.grid import GridMap
from hybridplan.paths import point_to_polyline_distance, polyline_length
from hybridplan import plan
from hybridplan.smoothing import Curve, bezier_curve, bspline_curve, curvature, curve_report, fit_curve, least_squares_fit, normal_equations, polyline, polynomial_curve, report_table, smooth, smooth_variants, smoothing_survey, summarise_survey, waypoint_influence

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
    res = plan(s, "astar")
    r = smooth(res.points, "bspline", order=4, collision_grid=s.planning_grid(), clearance_fn=s.clearance).report
    assert r["length"] < res.length and not r["collides"] and r["min_clearance"] >= s.robot_radius


@pytest.mark.parametrize("call, match", [
    (lambda p: polynomial_curve(p, degree=10), "degree"),
    (lambda p: bspline_curve(p, order=1), "order"),
    (lambda p: bspline_curve(p, fit="spline"), "fit"),
    (lambda p: smooth(p, "clothoid"), "unknown smoother"),
    (lambda p: smooth(p, "bezier", order=3), "bezier"),
    (lambda p: polyline(p[:1]), "waypoints"),
    (lambda p: bezier_curve(p, segment=0), "segment"),
    (lambda p: polynomial_curve(p, degree=2, parameter="s"), "parameter"),
    (lambda p: polynomial_curve(np.array([[0, 0], [1, 1], [2, 0], [0, 2]]), degree=2, parameter="x"), "same x"),
    (lambda p: polynomial_curve(np.array([[0, 0], [0, 1], [1, 1], [1, 2]]), degree=2, parameter="x"), "distinct x"),
    (lambda p: smooth_variants(p, {"a": {"method": "bezier", "control": "corners"}}), "control"),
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


def test_exact_curvature_of_a_parabola():
    # the quadratic Bezier on (-1, 1), (0, -1), (1, 1) is y = x^2 for x in [-1, 1]
    p = np.array([[-1, 1], [0, -1], [1, 1]], dtype=float)
    curve = fit_curve(p, "bezier")
    x = np.linspace(-1, 1, 7)
    assert np.allclose(curve.curvature((x + 1) / 2), 2 / (1 + 4 * x**2) ** 1.5)
    r = smooth(p, "bezier").report
    assert r["max_curvature"] == pytest.approx(2.0)  # at the vertex, u = 1/2, on the evaluation grid
    arc = np.sqrt(5) + np.arcsinh(2) / 2  # length of y = x^2 over [-1, 1]
    assert r["length"] == pytest.approx(arc, rel=1e-6)
    assert r["total_turning_deg"] == pytest.approx(np.degrees(2 * np.arctan(2)), rel=1e-6)
    assert r["mean_curvature"] == pytest.approx(2 * np.arctan(2) / arc, rel=1e-6)
    assert r["kinks"] == 0 and r["turning_points"] == 1


def test_exact_curvature_agrees_with_dense_menger_samples():
    p = np.array([[0, 0], [4, 0], [5, 3], [9, 4], [10, 8], [14, 9]], dtype=float)
    curve = fit_curve(p, "bspline", order=4)
    u = np.linspace(0, 1, 20001)
    assert np.allclose(curvature(curve.sample(20001)), curve.curvature(u)[1:-1], rtol=1e-3, atol=1e-4)


def test_a_polyline_has_infinite_curvature_at_its_corners_and_a_finite_mean():
    path = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [3, 2], [3, 3]], dtype=float)
    r = smooth(path, "polyline").report
    assert r["max_curvature"] == np.inf and r["kinks"] == 2 and r["turning_points"] == 2
    assert r["total_turning_deg"] == pytest.approx(90.0)
    assert r["mean_curvature"] == pytest.approx(np.pi / 2 / r["length"])
    assert smooth(path, "polyline", turn_deg=50).report["turning_points"] == 0
    order2 = smooth(path, "bspline", order=2).report  # the control polygon, corners and all
    assert order2["max_curvature"] == np.inf and order2["kinks"] == 2


def test_turning_points_are_bends_of_a_smooth_curve():
    t = np.linspace(0, np.pi / 2, 200)
    quarter = np.c_[np.cos(t), np.sin(t)]
    s_curve = np.vstack([quarter, (2 * quarter[-1] - quarter[::-1])[1:]])  # a quarter circle, then its mirror
    assert curve_report(quarter, quarter)["turning_points"] == 1
    assert curve_report(s_curve, s_curve)["turning_points"] == 2
    assert curve_report(quarter, quarter, turn_deg=95)["turning_points"] == 0
    line = np.c_[np.linspace(0, 5, 50), np.zeros(50)]
    assert curve_report(line, line)["turning_points"] == 0


def test_bezier_pieces_share_their_ends_and_keep_a_corner_that_falls_on_a_joint():
    p = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [3, 3], [4, 3.5]], dtype=float)
    curve = fit_curve(p, "bezier", segment=3)  # pieces 0-3, 3-6 and 6-7 (raised to degree 3)
    assert len(curve.kinks) == 2 and np.degrees(curve.kinks[0]) == pytest.approx(90.0)
    dense = curve.sample(3001)
    for i in (0, 3, 6, 7):
        assert np.hypot(*(dense - p[i]).T).min() < 1e-3
    last = BPoly(p[6:8, None, :], [0.0, 1.0])(np.linspace(0, 1, 50))  # the straight last piece
    assert point_to_polyline_distance(dense[dense[:, 0] > 3.01], last).max() < 1e-9
    r = smooth(p, "bezier", segment=3).report
    assert r["max_curvature"] == np.inf and r["kinks"] == 2
    straight = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 1], [6, 3]], dtype=float)
    assert len(fit_curve(straight, "bezier", segment=3).kinks) == 0  # the joint at (3, 0) is on a straight run


def test_normal_equations_are_the_vandermonde_products():
    rng = np.random.default_rng(3)
    t, y = rng.uniform(0, 2, 30), rng.normal(size=30)
    m, rhs = normal_equations(t, y, 4)
    x = np.vander(t, 5, increasing=True)
    assert np.allclose(m, x.T @ x) and np.allclose(rhs, x.T @ y)
    assert m[0, 0] == 30 and m[1, 0] == pytest.approx(t.sum())


def test_y_of_x_is_the_classic_polyfit_and_refitting_it_changes_nothing():
    x = np.linspace(0, 10, 25)
    p = np.c_[x, np.sin(x) + 0.1 * x**2]
    for solver in ("numpy", "normal"):
        curve = polynomial_curve(p, degree=4, parameter="x", solver=solver, samples=101)
        assert np.allclose(curve[:, 0], np.linspace(0, 10, 101))
        assert np.allclose(curve[:, 1], np.polyval(np.polyfit(x, p[:, 1], 4), curve[:, 0]), atol=1e-8)
        again = polynomial_curve(p, degree=4, parameter="x", solver=solver, refits=3, samples=101)
        assert np.allclose(again, curve, atol=1e-8)


def test_y_of_x_cannot_follow_a_path_that_turns_back():
    # out along y = 0, back along y = 4: the chord-parameter fit follows it, y = f(x) cannot
    p = np.vstack([np.c_[np.arange(0.0, 11), np.zeros(11)], [[10, 2]], np.c_[np.arange(10.0, 1, -1), np.full(9, 4.0)]])
    chord = smooth(p, "poly", degree=9).report
    graph = smooth(p, "poly", degree=9, parameter="x").report
    assert chord["max_deviation"] < 0.6 and graph["max_deviation"] > 1.5
    assert graph["end_error"] > 1.0  # it never gets back to x = 2 along the upper leg
    assert chord["max_miss"] < 0.6 and graph["max_miss"] > 3.0  # most of the upper leg is far from y = f(x)


def test_max_miss_measures_the_path_from_the_curve():
    path = np.array([[0, 0], [10, 0], [10, 10]], dtype=float)
    half = np.c_[np.linspace(0, 10, 101), np.zeros(101)]  # follows the first leg only
    r = curve_report(half, path)
    assert r["max_deviation"] < 1e-12 and r["max_miss"] == pytest.approx(10.0)
    assert curve_report(Curve.polyline(path), path)["max_miss"] < 1e-12


def test_end_error_is_zero_for_clamped_curves_and_not_for_a_least_squares_polynomial():
    p = np.array([[0, 0], [2, 1], [3, 3], [5, 4], [7, 4], [8, 6]], dtype=float)
    assert smooth(p, "bspline", order=4).report["end_error"] < 1e-9
    assert smooth(p, "bezier").report["end_error"] < 1e-9
    assert smooth(p, "poly", degree=1).report["end_error"] > 0.1


def test_refits_on_the_chord_parameter_move_the_curve_away_from_the_path():
    s = load_scene(data_path("patrol-100x50.yaml"))
    pts = plan(s, "astar").points
    dev = [smooth(pts, "poly", degree=5, refits=r).report["max_deviation"] for r in (0, 3, 10)]
    assert dev[0] < dev[1] < dev[2]


def test_variants_on_the_turning_points_equal_smoothing_the_polyline():
    path = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [4, 3], [4, 4], [5, 4]], dtype=float)
    out = smooth_variants(path, {"all": {"method": "bezier"}, "corners": {"method": "bezier", "control": "turning"}})
    assert np.allclose(out["corners"].curve, bezier_curve(polyline(path)))
    assert not np.allclose(out["all"].curve, out["corners"].curve)
    assert out["corners"].params == {"control": "turning"}
    table = smoothing_survey([path, path[:6]], {"p": {"method": "polyline"}, "b": {"method": "bspline", "order": 3}})
    assert len(table) == 4 and table["query"].tolist() == [0, 0, 1, 1]
    assert table.loc[0, "path_turning_points"] == 3 and table.loc[0, "length"] == pytest.approx(polyline_length(path))


def test_a_curve_is_either_a_function_or_a_polyline():
    with pytest.raises(ParameterError):
        Curve()
    with pytest.raises(ParameterError, match="samples"):
        fit_curve(np.array([[0, 0], [1, 1], [2, 0]], dtype=float), "bezier").sample(1)


def test_a_short_last_bezier_piece_is_raised_in_degree_without_changing_its_shape():
    p = np.array([[0, 0], [1, 2], [2, -1], [3, 0], [4, 3], [6, 0]], dtype=float)
    dense = fit_curve(p, "bezier", segment=3).sample(2001)  # pieces 0-3 (cubic) and 3-5 (quadratic, raised)
    quad = BPoly(p[3:, None, :], [0.0, 1.0])(np.linspace(0, 1, 401))
    tail = dense[dense[:, 0] >= 3.0]
    assert point_to_polyline_distance(tail, quad).max() < 1e-3
    assert point_to_polyline_distance(quad, tail).max() < 1e-2


@pytest.mark.parametrize("order", [3, 4, 6])
def test_a_bspline_moves_on_order_knot_spans_when_one_control_point_moves(order):
    p = np.c_[np.arange(20.0), np.sin(np.arange(20.0))]
    spans = len(p) - order + 1
    r = waypoint_influence(p, 10, (0.0, 1.0), "bspline", samples=20001, order=order)
    # the basis functions fall to zero like a power of the distance to their support's ends, so the
    # sub-nanometre tails at the ends are not counted
    assert order / spans - 0.01 < r["share"] <= order / spans + 1e-4
    # the largest move is the offset times the basis function's peak (2/3 for a uniform cubic)
    if order == 4:
        assert r["largest"] == pytest.approx(2 / 3, abs=1e-3)
    bez = waypoint_influence(p, 10, (0.0, 1.0), "bezier", samples=2001)
    n = len(p) - 1  # the Bernstein weight of control point 10 peaks at u = 10/19
    assert bez["share"] > 0.9 and bez["largest"] == pytest.approx(comb(n, 10) * (10 / n) ** 10 * (9 / n) ** 9, rel=1e-3)


def test_least_squares_fit_minimises_the_squared_error():
    rng = np.random.default_rng(5)
    t, y = rng.uniform(0, 1, 40), rng.normal(size=40)
    best = least_squares_fit(t, y, 3)
    h2 = ((best(t) - y) ** 2).sum()
    assert ((least_squares_fit(t, y, 3, solver="normal")(t) - y) ** 2).sum() == pytest.approx(h2)
    for _ in range(20):  # any other cubic does worse
        other = best + np.polynomial.Polynomial(rng.normal(scale=1e-2, size=4), domain=best.domain, window=best.window)
        assert ((other(t) - y) ** 2).sum() > h2
    with pytest.raises(ParameterError, match="solver"):
        least_squares_fit(t, y, 3, solver="qr")


def test_report_table_and_survey_summary_count_what_they_say():
    occ = np.zeros((20, 20), dtype=bool)
    occ[0:14, 6:20] = True
    grid = GridMap(occ)
    path = np.array([[2.5, 0.5], [2.5, 17.5], [19.5, 17.5]])
    out = smooth_variants(path, {"line": {"method": "polyline"}, "cut": {"method": "bezier"}}, collision_grid=grid)
    table = report_table(out, digits=2)
    assert table["curve"].tolist() == ["line", "cut"] and table["collides"].tolist() == [False, True]
    assert table.loc[0, "first collision"] == "-" and table.loc[1, "first collision"].startswith("(")
    def clearance(pts):  # distance to the block [6, 20] x [0, 14]
        pts = np.asarray(pts)
        return np.hypot(np.maximum(6.0 - pts[:, 0], 0.0), np.maximum(pts[:, 1] - 14.0, 0.0))
    survey = smoothing_survey([path, path], {"line": {"method": "polyline"}, "cut": {"method": "bezier"}},
                              collision_grid=grid, clearance_fn=clearance)
    summary = summarise_survey(survey, robot_radius=1.0).set_index("variant")
    assert summary.loc["line", "enters dilated map"] == 0 and summary.loc["cut", "enters dilated map"] == 2
    assert summary.loc["cut", "centre inside obstacle"] == 2 and summary.loc["line", "robot overlaps obstacle"] == 0
    assert summary.loc["cut", "shorter than path"] == 2 and summary.loc["line", "shorter than path"] == 0


@pytest.mark.parametrize("degree", [1, 5, 40, 300, 1199])
def test_the_bezier_matches_de_casteljau_even_where_bpoly_overflows(degree):
    """The single Bezier (every waypoint a control point) against de Casteljau's construction, which is
    slow (O(n^2) a point) but stable at any degree; BPoly gives NaN above a few hundred."""
    from hybridplan.smoothing.bezier import Bezier

    rng = np.random.default_rng(degree)
    ctrl = np.cumsum(rng.normal(size=(degree + 1, 2)), axis=0)
    u = np.r_[0.0, rng.random(6), 0.5, 1.0]
    ref = np.repeat(ctrl[None], len(u), axis=0)
    while ref.shape[1] > 1:
        ref = (1 - u)[:, None, None] * ref[:, :-1] + u[:, None, None] * ref[:, 1:]
    got = Bezier(ctrl)(u)
    assert np.allclose(got, ref[:, 0], rtol=0, atol=1e-9 * np.abs(ctrl).max())
    assert (got[0] == ctrl[0]).all() and (got[-1] == ctrl[-1]).all()  # the ends exactly
    # derivative: the hodograph, n (P_i+1 - P_i), at u = 0 is the first leg scaled by n
    assert np.allclose(Bezier(ctrl).derivative(1)(np.array([0.0]))[0], degree * (ctrl[1] - ctrl[0]))
