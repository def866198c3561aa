"""The robot's body and how it steers: point, differential drive or Ackermann car.

A scene's ``vehicle:`` key (all lengths in metres)::

    vehicle:
      model: ackermann          # point | diff-drive | ackermann
      wheelbase: 1.2            # Ackermann: wheelbase and largest steering angle ...
      max_steer_deg: 30
      # min_turning_radius: 2.08  # ... or the turning radius directly (not both)
      reverse: false            # may the car back up (a Reeds-Shepp car) or not (Dubins)
      length: 2.4               # optional rectangular footprint about the rear axle ...
      width: 1.4
      rear_overhang: 0.6        # ... reaching this far behind the axle (default: a centred body)

Without ``length`` and ``width`` the footprint is the disc of the scene's
``robot_radius``.  For an Ackermann car with wheelbase ``L`` and largest
steering angle ``delta``, the kinematic bicycle model gives the smallest turning
radius of the rear axle, ``R_min = L / tan(delta)``.  A point or differential-
drive robot can turn in place (``min_turning_radius = 0``), and backs up as it
likes.

Examples
--------
>>> from hybridplan.world.vehicle import Vehicle
>>> car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=1.5)
>>> round(car.min_turning_radius, 3), round(car.max_curvature, 3), car.can_turn_in_place, car.reverse
(2.078, 0.481, False, False)
>>> Vehicle.from_dict({"model": "diff-drive"}, radius=0.3).min_turning_radius
0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..checks import choice, number
from ..exceptions import SceneError

__all__ = ["Vehicle", "MODELS"]

#: The vehicle models.
MODELS = ("point", "diff-drive", "ackermann")

#: The largest wheelbase, turning radius or body length, metres.
MAX_LENGTH = 1e4

_KEYS = {"model", "wheelbase", "max_steer_deg", "min_turning_radius", "reverse", "length", "width", "rear_overhang"}


@dataclass(frozen=True)
class Vehicle:
    """A robot's kinematics and footprint.

    Attributes
    ----------
    model : {"point", "diff-drive", "ackermann"}
    radius : float
        The footprint disc's radius (the scene's ``robot_radius``).
    min_turning_radius : float
        Of the rear axle, metres; 0 for robots that turn in place.
    wheelbase, max_steer_deg : float or None
        An Ackermann car's, when it was given by them.
    reverse : bool
        The robot may drive backwards (always for point and diff-drive robots).
    length, width, rear_overhang : float or None
        A rectangular footprint about the rear axle, when given.
    """

    model: str = "point"
    radius: float = 0.0
    min_turning_radius: float = 0.0
    wheelbase: float | None = None
    max_steer_deg: float | None = None
    reverse: bool = True
    length: float | None = None
    width: float | None = None
    rear_overhang: float | None = None

    @classmethod
    def from_dict(cls, data, *, radius: float = 0.0, where: str = "vehicle") -> "Vehicle":
        """A vehicle from a scene file's ``vehicle:`` mapping; every value checked (a :class:`SceneError` says which)."""
        if not isinstance(data, dict):
            raise SceneError(f"{where} must be a mapping (model, wheelbase, max_steer_deg, ...), got {data!r}")
        unknown = set(data) - _KEYS
        if unknown:
            raise SceneError(f"{where}: unknown key(s) {sorted(unknown)}; known keys: {sorted(_KEYS)}")
        model = choice(data.get("model", "point"), MODELS, f"{where}.model", error=SceneError)
        radius = number(radius, "robot_radius", low=0, error=SceneError)
        kw = {"model": model, "radius": radius}
        has_steer = "wheelbase" in data or "max_steer_deg" in data
        if model == "ackermann":
            if has_steer and "min_turning_radius" in data:
                raise SceneError(f"{where}: give wheelbase and max_steer_deg, or min_turning_radius, not both")
            if has_steer:
                if not ("wheelbase" in data and "max_steer_deg" in data):
                    raise SceneError(f"{where}: an Ackermann car needs both wheelbase and max_steer_deg")
                L = number(data["wheelbase"], f"{where}.wheelbase", low=0, low_open=True, high=MAX_LENGTH,
                           unit=" of metres", error=SceneError)
                steer = number(data["max_steer_deg"], f"{where}.max_steer_deg", low=0, high=90, low_open=True,
                               high_open=True, unit=" of degrees", error=SceneError)
                kw.update(wheelbase=L, max_steer_deg=steer, min_turning_radius=L / math.tan(math.radians(steer)))
            elif "min_turning_radius" in data:
                kw["min_turning_radius"] = number(data["min_turning_radius"], f"{where}.min_turning_radius", low=0,
                                                  low_open=True, high=MAX_LENGTH, unit=" of metres", error=SceneError)
            else:
                raise SceneError(f"{where}: an Ackermann car needs wheelbase and max_steer_deg, "
                                 f"or min_turning_radius")
            rev = data.get("reverse", False)
            if not isinstance(rev, bool):
                raise SceneError(f"{where}.reverse must be true or false, got {rev!r}")
            kw["reverse"] = rev
        else:
            extra = {"wheelbase", "max_steer_deg", "min_turning_radius", "reverse"} & set(data)
            if extra:
                raise SceneError(f"{where}: {sorted(extra)} apply to an Ackermann car, not to a {model} robot")
        if ("length" in data) != ("width" in data):
            raise SceneError(f"{where}: a rectangular footprint needs both length and width")
        if "length" in data:
            length = number(data["length"], f"{where}.length", low=0, low_open=True, high=MAX_LENGTH, unit=" of metres",
                            error=SceneError)
            width = number(data["width"], f"{where}.width", low=0, low_open=True, high=MAX_LENGTH, unit=" of metres",
                           error=SceneError)
            overhang = number(data.get("rear_overhang", length / 2), f"{where}.rear_overhang", low=0, high=length,
                              unit=" of metres", error=SceneError)
            kw.update(length=length, width=width, rear_overhang=overhang)
        elif "rear_overhang" in data:
            raise SceneError(f"{where}: rear_overhang goes with length and width")
        return cls(**kw)

    @property
    def max_curvature(self) -> float:
        """``1 / min_turning_radius`` (1/m); infinite for a robot that turns in place."""
        return math.inf if self.min_turning_radius == 0 else 1.0 / self.min_turning_radius

    @property
    def can_turn_in_place(self) -> bool:
        return self.model != "ackermann"

    @property
    def has_rectangle(self) -> bool:
        return self.length is not None

    def footprint_points(self, step: float):
        """A lattice over the rectangle ``length`` x ``width`` about the rear axle, boundary included (car frame:
        x forward from the rear axle, y to the left), about ``step`` metres apart; the rectangle's collision probe."""
        import numpy as np

        if not self.has_rectangle:
            raise SceneError("this vehicle's footprint is a disc of its radius, not a rectangle")
        back, front = -self.rear_overhang, self.length - self.rear_overhang
        xs = np.linspace(back, front, max(2, int(math.ceil(self.length / step)) + 1))
        ys = np.linspace(-self.width / 2, self.width / 2, max(2, int(math.ceil(self.width / step)) + 1))
        gx, gy = np.meshgrid(xs, ys)
        return np.column_stack([gx.ravel(), gy.ravel()])

    def to_dict(self) -> dict:
        """The JSON form ``plan --json`` shows as ``vehicle``."""
        out = {"model": self.model, "radius": self.radius, "min_turning_radius": self.min_turning_radius,
               "max_curvature": None if math.isinf(self.max_curvature) else self.max_curvature,
               "reverse": self.reverse, "turns_in_place": self.can_turn_in_place}
        if self.wheelbase is not None:
            out.update(wheelbase=self.wheelbase, max_steer_deg=self.max_steer_deg)
        if self.has_rectangle:
            out.update(length=self.length, width=self.width, rear_overhang=self.rear_overhang)
        return out
