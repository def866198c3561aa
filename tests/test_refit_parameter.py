"""Paper 004's refit: the curve moves only because the chord parameter is re-measured (T004-F1)."""

import numpy as np
import pytest

from hybridplan.exceptions import ParameterError
from hybridplan.smoothing import polynomial_curve, smooth

PATH = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [4, 3], [4, 4], [5, 5], [6, 5], [7, 5]], dtype=float)


@pytest.mark.parametrize("degree", [2, 3, 5])
def test_a_refit_on_the_same_parameter_returns_the_same_curve(degree):
    once = polynomial_curve(PATH, degree=degree, samples=201)
    again = polynomial_curve(PATH, degree=degree, refits=5, reparametrise=False, samples=201)
    assert np.abs(once - again).max() < 1e-9


def test_a_refit_on_the_re_measured_parameter_moves_the_curve():
    once = polynomial_curve(PATH, degree=3, samples=201)
    again = polynomial_curve(PATH, degree=3, refits=1, samples=201)
    assert np.abs(once - again).max() > 1e-3


def test_reparametrise_is_checked_and_passes_through_smooth():
    with pytest.raises(ParameterError, match="reparametrise"):
        polynomial_curve(PATH, degree=3, refits=1, reparametrise="no")
    a = smooth(PATH, "poly", degree=3).report
    b = smooth(PATH, "poly", degree=3, refits=4, reparametrise=False).report
    assert a["max_deviation"] == pytest.approx(b["max_deviation"], abs=1e-9)
