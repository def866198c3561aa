"""The planner registry: one spec per planner, one way to call any of them.

A :class:`PlannerSpec` says everything the rest of the project needs to know
about a planner: its name and family, the function that runs it on a
:class:`~hybridplan.planners.problem.Problem`, whether it is seeded, what its
effort count means, and its parameters (:class:`Param`: default, kind, range).
The command line, the comparison, the sweeps and the explorer read the specs;
no list of planner names exists anywhere else.

:func:`plan` binds and checks the parameters *before* the call (an unknown
name is a :class:`~hybridplan.exceptions.ParameterError` listing the valid
ones), checks the endpoints, runs the planner and adds the typed
:class:`~hybridplan.planners.result.PathMetrics`.  An error raised inside a
planner is never relabelled.

Adding a planner is one registration::

    from hybridplan.planners.registry import Param, PlannerSpec, register

    register(PlannerSpec("straight", "toy", run_straight, effort="steps",
                         params=(Param("step", 0.5, "float", low=0, low_open=True),)))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..checks import choice, number, range_text, whole
from ..driving.feasibility import feasibility
from ..exceptions import ParameterError
from ..world.scene import Scene, load_scene
from .problem import Problem
from .result import PlanResult, measure_path
from ..text import excerpt, shown

__all__ = ["Param", "PlannerSpec", "PLANNERS", "register", "unregister", "get_spec", "planner_names", "plan",
           "as_problem", "check_footprint_endpoints", "check_suggested"]

_KINDS = ("float", "int", "bool", "choice", "text")


@dataclass(frozen=True)
class Param:
    """One planner parameter: its default, its kind and its valid range.

    Parameters
    ----------
    name : str
    default : object
        The value used when the caller gives none (``None`` only with ``nullable``).
    kind : {"float", "int", "bool", "choice", "text"}
    low, high : float, optional
        The valid range (``low_open`` / ``high_open`` exclude the end).
    choices : tuple, optional
        The allowed values of a ``"choice"``.
    nullable : bool
        ``None`` is allowed (it means "derive it", e.g. a tolerance of one step).
    unit, doc : str
        For help texts, tables and the explorer.
    typical : (float, float), optional
        A range to explore in (sliders), inside the valid range; defaults to it when that is finite.

    Examples
    --------
    >>> from hybridplan.planners.registry import Param
    >>> Param("weight", 1.0, "float", low=0).check(2)
    2.0
    >>> Param("moves", 8, "choice", choices=(4, 6, 8)).check(5)
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: moves must be one of 4, 6, 8, got 5
    """

    name: str
    default: Any
    kind: str = "float"
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple = ()
    nullable: bool = False
    unit: str = ""
    doc: str = ""
    typical: tuple | None = None

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ParameterError(f"parameter {self.name!r}: kind must be one of {_KINDS}, got {excerpt(self.kind)}")
        if self.kind == "choice" and not self.choices:
            raise ParameterError(f"parameter {self.name!r}: a choice needs its choices")
        if self.default is not None or not self.nullable:
            self.check(self.default)

    def check(self, value):
        """``value`` checked and converted (``float`` for a float, ...), or a ParameterError saying what is allowed."""
        if value is None and self.nullable:
            return None
        k = self.kind
        if k == "float":
            return number(value, self.name, low=self.low, high=self.high, low_open=self.low_open,
                          high_open=self.high_open)
        if k == "int":
            return whole(value, self.name, low=self.low, high=self.high)
        if k == "bool":
            if not isinstance(value, bool):
                raise ParameterError(f"{self.name} must be true or false, got {excerpt(value)}")
            return value
        if k == "choice":
            return choice(value, self.choices, self.name)
        if not isinstance(value, str):
            raise ParameterError(f"{self.name} must be text, got {excerpt(value)}")
        return value

    def describe(self) -> str:
        """One line for help texts: kind, range or choices, default."""
        if self.kind == "choice":
            what = "one of " + ", ".join(map(str, self.choices))
        elif self.kind in ("float", "int"):
            rng = range_text(self.low, self.high, self.low_open, self.high_open)
            what = ("a whole number" if self.kind == "int" else "a number") + (f" {rng}" if rng else "")
        else:
            what = {"bool": "true or false", "text": "text"}[self.kind]
        unit = f" {self.unit}" if self.unit else ""
        null = " or null" if self.nullable else ""
        return f"{what}{unit}{null}; default {self.default!r}" + (f". {self.doc}" if self.doc else "")


@dataclass(frozen=True)
class PlannerSpec:
    """A registry entry.

    Parameters
    ----------
    name : str
        What users type (``"astar"``, ``"iapf-ia*"``, ...).
    family : str
        ``"grid search"``, ``"potential field"``, ``"hybrid"``, ``"sampling"``, ...
    run : callable
        ``run(problem, **params) -> PlanResult``, given every parameter (bound and checked).
    params : tuple of Param
    effort : str or callable
        What the result's ``expanded`` counts (``"nodes"``, ``"states"``,
        ``"steps"``, ``"validity checks"``), or ``effort(params) -> str``
        when it depends on the parameters.
    seeded : bool
        The planner is random: it takes a ``seed`` parameter and its runs differ by seed.
    path_kind : {"polyline", "samples"}
        What the result's points are: the vertices of a polyline joined by
        straight segments, whose corners are corners (grid search, OMPL's
        geometric planners), or samples along the curve the robot drives
        (potential fields, car-like planners).  The drivability report reads
        each kind accordingly.
    summary : str
        One line for listings.
    footprint : bool
        The planner checks the robot's own footprint against the real
        obstacles (the collision model), not a point against the dilated
        grid; :func:`plan` then checks the endpoints the same way.
    """

    name: str
    family: str
    run: Callable[..., PlanResult]
    params: tuple = ()
    effort: str | Callable[[dict], str] = "nodes"
    seeded: bool = False
    path_kind: str = "polyline"
    summary: str = ""
    footprint: bool = False
    _by_name: dict = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        params = tuple(self.params)
        object.__setattr__(self, "params", params)
        names = [p.name for p in params]
        if len(set(names)) != len(names):
            raise ParameterError(f"planner {self.name!r} names a parameter twice: {names}")
        if self.seeded and "seed" not in names:
            raise ParameterError(f"seeded planner {self.name!r} needs a 'seed' parameter")
        choice(self.path_kind, ("polyline", "samples"), f"planner {self.name!r}: path_kind")
        object.__setattr__(self, "_by_name", {p.name: p for p in params})

    @property
    def param_names(self) -> list[str]:
        return [p.name for p in self.params]

    def param(self, name: str) -> Param:
        try:
            return self._by_name[name]
        except KeyError:
            raise ParameterError(self._unknown(name)) from None

    def _unknown(self, name) -> str:
        valid = ", ".join(self.param_names) or "none"
        return f"planner {self.name!r} has no parameter {name!r}; its parameters: {valid}"

    def defaults(self) -> dict:
        return {p.name: p.default for p in self.params}

    def bind(self, params: dict | None = None) -> dict:
        """Every parameter's value: the defaults overridden by ``params``, each checked."""
        params = dict(params or {})
        for name in params:
            if not isinstance(name, str) or name not in self._by_name:
                raise ParameterError(self._unknown(name))
        return {p.name: p.check(params[p.name]) if p.name in params else p.default for p in self.params}

    def effort_unit(self, bound: dict | None = None) -> str:
        """What ``expanded`` counts for these (bound) parameters."""
        return self.effort(bound if bound is not None else self.defaults()) if callable(self.effort) else self.effort


#: name -> :class:`PlannerSpec`, in registration order.
PLANNERS: dict[str, PlannerSpec] = {}


def register(spec: PlannerSpec, *, replace: bool = False) -> PlannerSpec:
    """Add a planner; its name must be new unless ``replace``."""
    if not isinstance(spec, PlannerSpec):
        raise ParameterError(f"register takes a PlannerSpec, got {type(spec).__name__}")
    if spec.name in PLANNERS and not replace:
        raise ParameterError(f"a planner named {spec.name!r} is registered already")
    PLANNERS[spec.name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove a planner (for tests and plug-ins)."""
    PLANNERS.pop(name, None)


def planner_names() -> list[str]:
    """The registered planners' names, in registration order."""
    return list(PLANNERS)


def check_suggested(scene: Scene) -> None:
    """Every entry of a scene's ``planner:`` table names a registered planner and binds to its parameters.

    A typo in a planner's name would otherwise leave its entry unused without a word; the values of every entry are
    checked, not only those of the planner that runs.
    """
    for name, entry in (scene.extra.get("planner") or {}).items():
        if not isinstance(name, str) or name not in PLANNERS:
            named = shown(name) if isinstance(name, str) else excerpt(name)
            raise ParameterError(f"planner: {named}: no such planner; choose from {', '.join(PLANNERS)}")
        try:
            PLANNERS[name].bind(dict(entry or {}))
        except ParameterError as e:
            raise ParameterError(f"planner: {name}: {e}") from None


def get_spec(name: str) -> PlannerSpec:
    """The spec of a planner, or a ParameterError listing the registered ones."""
    if not isinstance(name, str) or name not in PLANNERS:
        raise ParameterError(f"unknown planner {name!r}; choose from {', '.join(PLANNERS)}")
    return PLANNERS[name]


def as_problem(where, *, dilation: float | None = None) -> Problem:
    """A :class:`Problem` from a problem, a :class:`Scene` or a scene file."""
    if isinstance(where, Problem):
        if dilation is not None and where.scene is not None:
            return Problem.from_scene(where.scene, dilation=dilation, start=where.start, goal=where.goal)
        if dilation is not None:
            raise ParameterError("dilation applies to a scene; this problem has its grid already")
        return where
    if isinstance(where, (str, Path)):
        where = load_scene(where)
    if isinstance(where, Scene):
        return Problem.from_scene(where, dilation=dilation)
    raise ParameterError(f"plan takes a Problem, a Scene or a scene file, got {type(where).__name__}")


def check_footprint_endpoints(problem: Problem) -> None:
    """An :class:`~hybridplan.exceptions.InvalidEndpointError` unless the robot's body fits at the start and the goal.

    A pose without a heading fits if some heading does (one in 72 is tried;
    the start then faces the goal, as the car planners start).
    """
    import math

    import numpy as np

    from ..exceptions import InvalidEndpointError

    model = problem.collision().conservative()
    for what, pose in (("start", problem.start), ("goal", problem.goal)):
        if not model.grid.on_map(np.array([model.grid.world_to_cell(pose.xy)]))[0]:
            raise InvalidEndpointError(f"{what} {pose.xy} is off the map (extent {model.grid.extent})")
        if pose.heading is not None:
            tries = [pose.heading]
        elif what == "start":
            tries = [math.atan2(problem.goal.y - pose.y, problem.goal.x - pose.x)]
        else:
            tries = list(np.linspace(-math.pi, math.pi, 72, endpoint=False))
        ok = model.free(np.array([[pose.x, pose.y, h] for h in tries]))
        if not ok.any():
            exact = problem.collision().free(np.array([[pose.x, pose.y, h] for h in tries])).any()
            why = ("within a cell of an obstacle's edge (the planners check its cells)" if exact
                   else "touching an obstacle or leaving the map")
            raise InvalidEndpointError(f"{what} {pose.as_tuple()}: the robot's {problem.footprint.kind} footprint is "
                                       f"{why}" + ("" if pose.heading is not None or what == "start"
                                                   else " at every heading"))


def plan(where, planner: str = "astar", *, dilation: float | None = None, **params) -> PlanResult:
    """Plan with a registered planner.

    Parameters
    ----------
    where : Problem, Scene or path
        The problem; a scene (or its file) becomes one with its grid dilated
        by ``dilation`` (default the scene's own, normally the robot radius).
    planner : str
        A name from :data:`PLANNERS`.
    **params
        The planner's parameters; the scene file's ``planner:`` mapping
        supplies suggestions, which these override.  An unknown name or a
        value out of range raises :class:`~hybridplan.exceptions.ParameterError`
        before anything runs.

    Returns
    -------
    PlanResult
        With ``metrics`` (:class:`~hybridplan.planners.result.PathMetrics`):
        clearance to the real obstacles, turns, effort and its unit,
        drivability; ``feasibility``, the drivability report under the
        problem's vehicle (read by the spec's ``path_kind``); and
        ``info["dilation"]`` and ``info["scene"]``.

    Examples
    --------
    >>> from hybridplan import data_path, plan
    >>> res = plan(data_path("patrol-100x50.yaml"), "astar", moves=8)
    >>> res.reached, res.metrics.min_clearance >= 1.5, res.metrics.effort_unit
    (True, True, 'nodes')
    >>> plan(data_path("u-trap.yaml"), "apf", bogus=1)
    Traceback (most recent call last):
    ...
    hybridplan.exceptions.ParameterError: planner 'apf' has no parameter 'bogus'; its parameters: k_att, k_rep, rho0, step, max_steps, goal_tolerance, repulsion, window, sigma, speed
    """
    spec = get_spec(planner)
    problem = as_problem(where, dilation=dilation)
    bound = spec.bind({**problem.suggested(planner), **params})
    if spec.footprint:  # the body at each endpoint, by the collision model (any heading where the goal has none)
        check_footprint_endpoints(problem)
    else:
        _ = problem.start_cell, problem.goal_cell  # endpoints checked the same way for every grid planner
    res = spec.run(problem, **bound)
    if len(res.points):
        res.feasibility = feasibility(res.points, problem.vehicle, kind=spec.path_kind,
                                      headings=res.arrays.get("heading"), clearance_fn=problem.clearance_fn,
                                      collision=problem.collision())
    res.metrics = measure_path(res, clearance_fn=problem.clearance_fn, step=problem.grid.resolution / 10,
                               effort_unit=spec.effort_unit(bound), start_heading=problem.start.heading,
                               feasibility=res.feasibility)
    res.info.update(scene=problem.name, dilation=problem.dilation)
    return res

