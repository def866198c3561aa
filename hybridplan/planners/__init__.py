"""Planners: one problem, one result, one registry.

Every registered planner takes a :class:`~.problem.Problem` and its own
parameters and returns a :class:`~.result.PlanResult` with typed
:class:`~.result.PathMetrics`; :func:`~.registry.plan` is the one way to call
them, and :data:`~.registry.PLANNERS` holds their specs.  The grid-level
functions stay as the low-level API:

* grid search: :func:`~.grid_search.astar` (4, 6, 8 moves), :func:`~.grid_search.jps`,
  :func:`~.grid_batch.astar_many` (many queries in one compiled call);
* potential fields: :func:`~.potential.apf`, :func:`~.potential.iapf`, :func:`~.potential.apf_goal`,
  :func:`~.grid_potential.apf_grid`;
* hybrids: :func:`~.hybrids.iapf_ia_star`, :func:`~.hybrids.astar_apf`,
  :func:`~.hybrids.astar_apf_search`;
* incremental: :class:`~.dstar.DStarLite`;
* sampling baselines: :func:`~.sampling.ompl_plan`;
* car-like: :func:`~.car_sampling.car_plan` (OMPL in Dubins / Reeds-Shepp space),
  :func:`~.hybrid_astar.hybrid_astar`, and the shortest car paths
  :func:`~.car_paths.reeds_shepp_path`, :func:`~.car_paths.dubins_path`.

Compiled kernels live in private modules beside the algorithm they serve and
register their warm-ups in :mod:`.warmup`.
"""

from . import builtin  # noqa: F401  (registers the shipped planners)
from .dstar import DStarLite, dstar
from .grid_potential import apf_grid
from .grid_batch import BatchResult, astar_many
from .grid_search import astar, jps
from .hybrids import astar_apf, astar_apf_search, iapf_ia_star
from .potential import apf, apf_goal, force_field, iapf
from .problem import Pose, Problem, cell_queries
from .registry import PLANNERS, Param, PlannerSpec, check_suggested, get_spec, plan, planner_names, register, unregister
from .result import PathMetrics, PlanResult
from .sampling import ompl_plan
from .car_paths import dubins_path, reeds_shepp_path
from .car_sampling import car_plan
from .hybrid_astar import hybrid_astar
from .warmup import warm_up

__all__ = ["Problem", "Pose", "cell_queries", "PlanResult", "PathMetrics", "PLANNERS", "Param", "PlannerSpec", "plan", "register",
           "unregister", "get_spec", "check_suggested", "planner_names", "warm_up", "astar", "jps", "astar_many", "BatchResult", "apf", "apf_goal",
           "iapf", "apf_grid",
           "force_field", "iapf_ia_star", "astar_apf", "astar_apf_search", "DStarLite", "dstar", "ompl_plan", "car_plan", "hybrid_astar",
           "reeds_shepp_path", "dubins_path"]
