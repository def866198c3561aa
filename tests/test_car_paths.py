"""Reeds-Shepp and Dubins paths against OMPL's state spaces, and their samples against the geometry of arcs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridplan.exceptions import ParameterError
from hybridplan.planners.car_paths import (car_path, dubins_length, dubins_path, reeds_shepp_length,
                                           reeds_shepp_path)

ob = pytest.importorskip("ompl.base")
from oracles import ompl_car_distance  # noqa: E402


def ompl_distance(kind, radius, a, b):
    """OMPL's length of the shortest Reeds-Shepp or Dubins path (the oracle)."""
    return ompl_car_distance(kind == "reeds-shepp", radius, a, b)


def pose_pairs(n, seed):
    """Random pose pairs: a third close together (the CCC and CCCC words), the rest up to 30 m apart."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        a = np.array([*rng.uniform(-15, 15, 2), rng.uniform(-math.pi, math.pi)])
        b = np.array([*rng.uniform(-15, 15, 2), rng.uniform(-math.pi, math.pi)])
        if i % 3 == 0:
            b[:2] = a[:2] + rng.uniform(-4, 4, 2)
        out.append((tuple(a), tuple(b)))
    return out


PAIRS = pose_pairs(300, 20240610)
RADII = (0.5, 1.732, 3.0)


@pytest.mark.parametrize("radius", RADII)
def test_reeds_shepp_length_equals_ompl(radius):
    for a, b in PAIRS:
        ref = ompl_distance("reeds-shepp", radius, a, b)
        assert reeds_shepp_length(a, b, radius) == pytest.approx(ref, rel=1e-6, abs=1e-9), (a, b)
        assert reeds_shepp_path(a, b, radius).length == pytest.approx(ref, rel=1e-6, abs=1e-9), (a, b)


@pytest.mark.parametrize("radius", RADII)
def test_dubins_length_equals_ompl(radius):
    for a, b in PAIRS:
        ref = ompl_distance("dubins", radius, a, b)
        assert dubins_length(a, b, radius) == pytest.approx(ref, rel=1e-6, abs=1e-9), (a, b)
        p = dubins_path(a, b, radius)
        assert p.length == pytest.approx(ref, rel=1e-6, abs=1e-9)
        assert all(v >= 0 for v in p.lengths) and len(p.types) == 3


def test_the_words_cover_every_family():
    """Over the random pairs the shortest words include cusps and the four- and five-segment families."""
    words = {reeds_shepp_path(a, b, 3.0).word for a, b in PAIRS}
    shapes = {w.replace("+", "").replace("-", "").replace("L", "C").replace("R", "C") for w in words}
    assert shapes == {"CSC", "CCC", "CCCC", "CCSC", "CSCC", "CCSCC"}
    assert any(reeds_shepp_path(a, b, 1.0).cusps > 0 for a, b in PAIRS)
    dub = {dubins_path(a, b, 1.0).word for a, b in PAIRS}
    assert {"L+S+L+", "R+S+R+", "L+S+R+", "R+S+L+"} <= dub and dub & {"L+R+L+", "R+L+R+"}


def wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def check_samples(path, step):
    """The samples of ``path`` at ``step``: ends, spacing, turning, direction (what the test asserts)."""
    s = path.sample(step)
    x, y, th, d, dist, seg = s["x"], s["y"], s["heading"], s["direction"], s["s"], s["segment"]
    R = path.radius
    goal = path.end
    assert (x[0], y[0]) == pytest.approx(path.start[:2], abs=1e-12)
    assert abs(wrap(th[0] - path.start[2])) < 1e-12
    assert (x[-1], y[-1]) == pytest.approx(goal[:2], abs=1e-9)
    assert dist[-1] == pytest.approx(path.length, abs=1e-9)
    gaps = np.diff(dist)
    assert (gaps > 0).all() and (gaps <= step + 1e-9).all()
    # a gap shorter than the step only ends a stretch driven in one direction (at a cusp or the goal)
    short = np.flatnonzero(gaps < step - 1e-9)
    for i in short:
        assert i == len(gaps) - 1 or d[i + 2] != d[i + 1]
    chord = np.hypot(np.diff(x), np.diff(y))
    types = np.array(path.types)[seg[1:]]
    same = seg[1:] == seg[:-1]
    # within one segment (a sample on a joint belongs to the segment ending there)
    starts = np.concatenate([[0.0], np.cumsum(np.abs(path.lengths))])
    inside = same | np.isclose(dist[:-1], starts[seg[1:]], atol=1e-9)
    arc = inside & (types != "S")
    straight = inside & (types == "S")
    sign = np.where(types == "L", 1.0, -1.0) * d[1:]
    assert np.allclose(wrap(np.diff(th)[arc]), sign[arc] * gaps[arc] / R, atol=1e-9)
    assert np.allclose(chord[arc], 2 * R * np.sin(gaps[arc] / (2 * R)), atol=1e-9)
    assert np.allclose(wrap(np.diff(th)[straight]), 0, atol=1e-12)
    assert np.allclose(chord[straight], gaps[straight], atol=1e-9)
    # each move goes the way the car faces (forward) or the other way (reverse), at the chord's mid-heading
    mid = th[:-1] + 0.5 * wrap(np.diff(th))
    along = (np.diff(x) * np.cos(mid) + np.diff(y) * np.sin(mid)) * d[1:]
    assert np.allclose(along[inside], chord[inside], atol=1e-9)
    return s


@pytest.mark.parametrize("kind", ["reeds-shepp", "dubins"])
def test_samples_start_and_end_at_the_poses_a_step_apart(kind):
    for a, b in PAIRS[:120]:
        for R, step in ((1.0, 0.1), (2.5, 0.37)):
            p = car_path(a, b, R, kind)
            s = check_samples(p, step)
            assert (s["x"][-1], s["y"][-1]) == pytest.approx(b[:2], abs=1e-9)
            assert abs(wrap(s["heading"][-1] - b[2])) < 1e-9
            if kind == "dubins":
                assert (s["direction"] == 1).all()
            else:
                assert int((np.diff(s["direction"]) != 0).sum()) == p.cusps


def _not_tiny(v):
    # below ~1e-3 OMPL's own epsilons decide (it calls a 1e-7 rad turn on the spot zero): no oracle there
    return v == 0.0 or abs(v) >= 1e-3


@settings(max_examples=40)
@given(st.floats(-6, 6).filter(_not_tiny), st.floats(-6, 6).filter(_not_tiny),
       st.floats(-math.pi, math.pi).filter(_not_tiny), st.floats(0.3, 4.0))
def test_reeds_shepp_agrees_with_ompl_near_the_start(x, y, phi, radius):
    """Short queries, where the many-cusp words win, against the oracle (hypothesis)."""
    if math.hypot(x, y) < 1e-3 and phi != 0.0:
        return  # a turn on the spot: OMPL's Dubins space treats some of these as no motion at all
    a, b = (0.0, 0.0, 0.0), (x, y, phi)
    assert reeds_shepp_length(a, b, radius) == pytest.approx(ompl_distance("reeds-shepp", radius, a, b),
                                                             rel=1e-6, abs=1e-9)
    assert dubins_length(a, b, radius) == pytest.approx(ompl_distance("dubins", radius, a, b), rel=1e-6, abs=1e-9)


def test_analytic_cases():
    assert reeds_shepp_length((1, 2, 0.3), (1, 2, 0.3), 1.0) == pytest.approx(0.0, abs=1e-12)
    # a quarter circle left, and straight back
    assert reeds_shepp_length((0, 0, 0), (2, 2, math.pi / 2), 2.0) == pytest.approx(math.pi, rel=1e-12)
    assert dubins_length((0, 0, 0), (2, 2, math.pi / 2), 2.0) == pytest.approx(math.pi, rel=1e-12)
    p = reeds_shepp_path((0, 0, 0), (-3, 0, 0), 1.0)
    assert p.word == "S-" and p.length == pytest.approx(3.0)
    # forward only, the same pose behind the car takes a loop: longer than 3 m
    assert dubins_length((0, 0, 0), (-3, 0, 0), 1.0) > 3.0 + 2 * math.pi - 1e-9


def test_weighted_words_cost_no_more_than_the_shortest():
    def cost(p, rw, cusp):
        return sum(abs(v) * (rw if v < 0 else 1.0) for v in p.lengths) + cusp * p.cusps

    for a, b in PAIRS[:60]:
        short = reeds_shepp_path(a, b, 1.0)
        heavy = car_path(a, b, 1.0, reverse_weight=3.0, cusp_cost=2.0)
        assert cost(heavy, 3.0, 2.0) <= cost(short, 3.0, 2.0) + 1e-9
        assert heavy.length >= short.length - 1e-9
        assert np.allclose(heavy.end[:2], b[:2], atol=1e-9)


def test_bad_input_names_the_value():
    with pytest.raises(ParameterError, match="radius"):
        reeds_shepp_length((0, 0, 0), (1, 1, 0), 0.0)
    with pytest.raises(ParameterError, match="goal needs a heading"):
        dubins_path((0, 0, 0), (1, 1), 1.0)
    with pytest.raises(ParameterError, match="kind"):
        car_path((0, 0, 0), (1, 1, 0), 1.0, "bicycle")
    with pytest.raises(ParameterError, match="step"):
        dubins_path((0, 0, 0), (1, 1, 0), 1.0).sample(0)
