#!/usr/bin/env python3
"""Fit the work model of ``astar(method="auto")`` to measured times, and check the choices it makes.

``auto_method`` weighs a JPS run's jump points and scanned cells against A*'s expansions, by two weights that
``hybridplan.planners.grid_auto.calibrate`` measures once per process on three small generated maps.  This script
times both methods on random queries of every generated family and of the shipped MovingAI maps (each query's
best of three runs), fits the same model to them (``grid_auto.fit_costs``), and prints the two weights beside the
calibration's.  Then, per map, it decides as ``auto_method`` does (on the first ``--decide`` queries) with the
calibrated weights and with the fitted ones, and prints the chosen method's total time over the faster method's on
all queries.

    python benchmarks/fit_auto.py                 # 40 queries a map
    python benchmarks/fit_auto.py --queries 80 --seed 5
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from hybridplan import read_movingai_map
from hybridplan.planners import grid_auto
from hybridplan.repro.reproduce import shared_dir
from hybridplan.world.grid import random_free_pairs
from hybridplan.world.map_families import FAMILIES, family_map


def measure(grid, n, seed):
    """Per query: A* expansions and seconds, JPS jump points, scanned cells and seconds (best of three runs)."""
    a_rows, j_rows = grid_auto.time_both(grid, random_free_pairs(grid, n, seed=seed), runs=3)
    return np.hstack([a_rows, j_rows])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=40, help="random queries a map (default 40)")
    ap.add_argument("--decide", type=int, default=grid_auto.AUTO_SAMPLE_QUERIES,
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
    fitted = grid_auto.fit_costs(allq[:, :2], allq[:, 2:])
    current = grid_auto.jps_costs()
    print(f"fitted to these queries: {fitted[0]:.2f} expansions a jump point, {fitted[1]:.3f} a scanned cell "
          f"(this process's calibration: {current[0]:.2f}, {current[1]:.3f})")
    print(f"\nchosen method's time / the faster one's, deciding on the first {args.decide} queries:")
    print(f"{'map':16s} {'A* ms':>9s} {'JPS ms':>9s}   {'calibrated':>13s}   {'fitted':>13s}")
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
