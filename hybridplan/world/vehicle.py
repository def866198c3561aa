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
      # footprint: [[-0.6, -0.7], [1.8, -0.7], [2.1, 0], [1.8, 0.7], [-0.6, 0.7]]   # or any convex polygon

Without ``length`` and ``width`` (or ``footprint``) the footprint is the disc
of the scene's ``robot_radius``; :attr:`Vehicle.footprint` gives it as the
collision model's :class:`~hybridplan.world.collision.Footprint`.  Lengths are
physical: a wheelbase, turning radius or body dimension of at least
:data:`MIN_LENGTH` (a millimetre) and at most :data:`MAX_LENGTH`.  For an Ackermann car with wheelbase ``L`` and largest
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
from ..exceptions import ParameterError, SceneError
from .collision import Footprint
from ..text import excerpt

__all__ = ["Vehicle", "MODELS"]

#: The vehicle models.
MODELS = ("point", "diff-drive", "ackermann")

#: The largest wheelbase, turning radius or body length, metres.
MAX_LENGTH = 1e4
#: The smallest: a millimetre (a turning radius of 1e-300 m let Hybrid A* "reach" a goal 23 m away in no length).
MIN_LENGTH = 1e-3

_KEYS = {"model", "wheelbase", "max_steer_deg", "min_turning_radius", "reverse", "length", "width", "rear_overhang",
         "footprint"}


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
    polygon: tuple | None = None

    def __post_init__(self):
        """The same checks as :meth:`from_dict`, for a vehicle built directly (a :class:`ParameterError`)."""
        choice(self.model, MODELS, "model")
        number(self.radius, "radius", low=0, high=MAX_LENGTH, unit=" of metres")
        if not isinstance(self.reverse, bool):
            raise ParameterError(f"reverse must be true or false, got {excerpt(self.reverse)}")
        length = {"low": MIN_LENGTH, "high": MAX_LENGTH, "unit": " of metres"}
        if self.model == "ackermann":
            number(self.min_turning_radius, "min_turning_radius", **length)
            if (self.wheelbase is None) != (self.max_steer_deg is None):
                raise ParameterError("an Ackermann car has both wheelbase and max_steer_deg, or neither")
            if self.wheelbase is not None:
                number(self.wheelbase, "wheelbase", **length)
                number(self.max_steer_deg, "max_steer_deg", low=0, high=90, low_open=True, high_open=True,
                       unit=" of degrees")
                implied = self.wheelbase / math.tan(math.radians(self.max_steer_deg))
                if not math.isclose(implied, self.min_turning_radius, rel_tol=1e-9):
                    raise ParameterError(f"min_turning_radius {self.min_turning_radius!r} disagrees with wheelbase / "
                                         f"tan(max_steer_deg) = {implied!r}")
        else:
            if self.min_turning_radius != 0 or self.wheelbase is not None or self.max_steer_deg is not None:
                raise ParameterError(f"a {self.model} robot turns in place: it has no wheelbase, steering or "
                                     f"min_turning_radius")
            if not self.reverse:
                raise ParameterError(f"a {self.model} robot always may drive backwards")
        if (self.length is None) != (self.width is None):
            raise ParameterError("a rectangular footprint needs both length and width")
        if self.length is not None:
            if self.polygon is not None:
                raise ParameterError("give the footprint as length and width or as a polygon, not both")
            number(self.length, "length", **length)
            number(self.width, "width", **length)
            number(self.rear_overhang, "rear_overhang", low=0, high=self.length, unit=" of metres")
        elif self.rear_overhang is not None:
            raise ParameterError("rear_overhang goes with length and width")
        if self.polygon is not None:
            Footprint.polygon(self.polygon)  # convex, with an area

    @classmethod
    def from_dict(cls, data, *, radius: float = 0.0, where: str = "vehicle") -> "Vehicle":
        """A vehicle from a scene file's ``vehicle:`` mapping; every value checked (a :class:`SceneError` says which)."""
        if not isinstance(data, dict):
            raise SceneError(f"{where} must be a mapping (model, wheelbase, max_steer_deg, ...), got {excerpt(data)}")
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
                L = number(data["wheelbase"], f"{where}.wheelbase", low=MIN_LENGTH, high=MAX_LENGTH,
                           unit=" of metres", error=SceneError)
                steer = number(data["max_steer_deg"], f"{where}.max_steer_deg", low=0, high=90, low_open=True,
                               high_open=True, unit=" of degrees", error=SceneError)
                radius_min = L / math.tan(math.radians(steer))
                if not MIN_LENGTH <= radius_min <= MAX_LENGTH:
                    raise SceneError(f"{where}: wheelbase {L:g} m at max_steer_deg {steer:g} turns on a radius of "
                                     f"{radius_min:.3g} m, outside the {MIN_LENGTH:g} to {MAX_LENGTH:g} m a car can "
                                     f"have")
                kw.update(wheelbase=L, max_steer_deg=steer, min_turning_radius=radius_min)
            elif "min_turning_radius" in data:
                kw["min_turning_radius"] = number(data["min_turning_radius"], f"{where}.min_turning_radius",
                                                  low=MIN_LENGTH, high=MAX_LENGTH, unit=" of metres", error=SceneError)
            else:
                raise SceneError(f"{where}: an Ackermann car needs wheelbase and max_steer_deg, "
                                 f"or min_turning_radius")
            rev = data.get("reverse", False)
            if not isinstance(rev, bool):
                raise SceneError(f"{where}.reverse must be true or false, got {excerpt(rev)}")
            kw["reverse"] = rev
        else:
            extra = {"wheelbase", "max_steer_deg", "min_turning_radius", "reverse"} & set(data)
            if extra:
                raise SceneError(f"{where}: {sorted(extra)} apply to an Ackermann car, not to a {model} robot")
        if ("length" in data) != ("width" in data):
            raise SceneError(f"{where}: a rectangular footprint needs both length and width")
        if "footprint" in data:
            if "length" in data or "rear_overhang" in data:
                raise SceneError(f"{where}: give the footprint as length and width or as a polygon, not both")
            try:
                kw["polygon"] = Footprint.polygon(data["footprint"]).vertices
            except (ParameterError, TypeError, ValueError) as e:
                raise SceneError(f"{where}.footprint: {e}" if isinstance(e, ParameterError) else
                                 f"{where}.footprint must be a list of [x, y] vertices, "
                                 f"got {excerpt(data['footprint'])}") from None
            if max(math.hypot(*v) for v in kw["polygon"]) > MAX_LENGTH:
                raise SceneError(f"{where}.footprint reaches more than {MAX_LENGTH:g} m from the reference point")
        if "length" in data:
            length = number(data["length"], f"{where}.length", low=MIN_LENGTH, high=MAX_LENGTH, unit=" of metres",
                            error=SceneError)
            width = number(data["width"], f"{where}.width", low=MIN_LENGTH, high=MAX_LENGTH, unit=" of metres",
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
        """False for an Ackermann car, which turns only by driving an arc (every other model turns on the spot)."""
        return self.model != "ackermann"

    @property
    def has_rectangle(self) -> bool:
        return self.length is not None

    @property
    def footprint(self) -> Footprint:
        """The body the collision model checks: the rectangle or polygon about the rear axle, else the disc of
        ``radius``."""
        if self.length is not None:
            return Footprint.rectangle(self.length, self.width, self.rear_overhang)
        if self.polygon is not None:
            return Footprint.polygon(self.polygon)
        return Footprint.disc(self.radius)

    def to_scene_dict(self) -> dict | None:
        """The scene file's ``vehicle:`` mapping, the inverse of :meth:`from_dict` (``None`` for a point robot
        with a disc body, which needs no entry).

        >>> car = Vehicle.from_dict({"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30}, radius=1.0)
        >>> car.to_scene_dict()
        {'model': 'ackermann', 'wheelbase': 1.2, 'max_steer_deg': 30.0, 'reverse': False}
        >>> Vehicle.from_dict(car.to_scene_dict(), radius=1.0) == car
        True
        """
        out: dict = {}
        if self.model != "point":
            out["model"] = self.model
        if not self.can_turn_in_place:
            if self.wheelbase is not None:
                out.update(wheelbase=self.wheelbase, max_steer_deg=self.max_steer_deg)
            else:
                out["min_turning_radius"] = self.min_turning_radius
            out["reverse"] = self.reverse
        if self.has_rectangle:
            out.update(length=self.length, width=self.width, rear_overhang=self.rear_overhang)
        if self.polygon is not None:
            out["footprint"] = [list(p) for p in self.polygon]
        return out or None

    def to_dict(self) -> dict:
        """The JSON form ``plan --json`` shows as ``vehicle``."""
        out = {"model": self.model, "radius": self.radius, "min_turning_radius": self.min_turning_radius,
               "max_curvature": None if math.isinf(self.max_curvature) else self.max_curvature,
               "reverse": self.reverse, "turns_in_place": self.can_turn_in_place}
        if self.wheelbase is not None:
            out.update(wheelbase=self.wheelbase, max_steer_deg=self.max_steer_deg)
        if self.has_rectangle:
            out.update(length=self.length, width=self.width, rear_overhang=self.rear_overhang)
        if self.polygon is not None:
            out["footprint"] = [list(v) for v in self.polygon]
        return out
