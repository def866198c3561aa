"""The ``hybridplan`` command: ``scen``, ``plan``, ``sweep`` and ``reproduce``.

Exit status: 0 success; 1 a planner did not reach the goal, a tracked run did not, a smoothed curve
collides with the dilated map, or ``scen`` found a length off the optimum;
2 bad input (the message names the problem).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from .exceptions import HybridPlanError, MapError

__all__ = ["main"]


def _scen(args) -> int:
    from .world.formats import read_movingai_map, read_movingai_scen
    from .planners.grid_search import astar, jps

    scen_path = Path(args.file)
    rows = read_movingai_scen(scen_path)
    if not rows:
        raise MapError(f"{scen_path}: no scenario rows")
    if args.map:
        map_path = Path(args.map)
    else:
        beside = scen_path.with_suffix("") if scen_path.suffix == ".scen" else None
        map_path = beside if beside and beside.exists() else scen_path.parent / Path(rows[0].map_name).name
    grid = read_movingai_map(map_path)
    if args.every < 1:
        raise HybridPlanError(f"--every must be a positive whole number, got {args.every}")
    out = []
    for s in rows[:: args.every]:
        if (s.width, s.height) != (grid.width, grid.height):
            raise MapError(f"{scen_path}: row names a {s.width}x{s.height} map, {map_path} is "
                           f"{grid.width}x{grid.height}")
        t0 = time.perf_counter()
        res = jps(grid, s.start, s.goal) if args.method == "jps" else astar(grid, s.start, s.goal)
        ms = (time.perf_counter() - t0) * 1e3
        length = res.length if res.reached else math.inf
        err = abs(length - s.optimal)
        out.append({"start": list(s.start_xy), "goal": list(s.goal_xy), "optimal": s.optimal,
                    "length": round(length, 6) if res.reached else None, "time_ms": round(ms, 4),
                    "expanded": res.expanded, "rel_error": err / s.optimal if s.optimal else err,
                    "ok": bool(err <= s.tolerance())})
    worst = max(r["rel_error"] for r in out)
    median = float(np.median([r["time_ms"] for r in out]))
    bad = sum(not r["ok"] for r in out)
    if args.json:
        print(json.dumps({"scen": str(scen_path), "map": str(map_path), "solved": len(out),
                          "failures": bad, "max_rel_error": worst, "median_ms": round(median, 4),
                          "rows": out}))
    else:
        print(f"{scen_path.name}: {len(out)} rows solved on {map_path.name}; "
              f"largest relative error {worst:.3g}; median {median:.3f} ms per query; "
              f"{bad} beyond the file's precision")
    return 1 if bad else 0


def _flag(name: str) -> str:
    return "--" + name.rstrip("_").replace("_", "-")


def _spec_flags() -> dict:
    """Every planner parameter as a command-line flag: name -> (the Param, the planners that take it)."""
    from .planners import PLANNERS

    flags = {}
    for spec in PLANNERS.values():
        for prm in spec.params:
            flags.setdefault(prm.name, (prm, []))[1].append(spec.name)
    return flags


def _planner_params(args) -> dict:
    """The chosen planner's parameters from its flags and ``--param``, each checked against its spec.

    A flag the planner does not take is an error naming the planner's parameters; so is a bad value,
    under the flag it came from.
    """
    from .exceptions import ParameterError
    from .planners import get_spec

    spec = get_spec(args.planner)
    given, where = {}, {}
    for name in _spec_flags():
        value = getattr(args, "param_" + name, None)
        if value is None:
            continue
        if name not in spec.param_names:
            raise HybridPlanError(f"{_flag(name)}: does not apply to planner {spec.name!r} "
                                  f"(its parameters: {', '.join(spec.param_names) or 'none'})")
        given[name], where[name] = value, _flag(name)
    for name, value in _parse_params(args.param).items():
        if name in given:
            raise HybridPlanError(f"--param {name}: also given as {_flag(name)}")
        given[name], where[name] = value, f"--param {name}"
    for name, value in given.items():
        try:
            spec.bind({name: value})
        except ParameterError as e:
            raise HybridPlanError(f"{where[name]}: {e}") from None
    return given


def _plan(args) -> int:
    from .planners import plan
    from .world.scene import load_scene

    scene = load_scene(args.scene)
    res = plan(scene, args.planner, dilation=args.dilation, **_planner_params(args))
    smoothed = None
    if args.smooth:
        from .smoothing import smooth

        if not res.reached:
            raise HybridPlanError(f"nothing to smooth: the planner's outcome is {res.outcome!r}")
        sp = {}
        if args.degree is not None:
            sp = {"degree": args.degree} if args.smooth == "poly" else {"order": args.degree}
        if args.smooth == "polyline" and sp:
            raise HybridPlanError("--degree does not apply to the polyline smoother")
        smoothed = smooth(res.points, args.smooth, collision_grid=scene.planning_grid(args.dilation),
                          clearance_fn=scene.clearance, **sp)
    tracked = None
    if args.track:
        from .driving import track

        if not res.reached:
            raise HybridPlanError(f"--track: nothing to follow: the planner's outcome is {res.outcome!r}")
        from .exceptions import ParameterError

        try:
            tracked = track(smoothed.curve if smoothed is not None else res.points, scene.vehicle,
                            controller=args.track, speed=args.track_speed, clearance_fn=scene.clearance,
                            collision_grid=scene.grid, start_heading=scene.start_heading)
        except ParameterError as e:  # name the flag the bad value came from
            where = "--track-speed" if str(e).startswith("speed") else "--track"
            raise HybridPlanError(f"{where}: {e}") from None
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .viz.plotting import plot_path, plot_scene, save_figure

        fig, ax = plt.subplots(figsize=(9, 5))
        plot_scene(scene, ax, dilation=args.dilation)
        plot_path(res, ax, label=f"{args.planner} ({res.outcome})", color="#d7301f")
        if smoothed is not None:
            plot_path(smoothed.curve, ax, label=f"{args.smooth}", color="#313695", ls="--")
        if tracked is not None:
            plot_path(tracked["trajectory"][:, :2], ax, label=f"driven ({args.track})", color="#1a9850")
        ax.legend(loc="best", fontsize=8)
        p = Path(args.plot)
        save_figure(fig, p.name, p.parent)
        plt.close(fig)
    if args.json:
        d = res.to_dict()
        d.pop("cells", None)
        d["vehicle"] = scene.vehicle.to_dict()
        d["feasibility"] = res.feasibility
        if tracked is not None:
            d["tracking"] = {k: tracked[k] for k in ("controller", "outcome", "reached", "collided",
                                                     "max_lateral_error", "mean_lateral_error", "time_s",
                                                     "first_collision")}
            d["tracking"]["trajectory"] = [[round(float(v), 6) for v in row] for row in tracked["trajectory"]]
        if smoothed is not None:
            d["smoothing"] = {"method": smoothed.method, **smoothed.params, **smoothed.report,
                              "feasibility": _curve_feasibility(smoothed, scene),
                              "curve": [[round(float(x), 6), round(float(y), 6)] for x, y in smoothed.curve]}
        print(json.dumps(_strict(d), allow_nan=False))
    else:
        m = res.metrics
        print(f"{scene.name}: {res.planner} {res.outcome}; length {res.length:.3f} m, "
              f"{m.expanded} {m.effort_unit}, {res.time_ms:.2f} ms, "
              f"min clearance {m.min_clearance:.3f} m, {m.turning_points} turning points")
        if smoothed is not None:
            r = smoothed.report
            print(f"  {smoothed.method}: length {r['length']:.3f} m, max curvature {r['max_curvature']:.3f} 1/m, "
                  f"{r['turning_points']} turning points, leaves the path by {r['max_deviation']:.3f} m, "
                  f"min clearance {r['min_clearance']:.3f} m, "
                  + (f"COLLIDES with the dilated map at {tuple(round(v, 3) for v in r['first_collision'])}"
                     if r["collides"] else "clear of the dilated map"))
    if tracked is not None and not args.json:
        print(f"  {args.track}: {tracked['outcome']} in {tracked['time_s']:.2f} s, off the path by "
              f"{tracked['max_lateral_error']:.3f} m at most ({tracked['mean_lateral_error']:.3f} m on average)")
    if smoothed is not None and smoothed.report["collides"]:
        return 1
    if tracked is not None and not tracked["reached"]:
        return 1
    return 0 if res.reached else 1


def _curve_feasibility(smoothed, scene) -> dict:
    """The drivability of a smoothed curve under the scene's vehicle (exact on the fitted curve)."""
    from .driving import feasibility

    return feasibility(smoothed.fitted if smoothed.fitted is not None else smoothed.curve, scene.vehicle,
                       kind="samples", clearance_fn=scene.clearance, collision_grid=scene.grid)


def _strict(obj):
    """Non-finite numbers (a polyline corner's infinite curvature) as ``null``: strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_strict(v) for v in obj]
    return obj


def _parse_params(items) -> dict:
    """``NAME=VALUE`` pairs; values are read as YAML scalars (numbers, true/false, null, text)."""
    import yaml

    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise HybridPlanError(f"--param {item}: give NAME=VALUE")
        try:
            out[name.strip()] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise HybridPlanError(f"--param {item}: the value is not a YAML scalar") from None
    return out


def _sweep(args) -> int:
    import yaml

    from .analysis.sweeps import notebook_sweep, sweep

    params = {}
    for name, *values in args.p or []:
        if not values:
            raise HybridPlanError(f"-p {name} needs at least one value")
        if name in params:
            raise HybridPlanError(f"-p {name} given twice")
        params[name] = [yaml.safe_load(v) for v in values]
    if args.workers is not None and args.scheduler:
        raise HybridPlanError("give --workers or --scheduler, not both")
    common = {"workers": args.workers, "scheduler": args.scheduler, "table": args.format,
              "progress": not args.no_progress}
    if args.notebook:
        if args.planner or args.scenes or args.random is not None:
            raise HybridPlanError("a notebook sweep takes no --planner, --scenes or --random")
        if not args.out:  # the executed notebooks need a home
            args.out = str(Path("sweeps") / Path(args.notebook).stem)
        df = notebook_sweep(args.notebook, params, args.out, **common)
        failed = int((df["status"] == "error").sum())
    else:
        if not args.planner:
            raise HybridPlanError("give a NOTEBOOK, or --planner with --scenes and/or --random")
        options = {}
        if args.size:
            options["size"] = args.size
        for key in ("density", "resolution", "robot_radius"):
            if getattr(args, key) is not None:
                options[key] = getattr(args, key)
        if options and args.random is None:
            raise HybridPlanError("--size, --density, --resolution and --robot-radius shape --random scenes")
        df = sweep(args.planner, args.scenes, params, random=args.random, seed=args.seed,
                   scene_options=options or None, out=args.out, **common)
        failed = int((df["outcome"] == "error").sum())
    where = f"; table {Path(args.out) / ('results.' + args.format)}" if args.out else ""
    print(f"{len(df)} runs ({df.attrs['computed']} computed, {len(df) - df.attrs['computed']} already done), "
          f"{failed} failed{where}")
    if not args.out:
        print(df.to_string(index=False))
    return 0


def _reproduce(args) -> int:
    from .repro.reproduce import reproduce

    out = reproduce(notebooks=args.notebooks or None, figures_dir=args.figures,
                    output_dir=args.output_dir)
    print(f"wrote {out}")
    return 0


def _yaml_value(text: str):
    """A flag's value read as a YAML scalar (numbers, true/false, null, text)."""
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        raise argparse.ArgumentTypeError(f"not a YAML scalar: {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    from .planners import planner_names

    p = argparse.ArgumentParser(prog="hybridplan", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("scen", help="solve a MovingAI .map.scen file and check the optimal lengths")
    s.add_argument("file", help="the .map.scen file")
    s.add_argument("--map", help="the .map file (default: beside the .scen file)")
    s.add_argument("--every", type=int, default=1, metavar="K", help="solve every K-th row")
    s.add_argument("--method", choices=("astar", "jps"), default="astar",
                   help="A* (default) or jump point search; both are exact")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_scen)

    s = sub.add_parser("plan", help="plan on a scene YAML file")
    s.add_argument("scene", help="the scene .yaml file")
    s.add_argument("--planner", default="astar", choices=planner_names(), metavar="PLANNER",
                   help="one of: " + ", ".join(planner_names()) + " (default astar)")
    s.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="a planner parameter, e.g. --param k_rep=50 (repeatable); overrides the scene's planner: key")
    g = s.add_argument_group("planner parameters", "each applies only to the planners named; another planner "
                                                    "refuses it")
    for name, (prm, users) in _spec_flags().items():
        kw = {"nargs": "?", "const": True} if prm.kind == "bool" else {}
        g.add_argument(_flag(name), dest="param_" + name, type=_yaml_value, metavar="V", default=None,
                       help=f"{prm.describe()} ({', '.join(users)})", **kw)
    s.add_argument("--dilation", type=float, help="dilation radius in metres (default: the scene's)")
    s.add_argument("--smooth", choices=("polyline", "bezier", "bspline", "poly"),
                   help="smooth the path and report what the curve does")
    s.add_argument("--degree", type=int, metavar="K", help="polynomial degree (poly) or B-spline order (bspline)")
    s.add_argument("--track", choices=("pure-pursuit", "stanley"),
                   help="follow the path (the smoothed curve with --smooth) with the scene's vehicle and report the run")
    s.add_argument("--track-speed", type=float, default=1.0, metavar="V", help="tracking speed, m/s (default 1)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--plot", metavar="FILE.png", help="save a figure of the scene and path")
    s.set_defaults(func=_plan)

    s = sub.add_parser("sweep", help="run a notebook (papermill) or a planner over a product of parameter values",
                       description="Sweep a notebook through papermill (NOTEBOOK), or a planner over scenes "
                                   "(--planner with --scenes and/or --random).  Resumable: run it again with "
                                   "the same --out and only the missing runs are computed.")
    s.add_argument("notebook", nargs="?", help="the notebook to sweep")
    s.add_argument("-p", nargs="+", action="append", metavar=("NAME", "VALUE"),
                   help="a parameter and its values (YAML scalars), repeatable: -p k_rep 50 100 -p rho0 5")
    s.add_argument("--planner", choices=planner_names(), metavar="PLANNER",
                   help="sweep this planner: " + ", ".join(planner_names()))
    s.add_argument("--scenes", nargs="+", metavar="FILE", help="scene .yaml files")
    s.add_argument("--random", type=int, metavar="N", help="add N random scenes of rectangles and circles")
    s.add_argument("--seed", type=int, default=0, help="seed of the random scenes (default 0)")
    s.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="random scenes' size in cells (100 50)")
    s.add_argument("--density", type=float, help="random scenes' obstacle fraction (0.15)")
    s.add_argument("--resolution", type=float, help="random scenes' metres per cell (1.0)")
    s.add_argument("--robot-radius", type=float, help="random scenes' robot radius (1.0)")
    s.add_argument("--out", metavar="DIR", help="folder for runs.jsonl, results.csv and executed notebooks "
                                                "(a notebook sweep's default: sweeps/<notebook name>)")
    s.add_argument("--format", choices=("csv", "parquet"), default="csv", help="results table format")
    s.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N processes")
    s.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(func=_sweep)

    s = sub.add_parser("reproduce", help="execute every notebook and write figures/REPRODUCTION.md")
    s.add_argument("notebooks", nargs="*", help="notebooks to run (default: all in notebooks/)")
    s.add_argument("--figures", help="figures folder (default: <repo>/figures)")
    s.add_argument("--output-dir", help="write executed notebooks here instead of in place")
    s.set_defaults(func=_reproduce)
    _add_explore(sub)
    return p


def _add_explore(sub) -> None:
    """``hybridplan explore SCENE.yaml``: JupyterLab on a notebook with the explorer (hybridplan.viz.launch)."""
    from .planners import planner_names

    s = sub.add_parser("explore", help="start JupyterLab on the interactive explorer of a scene and print its URL")
    s.add_argument("scene", help="the scene .yaml file")
    s.add_argument("--planner", choices=planner_names(), metavar="PLANNER", help="the planner shown first")
    s.add_argument("--dir", default=".", help="folder of the notebook explore-<scene>.ipynb, and JupyterLab's "
                                              "root (default: here)")
    s.add_argument("--port", type=int, help="local port (default: a free one)")

    def run(args):
        from .viz.launch import launch

        return launch(args.scene, directory=args.dir, port=args.port, planner=args.planner)
    s.set_defaults(func=run)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (HybridPlanError, FileNotFoundError) as e:
        print(f"hybridplan: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
