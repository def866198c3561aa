"""Hybrid A*: against OMPL's Reeds-Shepp and Dubins lengths on an empty map, paths whose body is collision-free
(checked independently, by probing the footprint along the exact curve), cars that fit bays a little wider than
themselves, and the planner's errors."""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

from oracles import ompl_car_distance, outline_collides
from hybridplan import data_path, load_scene, plan
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.planners import PLANNERS
from hybridplan.planners.car_paths import CarPath
from hybridplan.planners.hybrid_astar import (DEFAULTS, auto_lattice, holonomic_distance, hybrid_astar,
                                              inflation_field, primitive_set)
from hybridplan.planners.problem import Problem
from hybridplan.world.car_scenes import parking_lot
from hybridplan.world.collision import Footprint
from hybridplan.world.grid import GridMap
from hybridplan.world.random_scenes import random_scene
from hybridplan.world.scene import scene_from_dict
from hybridplan.world.vehicle import Vehicle

ob = pytest.importorskip("ompl.base")

CAR = {"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}   # paper 000's car: R = 2.078 m
R_CAR = 1.2 / math.tan(math.radians(30))
#: The discretisation bound of the lattice alone (no analytic expansion), with cells of about half the
#: turning radius: the path is at most 3 R longer than the shortest car path to where it ends.
LATTICE_EXCESS = 3.0
#: Penalties of 1: the cost of a path in the open is its length, comparable with the oracle's.
PLAIN = {"reverse_penalty": 1.0, "change_penalty": 1.0, "cost_penalty": 0.0}

ompl_length = ompl_car_distance


def random_pose_pairs(n, seed, lo, hi):
    rng = np.random.default_rng(seed)
    return [((*rng.uniform(lo, hi, 2), rng.uniform(-math.pi, math.pi)),
             (*rng.uniform(lo, hi, 2), rng.uniform(-math.pi, math.pi))) for _ in range(n)]


def end_pose(res):
    return (float(res.points[-1, 0]), float(res.points[-1, 1]), float(res.arrays["heading"][-1]))


def exact_curve(res, start, radius, step):
    """The driven curve rebuilt from the result's segments, sampled every ``step``: ``(x, y, heading)`` rows."""
    segs = res.info["segments"]
    curve = CarPath((start[0], start[1], res.info["start_heading"]), radius, "reeds-shepp",
                    tuple(t for t, _ in segs), tuple(v for _, v in segs))
    s = curve.sample(step)
    return np.column_stack([s["x"], s["y"], s["heading"]]), s


def check_body_free(grid, footprint, res, start, radius):
    """Independently of the planner's own check: at poses a 5th of a cell apart along the exact curve, a disc's
    centre keeps its radius from the obstacle squares, a polygon's edge (probed a 20th of a cell apart) touches no
    obstacle cell and holds no obstacle cell's centre; the samples end where the curve does; the curvature stays
    within 1 / R."""
    poses, s = exact_curve(res, start, radius, grid.resolution / 5)
    assert np.allclose(poses[-1, :2], res.points[-1], atol=1e-9)
    assert s["s"][-1] == pytest.approx(res.length, abs=1e-9)
    if footprint.kind == "disc":   # a disc's probe: the exact distance of the centre to the obstacle squares
        from hybridplan.world.dilation import point_clearance
        assert point_clearance(grid, poses[:, :2]).min() >= footprint.radius - 1e-9
        assert grid.on_map(grid.world_to_cell(poses[:, :2])).all()
    else:
        assert not any(outline_collides(grid, footprint, p, grid.resolution / 20) for p in poses)
    # three-point curvature 4 * area / (product of the sides), within each stretch of one direction
    p, d = res.points, res.arrays["direction"]
    a, b, c = p[:-2], p[1:-1], p[2:]
    area2 = np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    sides = np.linalg.norm(b - a, axis=1) * np.linalg.norm(c - b, axis=1) * np.linalg.norm(c - a, axis=1)
    one_way = (d[1:-1] == d[2:]) & (sides > 1e-12)
    if one_way.any():
        assert (2 * area2[one_way] / sides[one_way]).max() <= (1 + 1e-6) / radius


@pytest.mark.parametrize("reverse", [True, False])
def test_empty_map_first_analytic_expansion_is_the_oracle_path(reverse):
    grid = GridMap(np.zeros((60, 60), dtype=bool))
    for a, b in random_pose_pairs(6, 5, 25, 35):
        res = hybrid_astar(grid, a, b, R_CAR, reverse=reverse, **PLAIN)
        assert res.reached and res.info["analytic"] and res.info["lattice_primitives"] == 0
        assert res.length == pytest.approx(ompl_length(reverse, R_CAR, a, b), rel=1e-6)
        assert res.info["goal_error_m"] < 1e-9 and res.info["goal_error_rad"] < 1e-9


@pytest.mark.parametrize("reverse", [True, False])
def test_empty_map_lattice_alone_is_within_its_discretisation_bound(reverse):
    """Without analytic expansion (nor shortcuts) the path ends in the goal's lattice cell and bin, at most 3 R
    longer than the oracle's shortest path to where it ends, and never shorter."""
    grid = GridMap(np.zeros((50, 50), dtype=bool))
    for a, b in random_pose_pairs(5, 11, 15, 35):
        res = hybrid_astar(grid, a, b, R_CAR, reverse=reverse, analytic_every=0, heading_bins=72,
                           lattice_resolution=1.0, heuristic_weight=1.05, shortcuts=False, time_budget=30, **PLAIN)
        assert res.reached and not res.info["analytic"]
        end = end_pose(res)
        assert grid.world_to_cell(end[:2]) == grid.world_to_cell(b[:2])
        assert res.info["goal_error_rad"] <= math.pi / 72 + 1e-9      # half a bin
        oracle = ompl_length(reverse, R_CAR, a, end)
        assert oracle - 1e-9 <= res.length <= oracle + LATTICE_EXCESS * R_CAR


@pytest.mark.parametrize("reverse", [True, False])
def test_around_a_block_the_path_is_no_shorter_than_the_oracle_and_within_the_bound(reverse):
    """A block between start and goal stops the first shots; the path still ends exactly at the goal, no shorter
    than the obstacle-free oracle's and within the lattice's bound of it."""
    occ = np.zeros((30, 40), dtype=bool)
    occ[13:17, 18:22] = True
    grid = GridMap(occ)
    rng = np.random.default_rng(8)
    for _ in range(5):
        a = (rng.uniform(6, 12), rng.uniform(13, 17), rng.uniform(-0.4, 0.4))
        b = (rng.uniform(28, 34), rng.uniform(13, 17), rng.uniform(-0.4, 0.4))
        res = hybrid_astar(grid, a, b, R_CAR, reverse=reverse, **PLAIN)
        assert res.reached and res.info["analytic"] and res.info["lattice_primitives"] > 0
        assert res.info["goal_error_m"] < 1e-9 and res.info["goal_error_rad"] < 1e-9
        oracle = ompl_length(reverse, R_CAR, a, b)
        assert oracle - 1e-9 <= res.length <= oracle + LATTICE_EXCESS * R_CAR
        check_body_free(grid, Footprint.disc(0.0), res, a, R_CAR)


@pytest.mark.parametrize("reverse", [True, False])
@pytest.mark.parametrize("goal_heading", [None, math.pi / 2])
def test_u_trap_paths_keep_the_disc_off_the_real_obstacles(reverse, goal_heading):
    scene = load_scene(data_path("u-trap.yaml"))
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict({**CAR, "reverse": reverse}, radius=scene.robot_radius)
    goal = pb.goal.xy if goal_heading is None else (*pb.goal.xy, goal_heading)
    pb = pb.with_endpoints(pb.start.as_tuple(), goal)
    res = plan(pb, "hybrid-astar")
    assert res.reached and res.outcome == "reached" and res.metrics.effort_unit == "states"
    assert res.info["goal_error_m"] < 1e-9
    if goal_heading is not None:
        assert abs(math.remainder(res.arrays["heading"][-1] - goal_heading, 2 * math.pi)) < 1e-9
    # the U's back wall is in the way: around it, not through it; the disc, not its centre, keeps clear
    assert res.length > 85 - 10 and res.metrics.min_clearance >= scene.robot_radius - 1e-9
    assert res.feasibility["feasible"] and res.feasibility["footprint_clearance"] >= 0
    check_body_free(pb.collision_grid, pb.footprint, res, pb.start.as_tuple(), pb.vehicle.min_turning_radius)
    if not reverse:
        assert (res.arrays["direction"] == 1).all() and res.info["cusps"] == 0
        assert res.info["reverse_length"] == 0


@pytest.mark.parametrize("manoeuvre", ["reverse-in", "nose-in"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_car_fits_a_bay_1_2_m_wider_than_itself(manoeuvre, seed):
    """A random car (4-5 m long) and lot; the gap between the bay's neighbours is the car's width + 1.2 m.  Backing
    in ends facing the aisle, nose first facing away; the body never touches a parked car; and the same bay made
    narrower than the car has no way in."""
    d = parking_lot(seed, manoeuvre=manoeuvre, car=_car(seed, reverse=True))
    scene = scene_from_dict(d)
    res = plan(scene, "hybrid-astar")
    assert res.reached, res.outcome
    rep = res.feasibility
    assert rep["feasible"] and rep["footprint_collides"] is False and rep["footprint_clearance"] > 0
    pb = Problem.from_scene(scene)
    check_body_free(pb.collision_grid, pb.footprint, res, pb.start.as_tuple(), pb.vehicle.min_turning_radius)
    end_heading = res.arrays["heading"][-1]
    assert abs(math.remainder(end_heading - (math.pi / 2 if manoeuvre == "reverse-in" else -math.pi / 2),
                              2 * math.pi)) < 1e-9
    if manoeuvre == "reverse-in":  # it drives into the bay backwards
        assert res.arrays["direction"][-1] == -1 and res.info["cusps"] >= 1
    narrow = scene_from_dict(_squeezed(d))
    with pytest.raises(InvalidEndpointError):   # the goal pose itself no longer fits
        plan(narrow, "hybrid-astar")


def _car(seed, reverse):
    from hybridplan.world.car_scenes import random_car

    return random_car(seed, reverse=reverse)


def _squeezed(d):
    """The lot with the bay's two neighbours moved in until the gap is 0.1 m narrower than the car."""
    out = dict(d, obstacles=[dict(o) for o in d["obstacles"]])
    gx, width = d["goal"][0], d["vehicle"]["width"]
    for o in out["obstacles"]:
        x, y, w, h = o["rect"]
        if y < 1.0 and abs(x + w / 2 - gx) < 1.5 * (width + 1.2):
            o["rect"] = [gx + width / 2 - 0.05 if x > gx else gx - width / 2 + 0.05 - w, y, w, h]
    return out


def test_the_body_not_the_disc_decides_the_pythonrobotics_world():
    """PythonRobotics' car (4.3 m x 2.0 m, its rear axle 1.0 m from its back) in its own world, with the scene's
    robot_radius its half width: the real body's path, free by the independent probe; the same car as a disc of
    its half width cuts closer to the wall tips than the body could."""
    scene = load_scene(data_path("pythonrobotics-60m.yaml"))
    res = plan(scene, "hybrid-astar")
    assert res.reached and res.info["goal_error_m"] < 1e-9
    assert abs(math.remainder(res.arrays["heading"][-1] + math.pi / 2, 2 * math.pi)) < 1e-9
    pb = Problem.from_scene(scene)
    assert pb.footprint.kind == "rectangle" and pb.vehicle.reverse
    rep = res.feasibility
    assert rep["feasible"] and not rep["footprint_collides"], rep
    check_body_free(pb.collision_grid, pb.footprint, res, pb.start.as_tuple(), pb.vehicle.min_turning_radius)


def test_a_goal_behind_the_car_is_reached_in_reverse_unless_it_cannot_reverse():
    grid = GridMap(np.zeros((30, 40), dtype=bool))
    a, b = (25.0, 15.0, 0.0), (17.0, 15.0, 0.0)
    back = hybrid_astar(grid, a, b, R_CAR, reverse=True, reverse_penalty=1.0)
    assert back.info["word"] == "S-" and back.length == pytest.approx(8.0)
    assert (back.arrays["direction"] == -1).all()
    costly = hybrid_astar(grid, a, b, R_CAR, reverse=True, reverse_penalty=10.0)
    assert costly.info["cost"] < 10.0 * 8.0 and costly.length > 8.0
    fwd = hybrid_astar(grid, a, b, R_CAR, reverse=False)
    assert (fwd.arrays["direction"] == 1).all() and fwd.info["cusps"] == 0
    assert fwd.length == pytest.approx(ompl_length(False, R_CAR, a, b), rel=1e-6)


def test_a_tiny_time_budget_times_out():
    scene = load_scene(data_path("patrol-100x50.yaml"))
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict(CAR, radius=scene.robot_radius)
    pb = pb.with_endpoints(pb.start.as_tuple(), (*pb.goal.xy, math.pi))
    res = plan(pb, "hybrid-astar", time_budget=0.05, analytic_every=0, heading_bins=144, lattice_resolution=1.0,
               heuristic_weight=1.0)
    assert not res.reached and res.outcome == "timeout"
    assert res.expanded > 0 and res.time_ms < 1000
    res = plan(pb, "hybrid-astar", time_budget=1e-6)
    assert res.outcome == "timeout" and not res.reached


def test_no_path_says_so_in_bounded_time():
    occ = np.zeros((20, 30), dtype=bool)
    occ[:, 14:16] = True          # a wall across the map
    grid = GridMap(occ)
    res = hybrid_astar(grid, (3.0, 10.0, 0.0), (27.0, 10.0, 0.0), 2.0)
    assert not res.reached and res.outcome == "no_path" and res.expanded == 0
    # a dead-end corridor 3 m wide: a car that turns on 4 m cannot come out of it facing the exit
    occ = np.ones((20, 40), dtype=bool)
    occ[:, :20] = False
    occ[9:12, 20:36] = False
    grid = GridMap(occ)
    into = hybrid_astar(grid, (5.0, 10.5, 0.0), (33.5, 10.5, 0.0), 4.0, reverse=False)
    assert into.reached
    out = hybrid_astar(grid, (5.0, 10.5, 0.0), (33.5, 10.5, math.pi), 4.0, reverse=False, time_budget=60)
    assert not out.reached and out.outcome == "no_path" and out.expanded > 100
    assert out.time_ms < 5000    # the lattice is exhausted, not the budget
    backed_in = hybrid_astar(grid, (5.0, 10.5, 0.0), (33.5, 10.5, math.pi), 4.0, reverse=True)
    assert backed_in.reached and backed_in.info["cusps"] >= 1
    inside = backed_in.points[:, 0] > 20.0
    assert (backed_in.arrays["direction"][inside] == -1).any()   # it backs up in the corridor at some point


def test_the_registered_planner_and_its_checks():
    spec = PLANNERS["hybrid-astar"]
    assert spec.family == "car search" and spec.path_kind == "samples" and spec.effort == "states"
    assert spec.footprint
    sig = inspect.signature(hybrid_astar).parameters
    for prm in spec.params:
        assert prm.default == DEFAULTS[prm.name] == sig[prm.name].default, prm.name
    scene = load_scene(data_path("u-trap.yaml"))          # its robot is a point robot: refused by name
    with pytest.raises(ParameterError, match="'point'.*min_turning_radius 0"):
        plan(scene, "hybrid-astar")
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict(CAR, radius=scene.robot_radius)
    with pytest.raises(ParameterError, match="heading_bins"):
        plan(pb, "hybrid-astar", heading_bins=4)
    with pytest.raises(ParameterError, match="reverse_penalty"):
        plan(pb, "hybrid-astar", reverse_penalty=0.5)
    with pytest.raises(ParameterError, match="lattice_resolution"):
        plan(pb, "hybrid-astar", lattice_resolution=0.5)         # finer than the map's 1 m cells
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    with pytest.raises(ParameterError, match="turning_radius"):
        hybrid_astar(grid, (2, 2, 0), (8, 8, 0), 1e-300)         # not a car: a point that turns on nothing
    occ = np.zeros((10, 10), dtype=bool)
    occ[4, 4] = True                                           # one obstacle cell, x and y in [4, 5]
    post = GridMap(occ)
    with pytest.raises(InvalidEndpointError, match="start"):   # the body over it, the axle beside it
        hybrid_astar(post, (3.5, 4.5, 0), (8, 8, 0), 1.0, footprint=Footprint.rectangle(2.0, 1.0, 0.5))


def test_a_heading_of_1e300_is_a_heading_and_the_budget_holds():
    """A huge heading is wrapped (it used to hang the search, deaf to its budget and to Ctrl-C)."""
    grid = GridMap(np.zeros((30, 30), dtype=bool))
    res = hybrid_astar(grid, (5, 5, 1e300), (25, 25, -1e300), 2.0, time_budget=2.0)
    assert res.reached and res.time_ms < 3000
    assert abs(math.remainder(res.arrays["heading"][0] - math.remainder(1e300, 2 * math.pi), 2 * math.pi)) < 1e-9


def test_primitives_leave_their_cell_and_reach_every_heading_bin():
    for radius, res_m, bins in ((2.078, 1.0, 72), (5.0, 0.25, 72), (0.4, 1.0, 36), (3.0, 0.5, 16), (3.57, 0.66, 24)):
        types, lens, shift, _ = primitive_set(radius, res_m, bins, reverse=True)
        assert math.gcd(bins, *np.abs(shift).tolist()) == 1       # some sequence of them reaches every bin
        for ty, ln, k in zip(types, lens, shift):
            path = CarPath((0.0, 0.0, 0.0), radius, "reeds-shepp", tuple("LSR"[t] for t in ty), tuple(ln))
            x, y, th = path.end
            assert math.hypot(x, y) >= math.sqrt(2) * res_m - 1e-9      # at least a cell diagonal away
            assert abs(math.remainder(th - k * 2 * math.pi / bins, 2 * math.pi)) < 1e-9   # on its bin
            assert len(set(np.sign(ln[ln != 0]))) == 1                   # one direction per primitive


def test_the_default_lattice_follows_the_gentlest_turn():
    assert auto_lattice(0.1, 3.57, 24) == pytest.approx(2 * 3.57 * math.sin(math.pi / 24) / math.sqrt(2))
    assert auto_lattice(1.0, 2.0, 72) == 1.0     # never finer than the map
    types, lens, shift, _ = primitive_set(3.57, auto_lattice(0.1, 3.57, 24), 24, reverse=False)
    assert 1 in np.abs(shift)                    # a one-bin arc is a primitive of its own


def test_the_inflation_field_decays_from_the_body_and_stops_at_its_radius():
    occ = np.zeros((1, 12), dtype=bool)
    occ[0, 0] = True
    grid = GridMap(occ, resolution=0.5)
    f = inflation_field(grid, 1.0, 2.0, 1.5)
    d = np.arange(12) * 0.5 - 0.25   # centre to the obstacle square
    d[0] = 0.0
    want = np.where(d <= 1.0, 1.0, np.exp(-1.5 * (d - 1.0)))
    want[d - 1.0 > 2.0] = 0.0
    assert np.allclose(f[0], want)
    assert inflation_field(grid, 1.0, 2.0, 1.5) is f   # cached on the map


def test_the_holonomic_distance_is_a_cached_dijkstra():
    scipy_graph = pytest.importorskip("scipy.sparse.csgraph")
    from scipy.sparse import lil_matrix

    rng = np.random.default_rng(4)
    occ = rng.random((12, 15)) < 0.25
    occ[6, 7] = False
    grid = GridMap(occ, resolution=0.5)
    d = holonomic_distance(grid, (6, 7))
    assert holonomic_distance(grid, (6, 7)) is d
    # brute force: the same 16 moves as a sparse graph
    h, w = occ.shape
    free = lambda r, c: 0 <= r < h and 0 <= c < w and not occ[r, c]  # noqa: E731
    m = lil_matrix((h * w, h * w))
    for r in range(h):
        for c in range(w):
            if not free(r, c):
                continue
            for dr in range(-2, 3):
                for dc in range(-2, 3):
                    if (dr, dc) == (0, 0) or abs(dr) + abs(dc) > 3 or (abs(dr) == 2 and abs(dc) != 1) \
                            or (abs(dc) == 2 and abs(dr) != 1) or not free(r + dr, c + dc):
                        continue
                    cells = {(r + dr, c), (r, c + dc)} if abs(dr) == abs(dc) == 1 else (
                        {(r, c + dc // 2), (r + dr, c + dc // 2)} if abs(dc) == 2 else
                        {(r + dr // 2, c), (r + dr // 2, c + dc)}) if abs(dr) + abs(dc) > 1 else set()
                    if all(free(*q) for q in cells):
                        m[r * w + c, (r + dr) * w + c + dc] = math.hypot(dr, dc) * 0.5
    ref = scipy_graph.dijkstra(m.tocsr(), indices=6 * w + 7).reshape(h, w)
    assert np.allclose(np.where(np.isinf(ref), -1, ref), np.where(np.isinf(d), -1, d))
    # a reference point keeping 1 m from the obstacles: no cell that no point of keeps it
    inner = holonomic_distance(grid, (6, 7), inner=1.0)
    usable = np.isfinite(inner)
    assert (grid.clearance[usable] >= 1.0 - 0.5 * math.sqrt(0.5) - 1e-9).all()
    assert (inner[usable] >= d[usable] - 1e-9).all()   # fewer cells: never shorter
    # weights: a move costs its length times 1 + the smaller weight of its cells
    wt = np.full(occ.shape, 0.5)
    wt.setflags(write=False)
    heavy = holonomic_distance(grid, (6, 7), weight=wt)
    assert np.allclose(heavy[np.isfinite(d)], 1.5 * d[np.isfinite(d)])


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_random_scenes_give_drivable_paths(seed):
    scene = random_scene(seed)
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": 2.0, "reverse": True},
                                   radius=scene.robot_radius)
    pb = pb.with_endpoints((*pb.start.xy, 0.0), (*pb.goal.xy, math.pi))
    res = plan(pb, "hybrid-astar")
    assert res.reached
    assert res.feasibility["feasible"]
    check_body_free(pb.collision_grid, pb.footprint, res, pb.start.as_tuple(), 2.0)


def test_a_start_that_grazes_a_wall_by_less_than_the_sweep_margin_is_still_driven_off():
    """A forward-only car 5 cm off a wall, heading 9 degrees into it: the only way out is a turn away that first dips
    2 cm nearer the wall, less than the sweep margin (3 cm).  Refused by the grown check alone; found because a
    grown collision only means the step around it is walked finely (and the path is then free by the report)."""
    occ = np.zeros((60, 300), dtype=bool)
    occ[0, :] = True                                   # a wall along y in [0, 0.1)
    grid = GridMap(occ, resolution=0.1)
    R = 1.0 / math.tan(math.radians(30))
    start = (27.0, 0.1 + 0.4 + 0.05, math.pi + math.radians(9))
    res = hybrid_astar(grid, start, (12.0, 3.0), R, footprint=Footprint.disc(0.4), reverse=False)
    assert res.reached, res.outcome
    assert res.info["margin"] > 0.021                  # the dip is inside the margin, so the fine walk found it
    pts = np.column_stack([res.points[:, :2], res.arrays["heading"]])
    from hybridplan.world.collision import CollisionModel

    model = CollisionModel(grid, Footprint.disc(0.4))
    assert model.free(pts).all() and 0 < model.min_clearance(pts) < 0.05


@pytest.mark.parametrize("wide_gap", [True, False])
def test_the_padding_keeps_room_for_the_tracker_and_gives_way_where_there_is_none(wide_gap):
    """A wall with a gap 3 cm wider than the disc on each side, and (or not) a 2 m gap further off.  Padded by 5 cm,
    the search takes the wide gap; with no wide gap the padded search finds nothing and the bare body answers
    through the narrow one, saying so."""
    from hybridplan.world.collision import CollisionModel

    occ = np.zeros((100, 300), dtype=bool)
    occ[:, 150:152] = True
    occ[20:29, 150:152] = False            # y from 2.0 to 2.9: 3 cm to spare each side of the 0.84 m disc
    if wide_gap:
        occ[70:90, 150:152] = False
    grid = GridMap(occ, resolution=0.1, border="wall")
    disc = Footprint.disc(0.42)
    args = (grid, (5.0, 2.45, 0.0), (25.0, 2.45, 0.0), 2.0)
    padded = hybrid_astar(*args, footprint=disc, cost_penalty=0.0)
    bare = hybrid_astar(*args, footprint=disc, cost_penalty=0.0, footprint_padding=0.0)
    model = CollisionModel(grid, disc)

    def clearance(res):
        return model.min_clearance(np.column_stack([res.points[:, :2], res.arrays["heading"]]))

    assert padded.reached and bare.reached
    assert clearance(bare) < 0.05
    if wide_gap:
        assert padded.info["padding"] == 0.05 and clearance(padded) >= 0.05 - 1e-6 and padded.length > bare.length
    else:
        assert padded.info["padding"] == 0.0 and padded.info["padded_outcome"] == "no_path"
        assert clearance(padded) < 0.05
