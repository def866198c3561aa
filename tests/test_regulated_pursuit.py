"""Regulated Pure Pursuit: slower on tight arcs and beside obstacles, by Nav2's formulas; stops before an obstacle."""

import math

import numpy as np
import pytest

import hybridplan as hp
from hybridplan.driving.controllers import GAINS
from hybridplan.driving.tracking import track
from hybridplan.world.collision import CollisionModel, Footprint
from hybridplan.world.grid import GridMap
from hybridplan.world.vehicle import Vehicle

RPP = "regulated-pure-pursuit"
CAR = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=0.5)
R_REG = GAINS[RPP]["regulated_linear_scaling_min_radius"][0]      # 3 m
V_MIN = GAINS[RPP]["regulated_linear_scaling_min_speed"][0]       # 0.25 m/s
COST_DIST = GAINS[RPP]["cost_scaling_dist"][0]                    # 0.6 m


def arc(R, turn, n=600):
    t = np.linspace(0.0, turn, n)
    return np.column_stack([R * np.sin(t), R - R * np.cos(t)])    # from the origin, heading +x, turning left


def mid_arc_speed(run, R, turn):
    """The speeds over the arc's middle third, where the car has settled (by its polar angle about the centre)."""
    xy = run["trajectory"][:, :2]
    polar = np.unwrap(np.arctan2(xy[:, 0], R - xy[:, 1]))
    mid = (polar > turn / 3) & (polar < 2 * turn / 3)
    assert mid.sum() > 20
    return np.abs(run["velocity"][mid])


@pytest.mark.parametrize("R", [2.4, 2.8])
def test_slower_on_a_tight_arc_by_the_formula(R):
    """Below the regulation radius the speed is v R / R_reg (R the commanded radius: on a circle the car can
    drive, pure pursuit commands the circle itself)."""
    turn = 1.5 * math.pi
    run = track(arc(R, turn), CAR, controller=RPP, speed=1.0)
    assert run["reached"]
    v = mid_arc_speed(run, R, turn)
    assert np.allclose(v, 1.0 * R / R_REG, rtol=0.01), (v.min(), v.max())
    assert run["min_speed"] < 0.1      # (the slow approach to the goal: Nav2's min_approach_linear_velocity)
    # a wide arc (R > R_reg) and the same tight arc for pure pursuit: the cruise speed
    wide = track(arc(5.0, turn), CAR, controller=RPP, speed=1.0)
    assert np.allclose(mid_arc_speed(wide, 5.0, turn), 1.0)
    assert np.allclose(np.abs(track(arc(R, turn), CAR, speed=1.0)["velocity"]), 1.0)


def test_the_curvature_regulation_has_a_floor():
    turn = math.pi
    run = track(arc(2.4, turn), CAR, controller=RPP, speed=1.0, regulated_linear_scaling_min_radius=20.0)
    assert np.allclose(mid_arc_speed(run, 2.4, turn), V_MIN)     # 2.4 / 20 = 0.12, raised to the 0.25 floor
    off = track(arc(2.4, turn), CAR, controller=RPP, speed=1.0, regulated_linear_scaling_min_radius=0.0)
    assert np.allclose(mid_arc_speed(off, 2.4, turn), 1.0)       # 0 turns the regulation off


def corridor(wall_y=None, blocks=()):
    """A 30 m x 12 m map at 0.1 m, walled border; a wall of cells from ``wall_y`` up to y = 12, and blocks
    ``(x0, x1, y0, y1)``."""
    occ = np.zeros((120, 300), dtype=bool)
    if wall_y is not None:
        occ[int(round(wall_y / 0.1)):, :] = True
    for x0, x1, y0, y1 in blocks:
        occ[int(round(y0 / 0.1)):int(round(y1 / 0.1)), int(round(x0 / 0.1)):int(round(x1 / 0.1))] = True
    return GridMap(occ, resolution=0.1, border="wall")


STRAIGHT = np.column_stack([np.linspace(2.0, 26.0, 241), np.full(241, 5.0)])


def test_slower_beside_a_wall_than_in_the_open():
    open_ground = CollisionModel(corridor(), CAR.footprint)
    walled = CollisionModel(corridor(wall_y=5.8), CAR.footprint)   # the disc's edge 0.3 m from the wall
    free = track(STRAIGHT, CAR, controller=RPP, collision=open_ground)
    near = track(STRAIGHT, CAR, controller=RPP, collision=walled)
    assert free["reached"] and near["reached"] and not near["collided"]
    cruise = (STRAIGHT[:, 0].min() + 4 < free["trajectory"][:, 0]) & (free["trajectory"][:, 0] < 20)
    assert np.allclose(np.abs(free["velocity"][cruise]), 1.0)
    beside = (STRAIGHT[:, 0].min() + 4 < near["trajectory"][:, 0]) & (near["trajectory"][:, 0] < 20)
    c = near["footprint_clearance"][beside]
    assert np.allclose(c, 0.3, atol=1e-6)                          # the collision model's clearance
    # speed = v * cost_scaling_gain * c / cost_scaling_dist = 0.5 m/s
    assert np.allclose(np.abs(near["velocity"][beside]), 1.0 * c / COST_DIST, rtol=1e-6)
    assert near["time_s"] > free["time_s"] + 15
    assert near["min_footprint_clearance"] == pytest.approx(0.3, abs=1e-6)
    # in the open the loop asks the collision model now and then (its lower bound on the clearance stands for
    # metres), beside the wall at every step
    steps = len(near["trajectory"])
    assert free["world_questions"] <= 20 and near["world_questions"] > 0.9 * steps


def test_the_lookahead_check_stops_the_car_before_an_obstacle():
    grid = corridor(blocks=[(14.0, 14.5, 3.0, 7.0)])                   # a wall across the path at x = 14
    model = CollisionModel(grid, CAR.footprint)
    run = track(STRAIGHT, CAR, controller=RPP, collision=model)
    assert run["outcome"] == "blocked" and run["blocked"] and not run["collided"] and not run["reached"]
    assert run["velocity"][-1] == 0.0                                   # at rest ...
    assert run["stopped_at"][0] < 14.0 - CAR.radius                     # ... short of the wall
    assert run["min_footprint_clearance"] > 0 and model.free([run["stopped_at"]])[0]
    assert not model.free([run["blocked_at"]])[0]                       # the arc pose that would have hit it
    assert run["blocked_at"][0] > run["stopped_at"][0]
    # the same path, blind: pure pursuit drives into it
    blind = track(STRAIGHT, CAR, collision=model)
    assert blind["outcome"] == "collided" and blind["first_collision"][0] > run["stopped_at"][0]
    # and so does Regulated Pure Pursuit with its collision check off
    off = track(STRAIGHT, CAR, controller=RPP, collision=model, max_allowed_time_to_collision_up_to_carrot=0)
    assert off["outcome"] == "collided"
    # a larger margin in the model stops it earlier: the model given is the one asked
    wide = track(STRAIGHT, CAR, controller=RPP, collision=CollisionModel(grid, CAR.footprint, margin=1.0))
    assert wide["outcome"] == "blocked" and wide["stopped_at"][0] < run["stopped_at"][0] - 0.5


def test_a_rectangular_car_stops_before_a_post():
    box = Vehicle.from_dict({"model": "ackermann", "wheelbase": 2.5, "max_steer_deg": 35, "length": 4.0,
                             "width": 1.8, "rear_overhang": 0.8})
    grid = corridor(blocks=[(15.0, 15.3, 5.6, 5.9)])                   # a post the body's corner would clip
    model = CollisionModel(grid, box.footprint)
    run = track(STRAIGHT, box, controller=RPP, collision=model)
    assert run["outcome"] == "blocked" and run["min_footprint_clearance"] > 0
    assert run["stopped_at"][0] + 3.2 < 15.0                            # the body's front (3.2 m ahead) short of it


def test_slows_to_a_cusp_and_to_the_goal():
    back = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True})
    pts = np.array([[0.0, 0.0], [8.0, 0.0], [0.0, 0.001]])
    run = track(pts, back, controller=RPP, speed=1.0)
    assert run["reached"] and run["cusps_passed"] == 1
    x, v = run["trajectory"][:, 0], np.abs(run["velocity"])
    d_app = GAINS[RPP]["approach_velocity_scaling_dist"][0]
    v_app = GAINS[RPP]["min_approach_linear_velocity"][0]
    for end, sign in ((8.0, 1), (0.0, -1)):
        near = (run["direction"] == sign) & (np.abs(x - end) < d_app) & (np.abs(x - end) > 0.05)
        bound = np.maximum(1.0 * np.abs(x - end) / d_app, v_app) + 0.13     # + one step of 2.5 m/s^2 braking
        assert near.sum() > 5 and np.all(v[near] <= bound[near])
    assert v[0] == 0.0 and v.max() == pytest.approx(1.0)                   # from rest, up to the cruise speed


def test_utrap_real_map_path_blocked_not_collided():
    scene = hp.load_scene(hp.data_path("u-trap.yaml"))
    car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=scene.robot_radius)
    real = hp.plan(scene, "astar", dilation=0.0)          # hugs the walls: the disc would touch them
    model = CollisionModel.of_scene(scene, car.footprint)
    run = track(real.points, car, controller=RPP, collision=model)
    assert run["outcome"] == "blocked" and run["min_footprint_clearance"] > 0
    assert track(real.points, car, collision=model)["outcome"] == "collided"
    disc = CollisionModel.of_scene(scene, Footprint.disc(scene.robot_radius))
    assert track(real.points, car, controller=RPP, clearance_fn=scene.clearance)["stopped_at"] == \
        track(real.points, car, controller=RPP, collision=disc)["stopped_at"]   # the older argument agrees


def test_plan_track_regulated_on_the_command_line(capsys):
    import json

    from hybridplan.cli import main

    scene = str(hp.data_path("pythonrobotics-60m.yaml"))          # PythonRobotics' car, which may reverse
    assert main(["plan", scene, "--planner", "hybrid-astar", "--track", RPP, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    t = out["tracking"]
    assert t["controller"] == RPP and t["reached"] and not t["collided"] and not t["blocked"]
    assert t["cusps_passed"] == t["cusps"] and t["reverse_m"] >= 0 and t["min_footprint_clearance"] > 0
    assert t["trajectory_columns"] == ["x", "y", "heading", "velocity", "direction"]
    rows = np.array(t["trajectory"])
    assert rows.shape[1] == 5 and np.all(rows[:, 3] * rows[:, 4] >= 0)   # the speed's sign is the direction's
    assert t["stopped_at"] == pytest.approx(rows[-1, :3].tolist(), abs=1e-6)
    assert t["gains"]["cost_scaling_dist"] == COST_DIST
    assert sum(p["length"] for p in t["pieces"]) == pytest.approx(out["length"], rel=1e-4)   # the pieces: the path
    assert len(t["pieces"]) == t["cusps"] + 1 and len(t["cusp_stops"]) == t["cusps_passed"]
    assert main(["plan", scene, "--planner", "hybrid-astar", "--track", RPP, "--track-gain", "cost_scaling_dist=2",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["tracking"]["gains"]["cost_scaling_dist"] == 2.0
    for bad, where in ((["--track-gain", "cost_scaling_dist=-1"], "--track-gain: cost_scaling_dist"),
                       (["--track-gain", "gain=1"], "--track-gain: 'gain' is a gain of another controller"),
                       (["--track-gain", "nonsense"], "--track-gain: expected NAME=V")):
        assert main(["plan", scene, "--planner", "hybrid-astar", "--track", RPP, *bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"hybridplan: error: {where}") and err.count("\n") == 1, err


def test_reverses_into_a_bay_without_a_false_stop():
    """A 4.0 m x 1.8 m car backs into a 3 m bay between two parked cars, its tail 0.6 m from the kerb at the end:
    the look-ahead arc is checked no farther than the path's end, so the kerb behind the goal does not stop it."""
    from hybridplan.driving.tracking import bicycle_step

    car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 2.5, "max_steer_deg": 35, "reverse": True,
                             "length": 4.0, "width": 1.8, "rear_overhang": 0.8})
    occ = np.zeros((400, 600), dtype=bool)                 # 30 m x 20 m at 5 cm, walled
    occ[:100, 252:300] = occ[:100, 360:408] = True          # parked cars: x 12.6-15.0 and 18.0-20.4, y 0-5
    model = CollisionModel(GridMap(occ, resolution=0.05, border="wall"), car.footprint)
    x, y, th = 16.5, 1.4, math.pi / 2                       # in the bay, nose out
    out = [(x, y, th)]
    radius = 1.3 * car.min_turning_radius
    for length, kappa in ((3.0, 0.0), (radius * math.pi / 2, -1 / radius), (2.5, 0.0)):   # the way out of it
        for _ in range(int(math.ceil(length / 0.05))):
            x, y, th = bicycle_step(x, y, th, kappa, length / math.ceil(length / 0.05), 1.0)
            out.append((x, y, th))
    back = np.array(out[::-1])                              # so backing in is the way out, reversed
    lead = np.column_stack([np.linspace(back[0, 0] - 10, back[0, 0], 201), np.full(201, back[0, 1]), np.zeros(201)])
    poses = np.vstack([lead, back[1:]])
    dirs = np.r_[np.ones(len(lead)), -np.ones(len(back) - 1)]
    assert model.free(poses).all() and model.min_clearance(poses) == pytest.approx(0.54, abs=0.01)
    run = track(poses[:, :2], car, controller=RPP, headings=poses[:, 2], directions=dirs, collision=model)
    assert run["outcome"] == "reached" and run["cusps_passed"] == 1
    assert run["min_footprint_clearance"] > 0.4 and run["max_lateral_error"] < 0.1
    assert run["reverse_m"] == pytest.approx(3.0 + radius * math.pi / 2 + 2.5, rel=0.02)


def test_follows_a_path_that_grazes_two_posts():
    """A Dubins path (L+S+L+) with a post just inside each turn, 6 cm from the footprint, as Hybrid A*'s paths
    keep 6-10 cm in the issue's yard: Regulated Pure Pursuit (look-ahead 0.3-0.9 m, slower near the posts) stays
    off them; pure pursuit (2 m look-ahead) and Stanley cut into the turns and touch."""
    from hybridplan.planners.car_paths import dubins_path

    car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.0, "max_steer_deg": 30}, radius=0.4)
    s = dubins_path((2.0, 2.0, 0.0), (12.0, 9.0, math.pi / 2), 1.2 * car.min_turning_radius).sample(0.05)
    pts, h = np.column_stack([s["x"], s["y"]]), np.unwrap(s["heading"])
    occ = np.zeros((240, 320), dtype=bool)                  # 16 m x 12 m at 5 cm
    turning = np.flatnonzero(np.abs(np.diff(h)) > 1e-6)
    for k0 in (turning[0], turning[np.flatnonzero(np.diff(turning) > 1)[0] + 1]):   # each turn's start
        k = k0 + 8
        side = np.sign(h[k + 1] - h[k])                      # towards the turn's centre
        cx, cy = pts[k] + 0.6 * side * np.array([-math.sin(h[k]), math.cos(h[k])])
        occ[int(cy / 0.05) - 2:int(cy / 0.05) + 2, int(cx / 0.05) - 2:int(cx / 0.05) + 2] = True   # a 20 cm post
    model = CollisionModel(GridMap(occ, resolution=0.05, border="wall"), car.footprint)
    poses = np.column_stack([pts, h])
    assert model.free(poses).all() and model.min_clearance(poses) == pytest.approx(0.062, abs=0.005)
    run = track(pts, car, controller=RPP, headings=h, collision=model)
    assert run["reached"] and run["min_footprint_clearance"] > 0.03 and run["max_lateral_error"] < 0.05
    for controller in ("pure-pursuit", "stanley"):
        assert track(pts, car, controller=controller, headings=h, collision=model)["outcome"] == "collided"
