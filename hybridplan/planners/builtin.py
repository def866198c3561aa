"""The planners hybridplan ships, registered with their parameters.

This is the one place that adapts a :class:`~hybridplan.planners.problem.Problem`
to the grid-level functions: grid planners get the endpoint cells, continuous
ones the world poses, the real obstacles and the moving discs (grown by the robot's radius, so
that a collision with one is a collision of the body, not of its centre).  Each entry's
parameters carry the low-level function's defaults (a test checks they agree).
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import ParameterError
from .dstar import dstar
from .grid_potential import apf_grid
from .grid_search import HEURISTICS, METHODS, OPEN_LISTS, SIX_MODES, astar, exact_endpoints, jps
from .hybrids import astar_apf, astar_apf_search, iapf_ia_star
from .potential import FORCE_LAWS, MAX_APF_STEPS, apf, apf_goal, iapf
from .registry import Param, PlannerSpec, register
from .sampling import OMPL_PLANNERS, ompl_plan
from ..world.shapes import min_moving_clearance

__all__ = ["APF_PARAMS", "IAPF_PARAMS", "GRID_SEARCH_PARAMS"]


# Upper ends of the valid ranges: far beyond any use, and low enough that nothing overflows or allocates
# without bound (the guide, docs/guide.md, lists them).
MAX_GAIN = 1e6          # k_att, k_rep, sigma, weight
MAX_LENGTH = 1e4        # metres: rho0, step, d0, tolerances, distances
MIN_CHECK_STEP = 1e-3   # metres: motion-checking and sampling steps (smaller makes millions of checks per motion)
MAX_SPEED = 100.0       # m/s
MAX_GRID_STEPS = 10_000_000
MAX_ITERATIONS = 10_000_000
MAX_SEED = 2**32 - 1    # OMPL's seeds: 1 .. 2^32 - 1 (OMPL turns 0 into 1)
MAX_TIME = 3600.0       # seconds


def _pos(name, default, doc="", unit="", high=MAX_LENGTH, **kw):
    """A number > 0 (and at most ``high``)."""
    return Param(name, default, "float", low=0, low_open=True, high=high, doc=doc, unit=unit, **kw)


def _nonneg(name, default, doc="", unit="", high=MAX_GAIN, **kw):
    """A number >= 0 (and at most ``high``)."""
    return Param(name, default, "float", low=0, high=high, doc=doc, unit=unit, **kw)


def _step(name, default, doc, unit="m", **kw):
    """A step in metres, in [MIN_CHECK_STEP, MAX_LENGTH]."""
    return Param(name, default, "float", low=MIN_CHECK_STEP, high=MAX_LENGTH, doc=doc, unit=unit, **kw)


#: Paper 000's classic APF (eqs. 2-6) and what every APF variant shares.
APF_PARAMS = (
    _pos("k_att", 1.0, "attraction gain (eq. 2)", high=MAX_GAIN, typical=(0.1, 20.0)),
    _nonneg("k_rep", 100.0, "repulsion gain (eq. 3)", typical=(0.0, 500.0)),
    _pos("rho0", 5.0, "influence radius of an obstacle point (eq. 3)", "m", typical=(0.5, 15.0)),
    _pos("step", 0.5, "distance moved per step", "m", typical=(0.05, 2.0)),
    Param("max_steps", 2000, "int", low=1, high=MAX_APF_STEPS, doc="steps before giving up", typical=(10, 10000)),
    _pos("goal_tolerance", None, "reached within this distance (null: one step)", "m", nullable=True),
    Param("repulsion", "boundary", "choice", choices=("boundary", "nearest"),
          doc="sum over the boundary points in range (eq. 4) or the nearest one only"),
    Param("window", 40, "int", low=2, high=MAX_APF_STEPS, doc="steps without progress before stalled or oscillating",
          typical=(2, 200)),
    _nonneg("sigma", 0.0, "relative-velocity repulsion of moving obstacles (paper 001, eq. 9)", typical=(0.0, 50.0)),
    _pos("speed", 1.0, "robot speed, for the moving obstacles' clock", "m/s", high=MAX_SPEED, typical=(0.1, 5.0)),
)

#: The improved APF's additions (paper 000, eqs. 7-10, Figs. 4-6).
IAPF_EXTRA = (
    Param("theta1", math.radians(30), "float", low=0, high=math.pi, nullable=True, unit="rad",
          doc="steering limit per step (eq. 7); null or 0 for none"),
    _nonneg("m_d", 0.6, "distance factor constant (eq. 9); null for the classic repulsion", nullable=True,
            high=1e3, typical=(0.0, 2.0)),
    Param("theta", math.pi / 2, "float", low=0, high=math.pi, low_open=True, unit="rad",
          doc="upper end of the angle range of the distance factor"),
    Param("virtual_target", True, "bool", doc="set a virtual target on the left when progress stops"),
    Param("max_virtual", 5, "int", low=0, high=1000, doc="virtual targets a run may set", typical=(0, 20)),
    _pos("virtual_distance", None, "how far left the virtual target goes (null: 2 rho0)", "m", nullable=True),
    Param("motion", "vehicle", "choice", choices=("vehicle", "turn-in-place"),
          doc="move as the scene's vehicle (an Ackermann car drives arcs within its turning radius) or as a "
              "robot that turns in place, eq. 7 alone, whatever the vehicle"),
    Param("brake", True, "bool",
          doc="a car drives only the clear part of each step and stops before an obstacle (false: a car that "
              "cannot brake drives every step in full); the car backs up when the vehicle may reverse"),
    Param("collision", "own", "choice", choices=("own", "footprint"),
          doc="what a step must keep clear of: the planner's own cells (the IAPF: its centre against the real "
              "obstacles' cells; IAPF-IA*: against the dilated planning grid) or the robot's footprint against the "
              "real obstacles (the problem's collision model, as cells a step's centre may enter)"),
)
IAPF_PARAMS = APF_PARAMS + IAPF_EXTRA

#: Grid A*'s settings (paper 000's IA*: six moves, Manhattan; paper 001: a weight gamma).
GRID_SEARCH_PARAMS = (
    Param("moves", 8, "choice", choices=(4, 6, 8), doc="neighbourhood"),
    Param("heuristic", "octile", "choice", choices=tuple(HEURISTICS), doc="h(n); zero is Dijkstra"),
    _nonneg("weight", 1.0, "heuristic weight gamma (paper 001, eq. 2)", typical=(0.0, 5.0)),
    Param("corner_cutting", False, "bool", doc="allow diagonal moves past obstacle corners"),
    Param("six", "steer", "choice", choices=SIX_MODES, doc="reading of six directions (moves=6)"),
    Param("record_searched", False, "bool", doc="keep the expanded cells (arrays['searched']) for plots"),
)


#: A*'s own choices: which search answers (``method``) and its open list (``open_list``).
ASTAR_PARAMS = GRID_SEARCH_PARAMS + (
    Param("method", "astar", "choice", choices=METHODS,
          doc="astar; jps (the same shortest length by jump point search); auto: the faster of the two on "
              "this map (plain 8-move octile search only)"),
    Param("open_list", "auto", "choice", choices=OPEN_LISTS,
          doc="buckets: the bucketed open list (about twice as fast, exact; consistent weight * h only); heap; "
              "auto: buckets where they apply"),
)


def _search_unit(p) -> str:
    if p.get("method") in ("jps", "auto"):
        return "nodes or jump points"
    return "states" if p.get("moves") == 6 and p.get("six") == "steer" else "nodes"


def _exact(pb, res):
    """A grid path from the exact start pose to the exact goal (not their cells' centres)."""
    return exact_endpoints(res, pb.grid, pb.start.xy, pb.goal.xy)


def _run_astar(pb, **p):
    return _exact(pb, astar(pb.grid, pb.start_cell, pb.goal_cell, start_heading=pb.start.heading, **p))


def _run_jps(pb, **p):
    return _exact(pb, jps(pb.grid, pb.start_cell, pb.goal_cell, **p))


def _run_dstar(pb):
    return _exact(pb, dstar(pb.grid, pb.start_cell, pb.goal_cell))


def _footprint(pb) -> tuple:
    """The moving discs grown by the robot's radius: a robot's centre outside them keeps its body clear."""
    return tuple(m.grown(pb.robot_radius) for m in pb.moving)


def _timed(pb, res):
    """Adds ``info["min_moving_clearance"]`` (body edge to disc edge, m) to a run among moving discs."""
    if pb.moving and "time" in res.arrays and len(res.points):
        pts = res.points[: len(res.arrays["time"])]
        res.info["min_moving_clearance"] = min_moving_clearance(pts, res.arrays["time"][: len(pts)], pb.moving,
                                                                pb.robot_radius)
    return res


def _run_apf(pb, **p):
    return _timed(pb, apf(pb.grid, pb.start.as_tuple(), pb.goal.xy, collision_grid=pb.collision_grid,
                          moving=_footprint(pb), **p))


def _run_apf_goal(pb, **p):
    return _timed(pb, apf_goal(pb.grid, pb.start.as_tuple(), pb.goal.xy, collision_grid=pb.collision_grid,
                               moving=_footprint(pb), **p))


def _car(pb, motion) -> dict:
    """An Ackermann vehicle's curvature limit for the improved APF; other robots turn in place."""
    v = pb.vehicle
    if not v.can_turn_in_place and motion == "vehicle":  # an Ackermann car
        return {"max_curvature": v.max_curvature, "reverse": v.reverse}
    return {}


def footprint_cells(pb):
    """The planning grid's cells a step's centre may enter with the robot's footprint clear of the real obstacles.

    Judged by the problem's collision model (:meth:`Problem.collision`, the footprint against the real
    obstacles): a cell is free when the disc footprint at its centre keeps at least half the cell's diagonal
    from every obstacle, so a centre anywhere in the cell keeps the footprint clear (conservative cells of the
    one model). Only for a disc footprint (a heading-free check).
    """
    model = pb.collision()
    if model.footprint.kind != "disc":
        raise ParameterError("collision='footprint' needs a disc footprint (a potential field has no body heading)")
    g = pb.grid
    rows, cols = np.indices(g.shape)
    centres = g.cell_to_world(np.column_stack([rows.ravel(), cols.ravel()]))
    keep = model.clearance(centres) >= g.resolution * math.sqrt(0.5)
    return g.replace(occupancy=~keep.reshape(g.shape), name=f"{g.name or 'map'} (footprint cells)")


def _run_iapf(pb, motion="vehicle", collision="own", **p):
    cells = pb.collision_grid if collision == "own" else footprint_cells(pb)
    return _timed(pb, iapf(pb.grid, pb.start.as_tuple(), pb.goal.xy, collision_grid=cells,
                           moving=_footprint(pb), **_car(pb, motion), **p))


def _run_iapf_ia_star(pb, motion="vehicle", collision="own", **p):
    # own: both parts keep out of the dilated layer (the IAPF part is held to the planning grid)
    cells = {} if collision == "own" else {"collision_grid": footprint_cells(pb)}
    return iapf_ia_star(pb.grid, pb.start.as_tuple(), pb.goal.xy, **cells, **_car(pb, motion), **p)


def _run_astar_apf(pb, **p):
    return _timed(pb, astar_apf(pb.grid, pb.start.as_tuple(), pb.goal.xy, collision_grid=pb.collision_grid,
                                moving=_footprint(pb), **p))


def _run_astar_apf_search(pb, **p):
    return _exact(pb, astar_apf_search(pb.grid, pb.start_cell, pb.goal_cell, **p))


def _run_apf_grid(pb, **p):
    return _exact(pb, apf_grid(pb.grid, pb.start_cell, pb.goal_cell, **p))


register(PlannerSpec("astar", "grid search", _run_astar, ASTAR_PARAMS, effort=_search_unit,
                     summary="A* with 4, 6 or 8 moves (paper 000's IA* with moves=6, heuristic=manhattan)"))
register(PlannerSpec("jps", "grid search", _run_jps,
                     (Param("record_searched", False, "bool", doc="keep the expanded cells for plots"),), effort="jump points",
                     summary="jump point search: 8-move A*'s optimal length, fewer expansions"))
register(PlannerSpec("dstar", "incremental search", _run_dstar, (), effort="nodes",
                     summary="D* Lite (paper 000's D*), planned once"))
register(PlannerSpec("apf", "potential field", _run_apf, APF_PARAMS, effort="steps", path_kind="samples",
                     summary="classic artificial potential field (paper 000, eqs. 2-6)"))
register(PlannerSpec(
    "apf-goal", "potential field", _run_apf_goal,
    (_pos("m", 15.0, "gravitational gain (paper 001, eqs. 3-4; Table 1)", high=MAX_GAIN, typical=(0.1, 50.0)),
     _nonneg("k", 50.0, "repulsive field constant (eqs. 7, 10; Table 1)", typical=(0.0, 500.0)),
     _pos("rho0", 2.5, "obstacle influence distance (eq. 7; Table 1's gamma)", "m", typical=(0.5, 15.0)),
     _pos("eta", 2.0, "power of the robot-goal distance in the repulsion (eq. 7: 2; Tables 2-3: 0.5)", high=10.0,
          typical=(0.25, 4.0)),
     _pos("step", 0.2, "distance moved per step (Table 1's l)", "m", typical=(0.05, 2.0)),
     Param("max_steps", 5000, "int", low=1, high=MAX_APF_STEPS, doc="steps before giving up", typical=(10, 10000)),
     APF_PARAMS[5], APF_PARAMS[6], APF_PARAMS[7],
     _nonneg("sigma", 15.0, "closing-speed repulsion of moving obstacles (eq. 9's k_v2; Table 1)",
             typical=(0.0, 50.0)),
     APF_PARAMS[9]),
    effort="steps", path_kind="samples",
    summary="paper 001's APF: repulsion scaled by the distance to the goal, zero at the goal (eqs. 3-10)"))
register(PlannerSpec("iapf", "potential field", _run_iapf, IAPF_PARAMS, effort="steps", path_kind="samples",
                     summary="improved APF: steering limit, distance factor, virtual target (paper 000, 3.1)"))
register(PlannerSpec(
    "iapf-ia*", "hybrid", _run_iapf_ia_star,
    tuple(p if p.name != "virtual_target" else Param("virtual_target", False, "bool", doc=p.doc)
          for p in IAPF_PARAMS)
    + (Param("moves", 6, "choice", choices=(4, 6, 8), doc="IA*'s neighbourhood"),
       Param("heuristic", "manhattan", "choice", choices=tuple(HEURISTICS), doc="IA*'s heuristic (eq. 12)"),
       Param("six", "steer", "choice", choices=SIX_MODES, doc="reading of six directions")),
    effort=lambda p: f"APF steps + IA* {_search_unit(p)}",
    summary="paper 000's hybrid: IAPF until it stops making progress, then IA*"))
register(PlannerSpec(
    "astar-apf", "hybrid", _run_astar_apf,
    (_pos("k_att", 15.0, "attraction gain (paper 001, Table 1)", high=MAX_GAIN),
     _nonneg("k_rep", 50.0, "repulsion gain"),
     _pos("rho0", 2.5, "influence distance", "m"), _pos("step", 0.2, "distance per step", "m"),
     _pos("waypoint_tolerance", None, "a waypoint counts as reached within this (null: rho0)", "m", nullable=True),
     Param("max_steps", 5000, "int", low=1, high=MAX_APF_STEPS, doc="steps per leg"),
     Param("moves", 8, "choice", choices=(4, 6, 8), doc="the global A*'s neighbourhood"),
     APF_PARAMS[6], APF_PARAMS[7],
     _nonneg("sigma", 15.0, "relative-velocity repulsion (paper 001, Table 1)"), APF_PARAMS[9],
     Param("force_law", "paper000", "choice", choices=FORCE_LAWS,
           doc="the legs' APF: paper 000's classic law or paper 001's goal-scaled repulsion (eqs. 7-10)"),
     _pos("eta", 2.0, "paper001 law: power of the distance to the leg's goal (eq. 7: 2; Tables 2-3: 0.5)",
          high=10.0, typical=(0.25, 4.0)),
     _pos("k_virtual", None, "attraction gain towards the inflection points (Tables 2-3's virtual point gravity, "
          "0.5; null: k_att)", high=MAX_GAIN, nullable=True)),
    effort="steps", path_kind="samples",
    summary="paper 001's fusion: the A* path's turning points as the APF's goals"))
register(PlannerSpec(
    "astar-apf-search", "grid search", _run_astar_apf_search,
    (_nonneg("k_att", 0.0, "attraction term of P(n) (paper 001, eq. 13)"),
     _nonneg("k_rep", 1.0, "repulsion term of P(n)"),
     Param("moves", 8, "choice", choices=(4, 6, 8), doc="neighbourhood"),
     Param("heuristic", "euclidean", "choice", choices=tuple(HEURISTICS), doc="H_new(n)"),
     Param("accumulate", False, "bool", doc="P(n) as a cost of entering cells instead of a term of f")),
    effort="nodes", summary="paper 001's A*_APF search, f = g + H_new + P (eqs. 12-13)"))
register(PlannerSpec(
    "apf-grid", "potential field", _run_apf_grid,
    (_pos("k_att", 1.0, "attraction gain (paper 003, eq. 3)", high=MAX_GAIN),
     _nonneg("k_rep", 1.0, "repulsion gain (eq. 4)"),
     _pos("d0", 0.5, "influence distance (eq. 4)", "m"),
     Param("max_steps", 100000, "int", low=1, high=MAX_GRID_STEPS, doc="steps before giving up")),
    effort="steps", summary="paper 003's grid potentials with steepest descent"))

_OMPL_PARAMS = (
    Param("seed", 1, "int", low=1, high=MAX_SEED, doc="OMPL's random seed"),
    Param("iterations", 20000, "int", low=1, high=MAX_ITERATIONS,
          doc="termination checks (RRT*, BIT*: the budget; others: a cap)"),
    _pos("time_limit", 1.0, "seconds, for PRM only", "s", high=MAX_TIME),
    # OMPL takes a range below 2.2e-16 for "unset" and plans with its default instead: a step, at least 1 mm
    _step("range_", None, "the planner's step (OMPL's range)", nullable=True),
    Param("simplify", True, "bool", doc="also report OMPL's simplified path"),
    _step("check_step", None, "motion-checking step (null: a quarter cell)", nullable=True),
    _pos("time_budget", 60.0, "seconds RRT, RRTConnect, RRT* and BIT* may take, whatever the iterations; "
         "then they stop (outcome 'timeout' without a path)", "s", high=MAX_TIME),
)


def _ompl_spec(name: str) -> PlannerSpec:
    def run(pb, **p):
        return ompl_plan(pb.grid, pb.start.xy, pb.goal.xy, name, **p)

    return PlannerSpec(name, "sampling", run, _OMPL_PARAMS, effort="validity checks", seeded=True,
                       summary=f"OMPL's {OMPL_PLANNERS[name]} on the dilated grid")


for _name in OMPL_PLANNERS:
    register(_ompl_spec(_name))


# -- car-like sampling: OMPL's RRT* and RRTConnect in Dubins and Reeds-Shepp space (issue 10) ---------------
from .car_sampling import car_plan_problem  # noqa: E402  (an appended block)

_CAR_PARAMS = (
    Param("seed", 1, "int", low=1, high=MAX_SEED, doc="OMPL's random seed"),
    Param("iterations", 500, "int", low=1, high=MAX_ITERATIONS,
          doc="termination checks (RRT*: the budget, its time grows with its square; RRTConnect: a cap)"),
    _step("check_step", None, "motion-checking step along the curve (null: a quarter cell)", nullable=True),
    _step("samples_step", None, "spacing of the returned samples (null: a quarter of min(cell, turning radius))",
          nullable=True),
    _pos("turning_radius", None, "smallest turning radius (null: the vehicle's; a robot that turns in place "
         "has none and is refused)", "m", nullable=True),
    _pos("time_budget", 60.0, "seconds the planner may take, whatever the iterations; then it stops "
         "(outcome 'timeout' without a path)", "s", high=MAX_TIME),
)


def _car_spec(name: str, space: str, planner: str, summary: str) -> PlannerSpec:
    def run(pb, **p):
        return car_plan_problem(pb, planner, space, name=name, **p)

    return PlannerSpec(name, "car sampling", run, _CAR_PARAMS, effort="validity checks", seeded=True,
                       path_kind="samples", summary=summary, footprint=True)


register(_car_spec("dubins-rrtstar", "dubins", "rrtstar", "OMPL's RRT* in Dubins space: a car that drives forward"))
register(_car_spec("dubins-rrtconnect", "dubins", "rrtconnect",
                   "OMPL's RRTConnect in Dubins space: a car that drives forward, first path found"))
register(_car_spec("reeds-shepp-rrtstar", "reeds-shepp", "rrtstar",
                   "OMPL's RRT* in Reeds-Shepp space: a car that may back up"))


# -- Hybrid A* for a car (issue 10) ------------------------------------------------------------------------
from .hybrid_astar import DEFAULTS as _HA, run_hybrid_astar  # noqa: E402  (an appended block)

register(PlannerSpec(
    "hybrid-astar", "car search", run_hybrid_astar,
    (_nonneg("footprint_padding", _HA["footprint_padding"], "metres the body is grown by for the search, room for "
             "the tracker's error (where the padded body finds no path, the bare body is searched)", "m", high=10,
             typical=(0.0, 0.2)),
     Param("heading_bins", _HA["heading_bins"], "int", low=8, high=720, typical=(16, 144),
           doc="heading bins of the (x, y, heading) lattice"),
     _pos("lattice_resolution", _HA["lattice_resolution"], "metres per lattice cell, at least a map cell (null: the "
          "chord of a one-bin arc over sqrt 2, or a map cell if larger)", "m", nullable=True),
     Param("reverse_penalty", _HA["reverse_penalty"], "float", low=1, high=MAX_GAIN, typical=(1.0, 5.0),
           doc="multiplies the length of every primitive (and analytic segment) driven in reverse"),
     Param("change_penalty", _HA["change_penalty"], "float", low=1, high=MAX_GAIN, typical=(1.0, 10.0),
           doc="multiplies the primitive on which forward and reverse change: each cusp adds "
               "(change_penalty - 1) primitive lengths"),
     Param("non_straight_penalty", _HA["non_straight_penalty"], "float", low=1, high=MAX_GAIN, typical=(1.0, 2.0),
           doc="multiplies the length of arcs (Nav2: 1.2)"),
     Param("cost_penalty", _HA["cost_penalty"], "float", low=0, high=MAX_GAIN, typical=(0.0, 10.0),
           doc="the clearance cost: a metre of path costs 1 + cost_penalty x the inflation field there (0: none)"),
     _nonneg("inflation_radius", _HA["inflation_radius"], "how far beyond the footprint's inscribed radius the "
             "inflation field reaches", "m", high=MAX_LENGTH, typical=(0.0, 5.0)),
     _nonneg("cost_scaling_factor", _HA["cost_scaling_factor"], "decay of the inflation field, exp(-factor x "
             "metres beyond the inscribed radius)", "1/m", typical=(0.1, 10.0)),
     Param("analytic_every", _HA["analytic_every"], "int", low=0, high=10**6, typical=(0, 50),
           doc="expansions between Reeds-Shepp / Dubins shots at the goal (0: never; more often near it)"),
     Param("heuristic_weight", _HA["heuristic_weight"], "float", low=1, high=MAX_GAIN, typical=(1.0, 3.0),
           doc="weighted A*: f = g + w h; the cost is then at most w times the lattice's best (1: exact); "
               "the found path's stretches are then shortcut by cheaper free words"),
     Param("shot_tolerance", _HA["shot_tolerance"], "float", low=1, high=MAX_GAIN, typical=(1.0, 2.0),
           doc="a shot at the goal ends the search once it costs at most this times the smallest open f "
               "(very large: the first free shot, as Nav2)"),
     _pos("time_budget", _HA["time_budget"], "seconds for the whole search; then outcome 'timeout'", "s",
          high=MAX_TIME, typical=(0.1, 30.0)),
     _step("step", _HA["step"], "spacing of the returned samples (null: a quarter cell)", nullable=True),
     _step("check_step", _HA["check_step"], "spacing of the footprint checks along every curve (null: half a "
           "cell, at most 0.1 m); the footprint is grown by the motion between checks", nullable=True)),
    effort="states", path_kind="samples", footprint=True,
    summary="Hybrid A* (Nav2 Smac style) for the car's body: arcs of the turning radius over (cell, heading), "
            "Reeds-Shepp / Dubins heuristic, analytic expansion, clearance cost"))
