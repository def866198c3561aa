#!/usr/bin/env python3
"""Benchmark hybridplan's artificial potential field against python-motion-planning's.

Both APFs drive a point robot across paper 000's map (``patrol-100x50``:
100 x 50 cells at 1 m, start (3, 5), goal (96, 45)) in one process, one after
the other.  The robot senses the dilated grid (``scene.planning_grid()``) and a
step that enters a real obstacle cell (``scene.grid``) ends the run.  For each
run the script reports the number of steps, the outcome, the median run time
over ``--repeats`` runs, the steps per second that gives, and the per-map
preparation time (the field a run reads), all printed as one table.

    python benchmarks/bench_apf.py
    python benchmarks/bench_apf.py --repeats 50 --json apf.json

Rows
----
hybridplan boundary-sum
    :func:`hybridplan.planners.potential.apf` with ``repulsion="boundary"``: the
    repulsion sums every obstacle boundary square within ``rho0`` (paper 000,
    eq. 4), found through a bucket grid.
hybridplan nearest
    The same with ``repulsion="nearest"``: only the nearest square repels.
pmp APF
    ``python_motion_planning.controller.path_tracker.apf.APF`` (version 2.1)
    driving pmp's own ``CircularRobot`` in pmp's own ``ToySimulator``; see
    :func:`run_pmp` for how its parameters are matched to hybridplan's.

Notes
-----
Run time is the wall time of one whole run from the start to its outcome.
For hybridplan it is ``PlanResult.time_ms`` (argument checks, the compiled
stepping loop and the collision checks; the boundary buckets are cached on the
grid by then).  For pmp it is the wall time of building the robot, simulator
and controller for the query and then stepping them (``get_action`` then
``env.step``) until the robot is within 0.5 m of the goal, enters a real
obstacle cell, or has taken ``--max-steps`` steps; the small collision check
this script adds to pmp's loop is inside that time (see the breakdown in the
notes).  Both libraries run once before anything is timed, so no numba
compilation or cache load is counted.

Preparation is timed cold on a fresh map object each repeat.  For hybridplan
it is the boundary buckets (``hybridplan.planners.potential.boundary_points``) plus the
clearance field (``hybridplan.world.dilation.clearance_field``) of the dilated grid;
for pmp it is building the ``Grid`` from the dilated occupancy and its ESDF.
Dilating the map is common to both and not counted.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import hybridplan
from hybridplan import data_path, load_scene
from hybridplan.world.grid import GridMap
from hybridplan.world.dilation import clearance_field
from hybridplan.planners.potential import apf, boundary_points

SCENE_FILE = "patrol-100x50.yaml"

#: APF parameters shared by every row (paper 000's values as hybridplan uses them).
K_ATT = 1.0
K_REP = 100.0
RHO0 = 5.0
STEP = 0.5
GOAL_TOLERANCE = STEP  # hybridplan's default: one step

#: pmp's simulator time step; its speed limit is then ``STEP / PMP_DT`` m/s.
PMP_DT = 0.1
#: pmp's repulsion gain; see :func:`run_pmp` for why it equals ``K_REP``.
PMP_REP_WEIGHT = K_REP


# ---------------------------------------------------------------------------
# hybridplan
# ---------------------------------------------------------------------------
def run_hybridplan(scene, grid: GridMap, repulsion: str, repeats: int, max_steps: int) -> dict:
    """Time ``repeats`` runs of :func:`hybridplan.planners.potential.apf` on the scene.

    Parameters
    ----------
    scene : hybridplan.Scene
        Gives the start, the goal and the real obstacles (``scene.grid``).
    grid : GridMap
        The dilated grid the robot senses.
    repulsion : {"boundary", "nearest"}
        Passed to :func:`~hybridplan.planners.potential.apf`.
    repeats : int
        Timed runs, after one untimed run that loads the compiled core.
    max_steps : int
        Step limit of a run.

    Returns
    -------
    dict
        ``steps``, ``outcome``, ``length_m``, ``goal_distance_m`` of the run
        and ``times_ms``, one per repeat.
    """
    kw = dict(collision_grid=scene.grid, k_att=K_ATT, k_rep=K_REP, rho0=RHO0, step=STEP,
              max_steps=max_steps, repulsion=repulsion)
    res = apf(grid, scene.start, scene.goal, **kw)  # loads the compiled core, builds the buckets
    times = []
    for _ in range(repeats):
        res = apf(grid, scene.start, scene.goal, **kw)
        times.append(res.time_ms)
    return {"steps": res.info["steps"], "outcome": res.outcome, "length_m": res.length,
            "goal_distance_m": res.info["goal_distance"], "times_ms": times}


def prepare_hybridplan(grid: GridMap, repeats: int) -> dict:
    """Time the cold per-map preparation: boundary buckets and clearance field.

    Each repeat works on ``grid.replace()``, a new map object whose cache is
    empty, so nothing built before is reused.

    Returns
    -------
    dict
        ``boundary_ms`` and ``clearance_ms``, one per repeat.
    """
    boundary_points(grid.replace(), RHO0)
    clearance_field(grid.replace())
    boundary, clearance = [], []
    for _ in range(repeats):
        fresh = grid.replace()
        t0 = time.perf_counter()
        boundary_points(fresh, RHO0)
        t1 = time.perf_counter()
        clearance_field(fresh)
        t2 = time.perf_counter()
        boundary.append((t1 - t0) * 1e3)
        clearance.append((t2 - t1) * 1e3)
    return {"boundary_ms": boundary, "clearance_ms": clearance}


# ---------------------------------------------------------------------------
# python-motion-planning
# ---------------------------------------------------------------------------
def import_pmp() -> dict:
    """Import the parts of python-motion-planning 2.1 the benchmark uses.

    Returns
    -------
    dict
        The classes by name, the package version and the import time (s).

    Raises
    ------
    ImportError
        If the package, or one of its modules, is missing.
    """
    t0 = time.perf_counter()
    from importlib.metadata import version

    from python_motion_planning.common.env import TYPES
    from python_motion_planning.common.env.map.grid import Grid
    from python_motion_planning.common.env.robot import CircularRobot
    from python_motion_planning.common.env.world.toy_simulator import ToySimulator
    from python_motion_planning.controller.path_tracker.apf import APF

    return {"TYPES": TYPES, "Grid": Grid, "CircularRobot": CircularRobot, "ToySimulator": ToySimulator,
            "APF": APF, "version": version("python-motion-planning"),
            "import_s": time.perf_counter() - t0}


def build_pmp_grid(pmp: dict, grid: GridMap):
    """pmp's ``Grid`` for the occupancy of ``grid``, with its ESDF built.

    pmp indexes a 2-D grid by ``(x, y)`` cells (axis 0 along x), with cell
    ``i`` centred at ``bounds[0, 0] + (i + 0.5) * resolution``; hybridplan by
    ``[row, col]`` with row 0 at the bottom.  So pmp's type map is the
    transposed occupancy, and both place a cell at the same world square.
    """
    x0, x1, y0, y1 = grid.extent
    types = pmp["TYPES"]
    type_map = np.where(grid.occupancy.T, types.OBSTACLE, types.FREE).astype(np.int8)
    pgrid = pmp["Grid"](bounds=[[x0, x1], [y0, y1]], resolution=grid.resolution, type_map=type_map)
    _ = pgrid.esdf  # built lazily on first access
    return pgrid


def prepare_pmp(pmp: dict, grid: GridMap, repeats: int) -> dict:
    """Time the cold per-map preparation of pmp: ``Grid`` and ESDF.

    Returns
    -------
    dict
        ``grid_esdf_ms``, one per repeat.
    """
    build_pmp_grid(pmp, grid)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        build_pmp_grid(pmp, grid)
        times.append((time.perf_counter() - t0) * 1e3)
    return {"grid_esdf_ms": times}


def _segment_hits(occ: np.ndarray, res: float, origin, p0, p1) -> bool:
    """True if the segment p0-p1 enters an obstacle cell or leaves the map (sampled every res/4).

    The same rule as hybridplan's own collision check, so both libraries'
    runs end as "collided" for the same reason.
    """
    h, w = occ.shape
    n = max(math.ceil(math.hypot(p1[0] - p0[0], p1[1] - p0[1]) / (0.25 * res)), 1)
    for i in range(1, n + 1):
        t = i / n
        c = math.floor((p0[0] + t * (p1[0] - p0[0]) - origin[0]) / res)
        r = math.floor((p0[1] + t * (p1[1] - p0[1]) - origin[1]) / res)
        if r < 0 or r >= h or c < 0 or c >= w or occ[r, c]:
            return True
    return False


def run_pmp(pmp: dict, pgrid, scene, max_steps: int, profile: bool = False) -> dict:
    """Drive pmp's APF controller across the scene in pmp's own simulator, once.

    The set-up mirrors hybridplan's APF, a holonomic point that moves
    ``STEP`` metres per step along the resultant force:

    * robot: ``CircularRobot`` (omnidirectional) with the scene's radius,
      speed limit ``STEP / PMP_DT`` and unbounded accelerations and turn
      rate, so every step reaches the controller's desired velocity at once
      and moves ``min(|F|, STEP / PMP_DT) * PMP_DT`` metres along ``F``;
    * simulator: ``ToySimulator`` with no friction, noise, robot or boundary
      collisions (pmp would push the robot out of obstacles; here, as in
      hybridplan, entering a real obstacle cell ends the run instead);
    * controller: ``APF`` on the path ``[start, goal]`` with a lookahead
      longer than the map's diagonal, so the lookahead target is always the
      goal and the attraction is ``attr_weight * (goal - x)``, hybridplan's
      ``F_att``; ``attr_weight = K_ATT``, ``rep_range = RHO0``,
      ``goal_dist_tol = GOAL_TOLERANCE``, and its ESDF comes from the
      dilated grid the robot senses;
    * repulsion gain: pmp's force is the gradient of ``U = 1/2 eta (1/d -
      1/d0)^2``, of magnitude ``eta (1/d - 1/d0) / d^2``, while paper 000
      (and hybridplan) takes ``1/2 k_rep (1/rho - 1/rho0)^2`` itself as the
      force.  Both derive from the same potential with the same gain, so
      ``rep_weight = K_REP``.  pmp's ``d`` is the ESDF (centre-to-centre
      distance to the nearest obstacle cell) at the robot's cell; its
      direction is the ESDF gradient over a 3 x 3 window.

    Parameters
    ----------
    pmp : dict
        From :func:`import_pmp`.
    pgrid : python_motion_planning Grid
        From :func:`build_pmp_grid` on the dilated grid.
    scene : hybridplan.Scene
        Start, goal and the real obstacles.
    max_steps : int
        Step limit.
    profile : bool
        Also time ``get_action`` and ``env.step`` one by one.

    Returns
    -------
    dict
        ``steps``, ``outcome`` ("reached", "collided" or "max_steps"),
        ``time_ms``, ``length_m``, ``goal_distance_m``; with ``profile`` also
        ``get_action_ms`` and ``env_step_ms`` (sums over the run).
    """
    t_start = time.perf_counter()
    (sx, sy), (gx, gy) = scene.start_xy, scene.goal_xy
    heading = scene.start_heading or 0.0
    speed = STEP / PMP_DT
    x0, x1, y0, y1 = scene.grid.extent
    robot = pmp["CircularRobot"](dim=2, pose=np.array([sx, sy, heading]), radius=scene.robot_radius,
                                 max_lin_speed=speed, max_ang_speed=np.inf,
                                 action_min=np.full(3, -np.inf), action_max=np.full(3, np.inf))
    env = pmp["ToySimulator"](dim=2, dt=PMP_DT, obstacle_grid=pgrid, friction=0.0, restitution=0.0,
                              noise=0.0, max_episode_steps=max_steps, robot_collisions=False,
                              boundary_collisions=False)
    env.add_robot(0, robot)
    obs_space, act_space = env.build_robot_spaces(robot)
    controller = pmp["APF"](observation_space=obs_space, action_space=act_space, dt=PMP_DT,
                            path=[(sx, sy), (gx, gy)], max_lin_speed=speed, max_ang_speed=np.inf,
                            goal_dist_tol=GOAL_TOLERANCE, robot_model=robot, obstacle_grid=pgrid,
                            attr_weight=K_ATT, rep_weight=PMP_REP_WEIGHT, rep_range=RHO0,
                            lookahead_distance=2.0 * math.hypot(x1 - x0, y1 - y0))
    obs, _ = env.reset()
    occ, res, origin = scene.grid.occupancy, scene.grid.resolution, scene.grid.origin
    prev = (sx, sy)
    length = 0.0
    steps = 0
    outcome = "max_steps"
    t_action = t_env = 0.0
    while True:
        if math.hypot(gx - prev[0], gy - prev[1]) <= GOAL_TOLERANCE:
            outcome = "reached"
            break
        if steps >= max_steps:
            break
        if profile:
            t0 = time.perf_counter()
            action, _ = controller.get_action(obs[0])
            t1 = time.perf_counter()
            obs, *_ = env.step({0: action})
            t2 = time.perf_counter()
            t_action += t1 - t0
            t_env += t2 - t1
        else:
            action, _ = controller.get_action(obs[0])
            obs, *_ = env.step({0: action})
        steps += 1
        pos = (float(robot.pos[0]), float(robot.pos[1]))
        if _segment_hits(occ, res, origin, prev, pos):
            outcome = "collided"
            break
        length += math.hypot(pos[0] - prev[0], pos[1] - prev[1])
        prev = pos
    out = {"steps": steps, "outcome": outcome, "time_ms": (time.perf_counter() - t_start) * 1e3,
           "length_m": length, "goal_distance_m": math.hypot(gx - prev[0], gy - prev[1])}
    if profile:
        out.update(get_action_ms=t_action * 1e3, env_step_ms=t_env * 1e3)
    return out


def bench_pmp(pmp: dict, grid: GridMap, scene, repeats: int, max_steps: int) -> dict:
    """Warm pmp up, then time ``repeats`` runs and one profiled run.

    Returns
    -------
    dict
        The last run's fields (see :func:`run_pmp`), ``times_ms`` per repeat,
        ``first_run_ms`` (the warm-up, including any numba compilation) and
        ``profile`` (one more run with ``get_action`` and ``env.step`` timed
        apart).
    """
    pgrid = build_pmp_grid(pmp, grid)
    first = run_pmp(pmp, pgrid, scene, max_steps)
    times = []
    for _ in range(repeats):
        run = run_pmp(pmp, pgrid, scene, max_steps)
        times.append(run["time_ms"])
    prof = run_pmp(pmp, pgrid, scene, max_steps, profile=True)
    return {**run, "times_ms": times, "first_run_ms": first["time_ms"],
            "profile": {k: prof[k] for k in ("time_ms", "get_action_ms", "env_step_ms")}}


# ---------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------
def summarise(name: str, run: dict, prep_ms: float) -> dict:
    """One table row: medians and steps per second of a benchmark result."""
    med = statistics.median(run["times_ms"])
    return {"row": name, "steps": run["steps"], "outcome": run["outcome"], "median_ms": med,
            "steps_per_s": run["steps"] / (med / 1e3) if med > 0 else math.inf, "prep_ms": prep_ms,
            "length_m": run["length_m"], "goal_distance_m": run["goal_distance_m"]}


def print_table(title: str, rows: list[dict]) -> None:
    """Print the rows with their steps/s ratio to the first row."""
    print(f"\n{title}")
    head = ("row", "steps", "outcome", "median ms", "steps/s", "prep ms", "x steps/s")
    print(f"{head[0]:<26}{head[1]:>7}{head[2]:>11}{head[3]:>12}{head[4]:>13}{head[5]:>10}{head[6]:>11}")
    for r in rows:
        print(f"{r['row']:<26}{r['steps']:>7}{r['outcome']:>11}{r['median_ms']:>12.3f}"
              f"{r['steps_per_s']:>13,.0f}{r['prep_ms']:>10.3f}{r['ratio']:>11.4f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20, help="timed runs per row (default 20)")
    ap.add_argument("--max-steps", type=int, default=2000, help="step limit of a run (default 2000)")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    if args.repeats < 1 or args.max_steps < 1:
        ap.error("--repeats and --max-steps must be at least 1")

    scene = load_scene(data_path(SCENE_FILE))
    grid = scene.planning_grid()
    hp_prep = prepare_hybridplan(grid, args.repeats)
    hp_prep_ms = statistics.median(np.add(hp_prep["boundary_ms"], hp_prep["clearance_ms"]))
    rows = [summarise(f"hybridplan {label}", run_hybridplan(scene, grid, rep, args.repeats, args.max_steps),
                      hp_prep_ms)
            for label, rep in (("boundary-sum", "boundary"), ("nearest", "nearest"))]

    pmp_info = None
    try:
        pmp = import_pmp()
    except ImportError as exc:
        print(f"pmp APF: unavailable ({exc}); pip install python-motion-planning==2.1", file=sys.stderr)
    else:
        pmp_prep = prepare_pmp(pmp, grid, args.repeats)
        pmp_run = bench_pmp(pmp, grid, scene, args.repeats, args.max_steps)
        rows.append(summarise("pmp APF", pmp_run, statistics.median(pmp_prep["grid_esdf_ms"])))
        pmp_info = {"version": pmp["version"], "import_s": pmp["import_s"],
                    "first_run_ms": pmp_run["first_run_ms"], "profile": pmp_run["profile"],
                    "prep_grid_esdf_ms": pmp_prep["grid_esdf_ms"], "times_ms": pmp_run["times_ms"]}

    base = rows[0]["steps_per_s"]
    for r in rows:
        r["ratio"] = r["steps_per_s"] / base
    print_table(f"APF on {scene.name} ({grid.width}x{grid.height} cells at {grid.resolution:g} m), "
                f"start {scene.start_xy}, goal {scene.goal_xy}; median of {args.repeats} runs", rows)

    notes = [
        f"common: k_att={K_ATT:g}, k_rep={K_REP:g}, rho0={RHO0:g} m, step {STEP:g} m, goal within "
        f"{GOAL_TOLERANCE:g} m, at most {args.max_steps} steps; the robot senses the grid dilated by "
        f"{scene.dilation:g} m and a step into a real obstacle cell ends the run ('collided').",
        "median ms: one whole run, start to outcome; steps/s = steps / median ms; x steps/s = a row's "
        "steps/s over hybridplan boundary-sum's (above 1: more steps per second).",
        "hybridplan boundary-sum: apf(repulsion='boundary'), compiled loop; the repulsion sums every "
        "obstacle boundary square within rho0 (eq. 4) via a bucket grid; time = PlanResult.time_ms.",
        "hybridplan nearest: the same with repulsion='nearest' (only the nearest square repels).",
        f"hybridplan prep ms: cold boundary buckets + clearance field of the dilated grid on a fresh map "
        f"(median {statistics.median(hp_prep['boundary_ms']):.3f} + "
        f"{statistics.median(hp_prep['clearance_ms']):.3f} ms); apf itself reads only the buckets.",
    ]
    if pmp_info is not None:
        prof = pmp_info["profile"]
        rest = prof["time_ms"] - prof["get_action_ms"] - prof["env_step_ms"]
        notes += [
            f"pmp APF (python-motion-planning {pmp_info['version']}): the full APF controller "
            f"(get_action) driving pmp's CircularRobot in pmp's ToySimulator (env.step), dt={PMP_DT:g} s, "
            f"speed limit {STEP / PMP_DT:g} m/s, unbounded acceleration, no friction/noise/contact "
            f"resolution; path [start, goal] with a lookahead past the goal, so it attracts to the goal; "
            f"attr_weight={K_ATT:g}, rep_weight={PMP_REP_WEIGHT:g}, rep_range={RHO0:g}; its repulsion is "
            f"the nearest obstacle only, from the ESDF of the dilated grid at the robot's cell.",
            f"pmp run time includes building its robot/simulator/controller and this script's segment "
            f"collision check; in one profiled run of {prof['time_ms']:.1f} ms: get_action "
            f"{prof['get_action_ms']:.1f} ms, env.step {prof['env_step_ms']:.1f} ms, rest {rest:.1f} ms.",
            f"pmp prep ms: Grid from the dilated occupancy (transposed: pmp indexes cells (x, y)) + its "
            f"ESDF. Import took {pmp_info['import_s']:.2f} s and the untimed warm-up run "
            f"{pmp_info['first_run_ms']:.1f} ms.",
        ]
    print("\nNotes")
    for n in notes:
        print(f"  - {n}")

    if args.json:
        out = {"scene": scene.name, "repeats": args.repeats, "max_steps": args.max_steps,
               "params": {"k_att": K_ATT, "k_rep": K_REP, "rho0": RHO0, "step": STEP,
                          "goal_tolerance": GOAL_TOLERANCE, "pmp_dt": PMP_DT, "pmp_rep_weight": PMP_REP_WEIGHT},
               "rows": rows, "hybridplan_prep": hp_prep, "pmp": pmp_info, "notes": notes,
               "versions": {"python": platform.python_version(), "numpy": np.__version__,
                            "hybridplan": hybridplan.__version__}}
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
