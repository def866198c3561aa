"""Sweeps: the parameter grid, random scenes, resumable storage (kill -9), Dask, notebooks."""

import functools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings, strategies as st

from hybridplan import data_path
from hybridplan.cli import main
from hybridplan.exceptions import HybridPlanError, ParameterError
from hybridplan import plan
from hybridplan.world.random_scenes import random_scene, random_scene_dict
from hybridplan.world.scene import scene_from_dict
from hybridplan.planners.grid_search import astar
from hybridplan.analysis.journal import ResultStore, run_key
from hybridplan.analysis.sweeps import notebook_sweep, sweep
from hybridplan.analysis.runner import parameter_grid

DETERMINISTIC = ["key", "scene", "reached", "length", "outcome", "expanded", "turning_points", "error"]


def assert_same_runs(a: pd.DataFrame, b: pd.DataFrame):
    """Equal in every deterministic column (a CSV reads an empty error back as NaN)."""
    a, b = a[DETERMINISTIC].copy(), b[DETERMINISTIC].copy()
    for df in (a, b):
        df["error"] = ["" if pd.isna(v) else str(v) for v in df["error"]]
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b.reset_index(drop=True), check_dtype=False)


# ------------------------------------------------------------ grid and keys


def test_parameter_grid_is_the_product_in_order():
    g = parameter_grid({"a": [1, 2], "b": ["x", "y", "z"]})
    assert len(g) == 6
    assert g[0] == {"a": 1, "b": "x"} and g[1] == {"a": 1, "b": "y"} and g[-1] == {"a": 2, "b": "z"}


@pytest.mark.parametrize("bad", [{"a": []}, {"a": 3}, {"a": "abc"}, {"not a name": [1]}])
def test_parameter_grid_rejects_bad_input(bad):
    with pytest.raises(ParameterError):
        parameter_grid(bad)


def test_run_key_depends_on_values_not_dict_order():
    assert run_key("p", {"a": 1, "b": 2}) == run_key("p", {"b": 2, "a": 1})
    assert run_key("p", {"a": 1}) != run_key("p", {"a": 2})
    assert run_key("p", {"a": 1}) != run_key("q", {"a": 1})


# ------------------------------------------------------------ random scenes


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.0, 0.3), radius=st.sampled_from([0.0, 0.5, 1.0]))
def test_random_scene_is_seeded_dense_enough_and_solvable(seed, density, radius):
    d = random_scene_dict(seed, size=(40, 25), density=density, robot_radius=radius)
    assert random_scene_dict(seed, size=(40, 25), density=density, robot_radius=radius) == d
    scene = scene_from_dict(d)
    assert scene.grid.occupancy.mean() >= density
    grid = scene.planning_grid()
    start, goal = scene.endpoint_cells(grid)  # raises if either is blocked
    assert math.dist(scene.start_xy, scene.goal_xy) >= 0.5 * math.hypot(40, 25)
    assert astar(grid, start, goal).reached


def test_random_scenes_differ_by_seed():
    a, b = random_scene_dict(1), random_scene_dict(2)
    assert a["obstacles"] != b["obstacles"]


@pytest.mark.parametrize("kw", [{"density": 0.9}, {"density": -0.1}, {"robot_radius": -1}, {"size": (0, 10)},
                                {"resolution": 0}, {"obstacle_size": (0.5, 0.1)}, {"attempts": 0}])
def test_random_scene_rejects_bad_options(kw):
    with pytest.raises(ParameterError):
        random_scene_dict(0, **kw)


def test_random_scene_says_when_no_layout_fits():
    with pytest.raises(ParameterError, match="no layout"):
        random_scene_dict(0, size=(20, 10), density=0.5, robot_radius=3.0, attempts=3)


# ------------------------------------------------------------ planner sweeps


def test_sweep_rows_match_direct_planner_calls():
    files = [data_path("u-trap.yaml"), data_path("gap.yaml")]
    df = sweep("astar", files, {"moves": [4, 8], "weight": [1.0, 2.0]}, random=2, seed=5, progress=False)
    assert len(df) == 4 * 4 and df["key"].is_unique
    assert list(df.columns[:9]) == ["key", "scene", "query", "planner", "algorithm", "run", "seed", "moves", "weight"]
    for _, row in df.iterrows():
        scene = random_scene(list(map(int, row.scene.split("-")[1:]))) if row.scene.startswith("random") \
            else scene_from_dict_file(row.scene)
        ref = plan(scene, "astar", moves=int(row.moves), weight=float(row.weight))
        assert row.reached == ref.reached and row.expanded == ref.expanded
        assert row.length == pytest.approx(ref.length, nan_ok=True)
    assert df.reached.sum() >= 8


def scene_from_dict_file(name):
    from hybridplan import load_scene

    return load_scene(data_path(f"{name}.yaml"))


def test_failed_runs_are_rows_with_their_error():
    df = sweep("astar", [data_path("u-trap.yaml")], {"moves": [8, 4], "dilation": [1.0, 40.0]}, progress=False)
    assert len(df) == 4
    bad = df[df.outcome == "error"]
    assert set(map(tuple, bad[["moves", "dilation"]].values)) == {(8, 40.0), (4, 40.0)}
    assert bad.error.str.contains("InvalidEndpointError: start .* dilation radius", regex=True).all()
    assert bad.error.str.contains("(40 m)", regex=False).all()  # the radius the run used, not the scene's
    assert not bad.reached.any() and bad.length.isna().all() and df[df.outcome != "error"].reached.all()


def test_a_bad_parameter_value_stops_the_sweep_before_it_runs(tmp_path):
    # values are checked against the planner's spec before any run: no half-done journal
    with pytest.raises(ParameterError, match="moves must be one of 4, 6, 8, got 5"):
        sweep("astar", [data_path("u-trap.yaml")], {"moves": [8, 5]}, out=tmp_path / "s", progress=False)
    assert not (tmp_path / "s").exists()
    with pytest.raises(ParameterError, match="planner 'astar' has no parameter 'k_rep'"):
        sweep("astar", [data_path("u-trap.yaml")], {"k_rep": [1.0]}, progress=False)


def test_sweep_rejects_bad_arguments():
    with pytest.raises(ParameterError, match="unknown planner"):
        sweep("nope", [data_path("u-trap.yaml")], progress=False)
    with pytest.raises(ParameterError, match="needs scenes"):
        sweep("astar", progress=False)
    with pytest.raises(HybridPlanError, match="not found"):
        sweep("astar", ["/no/such/scene.yaml"], progress=False)
    with pytest.raises(ParameterError, match="same run twice"):
        sweep("astar", [data_path("u-trap.yaml")], {"weight": [1.0, 1.0]}, progress=False)
    with pytest.raises(ParameterError, match="not both"):
        sweep("astar", random=1, workers=2, scheduler="tcp://127.0.0.1:1", progress=False)
    for bad in (0, -1, 1.5):
        with pytest.raises(ParameterError, match="workers must be"):
            sweep("astar", random=1, workers=bad, progress=False)


def test_resume_computes_only_missing_runs_and_keeps_one_row_each(tmp_path):
    out = tmp_path / "sw"
    a = sweep("astar", random=3, seed=1, params={"weight": [1.0, 2.0]}, out=out, progress=False)
    assert a.attrs["computed"] == 6
    b = sweep("astar", random=3, seed=1, params={"weight": [1.0, 2.0, 3.0]}, out=out, progress=False)
    assert b.attrs["computed"] == 3 and len(b) == 9
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 9 and table.key.is_unique
    assert_same_runs(table, b)
    assert len((out / "runs.jsonl").read_text().splitlines()) == 9


def test_torn_and_duplicate_journal_lines_never_reach_the_table(tmp_path):
    out = tmp_path / "sw"
    sweep("astar", random=2, seed=3, params={"weight": [1.0, 2.0]}, out=out, progress=False)
    lines = (out / "runs.jsonl").read_text().splitlines(keepends=True)
    # a duplicate of the first run, then the last run cut in half, as a kill mid-write leaves it
    (out / "runs.jsonl").write_text("".join(lines[:3]) + lines[0] + lines[3][: len(lines[3]) // 2])
    df = sweep("astar", random=2, seed=3, params={"weight": [1.0, 2.0]}, out=out, progress=False)
    assert df.attrs["computed"] == 1  # only the torn run again
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 4 and table.key.is_unique
    assert all(json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines())


def test_one_folder_one_writer(tmp_path):
    with ResultStore(tmp_path / "sw"):
        with pytest.raises(HybridPlanError, match="another sweep"):
            with ResultStore(tmp_path / "sw"):
                pass
    with ResultStore(tmp_path / "sw"):  # released on exit
        pass


def test_parquet_table(tmp_path):
    df = sweep("astar", random=2, seed=0, params={"moves": [4, 8]}, out=tmp_path, table="parquet", progress=False)
    back = pd.read_parquet(tmp_path / "results.parquet")
    assert list(back.key) == list(df.key)


SWEEP_ARGS = ["sweep", "--planner", "iapf", "--random", "40", "--seed", "11", "-p", "k_rep", "50", "100", "200",
              "-p", "m_d", "0.3", "0.6", "--no-progress"]  # 240 runs


def _journal_rows(path):
    if not path.exists():
        return 0
    return path.read_bytes().count(b"\n")


@pytest.mark.parametrize("kill_after", [1, 40, 150])
def test_kill_9_then_resume_is_lossless(tmp_path, kill_after, capsys):
    """Kill the sweep with SIGKILL mid-run; the rerun computes exactly the missing runs."""
    out = tmp_path / "sw"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "hybridplan.cli", *SWEEP_ARGS, "--out", str(out)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    journal = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while _journal_rows(journal) < kill_after and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.001)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the sweep finished before it could be killed"
    kept = _journal_rows(journal)  # complete lines survive the kill
    assert kept < 240
    if (out / "results.csv").exists():  # whatever table was written is whole and has no duplicate
        t = pd.read_csv(out / "results.csv")
        assert t.key.is_unique and t.notna()["reached"].all()
    # the resume in this process: the killed one left only its files behind
    assert main([*SWEEP_ARGS, "--out", str(out)]) == 0
    assert f"240 runs ({240 - kept} computed, {kept} already done)" in capsys.readouterr().out
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 240 and table.key.is_unique
    assert_same_runs(table, _uninterrupted_sweep())


@functools.lru_cache(maxsize=1)
def _uninterrupted_sweep():
    """The kill tests' reference: the same sweep run straight through (once for all of them)."""
    return sweep("iapf", random=40, seed=11, params={"k_rep": [50, 100, 200], "m_d": [0.3, 0.6]}, progress=False)


def test_dask_local_cluster_gives_the_serial_rows(tmp_path):
    kw = dict(random=6, seed=4, params={"moves": [4, 8], "weight": [1.0, 1.5]}, progress=False)
    serial = sweep("astar", **kw)
    par = sweep("astar", workers=2, out=tmp_path, **kw)
    assert par.attrs["computed"] == 24
    assert_same_runs(par, serial)


# ------------------------------------------------------------ notebook sweeps


def _tiny_notebook(path):
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("k = 1\nfigures_dir = '.'\nresults_file = None", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell(
            "from hybridplan.repro.report import report_target\n"
            "if k < 0:\n    raise ValueError('k must not be negative')\n"
            "from hybridplan.repro.criteria import get\n"
            "record = report_target('T000-F2', 'squares', {'square': k * k, 'text': 'ok'},\n"
            "                       get('T000-F2').examples['reproduced'], results_file=results_file)\n"
            "from hybridplan.repro.report import record_numbers\n"
            "record_numbers('summary', {'double': 2 * k}, results_file)"),
    ]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)


def test_notebook_sweep_collects_numbers_and_errors(tmp_path):
    nb = tmp_path / "tiny.ipynb"
    _tiny_notebook(nb)
    out = tmp_path / "sweep"
    df = notebook_sweep(nb, {"k": [2, -1, 3]}, out, progress=False)
    assert list(df.k) == [2, -1, 3]
    assert list(df.status) == ["ok", "error", "ok"]
    assert "k must not be negative" in df.error[1]
    assert df["T000-F2: square"][0] == 4 and df["T000-F2: square"][2] == 9
    assert df["T000-F2 verdict"][0] == "reproduced"
    assert list(df["summary: double"][[0, 2]]) == [4, 6] and "summary verdict" not in df
    assert len(list((out / "notebooks").glob("tiny-*.ipynb"))) == 3
    table = pd.read_csv(out / "results.csv")
    assert list(table["T000-F2: square"].fillna(0)) == [4, 0, 9]
    again = notebook_sweep(nb, {"k": [2, -1, 3, 4]}, out, progress=False)
    assert again.attrs["computed"] == 1 and again["T000-F2: square"].iloc[-1] == 16


# ------------------------------------------------------------ the command


def test_cli_sweep_writes_the_table(tmp_path, capsys):
    rc = main(["sweep", "--planner", "astar", "--scenes", str(data_path("u-trap.yaml")), "--random", "2",
               "--size", "40", "20", "-p", "moves", "4", "8", "--out", str(tmp_path), "--no-progress"])
    assert rc == 0
    assert "6 runs (6 computed, 0 already done), 0 failed" in capsys.readouterr().out
    t = pd.read_csv(tmp_path / "results.csv")
    assert list(t.moves) == [4, 8] * 3 and list(t.scene[:2]) == ["u-trap", "u-trap"]
    assert t.reached.all() and np.all(t.length > 0)


@pytest.mark.parametrize("argv, message", [
    (["sweep", "--random", "2"], "--planner"),
    (["sweep", "x.ipynb", "--planner", "astar"], "takes no --planner"),
    (["sweep", "--planner", "astar", "--random", "2", "-p", "w", "1", "-p", "w", "2"], "given twice"),
    (["sweep", "--planner", "astar", "--scenes", "a.yaml", "--density", "0.2"], "shape --random"),
    (["sweep", "--planner", "astar", "--random", "2", "--workers", "2", "--scheduler", "tcp://h:1"], "not both"),
    (["sweep", "--planner", "astar", "--random", "1", "--density", "0.95"], "density"),
])
def test_cli_sweep_bad_input_exits_2(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_cli_sweep_on_a_running_scheduler(tmp_path, capsys):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        rc = main(["sweep", "--planner", "astar", "--random", "3", "--seed", "9", "-p", "moves", "4", "8",
                   "--out", str(tmp_path), "--scheduler", cluster.scheduler_address, "--no-progress"])
    assert rc == 0 and "6 runs (6 computed" in capsys.readouterr().out
    ref = sweep("astar", random=3, seed=9, params={"moves": [4, 8]}, progress=False)
    assert_same_runs(pd.read_csv(tmp_path / "results.csv"), ref)


def test_cli_notebook_sweep_defaults_its_folder(tmp_path, monkeypatch, capsys):
    nb = tmp_path / "tiny.ipynb"
    _tiny_notebook(nb)
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(nb), "-p", "k", "2", "-5", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "2 runs (2 computed, 0 already done), 1 failed" in out
    t = pd.read_csv(tmp_path / "sweeps" / "tiny" / "results.csv")
    assert list(t.status) == ["ok", "error"] and t["T000-F2: square"][0] == 4


def test_loaded_scenes_are_kept_within_a_cell_budget(monkeypatch):
    """A worker keeps the scenes it loaded for the next planner, but never more cells of them than the budget."""
    from hybridplan.analysis import runner
    from hybridplan.analysis.journal import canonical

    monkeypatch.setattr(runner, "SCENE_CACHE_CELLS", 3 * 40 * 20)
    monkeypatch.setattr(runner, "_SCENES", type(runner._SCENES)())
    payload = lambda i: canonical([[5, i], {"size": [40, 20]}])  # noqa: E731
    first = runner._cached_scene("random", payload(0))
    assert runner._cached_scene("random", payload(0)) is first           # kept
    for i in range(1, 6):
        runner._cached_scene("random", payload(i))
    cells = sum(s.grid.height * s.grid.width for s in runner._SCENES.values())
    assert len(runner._SCENES) == 3 and cells <= runner.SCENE_CACHE_CELLS
    again = runner._cached_scene("random", payload(0))                   # evicted, rebuilt the same
    assert again is not first and (again.grid.occupancy == first.grid.occupancy).all()


@pytest.mark.parametrize("nb_path", sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb")),
                         ids=lambda p: p.stem)
def test_papermill_reads_every_parameter_of_every_notebook(nb_path):
    # papermill lists a notebook's parameters (papermill --help-notebook) from its parameters cell, one assignment
    # per line; a line it cannot parse (an "=" in the comment is one) drops that parameter from the list silently
    import ast

    import papermill

    nb = nbformat.read(nb_path, as_version=4)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    assigned = {t.id for node in ast.parse(cell.source).body if isinstance(node, ast.Assign)
                for target in node.targets for t in ast.walk(target) if isinstance(t, ast.Name)}
    assert assigned, f"{nb_path.name}: no parameters"
    assert set(papermill.inspect_notebook(str(nb_path))) == assigned
