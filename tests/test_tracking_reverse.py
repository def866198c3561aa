"""Reverse driving: paths cut at their cusps, each piece driven its way, the car stopping at each cusp."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from hybridplan.driving.controllers import CONTROLLERS
from hybridplan.driving.path_pieces import read_path
from hybridplan.driving.tracking import track
from hybridplan.exceptions import ParameterError
from hybridplan.planners.car_paths import reeds_shepp_path
from hybridplan.planners.result import PlanResult
from hybridplan.world.vehicle import Vehicle

CAR = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True}, radius=1.0)
FORWARD_ONLY = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=1.0)
R = 1.2 * CAR.min_turning_radius        # the paths' arcs: 20 % wider than the car's tightest turn
# (goal pose, the largest lateral error of pure pursuit, Stanley, Regulated Pure Pursuit; measured 0.36 / 0.05 /
# 0.07, 0.24 / 0.21 / 0.06 and 0.11 / 0.23 / 0.02 m: pure pursuit cuts the short arcs with its 2 m look-ahead,
# Stanley's forward rear axle runs R - sqrt(R^2 - L^2) = 0.30 m inside an arc of R = 2.49 m)
CUSP_PATHS = [((0.0, 3.0, 0.0), (0.45, 0.1, 0.1)), ((1.0, 4.0, math.pi / 2), (0.3, 0.3, 0.1)),
              ((2.0, 0.0, math.pi), (0.2, 0.3, 0.05))]


def sampled(goal):
    path = reeds_shepp_path((0.0, 0.0, 0.0), goal, R)
    s = path.sample(0.05)
    return path, s


@pytest.mark.parametrize("goal, bounds", CUSP_PATHS)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_reeds_shepp_cusps_are_driven(goal, bounds, controller):
    path, s = sampled(goal)
    assert path.cusps >= 1
    res = PlanResult("reeds-shepp", True, "reached", points=np.column_stack([s["x"], s["y"]]),
                     arrays={"heading": s["heading"], "direction": s["direction"]})
    r = track(res, CAR, controller=controller)
    assert r["outcome"] == "reached" and r["direction_source"] == "directions"
    assert r["cusps"] == path.cusps and r["cusps_passed"] == path.cusps
    assert r["max_lateral_error"] <= bounds[CONTROLLERS.index(controller)]
    # the car really backs up where the path does: its speed is negative and it moves against its heading
    traj, vel, sign = r["trajectory"], r["velocity"], r["direction"]
    step = np.diff(traj[:, :2], axis=0)
    along = step[:, 0] * np.cos(traj[:-1, 2]) + step[:, 1] * np.sin(traj[:-1, 2])
    moving = np.hypot(step[:, 0], step[:, 1]) > 1e-9
    assert np.all(np.sign(along[moving]) == sign[1:][moving])
    assert np.all(vel[sign < 0] <= 0) and np.all(vel[sign > 0] >= 0) and vel.min() < -0.5
    reverse_path = sum(-v for v in path.lengths if v < 0)
    assert r["reverse_m"] == pytest.approx(reverse_path, rel=0.1)
    # at each cusp the car came to rest there (a state with speed 0), within the tolerance
    for stop in r["cusp_stops"]:
        k = np.flatnonzero(np.isclose(r["time"], stop["time_s"]))
        assert len(k) and vel[k[0]] == 0.0
        assert stop["distance_m"] <= 0.1 + 1e-9 or stop["distance_m"] <= r["max_lateral_error"] + 0.1
    assert np.hypot(*(traj[-1, :2] - [s["x"][-1], s["y"][-1]])) <= r["goal_tolerance"]


def test_the_three_sources_of_direction_agree():
    _, s = sampled((0.0, 3.0, 0.0))
    pts = np.column_stack([s["x"], s["y"]])
    by_dir = read_path(pts, directions=s["direction"])
    by_heading = read_path(pts, headings=s["heading"])
    by_shape = read_path(pts, reverse_ok=True)
    assert by_dir.bounds == by_heading.bounds == by_shape.bounds and len(by_dir.bounds) == 3
    assert by_dir.directions == by_heading.directions == by_shape.directions == (1, -1, 1)
    assert (by_dir.source, by_heading.source, by_shape.source) == ("directions", "headings", "geometry")
    # a vehicle that may not reverse reads the bare geometry as one forward piece, as the tracker always did
    assert read_path(pts, reverse_ok=False).directions == (1,)


def reverse_arc(radius, turn=math.pi / 2, run_in=6.0):
    """Forward along +x for ``run_in`` m, then backing up along an arc of ``radius`` turning left (as seen
    driving backwards), the heading kept along the path."""
    x = np.linspace(0.0, run_in, 121)
    fwd = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    t = np.linspace(0.0, turn, 400)
    # moving in -x from (run_in, 0) and curving to the left of the motion: centre at (run_in, -radius)
    cx, cy = run_in, -radius
    back = np.column_stack([cx - radius * np.sin(t), cy + radius * np.cos(t), t])   # the car faces away from it
    pts = np.vstack([fwd, back[1:]])
    dirs = np.r_[np.ones(len(fwd)), -np.ones(len(back) - 1)]
    return pts, dirs


@pytest.mark.parametrize("controller", ["pure-pursuit", "stanley"])
def test_reversing_round_an_arc_has_no_offset(controller):
    """Pure pursuit in reverse is pure pursuit on the rear axle with the target behind: on a drivable circle it
    settles on the circle; Stanley in reverse feeds the curvature forward at the rear axle, without which it
    would settle (u + softening) L / (gain R) = 0.44 m off a circle of 3 m."""
    radius = 3.0
    pts, dirs = reverse_arc(radius)
    r = track(pts[:, :2], CAR, controller=controller, directions=dirs, headings=pts[:, 2])
    assert r["reached"] and r["cusps_passed"] == 1
    back = r["pieces"][1]
    i0, i1 = back["states"]
    xy = r["trajectory"][i0:i1 + 1, :2]
    centre = np.array([6.0, -radius])
    polar = np.arctan2(centre[0] - xy[:, 0], xy[:, 1] - centre[1])      # 0 at the cusp, growing as it backs up
    off = np.abs(np.hypot(*(xy - centre).T) - radius)
    steady = (polar > 0.6) & (polar < math.pi / 2 - 0.5)
    assert steady.sum() > 20
    assert off[steady].max() < 0.02, (controller, off[steady].max())


def test_reverse_stanley_converges_from_a_heading_error():
    """Linearised, Stanley on the leading rear axle is y'' + (u/L) y' + (u k/L) y = 0: stable.  (On the trailing
    front axle it would diverge: the product of the roots is -u k / L.)"""
    pts = np.column_stack([np.linspace(0.0, -20.0, 201), np.zeros(201)])
    car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True})
    r = track(pts, car, controller="stanley", directions=-np.ones(len(pts)), start_heading=0.35)  # 20 deg off
    err = r["lateral_error"]
    assert r["reached"] and err.max() > 0.1       # it ran off the line ...
    assert err[-60:].max() < 0.005                # ... and settled back on it well before the goal
    assert r["velocity"].max() <= 0.0


def test_a_car_that_may_not_reverse_is_refused_a_reverse_path():
    _, s = sampled((0.0, 3.0, 0.0))
    pts = np.column_stack([s["x"], s["y"]])
    with pytest.raises(ParameterError, match="may not reverse"):
        track(pts, FORWARD_ONLY, directions=s["direction"])
    with pytest.raises(ParameterError, match="may not reverse"):
        track(pts, FORWARD_ONLY, headings=s["heading"])
    # without directions or headings it drives the shape forward (turning round where it doubles back)
    r = track(pts, FORWARD_ONLY)
    assert r["cusps"] == 0 and r["reverse_m"] == 0.0 and r["velocity"].min() > 0


def test_a_differential_drive_robot_backs_up_too():
    robot = Vehicle.from_dict({"model": "diff-drive"}, radius=0.3)
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 0.02], [-2.0, 0.02]])
    for controller in CONTROLLERS:
        r = track(pts, robot, controller=controller)
        assert r["reached"] and r["cusps_passed"] == 1 and r["reverse_m"] == pytest.approx(5.0, abs=0.05)


def test_pure_pursuit_and_stanley_stop_at_a_cusp_within_their_limits():
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 0.0001]])
    r = track(pts, CAR, controller="pure-pursuit", speed=2.0, max_decel=1.0, max_accel=0.5)
    v, t = r["velocity"], r["time"]
    a = np.diff(v) / np.diff(t)
    assert a.min() >= -1.0 - 1e-9 and np.abs(a).max() <= 1.0 + 1e-9
    assert v[0] == 2.0                              # cruising from the start ...
    stop = r["cusp_stops"][0]
    assert stop["distance_m"] < 0.1                 # ... at rest on the cusp ...
    # ... braking from 2 m/s at 1 m/s^2 over the last 2 m, pulling away at 0.5 m/s^2
    k = int(np.flatnonzero(t == stop["time_s"])[0])
    assert v[k] == 0.0 and abs(v[k + 10]) == pytest.approx(0.5 * (t[k + 10] - t[k]), abs=1e-9)
    braking = (t < stop["time_s"]) & (t > stop["time_s"] - 2.0)
    assert np.all(np.diff(v[braking]) < 0)
    assert stop["time_s"] == pytest.approx(8.0 / 2.0 + 2.0 / 1.0, abs=0.06)   # 8 m at 2 m/s, 2 s braking


@pytest.mark.parametrize("kw", [
    {"directions": [1, 0, 1]}, {"directions": [1, 1]}, {"directions": "forward"}, {"headings": [0, np.nan, 0]},
    {"headings": [0, 0]}, {"max_accel": 0}, {"max_decel": -1}, {"cusp_tolerance": 0}, {"cusp_tolerance": "x"},
    {"start_speed": 2.0}, {"start_speed": -0.1}, {"controller": "regulated-pure-pursuit", "min_lookahead_dist": 0},
    {"controller": "regulated-pure-pursuit", "min_lookahead_dist": 3.0, "max_lookahead_dist": 2.0},
    {"controller": "regulated-pure-pursuit", "cost_scaling_gain": 0},
    {"controller": "regulated-pure-pursuit", "min_approach_linear_velocity": 0},
    {"controller": "regulated-pure-pursuit", "lookahead_gain": 1.0},
    {"controller": "regulated-pure-pursuit", "regulated_linear_scaling_min_radius": -1},
    {"controller": "stanley", "cost_scaling_dist": 0.5}, {"collision": "model"},
])
def test_bad_arguments(kw):
    with pytest.raises(ParameterError):
        track([(0, 0), (5, 0), (10, 0)], CAR, **kw)


HOSTILE = [float("nan"), float("inf"), -float("inf"), -1.0, 0.0, 1e-300, 1e300, "1", None, True]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["speed", "dt", "max_accel", "max_decel", "cusp_tolerance", "goal_tolerance",
                             "start_speed", "start_heading", "max_time", "lookahead_time", "min_lookahead_dist",
                             "max_lookahead_dist", "regulated_linear_scaling_min_radius", "cost_scaling_dist",
                             "cost_scaling_gain", "min_approach_linear_velocity",
                             "max_allowed_time_to_collision_up_to_carrot"]),
       value=st.sampled_from(HOSTILE + [0.5, 3.0, 200.0]))
def test_hostile_values_give_a_parameter_error_or_a_run(name, value):
    """Every value is refused with one ParameterError or runs to an outcome: no numba crash, no MemoryError."""
    from hybridplan.world.collision import CollisionModel
    from hybridplan.world.grid import GridMap

    occ = np.zeros((60, 200), dtype=bool)
    occ[:, 150:152] = True                     # a wall across the way back
    model = CollisionModel(GridMap(occ, resolution=0.1, border="wall"), CAR.footprint)
    pts = np.array([[10.0, 3.0], [14.0, 3.0], [10.0, 3.001], [8.0, 3.001]])
    kw = {name: value}
    if name != "max_time":
        kw["max_time"] = 30.0
    try:
        r = track(pts, CAR, controller="regulated-pure-pursuit", collision=model, **kw)
    except ParameterError as e:
        assert str(e) and "\n" not in str(e)
        return
    assert r["outcome"] in ("reached", "missed", "collided", "blocked", "timeout")
    assert np.isfinite(r["trajectory"]).all() and np.isfinite(r["velocity"]).all()


def test_a_nanometre_last_step_does_not_turn_the_goal_line():
    """A sampled path's last step can be far shorter than the others (Reeds-Shepp samples end on the cusp or the
    goal): the piece's extension and its end line follow its last millimetre, not the rounding of that step."""
    a = math.radians(80)
    pts = np.array([[0, 0], [5, 0], [10, 0], [10 + 1e-9 * math.cos(a), 1e-9 * math.sin(a)]])
    for controller in ("pure-pursuit", "stanley"):      # (along the nanometre: missed 0.93 m off, and 0.34 m)
        r = track(pts, FORWARD_ONLY, controller=controller)
        assert r["reached"] and r["max_lateral_error"] < 0.02 and r["time_s"] == pytest.approx(10.0, abs=1e-3)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_piece_that_loops_back_past_its_own_cusp_line_is_driven_to_its_cusp(controller):
    """West 15 m, a U-turn to face east, then back up west: the start lies beyond the first piece's end line (the
    line through its cusp across its last heading), which must not count as being at the cusp."""
    R3 = 3.0
    straight = np.column_stack([np.linspace(20, 5, 301), np.full(301, 5.0), np.full(301, math.pi)])
    a = np.linspace(0, math.pi, 200)[1:]    # clockwise from heading west to heading east, centre (5, 8)
    turn = np.column_stack([5 - R3 * np.sin(a), 8 - R3 * np.cos(a), math.pi - a])
    back = np.column_stack([np.linspace(5, 2, 61)[1:], np.full(60, 11.0), np.zeros(60)])
    pts = np.vstack([straight, turn, back])
    direction = np.r_[np.ones(len(straight) + len(turn), dtype=np.int8), -np.ones(len(back), dtype=np.int8)]
    res = PlanResult("loop", True, "reached", points=pts[:, :2], arrays={"heading": pts[:, 2], "direction": direction})
    r = track(res, CAR, controller=controller)
    assert r["outcome"] == "reached" and r["cusps_passed"] == 1
    stop = r["cusp_stops"][0]
    assert math.hypot(stop["x"] - 5.0, stop["y"] - 11.0) < 0.5 and stop["time_s"] > 10
