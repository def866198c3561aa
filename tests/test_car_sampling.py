"""Car-like sampling baselines (OMPL's Dubins and Reeds-Shepp spaces): against OMPL's own optimum, the car's
curvature limit, the given headings, the dilated obstacles; seeded repeats; refusals."""

from __future__ import annotations

import dataclasses
import inspect
import math

import numpy as np
import pytest

from hybridplan import data_path, load_scene, plan
from hybridplan.driving.feasibility import feasibility
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.paths import sample_polyline
from hybridplan.planners import PLANNERS, Problem
from hybridplan.planners.car_sampling import ANY_HEADINGS, car_plan, motion_directions
from hybridplan.world.grid import GridMap
from hybridplan.world.vehicle import Vehicle

R = 2.0
EMPTY = GridMap(np.zeros((20, 30), dtype=bool))
CAR = Vehicle.from_dict({"model": "ackermann", "min_turning_radius": R, "reverse": True}, radius=0.5)
NAMES = ("dubins-rrtstar", "dubins-rrtconnect", "reeds-shepp-rrtstar")
RUNS = {"dubins-rrtstar": ("rrtstar", "dubins"), "dubins-rrtconnect": ("rrtconnect", "dubins"),
        "reeds-shepp-rrtstar": ("rrtstar", "reeds-shepp")}


def oracle(space: str, a, b, radius: float = R) -> float:
    """OMPL's shortest Dubins / Reeds-Shepp length between two poses: a car's optimum on an empty plane."""
    import ompl.base as ob
    sp = ob.DubinsStateSpace(radius, False) if space == "dubins" else ob.ReedsSheppStateSpace(radius)
    s, g = sp.allocState(), sp.allocState()
    for st, p in ((s, a), (g, b)):
        st.setX(p[0])
        st.setY(p[1])
        st.setYaw(p[2])
    return sp.distance(s, g)


def wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def curvature(pts):
    """The circle through each three consecutive samples: 4 * area / (product of the sides)."""
    p0, p1, p2 = pts[:-2], pts[1:-1], pts[2:]
    cross = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    sides = (np.hypot(*(p1 - p0).T) * np.hypot(*(p2 - p1).T) * np.hypot(*(p2 - p0).T))
    return 2 * np.abs(cross) / sides   # |cross| is twice the area


def run(name, a, b, grid=EMPTY, **kw):
    planner, space = RUNS[name]
    kw.setdefault("iterations", 200)
    return car_plan(grid, a, b, planner, turning_radius=R, space=space, **kw)


def poses(n, seed=0):
    rng = np.random.default_rng(seed)
    return [((*rng.uniform((6, 6), (24, 14)), rng.uniform(-3, 3)), (*rng.uniform((6, 6), (24, 14)), rng.uniform(-3, 3)))
            for _ in range(n)]


@pytest.mark.parametrize("a,b", poses(3))
def test_no_path_beats_ompls_optimum_and_reeds_shepp_is_never_longer(a, b):
    for name in NAMES:
        res = run(name, a, b)
        space = RUNS[name][1]
        assert res.reached, name
        assert res.length >= oracle(space, a, b) - 1e-6, name
        # the samples lie on the curve: their polyline is as long as it, less the chords' shortening
        assert res.length * (1 - 2e-3) <= res.info["samples_length"] <= res.length + 1e-9, name
        assert res.info["space"] == space and res.info["turning_radius"] == R
    # a Reeds-Shepp car may do all a Dubins car does, and back up too
    assert oracle("reeds-shepp", a, b) <= oracle("dubins", a, b) + 1e-9


def test_straight_ahead_and_straight_back():
    """Goals within one RRT* step (OMPL's range) of the start, straight ahead or behind: RRT* finds the optimum."""
    ahead = ((10.0, 10.0, 0.0), (16.0, 10.0, 0.0))
    for name in ("dubins-rrtstar", "reeds-shepp-rrtstar"):
        res = run(name, *ahead)
        assert res.length == pytest.approx(6.0, abs=1e-6) and np.allclose(res.points[:, 1], 10.0), name
        assert (res.arrays["direction"] == 1).all()
    behind = ((16.0, 10.0, 0.0), (10.0, 10.0, 0.0))   # the goal 6 m straight behind the car
    rs = run("reeds-shepp-rrtstar", *behind)
    assert rs.length == pytest.approx(6.0, abs=1e-6) and (rs.arrays["direction"] == -1).all()
    assert rs.info["cusps"] == 0
    dub = run("dubins-rrtstar", *behind)
    assert (dub.arrays["direction"] == 1).all() and dub.length >= oracle("dubins", *behind) - 1e-6
    assert dub.length > 6.0 + math.pi * R   # forward only: it has to turn round


@pytest.mark.parametrize("name", NAMES)
def test_curvature_stays_within_the_turning_radius(name):
    a, b = (6.0, 6.0, 0.5), (22.0, 12.0, -2.5)
    res = run(name, a, b)
    assert res.reached
    d = res.arrays["direction"]
    # Menger curvature, leaving out the triples that straddle a cusp (there the car stops and turns back)
    k = curvature(res.points)
    straddles = (d[:-2] != d[1:-1]) | (d[1:-1] != d[2:])
    assert k[~straddles].max() <= (1 / R) * (1 + 1e-3)
    report = feasibility(res.points, CAR, kind="samples", headings=res.arrays["heading"])
    assert report["feasible"] and report["violations"] == 0 and report["cusps"] == res.info["cusps"]
    assert report["max_curvature"] <= (1 / R) * (1 + 1e-3)
    if RUNS[name][1] == "dubins":
        assert res.info["cusps"] == 0 and not res.info["has_cusps"] and (d == 1).all()
        forward_only = dataclasses.replace(CAR, reverse=False)
        assert feasibility(res.points, forward_only, kind="samples", headings=res.arrays["heading"])["feasible"]


@pytest.mark.parametrize("name", NAMES)
def test_headings_follow_the_motion(name):
    res = run(name, (6.0, 6.0, 0.5), (22.0, 12.0, -2.5))
    pts, h, d = res.points, res.arrays["heading"], res.arrays["direction"]
    chord = np.arctan2(*np.diff(pts, axis=0).T[::-1])
    step = np.hypot(*np.diff(pts, axis=0).T)
    # forward, the chord points along the heading; backward, against it; off by at most half the arc's turn
    off = np.abs(wrap(chord + np.where(d[:-1] < 0, math.pi, 0.0) - h[:-1]))
    assert off.max() <= step.max() / (2 * R) + 1e-6
    assert step.max() <= min(EMPTY.resolution, R) / 4 + 1e-9
    assert len(h) == len(pts) == len(d)


def test_reeds_shepp_cusps_are_samples_of_their_own():
    """Parallel parking: 3 m to the side, same heading; the car stops at each cusp, and a sample sits there."""
    a, b = (10.0, 8.0, 0.0), (10.0, 11.0, 0.0)
    res = run("reeds-shepp-rrtstar", a, b, iterations=300)
    assert res.reached and res.info["has_cusps"] and res.info["cusps"] >= 1
    assert res.length >= oracle("reeds-shepp", a, b) - 1e-6
    assert res.info["samples_length"] == pytest.approx(res.length, rel=2e-3)  # no chord cut across a cusp
    assert motion_directions(res.points, res.arrays["heading"]).tolist() == res.arrays["direction"].tolist()


def test_start_and_goal_poses():
    a, b = (6.0, 6.0, 0.5), (22.0, 12.0, -2.5)
    for name in NAMES:
        res = run(name, a, b)
        assert np.allclose(res.points[0], a[:2]) and np.allclose(res.points[-1], b[:2]), name
        assert res.arrays["heading"][0] == pytest.approx(a[2]) and res.arrays["heading"][-1] == pytest.approx(b[2])
        assert res.info["goal_heading_given"]
    # headings that need wrapping into [-pi, pi): pi itself and beyond
    res = run("reeds-shepp-rrtstar", (6.0, 6.0, math.pi), (20.0, 10.0, 3 * math.pi / 2))
    assert res.reached and wrap(res.arrays["heading"][-1] - 3 * math.pi / 2) == pytest.approx(0, abs=1e-9)


def test_missing_headings():
    a, b = (6.0, 6.0), (20.0, 13.0)
    bearing = math.atan2(b[1] - a[1], b[0] - a[0])
    for name in NAMES:
        res = run(name, a, b)
        assert res.reached and res.info["start_heading"] == pytest.approx(bearing)   # the start faces the goal
        assert res.arrays["heading"][0] == pytest.approx(bearing) and not res.info["goal_heading_given"]
        # the goal is reached at one of the evenly spaced headings, counted from the same bearing
        k = (res.arrays["heading"][-1] - bearing) / (2 * math.pi / ANY_HEADINGS)
        assert k == pytest.approx(round(k), abs=1e-9)
        assert res.length >= min(oracle(RUNS[name][1], (*a, bearing), (*b, h))
                                 for h in np.linspace(-math.pi, math.pi, 720)) - 1e-3


def walls():
    occ = np.zeros((24, 36), dtype=bool)
    occ[0:15, 12:14] = True
    occ[9:24, 22:24] = True
    return GridMap(occ)


@pytest.mark.parametrize("name", NAMES)
def test_seeded_runs_repeat_and_seeds_differ(name):
    grid, a, b = walls(), (4.0, 4.0, math.pi / 2), (32.0, 20.0, math.pi / 2)
    its = {"dubins-rrtstar": 400, "dubins-rrtconnect": 2000, "reeds-shepp-rrtstar": 250}[name]
    one, two = run(name, a, b, grid, seed=3, iterations=its), run(name, a, b, grid, seed=3, iterations=its)
    other = run(name, a, b, grid, seed=4, iterations=its)
    assert one.reached and other.reached
    assert np.array_equal(one.points, two.points) and one.length == two.length and one.expanded == two.expanded
    assert one.info["seed"] == 3
    assert not (one.points.shape == other.points.shape and np.array_equal(one.points, other.points))


def test_no_slipping_between_cells_that_touch_at_a_corner():
    occ = np.zeros((20, 20), dtype=bool)
    occ[:10, 10] = True   # a wall down to the middle, continued one column over: the halves meet at a corner
    occ[10:, 9] = True
    grid = GridMap(occ)
    for name in ("dubins-rrtconnect", "reeds-shepp-rrtstar"):
        res = run(name, (3.0, 3.0, 0.0), (17.0, 3.0, 0.0), grid, iterations=400)
        assert not res.reached and res.outcome == "no_path", name


def test_cluttered_maps_never_reach_the_independent_check_with_a_collision():
    rng = np.random.default_rng(5)
    occ = rng.random((30, 30)) < 0.12
    occ[2:6, 2:6] = occ[24:28, 24:28] = False
    grid = GridMap(occ)
    outcomes = [run("dubins-rrtconnect", (4.0, 4.0, 0.0), (26.0, 26.0), grid, seed=s, iterations=2000).outcome
                for s in range(1, 7)]  # OMPL seeds start at 1 (it turns 0 into 1)
    assert set(outcomes) <= {"reached", "no_path"} and "reached" in outcomes


@pytest.fixture(scope="module")
def car_trap():
    scene = load_scene(data_path("u-trap.yaml"))
    car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True},
                            radius=scene.robot_radius)
    return Problem.from_scene(dataclasses.replace(scene, vehicle=car))


@pytest.mark.parametrize("name", ["dubins-rrtstar", "reeds-shepp-rrtstar"])
def test_the_u_trap_with_a_car_through_plan(name, car_trap):
    res = plan(car_trap, name, iterations=300)
    assert res.reached and res.metrics.reached and res.metrics.effort_unit == "validity checks"
    assert res.info["turning_radius"] == pytest.approx(1.2 / math.tan(math.radians(30)))
    # the body checked, not a point on the dilated map: the disc keeps its radius from the real obstacles
    dense = sample_polyline(res.points, car_trap.grid.resolution / 50)
    assert car_trap.clearance(dense).min() >= car_trap.robot_radius - 1e-9
    assert res.metrics.min_clearance >= car_trap.robot_radius - 1e-9
    report = feasibility(res.points, car_trap.vehicle, kind="samples", headings=res.arrays["heading"],
                         clearance_fn=car_trap.clearance_fn, collision_grid=car_trap.collision_grid)
    assert report["feasible"] and report["footprint_collides"] is False
    assert res.metrics.feasible and res.feasibility["cusps"] == res.info["cusps"]   # plan()'s own report agrees
    assert res.arrays["heading"][0] == pytest.approx(car_trap.start.heading)
    explicit = plan(car_trap, name, iterations=300, turning_radius=3.0)
    assert explicit.info["turning_radius"] == 3.0 and explicit.length != res.length


def test_a_point_robot_is_refused_unless_given_a_turning_radius():
    scene = load_scene(data_path("u-trap.yaml"))   # no vehicle key: a point robot, which turns in place
    for name in NAMES:
        with pytest.raises(ParameterError, match=r"vehicle \(model 'point'\) has min_turning_radius 0"):
            plan(scene, name)
    res = plan(scene, "dubins-rrtconnect", turning_radius=2.0, iterations=2000)
    assert res.reached and res.info["turning_radius"] == 2.0


def test_bad_parameters_are_refused_before_the_call():
    scene = load_scene(data_path("u-trap.yaml"))
    for name in NAMES:
        with pytest.raises(ParameterError, match=f"planner '{name}' has no parameter 'range_'"):
            plan(scene, name, range_=3.0)
        with pytest.raises(ParameterError, match="turning_radius"):
            plan(scene, name, turning_radius=0)
        with pytest.raises(ParameterError, match="iterations"):
            plan(scene, name, iterations=0)
    with pytest.raises(ParameterError, match="turning_radius"):
        car_plan(EMPTY, (5, 5, 0), (9, 5, 0))
    with pytest.raises(ParameterError, match="space"):
        car_plan(EMPTY, (5, 5, 0), (9, 5, 0), turning_radius=R, space="dubbins")
    with pytest.raises(ParameterError, match="planner"):
        car_plan(EMPTY, (5, 5, 0), (9, 5, 0), "prm", turning_radius=R)
    with pytest.raises(InvalidEndpointError, match="goal"):
        car_plan(EMPTY, (5, 5, 0), (45, 5, 0), turning_radius=R)


def test_the_specs():
    sig = inspect.signature(car_plan).parameters
    for name in NAMES:
        spec = PLANNERS[name]
        assert (spec.family, spec.seeded, spec.path_kind, spec.effort) == ("car sampling", True, "samples",
                                                                            "validity checks")
        assert {"seed", "iterations", "check_step", "turning_radius"} <= set(spec.param_names)
        for prm in spec.params:
            assert prm.default == sig[prm.name].default, (name, prm.name)
        assert spec.param("seed").low == 1 and spec.param("iterations").low == 1  # OMPL turns seed 0 into 1
        assert spec.param("turning_radius").nullable and spec.param("check_step").nullable
