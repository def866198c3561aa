"""Path tracking on the kinematic bicycle model: geometric oracles, the u-trap, bad arguments, the GIF.

Reverse driving and cusps are in test_tracking_reverse.py, Regulated Pure Pursuit in test_regulated_pursuit.py;
the oracles here are those of the constant-speed controllers (pure pursuit, Stanley) on forward paths."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import hybridplan as hp
from hybridplan.driving.controllers import CONSTANT_SPEED
from hybridplan.driving.tracking import bicycle_model, bicycle_step, lateral_errors, track
from hybridplan.exceptions import ParameterError
from hybridplan.paths import point_to_polyline_distance
from hybridplan.world.vehicle import Vehicle

try:
    from hybridplan.driving.feasibility import feasibility
except ImportError:  # pragma: no cover - the drivability report is written alongside
    feasibility = None

CAR = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=1.0)
R_MIN = CAR.min_turning_radius          # 1.2 / tan(30 deg) = 2.078 m
LIMIT = math.radians(30)


def arc(R, turn, n=400):
    """Dense samples of a counter-clockwise arc of radius ``R`` about the origin, from angle 0 through ``turn``."""
    t = np.linspace(0.0, turn, n)
    return np.column_stack([R * np.cos(t), R * np.sin(t)])


@pytest.fixture(scope="module")
def utrap():
    scene = hp.load_scene(hp.data_path("u-trap.yaml"))
    car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=scene.robot_radius)
    real = hp.plan(scene, "astar", dilation=0.0)
    dilated = hp.plan(scene, "astar")
    smooth = hp.smooth(dilated.points, "bspline", collision_grid=scene.grid, clearance_fn=scene.clearance)
    assert real.reached and dilated.reached
    return scene, car, real, smooth


# -- the model ---------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(kappa=st.floats(-2, 2), theta=st.floats(-4, 4), dt=st.floats(0.01, 1.0), v=st.floats(0.1, 5))
def test_arc_step_is_exact(kappa, theta, dt, v):
    """An exact integrator composes: two half steps land where one full step does (Euler would not)."""
    one = bicycle_step(0.3, -0.2, theta, kappa, v, dt)
    half = bicycle_step(0.3, -0.2, theta, kappa, v, dt / 2)
    two = bicycle_step(*half, kappa, v, dt / 2)
    assert np.allclose(one, two, atol=1e-9)
    # the point stays on its turning circle (centre at distance 1/kappa to the left)
    if abs(kappa) > 1e-3:
        cx, cy = 0.3 - math.sin(theta) / kappa, -0.2 + math.cos(theta) / kappa
        assert math.hypot(one[0] - cx, one[1] - cy) == pytest.approx(1 / abs(kappa), rel=1e-9)


def test_vehicle_models():
    m = bicycle_model(CAR)
    assert (m.wheelbase, m.unicycle, m.nominal) == (1.2, False, False)
    assert m.wheelbase / math.tan(m.max_steer) == pytest.approx(R_MIN)
    by_radius = bicycle_model(Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 3.0}, radius=0.5))
    assert by_radius.nominal and by_radius.wheelbase == pytest.approx(0.6)
    assert by_radius.wheelbase / math.tan(by_radius.max_steer) == pytest.approx(3.0)   # its turning radius kept
    boxed = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 3.0, "length": 4.0, "width": 1.8})
    assert bicycle_model(boxed).wheelbase == pytest.approx(2.4)
    uni = bicycle_model(Vehicle.from_dict({"model": "diff-drive"}, radius=0.3))
    assert uni.unicycle and uni.max_turn_rate == pytest.approx(2 * math.pi)
    body = boxed.footprint.corners
    assert body[:, 0].min() == pytest.approx(-2.0) and body[:, 0].max() == pytest.approx(2.0)
    assert body[:, 1].min() == pytest.approx(-0.9) and body[:, 1].max() == pytest.approx(0.9)


@settings(max_examples=10, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=2, max_size=8),
       q=st.lists(st.tuples(st.floats(-8, 8), st.floats(-8, 8)), min_size=1, max_size=70))
def test_lateral_errors_match_brute_force(pts, q):
    assert np.allclose(lateral_errors(q, pts), point_to_polyline_distance(q, pts), atol=1e-12)


# -- straight lines --------------------------------------------------------------------

@settings(max_examples=8, deadline=None)
@given(angle=st.floats(-math.pi, math.pi), length=st.floats(3, 30), speed=st.floats(0.3, 3),
       dt=st.floats(0.02, 0.1), controller=st.sampled_from(CONSTANT_SPEED))
def test_straight_path(angle, length, speed, dt, controller):
    a = np.array([2.0, -1.0])
    b = a + length * np.array([math.cos(angle), math.sin(angle)])
    r = track(np.array([a, (a + b) / 2, b]), CAR, controller=controller, speed=speed, dt=dt)
    assert r["reached"] and not r["collided"] and r["outcome"] == "reached"
    assert r["max_lateral_error"] < 1e-6 and r["mean_lateral_error"] < 1e-6
    assert abs(r["time_s"] - length / speed) <= dt + 1e-9       # (the last step ends on the goal line: ~exact)
    assert np.allclose(r["trajectory"][-1, :2], b, atol=1e-6)
    assert r["trajectory"].shape == (len(r["steering"]) + 1, 3)
    assert np.allclose(r["trajectory"][0], [a[0], a[1], angle])
    assert np.abs(r["steering"]).max() < 1e-6


# -- circles the car can drive --------------------------------------------------------

@pytest.mark.parametrize("R", [5.0, 3.0])
def test_circle_within_reach(R):
    path = arc(R, 1.5 * math.pi)
    L = 1.2
    for controller in CONSTANT_SPEED:
        r = track(path, CAR, controller=controller)
        assert r["reached"], controller
        # the steering never exceeds the limit, and the curvature driven is the one it gives
        assert np.abs(r["steering"]).max() <= LIMIT + 1e-12
        assert np.allclose(r["curvature"], np.tan(r["steering"]) / L)
        xy = r["trajectory"][:, :2]
        polar = np.unwrap(np.arctan2(xy[:, 1], xy[:, 0]))
        on_arc = polar <= 1.5 * math.pi                          # (past it the nearest point is the goal)
        err = np.abs(np.hypot(xy[:, 0], xy[:, 1]) - R)          # distance to the circle: an oracle
        assert np.allclose(err[on_arc], r["lateral_error"][on_arc], atol=1e-3)   # chords' sagitta 1e-4
        u = (path[-1] - path[-2]) / np.linalg.norm(path[-1] - path[-2])
        assert abs((xy[-1] - path[-1]) @ u) < 1e-9               # the run ends on the goal line
        if feasibility is not None:  # the driven curve keeps within the car's curvature
            assert feasibility(r["trajectory"], CAR, kind="samples")["violations"] == 0
        if controller == "pure-pursuit":
            # on a drivable circle the circle through the look-ahead point is the path itself: no offset
            # (only the chords' sagitta and the held steering); in the last L_d before the goal the target
            # runs onto the straight extension, and the car sits between the circle and the tangent line,
            # at most L_d^2 / (2 R) off
            Ld = r["gains"]["lookahead"]
            steady = polar < 1.5 * math.pi - Ld / R
            assert r["lateral_error"][steady].max() < 0.01
            assert r["max_lateral_error"] < Ld ** 2 / (2 * R)
        else:
            # Stanley settles with the front axle on the circle: the rear axle at sqrt(R^2 - L^2)
            oracle = R - math.sqrt(R * R - L * L)
            assert r["max_lateral_error"] == pytest.approx(oracle, abs=0.01)
            # (until the front axle, L ahead, meets the straight extension past the goal and straightens out)
            settled = (polar > 0.75 * math.pi) & (polar < 1.5 * math.pi - 2 * L / R)
            assert np.abs(r["lateral_error"][settled] - oracle).max() < 0.01


# -- circles tighter than the car can turn -----------------------------------------------

@pytest.mark.parametrize("R", [1.0, 1.5])
@pytest.mark.parametrize("turn", [1.5 * math.pi, 2 * math.pi])
def test_circle_too_tight(R, turn):
    """Where a curve is farthest from the centre its curvature is at least 1/distance; the car's is at most
    1/R_min, so it runs at least R_min - R outside the path circle."""
    for controller in CONSTANT_SPEED:
        r = track(arc(R, turn), CAR, controller=controller)
        assert np.abs(r["steering"]).max() <= LIMIT + 1e-12
        assert np.isclose(np.abs(r["steering"]), LIMIT).any()   # it steers all it can
        assert r["max_lateral_error"] >= (R_MIN - R) - 0.05, controller
        if turn == 2 * math.pi:
            # at full lock from the start it drives the circle of radius R_min tangent to the path at its
            # start (= its goal): its far side 2 (R_min - R) out
            assert r["reached"]
            assert r["max_lateral_error"] == pytest.approx(2 * (R_MIN - R), abs=0.02)
        else:
            assert not r["reached"]


# -- the u-trap: the real map versus the dilated map ----------------------------------------

def test_utrap_real_map_path_collides_dilated_bspline_does_not(utrap):
    scene, car, real, smooth = utrap
    for controller in CONSTANT_SPEED:
        hit = track(real.points, car, controller=controller, clearance_fn=scene.clearance)
        assert hit["collided"] and not hit["reached"] and hit["outcome"] == "collided"
        # independently: the disc overlaps an obstacle at the last state only
        d = scene.clearance(hit["trajectory"][:, :2])
        assert d[-1] < car.radius <= d[:-1].min()
        assert hit["first_collision"] == hit["trajectory"][-1, :2].tolist()

        ok = track(smooth.curve, car, controller=controller, clearance_fn=scene.clearance)
        assert ok["reached"] and not ok["collided"]
        assert np.linalg.norm(ok["trajectory"][-1, :2] - smooth.curve[-1]) <= ok["goal_tolerance"]
        assert ok["max_lateral_error"] < 0.5
        if feasibility is not None:  # the driven curve, checked densely between the states
            f = feasibility(ok["trajectory"], car, kind="samples", clearance_fn=scene.clearance,
                            collision_grid=scene.grid)
            assert f["footprint_collides"] is False and f["min_clearance"] >= car.radius
        else:
            assert scene.clearance(ok["trajectory"][:, :2]).min() >= car.radius


def test_utrap_rectangle_footprint(utrap):
    scene, _, real, smooth = utrap
    box = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "length": 2.4,
                             "width": 1.4, "rear_overhang": 0.6}, radius=scene.robot_radius)
    hit = track(real.points, box, collision_grid=scene.grid)
    ok = track(smooth.curve, box, collision_grid=scene.grid)
    assert hit["collided"] and ok["reached"] and ok["footprint"]["kind"] == "rectangle"

    from oracles import brute_force_collides  # the rectangle probed every 2.5 cm: an independent check
    fp = box.footprint
    assert brute_force_collides(scene.grid, fp.grown(0.025), hit["trajectory"][-1], 0.025)
    assert not any(brute_force_collides(scene.grid, fp, p, 0.025) for p in ok["trajectory"][::5])


def test_unicycle_turn_rate_and_outcomes():
    robot = Vehicle.from_dict({"model": "diff-drive"}, radius=0.3)
    r = track([(0, 0), (4, 0), (4, 4)], robot, controller="stanley", speed=1.5, max_turn_rate=1.0)
    assert r["model"]["model"] == "unicycle"
    assert (np.abs(r["curvature"]) * 1.5).max() <= 1.0 + 1e-9
    assert r["reached"]
    stuck = track([(0, 0), (50, 0)], CAR, max_time=2.0)
    assert stuck["outcome"] == "timeout" and stuck["time_s"] == pytest.approx(2.0)


# -- bad arguments -----------------------------------------------------------------

@pytest.mark.parametrize("kw", [
    {"speed": 0}, {"speed": -1.0}, {"speed": "1"}, {"dt": 0}, {"dt": -0.1}, {"dt": 2.0},
    {"controller": "pid"}, {"controller": None}, {"lookahead_min": 0}, {"lookahead_gain": -1},
    {"lookahead_min": 3.0, "lookahead_max": 2.0}, {"gain": 1.0}, {"softening": 0.1}, {"kp": 1.0},
    {"controller": "stanley", "gain": 0}, {"controller": "stanley", "softening": -1},
    {"controller": "stanley", "lookahead_min": 1.0}, {"goal_tolerance": 0}, {"max_time": -1},
    {"start_heading": "north"}, {"wheelbase": 2.0}, {"max_turn_rate": 3.0}, {"clearance_fn": 3},
    {"collision_grid": "map"}, {"max_time": 1e9},
])
def test_bad_arguments(kw):
    with pytest.raises(ParameterError):
        track([(0, 0), (5, 0)], CAR, **kw)


@pytest.mark.parametrize("path", [[(1, 1)], [(1, 1), (1, 1), (1, 1)], [], [(0, 0), (np.nan, 1)], "path",
                                  [[0, 1, 2]], np.zeros((3, 1))])
def test_bad_paths(path):
    with pytest.raises(ParameterError):
        track(path, CAR)


def test_bad_vehicle():
    with pytest.raises(ParameterError):
        track([(0, 0), (5, 0)], {"model": "ackermann"})


# -- the GIF ------------------------------------------------------------------------

def test_gif(tmp_path, utrap):
    from PIL import Image
    from hybridplan.viz.animation import animate_tracking, footprint_outline

    scene, car, _, smooth = utrap
    run = track(smooth.curve, car, clearance_fn=scene.clearance)
    out = animate_tracking(scene, smooth, run, "run.gif", tmp_path, fps=5, max_frames=4, dpi=40)
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 4
    again = animate_tracking(scene, smooth, run, "again.gif", tmp_path, fps=5, max_frames=4, dpi=40)
    assert again.read_bytes() == out.read_bytes()                 # no timestamps: the same bytes
    disc = footprint_outline((1.0, 2.0, 0.3), {"kind": "disc", "radius": 1.5})
    assert np.allclose(np.hypot(disc[:, 0] - 1.0, disc[:, 1] - 2.0), 1.5)
    with pytest.raises(ParameterError):
        animate_tracking(scene, smooth, run, "run.png", tmp_path)
    with pytest.raises(ParameterError):
        animate_tracking(scene, smooth, run, "run.gif", tmp_path, fps=0)


def test_plan_track_on_the_command_line(capsys):
    import json

    from hybridplan import data_path
    from hybridplan.cli import main

    assert main(["plan", str(data_path("u-trap.yaml")), "--smooth", "bspline", "--track", "stanley", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    t = out["tracking"]
    assert t["reached"] and not t["collided"] and t["controller"] == "stanley"
    assert len(t["trajectory"]) > 10 and t["max_lateral_error"] >= t["mean_lateral_error"] >= 0
    assert main(["plan", str(data_path("u-trap.yaml")), "--track", "stanley", "--track-speed", "0"]) == 2
    assert capsys.readouterr().err.startswith("hybridplan: error: --track-speed: must be a finite number in (0, 100]")
