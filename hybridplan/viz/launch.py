"""``hybridplan explore SCENE.yaml``: JupyterLab on a notebook that opens the explorer on a scene.

:func:`explorer_notebook` is the notebook (a title, the import,
``explore(scene)``); :func:`launch` writes it, starts JupyterLab
on its folder on a local port with a fresh token, waits until the server
answers, prints the URL and serves until interrupted.

The server is started so that nothing in the folder it serves can run as
code or learn the token: Python's ``-P`` and ``PYTHONSAFEPATH=1`` keep the
working folder off ``sys.path`` (a ``jupyterlab.py`` in a downloaded scene
folder is not imported), the token travels in the child's environment
(``JUPYTER_TOKEN``), not on its command line where every local user can read
it, and the token is only ever sent to a listener that is the child itself.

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
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

from ..exceptions import HybridPlanError
from ..optional import require
from ..text import excerpt, shown
from ..planners.registry import get_spec
from ..world.catalog import resolve_scene
from ..world.scene import load_scene

__all__ = ["explorer_notebook", "lab_command", "lab_environment", "launch"]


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


def lab_command(root, port: int) -> list[str]:
    """The command line that serves ``root`` with JupyterLab on ``127.0.0.1:port``.

    ``-P``: the working folder is not put first on ``sys.path`` (``-m`` would put it there), so no module in it
    shadows one JupyterLab imports.  The token is not on it: see :func:`lab_environment`.
    """
    cmd = [sys.executable, "-P", "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
           "--ServerApp.port_retries=0", f"--ServerApp.root_dir={root}"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    return cmd


def lab_environment(token: str, base=None) -> dict:
    """The server's environment: ``base`` (default ours) with the token and a safe ``sys.path`` for every Python
    it starts (its kernels too)."""
    env = dict(os.environ if base is None else base)
    env["JUPYTER_TOKEN"] = token
    env["PYTHONSAFEPATH"] = "1"
    return env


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
    if nb.is_symlink():  # dangling or not, a link would make us write, or serve, a file elsewhere
        raise HybridPlanError(f"--dir {directory}: {nb.name} is a symbolic link; remove it or choose another folder")
    if nb.exists():
        if not nb.is_file():
            raise HybridPlanError(f"--dir {directory}: {nb.name} exists and is not a regular file")
        print(f"using {shown(nb)} as it is", file=out)
    else:
        # relative when the scene is inside the folder (the pair can move together), else absolute
        where = Path(os.path.abspath(scene_path))
        ref = where.relative_to(folder).as_posix() if where.is_relative_to(folder) else str(where)
        _create(nb, json.dumps(explorer_notebook(ref, planner), indent=1) + "\n")
        print(f"wrote {shown(nb)}", file=out)
    if port is None:
        port = _free_port()
    elif not _port_free(port):
        raise HybridPlanError(f"--port {port}: another program already listens there; the token is not handed to "
                              f"it (choose another port, or leave --port out for a free one)")
    token = secrets.token_hex(16)
    with tempfile.NamedTemporaryFile("w", prefix=f"hybridplan-explore-{scene_path.stem}-", suffix=".log",
                                     delete=False) as log_file:
        log = Path(log_file.name)
        proc = subprocess.Popen(lab_command(folder, port), stdout=log_file, stderr=subprocess.STDOUT,
                                env=lab_environment(token))
        previous = _stop_on_sigterm()
        try:
            _wait_until_up(proc, port, timeout, log)
            page = urllib.parse.quote(nb.name)
            print(f"JupyterLab is serving the explorer at\n  http://127.0.0.1:{port}/lab/tree/{page}?token={token}\n"
                  f"Run its cells, then explore. Ctrl-C stops the server (its log: {shown(log)}).", file=out,
                  flush=True)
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


def _create(path: Path, text: str) -> None:
    """Write a new file, never through a link and never over a file that appeared meanwhile."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(path, flags, 0o644)
    except FileExistsError:
        raise HybridPlanError(f"{shown(path)}: appeared while it was being written; run the command again") from None
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)


def _port_free(port: int) -> bool:
    """Whether nothing listens on ``127.0.0.1:port`` (we may bind it ourselves)."""
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def _listening_inodes(port: int) -> set | None:
    """The socket inodes listening on ``port`` (Linux's ``/proc/net/tcp*``), or None where there is no such file."""
    found, seen = set(), False
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        seen = True
        for line in lines:
            f = line.split()
            if len(f) > 9 and f[3] == "0A" and int(f[1].rsplit(":", 1)[1], 16) == port:  # 0A: LISTEN
                found.add(f[9])
    return found if seen else None


def _owns_listener(pid: int, port: int) -> bool | None:
    """Whether process ``pid`` holds the socket listening on ``port``; None where ``/proc`` cannot tell."""
    inodes = _listening_inodes(port)
    if inodes is None:
        return None
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return None
    for fd in fds:
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:[") and link[8:-1] in inodes:
            return True
    return False


def _wait_until_up(proc, port: int, timeout: float, log: Path):
    """Wait until JupyterLab (``proc``) answers on ``port``.

    The server is asked without the token, and where ``/proc`` can tell, only once the listener is known to be
    ``proc`` itself: a program that took the port first (or meanwhile) must not be taken for ours.
    """
    deadline = time.monotonic() + timeout
    while True:
        owner = _owns_listener(proc.pid, port)
        if owner is False and _listening_inodes(port) and proc.poll() is not None:
            raise HybridPlanError(f"--port {port}: another program listens there (JupyterLab could not take it)")
        if owner is not False:  # ours, or no way to tell: ask it, without the token
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/api", timeout=2)
                answered = True
            except urllib.error.HTTPError:  # an answer all the same
                answered = True
            except OSError:
                answered = False
            if answered and proc.poll() is None:
                return
        if proc.poll() is not None or time.monotonic() > deadline:
            tail = log.read_text(errors="replace").strip().splitlines()[-1:] if log.exists() else []
            why = f"exit status {proc.poll()}" if proc.poll() is not None else f"no answer within {timeout:g} s"
            raise HybridPlanError(f"JupyterLab did not start on port {port} ({why})"
                                  + (f": {excerpt(tail[0], 200)}" if tail else ""))
        time.sleep(0.2)
