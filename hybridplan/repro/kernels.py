"""Notebook kernels forked from a process that has imported the scientific stack once.

``hybridplan reproduce``, a notebook sweep and the test suite's nbval run start an IPython kernel for every
notebook, and a fresh kernel spends 3-5 s importing numpy, scipy, pandas, matplotlib, numba, IPython and
hybridplan before the notebook's first cell does any work.  :class:`PreloadedProvisioner`, a jupyter_client kernel
provisioner, starts one *zygote* per client process instead: a Python process that imports those modules once and
then forks a kernel for each launch.  The kernel starts with them in memory, imported and unused.

A forked kernel is otherwise a kernel of its own: its own session and process group, the working directory,
environment and standard streams the client gives it, IPython's ``sys.path``, and matplotlib's backend chosen from
its own environment (the one setting a module reads at import that a kernel changes).  It is killed, interrupted and
waited for like a launched one, and it exits when the zygote does, which exits with its client.  Only Linux forks
(macOS's system libraries are not safe to use after ``fork`` and Windows has none); elsewhere, for a kernel that is
not this interpreter's ipykernel, or when the zygote cannot start, the provisioner launches kernels the usual way.

Use :class:`PreloadedKernelManager` as a ``kernel_manager_class`` (papermill, nbclient), or the kernel spec
:func:`write_kernel_spec` writes (nbval's ``--nbval-kernel-name``).

Examples
--------
>>> spec = kernel_spec_dict()
>>> spec["metadata"]["kernel_provisioner"]["provisioner_name"]
'hybridplan-preloaded'
"""

from __future__ import annotations

import atexit
import importlib
import json
import os
import select
import selectors
import signal
import socket
import struct
import subprocess
import sys
import threading
import warnings
from pathlib import Path

from ..optional import require

_PURPOSE = "the preloaded notebook kernels"
_kernelspec = require("jupyter_client.kernelspec", "notebooks", _PURPOSE)
_manager = require("jupyter_client.manager", "notebooks", _PURPOSE)
_provisioning = require("jupyter_client.provisioning", "notebooks", _PURPOSE)

#: The provisioner's entry-point name (``jupyter_client.kernel_provisioners`` in pyproject.toml) and the kernel
#: spec's name.
NAME = "hybridplan-preloaded"

#: Imported by the zygote before its first fork: what the notebooks import, heaviest first.  A module that is not
#: installed is skipped (the optional extras).
PRELOAD = ("numpy", "scipy.interpolate", "scipy.ndimage", "scipy.spatial", "scipy.sparse.csgraph", "pandas",
           "matplotlib.pyplot", "matplotlib_inline.backend_inline", "numba", "ipykernel.kernelapp",
           "hybridplan", "hybridplan.planners", "hybridplan.smoothing", "hybridplan.analysis", "hybridplan.viz",
           "hybridplan.repro", "hybridplan.driving", "tqdm.auto")

_HEADER = struct.Struct("!I")  # a length before each JSON message on a kernel's channel


def can_fork() -> bool:
    """Whether kernels are forked here: on Linux, unless ``HYBRIDPLAN_PRELOADED_KERNELS=0`` turns it off."""
    return (sys.platform.startswith("linux") and hasattr(os, "fork")
            and os.environ.get("HYBRIDPLAN_PRELOADED_KERNELS", "1") != "0")


def kernel_spec_dict() -> dict:
    """The ``kernel.json`` of this interpreter's IPython kernel (ipykernel's own), started by
    :class:`PreloadedProvisioner`."""
    spec = require("ipykernel.kernelspec", "notebooks", _PURPOSE).get_kernel_dict()
    spec["display_name"] = "Python 3 (hybridplan, preloaded)"
    spec["metadata"] = {**spec.get("metadata", {}), "kernel_provisioner": {"provisioner_name": NAME}}
    return spec


def provisioner_registered() -> bool:
    """Whether jupyter_client finds :class:`PreloadedProvisioner` by its entry point in this process's metadata
    (a stale ``hybridplan.egg-info`` in the working directory can shadow the installed one)."""
    factory = require("jupyter_client.provisioning.factory", "notebooks", _PURPOSE).KernelProvisionerFactory
    return factory.instance().is_provisioner_available(_kernelspec.KernelSpec(**kernel_spec_dict()))


def write_kernel_spec(directory) -> Path:
    """Write the kernel spec under ``directory/kernels/`` (a ``JUPYTER_PATH`` entry) and return its folder."""
    folder = Path(directory) / "kernels" / NAME
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "kernel.json").write_text(json.dumps(kernel_spec_dict(), indent=1))
    return folder


class PreloadedKernelManager(_manager.AsyncKernelManager):
    """An ``AsyncKernelManager`` whose kernel is this interpreter's, forked by :class:`PreloadedProvisioner`."""

    @property
    def kernel_spec(self):
        if self._kernel_spec is None:
            self._kernel_spec = _kernelspec.KernelSpec(**kernel_spec_dict())
        return self._kernel_spec


class PreloadedProvisioner(_provisioning.LocalProvisioner):
    """A ``LocalProvisioner`` that forks ipykernel kernels from a preloaded zygote (see the module docstring)."""

    async def launch_kernel(self, cmd, **kwargs):
        argv = _ipykernel_argv(cmd)
        streams = [_stream_fd(kwargs.get(name), default) for name, default in (("stdout", 1), ("stderr", 2))]
        zygote = _zygote() if argv is not None and None not in streams else None
        if zygote is None:
            return await super().launch_kernel(cmd, **kwargs)
        self.cwd = kwargs.get("cwd") or os.getcwd()
        self.process = zygote.launch(argv, self.cwd, kwargs.get("env") or dict(os.environ), streams)
        self.pid = self.pgid = self.process.pid  # the kernel leads a session of its own
        return self.connection_info


def forks(cmd) -> bool:
    """Whether a kernel launched with ``cmd`` is forked here: this interpreter's ipykernel, on Linux.

    Examples
    --------
    >>> forks([sys.executable, "-m", "ipykernel_launcher", "-f", "kernel.json"]) == can_fork()
    True
    >>> forks(["/some/other/python", "-m", "ipykernel_launcher", "-f", "kernel.json"])
    False
    """
    return can_fork() and _ipykernel_argv(cmd) is not None


def _ipykernel_argv(cmd) -> list | None:
    """The kernel's arguments when ``cmd`` runs this interpreter's ``ipykernel_launcher``, else None."""
    if len(cmd) < 3 or list(cmd[1:3]) != ["-m", "ipykernel_launcher"]:
        return None
    # the path itself, not the file: a virtual environment's python links to the interpreter it was made from,
    # whose kernel imports from other site-packages
    same = os.path.normpath(os.path.abspath(cmd[0])) == os.path.normpath(os.path.abspath(sys.executable))
    return [str(a) for a in cmd[3:]] if same else None


def _stream_fd(value, default) -> int | None:
    """A launch's ``stdout``/``stderr`` as a file descriptor; None for a pipe, which only a launched kernel has."""
    if value is None:
        return default
    if isinstance(value, int):
        return value if value >= 0 else None  # subprocess.PIPE and friends are negative
    try:
        return value.fileno()
    except (AttributeError, OSError, ValueError):
        return None


class ForkedKernel:
    """The client's handle on a forked kernel, with the part of ``subprocess.Popen`` a provisioner uses."""

    stdin = stdout = stderr = None

    def __init__(self, channel: socket.socket, pid: int):
        self._channel, self.pid, self.returncode = channel, pid, None

    def poll(self) -> int | None:
        if self.returncode is None:
            self._read_status(0.0)
        return self.returncode

    def wait(self, timeout=None) -> int:
        if self.returncode is None and not self._read_status(timeout):
            raise subprocess.TimeoutExpired(f"kernel {self.pid}", timeout)
        return self.returncode

    def send_signal(self, signum) -> None:
        if self.poll() is None:  # never signal a pid the system may have given to another process
            os.kill(self.pid, signum)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)

    def terminate(self) -> None:
        self.send_signal(signal.SIGTERM)

    def _read_status(self, timeout) -> bool:
        if not select.select([self._channel], [], [], timeout)[0]:
            return False
        self._channel.settimeout(10.0)  # the whole message follows its first byte at once
        try:
            message = _receive(self._channel)
        except OSError:
            message = None
        # the zygote gone before the kernel: the kernel's poller ends it, so it is as good as killed
        self.returncode = message["returncode"] if message else -signal.SIGKILL
        self._channel.close()
        return True


class _Zygote:
    """The client's side of one zygote process."""

    def __init__(self):
        control, theirs = socket.socketpair()
        code = f"from hybridplan.repro.kernels import serve; serve({theirs.fileno()})"
        self.process = subprocess.Popen([sys.executable, "-c", code], pass_fds=[theirs.fileno()],
                                        stdin=subprocess.DEVNULL)
        theirs.close()
        self.control, self.lock = control, threading.Lock()
        atexit.register(self.close)

    def alive(self) -> bool:
        return self.process.poll() is None

    def launch(self, argv, cwd, env, streams) -> ForkedKernel:
        ours, theirs = socket.socketpair()
        with self.lock:
            socket.send_fds(self.control, [b"k"], [theirs.fileno(), *streams])
        theirs.close()
        _send(ours, {"argv": argv, "cwd": str(cwd), "env": dict(env)})
        reply = _receive(ours)
        if reply is None or "pid" not in reply:
            raise RuntimeError("the preloaded kernel did not start: "
                               + (reply["error"] if reply else "its zygote has ended"))
        return ForkedKernel(ours, reply["pid"])

    def close(self) -> None:
        atexit.unregister(self.close)
        self.control.close()  # the zygote ends its kernels and exits on this end of file
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()


_ZYGOTE: _Zygote | None = None
_ZYGOTE_LOCK = threading.Lock()


def _zygote() -> _Zygote | None:
    """This process's zygote, started on first use; None where kernels are not forked."""
    global _ZYGOTE
    if not can_fork():
        return None
    with _ZYGOTE_LOCK:
        if _ZYGOTE is None or not _ZYGOTE.alive():
            _ZYGOTE = _Zygote()
        return _ZYGOTE


def papermill_options() -> dict:
    """The ``papermill.execute_notebook`` options that run the notebook in a forked kernel (none where kernels
    are not forked)."""
    return {"kernel_manager_class": f"{__name__}.PreloadedKernelManager"} if can_fork() else {}


def start_zygote() -> None:
    """Start this process's zygote now, so that its imports overlap the client's own set-up."""
    _zygote()


def stop_zygote() -> None:
    """End this process's zygote and the kernels it forked (at exit, this happens by itself)."""
    global _ZYGOTE
    with _ZYGOTE_LOCK:
        if _ZYGOTE is not None:
            _ZYGOTE.close()
        _ZYGOTE = None


def _send(channel, message: dict) -> None:
    data = json.dumps(message).encode()
    channel.sendall(_HEADER.pack(len(data)) + data)


def _receive(channel) -> dict | None:
    """One message, or None at end of file."""
    head = _read_exactly(channel, _HEADER.size)
    if head is None:
        return None
    body = _read_exactly(channel, _HEADER.unpack(head)[0])
    return None if body is None else json.loads(body)


def _read_exactly(channel, n: int) -> bytes | None:
    data = b""
    while len(data) < n:
        chunk = channel.recv(n - len(data))
        if not chunk:
            return None
        data += chunk
    return data


# ---- the zygote ----------------------------------------------------------------------------------------------

def serve(control_fd: int) -> None:
    """The zygote's main loop: preload, then fork a kernel for each request on the control socket."""
    if sys.path and sys.path[0] == "":
        del sys.path[0]  # not the client's working directory, as ipykernel_launcher does; IPython adds it back
    # numpy's OpenBLAS threads are the only threads here, and OpenBLAS stops them before a fork
    warnings.filterwarnings("ignore", message=".*fork", category=DeprecationWarning)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C is the client's to handle; its exit ends this
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    control = socket.socket(fileno=control_fd)
    wake_read, wake_write = os.pipe()
    os.set_blocking(wake_write, False)
    signal.set_wakeup_fd(wake_write)
    signal.signal(signal.SIGCHLD, lambda *_: None)
    kernels: dict[int, socket.socket] = {}
    sel = selectors.DefaultSelector()
    sel.register(control, selectors.EVENT_READ, "control")
    sel.register(wake_read, selectors.EVENT_READ, "child")

    def close_all() -> None:  # in a new kernel: none of the zygote's files stay open in it
        sel.close()
        control.close()
        for channel in kernels.values():
            channel.close()
        os.close(wake_read)
        os.close(wake_write)

    while True:
        for key, _ in sel.select():
            if key.data == "control":
                if not _fork_requested(control, sel, kernels, close_all):
                    return _end(kernels)
            elif key.data == "child":
                os.read(wake_read, 4096)
            else:  # a client's channel closed before its kernel exited: the client is gone
                sel.unregister(key.fileobj)
                _kill(key.data)
        _reap(sel, kernels)


def _fork_requested(control, sel, kernels, close_all) -> bool:
    """Read one request and fork its kernel; False when the client has closed the control socket."""
    try:
        _, fds, _, _ = socket.recv_fds(control, 1, 3)
    except OSError:
        return False
    if len(fds) != 3:
        for fd in fds:
            os.close(fd)
        return False
    channel, streams = socket.socket(fileno=fds[0]), fds[1:]
    request = _receive(channel)
    if request is None:
        for fd in streams:
            os.close(fd)
        channel.close()
        return True
    try:
        pid = os.fork()
    except OSError as e:  # no process to be had (a process limit, no memory): the client raises it
        for fd in streams:
            os.close(fd)
        _send(channel, {"error": f"fork: {e}"})
        channel.close()
        return True
    if pid == 0:
        channel.close()
        close_all()
        _run_kernel(request, *streams)  # never returns
    for fd in streams:
        os.close(fd)
    _send(channel, {"pid": pid})
    kernels[pid] = channel
    sel.register(channel, selectors.EVENT_READ, pid)
    return True


def _reap(sel, kernels) -> None:
    while kernels:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        channel = kernels.pop(pid, None)
        if channel is None:
            continue
        if channel in sel.get_map():  # not when the client was gone first (serve unregistered it then)
            sel.unregister(channel)
        try:
            _send(channel, {"returncode": os.waitstatus_to_exitcode(status)})
        except OSError:
            pass
        channel.close()


def _kill(pid) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except OSError:
        pass


def _end(kernels) -> None:
    for pid in kernels:
        _kill(pid)
    for pid in list(kernels):
        try:
            os.waitpid(pid, 0)
        except ChildProcessError:
            pass


def _run_kernel(request, stdout, stderr) -> None:
    """In the forked child: become the kernel the request describes, then exit with its status."""
    code = 1
    try:
        signal.set_wakeup_fd(-1)
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)  # how a kernel is interrupted
        os.setsid()
        devnull = os.open(os.devnull, os.O_RDONLY)
        for fd, target in ((devnull, 0), (stdout, 1), (stderr, 2)):
            os.dup2(fd, target)
        for fd in {devnull, stdout, stderr} - {0, 1, 2}:
            os.close(fd)
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        sys.argv = [sys.executable, *request["argv"]]
        app = require("ipykernel.kernelapp", "notebooks", _PURPOSE).IPKernelApp.instance()
        # the parent that the kernel's poller watches is the zygote (its default was read at import)
        app.initialize([*request["argv"], f"--IPKernelApp.parent_handle={os.getppid()}"])
        _backend_from_environment()
        app.start()
        code = 0
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
    except BaseException:  # the kernel's own failure, reported as a launched one's would be
        import traceback

        traceback.print_exc()
    finally:
        try:
            atexit._run_exitfuncs()
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def _backend_from_environment() -> None:
    """Choose matplotlib's backend as importing it would now: the kernel has set ``MPLBACKEND`` after the import."""
    mpl = sys.modules.get("matplotlib")
    if mpl is not None and os.environ.get("MPLBACKEND"):
        mpl.rcParams["backend"] = os.environ["MPLBACKEND"]
