"""Paired tests and designed-grid counts (hybridplan.analysis.statistics) against hand computations and oracles."""

import math

import numpy as np
import pytest

from hybridplan.analysis.statistics import cochran_q, grid_count, mcnemar, sign_test
from hybridplan.exceptions import ParameterError


def exact_two_sided(k, n):
    """Oracle: the two-sided exact binomial p at 1/2, summing every outcome no likelier than k (math.comb only)."""
    if n == 0:
        return 1.0
    probs = [math.comb(n, i) / 2 ** n for i in range(n + 1)]
    return min(1.0, sum(p for p in probs if p <= probs[k] * (1 + 1e-12)))


def test_mcnemar_by_hand():
    # 8 discordant one way, 1 the other: p = 2 * (C(9,0) + C(9,1)) / 2^9 = 20 / 512
    a = np.array([True] * 8 + [False] + [True] * 5 + [False] * 6)
    b = np.array([False] * 8 + [True] + [True] * 5 + [False] * 6)
    t = mcnemar(a, b)
    assert (t.statistic, t.n) == (8, 9)
    assert t.pvalue == pytest.approx(20 / 512, rel=1e-12)
    assert "8 where only the first" in str(t) and "p = 0.039" in str(t)
    # symmetric in the variants; no discordant instance: p = 1
    assert mcnemar(b, a).pvalue == pytest.approx(t.pvalue)
    assert mcnemar(a, a).pvalue == 1.0 and mcnemar(a, a).n == 0


@pytest.mark.parametrize("seed", range(5))
def test_mcnemar_against_the_binomial_oracle(seed):
    rng = np.random.default_rng(seed)
    a, b = rng.random(40) < 0.6, rng.random(40) < 0.4
    t = mcnemar(a, b)
    assert t.pvalue == pytest.approx(exact_two_sided(int((a & ~b).sum()), int((a ^ b).sum())), rel=1e-9)


def test_cochran_q_by_hand():
    # columns 5, 3, 1 of N = 9; rows 2, 1, 3, 0, 1, 2: Q = 2 (3 * 35 - 81) / (27 - 19) = 6; df 2: p = exp(-3)
    t = cochran_q([[1, 1, 0], [1, 0, 0], [1, 1, 1], [0, 0, 0], [1, 0, 0], [1, 1, 0]])
    assert t.statistic == pytest.approx(6.0)
    assert t.pvalue == pytest.approx(math.exp(-3), rel=1e-9)
    assert "3 variants on the same 6 instances" in t.text


@pytest.mark.parametrize("seed", range(4))
def test_cochran_q_with_two_variants_is_mcnemars_chi_squared(seed):
    rng = np.random.default_rng(seed)
    x = rng.random((30, 2)) < [0.7, 0.4]
    b, c = int((x[:, 0] & ~x[:, 1]).sum()), int((~x[:, 0] & x[:, 1]).sum())
    t = cochran_q(x)
    assert t.statistic == pytest.approx((b - c) ** 2 / (b + c))
    # df 1: P(chi2 > q) = erfc(sqrt(q / 2))
    assert t.pvalue == pytest.approx(math.erfc(math.sqrt(t.statistic / 2)), rel=1e-9)


def test_cochran_q_ignores_rows_that_cannot_tell_and_refuses_bad_tables():
    base = np.array([[1, 0, 0], [1, 1, 0], [0, 1, 1], [1, 0, 1]], dtype=bool)
    padded = np.vstack([base, np.ones((5, 3), bool), np.zeros((4, 3), bool)])
    assert cochran_q(padded).statistic == pytest.approx(cochran_q(base).statistic)
    assert cochran_q(np.ones((4, 3), bool)).pvalue == 1.0
    with pytest.raises(ParameterError, match="at least 2 variants"):
        cochran_q([[1], [0]])
    with pytest.raises(ParameterError, match="0/1"):
        cochran_q([[1, 2], [0, 1]])


def test_sign_test_by_hand_and_against_the_oracle():
    t = sign_test([1.2, 1.5, 1.1, 1.3, 1.0, 1.4], [1.0, 1.0, 1.0, 1.0, 1.0, 1.5])
    assert (t.statistic, t.n) == (4, 5)  # one tie dropped
    assert t.pvalue == pytest.approx(2 * (1 + 5) / 32)
    rng = np.random.default_rng(7)
    for _ in range(5):
        a, b = rng.normal(size=25).round(1), rng.normal(size=25).round(1)
        t = sign_test(a, b)
        assert t.pvalue == pytest.approx(exact_two_sided(int((a > b).sum()), int((a != b).sum())), rel=1e-9)
    with pytest.raises(ParameterError, match="NaN"):
        sign_test([1.0, float("nan")], [0.0, 0.0])
    with pytest.raises(ParameterError, match="same non-zero length"):
        sign_test([1.0, 2.0], [1.0])


def test_exact_p_is_a_true_size_under_the_null():
    # over every outcome of 10 discordant pairs, the chance of p <= 0.05 is at most 0.05
    n = 10
    size = sum(math.comb(n, k) / 2 ** n for k in range(n + 1)
               if mcnemar(np.array([True] * k + [False] * (n - k)), np.array([False] * k + [True] * (n - k))).pvalue <= 0.05)
    assert 0 < size <= 0.05


def test_grid_count_has_no_interval():
    g = grid_count(19, 684)
    assert str(g) == "19 of 684 settings (a designed grid, no interval)"
    assert "interval" not in str(grid_count([True, False], what="cells")).replace("no interval", "")
    for bad in ((5, 3), (-1, 3), (1, 0)):
        with pytest.raises(ParameterError):
            grid_count(*bad)
