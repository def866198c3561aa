#!/usr/bin/env python3
"""Benchmark the car planners for the car's real body: Hybrid A*, OMPL's car-like RRT* and PythonRobotics.

Problems (every one with its vehicle's own footprint, checked by the project's collision model):

* ``pythonrobotics-60m``: PythonRobotics' Hybrid A* demo world with its car (4.3 m x 2.0 m, wheelbase 3 m, 0.6
  rad steering, may reverse), and the same world with other robots: discs of 0.5, 1 and 2 m and the rectangle,
  forward only and reversing;
* the shipped ``parking-lot`` (back into a bay 1.2 m wider than the car) and ``yard-30x20`` (the issue's yard);
* ``--random`` random parking lots (backing in, nose first) and yards (rectangles and discs, forward only and
  reversing), each with a random car (:mod:`hybridplan.world.car_scenes`).

Rows per problem and planner: outcome, planning time (``cold``: a fresh copy of the map, so its clearance, cost
and heuristic fields are computed too, as a user's first query; ``warm``: the median of ``--repeats`` more),
length, the drivability report's verdict and the body's clearance, and whether Regulated Pure Pursuit drives the
path to the goal without touching anything.  Planners: ``hybrid-astar`` with its defaults; OMPL's RRT* in
Reeds-Shepp space (Dubins for a car that may not reverse) with the same footprint, ``--rrt-time`` seconds per seed;
PythonRobotics' planner when ``--pythonrobotics PATH`` names a checkout of it (run in the same process, on its own
world and on every scene with a rectangular car), else its time on its world as the issue measured it.

Targets (issue 28), checked in the summary: Hybrid A* at least 20 times faster than PythonRobotics on its own world
in the same run; a median of at most 100 ms over all problems; no timeout where some planner found a path.

``--ablation`` measures, on the PythonRobotics world's robots and the random problems, what each change of the
search did: from the old defaults (a lattice of map cells, 72 heading bins, weight 1.05, reopening states) to
today's, one change at a time.

    python benchmarks/bench_car.py --random 6
    python benchmarks/bench_car.py --pythonrobotics ~/PythonRobotics --random 10 --json car.json
    python benchmarks/bench_car.py --ablation --random 4
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from hybridplan import data_path, load_scene, plan
from hybridplan.driving import track
from hybridplan.planners import PLANNERS, Problem
from hybridplan.world.car_scenes import parking_lot, random_car, yard
from hybridplan.world.scene import scene_from_dict

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers_car import DEMO_GOAL, DEMO_START, PythonRoboticsHybridAStar, demo_obstacles, scene_obstacles  # noqa: E402

#: PythonRobotics' Hybrid A* on its own demo world, pure Python, as the issue measured it on this kind of machine.
PYTHONROBOTICS_S = 1.35
TARGET_RATIO, TARGET_MEDIAN_MS = 20.0, 100.0


def _pr_world(radius: float | None, reverse: bool, rect: bool):
    d = yaml.safe_load(open(data_path("pythonrobotics-60m.yaml")))
    d["vehicle"]["reverse"] = reverse
    if not rect:
        for k in ("length", "width", "rear_overhang"):
            d["vehicle"].pop(k)
        d["robot_radius"] = radius
    label = ("rect" if rect else f"disc{radius:g}") + ("-rev" if reverse else "-fwd")
    return f"pythonrobotics-60m {label}", scene_from_dict(d)


def problems(n_random: int, seed: int):
    out = [("pythonrobotics-60m", "pythonrobotics-60m rect-rev", load_scene(data_path("pythonrobotics-60m.yaml")))]
    for radius, rev, rect in ((None, False, True), (0.5, True, False), (1.0, False, False), (2.0, True, False),
                              (2.0, False, False)):
        out.append(("pythonrobotics-60m", *_pr_world(radius, rev, rect)))
    for name in ("parking-lot", "yard-30x20"):
        out.append((name, name, load_scene(data_path(f"{name}.yaml"))))
    rng = np.random.default_rng(seed)
    for k in range(n_random):
        for m in ("reverse-in", "nose-in"):
            try:
                out.append((f"lot {m}", f"lot {m} {k}", scene_from_dict(parking_lot(int(rng.integers(2**31)),
                                                                                     manoeuvre=m))))
            except Exception as e:  # noqa: BLE001  (a car the random bay cannot take)
                print(f"note: lot {m} {k} skipped: {e}", file=sys.stderr)
        for rect in (True, False):
            s = int(rng.integers(2**31))
            car = random_car(s, scale=0.6)
            radius = None
            if not rect:
                car = {k: car[k] for k in ("model", "wheelbase", "max_steer_deg", "reverse")}
                radius = float(rng.uniform(0.4, 1.5))
            try:
                scene = scene_from_dict(yard(s, car=car, robot_radius=radius, resolution=0.1))
            except Exception as e:  # noqa: BLE001
                print(f"note: yard {k} skipped: {e}", file=sys.stderr)
                continue
            kind = ("rect" if rect else "disc") + ("-rev" if car["reverse"] else "-fwd")
            out.append((f"yard {kind[:4]}", f"yard {kind} {k}", scene))
    return out


def _tracked(problem, res) -> str:
    t = track(res, problem.vehicle, controller="regulated-pure-pursuit", speed=1.0, collision=problem.collision())
    return t["outcome"]


def _body_clearance(problem, res) -> float:
    return float(res.feasibility["footprint_clearance"]) if res.reached else math.nan


def run_hybrid(problem, repeats: int, params=None) -> dict:
    params = params or {}
    cold_pb = copy.copy(problem)
    cold_pb.collision_grid = problem.collision_grid.replace()   # a fresh map: no cached fields
    t = time.perf_counter()
    cold = plan(cold_pb, "hybrid-astar", **params)
    cold_ms = (time.perf_counter() - t) * 1e3
    runs = [plan(problem, "hybrid-astar", **params) for _ in range(repeats)]
    r = runs[-1]
    row = {"planner": "hybrid-astar", "outcome": r.outcome, "reached": bool(r.reached), "cold_ms": cold.time_ms,
           "cold_call_ms": cold_ms, "warm_ms": statistics.median(x.time_ms for x in runs), "expanded": int(r.expanded),
           "length": r.length if r.reached else None, "cusps": r.info.get("cusps")}
    if r.reached:
        row.update(feasible=bool(r.feasibility["feasible"]), clearance=_body_clearance(problem, r),
                   tracked=_tracked(problem, r))
    return row


def run_rrt(problem, seed: int, seconds: float) -> dict:
    name = "reeds-shepp-rrtstar" if problem.vehicle.reverse else "dubins-rrtstar"
    r = plan(problem, name, seed=seed, iterations=10**7, time_budget=seconds)
    row = {"planner": name, "seed": seed, "outcome": r.outcome, "reached": bool(r.reached), "time_ms": r.time_ms,
           "length": r.length if r.reached else None}
    if r.reached:
        row.update(feasible=bool(r.feasibility["feasible"]), clearance=_body_clearance(problem, r))
    return row


def run_pythonrobotics(peer, problem, own_world: bool) -> dict:
    peer.set_car(problem.vehicle)
    if own_world:
        ox, oy = demo_obstacles()
        start, goal = DEMO_START, DEMO_GOAL
    else:
        ox, oy = scene_obstacles(problem.scene)
        start, goal = problem.start.as_tuple(), problem.goal.as_tuple()
    out = peer.plan(start, goal, ox, oy)
    row = {"planner": "pythonrobotics", "reached": out["reached"], "time_ms": out["time_s"] * 1e3,
           "length": out["length"] if out["reached"] else None}
    if out["reached"]:
        from hybridplan.driving import feasibility

        rep = feasibility(np.column_stack([out["points"], out["heading"]]), problem.vehicle, kind="samples",
                          collision=problem.collision())
        row.update(feasible=bool(rep["feasible"]), clearance=rep["footprint_clearance"])
    return row


def _q(values, f):
    v = sorted(x for x in values if x is not None and not math.isnan(x))
    return v[min(len(v) - 1, int(f * (len(v) - 1) + 0.5))] if v else math.nan


def summary(rows) -> list[dict]:
    out = []
    for fam in dict.fromkeys(r["family"] for r in rows):
        ha = [r for r in rows if r["family"] == fam and r["planner"] == "hybrid-astar"]
        rrt = [r for r in rows if r["family"] == fam and r["planner"].endswith("rrtstar")]
        pr = [r for r in rows if r["family"] == fam and r["planner"] == "pythonrobotics"]
        ok = [r for r in ha if r["reached"]]
        ratios = []
        for h in ok:
            lens = [r["length"] for r in rrt if r["problem"] == h["problem"] and r["reached"]]
            if lens:
                ratios.append(h["length"] / statistics.median(lens))
        out.append({"family": fam, "problems": len(ha), "reached": len(ok),
                    "feasible": sum(bool(r.get("feasible")) for r in ok),
                    "tracked": sum(r.get("tracked") == "reached" for r in ok),
                    "cold ms": _q([r["cold_ms"] for r in ha], 0.5), "warm ms": _q([r["warm_ms"] for r in ha], 0.5),
                    "max ms": max(r["cold_ms"] for r in ha), "clearance m": _q([r.get("clearance") for r in ok], 0.5),
                    "rrt reached": f"{sum(r['reached'] for r in rrt)}/{len(rrt)}",
                    "length/rrt": _q(ratios, 0.5) if ratios else math.nan,
                    "pr reached": f"{sum(r['reached'] for r in pr)}/{len(pr)}" if pr else "-",
                    "pr ms": _q([r["time_ms"] for r in pr], 0.5) if pr else math.nan})
    return out


#: The ablation: the old search's settings, then today's defaults one change at a time.
ABLATION = [
    ("old: map-cell lattice, 72 bins, w 1.05, reopening, no clearance cost",
     {"lattice_resolution": "cell", "heading_bins": 72, "heuristic_weight": 1.05, "reopen": True, "shortcuts": False,
      "cost_penalty": 0.0}),
    ("+ no reopening of expanded states", {"lattice_resolution": "cell", "heading_bins": 72, "heuristic_weight": 1.05,
                                            "shortcuts": False, "cost_penalty": 0.0}),
    ("+ lattice cells of the one-bin arc", {"heading_bins": 72, "heuristic_weight": 1.05, "shortcuts": False,
                                            "cost_penalty": 0.0}),
    ("+ 24 heading bins", {"heuristic_weight": 1.05, "shortcuts": False, "cost_penalty": 0.0}),
    ("+ weight 1.5", {"shortcuts": False, "cost_penalty": 0.0}),
    ("+ shortcuts", {"cost_penalty": 0.0}),
    ("+ clearance cost (today's defaults)", {}),
]


def ablation(probs, budget: float):
    from hybridplan.planners.hybrid_astar import hybrid_astar

    print(f"\nAblation: what each change of the search did ({len(probs)} problems, {budget:g} s budget each; "
          f"medians over the problems; lengths over the first row's where both reached)")
    print(f"{'settings':<70}{'reached':>8}{'expanded':>10}{'ms':>8}{'max ms':>8}{'length/first':>13}")
    first = None
    for label, params in ABLATION:
        rows = []
        for _fam, _name, scene in probs:
            pb = Problem.from_scene(scene)
            p = dict(params)
            if p.get("lattice_resolution") == "cell":
                p["lattice_resolution"] = pb.collision_grid.resolution
            v = pb.vehicle
            t = time.process_time()
            r = hybrid_astar(pb.collision_grid, pb.start.as_tuple(), pb.goal.as_tuple(), v.min_turning_radius,
                             footprint=pb.footprint, reverse=v.reverse, time_budget=budget, **p)
            rows.append((r.reached, r.expanded, (time.process_time() - t) * 1e3, r.length if r.reached else None))
        if first is None:
            first = rows
        ratios = [b[3] / a[3] for a, b in zip(first, rows) if a[3] and b[3]]
        print(f"{label:<70}{sum(r[0] for r in rows):>5}/{len(rows):<2}{_q([r[1] for r in rows], .5):>10.0f}"
              f"{_q([r[2] for r in rows], .5):>8.1f}{max(r[2] for r in rows):>8.0f}{_q(ratios, .5):>13.3f}",
              flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=4, help="random lots and yards of each kind (default 4)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the random problems")
    ap.add_argument("--repeats", type=int, default=3, help="warm Hybrid A* runs per problem (default 3)")
    ap.add_argument("--seeds", type=int, default=1, help="RRT* seeds per problem (default 1; 0: no RRT*)")
    ap.add_argument("--rrt-time", type=float, default=5.0, help="RRT*'s time per run, s (default 5)")
    ap.add_argument("--pythonrobotics", help="a checkout of PythonRobotics: its Hybrid A* runs as a peer")
    ap.add_argument("--ablation", action="store_true", help="measure each change of the search instead")
    ap.add_argument("--json", help="also write the rows to this JSON file")
    args = ap.parse_args(argv)
    if args.random < 0 or args.repeats < 1 or args.seeds < 0 or args.rrt_time <= 0:
        ap.error("--random, --seeds >= 0; --repeats >= 1; --rrt-time > 0")
    probs = problems(args.random, args.seed)
    plan(probs[0][2], "hybrid-astar")   # compile / load the kernels before any clock
    if args.ablation:
        ablation([p for p in probs if p[0] != "parking-lot"], 5.0)
        return 0
    peer = PythonRoboticsHybridAStar(args.pythonrobotics) if args.pythonrobotics else None
    has_rrt = args.seeds > 0 and "reeds-shepp-rrtstar" in PLANNERS
    rows = []
    for fam, name, scene in probs:
        pb = Problem.from_scene(scene)
        r = run_hybrid(pb, args.repeats)
        rows.append({"family": fam, "problem": name, **r})
        line = (f"{name:<34} hybrid-astar {r['outcome']:>8} {r['cold_ms']:7.1f} ms cold {r['warm_ms']:7.1f} warm "
                f"{r['expanded']:>7} exp  {r.get('length') or math.nan:7.2f} m  tracked {r.get('tracked', '-')}")
        for s in range(1, args.seeds + 1 if has_rrt else 1):
            rr = run_rrt(pb, s, args.rrt_time)
            rows.append({"family": fam, "problem": name, **rr})
            line += f" | rrt* {rr['length'] or math.nan:.1f} m"
        if peer is not None and pb.vehicle.has_rectangle and pb.vehicle.reverse:
            pr = run_pythonrobotics(peer, pb, own_world=name == "pythonrobotics-60m rect-rev")
            rows.append({"family": fam, "problem": name, **pr})
            line += f" | pythonrobotics {pr['time_ms'] / 1e3:.2f} s {pr['length'] or math.nan:.1f} m"
        print(line, flush=True)
    table = summary(rows)
    print(f"\nHybrid A* (defaults) for each robot's body; OMPL's RRT* ({args.seeds} seed(s) x {args.rrt_time:g} s); "
          f"machine: {platform.machine()}, {platform.python_version()}")
    head = (f"{'family':<20}{'problems':>9}{'reached':>8}{'feasible':>9}{'tracked':>8}{'cold ms':>9}{'warm ms':>9}"
            f"{'max ms':>8}{'clear m':>8}{'rrt':>7}{'len/rrt':>8}{'pr':>5}{'pr ms':>9}")
    print(head)
    for t in table:
        print(f"{t['family']:<20}{t['problems']:>9}{t['reached']:>8}{t['feasible']:>9}{t['tracked']:>8}"
              f"{t['cold ms']:>9.1f}{t['warm ms']:>9.1f}{t['max ms']:>8.0f}{t['clearance m']:>8.3f}"
              f"{t['rrt reached']:>7}{t['length/rrt']:>8.3f}{t['pr reached']:>5}{t['pr ms']:>9.0f}")
    ha = [r for r in rows if r["planner"] == "hybrid-astar"]
    med = _q([r["cold_ms"] for r in ha], 0.5)
    own = next(r for r in ha if r["problem"] == "pythonrobotics-60m rect-rev")
    pr_own = next((r for r in rows if r["planner"] == "pythonrobotics" and r["problem"] == own["problem"]), None)
    pr_ms = pr_own["time_ms"] if pr_own else PYTHONROBOTICS_S * 1e3
    ratio = pr_ms / own["cold_ms"]
    found_elsewhere = {r["problem"] for r in rows if r["planner"] != "hybrid-astar" and r["reached"]}
    timeouts = [r["problem"] for r in ha if r["outcome"] == "timeout" and r["problem"] in found_elsewhere]
    print("\nTargets")
    print(f"  - PythonRobotics' world, its body, reversing: {own['cold_ms']:.1f} ms cold against "
          f"{'its ' + format(pr_ms / 1e3, '.2f') + ' s in this run' if pr_own else 'the issue' + chr(39) + 's 1.35 s'}"
          f": {ratio:.0f}x (target >= {TARGET_RATIO:g}x): {'met' if ratio >= TARGET_RATIO else 'not met'}")
    print(f"  - median over the {len(ha)} problems: {med:.1f} ms cold (target <= {TARGET_MEDIAN_MS:g} ms): "
          f"{'met' if med <= TARGET_MEDIAN_MS else 'not met'}")
    print(f"  - timeouts where another planner found a path: {len(timeouts)} {timeouts if timeouts else ''}")
    print(f"  - reached {sum(r['reached'] for r in ha)} of {len(ha)}; feasible by the report "
          f"{sum(bool(r.get('feasible')) for r in ha)}; driven to the goal by Regulated Pure Pursuit without a "
          f"collision {sum(r.get('tracked') == 'reached' for r in ha)}")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "table": table, "ratio": ratio, "median_ms": med},
                                              indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
