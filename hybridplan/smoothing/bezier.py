"""Bezier curves in the Bernstein basis: one piece of any degree evaluated in O(n) a point, and degree elevation."""

from __future__ import annotations

import numpy as np

from ._bezier_kernel import bernstein_sum

__all__ = ["Bezier", "elevate"]


def elevate(ctrl: np.ndarray, degree: int) -> np.ndarray:
    """Bezier control points raised to ``degree`` (same curve): Q_i = i/(n+1) P_{i-1} + (1 - i/(n+1)) P_i."""
    q = ctrl
    while len(q) - 1 < degree:
        n1 = len(q)
        a = (np.arange(1, n1) / n1)[:, None]
        q = np.vstack([q[:1], a * q[:-1] + (1 - a) * q[1:], q[-1:]])
    return q


class Bezier:
    """One Bezier curve ``p(u) = sum_i C(n, i) u^i (1 - u)^(n - i) P_i``, ``0 <= u <= 1``.

    The same curve as ``BPoly(P[:, None, :], [0, 1])``, evaluated from its
    Bernstein weights instead (compiled, :mod:`._bezier_kernel`): a point
    costs ``O(n)``, not BPoly's ``O(n^2)``, which matters for paper 000's
    single Bezier with every waypoint a control point (degree 100 and more).
    The weights are summed as ratios of one another and the sum divided by
    theirs, so no binomial coefficient or power overflows at high degree; they
    are all positive, so the sum is as accurate as the control points.  ``derivative(nu)`` is again a Bezier
    (control points ``n (P_{i+1} - P_i)``).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.interpolate import BPoly
    >>> from hybridplan.smoothing.bezier import Bezier
    >>> P = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    >>> u = np.linspace(0, 1, 7)
    >>> ref = BPoly(P[:, None, :], [0.0, 1.0])
    >>> bool(np.allclose(Bezier(P)(u), ref(u)) and np.allclose(Bezier(P).derivative(2)(u), ref.derivative(2)(u)))
    True
    """

    def __init__(self, control):
        self.c = np.asarray(control, dtype=float)
        self.x = np.array([0.0, 1.0])  # one piece, as BPoly's breakpoints

    def __call__(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float).ravel()
        if len(self.c) == 1:
            return np.repeat(self.c, len(u), axis=0)
        out = np.empty((len(u), self.c.shape[1]))
        # B_i(u) = B_(n-i)(1 - u): the half u > 1/2 is evaluated mirrored, so its weights shrink along the sum
        # and u = 1 gives P_n exactly, as u = 0 gives P_0
        low = u <= 0.5
        out[low] = bernstein_sum(self.c, u[low])
        out[~low] = bernstein_sum(self.c[::-1].copy(), 1.0 - u[~low])
        return out

    def derivative(self, nu: int = 1) -> "Bezier":
        c = self.c
        for _ in range(int(nu)):
            c = (len(c) - 1) * np.diff(c, axis=0) if len(c) > 1 else np.zeros((1, c.shape[1]))
        return Bezier(c)
