#!/usr/bin/env python3
"""Fit the work model of ``astar(method="auto")`` to measured times, and check the choices it makes.

``auto_method`` weighs a JPS run's jump points and scanned cells against A*'s expansions
(``JPS_COST_PER_JUMP_POINT``, ``JPS_COST_PER_SCANNED_CELL`` in ``hybridplan.planners.grid_search``).  This script
times both methods on random queries of every generated family and of the shipped MovingAI maps (each query's
best of three runs), fits ``time = a0 + a1 * expansions`` for A* and ``time = j0 + j1 * jump points + j2 * scanned``
for JPS by least squares, and prints ``j1 / a1`` and ``j2 / a1``: the two constants in units of one A* expansion.
Then, per map, it decides as ``auto_method`` does (on the first ``--decide`` queries) with the current constants
and with the fitted ones, and prints the chosen method's total time over the faster method's on all queries.

    python benchmarks/fit_auto.py                 # 40 queries a map
    python benchmarks/fit_auto.py --queries 80 --seed 5
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from hybridplan import read_movingai_map
from hybridplan.planners import grid_search
from hybridplan.planners.grid_search import astar, jps
from hybridplan.repro.reproduce import shared_dir
from hybridplan.world.grid import random_free_pairs
from hybridplan.world.map_families import FAMILIES, family_map


def best_of(fn, runs=3):
    """The result of ``fn()`` and its best time of ``runs`` calls (seconds)."""
    best, out = np.inf, None
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return out, best


def measure(grid, n, seed):
    """Per query: A* expansions and seconds, JPS jump points, scanned cells and seconds."""
    rows = []
    for a, b in random_free_pairs(grid, n, seed=seed):
        a, b = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
        ra, ta = best_of(lambda: astar(grid, a, b))
        rj, tj = best_of(lambda: jps(grid, a, b))
        rows.append((ra.expanded, ta, rj.expanded, rj.info["scanned"], tj))
    return np.array(rows, dtype=float)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=40, help="random queries a map (default 40)")
    ap.add_argument("--decide", type=int, default=grid_search.AUTO_SAMPLE_QUERIES,
                    help="queries the choice is made on, as auto_method's sample (default its own)")
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args(argv)

    maps = {name: family_map(name, 0) for name in FAMILIES}
    shared = shared_dir()
    for path in sorted((shared / "movingai").glob("*.map")) if shared else []:
        maps[path.stem] = read_movingai_map(path)
    measure(next(iter(maps.values())), 1, 0)  # loads the kernels before anything is timed
    data = {name: measure(grid, args.queries, args.seed) for name, grid in maps.items()}

    allq = np.vstack(list(data.values()))
    ea, ta, jp, sc, tj = allq.T
    (a0, a1), *_ = np.linalg.lstsq(np.column_stack([np.ones_like(ea), ea]), ta, rcond=None)
    (j0, j1, j2), *_ = np.linalg.lstsq(np.column_stack([np.ones_like(jp), jp, sc]), tj, rcond=None)
    fitted = (j1 / a1, j2 / a1)
    current = (grid_search.JPS_COST_PER_JUMP_POINT, grid_search.JPS_COST_PER_SCANNED_CELL)
    print(f"A*:  {a0 * 1e6:7.1f} us + {a1 * 1e9:6.1f} ns an expansion")
    print(f"JPS: {j0 * 1e6:7.1f} us + {j1 * 1e9:6.1f} ns a jump point + {j2 * 1e9:5.2f} ns a scanned cell")
    print(f"fitted: {fitted[0]:.2f} expansions a jump point, {fitted[1]:.3f} a scanned cell "
          f"(current {current[0]}, {current[1]})")
    print(f"\nchosen method's time / the faster one's, deciding on the first {args.decide} queries:")
    print(f"{'map':16s} {'A* ms':>9s} {'JPS ms':>9s}   {'current':>13s}   {'fitted':>13s}")
    for name, d in data.items():
        ea, ta, jp, sc, tj = d.T
        s = slice(0, args.decide)
        cells = []
        for c1, c2 in (current, fitted):
            pick = "jps" if (c1 * jp[s] + c2 * sc[s]).sum() < ea[s].sum() else "astar"
            got = tj.sum() if pick == "jps" else ta.sum()
            cells.append(f"{pick:5s} {got / min(ta.sum(), tj.sum()):5.2f}")
        print(f"{name:16s} {ta.sum() * 1e3:9.1f} {tj.sum() * 1e3:9.1f}   {cells[0]:>13s}   {cells[1]:>13s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
