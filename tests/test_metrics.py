"""Path metrics: polyline sampling, turns, distances."""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from hybridplan.paths import count_turns, max_turn_deg, point_to_polyline_distance, sample_polyline

coords = st.lists(st.tuples(st.integers(0, 30), st.integers(0, 30)), min_size=2, max_size=12)


@settings(max_examples=150, deadline=None)
@given(pts=coords, step=st.floats(0.05, 5.0))
def test_sampling_keeps_vertices_stays_on_the_path_and_respects_the_step(pts, step):
    p = np.asarray(pts, dtype=float)
    s = sample_polyline(p, step)
    seg = np.hypot(*np.diff(p, axis=0).T)
    assert len(s) == 1 + int(sum(max(math.ceil(L / step), 1) for L in seg))
    assert np.all(np.hypot(*np.diff(s, axis=0).T) <= step + 1e-9)
    assert np.allclose(s[0], p[0]) and np.allclose(s[-1], p[-1])
    for v in p:  # every vertex is a sample
        assert np.min(np.hypot(*(s - v).T)) < 1e-9
    assert np.max(point_to_polyline_distance(s, p)) < 1e-9


def test_turns_of_a_staircase():
    stairs = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]
    assert count_turns(stairs) == 3
    assert max_turn_deg(stairs) == 90.0
    assert count_turns([(0, 0), (1, 1), (2, 2)]) == 0
