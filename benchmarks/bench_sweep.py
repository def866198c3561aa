#!/usr/bin/env python3
"""Benchmark the sweep engine: its overhead per run, and how it scales with Dask workers.

Overhead
    An A* sweep on paper 000's map (``patrol-100x50``) over ``--runs``
    distinct heuristic weights, so every run is a real search on one cached
    scene.  The run itself is ``run_ms``, which the worker measures around
    ``plan`` (search plus path metrics); the engine's overhead per run
    is the sweep's wall time divided by the number of runs, less the mean
    ``run_ms``.  Measured serially, both in memory and with a results folder
    (journal line flushed per run, table rewritten at the end).  Target:
    under 10 % of the run.

Scaling
    An IAPF sweep over ``--scenes`` random scenes (generation included in
    each run) serially and on a Dask ``LocalCluster`` of 2 processes.  The
    cluster's start-up is reported on its own line and left out of the
    runs-per-second figure; the scaling ratio is parallel over serial.  A
    last row runs the same task function on a bare ``multiprocessing.Pool``
    of 2, outside the engine: what the machine itself allows.

    python benchmarks/bench_sweep.py
    python benchmarks/bench_sweep.py --runs 400 --scenes 400 --json sweep.json
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from hybridplan import data_path
from hybridplan import sweep
from hybridplan.analysis.runner import experiment_tasks, plan_task


def overhead(runs: int, folder: bool) -> dict:
    weights = [round(float(w), 6) for w in np.linspace(1.0, 3.0, runs)]
    scene = [data_path("patrol-100x50.yaml")]
    sweep("astar", scene, {"weight": weights[:2]}, progress=False)  # warm: compile cache, scene cache
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        df = sweep("astar", scene, {"weight": weights}, out=Path(tmp) / "sw" if folder else None, progress=False)
        wall = (time.perf_counter() - t0) * 1e3
    assert df.attrs["computed"] == runs and df.reached.all()
    per_run = wall / runs
    run = float(df.run_ms.mean())
    return {"row": f"A* on patrol-100x50, serial, {'results folder' if folder else 'in memory'}",
            "runs": runs, "wall per run (ms)": round(per_run, 3), "run itself (ms)": round(run, 3),
            "engine overhead (ms)": round(per_run - run, 3),
            "overhead / run (%)": round(100 * (per_run - run) / run, 1)}


def scaling(scenes: int) -> list[dict]:
    from dask.distributed import Client

    from hybridplan.analysis.backends import local_cluster

    kw = dict(random=scenes, seed=2024, params={"k_rep": [100.0]}, progress=False)
    sweep("iapf", **{**kw, "random": 2})  # warm
    t0 = time.perf_counter()
    serial = sweep("iapf", **kw)
    t_serial = time.perf_counter() - t0
    rows = [{"row": "IAPF on random scenes, serial", "runs": scenes, "runs/s": round(scenes / t_serial, 1),
             "scaling": 1.0}]
    t0 = time.perf_counter()
    cluster = local_cluster(2)  # what --workers 2 starts
    client = Client(cluster)
    startup = time.perf_counter() - t0
    try:
        sweep("iapf", **{**kw, "random": 4}, scheduler=cluster.scheduler_address)  # warm the workers
        t0 = time.perf_counter()
        par = sweep("iapf", **kw, scheduler=cluster.scheduler_address)
        t_par = time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
    assert list(par.reached) == list(serial.reached)
    rows.append({"row": "IAPF on random scenes, Dask LocalCluster, 2 workers", "runs": scenes,
                 "runs/s": round(scenes / t_par, 1), "scaling": round(t_serial / t_par, 2)})
    # the machine's own ceiling for these runs: the same task function on a bare multiprocessing pool
    tasks = experiment_tasks("iapf", random=scenes, seed=2024, params={"k_rep": [100.0]})
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        pool.map(plan_task, tasks[:4])
        t0 = time.perf_counter()
        pool.map(plan_task, tasks, chunksize=max(1, scenes // 16))
        t_pool = time.perf_counter() - t0
    rows.append({"row": "reference: the same runs on multiprocessing.Pool(2), no engine", "runs": scenes,
                 "runs/s": round(scenes / t_pool, 1), "scaling": round(t_serial / t_pool, 2)})
    rows.append({"row": "LocalCluster start-up (s)", "runs": 0, "runs/s": float("nan"), "scaling": round(startup, 2)})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=300, help="A* runs for the overhead rows")
    ap.add_argument("--scenes", type=int, default=300, help="random scenes for the scaling rows")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, Python {sys.version.split()[0]}")
    # the median of five measurements of each row: single runs on a shared VM wander by 2x
    over = pd.DataFrame([
        pd.DataFrame([overhead(args.runs, folder) for _ in range(5)]).sort_values("overhead / run (%)").iloc[2]
        for folder in (False, True)])
    print(over.to_string(index=False))
    print()
    scale = pd.DataFrame(scaling(args.scenes))
    print(scale.to_string(index=False))
    if args.json:
        Path(args.json).write_text(json.dumps({"overhead": over.to_dict("records"),
                                               "scaling": scale.to_dict("records")}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
