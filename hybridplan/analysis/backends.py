"""Where runs execute: serially, on a Dask ``LocalCluster`` or on a running Dask scheduler.

The run set's code is the same for all three; only :func:`execute` knows the
difference.  Every finished run goes to the store (:mod:`.journal`) as soon as
it arrives, so a killed run set loses at most the runs in flight.
"""

from __future__ import annotations

import math
import os
import re
import time

from ..checks import whole
from ..exceptions import HybridPlanError, ParameterError
from ..optional import require
from ..progress import progress_bar
from ..text import excerpt, shown
from .journal import MemoryStore, ResultStore, frame

__all__ = ["execute", "local_cluster", "run_tasks", "check_scheduler"]


_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):[0-9]{1,5}")


def check_scheduler(address) -> str:
    """A Dask scheduler's address, ``[tcp|tls|ws|wss|ucx://]HOST:PORT``, or a :class:`ParameterError`.

    >>> check_scheduler("tcp://127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    >>> check_scheduler("not-a-url")
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: scheduler must be an address tcp://HOST:PORT (a port 1 to 65535), got 'not-a-url'
    """
    if not isinstance(address, str) or not _ADDRESS.fullmatch(address) \
            or not 1 <= int(address.rsplit(":", 1)[1]) <= 65535:
        raise ParameterError(f"scheduler must be an address tcp://HOST:PORT (a port 1 to 65535), got "
                             f"{excerpt(address)}")
    return address


def _chunks(seq, n):
    return [seq[i:i + n] for i in range(0, len(seq), n)]


def _run_batch(fn, tasks):
    return [fn(t) for t in tasks]


def execute(tasks, fn, store: ResultStore, table_of, *, workers=None, scheduler=None, progress=True,
             desc="runs", table_every: float = 5.0, check=None):
    """Run the ``tasks`` (dicts with a ``key``) that the store lacks; return (table, computed).

    ``check(row, task)`` says what is wrong with a journal's record of a task (``None`` when nothing is); a
    record it refuses is computed again.
    """
    by_key = {t["key"]: t for t in tasks}
    done = store.rows(None if check is None else
                      lambda row: check(row, by_key[row["key"]]) if row["key"] in by_key else None)
    todo = [t for t in tasks if t["key"] not in done]
    bar = progress_bar(total=len(tasks), initial=len(tasks) - len(todo), desc=desc, unit="run",
                       disable=not progress, smoothing=0.05)
    due, every = time.monotonic() + table_every, table_every

    def finished(row):
        nonlocal due, every
        store.append(row)
        done[row["key"]] = row
        bar.update(1)
        if time.monotonic() > due:
            t0 = time.monotonic()
            store.write_table(table_of(done))
            # a big table takes a while to write: keep that under 5 % of the sweep's time
            every = max(table_every, 20 * (time.monotonic() - t0))
            due = time.monotonic() + every

    try:
        if todo and (workers or scheduler):
            _execute_dask(todo, fn, finished, workers, scheduler)
        else:
            for t in todo:
                finished(fn(t))
    finally:
        bar.close()
        final = table_of(done)
        store.write_table(final)
    return final, len(todo)


#: The memory a local worker process must have: its interpreter with numpy, pandas, numba's kernels and a planner's
#: run (about 250 MB at rest).  Dask gives each worker the machine's memory over the workers; with less, workers
#: pass their budget, are restarted and never finish (256 workers on a 24 GB machine: 94 MB each, a hang).
WORKER_MEMORY = 512 * 2**20
#: The most local worker processes (the command line's ``--workers`` bound).
MAX_WORKERS = 256


def _free_memory() -> int | None:
    """Bytes of memory this machine has available, or None if it cannot tell."""
    try:  # Linux: what the kernel says can be given to new processes without swapping (page cache included)
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:  # elsewhere: the free pages alone (less than what is available)
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_workers(workers, what: str = "workers") -> int:
    """``workers`` local processes, if this machine's available memory holds :data:`WORKER_MEMORY` for each."""
    n = whole(workers, what, low=1, high=MAX_WORKERS)
    free = _free_memory()
    if free is not None and n * WORKER_MEMORY > free:
        most = max(1, free // WORKER_MEMORY)
        raise ParameterError(f"{n} worker processes need about {n * WORKER_MEMORY / 2**30:.0f} GB "
                             f"({WORKER_MEMORY // 2**20} MB each), more than the {free / 2**30:.1f} GB this machine "
                             f"has available; give at most {most}")
    return n


def local_cluster(workers: int):
    """A Dask ``LocalCluster`` of single-threaded worker processes, tuned for many short runs.

    Each worker's event loop wakes far less often: the statistical profiler
    (100 stack samples a second) is off, and the loop's tick and the memory
    and system monitors run every few seconds instead of every 20-500 ms.
    Each wake-up takes the GIL from the run; on this project's 2-CPU machine
    the defaults made a 2-worker sweep of millisecond-long runs slower than a
    serial one, and these settings give it a 1.5x speed-up
    (``benchmarks/bench_sweep.py``).
    """
    dask = require("dask", "sweep", "a parallel sweep")
    LocalCluster = require("dask.distributed", "sweep", "a parallel sweep").LocalCluster

    quiet = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
             "distributed.admin.system-monitor.interval": "5s", "distributed.worker.memory.monitor-interval": "5s"}
    with dask.config.set(quiet):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)


def _execute_dask(todo, fn, finished, workers, scheduler):
    distributed = require("dask.distributed", "sweep", "a parallel sweep")
    Client, as_completed = distributed.Client, distributed.as_completed
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, ValueError, TimeoutError, AssertionError) as e:  # Dask's ways of saying "not there"
            raise HybridPlanError(f"scheduler {shown(scheduler)}: cannot connect ({excerpt(str(e), 120)})") from None
    else:
        cluster = local_cluster(min(int(workers), len(todo)))  # no worker without a run to do
        client = Client(cluster)
    try:
        n = max(1, sum(client.nthreads().values()))
        # a few batches per worker: cheap runs do not pay the scheduler's per-task cost each,
        # and a killed sweep loses at most the batches in flight
        size = max(1, min(64, math.ceil(len(todo) / (8 * n))))
        futures = [client.submit(_run_batch, fn, b, pure=False) for b in _chunks(todo, size)]
        for fut in as_completed(futures):
            for row in fut.result():
                finished(row)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_tasks(tasks, fn, first, out=None, table="csv", workers=None, scheduler=None, progress=False, desc="runs",
              check=None, links_refused=()):
    """Run ``fn`` on every task (a dict with a ``key``) the store lacks; the table of all, in the tasks' order.

    ``first`` names the columns that lead the table.  With ``out`` the runs
    are journaled there and a rerun computes only the missing keys;
    ``df.attrs["computed"]`` is how many this call computed.  ``check(row,
    task)`` validates a journal's records (see :func:`execute`);
    ``links_refused`` are more entries of ``out`` that must not be links.
    """
    if workers is not None:
        workers = check_workers(workers)
    if workers and scheduler:
        raise ParameterError("give workers (a local cluster) or scheduler (a running one), not both")
    if scheduler is not None:
        check_scheduler(scheduler)
    order = [t["key"] for t in tasks]

    def table_of(done):
        return frame([done[k] for k in order if k in done], first)

    kw = dict(workers=workers, scheduler=scheduler, progress=progress, desc=desc, check=check)
    if out is None:
        df, computed = execute(tasks, fn, MemoryStore(), table_of, **kw)
    else:
        store = ResultStore(out, table)
        store.links_refused = tuple(links_refused)
        with store:
            df, computed = execute(tasks, fn, store, table_of, **kw)
    df.attrs["computed"] = computed
    return df
