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
    python benchmarks/bench_astar.py --families             # generated 512x512 maps of every family
    python benchmarks/bench_astar.py --families random25 room32 --seeds 3 --maps

``--families`` adds maps drawn from :mod:`hybridplan.world.map_families`
(random blocking at 10, 25 and 40 %, rooms of 8 and 32 cells with doors),
``--seeds`` instances each, with random connected queries whose optimal
lengths come from SciPy's Dijkstra.  hybridplan runs four ways (A* with its
bucketed open list, A* with the heap, JPS, and ``method="auto"``) and
pyastar2d alongside, each query timed for all five in turn (so a load spike
hits all of them), ``--repeats`` times in fresh orders, each keeping its
best time (on a shared machine two runs of the same code differed by up to
15 % in their medians with one timing a query); the table adds expansions per second, and a summary
gives, per family, every method's median over pyastar2d's and auto's over
the better of A* and JPS.  ``astar_many`` then answers the same queries in
one call per method (best of ``--repeats``), and a second summary sets its
expansions per second beside the per-call rate.  A shipped map given with
``--maps`` answers ``--queries`` times ``--seeds`` of its rows, as many as a
family pools over its instances (with 100, den520d's pooled medians moved by
up to 7 % between runs).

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

from hybridplan import astar, astar_many, read_movingai_map, read_movingai_scen  # noqa: E402
from hybridplan.planners.grid_search import jps  # noqa: E402
from hybridplan.world.formats import Scenario  # noqa: E402
from hybridplan.world.grid import random_free_pairs  # noqa: E402
from hybridplan.world.map_families import FAMILIES, family_map  # noqa: E402
from hybridplan.repro.reproduce import shared_dir  # noqa: E402

DEFAULT_MAPS = ("maze512-4-0", "den520d", "Berlin_0_256")


def pick_queries(rows, n, seed):
    """``n`` rows spread over the file's buckets (the longest ones included), in a shuffled order."""
    idx = np.unique(np.linspace(0, len(rows) - 1, num=min(n, len(rows))).round().astype(int))
    return [rows[i] for i in np.random.default_rng(seed).permutation(idx)]


HYBRIDPLAN_WAYS = {
    "hybridplan": lambda g, a, b: astar(g, a, b),
    "hybridplan-heap": lambda g, a, b: astar(g, a, b, open_list="heap"),
    "hybridplan-jps": lambda g, a, b: jps(g, a, b),
    "hybridplan-auto": lambda g, a, b: astar(g, a, b, method="auto"),
}


def family_queries(grid, n, seed):
    """``n`` random connected queries on a generated map, as Scenario rows with Dijkstra's optimal lengths."""
    from scipy import sparse
    from scipy.sparse.csgraph import dijkstra

    from peers import _rule_edges

    blocked = grid.occupancy[::-1]  # the file's row order, like the MovingAI rows
    src, dst, w = _rule_edges(~blocked)
    graph = sparse.csr_array((w, (src, dst)), shape=(blocked.size, blocked.size))
    h, width = grid.height, grid.width
    rows = []
    for (r0, c0), (r1, c1) in random_free_pairs(grid, n, seed=seed):
        a, b = (int(c0), h - 1 - int(r0)), (int(c1), h - 1 - int(r1))  # (x, y from the top)
        d = dijkstra(graph, indices=a[1] * width + a[0], min_only=True)[b[1] * width + b[0]]
        rows.append(Scenario(0, grid.name, width, h, a, b, float(d), repr(float(d))))
    return rows


def run_interleaved(grid, queries, peer_cls, repeats=3):
    """Every hybridplan way and one peer on each query in turn, ``repeats`` times; per way: best times,
    expansions, lengths, validity."""
    blocked = np.ascontiguousarray(grid.occupancy[::-1])
    h = grid.height
    peer = peer_cls(blocked)
    for fn in HYBRIDPLAN_WAYS.values():  # kernels loaded, auto's choice made: per-map set-up, not timed
        fn(grid, queries[0].start, queries[0].goal)
    out = {name: {"times": [], "expanded": [], "lengths": [], "ratios": [], "valid": []}
           for name in (*HYBRIDPLAN_WAYS, peer.name)}
    order = [*HYBRIDPLAN_WAYS, peer.name]
    rng = np.random.default_rng(len(queries))
    for q in queries:
        best = dict.fromkeys(order, math.inf)
        # a fresh order per query and repeat: each way follows each other as often (one that runs after
        # another one's large arrays finds a colder cache)
        for rep in range(repeats):
            for name in rng.permutation(order):
                t0 = time.perf_counter()
                if name == peer.name:
                    path = peer.solve((q.start_xy[1], q.start_xy[0]), (q.goal_xy[1], q.goal_xy[0]))
                else:
                    res = HYBRIDPLAN_WAYS[name](grid, q.start, q.goal)
                best[name] = min(best[name], (time.perf_counter() - t0) * 1e3)
                if rep:
                    continue
                if name == peer.name:
                    out[name]["ratios"].append(path_length(path) / q.optimal if path and q.optimal else 1.0)
                    out[name]["valid"].append(bool(path) and valid_under_rule(blocked, path))
                    continue
                out[name]["expanded"].append(res.expanded)
                out[name]["lengths"].append(res.length)
                out[name]["ratios"].append(res.length / q.optimal if q.optimal else 1.0)
                out[name]["valid"].append(valid_under_rule(blocked, [(h - 1 - r, c) for r, c in res.cells.tolist()]))
        for name in order:
            out[name]["times"].append(best[name])
    for r in out.values():
        r["queries"] = len(r["times"])
        r["init_s"] = 0.0
    out["auto_choice"] = astar(grid, queries[0].start, queries[0].goal, method="auto").info["method"]
    return out


def run_batch(grid, queries, single, repeats=3):
    """``astar_many`` on all of a map's queries in one call, A* and JPS: the best total time of ``repeats``,
    its expansions, and whether every length is the one ``run_interleaved``'s calls found (``single``)."""
    starts = np.array([q.start for q in queries])
    goals = np.array([q.goal for q in queries])
    out = {}
    for method in ("astar", "jps"):
        astar_many(grid, starts[:1], goals[:1], method=method)  # loads the compiled loop
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = astar_many(grid, starts, goals, method=method)
            best = min(best, time.perf_counter() - t0)
        lengths = single["hybridplan" if method == "astar" else "hybridplan-jps"]["lengths"]
        out[method] = {"seconds": best, "expanded": int(res.expanded.sum()), "us_per_query": best / len(queries) * 1e6,
                       "expansions_per_s": res.expanded.sum() / best,
                       "same_lengths": bool(np.array_equal(res.lengths, lengths))}
    return out


def family_rows(name, grid, queries, peer_cls, repeats=3):
    r = run_interleaved(grid, queries, peer_cls, repeats)
    r["batch"] = run_batch(grid, queries, r, repeats)
    base = statistics.median(r["hybridplan"]["times"])
    rows = []
    for way in (*HYBRIDPLAN_WAYS, peer_cls.name):
        row = summarise(way, way != "pyastar2d" or peer_cls.follows_rule, r[way], base)
        if r[way]["expanded"]:
            row["expansions_per_s"] = round(sum(r[way]["expanded"]) / (sum(r[way]["times"]) / 1e3))
        rows.append(row)
    print_table(f"{name} ({grid.width}x{grid.height}), {len(queries)} queries; auto chose {r['auto_choice']}", rows)
    for row in rows:
        if "expansions_per_s" in row:
            print(f"  {row['planner']:<16} {row['expansions_per_s'] / 1e6:6.2f} M expansions/s")
    for method, b in r["batch"].items():
        print(f"  astar_many {method:<6}{b['expansions_per_s'] / 1e6:7.2f} M expansions/s, {b['us_per_query']:.1f} us a "
              f"query, lengths {'the same as' if b['same_lengths'] else 'DIFFERENT FROM'} one call a query")
    return rows, r


def print_family_summary(per_family):
    """Per family (every instance's queries pooled): each way's median time over pyastar2d's median time, the
    median of the per-query ratios beside it, and auto's median over the better median of A* and JPS."""
    print("\nper family, all its queries pooled: median time / pyastar2d's median time "
          "(in brackets: the median of the per-query ratios); auto / the better of A* and JPS, the same two ways")
    ways = list(HYBRIDPLAN_WAYS)
    print(f"{'family':<14}" + "".join(f"{w.replace('hybridplan', 'hp'):>18}" for w in ways) + f"{'auto/best':>18}")
    summary = {}
    for fam, runs in per_family.items():
        t = {w: np.concatenate([r[w]["times"] for r in runs]) for w in (*ways, "pyastar2d")}
        med = {w: float(np.median(v)) for w, v in t.items()}
        summary[fam] = {w: round(med[w] / med["pyastar2d"], 3) for w in ways}
        summary[fam].update({f"{w} per-query": round(float(np.median(t[w] / t["pyastar2d"])), 3) for w in ways})
        better = min(("hybridplan", "hybridplan-jps"), key=med.get)
        summary[fam]["auto_over_best"] = round(med["hybridplan-auto"] / med[better], 3)
        # paired: each query's auto time over the same query's time by the better method, the median of those
        summary[fam]["auto_over_best per-query"] = round(float(np.median(t["hybridplan-auto"] / t[better])), 3)
        summary[fam]["queries"] = len(t["pyastar2d"])
        print(f"{fam:<14}" + "".join(f"{summary[fam][w]:>10.2f} ({summary[fam][w + ' per-query']:.2f})" for w in ways)
              + f"{summary[fam]['auto_over_best']:>10.2f} ({summary[fam]['auto_over_best per-query']:.2f})")
    print("\nA*, one call a query against astar_many (all of a map's queries in one call): M expansions/s, and the "
          "mean us a query")
    print(f"{'family':<14}{'per call':>10}{'batch':>8}{'us/call':>10}{'us/batch':>10}")
    for fam, runs in per_family.items():
        exp = sum(sum(r["hybridplan"]["expanded"]) for r in runs)
        calls = sum(sum(r["hybridplan"]["times"]) for r in runs) / 1e3
        n = sum(len(r["hybridplan"]["times"]) for r in runs)
        batch = sum(r["batch"]["astar"]["seconds"] for r in runs)
        batch_exp = sum(r["batch"]["astar"]["expanded"] for r in runs)
        summary[fam]["astar_expansions_per_s"] = round(exp / calls)
        summary[fam]["astar_many_expansions_per_s"] = round(batch_exp / batch)
        print(f"{fam:<14}{exp / calls / 1e6:>10.2f}{batch_exp / batch / 1e6:>8.2f}{calls / n * 1e6:>10.1f}"
              f"{batch / n * 1e6:>10.1f}")
    return summary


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
    ap.add_argument("--maps", nargs="*", default=None,
                    help=f"map names in shared/movingai (default {list(DEFAULT_MAPS)}; none with --families)")
    ap.add_argument("--families", nargs="*", default=None, choices=list(FAMILIES),
                    help="generated map families (all when given without names), timed against pyastar2d")
    ap.add_argument("--seeds", type=int, default=2, help="instances per family")
    ap.add_argument("--queries", type=int, default=100, help="queries per map")
    ap.add_argument("--repeats", type=int, default=3,
                    help="with --families or --maps: times each query is run by every way, the best kept (default 3)")
    ap.add_argument("--peers", nargs="+", default=list(PEERS), help=f"peers to run (default all: {list(PEERS)})")
    ap.add_argument("--budget", type=float, default=20.0, help="seconds of solving per peer and map")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="also write the results to this JSON file")
    args = ap.parse_args(argv)
    shared = shared_dir()
    if shared is None:
        sys.exit("shared/movingai not found: set HYBRIDPLAN_SHARED or put shared/ beside the repo")
    out = {}
    maps = args.maps if args.maps is not None else ([] if args.families is not None else list(DEFAULT_MAPS))
    if args.families is not None:
        from peers import PyAstar2dPeer

        per_family = {}
        for fam in args.families or list(FAMILIES):
            for seed in range(args.seeds):
                grid = family_map(fam, seed)
                rows, raw = family_rows(grid.name, grid, family_queries(grid, args.queries, seed), PyAstar2dPeer,
                                         args.repeats)
                per_family.setdefault(fam, []).append(raw)
                out[grid.name] = rows
        for name in maps:  # the shipped maps in the same interleaved run, each its own family
            grid = read_movingai_map(shared / "movingai" / f"{name}.map")
            # as many queries as a generated family pools over its seeds: a family's median from as many samples
            queries = pick_queries(read_movingai_scen(shared / "movingai" / f"{name}.map.scen"),
                                   args.queries * max(1, args.seeds), args.seed)
            rows, raw = family_rows(name, grid, queries, PyAstar2dPeer, args.repeats)
            per_family[name] = [raw]
            out[name] = rows
        out["summary"] = print_family_summary(per_family)
        if args.json:
            Path(args.json).write_text(json.dumps(out, indent=2))
        return 0
    for name in maps:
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
