"""The closed loop: plan, drive, and plan again from where the car really is when the world or the car surprises.

:func:`drive` runs a car through a scene as a robot's navigation stack would:

1. **Plan** from the car's pose to the goal with a registered planner (Hybrid A* by default) on what the car
   knows: the scene's static obstacles and every appearing obstacle it has sensed.
2. **Track** the plan with a controller (Regulated Pure Pursuit by default) on the kinematic bicycle model
   (:func:`hybridplan.driving.tracking.track`), the footprint checked against the *real* world: the static
   obstacles and every appearing obstacle from its time on (``appearing_obstacles:`` in the scene file).
3. **Replan** from the car's actual pose when
   * an obstacle that has appeared comes within ``sensor_range`` of the car (``"sensed"``),
   * the car runs more than ``max_deviation`` off the plan (``"deviated"``),
   * the controller stops before an obstacle on its look-ahead arc (``"blocked"``), or ends off the goal
     (``"missed"``).
   A car moving when it replans first brakes to rest along its last arc (at ``max_decel``), unless the new plan
   starts driving the way it is already going.

The run ends ``"reached"``, ``"collided"`` (the footprint touched a real obstacle: one that appeared too close to
be avoided, or one the controller drove into), ``"no_path"`` (the planner found none from where the car is, or
a sensed obstacle took the goal),
``"plan_failed"`` (the planner returned a run that did not reach the goal: a potential field that stalled or
collided, a sampling planner out of iterations; its outcome is in the last replan), ``"gave_up"``
(``max_replans`` replans) or ``"timeout"`` (``max_time``).

The tracker is causal and deterministic, so driving a plan to its end and cutting the trajectory at the first
event is the same as stopping there: each plan is tracked once.

Examples
--------
>>> from hybridplan import data_path, load_scene
>>> from hybridplan.driving.closed_loop import drive
>>> run = drive(load_scene(data_path("parking-lot.yaml")))
>>> run["outcome"], len(run["replans"]), run["replans"][0]["reason"]
('reached', 1, 'start')
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import number, whole
from ..exceptions import InvalidEndpointError, ParameterError
from ..world.collision import CollisionModel, ShapesCollision
from ..world.scene import Scene
from ..world.shapes import shapes_distance
from ._tracking_kernel import bicycle_step
from .tracking import track

__all__ = ["drive", "REPLAN_REASONS", "OUTCOMES"]

#: Why a plan was made.
REPLAN_REASONS = ("start", "sensed", "deviated", "blocked", "missed")
#: How a closed-loop run ends.
OUTCOMES = ("reached", "collided", "no_path", "plan_failed", "gave_up", "timeout")


def _plan_from(scene: Scene, pose, planner: str, params: dict):
    from ..planners.problem import Problem
    from ..planners.registry import plan

    problem = Problem.from_scene(scene, start=tuple(pose), goal=scene.goal)
    return plan(problem, planner, **params), problem


def _brake(pose, v: float, kappa: float, decel: float, dt: float) -> np.ndarray:
    """The poses of a car braking from signed speed ``v`` to rest at curvature ``kappa`` (the last one at rest)."""
    x, y, th = (float(p) for p in pose)
    out = [(x, y, th)]
    speed = abs(v)
    sign = 1.0 if v >= 0 else -1.0
    while speed > 1e-9:
        step = min(speed, decel * dt)
        mean = speed - step / 2
        x, y, th = bicycle_step(x, y, th, kappa, sign * mean, dt)
        speed -= step
        out.append((x, y, th))
    return np.array(out)


def drive(scene: Scene, *, planner: str = "hybrid-astar", controller: str = "regulated-pure-pursuit",
          speed: float = 1.0, dt: float = 0.05, sensor_range: float = 8.0, max_deviation: float = 0.5,
          max_replans: int = 20, max_time: float | None = None, max_decel: float = 2.5,
          planner_params: dict | None = None, gains: dict | None = None) -> dict:
    """Plan, track and replan a car through ``scene`` until the goal or a stated failure (module notes).

    Parameters
    ----------
    scene : Scene
        Its vehicle, start, goal, static and appearing obstacles.
    planner : str
        A registered planner for the car (:data:`hybridplan.planners.PLANNERS`).
    controller : str
        A tracker controller (:data:`hybridplan.driving.tracking.CONTROLLERS`).
    speed, dt : float
        The cruise speed (m/s) and the simulation's step (s).
    sensor_range : float
        Metres from the rear axle within which an appeared obstacle is seen.
    max_deviation : float
        Metres off the plan that trigger a replan.
    max_replans : int
        Plans at most (the first included).
    max_time : float, optional
        Seconds of driving at most (default: ten times the first plan's length over ``speed``, plus a minute).
    max_decel : float
        m/s^2: how hard the car brakes before a replan that changes its direction, and the tracker's.
    planner_params, gains : dict, optional
        Passed to the planner and to the controller.

    Returns
    -------
    dict
        ``outcome`` (:data:`OUTCOMES`), ``reached``, ``collided``; ``time_s`` (driven), ``planning_ms`` (all plans),
        ``replans`` (each: ``time_s``, ``pose``, ``reason``, ``outcome``, ``planning_ms``, ``length``,
        ``expanded``), ``plans`` (each plan's ``(N, 2)`` points), ``trajectory`` ((N, 3) x, y, heading),
        ``time`` ((N,) s), ``velocity`` ((N,) signed m/s), ``sensed`` (the times the appeared obstacles were seen,
        ``None`` for never), ``first_collision`` (``[x, y]`` or ``None``), ``driven_m``, ``min_footprint_clearance``.
    """
    if not isinstance(scene, Scene):
        raise ParameterError(f"drive takes a Scene, got {type(scene).__name__}")
    v = number(speed, "speed", low=0, low_open=True, high=100, unit=" of m/s")
    dt = number(dt, "dt", low=0, high=1, low_open=True, unit=" of seconds")
    sense = number(sensor_range, "sensor_range", low=0, high=1e4, unit=" of metres")
    dev = number(max_deviation, "max_deviation", low=0, low_open=True, high=1e4, unit=" of metres")
    n_max = whole(max_replans, "max_replans", low=1, high=1000)
    decel = number(max_decel, "max_decel", low=0, low_open=True, high=1000, unit=" of m/s^2")
    params, gains = dict(planner_params or {}), dict(gains or {})
    vehicle = scene.vehicle
    appearing = list(scene.appearing)
    known: list = []                       # indices of appeared obstacles the car has sensed
    seen_at: list = [None] * len(appearing)
    t = 0.0
    pose = tuple(scene.start) if len(scene.start) > 2 else None
    out = {"replans": [], "plans": [], "sensed": seen_at}
    traj, times, vel = [], [], []
    speed_now, reason, planning_ms = 0.0, "start", 0.0
    t_max = None if max_time is None else number(max_time, "max_time", low=0, low_open=True, high=1e6,
                                                 unit=" of seconds")
    outcome, first_hit = "gave_up", None

    def world_at(time_s: float) -> Scene:
        return scene.with_obstacles([sh for at, sh in appearing if at <= time_s])

    while len(out["replans"]) < n_max:
        knows = scene.with_obstacles([appearing[k][1] for k in known])
        start = pose if pose is not None else scene.start
        try:
            res, problem = _plan_from(knows, start, planner, params)
        except InvalidEndpointError as e:
            if not out["replans"]:
                raise  # the scene's own start or goal: bad input
            # a sensed obstacle took the goal (or the car's own place): no plan from here
            out["replans"].append({"time_s": t, "pose": [float(p) for p in start], "reason": reason,
                                   "outcome": "invalid_endpoint", "planning_ms": 0.0, "length": None, "expanded": 0,
                                   "why": str(e)})
            outcome = "no_path"
            break
        planning_ms += res.time_ms
        out["replans"].append({"time_s": t, "pose": [float(p) for p in start], "reason": reason,
                               "outcome": res.outcome, "planning_ms": res.time_ms,
                               "length": res.length if res.reached else None, "expanded": int(res.expanded)})
        if not res.reached:
            outcome = "no_path" if res.outcome == "no_path" else "plan_failed"
            break
        out["plans"].append(res.points.copy())
        if t_max is None:
            t_max = 10 * res.length / v + 60.0
        first_dir = int(res.arrays["direction"][0]) if "direction" in res.arrays else 1
        v0 = abs(speed_now) if (speed_now == 0 or np.sign(speed_now) == first_dir) else 0.0
        truth = CollisionModel.of_scene(world_at(t))
        run = track(res, vehicle, controller=controller, speed=v, dt=dt, collision=truth,
                    max_time=max(t_max - t, dt), start_speed=min(v0, v), max_decel=decel, **gains)
        st = np.asarray(run["trajectory"])
        rt = t + np.asarray(run["time"])
        rv = np.asarray(run["velocity"])
        cut, why = len(st) - 1, None
        # the first event along this run: an obstacle appearing on the car, or coming into sensor range
        for k, (at, shape) in enumerate(appearing):
            if k in known:
                continue
            after = rt >= at
            if not after.any():
                continue
            i0 = int(np.argmax(after))
            hits = np.flatnonzero(~ShapesCollision(vehicle.footprint, [shape]).free(st[i0:cut + 1]))
            near = np.flatnonzero(shapes_distance([shape], st[i0:cut + 1, :2]) <= sense)
            if len(hits) and (not len(near) or hits[0] <= near[0]):
                if i0 + hits[0] <= cut:
                    cut, why = i0 + int(hits[0]), ("collided", k)
            elif len(near) and i0 + near[0] <= cut:
                cut, why = i0 + int(near[0]), ("sensed", k)
        off = np.flatnonzero(np.asarray(run["lateral_error"])[: cut + 1] > dev)
        if len(off) and (why is None or off[0] < cut):
            cut, why = int(off[0]), ("deviated", None)
        traj.append(st[: cut + 1] if not traj else st[1: cut + 1])
        times.append(rt[: cut + 1] if len(times) == 0 else rt[1: cut + 1])
        vel.append(rv[: cut + 1] if len(vel) == 0 else rv[1: cut + 1])
        t = float(rt[cut])
        if why is None:  # the run ended on its own
            end = run["outcome"]
            if end == "reached":
                outcome = "reached"
                break
            if end == "collided":
                outcome, first_hit = "collided", run["first_collision"]
                break
            if end == "timeout" or t >= t_max:
                outcome = "timeout"
                break
            reason = end if end in REPLAN_REASONS else "missed"
        elif why[0] == "collided":
            outcome, first_hit = "collided", st[cut, :2].tolist()
            break
        else:
            reason = why[0]
            if why[0] == "sensed":
                known.append(why[1])
                seen_at[why[1]] = t
        pose, speed_now = tuple(st[cut]), float(rv[cut])
        if speed_now != 0.0:   # brake to rest along the last arc, then plan from there
            kappa = float(run["curvature"][min(cut, len(run["curvature"]) - 1)]) if len(run["curvature"]) else 0.0
            stop = _brake(pose, speed_now, kappa, decel, dt)
            truth = CollisionModel.of_scene(world_at(t))
            k = truth.first_collision(stop)
            if k >= 0:
                traj.append(stop[1: k + 1])
                times.append(t + dt * np.arange(1, k + 1))
                vel.append(np.zeros(k))
                outcome, first_hit = "collided", stop[k, :2].tolist()
                break
            traj.append(stop[1:])
            times.append(t + dt * np.arange(1, len(stop)))
            vel.append(np.zeros(len(stop) - 1))
            t += dt * (len(stop) - 1)
            pose, speed_now = tuple(stop[-1]), 0.0
    trajectory = np.vstack(traj) if traj else np.array([list(scene.start[:2]) + [0.0]])
    out.update(outcome=outcome, reached=outcome == "reached", collided=outcome == "collided", time_s=t,
               planning_ms=planning_ms, trajectory=trajectory,
               time=np.concatenate(times) if times else np.zeros(1),
               velocity=np.concatenate(vel) if vel else np.zeros(1), first_collision=first_hit,
               driven_m=float(np.hypot(*np.diff(trajectory[:, :2], axis=0).T).sum()) if len(trajectory) > 1 else 0.0)
    out["min_footprint_clearance"] = 0.0 if out["collided"] else _clearance(scene, appearing, trajectory,
                                                                             out["time"])
    return out


def _clearance(scene: Scene, appearing, poses, times) -> float:
    """The footprint's smallest clearance along the drive, from the static obstacles all along and from each
    appearing one from its time on."""
    d = CollisionModel.of_scene(scene).min_clearance(poses)
    fp = scene.vehicle.footprint
    for at, shape in appearing:
        later = poses[times >= at]
        if len(later):
            d = min(d, ShapesCollision(fp, [shape]).min_clearance(later))
    return float(d)
