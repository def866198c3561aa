"""Hostile inputs, round four of issue 29: what a new probe of every group found, each refused or answered truly.

A closed loop with thousands of appearing obstacles, car planners asked to go where they already are, and whatever
else this round's probe of scenes, maps, the command line, sweeps, the explorer's server and the library turned up.
Each test fails on the code before its fix.
"""

import numpy as np
import pytest

from hybridplan import data_path
from hybridplan.cli import main

UT = str(data_path("u-trap.yaml"))
LOT = data_path("parking-lot.yaml")


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hybridplan: error: "), err[:5]
    return err[0].removeprefix("hybridplan: error: ")


# ------------------------------------------------------------------------- the closed loop


def test_a_drive_costs_each_appearing_obstacle_its_own_work_not_a_map(monkeypatch):
    """Each appearing obstacle was checked on a copy of the map with every obstacle appeared so far painted on, and
    its clearance field computed again: 1,000 small discs took 100 s, 3,000 more than 5 minutes (the limit is
    10,000).  The answer is the same; the maps made are one or two a plan."""
    from hybridplan.driving.closed_loop import drive
    from hybridplan.world.scene import Scene, load_scene
    from hybridplan.world.shapes import Circle

    made = []
    original = Scene.with_obstacles
    monkeypatch.setattr(Scene, "with_obstacles", lambda self, shapes: made.append(1) or original(self, shapes))
    lot = load_scene(LOT)
    discs = [(0.1 * k, Circle(1 + (k % 140) * 0.2, 11.2 + (k // 140) * 0.1, 0.05)) for k in range(150)]
    out = drive(_with_appearing(lot, discs), sensor_range=3.0)
    assert out["outcome"] == "gave_up" and len(out["replans"]) == 20
    assert [t for t in out["sensed"] if t is not None][:2] == [pytest.approx(0.55), pytest.approx(0.95)]
    assert out["min_footprint_clearance"] == pytest.approx(1.7067772978673583, abs=1e-9)
    assert len(made) <= 3 * len(out["replans"])  # was 2,920


def _with_appearing(scene, appearing):
    from dataclasses import replace

    s = replace(scene, appearing=sorted(appearing, key=lambda p: p[0]))
    s.source = scene.source
    return s


def test_an_obstacle_appearing_on_the_car_is_still_a_collision():
    from hybridplan.driving.closed_loop import drive
    from hybridplan.world.scene import load_scene
    from hybridplan.world.shapes import Rect

    out = drive(_with_appearing(load_scene(LOT), [(3.0, Rect(0, 6, 30, 5))]))
    assert out["collided"] and out["first_collision"] == pytest.approx([5.82768779121077, 8.159346363854024])
    assert out["min_footprint_clearance"] == 0.0


# ------------------------------------------------------------------------- answers that are not true


@pytest.mark.parametrize("planner", ["dubins-rrtconnect", "dubins-rrtstar", "reeds-shepp-rrtstar"])
@pytest.mark.parametrize("goal", [[5, 10, 0.0], [5, 10]], ids=["same-heading", "no-goal-heading"])
def test_a_car_planner_started_on_its_goal_reports_a_path_of_length_0(tmp_path, capsys, planner, goal):
    """Dubins RRTConnect joined its two trees by a 35 m loop (the fix of round two was for the grid's RRTConnect
    only)."""
    import json

    scene = tmp_path / "s.yaml"
    scene.write_text(f"size: [60, 40]\nresolution: 0.5\nrobot_radius: 0.5\nstart: [5, 10, 0.0]\ngoal: {goal}\n"
                     "vehicle: {model: ackermann, wheelbase: 2, max_steer_deg: 30}\n")
    assert main(["plan", str(scene), "--planner", planner, "--param", "iterations=200", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reached"] and out["length"] == 0.0 and np.allclose(out["path"], [[5, 10], [5, 10]])
    scene.write_text(scene.read_text().replace(f"goal: {goal}", "goal: [5, 10, 3.14159]"))
    assert main(["plan", str(scene), "--planner", planner, "--param", "iterations=200", "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["length"] != 0.0  # turned round: a manoeuvre, not 0 m


# ------------------------------------------------------------------------- the library: smoothing

PATH6 = [[0, 0], [1, 0], [2, 1], [3, 1], [4, 2], [5, 2]]


@pytest.mark.parametrize("method, params", [
    ("poly", {"degree": float("nan")}), ("poly", {"degree": float("inf")}), ("poly", {"refits": float("inf")}),
    ("poly", {"degree": True}), ("bspline", {"order": float("nan")}), ("bspline", {"order": float("inf")}),
    ("bspline", {"fit": "lsq", "n_control": float("nan")}), ("bezier", {"segment": float("nan")}),
    ("poly", {"refits": 10 ** 9}), ("poly", {"degree": 10 ** 5000}), ("bspline", {"order": 10 ** 5000}),
    ("polyline", {"collision_grid": "map.png"}), ("polyline", {"clearance_fn": 5}),
    ("bspline", {"turn_deg": float("nan")}),
], ids=lambda v: v if isinstance(v, str) else next(iter(v)))
def test_smoothing_values_of_the_wrong_kind_are_parameter_errors(method, params):
    """NaN and infinite degrees were ValueError and OverflowError from int(); a huge one could not be quoted; a
    billion refits ran a billion fits; a collision grid or clearance of the wrong kind failed inside the report; a NaN
    bend angle counted no turning point, quietly."""
    from hybridplan import smooth
    from hybridplan.exceptions import ParameterError

    with pytest.raises(ParameterError) as e:
        smooth(PATH6, method, **params)
    assert len(str(e.value)) < 300 and str(e.value).split()[0] in {"polynomial", "degree", "refits", "B-spline", "a",
                                                                    "n_control",
                                                                    "Bezier", "collision_grid", "clearance_fn",
                                                                    "turn_deg"}, str(e.value)


@pytest.mark.parametrize("points", ["abc", [[0, 0], ["a", 1]], {"a": 1}])
def test_waypoints_that_are_not_numbers_are_parameter_errors(points):
    from hybridplan import smooth
    from hybridplan.exceptions import ParameterError

    with pytest.raises(ParameterError, match="waypoints must be"):
        smooth(points, "bezier")


def test_a_cusp_in_a_bezier_leaks_no_numpy_warning():
    import warnings

    from hybridplan import smooth

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = smooth([[0, 0], [1, 0], [0, 0]], "bezier")  # out and back: the tangent turns where the curve stops
    assert r.report["max_curvature"] == float("inf")


def test_smoothing_a_path_of_length_0_says_so(tmp_path, capsys):
    """The planners' 2-point path from a start on its goal was called 'got shape (1, 2)', an array nobody gave."""
    scene = tmp_path / "s.yaml"
    scene.write_text("size: [3, 3]\nrobot_radius: 0\nstart: [1.5, 1.5]\ngoal: [1.5, 1.5]\n")
    assert main(["plan", str(scene), "--smooth", "bezier"]) == 2
    assert one_error_line(capsys) == ("--smooth: waypoints must be at least 2 distinct points, got 2 copies of one "
                                      "point (a path of length 0: nothing to smooth)")


# ------------------------------------------------------------------------- sweeps


def test_more_local_workers_than_memory_holds_are_refused(monkeypatch, tmp_path, capsys):
    """--workers 256 on a 24 GB machine gave each worker 94 MB: they passed their budget, were restarted, and the
    sweep never finished (2,920 lines of Dask warnings in 400 s)."""
    from hybridplan.analysis import backends
    from hybridplan.exceptions import ParameterError

    monkeypatch.setattr(backends, "_free_memory", lambda: 4 * 2**30)
    argv = ["sweep", "--planner", "astar", "--scenes", UT, "--no-progress", "--out", str(tmp_path / "o")]
    assert main([*argv, "--workers", "9"]) == 2
    assert one_error_line(capsys) == ("--workers: 9 worker processes need about 4 GB (512 MB each), more than the "
                                      "4.0 GB this machine has available; give at most 8 (see hybridplan sweep --help)")
    with pytest.raises(ParameterError, match="give at most 8"):
        backends.run_tasks([{"key": "a"}], lambda t: t, [], workers=9)
    started = []

    def cluster(n):
        started.append(n)
        raise KeyboardInterrupt  # stop before a cluster starts

    monkeypatch.setattr(backends, "local_cluster", cluster)
    assert main([*argv, "--workers", "8"]) == 130  # the command line's answer to an interrupt
    assert started == [1]  # one run: one worker, not eight
