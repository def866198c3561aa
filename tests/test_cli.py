"""The command line: scen, plan and reproduce, driven as a user would."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml

from hybridplan import data_path, load_scene
from hybridplan.cli import main
from hybridplan import plan


def write_movingai(tmp_path, rows, scen_rows):
    mp = tmp_path / "tiny.map"
    body = "\n".join(rows)
    mp.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n{body}\n")
    sp = tmp_path / "tiny.map.scen"
    lines = ["version 1"] + ["\t".join(map(str, (0, "tiny.map", len(rows[0]), len(rows), *r))) for r in scen_rows]
    sp.write_text("\n".join(lines) + "\n")
    return mp, sp


ROWS = ["......", ".@@@..", "......", "......"]  # 6 wide, 4 high; file y counts from the top


def test_scen_matches_hand_computed_optima(tmp_path, capsys):
    # (0,0) -> (5,3): the wall in file row 1 leaves only x = 0 or x >= 4 to cross it, and the
    # corner rule forbids the diagonals beside the wall: 6 straight steps and one diagonal.
    # (0,2) -> (5,2) along a free row: 5; (0,0) -> (0,3) down the first column: 3.
    _, sp = write_movingai(tmp_path, ROWS, [(0, 2, 5, 2, 5), (0, 0, 0, 3, 3), (0, 0, 5, 3, "%.8f" % (6 + math.sqrt(2)))])
    assert main(["scen", str(sp), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solved"] == 3 and out["failures"] == 0
    for row in out["rows"]:
        assert {"start", "goal", "optimal", "length", "time_ms"} <= set(row)
        assert row["length"] == pytest.approx(row["optimal"], rel=1e-6)


@pytest.mark.parametrize("method", ["astar", "jps", "auto"])
def test_scen_in_one_batch_gives_the_rows_lengths(tmp_path, capsys, method):
    rows = [(0, 2, 5, 2, 5), (0, 0, 0, 3, 3), (0, 0, 5, 3, "%.8f" % (6 + math.sqrt(2))), (5, 3, 5, 3, 0)]
    _, sp = write_movingai(tmp_path, ROWS, rows)
    assert main(["scen", str(sp), "--method", method, "--json"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(["scen", str(sp), "--method", method, "--batch", "--json"]) == 0
    batch = json.loads(capsys.readouterr().out)
    assert batch["solved"] == 4 and batch["failures"] == 0 and batch["method"] == method
    assert [r["length"] for r in batch["rows"]] == [r["length"] for r in one["rows"]]
    assert [r["expanded"] for r in batch["rows"]] == [r["expanded"] for r in one["rows"]]
    assert batch["batch_ms"] > 0 and "time_ms" not in batch["rows"][0] and "median_ms" in one


def test_scen_batch_names_the_row_of_a_blocked_endpoint(tmp_path, capsys):
    _, sp = write_movingai(tmp_path, ROWS, [(0, 0, 0, 3, 3), (1, 1, 0, 3, 3)])  # file (x=1, y=1) is a wall
    assert main(["scen", str(sp), "--batch"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hybridplan: error: ") and ":3: start cell" in err[0]


def test_scen_exits_nonzero_on_a_wrong_optimum(tmp_path, capsys):
    _, sp = write_movingai(tmp_path, ROWS, [(0, 0, 0, 3, 3.5)])
    assert main(["scen", str(sp)]) == 1
    assert "1 beyond the file's precision" in capsys.readouterr().out


def test_scen_every_and_explicit_map(tmp_path, capsys):
    mp, sp = write_movingai(tmp_path, ROWS, [(0, 0, 0, 3, 3)] * 5)
    other = tmp_path / "elsewhere.map"
    other.write_text(mp.read_text())
    mp.unlink()
    assert main(["scen", str(sp), "--map", str(other), "--every", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["solved"] == 3


def test_scen_size_mismatch_is_a_clear_error(tmp_path, capsys):
    mp, sp = write_movingai(tmp_path, ROWS, [(0, 0, 0, 3, 3)])
    sp.write_text(sp.read_text().replace("\t6\t4\t", "\t7\t4\t"))
    assert main(["scen", str(sp)]) == 2
    assert "7x4" in capsys.readouterr().err


def test_scen_on_shared_file(shared_dir, capsys):
    sp = shared_dir / "movingai" / "arena.map.scen"
    assert main(["scen", str(sp), "--every", "4"]) == 0
    assert "40 rows solved" in capsys.readouterr().out


def test_plan_json_keys_and_values(capsys):
    code = main(["plan", str(data_path("patrol-100x50.yaml")), "--planner", "astar", "--moves", "6",
                 "--heuristic", "manhattan", "--json"])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("planner", "reached", "outcome", "length", "expanded", "time_ms", "min_clearance", "path"):
        assert key in d
    assert d["reached"] is True and d["outcome"] == "reached"
    pts = np.array(d["path"])
    scene = load_scene(data_path("patrol-100x50.yaml"))
    assert np.allclose(pts[0], [3.0, 5.0]) and np.allclose(pts[-1], [96.0, 45.0])  # the exact poses, not cell centres
    assert d["length"] == pytest.approx(float(np.hypot(*np.diff(pts, axis=0).T).sum()), rel=1e-6)
    assert d["min_clearance"] >= scene.robot_radius


def test_plan_unreachable_goal_exits_1_and_says_so(tmp_path, capsys):
    scene = {"name": "walled", "size": [20, 10], "resolution": 1.0, "robot_radius": 0.0,
             "obstacles": [{"rect": [10, 0, 1, 10]}], "start": [2, 5], "goal": [17, 5]}
    p = tmp_path / "walled.yaml"
    p.write_text(yaml.safe_dump(scene))
    assert main(["plan", str(p), "--json"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["reached"] is False and d["outcome"] == "no_path" and d["length"] is None and d["path"] == []


@pytest.mark.parametrize("change, words", [
    ({"start": [10.5, 5]}, "start"),
    ({"goal": [50, 5]}, "off the map"),
    ({"robot_radius": -1}, "robot_radius"),
    ({"obstacles": [{"hexagon": [1, 2]}]}, "hexagon"),
])
def test_plan_bad_scene_is_exit_2_with_a_named_problem(tmp_path, capsys, change, words):
    scene = {"name": "bad", "size": [20, 10], "resolution": 1.0, "robot_radius": 0.0,
             "obstacles": [{"rect": [10, 0, 1, 10]}], "start": [2, 5], "goal": [17, 5]}
    scene.update(change)
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(scene))
    assert main(["plan", str(p)]) == 2
    assert words in capsys.readouterr().err


def test_plan_writes_a_plot(tmp_path, capsys):
    out = tmp_path / "fig.png"
    assert main(["plan", str(data_path("u-trap.yaml")), "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("scene_file", sorted(p.name for p in data_path().glob("*.yaml")))
def test_every_data_scene_plans_clear_of_real_obstacles(scene_file):
    from scipy import ndimage

    scene = load_scene(data_path(scene_file))
    res = plan(scene, "astar")
    # oracle for reachability: 4-connected regions are exactly what 8 moves without corner cutting reach
    labels, _ = ndimage.label(~scene.planning_grid().occupancy)
    s, g = scene.endpoint_cells()
    assert res.reached == (labels[s] == labels[g])
    if res.reached and scene.dilation >= scene.robot_radius:
        assert res.metrics.min_clearance >= scene.robot_radius - 1e-9


def test_console_script_is_installed():
    out = subprocess.run([sys.executable, "-m", "hybridplan.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "reproduce" in out.stdout


def test_plan_json_is_strict_even_with_infinite_curvature(capsys):
    """A polyline's corner has infinite curvature; the JSON says null, not Infinity."""
    assert main(["plan", str(data_path("u-trap.yaml")), "--smooth", "polyline", "--json"]) == 0
    out = capsys.readouterr().out

    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    d = json.loads(out, parse_constant=refuse)
    assert d["smoothing"]["max_curvature"] is None and d["smoothing"]["length"] > 0


def test_auto_weights_from_the_environment_reach_the_result_and_bad_ones_are_one_line(monkeypatch, capsys):
    monkeypatch.setenv("HYBRIDPLAN_AUTO_COSTS", "3,0.1")
    assert main(["plan", "patrol-100x50", "--method", "auto", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["auto_costs"] == [3.0, 0.1]
    monkeypatch.setenv("HYBRIDPLAN_AUTO_COSTS", "fast")
    assert main(["plan", "patrol-100x50", "--method", "auto"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hybridplan: error: HYBRIDPLAN_AUTO_COSTS: ") and "'fast'" in err[0]
