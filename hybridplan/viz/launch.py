"""``hybridplan explore SCENE.yaml``: JupyterLab on a notebook that opens the explorer on a scene.

:func:`explorer_notebook` is the notebook (a title, the import,
``explore(scene)``); :func:`launch` writes it, starts JupyterLab
on its folder on a local port with a fresh token, waits until the server
answers, prints the URL and serves until interrupted.

Examples
--------
>>> nb = explorer_notebook("../data/u-trap.yaml", planner="apf")
>>> nb["cells"][-1]["source"]
"explore('../data/u-trap.yaml', planner='apf')"
"""

from __future__ import annotations

import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from ..exceptions import HybridPlanError
from ..optional import require
from ..planners.registry import get_spec
from ..world.catalog import resolve_scene
from ..world.scene import load_scene

__all__ = ["explorer_notebook", "lab_command", "launch"]


def explorer_notebook(scene_ref: str, planner: str | None = None) -> dict:
    """The notebook (nbformat 4, as a dict) that opens the explorer on ``scene_ref`` (a path as the kernel sees it)."""
    call = f"explore({scene_ref!r}" + (f", planner={planner!r}" if planner else "") + ")"

    def cell(kind, source):
        out = {"cell_type": kind, "metadata": {}, "source": source}
        if kind == "code":
            out.update(execution_count=None, outputs=[])
        return out

    return {
        "nbformat": 4, "nbformat_minor": 5,
        "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                     "language_info": {"name": "python"}},
        "cells": [cell("markdown", f"# Exploring `{scene_ref}`\n\nRun the cells (Run > Run All Cells); then click "
                                   "the map to move the goal, move the sliders, switch planner, paint obstacles."),
                  cell("code", "from hybridplan import explore"),
                  cell("code", call)],
    }


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def lab_command(root, port: int, token: str) -> list[str]:
    """The command line that serves ``root`` with JupyterLab on ``127.0.0.1:port`` behind ``token``."""
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
           "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    return cmd


def launch(scene, *, directory=".", port: int | None = None, planner: str | None = None, timeout: float = 120,
           out=None) -> int:
    """Write ``directory/explore-<scene>.ipynb`` (unless it exists), serve it with JupyterLab, print its URL.

    Returns JupyterLab's exit status (0 after Ctrl-C).  A bad scene or
    planner raises before anything starts; a server that does not come up
    raises :class:`~hybridplan.exceptions.HybridPlanError` with its last words.
    """
    out = out or sys.stdout
    scene_path = resolve_scene(scene)
    load_scene(scene_path)                       # the scene is read (and checked) before anything starts
    if planner is not None:
        get_spec(planner)
    folder = Path(os.path.abspath(directory))
    if not folder.is_dir():
        raise HybridPlanError(f"--dir {directory}: not a folder")
    for module in ("jupyterlab", "ipywidgets", "ipympl"):
        require(module, "notebooks", "hybridplan explore")
    nb = folder / f"explore-{scene_path.stem}.ipynb"
    if nb.exists():
        print(f"using {nb} as it is", file=out)
    else:
        # relative when the scene is inside the folder (the pair can move together), else absolute
        where = Path(os.path.abspath(scene_path))
        ref = where.relative_to(folder).as_posix() if where.is_relative_to(folder) else str(where)
        nb.write_text(json.dumps(explorer_notebook(ref, planner), indent=1) + "\n")
        print(f"wrote {nb}", file=out)
    port = _free_port() if port is None else port
    token = secrets.token_hex(16)
    with tempfile.NamedTemporaryFile("w", prefix=f"hybridplan-explore-{scene_path.stem}-", suffix=".log",
                                     delete=False) as log_file:
        log = Path(log_file.name)
        proc = subprocess.Popen(lab_command(folder, port, token), stdout=log_file, stderr=subprocess.STDOUT)
        previous = _stop_on_sigterm()
        try:
            _wait_until_up(proc, port, token, timeout, log)
            print(f"JupyterLab is serving the explorer at\n  http://127.0.0.1:{port}/lab/tree/{nb.name}?token={token}\n"
                  f"Run its cells, then explore. Ctrl-C stops the server (its log: {log}).", file=out, flush=True)
            return proc.wait()
        except KeyboardInterrupt:
            return 0
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(15)
                except subprocess.TimeoutExpired:
                    proc.kill()


def _stop_on_sigterm():
    """Make SIGTERM stop the server like Ctrl-C does (so no JupyterLab is left behind); the old handler."""
    def stop(signum, frame):
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGTERM, stop)
    except ValueError:   # not the main thread: leave signals alone
        return None


def _wait_until_up(proc, port: int, token: str, timeout: float, log: Path):
    deadline = time.monotonic() + timeout
    while True:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}", timeout=2)
            return
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            tail = log.read_text().strip().splitlines()[-1:] if log.exists() else []
            why = f"exit status {proc.poll()}" if proc.poll() is not None else f"no answer within {timeout:g} s"
            raise HybridPlanError(f"JupyterLab did not start on port {port} ({why})"
                                  + (f": {tail[0]}" if tail else ""))
        time.sleep(0.2)
