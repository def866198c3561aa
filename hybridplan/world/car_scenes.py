"""Random scenes for a car: parking lots and yards, with a random car, as scene mappings.

The car-like planners are judged on scenes nobody tuned them to: these
generators draw them.  Every mapping is what a scene file holds
(:func:`~hybridplan.world.scene.scene_from_dict` reads it, ``yaml.safe_dump``
writes it), with a ``vehicle:`` whose body is a rectangle about its rear
axle; its start and goal poses are checked free for that body by the
collision model.  The same seed gives the same scene.

* :func:`random_car`: a car drawn from the range of real ones (wheelbase,
  steering limit, overhangs, width; reversing or not).
* :func:`parking_lot`: two rows of perpendicular bays across an aisle, parked
  cars in most bays (some a little off centre), the car in the aisle and its
  goal in a free bay, backed in (``"reverse-in"``) or driven in nose first
  (``"nose-in"``).
* :func:`yard`: a walled yard with boxes, posts and pallets dropped at random,
  start and goal poses anywhere the body fits.

Examples
--------
>>> from hybridplan.world.car_scenes import parking_lot
>>> from hybridplan.world.scene import scene_from_dict
>>> scene = scene_from_dict(parking_lot(3))
>>> scene.vehicle.has_rectangle, scene.border, round(scene.goal[2], 4)
(True, 'wall', 1.5708)
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import choice, number, whole
from ..exceptions import ParameterError
from .collision import CollisionModel
from .scene import scene_from_dict

__all__ = ["random_car", "parking_lot", "yard", "MANOEUVRES"]

#: How the car enters its bay in :func:`parking_lot`.
MANOEUVRES = ("reverse-in", "nose-in")


def random_car(seed, *, reverse: bool | None = None, scale: float = 1.0) -> dict:
    """A ``vehicle:`` mapping of a random car: wheelbase 2.3-3.1 m, steering 30-40 degrees, width 1.6-2.0 m, rear
    overhang 0.7-1.1 m, front overhang 0.7-1.0 m, all times ``scale``; it may reverse unless ``reverse`` says.

    >>> car = random_car(1)
    >>> sorted(car), car["model"]
    (['length', 'max_steer_deg', 'model', 'rear_overhang', 'reverse', 'wheelbase', 'width'], 'ackermann')
    """
    rng = np.random.default_rng(seed)
    scale = number(scale, "scale", low=0.01, high=100)
    wb, back, front = rng.uniform(2.3, 3.1), rng.uniform(0.7, 1.1), rng.uniform(0.7, 1.0)
    return {"model": "ackermann", "wheelbase": round(wb * scale, 3), "max_steer_deg": round(rng.uniform(30, 40), 2),
            "reverse": bool(rng.random() < 0.8) if reverse is None else bool(reverse),
            "length": round((wb + back + front) * scale, 3), "width": round(rng.uniform(1.6, 2.0) * scale, 3),
            "rear_overhang": round(back * scale, 3)}


def _fits(scene_dict: dict, poses) -> bool:
    """The body fits the poses as the planners see the scene: against its shapes' cells."""
    scene = scene_from_dict(scene_dict)
    return bool(CollisionModel.of_scene(scene).conservative().free(np.asarray(poses, dtype=float)).all())


def parking_lot(seed, *, car: dict | None = None, manoeuvre: str = "reverse-in", bays: int = 8,
                spare_width: float = 1.2, aisle: float | None = None, occupancy: float = 0.8,
                resolution: float = 0.1) -> dict:
    """A parking lot: two rows of ``bays`` perpendicular bays facing an aisle; park in a free bay of the lower row.

    Parameters
    ----------
    seed : int or sequence of int
    car : dict, optional
        The ``vehicle:`` mapping (default :func:`random_car` of the seed, which may reverse for ``"reverse-in"``).
    manoeuvre : {"reverse-in", "nose-in"}
        Back into the bay (the goal faces the aisle) or drive in nose first.
    bays : int
        Bays per row (4 to 20).
    spare_width : float
        How much wider than the car a bay's gap between its neighbours is, metres.
    aisle : float, optional
        The aisle's width (default 1.6 car lengths, a real lot's 6-7 m).
    occupancy : float
        Share of the other bays taken by parked cars.
    resolution : float
        Metres per cell.
    """
    rng = np.random.default_rng(seed)
    choice(manoeuvre, MANOEUVRES, "manoeuvre")
    bays = whole(bays, "bays", low=4, high=20)
    spare = number(spare_width, "spare_width", low=0.05, high=10, unit=" of metres")
    occupancy = number(occupancy, "occupancy", low=0, high=1)
    res = number(resolution, "resolution", low=0.02, high=0.5, unit=" of metres per cell")
    if car is None:
        car = random_car(rng.integers(2**31), reverse=True if manoeuvre == "reverse-in" else None)
    length, width, back = float(car["length"]), float(car["width"]), float(car["rear_overhang"])
    if manoeuvre == "reverse-in" and not car.get("reverse", False):
        raise ParameterError("a car that cannot reverse cannot back into a bay: use manoeuvre 'nose-in'")
    aisle = 1.6 * length if aisle is None else number(aisle, "aisle", low=length, high=100, unit=" of metres")
    pitch = width + spare          # the bay's width: a parked car in it, or the gap between two
    depth = length + 0.6           # the bay's depth
    margin = 2.0
    lot_w = 2 * margin + bays * pitch
    lot_h = 2 * depth + aisle + 1.0
    target = int(rng.integers(1, bays - 1))
    obstacles = []
    for row, y0 in ((0, 0.2), (1, depth + aisle + 0.8)):
        for b in range(bays):
            if row == 0 and b == target:
                continue
            if row == 1 or rng.random() < occupancy or b in (target - 1, target + 1):
                parked_w = width + rng.uniform(-0.1, 0.1)
                x = margin + b * pitch + (pitch - parked_w) / 2 + rng.uniform(-0.1, 0.1)
                obstacles.append({"rect": [round(x, 3), round(y0 + rng.uniform(0, 0.3), 3), round(parked_w, 3),
                                           round(length + rng.uniform(-0.2, 0.2), 3)]})
    cx = margin + target * pitch + pitch / 2
    if manoeuvre == "reverse-in":   # facing the aisle, the rear axle back-overhang from the bay's back
        goal = [round(cx, 3), round(0.2 + back + 0.25, 3), math.pi / 2]
    else:                           # nose first: the front in the bay's back, facing away from the aisle
        goal = [round(cx, 3), round(0.2 + (length - back) + 0.25, 3), -math.pi / 2]
    ymid = depth + 0.5 + aisle / 2
    side = rng.choice([-1.0, 1.0])
    sx = margin + (0.5 + rng.uniform(0, 1.5)) * length if side > 0 else lot_w - margin - (0.5 + rng.uniform(0, 1.5)) * length
    start = [round(sx, 3), round(ymid + rng.uniform(-0.3, 0.3), 3), 0.0 if side > 0 else math.pi]
    out = {"name": f"parking-lot-{manoeuvre}-{seed}", "size": [int(math.ceil(lot_w / res)), int(math.ceil(lot_h / res))],
           "resolution": res, "border": "wall", "robot_radius": round(width / 2, 3), "vehicle": dict(car),
           "obstacles": obstacles, "start": start, "goal": goal,
           "description": f"{bays} bays a row, {spare:g} m wider than the car; {manoeuvre} into bay {target}"}
    if not _fits(out, [start, goal]):
        raise ParameterError(f"parking_lot({seed!r}): the car does not fit its start or bay (spare_width "
                             f"{spare:g} m)")
    return out


def yard(seed, *, car: dict | None = None, robot_radius: float | None = None, size=(30.0, 20.0), obstacles: int = 10,
         resolution: float = 0.1, attempts: int = 200) -> dict:
    """A walled yard ``size`` metres with ``obstacles`` boxes, posts and pallets, and start and goal poses the car's
    body fits, at least half the yard's diagonal apart.

    Parameters
    ----------
    seed : int or sequence of int
    car : dict, optional
        The ``vehicle:`` mapping (default :func:`random_car` of the seed, at 0.6 scale: a yard vehicle).
    robot_radius : float, optional
        The scene's radius: the footprint of a car without a body (default half the car's width).
    size : (float, float)
        Width and height, metres.
    obstacles : int
        How many shapes (0 to 200).
    resolution : float
        Metres per cell.
    attempts : int
        Poses drawn for the start and the goal before giving up.
    """
    rng = np.random.default_rng(seed)
    w, h = (number(v, "size", low=2, high=500, unit=" of metres") for v in size)
    k = whole(obstacles, "obstacles", low=0, high=200)
    res = number(resolution, "resolution", low=0.02, high=1.0, unit=" of metres per cell")
    car = random_car(rng.integers(2**31), scale=0.6) if car is None else car
    shapes = []
    for _ in range(k):
        x, y = rng.uniform(0.1 * w, 0.9 * w), rng.uniform(0.1 * h, 0.9 * h)
        kind = rng.random()
        if kind < 0.5:
            shapes.append({"rect": [round(x, 2), round(y, 2), round(rng.uniform(0.5, 0.12 * w), 2),
                                    round(rng.uniform(0.5, 0.12 * h), 2)]})
        elif kind < 0.8:
            shapes.append({"circle": [round(x, 2), round(y, 2), round(rng.uniform(0.2, 0.8), 2)]})
        else:  # a pallet turned at random
            a, u, v = rng.uniform(0, math.pi), rng.uniform(0.8, 1.6), rng.uniform(0.6, 1.2)
            c, s = math.cos(a), math.sin(a)
            shapes.append({"polygon": [[round(x + c * px - s * py, 3), round(y + s * px + c * py, 3)]
                                       for px, py in ((-u, -v), (u, -v), (u, v), (-u, v))]})
    out = {"name": f"yard-{seed}", "size": [int(math.ceil(w / res)), int(math.ceil(h / res))], "resolution": res,
           "border": "wall", "robot_radius": (round(float(car["width"]) / 2, 3) if robot_radius is None and "width" in car
                                              else number(robot_radius if robot_radius is not None else 0.5,
                                                          "robot_radius", low=0, high=10, unit=" of metres")),
           "vehicle": dict(car), "obstacles": shapes, "start": [1.0, 1.0], "goal": [2.0, 2.0]}
    scene = scene_from_dict(out)
    model = CollisionModel.of_scene(scene).conservative()
    poses = np.round(np.column_stack([rng.uniform(0, w, attempts), rng.uniform(0, h, attempts),
                                      rng.uniform(-math.pi, math.pi, attempts)]), 4)
    ok = poses[model.free(poses)]
    for i in range(len(ok)):
        far = np.flatnonzero(np.hypot(*(ok[i + 1:, :2] - ok[i, :2]).T) >= 0.5 * math.hypot(w, h))
        if len(far):
            out["start"] = [float(v) for v in ok[i]]
            out["goal"] = [float(v) for v in ok[i + 1 + far[0]]]
            out["description"] = f"{k} obstacles in a {w:g} m x {h:g} m yard"
            return out
    raise ParameterError(f"yard({seed!r}): no start and goal the car fits {0.5:g} diagonals apart in {attempts} "
                         f"tries")
