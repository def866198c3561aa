"""The measures behind the APF trap criteria (hybridplan.repro.apf_traps) measure what they say, and can fail."""

import math

import numpy as np
import pytest

from hybridplan import data_path, load_scene
from hybridplan.exceptions import ParameterError
from hybridplan.planners.potential import force_field, iapf
from hybridplan.repro import criteria
from hybridplan.repro.apf_traps import (balance_point, best_setting, driven_corners_deg, reversals_within,
                                        shifted_queries, tuning_control)
from hybridplan.world.grid import GridMap
from hybridplan.analysis import success_rate


def _wall_grid():
    occ = np.zeros((30, 60), dtype=bool)
    occ[10:20, 30:34] = True                    # a block across the line y = 15
    return GridMap(occ)


def test_shifted_queries_are_seeded_bounded_and_free():
    scene = load_scene(data_path("u-trap.yaml"))
    qs = shifted_queries(scene, 20, seed=3, start_shift=(5, 7), goal_shift=(7, 12))
    assert qs == shifted_queries(scene, 20, seed=3, start_shift=(5, 7), goal_shift=(7, 12))
    assert qs != shifted_queries(scene, 20, seed=4, start_shift=(5, 7), goal_shift=(7, 12))
    grid = scene.planning_grid()
    for (s, g) in qs:
        assert abs(s[0] - scene.start[0]) <= 5 and abs(s[1] - scene.start[1]) <= 7 and s[2] == scene.start[2]
        assert abs(g[0] - scene.goal[0]) <= 7 and abs(g[1] - scene.goal[1]) <= 12
        assert not grid.blocked([s[:2], g]).any()


def test_shifted_queries_refuse_bad_shifts():
    scene = load_scene(data_path("collinear.yaml"))
    with pytest.raises(ParameterError, match="start_shift"):
        shifted_queries(scene, 2, start_shift=(-1, 0))
    with pytest.raises(ParameterError):
        shifted_queries(scene, 0)


def test_balance_point_brackets_the_zero_only_where_it_is():
    grid = _wall_grid()
    goal = (55.0, 15.0)
    # in front of the block the resultant changes sign between 20 m and the block's dilated face
    near = balance_point(grid, goal, [(20.0, 15.0), (29.0, 15.0)], k_rep=100.0, rho0=5.0)
    assert near["bracketed"] and near["sideways"] < 1e-9
    far = balance_point(grid, goal, [(5.0, 15.0), (10.0, 15.0)], k_rep=100.0, rho0=5.0)
    assert not far["bracketed"] and far["min_ratio"] > 0.9          # attraction only, far from the block
    off = balance_point(grid, goal, [(27.0, 18.0)], k_rep=100.0, rho0=5.0)
    assert off["sideways"] > 1e-3                                   # off the axis the force has a sideways part
    with pytest.raises(ParameterError, match="goal"):
        balance_point(grid, goal, [goal])


def test_driven_corners_see_what_the_clipped_heading_hides():
    # start facing away from the goal: the internal heading is clipped to theta1 per step, so a check on it
    # would always pass; the driven path turns on the spot first, and its corner is far above theta1
    theta1 = math.radians(20)
    res = iapf(GridMap(np.zeros((20, 40), dtype=bool)), (5.0, 10.0, math.pi), (35.0, 10.0), theta1=theta1,
               m_d=None, virtual_target=False)
    h = res.arrays["heading"]
    internal = np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi)
    assert internal.max() <= theta1 + 1e-9
    corners = driven_corners_deg(res)
    assert res.info["turns_in_place"] > 0 and corners.max() > 20 + 1
    rule = criteria.get("T000-F4a")
    normal = driven_corners_deg(res, exempt_in_place=True)
    assert normal.max() <= 20 + 1e-6                  # the corners of normal driving keep the limit
    assert rule(clip={20: success_rate([bool(normal.max() <= 20 + 1e-6)])}) == "reproduced"
    assert rule(clip={20: success_rate([bool(corners.max() <= 20)])}) == "not reproduced"


def test_driven_corners_of_a_straight_run_start_at_zero():
    res = iapf(GridMap(np.zeros((20, 40), dtype=bool)), (2.0, 10.0, 0.0), (35.0, 10.0), m_d=None,
               virtual_target=False)
    c = driven_corners_deg(res)
    assert len(c) >= 1 and c.max() < 1e-6


def test_reversals_within_count_only_inside_the_band():
    zig = [(x, (x % 2)) for x in range(0, 11)] + [(x, 0.0) for x in range(11, 20)]
    inside = reversals_within(zig, 0, 10)
    assert inside > 5
    assert reversals_within(zig, 12, 19) == 0
    with pytest.raises(ParameterError):
        reversals_within(zig, 5, 1)


def test_tuning_control_needs_equal_budgets_and_reports_what_remains():
    variant = {"a": [True, True, True], "b": [False, True, False]}
    baseline = {"x": [True, True, False], "y": [False, False, False]}
    c = tuning_control(variant, baseline)
    assert c["variant_best"] == "a" and c["baseline_best"] == "x" and c["only_variant"] == [2] and c["only_baseline"] == []
    assert best_setting({"p": [True], "q": [True]}) == "p"
    with pytest.raises(ParameterError, match="budget"):
        tuning_control(variant, {"x": [True, True, False]})
    with pytest.raises(ParameterError):
        tuning_control(variant, {"x": [True], "y": [False]})


def test_distance_factor_ahead_is_a_rescaled_classic_repulsion():
    # paper 000, eqs. 8-9: for an obstacle ahead (k_d = 1 + m_d) 1/(k_d rho) - 1/rho0 = (1/k_d)(1/rho - k_d/rho0),
    # the classic term with rho0 / k_d and k_rep / k_d^2; the control of T000-E8 rests on this
    grid = _wall_grid()
    goal = (28.0, 15.0)                          # the goal just before the block, the robot further back
    pts = [(24.0, 15.0), (25.0, 14.5)]
    kd = 1.6
    with_factor = force_field(grid, goal, pts, k_rep=400.0, rho0=8.0, m_d=0.6, theta=math.pi / 2)
    rescaled = force_field(grid, goal, pts, k_rep=400.0 / kd ** 2, rho0=8.0 / kd)
    np.testing.assert_allclose(with_factor, rescaled, rtol=1e-9, atol=1e-9)


def test_footprint_collision_holds_both_field_planners_to_the_one_model():
    # T000-F9: with collision="footprint" the IAPF and IAPF-IA*'s IAPF part check their steps with the robot's disc
    # against the real obstacles (the problem's collision model), so no pose of either comes closer than the radius
    from hybridplan import data_path, load_scene, plan
    from hybridplan.world.collision import CollisionModel

    scene = load_scene(data_path("patrol-100x50.yaml"))
    model = CollisionModel.of_scene(scene)
    own = plan(scene, "iapf")
    assert not model.free(own.points[:, :2]).all()          # its own check: the centre against the real cells
    for name in ("iapf", "iapf-ia*"):
        res = plan(scene, name, collision="footprint")
        steps = res.points[: res.info.get("apf_steps", res.info.get("steps", len(res.points) - 1)) + 1, :2]
        assert model.free(steps).all(), name
