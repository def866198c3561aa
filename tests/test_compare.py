"""compare (the runner's front end): one row per run, rows that agree with plan, failures as rows."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridplan import data_path, load_scene
from hybridplan import compare, plan, summarise
from hybridplan.analysis.runner import ROW_COLUMNS
from hybridplan.exceptions import ParameterError
from hybridplan.planners import PLANNERS, PlannerSpec, Problem
from hybridplan.paths import start_turn_deg
from hybridplan.planners.result import PlanResult

U_TRAP = data_path("u-trap.yaml")
QUERIES = [((10, 25, 0.0), (85, 25)), ((10, 5), (90, 45)), ((60, 25, math.pi), (10, 25))]


@pytest.fixture(scope="module")
def scene():
    return load_scene(U_TRAP)


@pytest.fixture(scope="module")
def table(scene):
    planners = {"A*": "astar", "IA*": ("astar", {"moves": 6, "heuristic": "manhattan"}), "APF": "apf", "RRT": "rrt"}
    return compare(scene, planners, queries=QUERIES, runs=2, seeds=[3, 5, 8],
                            info_columns=("validity_checks",), keep_results=True)


def test_one_row_per_run_seed_and_query(table):
    # three deterministic planners x 2 runs + RRT x 3 seeds, on each of 3 queries
    assert len(table) == (3 * 2 + 3) * len(QUERIES)
    counts = table.groupby(["planner", "query"]).size()
    assert (counts.loc[["A*", "IA*", "APF"]] == 2).all() and (counts.loc["RRT"] == 3).all()
    assert list(table.columns) == list(ROW_COLUMNS[:-2]) + ["validity_checks", "run_ms", "error", "result"]
    rrt = table[table["planner"] == "RRT"]
    assert sorted(rrt["seed"].unique().tolist()) == [3, 5, 8]
    assert table.loc[table["planner"] != "RRT", "seed"].isna().all()
    assert (table["error"] == "").all()


def test_rows_agree_with_plan(scene, table):
    for _, row in table[table["run"] == 0].iterrows():
        q = Problem.from_scene(scene).with_endpoints(*QUERIES[row["query"]])
        params = {"A*": {}, "IA*": {"moves": 6, "heuristic": "manhattan"}, "APF": {}, "RRT": {"seed": row["seed"]}}
        direct = plan(q, row["algorithm"], **params[row["planner"]])
        assert row["reached"] == direct.reached and row["outcome"] == direct.outcome
        if direct.reached:
            assert row["length"] == pytest.approx(direct.length, rel=1e-12)
            assert row["min_clearance"] == pytest.approx(direct.metrics.min_clearance, rel=1e-12)
        assert row["expanded"] == direct.expanded
        assert row["result"].length == row["length"] or not row["reached"]


def test_deterministic_runs_repeat_and_seeds_differ(table):
    det = table[table["planner"].isin(["A*", "IA*", "APF"])]
    spread = det.groupby(["planner", "query"])[["length", "expanded"]].nunique(dropna=False)
    assert (spread == 1).all().all()
    rrt = table[(table["planner"] == "RRT") & (table["query"] == 0)]
    assert rrt["length"].nunique() == 3          # three seeds, three different trees
    assert (rrt["validity_checks"] > 0).all()
    assert table.loc[table["planner"] == "A*", "validity_checks"].isna().all()


def test_apf_fails_in_the_trap_and_the_flag_says_so(table):
    apf = table[(table["planner"] == "APF") & (table["query"] == 0)]
    assert not apf["reached"].any() and set(apf["outcome"]) <= {"stalled", "oscillating", "max_steps"}
    assert table[(table["planner"] == "A*")]["reached"].all()


def test_start_turn_follows_the_query_heading(table):
    a = table[(table["planner"] == "IA*")].groupby("query")["start_turn_deg"].first()
    assert a[0] <= 90 and math.isnan(a[1])   # query 1 has no heading
    assert start_turn_deg([(0, 0), (1, 1)], 0.0) == pytest.approx(45.0)
    assert start_turn_deg([(0, 0), (-1, 0)], 0.0) == pytest.approx(180.0)
    assert math.isnan(start_turn_deg([(2, 2)], 0.0)) and math.isnan(start_turn_deg([(0, 0), (1, 0)], None))


def test_a_failing_query_is_a_row_not_an_exception(scene):
    inside = ((51.0, 25.0), (85.0, 25.0))  # the start is in the U's back wall
    df = compare(scene, ["astar", "rrt"], queries=[QUERIES[0], inside], runs=1, seeds=[1])
    assert len(df) == 4
    bad = df[df["query"] == 1]
    assert (bad["outcome"] == "error").all() and not bad["reached"].any()
    assert bad["error"].str.contains("InvalidEndpointError").all() and bad["length"].isna().all()
    assert df[df["query"] == 0]["reached"].all()
    with pytest.raises(Exception, match="obstacle"):
        compare(scene, ["astar"], queries=[inside], runs=1, errors="raise")


def test_a_planner_that_crashes_is_recorded(scene, monkeypatch):
    def boom(problem):
        raise RuntimeError("planner blew up")

    monkeypatch.setitem(PLANNERS, "boom", PlannerSpec("boom", "toy", boom))
    df = compare(scene, {"fine": "astar", "broken": "boom"}, runs=2)
    assert df.groupby("planner").size().to_dict() == {"broken": 2, "fine": 2}
    broken = df[df["planner"] == "broken"]
    assert (broken["outcome"] == "error").all() and broken["error"].str.startswith("RuntimeError").all()
    assert df[df["planner"] == "fine"]["reached"].all()


def test_bad_requests_are_named_before_anything_runs(scene, monkeypatch):
    calls = []
    spy = PlannerSpec("spy", "toy", lambda problem: calls.append(1) or PlanResult("spy", False, "no_path"))
    monkeypatch.setitem(PLANNERS, "spy", spy)
    with pytest.raises(ParameterError, match="unknown planner 'a-star'.*choose from"):
        compare(scene, ["spy", "a-star"])
    with pytest.raises(ParameterError, match="seeds="):
        compare(scene, {"R": ("rrt", {"seed": 2})})
    with pytest.raises(ParameterError, match="distinct"):
        compare(scene, ["spy", "spy"])
    with pytest.raises(ParameterError, match="runs"):
        compare(scene, ["spy"], runs=0)
    with pytest.raises(ParameterError, match="overwrite"):
        compare(scene, ["spy"], info_columns=("length",))
    with pytest.raises(ParameterError, match="name or"):
        compare(scene, {"x": 42})
    with pytest.raises(ParameterError, match="planner 'spy' has no parameter 'k'"):
        compare(scene, {"s": ("spy", {"k": 1})})
    assert calls == []


def test_queries_do_not_touch_the_scene(scene):
    before = (scene.start, scene.goal)
    q = Problem.from_scene(scene).with_endpoints((20, 5, 0.5), (80, 45))
    assert (scene.start, scene.goal) == before and q.start.as_tuple() == (20.0, 5.0, 0.5)
    assert q.grid is scene.planning_grid()   # the dilated map is shared, not rebuilt


def test_summarise_counts_and_medians(table):
    s = summarise(table).set_index("planner")
    assert s.loc["RRT", "runs"] == 9 and s.loc["A*", "runs"] == 6
    assert s.loc["APF", "reached"] == table[table["planner"] == "APF"]["reached"].sum()
    a = table[(table["planner"] == "A*")]
    assert s.loc["A*", "length_median"] == pytest.approx(a["length"].median())
    assert s.loc["A*", "min_clearance"] == pytest.approx(a["min_clearance"].min())
    none = pd.DataFrame({"planner": ["x"], "reached": [False], "time_ms": [1.0], "length": [np.nan], "expanded": [0],
                         "turning_points": [0], "max_turn_deg": [np.nan], "min_clearance": [np.nan]})
    row = summarise(none).iloc[0]
    assert row["runs"] == 1 and row["reached"] == 0 and math.isnan(row["length_median"])


# ------------------------------------------------------------------ success rates (analysis.statistics)

@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 500), data=st.data(), conf=st.sampled_from([0.8, 0.9, 0.95, 0.99]))
def test_success_rate_is_the_wilson_interval(n, data, conf):
    from scipy.stats import binomtest

    from hybridplan.analysis import success_rate

    k = data.draw(st.integers(0, n))
    r = success_rate(k, n, confidence=conf)
    # the oracle: SciPy's Wilson interval of the binomial test
    ci = binomtest(k, n).proportion_ci(confidence_level=conf, method="wilson")
    assert r.rate == pytest.approx(k / n)
    assert r.low == pytest.approx(max(0.0, ci.low), abs=1e-12)
    assert r.high == pytest.approx(min(1.0, ci.high), abs=1e-12)
    assert 0.0 <= r.low <= k / n <= r.high <= 1.0


@pytest.mark.parametrize("args", [(3, 2), (1, 0), (-1, 4), (1.5, 4), ([1, 0],), ([],)])
def test_success_rate_refuses_impossible_counts(args):
    from hybridplan.analysis import success_rate

    with pytest.raises(ParameterError):
        success_rate(*args)
