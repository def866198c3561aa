"""Inputs that cannot hurt (issue 13): every bad input one clear line and exit 2, bounded work, nothing unsafe.

A table of hostile command lines run in-process (each must give exactly the one-line error naming its file or
flag), library calls that must raise the project's own errors, the limits that keep memory and time bounded,
sweeps' exit status and journal repair, and a fuzz test: hypothesis mutations of valid map, scenario, scene
and map_server files through the loaders, plus a few mutated files through the command line in capped
subprocesses.
"""

import json
import math
import os
import random
import re
import resource
import subprocess
import sys
import warnings

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybridplan import data_path
from hybridplan.cli import main
from hybridplan.exceptions import HybridPlanError, HybridPlanWarning, ParameterError, SceneError
from hybridplan.world.formats import load_yaml, read_movingai_map, read_movingai_scen, read_ros_map
from hybridplan.world.grid import GridMap
from hybridplan.world.scene import load_scene, scene_from_dict
from hybridplan.world.shapes import Polygon

UT = str(data_path("u-trap.yaml"))
MAP = "type octile\nheight 4\nwidth 6\nmap\n......\n.@@@..\n......\n......\n"
SCEN = "version 1\n0\tt.map\t6\t4\t0\t2\t5\t2\t5\n"
ROS_YAML = ("image: m.pgm\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
            "free_thresh: 0.196\n")
PGM = b"P5\n4 3\n255\n" + bytes([254] * 12)
SCENE = yaml.safe_load(open(UT))
NOTEBOOK = json.dumps({"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": []})


def scene_text(**change):
    data = {**SCENE, **change}
    return yaml.safe_dump({k: v for k, v in data.items() if v is not None})


@pytest.fixture
def files(tmp_path):
    """A folder of small valid and broken inputs; ``files(name, content)`` writes one more."""
    def write(name, content):
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        (p.write_bytes if isinstance(content, bytes) else p.write_text)(content)
        return str(p)

    write("t.map", MAP)
    write("t.map.scen", SCEN)
    write("ros/m.pgm", PGM)
    write("ros/m.yaml", ROS_YAML)
    os.mkfifo(tmp_path / "fifo.yaml")
    os.mkfifo(tmp_path / "fifo.png")
    write.dir = tmp_path
    return write


def ros_scene(files, name, pgm=PGM, meta=ROS_YAML):
    files(f"{name}/m.pgm", pgm)
    files(f"{name}/m.yaml", meta)
    return files(f"{name}/s.yaml", "name: r\nmap: m.yaml\nrobot_radius: 0.1\nstart: [0.5, 0.5]\ngoal: [3.5, 2.5]\n")


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def linked_map(files, target):
    """A scene whose map file ``e.map`` is a link to ``target``."""
    scene = files("env/s.yaml", scene_text(map="e.map", size=None, obstacles=None))
    os.symlink(target, files.dir / "env" / "e.map")
    return scene


# Each case: a function of the files fixture giving argv, and a regex the one error line must match after
# "hybridplan: error: ".  The first group is issue 13's list; the rest the other holes found the same way.
CASES = {
    "dilation -1": (lambda f: ["plan", UT, "--dilation", "-1"], r"--dilation: must be a finite number >= 0"),
    "dilation nan": (lambda f: ["plan", UT, "--dilation", "nan"], r"--dilation: must be a finite number"),
    "sweep -p dilation -1": (lambda f: ["sweep", "--planner", "astar", "--scenes", UT, "-p", "dilation", "-1",
                                        "--no-progress"], r"-p dilation: dilation must be a finite number"),
    "apf-grid max_steps=-1": (lambda f: ["plan", UT, "--planner", "apf-grid", "--param", "max_steps=-1"],
                              r"--param max_steps: max_steps must be a whole number in \[1, 10000000\]"),
    "non-UTF-8 scene": (lambda f: ["plan", f("bin.yaml", b"\xff\xfename: x\n")], r"bin\.yaml: not a text file"),
    "binary scene": (lambda f: ["plan", f("bin2.yaml", bytes(range(256)))], r"bin2\.yaml: not a text file"),
    "non-UTF-8 .scen": (lambda f: ["scen", f("b.map.scen", b"version 1\n\xff\n")], r"b\.map\.scen: not a text"),
    "directory as scene": (lambda f: ["plan", str(f.dir)], r"is a directory; give the scene file"),
    "directory as .scen": (lambda f: ["scen", str(f.dir)], r"is a directory; give the scenario file"),
    "FIFO as scene": (lambda f: ["plan", str(f.dir / "fifo.yaml")], r"fifo\.yaml: not a regular file"),
    "bad PGM": (lambda f: ["plan", ros_scene(f, "r1", b"P5\nxx yy\n255\n")],
                r"m\.pgm: (not a readable|a broken or truncated) image"),
    "truncated PGM": (lambda f: ["plan", ros_scene(f, "r2", PGM[:-7])], r"m\.pgm: a broken or truncated image"),
    "PGM claiming a huge image": (lambda f: ["plan", ros_scene(f, "r3", b"P5\n100000 100000\n255\n" + PGM[11:])],
                                  r"m\.pgm: .*(more than the limit|more pixels than the map-size limit)"),
    "bad YAML in --param": (lambda f: ["plan", UT, "--param", "k_rep=[1,"], r"--param k_rep: invalid YAML"),
    "bad YAML in -p": (lambda f: ["sweep", "--planner", "astar", "--scenes", UT, "-p", "weight", "[1,"],
                       r"-p weight: invalid YAML"),
    "size: next to map:": (lambda f: ["plan", f("sm/s.yaml", scene_text(map="../t.map", obstacles=None))],
                           r"s\.yaml: size \[100, 50\] disagrees with the map file \(6 x 4\)"),
    "size: not a list next to map:": (lambda f: ["plan", f("sm2/s.yaml", scene_text(map="../t.map", size=5,
                                                                                    obstacles=None))],
                                      r"s\.yaml: size must be \[width, height\]"),
    "planner: not a mapping": (lambda f: ["plan", f("pl.yaml", scene_text(planner=5))],
                               r"pl\.yaml: 'planner:' must map planner names"),
    "planner: entry not a mapping": (lambda f: ["plan", f("pl2.yaml", scene_text(planner={"astar": 3}))],
                                     r"pl2\.yaml: 'planner: astar:' must be a mapping"),
    "unwritable --plot": (lambda f: ["plan", UT, "--plot", "/proc/nope/x.png"], r"--plot: cannot write .*/proc"),
    "unknown --plot format": (lambda f: ["plan", UT, "--plot", str(f.dir / "x.qqq")],
                              r"--plot: .*x\.qqq: give a file name ending in one of .*\.png"),
    "--plot a FIFO": (lambda f: ["plan", UT, "--plot", str(f.dir / "fifo.png")], r"--plot: .*not a regular file"),
    "--out an existing file": (lambda f: ["sweep", "--planner", "astar", "--scenes", UT, "--out", f("afile", "x")],
                               r"--out: .*afile exists and is not a folder"),
    "non-numeric OMPL seed": (lambda f: ["plan", UT, "--planner", "rrt", "--seed", "abc"],
                              r"--seed: seed must be a whole number in \[1, 4294967295\], got 'abc'"),
    # strict values
    "start: \"25\"": (lambda f: ["plan", f("s1.yaml", scene_text(start="25"))], r"s1\.yaml: start must be a list"),
    "start: [true, 25]": (lambda f: ["plan", f("s2.yaml", scene_text(start=[True, 25]))], r"s2\.yaml: start must"),
    "size 100.9": (lambda f: ["plan", f("s4.yaml", scene_text(size=[100.9, 50]))], r"size must be \[width"),
    "resolution: '1.0'": (lambda f: ["plan", f("s5.yaml", scene_text(resolution="1.0"))],
                          r"s5\.yaml: resolution must be a finite number"),
    "k_rep 1e308": (lambda f: ["plan", UT, "--planner", "apf", "--k-rep", "1e308"],
                    r"--k-rep: k_rep must be a finite number in \[0, 1000000\], got 1e\+308"),
    "max_steps true": (lambda f: ["plan", UT, "--planner", "apf", "--max-steps", "true"], r"--max-steps: max_steps"),
    "poly degree rank-deficient": (lambda f: ["plan", UT, "--smooth", "poly", "--degree", "70"],
                                   r"--degree: degree 70 is too high for these 76 points: .*rank-deficient"),
    "wheelbase 1e308": (lambda f: ["plan", f("wb.yaml", scene_text(vehicle={"model": "ackermann", "wheelbase": 1e308,
                                                                            "max_steer_deg": 30}))],
                        r"wb\.yaml: vehicle\.wheelbase must be a finite number of metres in \[0\.001, 10000\]"),
    "poly degree beyond the points": (lambda f: ["plan", UT, "--smooth", "poly", "--degree", "1000"],
                                      r"--degree: .*degree 1000 needs more than 1000 waypoints"),
    "--degree without --smooth": (lambda f: ["plan", UT, "--degree", "3"], r"--degree: applies to"),
    "scene planner: value out of range": (lambda f: ["plan", f("pb.yaml", scene_text(planner={"apf": {"k_rep": -1}})),
                                                     "--planner", "apf"], r"pb\.yaml: planner: apf: k_rep must"),
    "repeated key": (lambda f: ["plan", f("dup.yaml", open(UT).read() + "start: [10, 26]\n")],
                     r"dup\.yaml: invalid YAML: key 'start' is given twice"),
    "self-intersecting polygon": (lambda f: ["plan", f("p1.yaml", scene_text(
        obstacles=[{"polygon": [[60, 5], [70, 15], [70, 5], [60, 15]]}]))], r"p1\.yaml: polygon is not simple"),
    "repeated polygon vertex": (lambda f: ["plan", f("p2.yaml", scene_text(
        obstacles=[{"polygon": [[60, 5], [70, 5], [70, 15], [70, 5]]}]))], r"p2\.yaml: polygon is not simple"),
    "map type not octile": (lambda f: ["scen", str(f.dir / "t.map.scen"), "--map",
                                       f("h/t.map", MAP.replace("octile", "weird"))], r"t\.map:1: map type"),
    "map header claims a huge map": (lambda f: ["scen", str(f.dir / "t.map.scen"), "--map",
                                                f("h2/t.map", MAP.replace("height 4", "height 99999999"))],
                                     r"t\.map: 6 x 99999999 = .* more than the limit"),
    ".scen version 2": (lambda f: ["scen", f("v/t.map.scen", SCEN.replace("version 1", "version 2"))],
                        r"t\.map\.scen:1: first line must be 'version 1'"),
    ".scen start in a wall": (lambda f: ["scen", f("w/t.map.scen", SCEN.replace("\t0\t2\t5\t2", "\t1\t1\t5\t2")),
                                         "--map", str(f.dir / "t.map")], r"t\.map\.scen:2: start cell .* obstacle"),
    "map_server negate 2": (lambda f: ["plan", ros_scene(f, "r4", meta=ROS_YAML.replace("negate: 0", "negate: 2"))],
                            r"m\.yaml: negate must be 0 or 1"),
    "map_server unknown key": (lambda f: ["plan", ros_scene(f, "r5", meta=ROS_YAML + "colour: red\n")],
                               r"m\.yaml: unknown map_server key"),
    "map_server image a directory": (lambda f: ["plan", ros_scene(f, "r6", meta=ROS_YAML.replace("m.pgm", "."))],
                                     r"is a directory; give the map image"),
    # bounded resources
    "apf max_steps 1e9": (lambda f: ["plan", UT, "--planner", "apf", "--param", "max_steps=1000000000"],
                          r"max_steps must be a whole number in \[1, 200000\]"),
    "rrtstar iterations 1e9": (lambda f: ["plan", UT, "--planner", "rrtstar", "--param", "iterations=1000000000"],
                               r"iterations must be a whole number in \[1, 10000000\]"),
    "size beyond the limit": (lambda f: ["plan", f("big.yaml", scene_text(size=[100000, 100000]))],
                              r"big\.yaml: size: 100000 x 100000 = 10000000000 cells is more than the limit"),
    "--max-cells lowers the limit": (lambda f: ["plan", UT, "--max-cells", "100"], r"more than the limit of 100"),
    "sweep --random 1e9": (lambda f: ["sweep", "--planner", "astar", "--random", "1000000000"],
                           r"random .* in \[0, 1000000\]"),
    "sweep random size beyond the limit": (lambda f: ["sweep", "--planner", "astar", "--random", "1", "--size",
                                                      "100000", "100000"], r"size: 100000 x 100000"),
    "too many moving obstacles": (lambda f: ["plan", f("mm.yaml", scene_text(moving_obstacles=[
        {"circle": [50, 10, 1], "velocity": [0, 1]}] * 40))], r"mm\.yaml: moving_obstacles: 40 is more than"),
    "resolution 1e-308": (lambda f: ["plan", f("tiny.yaml", scene_text(resolution=1.1125369292536007e-308))],
                          r"tiny\.yaml: resolution must be a finite number of metres per cell >= 1e-06, got 1\.11"),
    "resolution 1e-9 (the shapes' tolerance)": (lambda f: ["plan", f("tiny2.yaml", scene_text(resolution=1e-9))],
                                                r"tiny2\.yaml: resolution must be .* >= 1e-06, got 1e-09"),
    "moving disc of radius 1e-300": (lambda f: ["plan", f("md.yaml", scene_text(moving_obstacles=[
        {"circle": [50, 10, 1e-300], "track": [[50, 10], [50, 20]], "speed": 1}]))],
        r"md\.yaml: moving obstacle 0: its track of 10 m, checked every .* more than 1,000,000 samples"),
    # issue 29: the command line
    "sweep -p results_file": (lambda f: ["sweep", f("n.ipynb", NOTEBOOK), "-p", "results_file", "mine.jsonl"],
                              r"-p results_file: the sweep gives each run its own results_file; it cannot be swept"),
    "start: [1:05, 25] (YAML 1.1 read 65)": (lambda f: ["plan", f("y1.yaml", open(UT).read().replace(
        "start: [10, 25, 0.0]", "start: [1:05, 25]"))], r"y1\.yaml: start must be 2 to 3 finite numbers, got "
                                                  r"\['1:05', 25\]"),
    "start: [0b10100, 25]": (lambda f: ["plan", f("y2.yaml", open(UT).read().replace(
        "start: [10, 25, 0.0]", "start: [0b10100, 25]"))], r"y2\.yaml: start must be .* got \['0b10100', 25\]"),
    "start: [2_0, 25]": (lambda f: ["plan", f("y3.yaml", open(UT).read().replace(
        "start: [10, 25, 0.0]", "start: [2_0, 25]"))], r"y3\.yaml: start must be .* got \['2_0', 25\]"),
    "--max-steps 0b11 (not a YAML 1.2 number)": (lambda f: ["plan", UT, "--planner", "apf", "--max-steps", "0b11"],
                                                 r"--max-steps: max_steps must be a whole number .* got '0b11'"),
    "400-digit start": (lambda f: ["plan", f("d1.yaml", open(UT).read().replace("start: [10, 25, 0.0]",
                                                                               f"start: [{'9' * 400}, 25]"))],
                        r"d1\.yaml: start must be 2 to 3 finite numbers, got \[9{20,40}\.\.\.9{20,40}, 25\]"),
    "400-digit size": (lambda f: ["plan", f("d2.yaml", scene_text(size=[int("9" * 400), 50]))],
                       r"d2\.yaml: size must be \[width, height\], two whole numbers of cells >= 1"),
    "NUL in map:": (lambda f: ["plan", f("nul.yaml", scene_text(map="a\0b.map"))],
                    r"nul\.yaml: map file must be a file name without NUL bytes"),
    "map_server negate: true": (lambda f: ["plan", ros_scene(f, "r7", meta=ROS_YAML.replace("negate: 0",
                                                                                          "negate: true"))],
                                r"m\.yaml: negate must be 0 or 1, got True"),
    "a map that is /proc/self/environ": (lambda f: ["plan", linked_map(f, "/proc/self/environ")],
                                         r"e\.map: not a text file: a NUL byte at offset \d+$"),
    "--scheduler not-a-url": (lambda f: ["sweep", "--planner", "astar", "--scenes", UT, "--scheduler", "not-a-url"],
                              r"--scheduler: scheduler must be an address tcp://HOST:PORT .*got 'not-a-url'"),
    "--scheduler nobody there": (lambda f: ["sweep", "--planner", "astar", "--scenes", UT, "--no-progress",
                                            "--scheduler", f"tcp://127.0.0.1:{free_port()}"],
                                 r"scheduler tcp://127\.0\.0\.1:\d+: cannot connect"),
    # issue 29, round three (found by this round's own probe)
    "--max-cells 20 digits (a whole number past a float)": (lambda f: ["plan", UT, "--max-cells", "9" * 20],
                                                            r"--max-cells: must be a whole number in "
                                                            r"\[1, 1000000000000\], got 9{20}"),
    # argparse's own errors, in the same format
    "--track-speed 1e-300 (a short message, not a 300-digit step count)": (
        lambda f: ["plan", UT, "--track", "pure-pursuit", "--track-speed", "1e-300"],
        r"--track: max_time / dt must be at most \d+ steps, got 5\.2e\+303 \(the default max_time, .{0,40} "
        r"from the speed 1e-300 m/s\)$"),
    "unknown command": (lambda f: ["frobnicate"], r"command: invalid choice: 'frobnicate'"),
    "no command": (lambda f: [], r"command: required"),
    "unknown option": (lambda f: ["plan", UT, "--bogus"], r"--bogus: not an option or argument"),
    "--every x": (lambda f: ["scen", str(f.dir / "t.map.scen"), "--every", "x"], r"--every: must be a whole number"),
    "unknown planner": (lambda f: ["plan", UT, "--planner", "nope"], r"--planner: invalid choice: 'nope'"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_line_and_exit_2(name, files, capsys):
    argv, pattern = CASES[name]
    code = main(argv(files))
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, (name, err)
    assert len(lines) == 1 and lines[0].startswith("hybridplan: error: "), err
    assert re.search(pattern, lines[0]), lines[0]


def test_a_good_run_still_works_and_yaml_12_numbers_are_numbers(files, capsys):
    # 1e3 is a number on the command line (YAML 1.1 would make it text)
    assert main(["plan", UT, "--planner", "apf", "--k-rep", "1e2", "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["planner"] == "apf"
    assert main(["plan", ros_scene(files, "ok"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["reached"] is True


def test_library_errors_are_the_projects_own():
    g = GridMap(np.zeros((3, 3), dtype=bool))
    for cell in [(math.nan, 0), (0.9, 1), ("1", 1), (1e300, 0), (True, 1), (1, 2, 3)]:
        with pytest.raises(HybridPlanError):
            g.check_free(cell)
    from hybridplan.planners.grid_search import astar

    with pytest.raises(ParameterError, match="two whole numbers"):
        astar(g, (0.9, 0), (2, 2))
    with pytest.raises(SceneError, match="folds back"):
        Polygon(((0, 0), (2, 0), (1, 0)))
    with pytest.raises(SceneError, match="edges 0 and 2"):
        Polygon(((0, 0), (2, 2), (2, 0), (0, 2)))
    assert len(Polygon(((0, 0), (4, 0), (4, 4), (2, 1), (0, 4))).vertices) == 5  # concave but simple
    with pytest.raises(HybridPlanError, match="beyond floating point"):
        GridMap(np.zeros((2, 2), dtype=bool), resolution=1e308, origin=(1e308, 0))
    from hybridplan.analysis.runner import parameter_grid
    from hybridplan.smoothing import fit_curve

    with pytest.raises(ParameterError, match="1002001 combinations, more than the 1000000"):
        parameter_grid({"a": range(1001), "b": range(1001)})  # refused before the product is built
    with pytest.raises(ParameterError, match="samples must be a whole number in \\[2, 1000000\\]"):
        fit_curve([[0, 0], [1, 1], [2, 0]], "bezier").sample(10**9)
    with pytest.raises(HybridPlanError, match="more than 100 aliases"):
        load_yaml("a: &a [1]\nb: [" + ", ".join(["*a"] * 101) + "]", "x")


def test_grid_descent_grows_its_path_instead_of_allocating_max_steps():
    from hybridplan.planners.grid_potential import apf_grid

    corridor = GridMap(np.zeros((1, 3000), dtype=bool))  # 2999 steps from end to end: the path doubles twice
    runs = {m: apf_grid(corridor, (0, 0), (0, 2999), max_steps=m) for m in (3, 2998, 2999, 10_000_000)}
    assert runs[3].outcome == "max_steps" and runs[3].cells.tolist() == [[0, 0], [0, 1], [0, 2], [0, 3]]
    assert runs[2998].outcome == "max_steps" and len(runs[2998].cells) == 2999
    for m in (2999, 10_000_000):  # 10^7 would be 160 MB allocated up front
        assert runs[m].outcome == "reached"
        assert runs[m].cells.tolist() == [[0, c] for c in range(3000)]


def test_sampling_planners_keep_their_time_budget():
    from hybridplan import plan

    res = plan(UT, "rrtstar", iterations=10_000_000, time_budget=0.2)
    assert res.info["stopped_by"] == "time_budget"
    assert res.info["solve_ms"] < 20_000  # it stopped long before its ten million iterations
    assert plan(UT, "rrtstar", iterations=300).info["stopped_by"] == "iterations"


def test_sweep_exit_status_and_strict(files, capsys):
    blocked = files("blocked.yaml", scene_text(obstacles=SCENE["obstacles"] + [{"rect": [0, 0, 100, 50]}]))
    args = ["sweep", "--planner", "astar", "--no-progress", "--scenes"]
    assert main(args + [UT]) == 0
    assert main(args + [blocked]) == 1  # every run failed
    assert "1 of 1 runs failed" in capsys.readouterr().err
    assert main(args + [UT, blocked]) == 0  # some failed: the table says which
    assert main(args + [UT, blocked, "--strict"]) == 1


def test_corrupt_journal_lines_are_named_and_skipped(files, capsys):
    out = files.dir / "runs"
    args = ["sweep", "--planner", "astar", "--scenes", UT, "-p", "weight", "1", "2", "--out", str(out),
            "--no-progress"]
    assert main(args) == 0
    journal = out / "runs.jsonl"
    lines = journal.read_text().splitlines()
    journal.write_text("\n".join([lines[0], "{not json", "[1, 2]", '{"key": 5}']) + "\n")
    capsys.readouterr()
    assert main(args) == 0
    io = capsys.readouterr()
    assert "runs.jsonl: line(s) 2, 3, 4 are not run records; skipped" in io.err
    assert "2 runs (1 computed, 1 already done)" in io.out
    assert all(line.startswith("hybridplan: warning: ") for line in io.err.strip().splitlines())


# ------------------------------------------------------------------------------------------------- fuzzing

#: What a number in a file may be replaced by (mutation kind 5): the values that once got through.
TOKENS = [b"-1", b"0", b"1e308", b"-1e308", b".nan", b".inf", b"99999999", b"0.9", b"1e-300", b"true", b"'25'",
          b"[1, 2]", b"{}", b"", b"3", b"0.0",
          # issue 29: YAML 1.1 forms, a 400-digit number, a terminal escape, a NUL, an alias
          b"020", b"1:05", b"0b101", b"2_0", b"9" * 400, b'"\\e[2J"', b'"a\\0b"', b"*x", b"1.7e308"]


def mutate(data: bytes, ops) -> bytes:
    """Apply (kind, position, payload) edits: flip a byte, insert bytes, delete a run, duplicate a line, cut,
    or replace a number by a hostile token (kinds 5 and up, the most common: the file stays well-formed)."""
    b = bytearray(data)
    for kind, pos, payload in ops:
        if not b:
            b = bytearray(payload)
            continue
        i = pos % len(b)
        if kind >= 5:
            found = list(re.finditer(rb"-?[0-9]+(\.[0-9]+)?", bytes(b)))
            if found:
                m = found[pos % len(found)]
                b[m.start():m.end()] = TOKENS[(payload[0] if payload else pos) % len(TOKENS)]
            continue
        if kind == 0:
            b[i] ^= (payload[0] if payload else 0xFF) or 1
        elif kind == 1:
            b[i:i] = payload
        elif kind == 2:
            del b[i:i + 1 + len(payload)]
        elif kind == 3:
            lines = bytes(b).split(b"\n")
            k = i % len(lines)
            lines.insert(k, lines[k])
            b = bytearray(b"\n".join(lines))
        else:
            del b[i:]
    return bytes(b)


OPS = st.lists(st.tuples(st.integers(0, 7), st.integers(0, 10_000), st.binary(max_size=8)), min_size=1, max_size=4)
FUZZ = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def only_our_errors(fn, *args):
    try:
        return fn(*args)
    except HybridPlanError:
        return None


@FUZZ
@given(ops=OPS)
def test_fuzz_movingai_map_and_scen(tmp_path, ops):
    p = tmp_path / "f.map"
    p.write_bytes(mutate(MAP.encode(), ops))
    g = only_our_errors(read_movingai_map, p)
    assert g is None or g.occupancy.size <= 2 * len(p.read_bytes())
    p = tmp_path / "f.map.scen"
    p.write_bytes(mutate(SCEN.encode(), ops))
    rows = only_our_errors(read_movingai_scen, p)
    assert rows is None or all(0 <= r.start_xy[0] < r.width and r.optimal >= 0 for r in rows)


@FUZZ
@given(ops=OPS, which=st.sampled_from(["yaml", "pgm"]))
def test_fuzz_ros_map(tmp_path, ops, which):
    (tmp_path / "m.pgm").write_bytes(mutate(PGM, ops) if which == "pgm" else PGM)
    (tmp_path / "m.yaml").write_bytes(mutate(ROS_YAML.encode(), ops) if which == "yaml" else ROS_YAML.encode())
    g = only_our_errors(read_ros_map, tmp_path / "m.yaml")
    assert g is None or g.occupancy.dtype == bool


HOSTILE = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), st.floats(allow_nan=True),
                    st.text(max_size=5), st.lists(st.one_of(st.integers(-5, 200), st.floats(), st.text(max_size=2)),
                                                  max_size=5), st.dictionaries(st.text(max_size=3), st.integers(),
                                                                               max_size=2))


@FUZZ
@given(key=st.sampled_from(sorted(SCENE) + ["moving_obstacles", "vehicle", "map"]), value=HOSTILE,
       ops=st.one_of(st.none(), OPS))
def test_fuzz_scene(tmp_path, monkeypatch, key, value, ops):
    monkeypatch.setenv("HYBRIDPLAN_MAX_CELLS", "200000")
    if key == "obstacles" and isinstance(value, list):
        value = [{"polygon": value}, {"rect": value}]
    text = scene_text(**{key: value}).encode()
    p = tmp_path / "s.yaml"
    p.write_bytes(mutate(text, ops) if ops else text)
    scene = only_our_errors(load_scene, p)
    if scene is not None and scene.grid.occupancy.size <= 5_000:
        from hybridplan import plan

        res = only_our_errors(plan, scene, "astar")
        assert res is None or res.reached in (True, False)


def _capped():
    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))  # 3 GB of address space
    resource.setrlimit(resource.RLIMIT_CPU, (90, 90))


# Runs each command line of argv lists (JSON on stdin) through main() in this one capped process (the import
# is paid once), and prints each one's exit status and stderr as JSON.
DRIVER = """
import contextlib, io, json, sys
from hybridplan.cli import main
out = []
for argv in json.load(sys.stdin):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except BaseException as e:  # anything that escapes main is a failure of the test
            code = f"{type(e).__name__}: {e}"
    out.append([code, err.getvalue()])
print(json.dumps(out))
"""


def test_fuzz_command_line_in_capped_subprocesses(tmp_path):
    """Mutated inputs through the command line: exit 0, 1 or 2, one error line, nothing written but --plot."""
    rng = random.Random(13)
    work = tmp_path / "in"
    work.mkdir()
    (work / "t.map").write_text(MAP)
    (work / "t.map.scen").write_text(SCEN)
    (work / "m.pgm").write_bytes(PGM)
    (work / "m.yaml").write_text(ROS_YAML)
    runs = []
    bases = [(open(UT, "rb").read(), "s.yaml"), (SCEN.encode(), "x.map.scen"), (MAP.encode(), "x.map"),
             (ROS_YAML.encode(), "r.yaml"), (PGM, "r.pgm")]
    for i in range(3):
        for base, name in bases:
            ops = [(rng.randrange(8), rng.randrange(10_000), bytes(rng.randrange(256) for _ in range(3)))
                   for _ in range(1 + i)]
            target = work / f"{i}-{name}"
            target.write_bytes(mutate(base, ops))
            if name == "s.yaml":
                runs.append(["plan", str(target), "--plot", str(tmp_path / "out" / f"{i}.png")])
            elif name == "x.map.scen":
                runs.append(["scen", str(target), "--map", str(work / "t.map")])
            elif name == "x.map":
                runs.append(["scen", str(work / "t.map.scen"), "--map", str(target)])
            else:
                meta = target.name if name == "r.yaml" else "m.yaml"
                if name == "r.pgm":
                    (work / f"{i}-m.yaml").write_text(ROS_YAML.replace("m.pgm", target.name))
                    meta = f"{i}-m.yaml"
                scene = work / f"{i}-{name}-s.yaml"
                scene.write_text(f"name: r\nmap: {meta}\nstart: [0.5, 0.5]\ngoal: [3.5, 2.5]\n")
                runs.append(["plan", str(scene)])
    before = sorted(p.name for p in work.iterdir())
    # the installed command itself, once; then every run through main() in one capped process
    p = subprocess.run([sys.executable, "-m", "hybridplan.cli", *runs[0]], capture_output=True, text=True,
                       timeout=120, cwd=work, preexec_fn=_capped)
    results = [[p.returncode, p.stderr]]
    p = subprocess.run([sys.executable, "-c", DRIVER], input=json.dumps(runs[1:]), capture_output=True, text=True,
                       timeout=180, cwd=work, preexec_fn=_capped)
    assert p.returncode == 0, p.stderr[-3000:]
    results += json.loads(p.stdout)
    assert len(results) == len(runs) == 15
    for argv, (code, err) in zip(runs, results):
        assert code in (0, 1, 2), (argv, code, err[-2000:])
        assert "Traceback" not in err, (argv, err[-2000:])
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("hybridplan: error: "), (argv, err)
    assert sorted(p.name for p in work.iterdir()) == before  # nothing written beside the inputs
    assert {p.name for p in tmp_path.iterdir()} <= {"in", "out"}
