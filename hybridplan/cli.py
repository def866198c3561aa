"""The ``hybridplan`` command: ``scen``, ``plan``, ``sweep`` and ``reproduce``.

Exit status: 0 success; 1 a planner did not reach the goal, a tracked run did not, a smoothed curve
collides with the dilated map, ``scen`` found a length off the optimum, or every run of a sweep failed
(any run with ``--strict``); 2 bad input: one line ``hybridplan: error: <file or flag>: <what>`` on stderr,
never a traceback; 130 interrupted.
"""

from __future__ import annotations

import errno
import math
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from .checks import number
from .cli_args import (build_parser, cell_limit, flag_name, gain_items, os_message, parse_param_items, scalar,
                       show_warning, spec_flags)
from .cli_drive import drive_command
from .exceptions import HybridPlanError, InvalidEndpointError, MapError, ParameterError
from .text import MAX_MESSAGE, shown, strict_json
from .world.catalog import resolve_scene

__all__ = ["main"]


def _scen(args) -> int:
    from .world.formats import read_movingai_map, read_movingai_scen
    from .planners.grid_batch import astar_many
    from .planners.grid_search import astar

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
    chosen = rows[:: args.every]
    for s in chosen:  # every row checked against the map before any is solved
        if (s.width, s.height) != (grid.width, grid.height):
            raise MapError(f"{scen_path}:{s.line}: row names a {s.width}x{s.height} map, {map_path} is "
                           f"{grid.width}x{grid.height}")
        try:
            grid.check_free(s.start, "start")
            grid.check_free(s.goal, "goal")
        except InvalidEndpointError as e:  # the row's start or goal on a blocked cell of the map
            raise MapError(f"{scen_path}:{s.line}: {e} of {map_path}") from None
    if args.batch:  # one compiled call for all rows: one time for the batch, none a row
        t0 = time.perf_counter()
        res = astar_many(grid, [s.start for s in chosen], [s.goal for s in chosen], method=args.method)
        batch_ms = (time.perf_counter() - t0) * 1e3
        answers = [(bool(ok), float(length), int(n), None)
                   for ok, length, n in zip(res.reached, res.lengths, res.expanded)]
    else:
        answers = []
        for s in chosen:
            t0 = time.perf_counter()
            r = astar(grid, s.start, s.goal, method=args.method)
            answers.append((r.reached, r.length, r.expanded, (time.perf_counter() - t0) * 1e3))
    out = []
    for s, (reached, length, expanded, ms) in zip(chosen, answers):
        length = length if reached else math.inf
        err = abs(length - s.optimal)
        row = {"start": list(s.start_xy), "goal": list(s.goal_xy), "optimal": s.optimal,
               "length": round(length, 6) if reached else None, "expanded": expanded,
               "rel_error": err / s.optimal if s.optimal else err, "ok": bool(err <= s.tolerance())}
        if ms is not None:
            row["time_ms"] = round(ms, 4)
        out.append(row)
    worst = max(r["rel_error"] for r in out)
    bad = sum(not r["ok"] for r in out)
    if args.batch:
        timing = {"batch_ms": round(batch_ms, 3), "mean_ms": round(batch_ms / len(out), 4)}
        said = f"{batch_ms / len(out):.4f} ms per query on average, in one batch call"
    else:
        timing = {"median_ms": round(float(np.median([r["time_ms"] for r in out])), 4)}
        said = f"median {timing['median_ms']:.3f} ms per query"
    if args.json:
        print(strict_json({"scen": shown(scen_path), "map": shown(map_path), "method": args.method,
                           "solved": len(out), "failures": bad, "max_rel_error": worst, **timing, "rows": out}))
    else:
        print(f"{shown(scen_path.name)}: {len(out)} rows solved on {shown(map_path.name)}; "
              f"largest relative error {worst:.3g}; {said}; "
              f"{bad} beyond the file's precision")
    return 1 if bad else 0


def _planner_params(args) -> dict:
    """The chosen planner's parameters from its flags and ``--param``, each checked against its spec.

    A flag the planner does not take is an error naming the planner's parameters; so is a bad value,
    under the flag it came from.
    """
    from .exceptions import ParameterError
    from .planners import get_spec

    spec = get_spec(args.planner)
    given, where = {}, {}
    for name in spec_flags():
        if not hasattr(args, "param_" + name):  # not given (a given null is None, and is the planner's to check)
            continue
        value = getattr(args, "param_" + name)
        if name not in spec.param_names:
            raise HybridPlanError(f"{flag_name(name)}: does not apply to planner {spec.name!r} "
                                  f"(its parameters: {', '.join(spec.param_names) or 'none'})")
        given[name], where[name] = value, flag_name(name)
    for name, value in parse_param_items(args.param).items():
        if name in given:
            raise HybridPlanError(f"--param {name}: also given as {flag_name(name)}")
        given[name], where[name] = value, f"--param {name}"
    for name, value in given.items():
        try:
            spec.bind({name: value})
        except ParameterError as e:
            raise HybridPlanError(f"{where[name]}: {e}") from None
    return given


def _plan(args) -> int:
    from .cli_plot import plot_target, refuse_inputs, write_figure
    from .planners import plan
    from .world.scene import load_scene, scene_inputs

    from .planners import check_suggested

    plot = plot_target(args.plot, args.overwrite) if args.plot is not None else None  # --plot '' is no name
    if args.degree is not None and args.smooth not in ("poly", "bspline"):
        raise HybridPlanError("--degree: applies to --smooth poly (the degree) and bspline (the order) only")
    for flag, given in (("--track-gain", args.track_gain), ("--track-speed", args.track_speed)):
        if given is not None and not args.track:
            raise HybridPlanError(f"{flag}: applies to --track only (no path is followed without it)")
    if args.overwrite and args.plot is None:
        raise HybridPlanError("--overwrite: applies to --plot only")
    gains = gain_items(args.track_gain)
    track_speed = 1.0 if args.track_speed is None else args.track_speed
    scene = load_scene(resolve_scene(args.scene))
    if plot is not None:  # the scene file, its map file, a map_server image
        refuse_inputs(plot, scene_inputs(scene.source))
    params = _planner_params(args)
    try:  # the scene file's suggestions are checked as the file's, before anything runs
        check_suggested(scene)
    except ParameterError as e:
        raise HybridPlanError(f"{args.scene}: {e}") from None
    try:
        res = plan(scene, args.planner, dilation=args.dilation, **params)
    except InvalidEndpointError as e:
        raise InvalidEndpointError(f"{args.scene}: {e}") from None
    except ParameterError as e:  # a value the planner refuses on this map: under its flag
        text = str(e)
        name = next((n for n in params if text.startswith((n + " ", repr(n)))), None)
        if name is None:
            raise
        raise ParameterError(f"{flag_name(name)}: {text}") from None
    smoothed = None
    if args.smooth:
        from .smoothing import smooth

        if not res.reached:
            raise HybridPlanError(f"--smooth: nothing to smooth: the planner's outcome is {res.outcome!r}")
        sp = {}
        if args.degree is not None:
            sp = {"degree": args.degree} if args.smooth == "poly" else {"order": args.degree}
        try:
            smoothed = smooth(res.points, args.smooth, collision_grid=scene.planning_grid(args.dilation),
                              clearance_fn=scene.clearance, **sp)
        except ParameterError as e:
            raise HybridPlanError(f"{'--degree' if sp else '--smooth'}: {e}") from None
    tracked = None
    if args.track:
        from .driving import track
        from .world.collision import CollisionModel

        if not res.reached:
            raise HybridPlanError(f"--track: nothing to follow: the planner's outcome is {res.outcome!r}")
        try:  # a planner's result brings its directions (reverse pieces) and headings
            tracked = track(smoothed if smoothed is not None else res, scene.vehicle,
                            controller=args.track, speed=track_speed, clearance_fn=scene.clearance,
                            collision=CollisionModel.of_scene(scene), start_heading=scene.start_heading, **gains)
        except ParameterError as e:  # name the flag the bad value came from
            text = str(e)
            where = "--track-speed" if text.startswith("speed") else "--track-gain" if any(
                text.startswith((k, repr(k))) for k in gains) else "--track"
            raise HybridPlanError(f"{where}: {e}") from None
    if plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .viz.plotting import plot_path, plot_scene

        fig, ax = plt.subplots(figsize=(9, 5))
        plot_scene(scene, ax, dilation=args.dilation)
        plot_path(res, ax, label=f"{args.planner} ({res.outcome})", color="#d7301f")
        if smoothed is not None:
            plot_path(smoothed.curve, ax, label=f"{args.smooth}", color="#313695", ls="--")
        if tracked is not None:
            plot_path(tracked["trajectory"][:, :2], ax, label=f"driven ({args.track})", color="#1a9850")
        ax.legend(loc="best", fontsize=8)
        try:
            write_figure(fig, plot, args.overwrite)
        finally:
            plt.close(fig)
    if args.json:
        d = res.to_dict()
        d.pop("cells", None)
        if not res.reached:  # a path's length only when it reached the goal (a stalled APF drove some metres)
            d["length"], d["driven_length"] = None, d["length"]
        d["vehicle"] = scene.vehicle.to_dict()
        d["feasibility"] = res.feasibility
        if scene.moving:  # body edge to disc edge; null for a planner that keeps no clock (it ignores them)
            d["min_moving_clearance"] = res.info.get("min_moving_clearance")
        if tracked is not None:
            d["tracking"] = {k: tracked[k] for k in ("controller", "outcome", "reached", "collided", "blocked",
                                                     "max_lateral_error", "mean_lateral_error", "time_s",
                                                     "cusps", "cusps_passed", "cusp_stops", "reverse_m", "min_speed",
                                                     "mean_speed", "min_footprint_clearance", "stopped_at",
                                                     "first_collision", "blocked_at", "gains")}
            d["tracking"]["pieces"] = [{k: v for k, v in p.items()} for p in tracked["pieces"]]
            d["tracking"]["trajectory_columns"] = ["x", "y", "heading", "velocity", "direction"]
            d["tracking"]["trajectory"] = [[round(float(v), 6) for v in row] for row in tracked["states"]]
        if smoothed is not None:
            d["smoothing"] = {"method": smoothed.method, **smoothed.params, **smoothed.report,
                              "feasibility": _curve_feasibility(smoothed, scene),
                              "curve": [[round(float(x), 6), round(float(y), 6)] for x, y in smoothed.curve]}
        print(strict_json(d))
    else:
        m = res.metrics
        length = f"length {res.length:.3f} m" if res.reached else \
            f"no length (drove {res.length:.3f} m)" if len(res.points) else "no length"
        print(f"{shown(scene.name)}: {res.planner} {shown(res.outcome)}; {length}, "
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
        clear = tracked["min_footprint_clearance"]
        print(f"  {args.track}: {tracked['outcome']} in {tracked['time_s']:.2f} s, off the path by "
              f"{tracked['max_lateral_error']:.3f} m at most ({tracked['mean_lateral_error']:.3f} m on average); "
              f"{tracked['cusps_passed']} of {tracked['cusps']} cusps, {tracked['reverse_m']:.2f} m in reverse, "
              f"speed {tracked['min_speed']:.2f}-{track_speed:g} m/s"
              + (f", footprint clearance {clear:.3f} m at least" if clear is not None else ""))
    if smoothed is not None and smoothed.report["collides"]:
        return 1
    if tracked is not None and not tracked["reached"]:
        return 1
    return 0 if res.reached else 1


def _curve_feasibility(smoothed, scene) -> dict:
    """The drivability of a smoothed curve under the scene's vehicle (exact on the fitted curve)."""
    from .driving import feasibility
    from .world.collision import CollisionModel

    return feasibility(smoothed.fitted if smoothed.fitted is not None else smoothed.curve, scene.vehicle,
                       kind="samples", clearance_fn=scene.clearance,
                       collision=CollisionModel.of_scene(scene))


def _sweep(args) -> int:
    from .analysis.sweeps import notebook_sweep, sweep

    params = {}
    for name, *values in args.p or []:
        if not values:
            raise HybridPlanError(f"-p {name}: needs at least one value")
        if name in params:
            raise HybridPlanError(f"-p {name}: given twice")
        params[name] = [scalar(v, f"-p {name}") for v in values]
    if args.workers is not None and args.scheduler:
        raise HybridPlanError("--workers: give --workers or --scheduler, not both")
    if args.scheduler is not None:
        from .analysis.backends import check_scheduler

        try:
            check_scheduler(args.scheduler)
        except ParameterError as e:
            raise HybridPlanError(f"--scheduler: {e}") from None
    if args.out is not None and args.out == "":
        raise HybridPlanError("--out: an empty name is no folder")
    if args.out and Path(args.out).exists() and not Path(args.out).is_dir():
        raise HybridPlanError(f"--out: {shown(args.out)} exists and is not a folder")
    common = {"workers": args.workers, "scheduler": args.scheduler, "table": args.format,
              "progress": not args.no_progress}
    if args.notebook:
        if args.planner or args.scenes or args.random is not None:
            raise HybridPlanError("a notebook sweep takes no --planner, --scenes or --random")
        from .analysis.sweeps import RESERVED_PARAMS

        for name in RESERVED_PARAMS:
            if name in params:
                raise HybridPlanError(f"-p {name}: the sweep gives each run its own {name}; it cannot be swept")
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
        _check_swept(args.planner, params)
        scenes = [str(resolve_scene(f)) for f in args.scenes] if args.scenes else args.scenes
        df = sweep(args.planner, scenes, params, random=args.random, seed=args.seed,
                   scene_options=options or None, out=args.out, **common)
        failed = int((df["outcome"] == "error").sum())
    where = f"; table {shown(Path(args.out) / ('results.' + args.format))}" if args.out else ""
    print(f"{len(df)} runs ({df.attrs['computed']} computed, {len(df) - df.attrs['computed']} already done), "
          f"{failed} failed{where}")
    if not args.out:
        print("\n".join(shown(line) for line in df.to_string(index=False).splitlines()))
    if failed and (failed == len(df) or args.strict):
        print(f"hybridplan: {failed} of {len(df)} runs failed; the table's error column says why", file=sys.stderr)
        return 1
    return 0


def _check_swept(planner: str, params: dict) -> None:
    """Each ``-p`` value checked against the planner's spec (``dilation`` as a radius), naming its ``-p``."""
    from .planners import get_spec

    spec = get_spec(planner)
    for name, values in params.items():
        for v in values:
            try:
                if name == "dilation":
                    number(v, "dilation", low=0, unit=" of metres")
                elif not (name == "seed" and spec.seeded) or v is not None:
                    spec.bind({name: v})
            except ParameterError as e:
                raise HybridPlanError(f"-p {name}: {e}") from None


def _reproduce(args) -> int:
    from .repro.reproduce import reproduce

    for nb in args.notebooks:  # before any notebook runs (a missing one ended the pass after the others had run)
        p = Path(nb)
        if not p.is_file() or p.suffix != ".ipynb":
            raise HybridPlanError(f"{shown(nb)}: " + ("not a notebook file (.ipynb)" if p.exists() else
                                                     "no such notebook"))
        _check_notebook(p)
    for flag, folder in (("--figures", args.figures), ("--output-dir", args.output_dir)):
        if folder is not None and Path(folder).exists() and not Path(folder).is_dir():
            raise HybridPlanError(f"{flag}: {shown(folder)} exists and is not a folder")

    if args.confirm is not None:
        from .repro.confirm import confirm

        if args.output_dir:
            raise HybridPlanError("--output-dir: a confirmatory pass writes its notebooks to a temporary folder")
        done = confirm(args.confirm, notebooks=args.notebooks or None, figures_dir=args.figures, jobs=args.jobs)
        for r in done["runs"]:
            same = "confirmed" if r["verdict"] == r["committed_verdict"] else f"changed to {r['verdict']}"
            print(f"{r['target']} ({r['notebook']}): {same} with seed {r['seed']}")
        print(f"wrote {shown(done['report'])}")
        return 0
    out = reproduce(notebooks=args.notebooks or None, figures_dir=args.figures,
                    output_dir=args.output_dir, jobs=args.jobs)
    print(f"wrote {shown(out)}")
    return 0


def _check_notebook(path: Path) -> None:
    """A :class:`HybridPlanError` unless ``path`` holds a valid notebook (nbformat 4), said before any runs."""
    from .optional import require

    nbformat = require("nbformat", "notebooks", "hybridplan reproduce")
    try:
        nbformat.validate(nbformat.read(path, as_version=4))
    except Exception as e:  # nbformat's errors for text that is not JSON or not a notebook
        first = (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise HybridPlanError(f"{shown(path)}: not a valid notebook ({shown(first, 120)})") from None


def _explore(args) -> int:
    from .viz.launch import launch

    return launch(args.scene, directory=args.dir, port=args.port, planner=args.planner)


def _scenes(args) -> int:
    import pandas as pd

    from .world.catalog import data_dir, scene_table

    rows = scene_table()
    if args.json:
        print(strict_json({"folder": str(data_dir()), "scenes": rows}, indent=1))
    else:
        print(pd.DataFrame(rows).to_string(index=False, max_colwidth=70, justify="left",
                                           formatters={"description": "{:<70}".format}))
        print(f"in {data_dir()}; name one without a path: hybridplan plan {rows[0]['name']}")
    return 0


COMMANDS = {"scen": _scen, "plan": _plan, "drive": drive_command, "sweep": _sweep, "reproduce": _reproduce,
            "explore": _explore,
            "scenes": _scenes}


def _error(text: str) -> int:
    """The one error line (escaped: a file's name or a scene's text cannot drive the terminal), exit status 2."""
    print(f"hybridplan: error: {shown(' '.join(str(text).split()), MAX_MESSAGE)}", file=sys.stderr)
    return 2


def main(argv=None) -> int:
    """Run the command line; bad input is one line on stderr and exit status 2.

    The answer must reach standard output: with it closed, or a write or the final flush failing (a full disk,
    a closed pipe), the command says so and exits 2 instead of 0 with nothing written.
    """
    try:
        if sys.stdout is None:
            raise OSError(errno.EBADF, "closed; the answer could not be written", "stdout")
        out = sys.stdout
        sys.stdout = _Answer(out)
        try:
            with warnings.catch_warnings():
                warnings.showwarning = show_warning
                args = build_parser().parse_args(argv)
                with cell_limit(getattr(args, "max_cells", None)):
                    code = COMMANDS[args.command](args)
            sys.stdout.flush()
        finally:
            sys.stdout = out
        return code
    except HybridPlanError as e:
        return _error(str(e))
    except OSError as e:
        if e.filename == "stdout" or (e.filename is None and isinstance(e, BrokenPipeError)):
            _quiet_stdout()
        return _error(os_message(e))
    except MemoryError:  # an input within every limit that still needs more memory than there is
        return _error("out of memory: the input needs more memory than this machine has (lower --max-cells, or "
                      "shrink the map, the robot or the vehicle)")
    except KeyboardInterrupt:
        print("hybridplan: interrupted", file=sys.stderr)
        return 130


class _Answer:
    """Standard output whose failures say that they are standard output's (a full disk, a closed pipe)."""

    def __init__(self, stream):
        self._stream = stream

    def _do(self, name, *args):
        try:
            return getattr(self._stream, name)(*args)
        except (OSError, ValueError) as e:
            raise OSError(getattr(e, "errno", None) or errno.EIO, f"the answer could not be written "
                                                               f"({getattr(e, 'strerror', None) or e})",
                          "stdout") from None

    def write(self, text):
        return self._do("write", text)

    def flush(self):
        return self._do("flush")

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _quiet_stdout():
    """Point standard output at /dev/null, so the interpreter's own flush at exit cannot fail a second time."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
