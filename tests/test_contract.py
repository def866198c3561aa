"""The planner contract: every registered planner takes a Problem, checks its parameters first, says its effort unit.

Also: adding a planner is one registration (a toy planner appears in the command line, the comparison and a
sweep with nothing else edited), the spec defaults agree with the grid-level functions, and an error raised
inside a planner is never relabelled.
"""

from __future__ import annotations

import inspect
import json
import math

import numpy as np
import pytest

from hybridplan import compare, data_path, load_scene, plan, sweep
from hybridplan.cli import main
from hybridplan.exceptions import InvalidEndpointError, ParameterError
from hybridplan.planners.car_sampling import car_plan
from hybridplan.planners import (PLANNERS, Param, PathMetrics, PlannerSpec, PlanResult, Problem, apf, apf_grid, astar,
                                 astar_apf, astar_apf_search, apf_goal, iapf, iapf_ia_star, ompl_plan, register,
                                 unregister)

U_TRAP = data_path("u-trap.yaml")

#: Each shipped planner's grid-level function; the spec's defaults must be that function's own.
LOW_LEVEL = {"astar": astar, "apf": apf, "apf-goal": apf_goal, "iapf": iapf, "astar-apf": astar_apf, "astar-apf-search": astar_apf_search,
             "apf-grid": apf_grid, "rrt": ompl_plan, "rrtconnect": ompl_plan, "rrtstar": ompl_plan,
             "prm": ompl_plan, "bitstar": ompl_plan, "dubins-rrtstar": car_plan, "dubins-rrtconnect": car_plan,
             "reeds-shepp-rrtstar": car_plan}
UNITS = {"nodes", "states", "steps", "jump points", "validity checks", "APF steps + IA* states",
         "APF steps + IA* nodes"}


@pytest.fixture(scope="module")
def problem():
    return Problem.from_scene(load_scene(U_TRAP))


@pytest.fixture(scope="module")
def car_problem():
    import yaml

    from hybridplan import scene_from_dict

    data = yaml.safe_load(U_TRAP.read_text())
    car = {"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True}
    return Problem.from_scene(scene_from_dict({**data, "vehicle": car}))


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_takes_a_problem_and_returns_typed_metrics(name, problem, car_problem):
    spec = PLANNERS[name]
    car = spec.family.startswith("car")
    if car:
        with pytest.raises(ParameterError, match="turn"):   # a robot that turns in place is refused
            plan(problem, name)
        problem = car_problem
    kw = {k: v for k, v in {"iterations": 100 if car else 300, "time_limit": 0.2}.items() if k in spec.param_names}
    res = plan(problem, name, **kw)
    assert isinstance(res, PlanResult) and isinstance(res.metrics, PathMetrics)
    m = res.metrics
    assert m.reached == res.reached and m.outcome == res.outcome and m.expanded == res.expanded
    assert m.effort_unit == PLANNERS[name].effort_unit(PLANNERS[name].bind(kw)) and m.effort_unit in UNITS
    assert m.expanded > 0                      # every planner counts its effort
    assert math.isnan(m.length) != res.reached  # a length only for a path that reaches the goal
    row = m.to_row()
    assert list(row) == list(PathMetrics.__dataclass_fields__) and row["effort_unit"] == m.effort_unit
    if res.reached:
        assert m.min_clearance >= problem.robot_radius - 1e-9 or PLANNERS[name].family == "potential field"


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_rejects_an_unknown_parameter_naming_the_valid_ones(name, problem, monkeypatch):
    spec = PLANNERS[name]
    called = []
    monkeypatch.setitem(PLANNERS, name, PlannerSpec(spec.name, spec.family, lambda pb, **p: called.append(p),
                                                    spec.params, spec.effort, spec.seeded))
    with pytest.raises(ParameterError) as e:
        plan(problem, name, bogus=1)
    msg = str(e.value)
    assert f"planner {name!r} has no parameter 'bogus'" in msg
    assert all(p in msg for p in spec.param_names) and (spec.param_names or "none" in msg)
    assert called == []                         # checked before the call


@pytest.mark.parametrize("name", [n for n in PLANNERS if PLANNERS[n].params])
def test_every_parameter_value_is_checked_before_the_call(name, problem, monkeypatch):
    spec = PLANNERS[name]
    called = []
    monkeypatch.setitem(PLANNERS, name, PlannerSpec(spec.name, spec.family, lambda pb, **p: called.append(p),
                                                    spec.params, spec.effort, spec.seeded))
    for prm in spec.params:
        bad = {"float": "a string", "int": 1.5, "bool": 1, "choice": "not one of them", "text": 3}[prm.kind]
        with pytest.raises(ParameterError, match=prm.name):
            plan(problem, name, **{prm.name: bad})
        if prm.kind in ("float", "int") and prm.low is not None:
            with pytest.raises(ParameterError, match=prm.name):
                plan(problem, name, **{prm.name: prm.low - 1})
    assert called == []


@pytest.mark.parametrize("name", list(LOW_LEVEL))
def test_spec_defaults_are_the_grid_level_functions_own(name):
    sig = inspect.signature(LOW_LEVEL[name]).parameters
    for prm in PLANNERS[name].params:
        if prm.name in sig:
            default = sig[prm.name].default
            assert prm.default == default or (prm.name == "theta1" and prm.default == pytest.approx(default)), prm.name


def test_the_hybrid_spec_defaults_are_its_two_parts():
    spec = PLANNERS["iapf-ia*"]
    sig = inspect.signature(iapf_ia_star).parameters
    for name in ("moves", "heuristic", "six"):
        assert spec.param(name).default == sig[name].default
    iapf_sig = inspect.signature(iapf).parameters
    for prm in spec.params:
        if prm.name in iapf_sig and prm.name != "virtual_target":
            assert prm.default == pytest.approx(iapf_sig[prm.name].default) or prm.default == iapf_sig[prm.name].default
    assert spec.param("virtual_target").default is False   # the hybrid's answer to a trap is the switch


def test_effort_units_follow_the_parameters():
    a = PLANNERS["astar"]
    assert a.effort_unit(a.bind({})) == "nodes"
    assert a.effort_unit(a.bind({"moves": 6})) == "states"            # (cell, heading) states under the turn rule
    assert a.effort_unit(a.bind({"moves": 6, "six": "hex"})) == "nodes"
    assert PLANNERS["iapf-ia*"].effort_unit() == "APF steps + IA* states"


def test_an_error_inside_a_planner_is_not_relabelled(problem, monkeypatch):
    def broken(pb, **p):
        raise TypeError("a real bug deep inside")

    monkeypatch.setitem(PLANNERS, "broken", PlannerSpec("broken", "toy", broken))
    with pytest.raises(TypeError, match="a real bug deep inside"):
        plan(problem, "broken")


def test_endpoints_are_checked_the_same_way_for_every_planner(problem):
    bad = problem.with_endpoints((51.0, 25.0), (85.0, 25.0))   # inside the U's back wall
    for name in ("astar", "apf", "rrt", "iapf-ia*"):
        with pytest.raises(InvalidEndpointError, match="start .* inside an obstacle"):
            plan(bad, name)


def test_param_checks_and_descriptions():
    p = Param("rho0", 5.0, "float", low=0, low_open=True, unit="m", doc="influence radius")
    assert p.check(2) == 2.0 and isinstance(p.check(2), float)
    for bad in (0, -1, float("nan"), True, "5", None):
        with pytest.raises(ParameterError, match="rho0"):
            p.check(bad)
    assert p.describe() == "a number > 0 m; default 5.0. influence radius"
    assert Param("g", None, "float", nullable=True).check(None) is None
    with pytest.raises(ParameterError, match="kind"):
        Param("x", 1, "complex")
    with pytest.raises(ParameterError, match="x must be"):
        Param("x", -1, "int", low=0)                # a default outside its own range
    with pytest.raises(ParameterError, match="twice"):
        PlannerSpec("t", "toy", lambda pb: None, (Param("a", 1, "int"), Param("a", 2, "int")))
    with pytest.raises(ParameterError, match="seed"):
        PlannerSpec("t", "toy", lambda pb: None, (), seeded=True)


# ------------------------------------------------------------------ one registration, found everywhere


def _straight(pb, step=0.5):
    """A toy planner: a straight line from start to goal, reached unless it crosses an obstacle."""
    n = max(2, int(math.ceil(math.dist(pb.start.xy, pb.goal.xy) / step)) + 1)
    pts = np.linspace(pb.start.xy, pb.goal.xy, n)
    hit = bool(pb.grid.blocked(pts).any())
    return PlanResult("straight", not hit, "collided" if hit else "reached", points=pts,
                      length=float(np.hypot(*np.diff(pts, axis=0).T).sum()), expanded=n - 1)


@pytest.fixture
def toy():
    register(PlannerSpec("straight", "toy", _straight, (Param("step", 0.5, "float", low=0, low_open=True),),
                         effort="steps", summary="a straight line"))
    yield PLANNERS["straight"]
    unregister("straight")


def test_a_registered_toy_planner_is_in_the_command_line(toy, capsys, tmp_path):
    scene = tmp_path / "open.yaml"
    scene.write_text("name: open\nsize: [20, 10]\nresolution: 1.0\nrobot_radius: 0.5\nstart: [2, 5]\ngoal: [18, 5]\n")
    assert main(["plan", str(scene), "--planner", "straight", "--step", "0.25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["planner"] == "straight" and out["reached"] and out["effort_unit"] == "steps"
    assert out["expanded"] == 64                                   # 16 m in steps of 0.25 m
    assert main(["plan", str(scene), "--planner", "straight", "--weight", "2"]) == 2
    assert "--weight: does not apply to planner 'straight' (its parameters: step)" in capsys.readouterr().err


def test_a_registered_toy_planner_is_in_the_comparison_and_a_sweep(toy):
    df = compare(U_TRAP, {"line": "straight", "A*": "astar"}, runs=1)
    line = df[df["planner"] == "line"].iloc[0]
    assert line["outcome"] == "collided" and line["effort_unit"] == "steps"   # the U is in the way
    sw = sweep("straight", [U_TRAP], {"step": [0.5, 1.0]}, progress=False)
    assert sw["step"].tolist() == [0.5, 1.0] and sw["expanded"].tolist() == [150, 75]
    with pytest.raises(ParameterError, match="step must be"):
        sweep("straight", [U_TRAP], {"step": [0.0]}, progress=False)


def test_register_refuses_a_name_twice_and_a_non_spec(toy):
    with pytest.raises(ParameterError, match="registered already"):
        register(PlannerSpec("straight", "toy", _straight))
    with pytest.raises(ParameterError, match="PlannerSpec"):
        register(_straight)
