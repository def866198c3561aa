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

