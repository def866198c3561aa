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

import pytest

from hybridplan import data_path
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
