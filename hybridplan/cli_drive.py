"""``hybridplan drive``: the closed loop on a scene (:func:`hybridplan.driving.closed_loop.drive`).

Plans with a car planner, drives the plan with a controller, replans where the car is when an appearing obstacle
comes into sensor range or the car strays, and reports each plan, the time spent planning and the drive; exit 0
when the car reached the goal, 1 when the run ended otherwise (collided, no path, gave up, timeout).
"""

from __future__ import annotations

from .exceptions import HybridPlanError, ParameterError
from .text import shown, strict_json

__all__ = ["drive_command"]


def drive_command(args) -> int:
    from .cli_args import gain_items, parse_param_items
    from .cli_plot import plot_target, refuse_inputs
    from .driving.closed_loop import drive
    from .planners import check_suggested, get_spec
    from .world.catalog import resolve_scene
    from .world.scene import load_scene, scene_inputs

    gif = plot_target(args.gif, args.overwrite, flag="--gif", suffixes=(".gif",)) if args.gif is not None else None
    if args.overwrite and args.gif is None:
        raise HybridPlanError("--overwrite: applies to --gif only")
    gains = gain_items(args.track_gain)
    scene = load_scene(resolve_scene(args.scene))
    if gif is not None:
        refuse_inputs(gif, scene_inputs(scene.source), flag="--gif")
    params = parse_param_items(args.param)
    try:  # the scene file's suggestions are checked as the file's, then the command line's over them
        check_suggested(scene)
    except ParameterError as e:
        raise HybridPlanError(f"{args.scene}: {e}") from None
    try:
        get_spec(args.planner).bind({**scene.suggested_params(args.planner), **params})
    except ParameterError as e:
        raise HybridPlanError(f"--param: {e}") from None
    try:
        run = drive(scene, planner=args.planner, controller=args.controller, speed=args.speed,
                    sensor_range=args.sensor_range, max_deviation=args.max_deviation, max_replans=args.max_replans,
                    max_time=args.max_time, planner_params=params, gains=gains)
    except ParameterError as e:
        raise HybridPlanError(f"drive: {e}") from None
    if gif is not None:
        from .viz.animation import animate_drive

        animate_drive(scene, run, gif)
    if args.json:
        d = {k: run[k] for k in ("outcome", "reached", "collided", "time_s", "planning_ms", "replans", "sensed",
                                 "first_collision", "driven_m", "min_footprint_clearance")}
        d.update(scene=scene.name, planner=args.planner, controller=args.controller,
                 vehicle=scene.vehicle.to_dict(),
                 trajectory_columns=["time", "x", "y", "heading", "velocity"],
                 trajectory=[[round(float(v), 6) for v in (t, *p, s)] for t, p, s in
                             zip(run["time"], run["trajectory"], run["velocity"])])
        print(strict_json(d))
    else:
        print(f"{shown(scene.name)}: drive {run['outcome']} in {run['time_s']:.1f} s, {run['driven_m']:.1f} m "
              f"driven, {len(run['replans'])} plan(s) in {run['planning_ms']:.0f} ms, footprint clearance "
              f"{run['min_footprint_clearance']:.3f} m at least")
        for r in run["replans"]:
            pose = ", ".join(f"{v:.2f}" for v in r["pose"])
            length = f"{r['length']:.1f} m" if r["length"] is not None else "-"
            print(f"  t {r['time_s']:6.1f} s  {r['reason']:<9} from ({pose}): {r['outcome']}, {length}, "
                  f"{r['planning_ms']:.1f} ms")
    return 0 if run["reached"] else 1
