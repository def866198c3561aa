"""The compiled core of :class:`hybridplan.smoothing.bezier.Bezier` (numba): the Bernstein sum at many points."""

from __future__ import annotations

import numba as nb
import numpy as np

_BIG = 1e250  # rescale the running weights past this: the largest may be 2**degree times the first


@nb.njit(cache=True)
def bernstein_sum(ctrl, t):
    """``sum_i B_i(t) P_i`` for each ``t`` in ``[0, 1/2]`` (the caller mirrors the other half).

    The Bernstein weights are summed as ratios of the first,
    ``B_(i+1) / B_i = (n - i) / (i + 1) * t / (1 - t)``, and the sum is divided
    by theirs: the weights add up to one, so no power of ``t`` or ``1 - t``
    and no binomial coefficient is ever formed, and nothing overflows
    whatever the degree (the running weights are rescaled as they grow).
    Where ``t`` is 0 the point is ``P_0`` exactly.
    """
    n = ctrl.shape[0] - 1
    dim = ctrl.shape[1]
    out = np.empty((t.shape[0], dim))
    ratio = np.empty(n)
    for i in range(n):
        ratio[i] = (n - i) / (i + 1.0)
    acc = np.empty(dim)
    for k in range(t.shape[0]):
        q = t[k] / (1.0 - t[k])
        w, total = 1.0, 1.0
        for d in range(dim):
            acc[d] = ctrl[0, d]
        for i in range(n):
            w *= ratio[i] * q
            if w == 0.0:
                break  # t = 0, or the weights have fallen below anything that counts
            total += w
            for d in range(dim):
                acc[d] += w * ctrl[i + 1, d]
            if w > _BIG:
                w /= _BIG
                total /= _BIG
                for d in range(dim):
                    acc[d] /= _BIG
        for d in range(dim):
            out[k, d] = acc[d] / total
    return out
