"""Hostile inputs, the last round of issue 29: what a new probe of every group found, each class refused cleanly.

Numbers too long for Python to write, footprints whose products overflow, maps so far from (0, 0) that floating
point cannot tell their cells apart, a MovingAI map named in capitals, and whatever else this round's probe of
scenes, maps, the command line, sweeps, the explorer's server and the library turned up.  Each test fails on the
code before its fix.
"""

import numpy as np
import pytest

from hybridplan import data_path
from hybridplan.cli import main
from hybridplan.exceptions import HybridPlanError, MapError, ParameterError

UT = str(data_path("u-trap.yaml"))
BASE = "name: t\nsize: [20, 10]\nresolution: 1.0\nrobot_radius: 0.4\nstart: [1.5, 1.5]\ngoal: [18.5, 8.5]\n"


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hybridplan: error: "), err[:5]
    return err[0].removeprefix("hybridplan: error: ")


# ------------------------------------------------------------------------- numbers Python cannot write


def test_an_int_too_long_to_write_is_quoted_by_its_size():
    from hybridplan.text import excerpt

    assert excerpt(16 ** 5000) == "<a whole number of about 6021 digits>"
    assert excerpt([-(10 ** 4400), 1]) == "[-<a whole number of about 4401 digits>, 1]"
    assert excerpt(10 ** 100).startswith("1000000000")  # one Python can write is still shown as digits


@pytest.mark.parametrize("value", [16 ** 5000, 10 ** 5000], ids=["hex-5000", "dec-5001"])
@pytest.mark.parametrize("param", ["corner_cutting", "heuristic", "moves", "weight"])
def test_library_parameters_of_thousands_of_digits_are_parameter_errors(param, value):
    """Every kind of check (truth value, choice, whole number, number) quoted the value with repr: ValueError."""
    from hybridplan import load_scene, plan

    with pytest.raises(ParameterError, match=f"{param} must be .*<a whole number of about (5001|6021) digits>"):
        plan(load_scene(UT), "astar", **{param: value})


@pytest.mark.parametrize("key, value, digits", [("size", "[0x" + "f" * 5000 + ", 10]", 5000),
                                                ("resolution", "1" * 5000, 5000), ("resolution", "0o" + "7" * 1001, 1001)])
def test_a_yaml_integer_of_thousands_of_digits_is_one_line(tmp_path, capsys, key, value, digits):
    """A hexadecimal one is read without Python's 4300-digit limit, and then no message could quote it."""
    scene = tmp_path / "s.yaml"
    scene.write_text("".join(line + "\n" for line in BASE.splitlines() if not line.startswith(key)) + f"{key}: {value}\n")
    assert main(["plan", str(scene)]) == 2
    assert one_error_line(capsys).endswith(f"invalid YAML: an integer of {digits} digits is more than the 1000 a "
                                           f"number may have")


def test_a_command_line_integer_of_a_thousand_digits_is_still_a_number(capsys):
    assert main(["plan", UT, "--corner-cutting", "0x" + "f" * 1000]) == 2
    assert "corner_cutting must be true or false, got " in one_error_line(capsys)


@pytest.mark.parametrize("field", ["map", "scen"])
def test_movingai_fields_of_thousands_of_digits_are_one_line(tmp_path, capsys, field):
    from hybridplan.world.formats import read_movingai_map, read_movingai_scen

    big = "9" * 5000
    (tmp_path / "ok.map").write_text("type octile\nheight 2\nwidth 4\nmap\n....\n....\n")
    if field == "map":
        (tmp_path / "t.map").write_text(f"type octile\nheight {big}\nwidth 4\nmap\n....\n")
        with pytest.raises(MapError, match=r"height and width must be positive whole numbers \(of at most 30"):
            read_movingai_map(tmp_path / "t.map")
        return
    (tmp_path / "t.map.scen").write_text(f"version 1\n0\tok.map\t4\t2\t{big}\t0\t1\t1\t1\n")
    with pytest.raises(MapError, match=r"t\.map\.scen:2: fields 1 and 3-8 must be whole numbers >= 0 \(of at most"):
        read_movingai_scen(tmp_path / "t.map.scen")
    assert main(["scen", str(tmp_path / "t.map.scen"), "--map", str(tmp_path / "ok.map")]) == 2
    assert "t.map.scen:2: fields 1 and 3-8" in one_error_line(capsys)
    leading = tmp_path / "z.map.scen"  # leading zeros are still the number they write
    leading.write_text("version 1\n0\tok.map\t4\t2\t" + "0" * 40 + "1\t0\t1\t1\t1\n")
    assert read_movingai_scen(leading)[0].start_xy == (1, 0)


# ------------------------------------------------------------------------- footprints, vehicles


def test_a_footprint_whose_products_overflow_is_a_parameter_error(tmp_path, capsys):
    import warnings

    from hybridplan.world.footprint import Footprint

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy overflow warning before the error either
        for v in ([[0, 0], [1e300, 0], [1, 1e300]], [[0, 0], [1e200, 1e200], [-1e200, 1e200]]):
            with pytest.raises(ParameterError, match="vertices must be at most 1e\\+12 m from the reference point"):
                Footprint.polygon(v)
    assert Footprint.polygon([[0, 0], [1e12, 0], [0, 1e12]]).kind == "polygon"
    scene = tmp_path / "s.yaml"
    scene.write_text(BASE + "vehicle: {model: diff-drive, footprint: [[0,0],[1e300,0],[1,1e300]]}\n")
    assert main(["plan", str(scene)]) == 2
    assert "vehicle.footprint: a polygon footprint's vertices must be at most" in one_error_line(capsys)


def test_vehicle_and_robot_limits_name_the_key_they_came_from(tmp_path, capsys):
    scene = tmp_path / "s.yaml"
    scene.write_text(BASE + "vehicle: {model: ackermann, wheelbase: 1, max_steer_deg: 1e-300}\n")
    assert main(["plan", str(scene)]) == 2  # was: "min_turning_radius must be ...", a key the file does not have
    assert "vehicle: wheelbase 1 m at max_steer_deg 1e-300 turns on a radius of 5.73e+301 m, outside the 0.001 " \
           "to 10000 m" in one_error_line(capsys)
    scene.write_text(BASE.replace("robot_radius: 0.4", "robot_radius: 1e6"))
    assert main(["plan", str(scene)]) == 2  # was: "radius must be ..."
    assert one_error_line(capsys).endswith("robot_radius must be a finite number of metres in [0, 10000], got 1000000.0")


def test_a_vehicle_that_is_not_a_mapping_is_quoted_in_a_bounded_excerpt():
    from hybridplan.exceptions import SceneError
    from hybridplan.world.vehicle import Vehicle

    with pytest.raises(SceneError) as e:
        Vehicle.from_dict("x" * 100_000)
    assert len(str(e.value)) < 300


# ------------------------------------------------------------------------- maps far from (0, 0)


@pytest.mark.parametrize("origin", [1e15, -1e308, 1e17])
def test_a_map_too_far_from_the_origin_for_its_cells_is_refused(origin):
    """At 1e16 m A*'s path points fell a metre off its cells; at 1e17 m RRTConnect never returned."""
    from hybridplan.world.grid import GridMap

    with pytest.raises(MapError, match="more than 4294967296 of its cells: floating point cannot keep"):
        GridMap(np.zeros((3, 40), dtype=bool), resolution=1.0, origin=(origin, 0.0))


def test_maps_far_away_at_their_own_scale_still_work():
    from hybridplan import plan
    from hybridplan.world.grid import GridMap
    from hybridplan.world.scene import scene_from_dict

    GridMap(np.zeros((3, 40), dtype=bool), resolution=0.05, origin=(4.4e5, 5.3e6))  # a UTM origin at 5 cm cells
    GridMap(np.zeros((3, 40), dtype=bool), resolution=1.0, origin=(-4e9, 0.0))
    s = scene_from_dict({"size": [40, 3], "origin": [4e9, 0], "start": [4e9 + 0.5, 1.5], "goal": [4e9 + 32.5, 1.5]})
    r = plan(s, "astar")
    assert r.reached and r.length == 32.0 and r.points[1][0] == 4e9 + 1.5


def test_a_movingai_map_named_in_capitals_takes_the_scenes_resolution(tmp_path, capsys):
    (tmp_path / "m.MAP").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n....\n....\n")
    scene = tmp_path / "s.yaml"
    scene.write_text("map: m.MAP\nresolution: 0.5\nstart: [0.25, 0.25]\ngoal: [1.75, 1.25]\n")
    assert main(["plan", str(scene), "--json"]) == 0  # was: "a map_server map brings its own resolution"
    assert '"length": ' in capsys.readouterr().out


# ------------------------------------------------------------------------- the command line


def test_a_planner_flag_given_null_is_null_not_left_out(capsys):
    """``--m-d null`` (the classic repulsion) ran with m_d 0.6, as if the flag were not there."""
    import json

    lengths = {}
    for name, argv in [("flag", ["--m-d", "null"]), ("param", ["--param", "m_d=null"]), ("default", [])]:
        assert main(["plan", "collinear", "--planner", "iapf", "--json", *argv]) == 0
        lengths[name] = json.loads(capsys.readouterr().out)["length"]
    assert lengths["flag"] == lengths["param"] != lengths["default"]
    assert main(["plan", UT, "--heuristic", "null"]) == 2  # not a heuristic, and not taken for "octile" either
    assert one_error_line(capsys).startswith("--heuristic: heuristic must be one of")


@pytest.mark.parametrize("argv, message", [
    (["--track", "stanley", "--track-gain", "gain=1", "--track-gain", "gain=2"], "--track-gain gain: given twice"),
    (["--track-gain", "gain=1"], "--track-gain: applies to --track only"),
    (["--track-speed", "2"], "--track-speed: applies to --track only"),
    (["--plot", ""], "--plot: : give a file name ending in one of"),
    (["--overwrite"], "--overwrite: applies to --plot only"),
    (["--track", "regulated-pure-pursuit", "--track-gain", "max_lookahead_dist=1e308"],
     "--track-gain: max_lookahead_dist must be a finite number of m in (0, 10000], got 1e+308"),
])
def test_plan_flags_that_would_be_dropped_or_break_the_tracker_are_one_line(capsys, argv, message):
    """Each was dropped without a word (the last gain won, no file was written), or printed numpy's warning."""
    assert main(["plan", UT, *argv]) == 2
    assert one_error_line(capsys).startswith(message)


def test_drive_refuses_a_gain_given_twice_and_an_empty_gif_name(capsys):
    assert main(["drive", "parking-lot", "--track-gain", "lookahead_time=1", "--track-gain", "lookahead_time=2"]) == 2
    assert one_error_line(capsys) == "--track-gain lookahead_time: given twice"
    assert main(["drive", "parking-lot", "--gif", ""]) == 2
    assert one_error_line(capsys).startswith("--gif: : give a file name ending in one of .gif")


def test_ompl_steps_the_planner_would_replace_or_cannot_take_are_refused(capsys):
    from hybridplan import load_scene, plan

    assert main(["plan", UT, "--planner", "rrt", "--check-step", "10000"]) == 2  # was OMPL's RuntimeError
    assert one_error_line(capsys) == ("--check-step: check_step must be shorter than the state space's largest extent "
                                      "(111.8 m, the map's diagonal), got 10000 m")
    with pytest.raises(ParameterError, match="check_step must be shorter"):
        plan(load_scene(data_path("parking-lot.yaml")), "dubins-rrtstar", check_step=1e4, iterations=10)
    assert main(["plan", UT, "--planner", "rrt", "--range", "1e-300"]) == 2  # OMPL ran with its default range
    assert one_error_line(capsys).startswith("--range: range_ must be a finite number in [0.001, 10000]")


@pytest.mark.parametrize("name, content, message", [
    ("nosuch.ipynb", None, "nosuch.ipynb: no such notebook"),
    ("scene.yaml", "a: 1\n", "scene.yaml: not a notebook file (.ipynb)"),
    ("bad.ipynb", "garbage\n", "bad.ipynb: not a valid notebook (Notebook does not appear to be JSON"),
    ("cells.ipynb", '{"cells": 5}', "cells.ipynb: not a valid notebook ("),
])
def test_reproduce_refuses_what_is_not_a_notebook_before_anything_runs(tmp_path, capsys, name, content, message):
    """A missing notebook ended the pass after the others had run; a broken one was a traceback."""
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    assert main(["reproduce", str(path)]) == 2
    assert one_error_line(capsys).startswith(f"{tmp_path}/{message}")


# ------------------------------------------------------------------------- answers that are not true


@pytest.mark.parametrize("planner", ["apf", "iapf", "apf-goal", "iapf-ia*"])
@pytest.mark.parametrize("params", [{"goal_tolerance": 40.0}, {"goal_tolerance": 1e4}, {"step": 1e4}],
                         ids=["tolerance-40", "tolerance-1e4", "step-1e4"])
def test_a_potential_field_never_hops_onto_the_goal_through_a_wall(planner, params):
    """Within a long goal tolerance the last step onto the goal went unchecked: "reached", straight through the
    U's back wall (min clearance 0, exit 0)."""
    from hybridplan import load_scene, plan
    from hybridplan.paths import sample_polyline

    if planner == "iapf-ia*" and "step" in params:
        pytest.skip("the hybrid's IAPF step is its own parameter")
    scene = load_scene(UT)
    res = plan(scene, planner, **params)
    if res.reached:
        assert np.allclose(res.points[-1], scene.goal_xy)
        assert not scene.grid.blocked(sample_polyline(res.points, 0.01)).any()
    else:
        assert res.outcome == "collided" and res.info.get("collided_with") == "static obstacle"
    assert planner != "iapf-ia*" or res.reached  # the hybrid's IA* plans the rest


# ------------------------------------------------------------------------- the library


def test_library_calls_of_the_wrong_kind_are_parameter_errors(tmp_path):
    """Each was a bare AttributeError or TypeError from inside."""
    from hybridplan import sweep
    from hybridplan.planners.problem import Problem
    from hybridplan.world.grid import GridMap

    with pytest.raises(ParameterError, match="grid must be a GridMap .*got list"):
        Problem.from_grid([[0]], (0.5, 0.5), (0.5, 0.5))
    with pytest.raises(ParameterError, match="collision_grid must be a GridMap .*got ndarray"):
        Problem(grid=GridMap(np.zeros((2, 2), dtype=bool)), collision_grid=np.zeros((2, 2)), start=(0.5, 0.5),
                goal=(1.5, 1.5))
    with pytest.raises(ParameterError, match=r"params must map parameter names to lists of values, got \[1, 2\]"):
        sweep("astar", [UT], params=[1, 2], progress=False)


# ------------------------------------------------------------------------- what the round left, closed


def test_a_planner_table_entry_that_names_no_planner_is_an_error(tmp_path, capsys):
    """A typo in a planner's name in the scene's ``planner:`` table used to leave its entry unused, silently."""
    for body, message in (("planner:\n  astarr: {moves: 4}\n", "planner: astarr: no such planner"),
                          ("planner:\n  apf: {k_rep: -1}\n", "planner: apf: k_rep")):
        scene = tmp_path / "s.yaml"
        scene.write_text(BASE + body)
        for argv in (["plan", str(scene)], ["drive", str(scene)]):
            assert main(argv) == 2
            assert one_error_line(capsys).startswith(f"{scene}: {message}")


def test_a_potential_field_step_below_a_millimetre_is_refused(capsys):
    for planner in ("apf", "iapf", "apf-goal"):
        assert main(["plan", UT, "--planner", planner, "--param", "step=1e-300"]) == 2
        assert "step" in one_error_line(capsys)
    from hybridplan import load_scene, plan

    with pytest.raises(ParameterError, match="step"):
        plan(load_scene(UT), "apf", step=1e-4)


def test_a_pose_built_directly_checks_its_numbers():
    from hybridplan.planners import Pose

    assert Pose(1, 2.5).x == 1.0 and Pose(1, 2, 0.5).heading == 0.5
    for bad in (("1", 2), (1, float("nan")), (1, 2, "north"), (1, 2, float("inf"))):
        with pytest.raises(ParameterError, match="pose"):
            Pose(*bad)


def test_a_sweep_names_a_folder_given_as_a_scene_and_an_empty_out(tmp_path, capsys):
    assert main(["sweep", "--planner", "astar", "--scenes", str(tmp_path), "--out", str(tmp_path / "o"),
                 "--no-progress"]) == 2
    assert "is a directory" in one_error_line(capsys)
    assert main(["sweep", "--planner", "astar", "--scenes", UT, "--out", "", "--no-progress"]) == 2
    assert one_error_line(capsys).startswith("--out: ")
