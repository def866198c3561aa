"""Peak memory and time at each input limit (the guide's limits table (docs/guide.md)), every case in a fresh process.

Each case builds the largest input a limit allows (a 5000 x 5000 map, 10,000 obstacles, a 1 MB scene file, the
longest walk of a potential field, ...) and times what reading it and, where there is one, planning on it cost;
the peak is the process's own maximum resident set (``ru_maxrss``), the interpreter and libraries included
(about 0.1-0.2 GB of it); the times leave out importing them.  ``--quick`` runs each case at a hundredth of the cells, for a check that the script works.

    .venv/bin/python benchmarks/bench_limits.py            # about ten minutes on two cores
    .venv/bin/python benchmarks/bench_limits.py --only map --planners astar jps
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import textwrap
import time

# Each case: a Python body run in a fresh process; it sets `result` (a dict) and the runner adds the peak.
# SIZE is the side of the map-size limit's square map (5000 at the default 25,000,000 cells).
PRELUDE = """
import json, resource, sys, time
import numpy as np
import hybridplan.planners, hybridplan.world.scene  # imported before the clock starts
SIZE = {size}
t0 = time.perf_counter()
"""
EPILOGUE = """
result["peak_gb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6, 2)
print("RESULT " + json.dumps(result))
"""

MAP_CASE = """
from hybridplan import plan
from hybridplan.world.scene import scene_from_dict
scene = scene_from_dict({{"name": "limit", "size": [SIZE, SIZE], "robot_radius": 1.0, "start": [2.5, 2.5],
                          "goal": [SIZE - 2.5, SIZE - 2.5], "obstacles": [{{"rect": [SIZE / 4, 0, 1, SIZE * 0.75]}}]}})
t1 = time.perf_counter()
scene.planning_grid()
t2 = time.perf_counter()
res = plan(scene, "{planner}")
t3 = time.perf_counter()
result = {{"load_s": round(t1 - t0, 1), "dilate_s": round(t2 - t1, 1), "plan_s": round(t3 - t2, 1),
           "reached": bool(res.reached), "outcome": res.outcome}}
"""

CASES = {
    "obstacles": ("10,000 circles (the most obstacles) on a 2000 x 2000 map", """
from hybridplan.world.scene import scene_from_dict
rng = np.random.default_rng(1)
n = SIZE * SIZE // 2500
circles = [{"circle": [float(x), float(y), 0.3]} for x, y in rng.uniform(5, 0.4 * SIZE - 5, (min(10_000, n), 2))]
scene_from_dict({"name": "many", "size": [int(0.4 * SIZE)] * 2, "start": [0.5, 0.5], "goal": [1.5, 0.5],
                 "obstacles": circles})
result = {"load_s": round(time.perf_counter() - t0, 2)}
"""),
    "polygons": ("10 polygons of 1000 vertices (all the vertices a scene may have) on a 1000 x 1000 map", """
from hybridplan.world.scene import scene_from_dict
rng = np.random.default_rng(1)
side = int(0.2 * SIZE)
obst = []
for k in range(10):
    ang = np.unique(rng.uniform(0, 2 * np.pi, 1000))
    r = rng.uniform(0.3, 0.5, len(ang)) * side
    obst.append({"polygon": (side / 2 + np.c_[r * np.cos(ang), r * np.sin(ang)]).round(3).tolist()})
scene_from_dict({"name": "polys", "size": [side, side], "start": [0.5, 0.5], "goal": [1.5, 0.5], "obstacles": obst})
result = {"load_s": round(time.perf_counter() - t0, 2)}
"""),
    "raster": ("4 rectangles over the whole 5000 x 5000 map (the rasterising bound: 4 tests a cell of the limit)", """
from hybridplan.world.scene import scene_from_dict
scene_from_dict({"name": "cover", "size": [SIZE, SIZE], "start": [0.5, 0.5], "goal": [1.5, 0.5],
                 "obstacles": [{"rect": [-0.5, 0.0, SIZE + 0.5, SIZE - 0.1]}] * 4, "dilation": 0})
result = {"load_s": round(time.perf_counter() - t0, 2)}
"""),
    "raster-circles": ("4 discs over the whole 5000 x 5000 map (the rasterising bound, the costlier shape)", """
from hybridplan.world.scene import scene_from_dict
scene_from_dict({"name": "cover", "size": [SIZE, SIZE], "start": [0.5, 0.5], "goal": [1.5, 0.5],
                 "obstacles": [{"circle": [SIZE / 2, SIZE / 2, SIZE / 2.2]}] * 4, "dilation": 0})
result = {"load_s": round(time.perf_counter() - t0, 2)}
"""),
    "yaml": ("a scene file of 1 MB (the YAML size limit): 100,000 numbers in lists", """
from hybridplan.world.formats import load_yaml
line = "  - [123.456, 654.321, 0.125]\\n"
text = "obstacles:\\n" + line * ((1 << 20) // len(line) - 1)
load_yaml(text, "scene")
result = {"load_s": round(time.perf_counter() - t0, 2), "bytes": len(text)}
"""),
    "aliases": ("YAML aliases expanding to 100,000 nodes (the expansion bound)", """
from hybridplan.world.formats import load_yaml
text = "a: &a [" + ", ".join(["1"] * 1000) + "]\\nb: [" + ", ".join(["*a"] * 99) + "]\\n"
load_yaml(text, "scene")
result = {"load_s": round(time.perf_counter() - t0, 2)}
"""),
    "apf-steps": ("apf with max_steps 200,000 (the most) stalling at a wall", """
from hybridplan import plan
from hybridplan.world.scene import scene_from_dict
scene = scene_from_dict({"name": "wall", "size": [200, 100], "start": [10.0, 50.0], "goal": [190.0, 50.0],
                         "obstacles": [{"rect": [100, 10, 2, 80]}]})
res = plan(scene, "apf", max_steps=200_000, step=0.5)
result = {"plan_s": round(time.perf_counter() - t0, 2), "outcome": res.outcome, "steps": int(res.expanded)}
"""),
    "track": ("a moving obstacle whose track takes 1,000,000 samples (the most)", """
from hybridplan.world.scene import scene_from_dict
scene_from_dict({"name": "track", "size": [1000, 10], "resolution": 1.0, "start": [0.5, 0.5], "goal": [1.5, 0.5],
                 "moving_obstacles": [{"circle": [1.0, 5.0, 0.004], "track": [[1.0, 5.0], [999.0, 5.0]],
                                       "speed": 1.0}]})
result = {"load_s": round(time.perf_counter() - t0, 2)}
"""),
}
PLANNERS = ("astar", "jps", "dstar", "apf-grid", "astar-apf-search")


def run_case(body: str, size: int, timeout: float) -> dict:
    code = PRELUDE.format(size=size) + textwrap.dedent(body) + EPILOGUE
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    lines = [line for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    if p.returncode != 0 or not lines:
        return {"error": (p.stderr.strip().splitlines() or ["no output"])[-1][:200], "wall_s": round(wall, 1)}
    out = json.loads(lines[-1][7:])
    out["wall_s"] = round(wall, 1)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a hundredth of the cells (500 x 500)")
    ap.add_argument("--only", nargs="+", choices=["map", *CASES], help="run only these cases")
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS), help="grid planners at the map-size limit")
    ap.add_argument("--timeout", type=float, default=900, help="seconds a case may take")
    args = ap.parse_args(argv)
    size = 500 if args.quick else 5000
    cells = size * size
    rows = []
    if not args.only or "map" in args.only:
        for planner in args.planners:
            r = run_case(MAP_CASE.format(planner=planner), size, args.timeout)
            what = f"{planner}, {size} x {size} map ({cells:,} cells), 1 m dilation, corner to corner"
            if "peak_gb" in r:
                r["bytes_per_cell"] = round(r["peak_gb"] * 1e9 / cells)
            rows.append((what, r))
            print(f"{what}: {r}", flush=True)
    for name, (what, body) in CASES.items():
        if args.only and name not in args.only:
            continue
        r = run_case(body, size, args.timeout)
        rows.append((what, r))
        print(f"{what}: {r}", flush=True)
    print("\n| case | peak memory | time |\n| --- | --- | --- |")
    for what, r in rows:
        if "error" in r:
            print(f"| {what} | error: {r['error']} | {r['wall_s']} s |")
            continue
        per = f" ({r['bytes_per_cell']} bytes a cell)" if "bytes_per_cell" in r else ""
        parts = [f"{k.removesuffix('_s')} {v} s" for k, v in r.items() if k.endswith("_s") and k != "wall_s"]
        print(f"| {what} | {r['peak_gb']} GB{per} | {', '.join(parts)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
