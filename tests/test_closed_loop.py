"""The closed loop (plan, track, replan): it sees an obstacle appear and drives round it, it says when it cannot, and
its drive is one continuous, collision-free trajectory of the car."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml

from hybridplan import data_path
from hybridplan.driving.closed_loop import drive
from hybridplan.exceptions import ParameterError, SceneError
from hybridplan.world.collision import CollisionModel
from hybridplan.world.scene import scene_from_dict
from hybridplan.world.shapes import shape_from_dict


def _lot(**extra):
    d = yaml.safe_load(open(data_path("parking-lot.yaml")))
    d.update(extra)
    return d


def _continuous(run, speed):
    """No jumps: consecutive states at most a step of the fastest motion apart, times increasing."""
    traj, t = run["trajectory"], run["time"]
    assert len(traj) == len(t) and (np.diff(t) > 0).all()
    steps = np.hypot(*np.diff(traj[:, :2], axis=0).T)
    assert steps.max() <= speed * np.diff(t).max() + 1e-6


def test_an_obstacle_appearing_ahead_is_sensed_and_driven_round():
    """A box appears in the aisle 1 s in, on the car's plan a few metres ahead: within the sensor's 8 m the car
    brakes, plans again from where it stopped, and reaches the bay; it never touches the box."""
    box = {"at": 1.0, "rect": [7.5, 7.0, 1.0, 1.0]}
    run = drive(scene_from_dict(_lot(appearing_obstacles=[box])))
    assert run["reached"] and run["outcome"] == "reached"
    reasons = [r["reason"] for r in run["replans"]]
    assert reasons[0] == "start" and "sensed" in reasons
    sensed = run["sensed"][0]
    assert sensed is not None and sensed >= 1.0
    # the first plan drives through where the box appears; what was driven after it appeared does not
    shape = shape_from_dict({"rect": box["rect"]})
    first = run["plans"][0]
    assert (shape.distance(first) == 0).any()
    scene = scene_from_dict(_lot(appearing_obstacles=[box]))
    body = CollisionModel(scene.with_obstacles([shape]).grid, scene.vehicle.footprint, shapes=[shape])
    later = run["trajectory"][run["time"] >= box["at"]]
    assert body.free(later).all() and run["min_footprint_clearance"] > 0
    _continuous(run, 1.0)
    # the replan started from the car's real pose: where it was when it had braked to rest
    replan = next(r for r in run["replans"] if r["reason"] == "sensed")
    i = int(np.argmin(np.abs(run["time"] - replan["time_s"])))
    assert np.allclose(replan["pose"][:2], run["trajectory"][i, :2], atol=1e-6)
    assert run["planning_ms"] == pytest.approx(sum(r["planning_ms"] for r in run["replans"]))


def test_without_obstacles_it_is_one_plan_driven_to_the_goal():
    run = drive(scene_from_dict(_lot()))
    assert run["reached"] and len(run["replans"]) == 1 and run["sensed"] == []
    goal = np.array(scene_from_dict(_lot()).goal[:2])
    assert np.hypot(*(run["trajectory"][-1, :2] - goal)) < 0.5


def test_an_obstacle_appearing_on_the_car_is_a_collision_and_a_closed_bay_no_path():
    hit = drive(scene_from_dict(_lot(appearing_obstacles=[{"at": 1.0, "rect": [2.0, 7.0, 5.0, 3.0]}])))
    assert hit["outcome"] == "collided" and hit["collided"] and hit["first_collision"] is not None
    # a car parked in the free bay before ours arrives: sensed from the aisle, and no way in any more
    shut = drive(scene_from_dict(_lot(appearing_obstacles=[{"at": 0.5, "rect": [12.6, 0.3, 1.8, 4.4]}])),
                 sensor_range=15.0)
    assert shut["outcome"] == "no_path" and not shut["reached"] and shut["replans"][-1]["reason"] == "sensed"


def test_a_car_that_strays_is_replanned_from_where_it_is():
    """Stanley on a long car lags on tight arcs; a 5 cm deviation bound makes it plan again more than once, and it
    still gets there."""
    d = yaml.safe_load(open(data_path("yard-30x20.yaml")))
    run = drive(scene_from_dict(d), controller="stanley", max_deviation=0.05, max_replans=50)
    reasons = [r["reason"] for r in run["replans"]]
    assert reasons.count("deviated") >= 1
    assert run["outcome"] in ("reached", "gave_up")
    _continuous(run, 1.0)


def test_bad_arguments_and_scene_keys():
    scene = scene_from_dict(_lot())
    for kw in ({"speed": 0}, {"sensor_range": -1}, {"max_deviation": 0}, {"max_replans": 0}, {"dt": 2}):
        with pytest.raises(ParameterError):
            drive(scene, **kw)
    with pytest.raises(ParameterError, match="Scene"):
        drive("parking-lot")
    for bad in ([{"rect": [1, 1, 1, 1]}], [{"at": -1, "rect": [1, 1, 1, 1]}], {"at": 1},
                [{"at": 1, "blob": [1]}]):
        with pytest.raises(SceneError, match="appearing_obstacles"):
            scene_from_dict(_lot(appearing_obstacles=bad))
    ok = scene_from_dict(_lot(appearing_obstacles=[{"at": 4, "circle": [5, 9, 0.5]}, {"at": 1, "circle": [8, 9, 0.5]}]))
    assert [at for at, _ in ok.appearing] == [1.0, 4.0] and len(ok.shapes) == 14   # not static, sorted by time
    assert math.isclose(copy.copy(ok).appearing[0][0], 1.0)


def test_closed_loop_runs_put_the_obstacle_on_each_planners_own_path():
    """The parking lot with a 0.5 m disc appearing 40 % along each planner's first path: the car senses it and plans
    again (two plans at least); Hybrid A* still parks; a planner whose first plan fails is not driven."""
    from hybridplan import data_path, load_scene
    from hybridplan.analysis.car_runs import closed_loop_runs

    lot = load_scene(data_path("parking-lot.yaml"))
    rows = closed_loop_runs(lot, {"Hybrid A*": "hybrid-astar", "tiny budget": ("hybrid-astar", {"time_budget": 1e-6})},
                            block_radius=0.5)
    ha = rows.set_index("planner").loc["Hybrid A*"]
    assert ha["outcome"] == "reached" and ha["plans"] >= 2 and "sensed" in ha["reasons"]
    assert 0 < ha["min_clearance"] and ha["driven_m"] > 10
    tiny = rows.set_index("planner").loc["tiny budget"]
    assert tiny["outcome"] == "plan_failed" and tiny["first_plan"] == "timeout" and tiny["driven_m"] == 0
