"""Driving the path: can the vehicle drive it (:mod:`.feasibility`), and does it when it follows it (:mod:`.tracking`).

The stage after the path and its smoothing: the drivability report measures a
path or curve under a :class:`~hybridplan.world.vehicle.Vehicle` (curvature
against the turning radius, cusps, turns in place, the footprint against the
real obstacles); the tracker cuts the path at its cusps (:mod:`.path_pieces`)
and drives a kinematic bicycle model along each piece, forward or in reverse,
with pure pursuit, Stanley or Regulated Pure Pursuit (:mod:`.controllers`), and
reports whether it arrives, whether its footprint touches an obstacle (or the
car stopped before one), how far it runs off the path and how fast it went.
"""

from .feasibility import feasibility
from .tracking import track

__all__ = ["feasibility", "track"]
