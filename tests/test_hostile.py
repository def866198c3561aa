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


def test_a_parquet_table_takes_a_column_that_mixes_numbers_and_text(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    nb = _notebook(tmp_path / "n.ipynb", "from hybridplan.repro.report import record_numbers\n"
                                         "record_numbers('r', {'v': k}, results_file)")
    assert main(["sweep", str(nb), "-p", "k", "1", "abc", "--out", str(tmp_path / "nb"), "--format", "parquet",
                 "--no-progress"]) == 0
    table = pd.read_parquet(tmp_path / "nb" / "results.parquet")
    assert table["k"].tolist() == ["1", "abc"] and table["r: v"].tolist() == ["1", "abc"]


def test_unreached_runs_have_no_length_in_the_json(capsys):
    assert main(["plan", str(data_path("u-trap.yaml")), "--planner", "apf", "--json"]) == 1
    out = strict(capsys.readouterr().out)
    assert out["reached"] is False and out["length"] is None and out["driven_length"] > 0


def _cli(*argv, cwd=None, **kw):
    """The installed command in a process of its own (its real stdout: an unencodable answer shows there)."""
    argv = [os.fsencode(a) if isinstance(a, (str, Path)) else a for a in argv]
    kw.setdefault("capture_output", True)
    return subprocess.run([os.fsencode(sys.executable), b"-m", b"hybridplan.cli", *argv], timeout=300, cwd=cwd,
                          **kw)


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
