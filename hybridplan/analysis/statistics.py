"""Success rates with confidence intervals, for claims run over many perturbed instances.

A reproduction that says "the planner reaches the goal" after one run says
little; run over ``n`` perturbed queries it can say "``k`` of ``n``", and the
Wilson score interval says how sure that is (the interval
:func:`scipy.stats.binomtest` gives with ``method="wilson"``; the tests hold the two together).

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

__all__ = ["SuccessRate", "success_rate"]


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
