"""Driving the path: can the vehicle drive it (:mod:`.feasibility`), and does it when it follows it (:mod:`.tracking`).

The stage after the path and its smoothing: the drivability report measures a
path or curve under a :class:`~hybridplan.world.vehicle.Vehicle` (curvature
against the turning radius, cusps, turns in place, the footprint against the
real obstacles); the tracker drives a kinematic bicycle model along it with
pure pursuit or Stanley and reports whether it arrives, whether its footprint
touches an obstacle and how far it runs off the path.
"""

from .feasibility import feasibility
from .tracking import track

__all__ = ["feasibility", "track"]
