"""Hostile inputs, round two (issue 29): no code run from the working folder, no file clobbered through a link,
no answer that is not true.

The explorer's server (nothing imported from its folder, the token never on a command line nor handed to a
program that is not ours, no notebook written through a link), sweep folders in which someone planted links,
journals whose records are forged or torn, strict JSON, and run keys that follow the content of what a run
reads.  The one-line errors of the command line are in ``test_hardening.py``'s table.
"""

import http.server
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pandas as pd
import pytest
import yaml

from hybridplan import data_path
from hybridplan.analysis import sweep
from hybridplan.cli import main
from hybridplan.exceptions import HybridPlanError
from hybridplan.viz import launch as lab

UT = str(data_path("u-trap.yaml"))


def strict(text: str):
    """JSON that has no NaN or Infinity (Python's json reads them unless told not to)."""
    def refuse(word):
        raise ValueError(f"not strict JSON: {word}")

    return json.loads(text, parse_constant=refuse)


# ------------------------------------------------------------------------------------------ the explorer


class _Recorder(http.server.BaseHTTPRequestHandler):
    """A program that is not JupyterLab, answering 200 to everything and keeping every path it was sent."""

    def do_GET(self):
        self.server.paths.append(self.path)
        self.send_response(200)
        self.end_headers()
        self.wfile.write(b'{"version": "0"}')

    def log_message(self, *args):
        pass


@pytest.fixture
def foreign():
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Recorder)
    srv.paths = []
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


class _FakeLab:
    """What ``subprocess.Popen`` gives ``launch`` instead of a JupyterLab: alive until waited for."""

    started = []

    def __init__(self, cmd, **kw):
        type(self).started.append((cmd, kw))
        self.pid = os.getpid()

    def poll(self):
        return None

    def wait(self, timeout=None):
        return 0

    def terminate(self):
        pass


@pytest.fixture
def fake_popen(monkeypatch):
    _FakeLab.started = []
    monkeypatch.setattr(lab.subprocess, "Popen", _FakeLab)
    return _FakeLab.started


def test_the_lab_imports_nothing_from_its_working_folder_and_gets_the_token_by_its_environment(tmp_path):
    (tmp_path / "jupyterlab.py").write_text("open('PLANTED', 'w').write('ran')\n")
    cmd = lab.lab_command(tmp_path, 8888)
    env = lab.lab_environment("s3cret-token")
    assert "s3cret-token" not in " ".join(cmd) and env["JUPYTER_TOKEN"] == "s3cret-token"
    probe = cmd[:cmd.index("jupyterlab") + 1] + ["--version"]  # the same interpreter and flags
    p = subprocess.run(probe, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.strip()[:1].isdigit(), p.stderr[-500:]
    assert not (tmp_path / "PLANTED").exists()


def test_launch_passes_the_token_in_the_environment_only(tmp_path, monkeypatch, fake_popen):
    monkeypatch.setattr(lab, "_wait_until_up", lambda *a, **k: None)
    printed = []
    monkeypatch.setattr(lab, "print", lambda *a, **k: printed.append(" ".join(map(str, a))), raising=False)
    assert lab.launch(UT, directory=tmp_path) == 0
    (cmd, kw), = fake_popen
    token = kw["env"]["JUPYTER_TOKEN"]
    assert len(token) >= 32 and token not in " ".join(map(str, cmd))
    assert kw["env"]["PYTHONSAFEPATH"] == "1" and "-P" in cmd[:cmd.index("-m")]


def test_a_foreign_server_on_the_port_is_never_handed_the_token(tmp_path, foreign, fake_popen):
    port = foreign.server_address[1]
    with pytest.raises(HybridPlanError, match=f"--port {port}: another program already listens there"):
        lab.launch(UT, directory=tmp_path, port=port)
    assert not fake_popen and not any("token" in p for p in foreign.paths)


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux's /proc to tell who listens")
def test_waiting_for_the_lab_never_asks_a_listener_that_is_not_the_lab(tmp_path, foreign):
    """The port was taken after the check (a race): the program there is not asked anything."""
    port = foreign.server_address[1]
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        with pytest.raises(HybridPlanError, match="no answer within"):
            lab._wait_until_up(child, port, 1.0, tmp_path / "log")
    finally:
        child.kill()
        child.wait()
    assert foreign.paths == []


@pytest.mark.parametrize("target", ["missing.ipynb", "present.ipynb"])
def test_the_notebook_is_never_written_or_served_through_a_link(tmp_path, fake_popen, target):
    victim = tmp_path / "elsewhere"
    victim.mkdir()
    (victim / "present.ipynb").write_text("precious")
    served = tmp_path / "served"
    served.mkdir()
    (served / "explore-u-trap.ipynb").symlink_to(victim / target)
    with pytest.raises(HybridPlanError, match="explore-u-trap.ipynb is a symbolic link"):
        lab.launch(UT, directory=served)
    assert sorted(p.name for p in victim.iterdir()) == ["present.ipynb"]
    assert (victim / "present.ipynb").read_text() == "precious" and not fake_popen


# ----------------------------------------------------------------------------------- sweep folders


@pytest.mark.parametrize("entry", [".lock", "runs.jsonl", "results.csv", "results.csv.tmp"])
@pytest.mark.parametrize("dangling", [False, True])
def test_a_link_planted_in_a_sweep_folder_never_has_its_target_written(tmp_path, entry, dangling):
    out = tmp_path / "runs"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    if not dangling:
        victim.write_text("precious\n")
    (out / entry).symlink_to(victim)
    if entry.endswith(".tmp"):  # the old fixed temporary name: now a random one, so the link is never touched
        assert len(sweep("astar", [UT], out=out, progress=False)) == 1
    else:
        with pytest.raises(HybridPlanError, match=f"{entry}: is a symbolic link"):
            sweep("astar", [UT], out=out, progress=False)
    assert victim.exists() != dangling
    assert dangling or victim.read_text() == "precious\n"


def test_the_command_line_names_the_planted_link_in_one_line(tmp_path, capsys):
    out = tmp_path / "runs"
    out.mkdir()
    (out / "runs.jsonl").symlink_to(tmp_path / "victim")
    assert main(["sweep", "--planner", "astar", "--scenes", UT, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith("runs.jsonl: is a symbolic link; remove it (files here are never "
                                             "written or read through a link)")
    assert not (tmp_path / "victim").exists()


def _notebook(path, body="x = 1"):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("k = 1\nscene = ''\nfigures_dir = '.'\nresults_file = None",
                                          metadata={"tags": ["parameters"]}),
                nbformat.v4.new_code_cell(body)]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def test_a_notebook_sweep_refuses_a_linked_notebooks_folder(tmp_path):
    from hybridplan.analysis import notebook_sweep

    nb = _notebook(tmp_path / "n.ipynb")
    out = tmp_path / "out"
    out.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "notebooks").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(HybridPlanError, match="notebooks: is a symbolic link"):
        notebook_sweep(nb, {"k": [1]}, out, progress=False)
    assert not list(elsewhere.iterdir())


# ------------------------------------------------------------------------------ journals and JSON


def _journal_sweep(out, capsys, weights=("1", "2")):
    code = main(["sweep", "--planner", "astar", "--scenes", UT, "-p", "weight", *weights, "--out", str(out),
                 "--no-progress"])
    io = capsys.readouterr()
    return code, io.out, io.err


def test_forged_and_torn_journal_records_are_named_and_computed_again(tmp_path, capsys):
    out = tmp_path / "runs"
    assert _journal_sweep(out, capsys)[0] == 0
    journal = out / "runs.jsonl"
    first, second = (json.loads(line) for line in journal.read_text().splitlines())
    forged = dict(first, reached="yes")
    negative = dict(second, length=-5)
    torn = {"key": second["key"], "scene": "u-trap"}
    wrong_seed = dict(first, seed="abc")
    journal.write_text("".join(json.dumps(r) + "\n" for r in (forged, negative, torn, wrong_seed)))
    code, said, err = _journal_sweep(out, capsys)
    assert code == 0 and "2 runs (2 computed, 0 already done)" in said
    assert f"runs.jsonl:1: not a record of this run: reached must be true or false, got 'yes'" in err
    assert "runs.jsonl:2: not a record of this run: length must be a number >= 0 or null, got -5" in err
    assert "runs.jsonl:3: not a record of this run: query is missing" in err
    assert "runs.jsonl:4: not a record of this run: seed is 'abc', the run's is None" in err
    table = pd.read_csv(out / "results.csv")
    assert table.reached.tolist() == [True, True] and (table.length > 0).all()
    code, said, err = _journal_sweep(out, capsys)  # the valid copies appended after the forged ones are taken
    assert code == 0 and "2 runs (0 computed, 2 already done)" in said


def test_the_journal_and_the_json_output_are_strict_json(tmp_path, capsys):
    blocked = tmp_path / "blocked.yaml"
    data = yaml.safe_load(open(UT))
    data["obstacles"] = data["obstacles"] + [{"rect": [40, 0, 2, 50]}]  # a wall from edge to edge
    blocked.write_text(yaml.safe_dump(data))
    out = tmp_path / "runs"
    assert main(["sweep", "--planner", "astar", "--scenes", str(blocked), "--out", str(out), "--no-progress"]) == 0
    line, = (out / "runs.jsonl").read_text().splitlines()
    assert strict(line)["reached"] is False and strict(line)["length"] is None
    (tmp_path / "wall.map").write_text("type octile\nheight 2\nwidth 5\nmap\n..@..\n..@..\n")
    (tmp_path / "wall.map.scen").write_text("version 1\n0\twall.map\t5\t2\t0\t0\t4\t0\t4\n")
    capsys.readouterr()
    assert main(["scen", str(tmp_path / "wall.map.scen"), "--json"]) == 1
    row, = strict(capsys.readouterr().out)["rows"]
    assert row["length"] is None and row["rel_error"] is None and row["ok"] is False


# ------------------------------------------------------------------------------------ run keys


OPEN_MAP = "type octile\nheight 3\nwidth 6\nmap\n......\n......\n......\n"


def test_a_sweep_runs_again_when_the_scenes_map_file_changes(tmp_path):
    (tmp_path / "m.map").write_text(OPEN_MAP)
    scene = tmp_path / "s.yaml"
    scene.write_text("name: s\nmap: m.map\nstart: [0.5, 1.5]\ngoal: [5.5, 1.5]\n")
    out = tmp_path / "runs"
    first = sweep("astar", [scene], out=out, progress=False)
    assert first.attrs["computed"] == 1 and first.reached.tolist() == [True]
    (tmp_path / "m.map").write_text(OPEN_MAP.replace("......\n" * 3, "...@..\n" * 3))  # a wall across
    again = sweep("astar", [scene], out=out, progress=False)
    assert again.attrs["computed"] == 1 and again.reached.tolist() == [False]


def test_a_notebook_sweep_keys_by_the_notebooks_content_not_its_name(tmp_path):
    from hybridplan.analysis import notebook_sweep

    body = "from hybridplan.repro.report import record_numbers\nrecord_numbers('r', {'v': %d}, results_file)"
    nb = _notebook(tmp_path / "n.ipynb", body % 1)
    out = tmp_path / "out"
    assert notebook_sweep(nb, {"k": [1]}, out, progress=False)["r: v"].tolist() == [1]
    _notebook(nb, body % 2)  # edited: run again
    df = notebook_sweep(nb, {"k": [1]}, out, progress=False)
    assert df.attrs["computed"] == 1 and df["r: v"].tolist() == [2]
    (tmp_path / "other").mkdir()  # another notebook of the same name
    df = notebook_sweep(_notebook(tmp_path / "other" / "n.ipynb", body % 3), {"k": [1]}, out, progress=False)
    assert df.attrs["computed"] == 1 and df["r: v"].tolist() == [3]
    with pytest.raises(HybridPlanError, match="results_file: the sweep gives each run its own results_file"):
        notebook_sweep(nb, {"results_file": ["mine.jsonl"]}, out, progress=False)


# ------------------------------------------------------------------------- YAML 1.2 and library calls


def test_yaml_is_read_as_yaml_12(tmp_path):
    from hybridplan.cli_args import scalar
    from hybridplan.world.formats import load_yaml
    from hybridplan.world.scene import load_scene

    assert [scalar(t, "x") for t in ("010", "020", "0o17", "0x1F", "1e3", "yes", "1:05", "2_0", "2001-12-14")] == \
        [10, 20, 15, 31, 1000.0, "yes", "1:05", "2_0", "2001-12-14"]
    scene = tmp_path / "s.yaml"
    scene.write_text(open(UT).read().replace("start: [10, 25, 0.0]", "start: [020, 25]"))
    assert load_scene(scene).start == (20.0, 25.0)  # YAML 1.1 read 16
    with pytest.raises(HybridPlanError, match="'yes' is not a YAML 1.2 truth value"):
        load_yaml("a: !!bool yes", "x")


def test_a_billion_laughs_within_the_alias_limit_is_refused_in_a_short_message(tmp_path, capsys):
    levels = ["l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    levels += [f"l{k}: &l{k} [{', '.join([f'*l{k - 1}'] * 10)}]" for k in range(1, 7)]  # 60 aliases, 10**7 items
    scene = tmp_path / "laughs.yaml"
    scene.write_text("\n".join(levels) + "\nsize: [10, 10]\nstart: *l6\ngoal: [1, 1]\n")
    assert len(scene.read_bytes()) < 600
    assert main(["plan", str(scene)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and len(err[0]) < 400, err[0][:300]
    assert "its aliases expand to" in err[0] and "more than the 100000 allowed" in err[0]


def test_the_cell_limit_variable_is_ascii_digits(monkeypatch, capsys):
    for text in ("²", "1" * 400, "-5", "1e6"):
        monkeypatch.setenv("HYBRIDPLAN_MAX_CELLS", text)
        assert main(["plan", UT]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "$HYBRIDPLAN_MAX_CELLS must be a whole number of cells >= 1" in err[0]


def test_library_calls_take_what_the_loaders_take_and_refuse_the_rest():
    import numpy as np

    from hybridplan.exceptions import MapError, ParameterError
    from hybridplan.world.grid import GridMap
    from hybridplan.world.scene import load_scene

    assert load_scene(UT.encode()).name == "u-trap"  # a bytes path, as open() takes
    with pytest.raises(ParameterError, match="scene file must be a file name"):
        load_scene(3)
    occ = np.zeros((2, 3), dtype=bool)
    for kw, message in [(dict(origin="12"), "origin"), (dict(resolution="0.5"), "resolution"),
                        (dict(resolution=True), "resolution"), (dict(origin=(1, 2, 3)), "origin"),
                        (dict(occupancy=occ.astype(complex)), "occupancy"),
                        (dict(occupancy=occ.astype(str)), "occupancy")]:
        with pytest.raises((MapError, ParameterError), match=message):
            GridMap(kw.pop("occupancy", occ), **kw)
    g = GridMap(occ, resolution=np.float32(0.5), origin=np.array([1, 2]))
    assert (g.resolution, g.origin) == (0.5, (1.0, 2.0))
    with pytest.raises(ParameterError, match="two whole numbers"):
        g.check_free((np.int64(0), 10**400))  # numpy's isfinite raised TypeError on it


# ----------------------------------------------------------------- what reaches the terminal


def _cli(*argv, cwd=None, **kw):
    """The installed command in a process of its own (its real stdout: an unencodable answer shows there)."""
    argv = [os.fsencode(a) if isinstance(a, (str, Path)) else a for a in argv]
    kw.setdefault("capture_output", True)
    return subprocess.run([os.fsencode(sys.executable), b"-m", b"hybridplan.cli", *argv], timeout=300, cwd=cwd,
                          **kw)


def test_terminal_escapes_and_unencodable_text_are_printed_escaped(tmp_path):
    scene = tmp_path / "s.yaml"
    text = open(UT).read().replace("name: u-trap", 'name: "\\e[2J\\e]0;owned\\a\\ud800 room"')
    assert text != open(UT).read()
    scene.write_text(text)
    p = _cli("plan", scene)
    assert p.returncode == 0 and b"\x1b" not in p.stdout and b"\x07" not in p.stdout, p.stderr[-2000:]
    assert p.stdout.startswith(b"\\x1b[2J\\x1b]0;owned\\x07\\ud800 room: astar reached")
    missing = os.fsencode(tmp_path) + b"/\x1b[31mred\xff.yaml"  # an escape and a byte that is not UTF-8
    p = _cli("plan", missing)
    assert p.returncode == 2 and b"\x1b" not in p.stderr and p.stderr.count(b"\n") == 1, p.stderr
    assert b"\\x1b[31mred\\udcff.yaml" in p.stderr


def test_a_sweep_over_a_file_name_that_is_not_utf8_works_and_reruns(tmp_path):
    odd = os.fsencode(tmp_path) + b"/caf\xe9.yaml"
    with open(odd, "wb") as fh:
        fh.write(open(UT, "rb").read())
    out = tmp_path / "runs"
    for computed in (1, 0):
        p = _cli("sweep", "--planner", "astar", "--scenes", odd, "--out", out, "--no-progress")
        assert p.returncode == 0 and f"({computed} computed".encode() in p.stdout, p.stderr[-2000:]
    assert pd.read_csv(out / "results.csv").scene.tolist() == ["caf\\udce9"]


def test_a_notebook_parameter_that_utf8_cannot_hold_is_one_error(tmp_path):
    nb = _notebook(tmp_path / "n.ipynb")
    for value in (b"caf\xe9", b'"caf\\udce9"'):  # bytes that are not UTF-8; a YAML escape of a lone surrogate
        p = _cli("sweep", nb, "-p", "scene", value, "--out", tmp_path / "o", "--no-progress")
        assert p.returncode == 2 and p.stderr.count(b"\n") == 1, p.stderr[-2000:]
        assert p.stderr.startswith(b"hybridplan: error: -p scene: "), p.stderr


@pytest.mark.parametrize("how", ["closed", "full"])
def test_plan_says_when_its_answer_cannot_be_written(how):
    if how == "closed":
        p = _cli("plan", UT, preexec_fn=lambda: os.close(1))
    else:
        with open("/dev/full", "wb") as full:
            p = _cli("plan", UT, "--json", stdout=full, stderr=subprocess.PIPE, capture_output=False)
    assert p.returncode == 2, p.stderr
    line, = p.stderr.decode().strip().splitlines()
    assert line.startswith("hybridplan: error: stdout: ")


def test_a_parquet_table_takes_a_column_that_mixes_numbers_and_text(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    nb = _notebook(tmp_path / "n.ipynb", "from hybridplan.repro.report import record_numbers\n"
                                         "record_numbers('r', {'v': k}, results_file)")
    assert main(["sweep", str(nb), "-p", "k", "1", "abc", "--out", str(tmp_path / "nb"), "--format", "parquet",
                 "--no-progress"]) == 0
    table = pd.read_parquet(tmp_path / "nb" / "results.parquet")
    assert table["k"].tolist() == ["1", "abc"] and table["r: v"].tolist() == ["1", "abc"]


# ------------------------------------------------------------------------------------------ --plot


def test_plot_never_replaces_an_input_and_replaces_another_file_only_when_told(tmp_path, capsys):
    from PIL import Image

    Image.new("L", (6, 4), 254).save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    scene = tmp_path / "s.yaml"
    scene.write_text("name: r\nmap: m.yaml\nstart: [0.5, 0.5]\ngoal: [5.5, 3.5]\n")
    image = (tmp_path / "m.png").read_bytes()
    for extra in ([], ["--overwrite"]):
        assert main(["plan", str(scene), "--plot", str(tmp_path / "m.png"), *extra]) == 2
        err = capsys.readouterr().err
        assert ("which this run reads" if extra else "exists; give --overwrite") in err
    (tmp_path / "alias.png").hardlink_to(tmp_path / "m.png")  # the map image by another name
    assert main(["plan", str(scene), "--plot", str(tmp_path / "alias.png"), "--overwrite"]) == 2
    assert "m.png, which this run reads" in capsys.readouterr().err
    assert (tmp_path / "m.png").read_bytes() == image
    out = tmp_path / "figs" / "out.pdf"
    assert main(["plan", str(scene), "--plot", str(out)]) == 0
    assert out.read_bytes().startswith(b"%PDF")  # the format its name says (it was a PNG under any name)
    assert main(["plan", str(scene), "--plot", str(out)]) == 2
    assert "out.pdf: exists; give --overwrite to replace it" in capsys.readouterr().err
    assert main(["plan", str(scene), "--plot", str(out), "--overwrite"]) == 0
    victim = tmp_path / "victim.png"
    victim.write_bytes(b"precious")
    (tmp_path / "link.png").symlink_to(victim)
    assert main(["plan", str(scene), "--plot", str(tmp_path / "link.png"), "--overwrite"]) == 2
    assert victim.read_bytes() == b"precious"


# ------------------------------------------------------------------------------------------- maps


@pytest.mark.parametrize("kind", ["pgm-65535", "pgm-1000", "png-16"])
def test_a_16_bit_map_is_read_at_its_depth(tmp_path, kind):
    """A dark wall (1000 of 65535) across a white 16-bit map: map_server reads it as occupied."""
    import numpy as np
    from PIL import Image

    from hybridplan import plan
    from hybridplan.world.scene import load_scene

    top = 1000 if kind == "pgm-1000" else 65535
    pix = np.full((3, 6), top, dtype=">u2")
    pix[:, 3] = top // 65  # 1000 of 65535, 15 of 1000: dark
    if kind == "png-16":
        Image.fromarray(pix.astype(np.uint16)).save(tmp_path / "m.png")
    else:
        (tmp_path / "m.png").write_bytes(f"P5\n6 3\n{top}\n".encode() + pix.tobytes())  # a PGM, named .png
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (tmp_path / "s.yaml").write_text("name: r\nmap: m.yaml\nstart: [0.5, 1.5]\ngoal: [5.5, 1.5]\n")
    scene = load_scene(tmp_path / "s.yaml")
    assert scene.grid.occupancy[:, 3].all() and scene.grid.occupancy.sum() == 3
    assert plan(scene, "astar").reached is False


@pytest.mark.parametrize("obstacle", [{"polygon": [[0, 0], [1.7e308, 0], [0, 1.7e308]]},
                                      {"polygon": [[-1.7e308, -1.7e308], [1.7e308, 0], [0, 1.7e308]]},
                                      {"rect": [0, 0, 1.7e308, 1e308]}, {"circle": [1, 1, 1.7e308]}])
def test_huge_coordinates_are_one_error_with_no_numpy_warning_before_it(tmp_path, capsys, obstacle):
    import warnings

    data = yaml.safe_load(open(UT))
    data["obstacles"] = [obstacle]
    scene = tmp_path / "huge.yaml"
    scene.write_text(yaml.safe_dump(data))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # numpy's overflow warnings, which leaked before
        assert main(["plan", str(scene)]) == 2
    err, = capsys.readouterr().err.strip().splitlines()
    assert "must be finite numbers of at most 1e+12 m in size" in err


def test_unreached_runs_have_no_length_in_the_json(capsys):
    assert main(["plan", str(data_path("u-trap.yaml")), "--planner", "apf", "--json"]) == 1
    out = strict(capsys.readouterr().out)
    assert out["reached"] is False and out["length"] is None and out["driven_length"] > 0


def test_rrtconnect_from_the_goal_is_a_path_of_length_0():
    from hybridplan import plan
    from hybridplan.planners.problem import Problem
    from hybridplan.world.scene import load_scene

    problem = Problem.from_scene(load_scene(UT)).with_endpoints((10.0, 25.0), (10.0, 25.0))
    for name in ("rrtconnect", "rrt"):
        res = plan(problem, name)
        assert res.reached and res.length == 0.0 and res.metrics.length == 0.0, (name, res.length)
