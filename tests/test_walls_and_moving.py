"""A room's walls (``border: wall``) and the robot's body among moving discs (issue 11, T001-E12 and T001-F9)."""

import json

import numpy as np
import pytest
import yaml

from hybridplan import data_path, load_scene, plan
from hybridplan.cli import main
from hybridplan.exceptions import MapError, SceneError
from hybridplan.planners.potential import force_field
from hybridplan.world.dilation import clearance_field, dilate, point_clearance
from hybridplan.world.grid import GridMap
from hybridplan.world.scene import scene_from_dict
from hybridplan.world.shapes import MovingDisc, min_moving_clearance, moving_gaps


# -- border: wall ------------------------------------------------------------------------------------

def test_the_dilation_grows_from_a_wall_and_not_from_a_free_edge():
    empty = np.zeros((10, 20), dtype=bool)
    assert not dilate(GridMap(empty), 1.6).occupancy.any()
    walled = dilate(GridMap(empty, border="wall"), 1.6).occupancy
    # cell centres 0.5 and 1.5 m in from the edge are within 1.6 m of the wall; 2.5 m in is not
    assert walled[0].all() and walled[-1].all() and walled[:, 0].all() and walled[:, -1].all()
    assert walled[1].all() and not walled[2, 2:-2].any()
    assert dilate(GridMap(empty, border="wall"), 1.6).border == "wall"   # the layer keeps its walls


def test_the_clearance_is_measured_to_the_wall():
    g = GridMap(np.zeros((10, 20), dtype=bool), border="wall")
    assert clearance_field(g)[0, 10] == pytest.approx(0.5)
    assert clearance_field(g)[5, 10] == pytest.approx(4.5)
    assert np.isinf(clearance_field(GridMap(np.zeros((10, 20), dtype=bool)))).all()
    assert point_clearance(g, [[3.0, 0.25], [-1.0, 5.0]]).tolist() == pytest.approx([0.25, 0.0])
    s = scene_from_dict({"size": [20, 10], "start": [2, 5], "goal": [18, 5], "border": "wall",
                         "obstacles": [{"rect": [9, 4, 2, 2]}]})
    assert s.border == "wall" and s.clearance([[5.0, 0.3], [5.0, 5.0]]).tolist() == pytest.approx([0.3, 4.0])
    assert load_scene(data_path("u-trap.yaml")).with_border("wall").clearance([[1.0, 25.0]])[0] == pytest.approx(1.0)


def test_a_path_cannot_hug_the_wall():
    # a block leaves only a 2 m strip along the bottom edge; a robot of radius 1.5 fits it only if the edge is free
    scene = {"size": [30, 12], "robot_radius": 1.5, "start": [3, 6], "goal": [27, 6],
             "obstacles": [{"rect": [14, 2, 2, 10]}]}
    free = plan(scene_from_dict(scene), "astar")
    assert free.reached and free.points[:, 1].min() == pytest.approx(0.5)    # it runs 0.5 m from the edge
    assert not plan(scene_from_dict({**scene, "border": "wall"}), "astar").reached


def test_a_wall_repels_the_potential_field():
    free, wall = GridMap(np.zeros((10, 40), dtype=bool)), GridMap(np.zeros((10, 40), dtype=bool), border="wall")
    pts = [[10.0, 1.0], [10.0, 9.0]]
    f_free = force_field(free, (35.0, 1.0), pts[:1], k_att=0.1, k_rep=1.0, rho0=2.0)
    f_wall = force_field(wall, (35.0, 1.0), pts[:1], k_att=0.1, k_rep=1.0, rho0=2.0)
    assert f_free[0, 1] == pytest.approx(0.0) and f_wall[0, 1] > 0      # pushed up, away from the bottom wall
    assert force_field(wall, (35.0, 9.0), pts[1:], k_att=0.1, k_rep=1.0, rho0=2.0)[0, 1] < 0


def test_a_bad_border_is_an_error_naming_the_key():
    with pytest.raises(SceneError, match="border must be one of free, wall"):
        scene_from_dict({"size": [5, 5], "start": [1, 1], "goal": [3, 3], "border": "walls"})
    with pytest.raises(MapError, match="border"):
        GridMap(np.zeros((2, 2), dtype=bool), border=True)


# -- moving discs: the robot's body ------------------------------------------------------------------

def _passing(robot_radius):
    # a disc of radius 0.5 parked 0.8 m beside the robot's straight line: its edge is 0.3 m from the centre line
    return {"size": [30, 10], "robot_radius": robot_radius, "dilation": 0.0, "start": [2, 5, 0.0], "goal": [28, 5],
            "moving_obstacles": [{"circle": [15, 5.8, 0.5], "velocity": [0, 0]}],
            "planner": {"apf": {"k_att": 1.0, "k_rep": 0.0, "sigma": 0.0, "step": 0.1, "max_steps": 1000}}}


def test_a_point_clears_a_moving_disc_that_the_body_overlaps():
    point = plan(scene_from_dict(_passing(0.0)), "apf")
    assert point.reached and point.info["min_moving_clearance"] == pytest.approx(0.3, abs=1e-6)
    body = plan(scene_from_dict(_passing(0.4)), "apf")
    assert body.outcome == "collided" and body.info["collided_with"] == "moving obstacle 0"
    assert body.info["min_moving_clearance"] >= -1e-9   # it stopped at the touch, body edge on disc edge


def test_min_moving_clearance_is_negative_when_the_body_overlaps():
    disc = MovingDisc(0.5, (15.0, 5.8), (0.0, 0.0))
    line = np.column_stack([np.linspace(2, 28, 261), np.full(261, 5.0)])
    t = np.arange(261) * 0.1
    assert min_moving_clearance(line, t, [disc], robot_radius=0.0) == pytest.approx(0.3)
    assert min_moving_clearance(line, t, [disc], robot_radius=0.4) == pytest.approx(-0.1)
    # a disc that crosses between two poses is seen by the sub-steps
    crossing = MovingDisc(0.1, (5.0, 0.0), (0.0, 1.0))
    assert moving_gaps([[0.0, 5.0], [10.0, 5.0]], [0.0, 10.0], [crossing]).min() > 4
    assert min_moving_clearance([[0.0, 5.0], [10.0, 5.0]], [0.0, 10.0], [crossing], substeps=10) < 0


def test_plan_json_reports_min_moving_clearance(tmp_path, capsys):
    f = tmp_path / "passing.yaml"
    f.write_text(yaml.safe_dump(_passing(0.2)))
    assert main(["plan", str(f), "--planner", "apf", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["min_moving_clearance"] == pytest.approx(0.1, abs=1e-6)
    f.write_text(yaml.safe_dump(_passing(0.4)))
    assert main(["plan", str(f), "--planner", "apf", "--json"]) == 1    # collided
    assert json.loads(capsys.readouterr().out)["outcome"] == "collided"
    assert main(["plan", str(f), "--planner", "astar", "--json"]) == 0   # no clock, no claim
    assert json.loads(capsys.readouterr().out)["min_moving_clearance"] is None


# -- moving discs: their tracks ------------------------------------------------------------------------

def test_a_track_through_a_static_obstacle_is_an_error(tmp_path, capsys):
    scene = {"size": [20, 10], "start": [1, 1], "goal": [18, 1], "obstacles": [{"rect": [9, 0, 2, 6]}],
             "moving_obstacles": [{"circle": [5, 8, 0.5], "track": [[5, 8], [15, 8]], "speed": 1},
                                  {"circle": [5, 3, 0.5], "track": [[5, 3], [15, 3]], "speed": 1}]}
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(scene))
    with pytest.raises(SceneError, match=r"bad.yaml: moving obstacle 1's track crosses a static obstacle at \(8\.6"):
        load_scene(f)
    assert main(["plan", str(f)]) == 2
    assert capsys.readouterr().err.startswith(f"hybridplan: error: {f}: moving obstacle 1's track crosses a static")
    # a disc going straight on leaves a free-edged map, but meets a room's wall
    straight = {**scene, "moving_obstacles": [{"circle": [5, 8, 0.5], "velocity": [1, 0]}]}
    scene_from_dict(straight)
    with pytest.raises(SceneError, match="the wall of border: wall"):
        scene_from_dict({**straight, "border": "wall"})


def test_the_shipped_dynamic_scene_has_clear_tracks_and_walls():
    s = load_scene(data_path("dynamic-12m.yaml"))
    assert s.border == "wall" and len(s.moving) == 7 and len(s.shapes) == 17
    assert all(m.track is not None for m in s.moving)


def test_a_walled_scene_with_moving_discs_round_trips_through_its_file_mapping():
    from hybridplan.viz.editing import scene_to_dict

    s = load_scene(data_path("dynamic-12m.yaml"))
    shifted = s.__class__(**{**{k: getattr(s, k) for k in ("name", "grid", "robot_radius", "dilation", "start", "goal",
                                                            "shapes", "extra", "vehicle")},
                             "moving": [m.shifted(2.5) for m in s.moving]})
    back = scene_from_dict(scene_to_dict(shifted))
    assert back.border == "wall" and [m.phase for m in back.moving] == [2.5] * 7
    t = np.array([0.0, 3.0])
    assert np.allclose(back.moving[1].state(t)[0], s.moving[1].state(t + 2.5)[0])
