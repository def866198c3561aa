"""Success rates with confidence intervals, paired tests, and designed grids reported as counts.

A reproduction that says "the planner reaches the goal" after one run says
little; run over ``n`` perturbed queries it can say "``k`` of ``n``", and the
Wilson score interval says how sure that is (the interval
:func:`scipy.stats.binomtest` gives with ``method="wilson"``; the tests hold the two together).

Three rules keep the statistics honest about their samples:

* an interval only over independent instances (random queries, random
  scenes): :func:`success_rate`;
* a designed grid of settings is not a sample, so it gets a count and no
  interval: :func:`grid_count`;
* two or more variants run on the *same* instances are compared by a paired
  test, never by whether their intervals overlap: :func:`mcnemar` (two
  variants, pass/fail), :func:`cochran_q` (k variants, pass/fail) and
  :func:`sign_test` (two variants, a continuous value).

Examples
--------
>>> from hybridplan.analysis.statistics import success_rate
>>> r = success_rate(18, 20)
>>> round(r.rate, 2), round(r.low, 3), round(r.high, 3)
(0.9, 0.699, 0.972)
>>> str(r)
'18 of 20 (90 %, 95 % interval 70-97 %)'
>>> success_rate([True, False, True, True]).successes
3
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

from ..checks import number, whole
from ..exceptions import ParameterError
from ..text import excerpt

__all__ = ["SuccessRate", "success_rate", "GridCount", "grid_count", "PairedTest", "mcnemar", "cochran_q",
           "sign_test"]


@dataclass(frozen=True)
class SuccessRate:
    """``successes`` of ``trials``, the rate and its two-sided confidence interval ``[low, high]``."""

    successes: int
    trials: int
    rate: float
    low: float
    high: float
    confidence: float = 0.95

    def __str__(self) -> str:
        return (f"{self.successes} of {self.trials} ({100 * self.rate:.0f} %, {100 * self.confidence:.0f} % "
                f"interval {100 * self.low:.0f}-{100 * self.high:.0f} %)")

    def to_dict(self) -> dict:
        return {"successes": self.successes, "trials": self.trials, "rate": self.rate, "low": self.low,
                "high": self.high, "confidence": self.confidence}


def success_rate(successes, trials: int | None = None, *, confidence: float = 0.95) -> SuccessRate:
    """The share of successful runs with its Wilson score interval.

    Parameters
    ----------
    successes : int or sequence of bool
        The number of successes, or one boolean per run (``trials`` is then
        their count).
    trials : int, optional
        The number of runs; required with a count.
    confidence : float
        In (0, 1).

    Raises
    ------
    ParameterError
        No runs, more successes than runs, or a confidence outside (0, 1).
    """
    if trials is None:
        flags = np.asarray(successes)
        if flags.ndim != 1 or flags.dtype != bool:
            raise ParameterError("successes without trials must be a sequence of booleans, one per run")
        successes, trials = int(flags.sum()), len(flags)
    trials = whole(trials, "trials", low=1)
    successes = whole(successes, "successes", low=0)
    if successes > trials:
        raise ParameterError(f"successes ({successes}) cannot exceed trials ({trials})")
    confidence = number(confidence, "confidence", low=0, high=1, low_open=True, high_open=True)
    # Wilson (1927): the p whose normal test against the observed share is not rejected at this level.  The
    # closed form, not scipy.stats: importing that takes 1.6 s, in every notebook and every sweep run.
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    n, p = trials, successes / trials
    shrink = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / shrink
    half = z * math.sqrt(p * (1 - p) / n + (z / (2 * n)) ** 2) / shrink
    # at no (every) success the lower (upper) end is 0 (1) exactly; the formula leaves an ulp of rounding there
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return SuccessRate(successes, trials, p, float(low), float(high), confidence)


@dataclass(frozen=True)
class GridCount:
    """``count`` of the ``total`` settings of a designed grid: a description of the grid, not a sample."""

    count: int
    total: int
    what: str = "settings"

    def __str__(self) -> str:
        return f"{self.count} of {self.total} {self.what} (a designed grid, no interval)"


def grid_count(count, total: int | None = None, what: str = "settings") -> GridCount:
    """How many settings of a designed grid show something, with no confidence interval.

    The settings of a sweep (every dilation from 0 to 0.35 m by 1 cm, say) are
    chosen, not drawn: neighbouring settings give related paths, and the
    share depends on where the grid's ends were put.  A Wilson interval over
    them would describe a population that does not exist, so the count is
    reported as it is.

    Parameters
    ----------
    count : int or sequence of bool
        The settings that show it, or one boolean per setting.
    total : int, optional
        The grid's size; required with a count.
    what : str
        The noun of the grid's members ("settings", "cells", "variants").

    Examples
    --------
    >>> str(grid_count(19, 684))
    '19 of 684 settings (a designed grid, no interval)'
    >>> grid_count([True, False, True], what="cells").count
    2
    """
    if total is None:
        flags = np.asarray(count)
        if flags.ndim != 1 or flags.dtype != bool:
            raise ParameterError("count without total must be a sequence of booleans, one per setting")
        count, total = int(flags.sum()), len(flags)
    total = whole(total, "total", low=1)
    count = whole(count, "count", low=0)
    if count > total:
        raise ParameterError(f"count ({count}) cannot exceed total ({total})")
    if not isinstance(what, str) or not what:
        raise ParameterError(f"what must be a non-empty string, got {excerpt(what)}")
    return GridCount(count, total, what)


@dataclass(frozen=True)
class PairedTest:
    """The result of a paired test: its name, statistic, two-sided p-value, and the counts it rests on.

    ``text`` says what was counted; ``str()`` adds the p-value.
    """

    test: str
    statistic: float
    pvalue: float
    n: int
    text: str

    def __str__(self) -> str:
        return f"{self.text}, {self.test} p {_p(self.pvalue)}"


def _p(p: float) -> str:
    return "< 0.001" if p < 0.001 else f"= {p:.3f}"


def _pair(a, b, name: str) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(a), np.asarray(b)
    if a.ndim != 1 or a.shape != b.shape or len(a) == 0:
        raise ParameterError(f"{name} takes two 1-D sequences of the same non-zero length, one value per "
                             f"instance; got shapes {a.shape} and {b.shape}")
    return a, b


def _binomial_two_sided(k: int, n: int) -> float:
    """Exact two-sided p-value of ``k`` of ``n`` under p = 1/2 (:func:`scipy.stats.binomtest`)."""
    if n == 0:
        return 1.0
    from scipy.stats import binomtest  # 1.6 s to import: only when a paired test is asked for

    return float(binomtest(k, n, 0.5).pvalue)


def mcnemar(a, b) -> PairedTest:
    """McNemar's exact test: do two variants succeed equally often on the same instances?

    Only the discordant instances inform the comparison: ``b_only`` where the
    first variant fails and the second succeeds, and ``a_only`` the reverse.
    Under the hypothesis of no difference each discordant instance goes
    either way with probability 1/2, so the p-value is the exact two-sided
    binomial test of ``a_only`` of ``a_only + b_only``.

    Parameters
    ----------
    a, b : sequence of bool
        One outcome per instance, in the same order for both variants.

    Returns
    -------
    PairedTest
        ``statistic`` is ``a_only``; ``n`` the number of discordant instances.

    Examples
    --------
    >>> both = [True] * 10 + [False] * 21         # 31 instances where the two agree
    >>> t = mcnemar([True] * 8 + [False] + both, [False] * 8 + [True] + both)
    >>> t.statistic, t.n, round(t.pvalue, 4)
    (8, 9, 0.0391)
    >>> str(t)
    '40 paired instances: 8 where only the first succeeds, 1 where only the second, McNemar exact p = 0.039'
    """
    a, b = _pair(a, b, "mcnemar")
    if a.dtype != bool or b.dtype != bool:
        raise ParameterError("mcnemar takes booleans (success per instance)")
    a_only, b_only = int((a & ~b).sum()), int((~a & b).sum())
    n = a_only + b_only
    return PairedTest("McNemar exact", a_only, _binomial_two_sided(a_only, n), n,
                      f"{len(a)} paired instances: {a_only} where only the first succeeds, {b_only} where only "
                      "the second")


def cochran_q(table) -> PairedTest:
    """Cochran's Q test: do k variants succeed equally often on the same instances?

    ``table`` has one row per instance and one column per variant (booleans).
    With column totals C_j, row totals R_i and grand total N,
    Q = (k - 1) (k sum C_j^2 - N^2) / (k N - sum R_i^2), referred to the
    chi-squared distribution with k - 1 degrees of freedom (rows that are
    all successes or all failures add nothing to either sum's difference).
    For k = 2 it is McNemar's chi-squared without continuity correction.

    Parameters
    ----------
    table : 2-D array of bool, shape (instances, variants)

    Returns
    -------
    PairedTest
        ``statistic`` is Q; ``n`` the number of instances.

    Examples
    --------
    >>> t = cochran_q([[1, 1, 0], [1, 0, 0], [1, 1, 1], [0, 0, 0], [1, 0, 0], [1, 1, 0]])
    >>> round(t.statistic, 3), round(t.pvalue, 4)
    (6.0, 0.0498)
    >>> cochran_q([[1, 1], [0, 0]]).pvalue  # no instance tells the variants apart
    1.0
    """
    x = np.asarray(table)
    if x.ndim != 2 or x.shape[0] < 1 or x.shape[1] < 2:
        raise ParameterError(f"cochran_q takes a table of instances x variants (at least 2 variants), got shape "
                             f"{x.shape}")
    if x.dtype != bool:
        if not np.isin(x, (0, 1)).all():
            raise ParameterError("cochran_q takes booleans or 0/1 (success per instance and variant)")
        x = x.astype(bool)
    n_rows, k = x.shape
    col, row = x.sum(axis=0).astype(float), x.sum(axis=1).astype(float)
    total = float(col.sum())
    denominator = k * total - float((row ** 2).sum())
    if denominator == 0:  # every instance all-success or all-failure: nothing to compare
        q, p = 0.0, 1.0
    else:
        q = (k - 1) * (k * float((col ** 2).sum()) - total ** 2) / denominator
        from scipy.stats import chi2

        p = float(chi2.sf(q, k - 1))
    return PairedTest("Cochran's Q", q, p, n_rows,
                      f"{k} variants on the same {n_rows} instances (successes {', '.join(str(int(c)) for c in col)}): "
                      f"Q = {q:.2f}, df = {k - 1}")


def sign_test(a, b) -> PairedTest:
    """The sign test for paired continuous values: is the first variant's value above the second's as often as below?

    Instances where the two are equal (ties) are dropped; under the
    hypothesis of no difference each remaining instance is above or below
    with probability 1/2, so the p-value is the exact two-sided binomial test
    of the number above.  It assumes nothing about the values' distribution.

    Parameters
    ----------
    a, b : sequence of float
        One value per instance for each variant; NaN is refused.

    Returns
    -------
    PairedTest
        ``statistic`` is the number of instances where ``a > b``; ``n`` the
        number without a tie.

    Examples
    --------
    >>> t = sign_test([1.2, 1.5, 1.1, 1.3, 1.0, 1.4], [1.0, 1.0, 1.0, 1.0, 1.0, 1.5])
    >>> t.statistic, t.n, round(t.pvalue, 4)
    (4, 5, 0.375)
    """
    a, b = _pair(a, b, "sign_test")
    a, b = a.astype(float), b.astype(float)
    if np.isnan(a).any() or np.isnan(b).any():
        raise ParameterError("sign_test: a value is NaN; drop the instances where either variant has none")
    above, below = int((a > b).sum()), int((a < b).sum())
    n = above + below
    return PairedTest("sign test", above, _binomial_two_sided(above, n), n,
                      f"{len(a)} paired instances: first above on {above}, below on {below}, "
                      f"{len(a) - n} ties")
