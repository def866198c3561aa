"""Kernels forked from the preloaded zygote behave as kernels of their own (hybridplan/repro/kernels.py)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

pytest.importorskip("ipykernel")
from jupyter_client.manager import KernelManager

from hybridplan.repro import kernels

pytestmark = pytest.mark.skipif(not kernels.can_fork(), reason="kernels are forked on Linux only")

# what a notebook could tell apart: where it runs, what it sees, what it imports from, how it draws
PROBE = ("import os, sys, matplotlib; print(repr((os.getcwd(), os.environ.get('HYBRIDPLAN_PROBE'), sys.path, "
         "sys.executable, matplotlib.get_backend(), os.getpgid(0) == os.getpid())))")


def _parent_command(pid: int) -> str:
    with open(f"/proc/{pid}/stat") as f:
        ppid = int(f.read().rsplit(")", 1)[1].split()[1])
    with open(f"/proc/{ppid}/cmdline", "rb") as f:
        return f.read().replace(b"\0", b" ").decode()


def _run(km: KernelManager, code: str, timeout=60) -> tuple[str, dict]:
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=timeout)
        out = []
        reply = kc.execute_interactive(code, timeout=timeout,
                                       output_hook=lambda m: out.append(m["content"].get("text", "")))
        return "".join(out), reply["content"]
    finally:
        kc.stop_channels()


@pytest.fixture(scope="module")
def spec_path(tmp_path_factory):
    """The preloaded spec found through JUPYTER_PATH, as nbval finds it; one zygote for the module's tests."""
    folder = tmp_path_factory.mktemp("jupyter")
    kernels.write_kernel_spec(folder)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("JUPYTER_PATH", str(folder))
        mp.setenv("HYBRIDPLAN_PROBE", "seen")
        yield folder
    kernels.stop_zygote()


@pytest.fixture
def preloaded(spec_path):
    """A KernelManager factory; the kernels it started are shut down after the test."""
    started = []

    def make(name=kernels.NAME, **start):
        km = KernelManager(kernel_name=name)
        km.start_kernel(**start)
        started.append(km)
        return km

    yield make
    for km in started:
        if km.has_kernel:
            km.shutdown_kernel(now=True)


def test_a_forked_kernel_sees_what_a_launched_one_sees(preloaded, tmp_path):
    forked = preloaded(cwd=str(tmp_path))
    assert "kernels import serve" in _parent_command(forked.provisioner.pid)  # it was forked, not launched
    launched = preloaded("python3", cwd=str(tmp_path))
    assert "kernels import serve" not in _parent_command(launched.provisioner.pid)
    seen_forked, reply = _run(forked, PROBE)
    assert reply["status"] == "ok"
    seen_launched, _ = _run(launched, PROBE)
    assert seen_forked == seen_launched
    assert repr(str(tmp_path)) in seen_forked and "'seen'" in seen_forked and seen_forked.strip().endswith("True)")
    # the preload is what it saves: the heavy modules are there before the first cell
    assert _run(forked, "import sys; print('pandas' in sys.modules)")[0].strip() == "True"


def test_a_forked_kernel_is_interrupted_and_shut_down_like_a_launched_one(preloaded):
    km = preloaded()
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=60)
        msg_id = kc.execute("import time; time.sleep(60)")
        time.sleep(1.0)
        t0 = time.monotonic()
        km.interrupt_kernel()
        # wait_for_ready resends kernel_info every second until one is answered, so a late answer to an earlier
        # one can still be queued on the shell channel ahead of the execute reply
        reply = kc.get_shell_msg(timeout=20)
        while reply["parent_header"].get("msg_id") != msg_id:
            assert reply["msg_type"] == "kernel_info_reply"
            reply = kc.get_shell_msg(timeout=20)
        assert reply["content"]["status"] == "error" and reply["content"]["ename"] == "KeyboardInterrupt"
        assert time.monotonic() - t0 < 15
    finally:
        kc.stop_channels()
    pid = km.provisioner.pid
    km.shutdown_kernel(now=False)
    assert not km.is_alive()
    assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"


def test_kernels_are_launched_when_forking_is_off_or_the_launch_needs_a_pipe(preloaded, monkeypatch, tmp_path):
    piped = preloaded(stdout=subprocess.PIPE)
    assert "kernels import serve" not in _parent_command(piped.provisioner.pid)
    # another interpreter's kernel is not forked from this one, not even through a link to this interpreter's file
    # (a virtual environment's python is one, to the interpreter it was made from, which has other site-packages)
    link = tmp_path / "python"
    link.symlink_to(sys.executable)
    assert kernels.forks([sys.executable, "-m", "ipykernel_launcher", "-f", "k.json"])
    assert not kernels.forks([str(link), "-m", "ipykernel_launcher", "-f", "k.json"])
    assert not kernels.forks([sys.executable, "-m", "some_other_kernel", "-f", "k.json"])
    monkeypatch.setenv("HYBRIDPLAN_PRELOADED_KERNELS", "0")
    off = preloaded()
    assert "kernels import serve" not in _parent_command(off.provisioner.pid)
    assert _run(off, "print(6 * 7)")[0].strip() == "42"
    assert kernels.papermill_options() == {}


def test_killed_kernels_report_their_signal_and_end_with_the_zygote(preloaded):
    handle = preloaded().provisioner.process
    assert handle.poll() is None
    with pytest.raises(subprocess.TimeoutExpired):  # a kernel still running is waited for, not given up on
        handle.wait(timeout=0.5)
    handle.kill()
    assert handle.wait(timeout=20) == -9  # as subprocess.Popen reports a SIGKILL
    other = preloaded().provisioner.process
    assert other.poll() is None
    kernels.stop_zygote()
    assert other.wait(timeout=20) is not None
