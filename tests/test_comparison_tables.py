"""Paper 000's comparison tables: work in its own units, timings that nbval can mask, and the criteria of T000-F7-F12, T1, T001-F10."""

import configparser
import re
from pathlib import Path

import pandas as pd
import pytest

from hybridplan.analysis import grid_count, success_rate
from hybridplan.analysis.comparison import effort_columns, time_text
from hybridplan.exceptions import ParameterError
from hybridplan.repro.criteria import decide

UNITS = {"A*": "cells expanded", "IA*": "(cell, heading) states",
         "IAPF-IA*": {"APF steps": "apf_steps", "(cell, heading) states": "astar_expanded"}}


def _table():
    return pd.DataFrame({"planner": ["A*", "IA*", "IAPF-IA*", "IAPF-IA*"], "expanded": [1323, 280, 293, 40],
                         "apf_steps": [None, None, 15, 40], "astar_expanded": [None, None, 278, None]})


def test_effort_columns_keep_each_unit_apart():
    e = effort_columns(_table(), UNITS)
    assert list(e.columns) == ["cells expanded", "(cell, heading) states", "APF steps"]
    assert e["cells expanded"].tolist()[0] == 1323 and e["cells expanded"].isna().sum() == 3
    # the hybrid's parts go to their own units, never summed into one number
    assert e.loc[2, "APF steps"] == 15 and e.loc[2, "(cell, heading) states"] == 278
    # a hybrid that never switched has no IA* states: zero, not missing
    assert e.loc[3, "(cell, heading) states"] == 0 and e.loc[3, "APF steps"] == 40


def test_effort_columns_refuse_an_unknown_planner_or_column():
    with pytest.raises(ParameterError, match="no unit"):
        effort_columns(_table(), {"A*": "cells"})
    with pytest.raises(ParameterError, match="lacks"):
        effort_columns(_table().drop(columns="astar_expanded"), UNITS)


def test_time_text_is_masked_to_one_text_whatever_the_time():
    cfg = configparser.ConfigParser()
    cfg.read(Path(__file__).with_name("nbval_sanitize.cfg"))
    rx, repl = cfg["timings"]["regex"], cfg["timings"]["replace"]
    masked = {re.sub(rx, repl, time_text(v)) for v in (0.000123, 0.509, 7.1, 107.2, 1234.5, 98765.0)}
    assert masked == {"<TIME> ms"}
    assert time_text(float("nan")) == "n/a"
    with pytest.raises(ParameterError):
        time_text("fast")


def test_f8_is_judged_on_the_static_map_and_f8b_needs_optimal_repairs():
    assert decide("T000-F8", sharper=success_rate(0, 26)) == "not reproduced"
    assert decide("T000-F8b", repairs_optimal=False, sharper=grid_count(48, 48, what="cases")) == "not reproduced"
    # a designed grid of cases, counted with no interval: more than half, more than a quarter
    assert [decide("T000-F8b", repairs_optimal=True, sharper=grid_count(k, 48, what="cases")) for k in (25, 13, 12)] == [
        "reproduced", "partly", "not reproduced"]


def test_f9_fails_on_one_grid_run_inside_the_radius():
    assert decide("T000-F9", grid_keep=success_rate(41, 42), field_keep=success_rate(18, 18)) == "not reproduced"


def test_t1_hybrid_part_needs_both_smoothness_and_time():
    from hybridplan.analysis.statistics import mcnemar, sign_test

    # IA* ahead of both controls (the Manhattan-heuristic A* on nodes, 8-direction A* on the 45-degree test)
    base = dict(ia_fewer=success_rate(18, 20), ia_smooth=success_rate(20, 20), hybrid_smooth=success_rate(20, 20),
                ia_vs_manhattan=sign_test([9] * 18 + [1] * 2, [1] * 20),
                smooth_vs_astar=mcnemar([True] * 20, [True] * 8 + [False] * 12))
    assert decide("T000-T1", **base, hybrid_time_ratio=0.5) == "reproduced"
    assert decide("T000-T1", **base, hybrid_time_ratio=18.0) == "partly"


def test_t1_a_share_that_holds_is_not_enough_when_the_control_does_as_well():
    """The 45-degree part: IA* clears it on 17 of 20, and so does 8-direction A* on the same queries: the part fails
    (the measured case: 0 discordant queries for IA*, 2 for A*)."""
    from hybridplan.analysis.statistics import mcnemar, sign_test

    ev = dict(ia_fewer=success_rate(18, 20), ia_vs_manhattan=sign_test([9] * 18 + [1] * 2, [1] * 20),
              ia_smooth=success_rate(17, 20), hybrid_smooth=success_rate(20, 20), hybrid_time_ratio=0.5)
    same = mcnemar([True] * 17 + [False] * 3, [True] * 17 + [False] * 3)
    ahead = mcnemar([True] * 17 + [False] * 3, [True] * 5 + [False] * 15)
    assert decide("T000-T1", **ev, smooth_vs_astar=ahead) == "reproduced"
    assert decide("T000-T1", **ev, smooth_vs_astar=same) == "partly"


def test_f7_time_alone_cannot_reproduce():
    assert decide("T000-F7", longer=success_rate(0, 20), time_ratio=50.0, simplified_longer=None) == "partly"
    assert decide("T000-F7", longer=success_rate(10, 20), time_ratio=50.0, simplified_longer=None) == "partly"
    # the earlier rule: the simplified path must be longer too, and the weaker share decides the length part
    assert decide("T000-F7", longer=success_rate(20, 20), time_ratio=50.0, simplified_longer=success_rate(8, 20)) == "partly"
