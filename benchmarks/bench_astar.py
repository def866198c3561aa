#!/usr/bin/env python3
"""Benchmark hybridplan's A* against peer libraries on MovingAI queries.

Every planner answers the same queries (rows of the ``.map.scen`` files in
``../shared/movingai/``), in one process, one after another.  Per map the
script prints, for each planner: the median milliseconds per query, the ratio
of that median to hybridplan's, the mean of length / optimal, and the share of
paths valid under the MovingAI rule (8 directions, no corner cutting).  Per-map
set-up (graph building, JIT warm-up) is timed apart and not counted per query.

    python benchmarks/bench_astar.py                       # all maps, 100 queries each
    python benchmarks/bench_astar.py --maps maze512-4-0 --queries 300 --json out.json

Peers that are slow get a time budget per map (``--budget``): they answer the
queries in the same shuffled order until the budget runs out, and the table
says how many they answered.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from peers import PEERS, PeerUnavailableError, path_length, valid_under_rule  # noqa: E402

from hybridplan import astar, read_movingai_map, read_movingai_scen  # noqa: E402
from hybridplan.planners.grid_search import jps  # noqa: E402
from hybridplan.repro.reproduce import shared_dir  # noqa: E402

DEFAULT_MAPS = ("maze512-4-0", "den520d", "Berlin_0_256")


def pick_queries(rows, n, seed):
    """``n`` rows spread over the file's buckets (the longest ones included), in a shuffled order."""
    idx = np.unique(np.linspace(0, len(rows) - 1, num=min(n, len(rows))).round().astype(int))
    return [rows[i] for i in np.random.default_rng(seed).permutation(idx)]


def run_hybridplan(grid, queries, planner=astar):
    planner(grid, queries[0].start, queries[0].goal)  # loads the compiled kernel
    times, ratios, valid = [], [], []
    blocked = np.ascontiguousarray(grid.occupancy[::-1])
    h = grid.height
    for q in queries:
        t0 = time.perf_counter()
        res = planner(grid, q.start, q.goal)
        times.append((time.perf_counter() - t0) * 1e3)
        cells = [(h - 1 - r, c) for r, c in res.cells.tolist()]  # back to the file's row order
        ratios.append(res.length / q.optimal if q.optimal else 1.0)
        valid.append(valid_under_rule(blocked, cells))
    return {"queries": len(times), "init_s": 0.0, "times": times, "ratios": ratios, "valid": valid}


def run_peer(cls, blocked, queries, budget_s):
    t0 = time.perf_counter()
    peer = cls(blocked)
    init = time.perf_counter() - t0
    times, ratios, valid = [], [], []
    spent = 0.0
    for q in queries:
        start = (q.start_xy[1], q.start_xy[0])  # file rows count from the top, like ``blocked``
        goal = (q.goal_xy[1], q.goal_xy[0])
        t0 = time.perf_counter()
        path = peer.solve(start, goal)
        dt = time.perf_counter() - t0
        spent += dt
        times.append(dt * 1e3)
        if path is None:
            ratios.append(math.inf)
            valid.append(False)
        else:
            ratios.append(path_length(path) / q.optimal if q.optimal else 1.0)
            valid.append(valid_under_rule(blocked, path))
        if spent > budget_s:
            break
    return {"queries": len(times), "init_s": init, "times": times, "ratios": ratios, "valid": valid}


def summarise(name, follows, r, base_median):
    med = statistics.median(r["times"])
    return {"planner": name, "follows_rule": follows, "queries": r["queries"], "init_s": round(r["init_s"], 3),
            "median_ms": round(med, 4), "ratio_to_hybridplan": round(med / base_median, 2),
            "length_over_optimal": round(float(np.mean(r["ratios"])), 6),
            "valid_share": round(float(np.mean(r["valid"])), 3)}


def print_table(title, rows):
    print(f"\n{title}")
    head = ["planner", "rule", "queries", "init s", "median ms", "x hybridplan", "len/opt", "valid"]
    print(f"{head[0]:<16}{head[1]:>6}{head[2]:>9}{head[3]:>9}{head[4]:>11}{head[5]:>14}{head[6]:>11}{head[7]:>8}")
    for r in rows:
        print(f"{r['planner']:<16}{'yes' if r['follows_rule'] else 'no':>6}{r['queries']:>9}{r['init_s']:>9.3f}"
              f"{r['median_ms']:>11.3f}{r['ratio_to_hybridplan']:>14.2f}{r['length_over_optimal']:>11.4f}"
              f"{r['valid_share']:>8.0%}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=list(DEFAULT_MAPS), help="map names in shared/movingai")
    ap.add_argument("--queries", type=int, default=100, help="queries per map")
    ap.add_argument("--peers", nargs="+", default=list(PEERS), help=f"peers to run (default all: {list(PEERS)})")
    ap.add_argument("--budget", type=float, default=20.0, help="seconds of solving per peer and map")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the results to this JSON file")
    args = ap.parse_args(argv)
    shared = shared_dir()
    if shared is None:
        sys.exit("shared/movingai not found: set HYBRIDPLAN_SHARED or put shared/ beside the repo")
    out = {}
    for name in args.maps:
        grid = read_movingai_map(shared / "movingai" / f"{name}.map")
        queries = pick_queries(read_movingai_scen(shared / "movingai" / f"{name}.map.scen"), args.queries, args.seed)
        blocked = np.ascontiguousarray(grid.occupancy[::-1])  # the file's row order
        base = run_hybridplan(grid, queries)
        base_med = statistics.median(base["times"])
        rows = [summarise("hybridplan", True, base, base_med),
                summarise("hybridplan-jps", True, run_hybridplan(grid, queries, jps), base_med)]
        for peer in args.peers:
            cls = PEERS[peer]
            try:
                r = run_peer(cls, blocked, queries, args.budget)
            except PeerUnavailableError as e:
                print(f"  {peer}: unavailable ({e})", file=sys.stderr)
                continue
            rows.append(summarise(peer, cls.follows_rule, r, base_med))
        print_table(f"{name} ({grid.width}x{grid.height}), {len(queries)} queries", rows)
        out[name] = rows
    print("\nx hybridplan: a planner's median time per query over hybridplan's (above 1: slower than hybridplan).")
    for peer in args.peers:
        if peer in PEERS:
            print(f"  {peer}: {PEERS[peer].note}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
