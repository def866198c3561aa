"""Success rates of a sweep's groups with their Wilson intervals (sweeps.ipynb)."""

import pandas as pd
import pytest

from hybridplan.analysis import success_rate
from hybridplan.analysis.sweeps import intervals_overlap, success_table
from hybridplan.exceptions import ParameterError


def _runs():
    return pd.DataFrame({"planner": ["apf"] * 4 + ["iapf"] * 4, "m_d": [None, None, 0.6, 0.6] * 2,
                         "reached": [False, False, True, False, True, True, True, False]})


def test_every_group_gets_its_rate_and_interval_and_none_is_a_group():
    t = success_table(_runs(), "m_d")
    assert list(t.index) == [None, 0.6]
    assert t.loc[0.6, "successes"] == 2 and t.loc[0.6, "runs"] == 4
    r = t.attrs["rates"][None]
    assert (r.successes, r.trials) == (2, 4) and t.loc[None, "interval"] == str(r)
    assert t.loc[None, "low (%)"] == round(100 * r.low, 1) <= 50.0 <= t.loc[None, "high (%)"]


def test_groups_by_two_columns():
    t = success_table(_runs(), ["planner", "m_d"])
    assert t.loc[("iapf", 0.6), "successes"] == 1 and t.loc[("apf", 0.6), "successes"] == 1
    assert len(t) == 4


def test_bad_columns_are_refused():
    with pytest.raises(ParameterError, match="no column"):
        success_table(_runs(), "rho0")
    with pytest.raises(ParameterError, match="boolean"):
        success_table(_runs().assign(reached=1), "planner")


def test_overlap_of_intervals():
    assert intervals_overlap(success_rate(30, 40), success_rate(28, 40))
    assert not intervals_overlap(success_rate(40, 40), success_rate(5, 40))
    with pytest.raises(ParameterError):
        intervals_overlap(0.5, success_rate(1, 2))
