"""Potential fields and the IAPF-IA* hybrid: the traps, safety, the steering limit, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybridplan import data_path, load_scene
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.world.grid import GridMap
from hybridplan.world.dilation import dilate
from hybridplan.paths import sample_polyline
from hybridplan import Problem, plan
from hybridplan.planners.grid_search import astar
from hybridplan.planners.hybrids import nearest_free_cell
from hybridplan.planners.potential import apf, force_field, iapf
from hybridplan.planners.grid_potential import apf_grid
from hybridplan.world.scene import scene_from_dict

# The eight moves (drow, dcol) counter-clockwise from east, for checking the hybrid's A* part.
CCW = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)]


def yaml_data(name):
    import yaml

    return yaml.safe_load(data_path(f"{name}.yaml").read_text())


def scene(name):
    return load_scene(data_path(f"{name}.yaml"))


def enters_obstacle(grid: GridMap, points) -> bool:
    """Independent check: does the polyline, sampled every twentieth of a cell, touch an obstacle cell or leave the map?"""
    pts = sample_polyline(np.asarray(points), grid.resolution / 20)
    col = np.floor((pts[:, 0] - grid.origin[0]) / grid.resolution).astype(int)
    row = np.floor((pts[:, 1] - grid.origin[1]) / grid.resolution).astype(int)
    off = (row < 0) | (row >= grid.height) | (col < 0) | (col >= grid.width)
    if off.any():
        return True
    return bool(grid.occupancy[row, col].any())


# ---------------------------------------------------------------------------
# The traps: classic APF fails the way the papers say, the improved planners do not
# ---------------------------------------------------------------------------
def test_collinear_trap_stalls_classic_apf_and_iapf_escapes_by_a_virtual_target():
    s = scene("collinear")
    classic = plan(s, "apf")
    assert classic.outcome == "stalled" and not classic.reached
    # it stopped on the line, in front of the obstacle, far from the goal
    end = classic.points[-1]
    assert abs(end[1] - s.goal[1]) < 1e-6 and end[0] < 40 - 6 and classic.info["goal_distance"] > 30
    improved = plan(s, "iapf")
    assert improved.reached and np.allclose(improved.points[-1], s.goal_xy)
    vt = improved.info["virtual_targets"]
    assert len(vt) >= 1 and vt[0][1] > end[1]  # set on the robot's left when heading +x: higher y
    without = plan(s, "iapf", virtual_target=False)
    assert not without.reached  # it is the virtual target that gets the robot out


def test_u_trap_traps_apf_and_iapf_and_the_hybrid_switches_to_ia_star():
    s = scene("u-trap")
    for name in ("apf", "iapf"):
        res = plan(s, name)
        assert res.outcome in ("stalled", "oscillating"), (name, res.outcome)
        x, y = res.points[-1]
        assert 34 < x < 50 and 15 < y < 35  # inside the U
    hyb = plan(s, "iapf-ia*")
    assert hyb.reached and hyb.info["switched"] and hyb.info["switch_reason"] in ("stalled", "oscillating")
    sx, sy = hyb.info["switch_point"]
    assert 34 < sx < 50 and 15 < sy < 35
    assert not enters_obstacle(s.grid, hyb.points)


def test_hybrid_astar_part_is_a_valid_six_direction_path():
    s = scene("u-trap")
    hyb = plan(s, "iapf-ia*")
    cells = hyb.cells
    grid = s.planning_grid()
    assert not grid.occupancy[cells[:, 0], cells[:, 1]].any()
    dirs = [CCW.index((int(b[0] - a[0]), int(b[1] - a[1]))) for a, b in zip(cells[:-1], cells[1:])]
    for a, b in zip(dirs[:-1], dirs[1:]):
        assert (b - a) % 8 in (0, 1, 7, 2, 6, 4), "a +-135 degree turn in the six-direction part"
    for (r, c), d in zip(cells[:-1], dirs):
        dr, dc = CCW[d]
        if dr and dc:
            assert not grid.occupancy[r + dr, c] and not grid.occupancy[r, c + dc]


def test_gap_is_passed_on_the_real_map_and_closed_on_the_dilated_one():
    s = scene("gap")
    real = plan(s, "apf", dilation=0.0)
    assert real.reached
    dil = plan(s, "apf")
    assert dil.outcome == "stalled" and dil.points[-1][0] < 40
    # nothing gets through: the hybrid says so instead of pretending
    hyb = plan(s, "iapf-ia*")
    assert not hyb.reached and hyb.outcome == "no_path" and hyb.info["switched"]


def test_goal_next_to_an_obstacle_classic_stops_short_distance_factor_reaches():
    s = scene("goal-near-obstacle")
    classic = plan(s, "apf")
    assert not classic.reached and classic.outcome == "stalled" and classic.info["goal_distance"] > 1.0
    improved = plan(s, "iapf", theta1=None, virtual_target=False)  # the distance factor alone
    assert improved.reached
    assert not plan(s, "iapf", m_d=None, theta1=None, virtual_target=False).reached


def test_narrow_passage_classic_heading_swings_improved_does_not():
    s = scene("narrow-passage")
    classic, improved = plan(s, "apf"), plan(s, "iapf")
    assert improved.reached
    assert classic.metrics.heading_reversals >= 5 * max(improved.metrics.heading_reversals, 1)


# ---------------------------------------------------------------------------
# Safety and honesty on random scenes
# ---------------------------------------------------------------------------
@st.composite
def random_scenes(draw):
    w, h = draw(st.integers(20, 50)), draw(st.integers(15, 40))
    obstacles = []
    for _ in range(draw(st.integers(0, 8))):
        if draw(st.booleans()):
            obstacles.append({"rect": [draw(st.floats(0, w - 2)), draw(st.floats(0, h - 2)),
                                       draw(st.floats(1, 10)), draw(st.floats(1, 10))]})
        else:
            obstacles.append({"circle": [draw(st.floats(0, w)), draw(st.floats(0, h)), draw(st.floats(0.5, 6))]})
    s = scene_from_dict({"name": "random", "size": [w, h], "resolution": 1.0, "robot_radius": 0.0,
                         "obstacles": obstacles, "start": [0.5, 0.5], "goal": [1.5, 0.5]})
    free = np.argwhere(~s.grid.occupancy)
    if len(free) < 2:
        return None
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    a, b = free[rng.choice(len(free), 2, replace=False)]
    jitter = rng.uniform(0.2, 0.8, size=4)
    start = (a[1] + jitter[0], a[0] + jitter[1])
    goal = (b[1] + jitter[2], b[0] + jitter[3])
    return s, start, goal, draw(st.floats(0.0, 1.5))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(case=random_scenes(), improved=st.booleans(), k_rep=st.floats(0.0, 500.0), step=st.floats(0.1, 1.5))
def test_no_potential_field_path_enters_a_real_obstacle(case, improved, k_rep, step):
    if case is None:
        return
    s, start, goal, radius = case
    sense = dilate(s.grid, radius)
    if sense.occupancy[s.grid.world_to_cell(start)] or sense.occupancy[s.grid.world_to_cell(goal)]:
        return
    fn = iapf if improved else apf
    res = fn(sense, start, goal, collision_grid=s.grid, k_rep=k_rep, rho0=4.0, step=step, max_steps=600)
    assert not enters_obstacle(s.grid, res.points), res.outcome
    gap = math.dist(res.points[-1], goal)
    if res.reached:
        assert gap < 1e-9 and math.dist(res.points[-2], goal) <= step + 1e-9
    else:
        assert res.outcome in ("stalled", "oscillating", "collided", "max_steps")
        assert res.info["goal_distance"] > step - 1e-9


def test_steering_limit_clips_every_heading_change():
    s = scene("patrol-100x50")
    theta1 = math.radians(20)
    res = plan(s, "iapf", theta1=theta1)
    h = res.arrays["heading"]
    assert h[0] == pytest.approx(0.0)  # the vehicle starts parallel to the x axis
    turns = np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi)
    assert turns.max() <= theta1 + 1e-12
    free = plan(s, "apf")
    d = np.diff(free.points, axis=0)
    a = np.arctan2(d[:, 1], d[:, 0])
    assert np.abs((np.diff(a) + np.pi) % (2 * np.pi) - np.pi).max() > theta1  # without the limit it turns more


def test_reached_only_within_tolerance_and_max_steps_is_an_outcome():
    grid = GridMap(np.zeros((10, 100), dtype=bool))
    res = apf(grid, (1.0, 5.0), (99.0, 5.0), step=0.5, max_steps=20)
    assert res.outcome == "max_steps" and not res.reached and res.info["steps"] == 20
    assert res.points[-1][0] == pytest.approx(11.0)


# ---------------------------------------------------------------------------
# Fields, the grid variant, bad input
# ---------------------------------------------------------------------------
def test_force_far_from_obstacles_is_pure_attraction_and_repulsion_points_away():
    occ = np.zeros((30, 30), dtype=bool)
    occ[14:16, 14:16] = True
    grid = GridMap(occ)
    goal = (25.0, 25.0)
    f = force_field(grid, goal, [[2.0, 2.0], [17.5, 15.0]], k_att=2.0, k_rep=50.0, rho0=3.0)
    assert np.allclose(f[0], [2 * 23.0, 2 * 23.0])
    # 1.5 m east of the block: repulsion pushes east, more than the attraction alone would
    assert f[1][0] > 2.0 * (25.0 - 17.5)


def test_apf_grid_descends_the_potential_and_stalls_in_the_collinear_trap():
    s = scene("collinear")
    g = s.planning_grid()
    start, goal = s.endpoint_cells(g)
    res = apf_grid(g, start, goal, k_att=1.0, k_rep=2000.0, d0=6.0)
    u = res.arrays["potential"]
    vals = u[res.cells[:, 0], res.cells[:, 1]]
    assert (np.diff(vals) < 0).all()
    assert res.outcome == "stalled" and tuple(res.cells[-1]) != goal
    open_grid = GridMap(np.zeros((10, 10), dtype=bool))
    assert apf_grid(open_grid, (0, 0), (9, 7)).reached


@pytest.mark.parametrize("kwargs, match", [
    (dict(step=0.0), "step"), (dict(rho0=-1.0), "rho0"), (dict(k_att=0), "k_att"), (dict(k_rep=-1.0), "k_rep"),
    (dict(max_steps=0), "max_steps"), (dict(repulsion="all"), "repulsion"), (dict(window=1), "window"),
])
def test_bad_parameters_are_named(kwargs, match):
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    with pytest.raises(ParameterError, match=match):
        apf(grid, (1.0, 1.0), (8.0, 8.0), **kwargs)


def test_endpoints_in_obstacles_or_off_the_map_are_errors():
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True
    grid = GridMap(occ)
    with pytest.raises(InvalidEndpointError, match="start.*inside an obstacle"):
        iapf(grid, (5.5, 5.5), (8.0, 8.0))
    with pytest.raises(InvalidEndpointError, match="goal.*off the map"):
        apf(grid, (1.0, 1.0), (18.0, 8.0))
    with pytest.raises(ParameterError, match="theta1"):
        iapf(grid, (1.0, 1.0), (8.0, 8.0), theta1=-0.1)


# ---------------------------------------------------------------------------
# Paper 001's fusion
# ---------------------------------------------------------------------------
def test_fusion_leaves_the_u_trap_through_the_global_paths_inflection_points():
    s = scene("u-trap")
    res = plan(s, "astar-apf")
    assert res.reached and set(res.info["legs"]) == {"reached"}
    assert len(res.info["legs"]) == len(res.info["waypoints"]) + 1
    assert not enters_obstacle(s.grid, res.points)
    assert np.allclose(res.points[-1], s.goal_xy) and np.allclose(res.points[0], s.start_xy)
    assert not plan(s, "apf").reached  # the same APF alone stays in the trap


def test_inflection_points_are_the_turning_cells():
    from hybridplan.paths import count_turns, turning_point_indices

    s = scene("patrol-100x50")
    res = plan(s, "astar")
    idx = turning_point_indices(res.cells)
    assert len(idx) == count_turns(res.cells) == res.metrics.turning_points > 0
    assert idx.tolist() == turning_point_indices(res.points).tolist()   # cells or their centres: the same vertices
    d = np.diff(res.cells, axis=0)
    for i in idx:
        assert tuple(d[i - 1]) != tuple(d[i])


@pytest.mark.parametrize("name", ["patrol-100x50", "u-trap", "collinear", "warehouse"])
def test_potential_guided_search_keeps_further_away_and_reduces_to_astar(name):
    s = scene(name)
    base = plan(s, "astar", heuristic="euclidean")
    same = plan(s, "astar-apf-search", k_att=0.0, k_rep=0.0)
    # no potential: plain A*, as short on the grid (cell to cell: equally short grid paths may differ, and so
    # may their ends joined to the exact poses)
    assert same.info["grid_length"] == pytest.approx(base.info["grid_length"], rel=1e-9)
    for kw in ({"k_rep": 5.0}, {"k_rep": 5.0, "accumulate": True}):
        res = plan(s, "astar-apf-search", **kw)
        assert res.reached and res.info["grid_length"] >= base.info["grid_length"] - 1e-9  # A* is optimal
        assert res.metrics.min_clearance >= base.metrics.min_clearance - 1e-9


# ---------------------------------------------------------------------------
# Moving obstacles
# ---------------------------------------------------------------------------
def test_moving_disc_tracks_by_hand():
    from hybridplan.world.shapes import MovingDisc

    shuttle = MovingDisc(0.5, (0.0, 0.0), None, ((0.0, 0.0), (0.0, 4.0)), 2.0)
    pos, vel = shuttle.state([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    assert np.allclose(pos[:, 1], [0, 2, 4, 2, 0, 2]) and np.allclose(pos[:, 0], 0)
    assert vel[1, 1] == pytest.approx(2.0) and vel[3, 1] == pytest.approx(-2.0)
    straight = MovingDisc(1.0, (1.0, 2.0), (0.5, -1.0))
    pos, _ = straight.state([0.0, 2.0])
    assert np.allclose(pos, [[1, 2], [2, 0]])


@pytest.mark.parametrize("item, match", [
    ({"circle": [1, 1, 0.5]}, "exactly one of"),
    ({"circle": [1, 1, 0.5], "track": [[0, 0], [1, 1]]}, "speed"),
    ({"circle": [1, 1, -1], "velocity": [1, 0]}, "radius"),
    ({"circle": [1, 1, 1], "velocity": [1, 0], "colour": "red"}, "colour"),
])
def test_bad_moving_obstacles_are_named(item, match):
    from hybridplan.exceptions import SceneError

    with pytest.raises(SceneError, match=match):
        scene_from_dict({"size": [10, 10], "start": [1, 1], "goal": [8, 8], "moving_obstacles": [item]})


def _crossing_scene(vy):
    return scene_from_dict({"name": "crossing", "size": [40, 20], "resolution": 1.0, "start": [2.0, 10.0],
                            "goal": [38.0, 10.0],
                            "moving_obstacles": [{"circle": [20.0, 0.0, 1.0], "velocity": [0.0, vy]}]})


def test_a_robot_that_sees_a_crossing_disc_does_not_run_into_it():
    s = _crossing_scene(0.55)  # timed so that the straight line meets the disc
    g = s.planning_grid()
    blind = apf(g, s.start, s.goal, k_rep=20.0, rho0=4.0, step=0.25)
    t = blind.arrays["time"]
    centre = s.moving[0].state(t)[0]
    assert (np.hypot(*(blind.points[: len(t)] - centre).T) <= 1.0).any()  # the blind line goes through it
    seen = apf(g, s.start, s.goal, k_rep=20.0, rho0=4.0, step=0.25, moving=s.moving, sigma=2.0)
    t = seen.arrays["time"]
    centre = s.moving[0].state(t)[0]
    assert seen.outcome != "collided"
    assert (np.hypot(*(seen.points[: len(t)] - centre).T) > 1.0).all()


def test_running_into_a_moving_disc_is_the_outcome_collided():
    s = scene_from_dict({"name": "head-on", "size": [40, 20], "start": [2.0, 10.0], "goal": [38.0, 10.0],
                         "moving_obstacles": [{"circle": [30.0, 10.0, 1.0], "velocity": [-3.0, 0.0]}]})
    res = apf(s.planning_grid(), s.start, s.goal, k_rep=0.0, step=0.5, moving=s.moving)
    assert res.outcome == "collided" and not res.reached
    assert res.info["collided_with"] == "moving obstacle 0"


def test_fusion_among_moving_obstacles_reaches_without_touching_them():
    s = scene("dynamic-12m")
    res = plan(s, "astar-apf")
    assert res.reached and "collided_with" not in res.info
    p = s.extra["planner"]["astar-apf"]
    t = np.arange(len(res.points)) * p["step"] / p["speed"]
    for m in s.moving:
        assert (np.hypot(*(res.points - m.state(t)[0]).T) > m.radius).all()
    assert not enters_obstacle(s.grid, res.points)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000))
def test_hybrid_path_never_enters_the_dilated_layer(seed):
    """The IAPF part is held to the planning grid like the IA* part, so the joined path keeps the radius."""
    from hybridplan.world.random_scenes import random_scene

    scene = random_scene(seed, size=(60, 30), density=0.18, robot_radius=1.0)
    res = plan(scene, "iapf-ia*")
    assert res.reached  # every random scene is solvable and IA* finishes whatever the IAPF left
    assert not enters_obstacle(scene.planning_grid(), res.points)
    assert res.metrics.min_clearance >= scene.robot_radius - 1e-9


# ------------------------------------------------------------------ the improved APF on a car (issue 10)


def _car_scene(data, rmin=2.0):
    from hybridplan import scene_from_dict

    return scene_from_dict({**data, "vehicle": {"model": "ackermann", "min_turning_radius": rmin}})


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), rmin=st.floats(0.8, 6.0), brake=st.booleans())
def test_the_improved_apf_drives_arcs_no_tighter_than_the_car_can(seed, rmin, brake):
    from hybridplan.world.random_scenes import random_scene_dict

    s = _car_scene(random_scene_dict(seed, size=(60, 30), density=0.1), rmin)
    res = plan(s, "iapf", brake=brake)
    pts, h = res.points[: res.info["steps"] + 1], res.arrays["heading"]
    chord = np.hypot(*np.diff(pts, axis=0).T)
    dh = np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi)
    arc = np.where(dh > 1e-12, chord * (dh / 2) / np.sin(np.maximum(dh, 1e-300) / 2), chord)
    full = np.isclose(arc, 0.5, rtol=1e-6)
    if brake:   # a braking car drives eighths of a step, or stands still, and never turns standing
        eighths = arc / (0.5 / 8)
        assert np.allclose(eighths, np.round(eighths), atol=1e-6) and (arc <= 0.5 * (1 + 1e-9)).all()
        assert int((~full & (arc > 1e-12)).sum()) == res.info["braked_steps"]
        assert int((arc <= 1e-12).sum()) == res.info["stopped_steps"]
        assert (dh[arc <= 1e-12] == 0).all()
    else:       # every step an arc of one step: no turning in place
        assert full.all() and res.info["braked_steps"] == res.info["stopped_steps"] == 0
    moving = arc > 1e-12
    assert (dh[moving] / arc[moving] <= 1 / rmin * (1 + 1e-6)).all()       # ... turning no tighter than the car can
    assert res.info["turns_in_place"] == 0 and res.info["car"]
    assert res.outcome != "collided" or not brake                          # a car that can brake stops instead
    assert not enters_obstacle(s.grid, pts) or res.outcome == "collided"
    # the whole path is driven arcs: a car stops within the tolerance, it does not hop onto the goal
    from hybridplan.driving import feasibility

    assert len(res.points) == len(h)
    f = feasibility(res.points, s.vehicle, kind="samples", headings=h)
    assert f["violations"] == 0 and f["turns_in_place"] == 0 and f["cusps"] == 0
    if res.reached:
        assert math.dist(res.points[-1], s.goal[:2]) <= res.info["step"] * (1 + 1e-9)


def _wall_ahead():
    # a wall across the way at x = 20 m with the goal straight behind it: the force drives the car into the wall
    occ = np.zeros((40, 60), dtype=bool)
    occ[:, 40:42] = True
    return GridMap(occ, resolution=0.5)


@pytest.mark.parametrize("step", [0.5, 0.3])
def test_a_car_that_can_brake_stops_before_the_wall_and_one_that_cannot_hits_it(step):
    g = _wall_ahead()
    kw = dict(max_curvature=1 / 2.0, virtual_target=False, k_rep=0.0, step=step, window=20)
    hit = iapf(g, (5.0, 10.0, 0.0), (25.0, 10.0), brake=False, **kw)
    stop = iapf(g, (5.0, 10.0, 0.0), (25.0, 10.0), **kw)
    assert hit.outcome == "collided" and hit.info["collided_with"] == "static obstacle"
    assert stop.outcome == "stalled" and stop.info["stopped_steps"] >= 20 - 1 and stop.info["braked_steps"] >= 1
    assert not enters_obstacle(g, stop.points)
    # it drove up to the wall: within one eighth of a step of the last free cell's edge (x = 20 m)
    assert 20.0 - step / 8 - 1e-9 <= stop.points[:, 0].max() < 20.0
    # ... and goes on when the goal moves out of the wall's shadow: the same car, the goal beside the wall
    free = iapf(g, (5.0, 10.0, 0.0), (18.0, 2.0), **kw)
    assert free.reached and free.info["stopped_steps"] == 0


def test_a_car_that_may_reverse_backs_up_towards_a_goal_behind_it():
    g = GridMap(np.zeros((40, 60), dtype=bool), resolution=0.5)
    kw = dict(max_curvature=1 / 2.0, virtual_target=False, k_rep=0.0)
    back = iapf(g, (20.0, 10.0, 0.0), (5.0, 10.0), reverse=True, **kw)
    on = iapf(g, (20.0, 10.0, 0.0), (5.0, 10.0), **kw)
    assert back.reached and back.info["reversing_steps"] == back.info["steps"]   # straight back, never turned round
    assert np.allclose(back.arrays["heading"], 0.0) and back.length == pytest.approx(15.0, abs=0.5)
    assert on.reached and on.info["reversing_steps"] == 0 and on.length > back.length + 2 * math.pi   # a U-turn
    from hybridplan.driving import feasibility
    from hybridplan.world.vehicle import Vehicle

    car = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 2.0, "reverse": True}, radius=0.5)
    f = feasibility(back.points, car, kind="samples", headings=back.arrays["heading"])
    assert f["violations"] == 0 and f["turns_in_place"] == 0


def test_a_stopped_car_is_hit_by_a_disc_that_runs_onto_it():
    from hybridplan.world.shapes import MovingDisc

    g = _wall_ahead()
    disc = MovingDisc(radius=1.0, centre=(19.2, 25.0), velocity=(0.0, -1.0))     # comes down the wall's face
    res = iapf(g, (5.0, 10.0, 0.0), (25.0, 10.0), max_curvature=0.5, virtual_target=False, k_rep=0.0,
               window=400, moving=(disc,))
    assert res.outcome == "collided" and res.info["collided_with"] == "moving obstacle 0"


def test_a_point_robot_turns_in_place_and_says_how_often():
    s = scene("u-trap")
    res = plan(s, "iapf", virtual_target=False)
    pts, h = res.points[: res.info["steps"] + 1], res.arrays["heading"]
    still = np.hypot(*np.diff(pts, axis=0).T) == 0
    turned = np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi) > 1e-9
    assert res.info["turns_in_place"] == int((still & turned).sum()) > 0   # the trap's wall is ahead
    assert res.feasibility["turns_in_place"] == res.info["turns_in_place"]
    car = plan(_car_scene(yaml_data("u-trap")), "iapf", virtual_target=False)
    assert car.info["turns_in_place"] == 0 and car.info["steps_with_force_behind"] > 0


def test_the_hybrid_says_whether_its_joint_is_drivable():
    point = plan(scene("u-trap"), "iapf-ia*")
    car = plan(_car_scene(yaml_data("u-trap")), "iapf-ia*")
    for res in (point, car):
        assert res.info["switched"]
        k = res.info["apf_steps"] + 1             # the IAPF part's points, then IA*'s cells
        here, link_end, first_end = res.points[k - 1], res.points[k], res.points[k + 1]
        dirs = [res.info["switch_heading"]] + [math.atan2(*(b - a)[::-1]) for a, b in
                                               ((here, link_end), (link_end, first_end)) if np.any(b != a)]
        want = max(abs(math.degrees((b - a + math.pi) % (2 * math.pi) - math.pi)) for a, b in zip(dirs, dirs[1:]))
        assert res.info["joint_turn_deg"] == pytest.approx(want)
    assert point.info["joint_drivable"]                              # a point robot turns on the spot
    assert car.info["joint_drivable"] == (car.info["joint_turn_deg"] < 1e-6)
    assert not car.metrics.feasible                                  # IA*'s grid corners: no car drives them


def test_the_hybrids_search_starts_from_the_heading_iapf_left_the_robot_with():
    # after turns in place the robot faces away from its last step; IA*'s first move is a turn from that heading
    s = scene("u-trap")
    res = plan(s, "iapf-ia*")
    apf = plan(s, "iapf", virtual_target=False)
    step = apf.points[-1] - apf.points[-2]
    facing = apf.arrays["heading"][-1]
    assert res.info["switch_heading"] == pytest.approx(facing)
    assert abs((math.atan2(step[1], step[0]) - facing + math.pi) % (2 * math.pi) - math.pi) > math.radians(30)
    prob = Problem.from_scene(s)
    cell = nearest_free_cell(prob.grid, res.info["switch_point"])
    tail = astar(prob.grid, cell, prob.goal_cell, moves=6, heuristic="manhattan", start_heading=facing)
    np.testing.assert_array_equal(res.cells, tail.cells)


def test_motion_turn_in_place_plans_a_car_scene_as_the_paper_reads_eq_7():
    car_scene = _car_scene(yaml_data("u-trap"))
    as_car = plan(car_scene, "iapf", virtual_target=False)
    as_point = plan(car_scene, "iapf", virtual_target=False, motion="turn-in-place")
    assert as_car.info.get("car") and not as_point.info.get("car")
    assert as_car.info["turns_in_place"] == 0 < as_point.info["turns_in_place"]
    # judged for the scene's car either way: turning in place is what it cannot do
    assert as_point.feasibility["turns_in_place"] == as_point.info["turns_in_place"]
    assert not as_point.feasibility["feasible"]
    hyb = plan(car_scene, "iapf-ia*", motion="turn-in-place")
    np.testing.assert_array_equal(hyb.points, plan(scene("u-trap"), "iapf-ia*").points)


@pytest.mark.parametrize("fn", [apf, iapf])
def test_a_step_bound_beyond_the_memory_bound_is_refused_before_anything_is_allocated(fn):
    from hybridplan.planners.potential import MAX_APF_STEPS

    g = GridMap(np.zeros((20, 40), dtype=bool))
    with pytest.raises(ParameterError, match="max_steps"):
        fn(g, (2.0, 10.0), (35.0, 10.0), max_steps=10**9)
    assert fn(g, (2.0, 10.0), (35.0, 10.0), max_steps=MAX_APF_STEPS).reached


def test_hybrid_turns_on_the_spot_when_no_steered_move_leaves_its_heading():
    """Found by the test above (seed 7554): IAPF stops in a one-cell dead end facing its wall at 45 degrees.

    Under the six-direction steering rule no move leaves that (cell, heading): the free way out is a
    135-degree turn and backing up is blocked.  IA* then starts from the cell alone and says so.
    """
    from hybridplan.world.random_scenes import random_scene
    from hybridplan.planners.grid_search import astar

    scene = random_scene(7554, size=(60, 30), density=0.18, robot_radius=1.0)
    res = plan(scene, "iapf-ia*")
    grid = scene.planning_grid()
    cell = grid.world_to_cell(res.info["switch_point"])
    goal = grid.world_to_cell(scene.goal[:2])
    steered = astar(grid, cell, goal, moves=6, heuristic="manhattan", start_heading=res.info["switch_heading"])
    assert not steered.reached  # the situation the fallback is for
    assert res.reached and res.info["switch_heading_kept"] is False
    assert res.info["joint_turn_deg"] > 90  # the turn on the spot shows at the joint
    assert res.info["astar_expanded"] > 0
    assert not enters_obstacle(grid, res.points)


def test_a_step_that_clips_an_obstacle_corner_by_a_few_centimetres_collides():
    # the line y = x - 0.985 crosses the corner of cell (5, 5) for 2 cm (x from 5.985 to 6), between two samples
    # of a check every quarter cell along steps of 0.9 m: every cell a step runs through must be checked
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True
    grid = GridMap(occ)
    start, goal = (2.0, 1.015), (9.0, 8.015)
    res = apf(grid, start, goal, collision_grid=grid, k_rep=0.0, step=0.9, max_steps=100)
    assert enters_obstacle(grid, np.vstack([res.points, [goal]])) and res.outcome == "collided", res.outcome
