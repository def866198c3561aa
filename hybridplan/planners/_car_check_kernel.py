"""The compiled check of a car's curve (numba): its footprint along arcs and straights, and the curve's cost.

The car-like planners (Hybrid A*'s primitives and analytic shots) ask two
things of every segment they consider: is the footprint free along all of it,
and what does it cost beyond its length near obstacles?  Both come from one
walk along the segment, at poses ``ds`` apart:

* **Footprint.**  ``cm`` is the collision model's compiled arguments
  (:meth:`hybridplan.world.collision.CollisionModel.kernel_args`) with the
  footprint grown by the sweep margin of ``ds``
  (:func:`hybridplan.world.collision.sweep_margin`): two such poses free means
  the body is free at every pose between them, so the whole curve is checked,
  not only its samples.  Where the reference point's cell keeps ``d`` more
  than the grown footprint's reach, the next ``d - reach`` metres are free
  whatever the heading, and the walk skips them.  An endpoint that is free
  only without the margin (a start or goal pose close to an obstacle) has the
  ``ds`` next to it checked every ``ds / 8`` with ``fine``, the model grown by
  that smaller step's margin; so has every step next to a pose whose grown
  footprint collides, so a curve that grazes an obstacle by less than the
  margin is still found.
* **Cost.**  ``cost`` is a field of values in ``[0, 1]`` per cell (the
  inflation field of :mod:`hybridplan.planners.hybrid_astar`) and the body
  points it is read under; the walk adds, at poses at most a cell apart, the
  largest value under the body: the integral of the field along the curve.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..world._collision_kernel import pose_free
from ._reeds_shepp import EMPTY_SEGMENT, advance

#: Sub-steps of the first (or last) step next to an endpoint that is free only without the margin.
FINE = 8


@nb.njit(cache=True, inline="always")
def _exact(cm, wx, wy, x, y, th):
    prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts = cm
    return pose_free(prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts, wx, wy, x, y, th)


#: What :func:`pose_ok`'s memo knows of a (map cell, heading bin): nothing yet, every pose free, every pose
#: colliding, or some of each (ask the exact check).
UNKNOWN, ALL_FREE, ALL_HIT, MIXED = 0, 1, 2, 3


@nb.njit(cache=True)
def pose_ok(cm, memo, wx, wy, x, y, th):
    """The footprint of ``cm`` at ``(x, y, th)`` is free: by the memo of its map cell and heading bin, else exactly.

    ``memo = (table, bins, accept, reject, can_reject, stats)``: ``table``
    holds one of ``UNKNOWN .. MIXED`` per (cell, bin) (``bins`` 0: no memo);
    ``accept`` is ``cm``'s footprint grown by half a cell diagonal and by the
    farthest a body point moves when the heading turns half a bin, ``reject``
    it shrunk by as much (a disc: half a cell only, and one bin).  Free for
    ``accept`` at the cell's centre and the bin's heading means free for every
    pose of the cell and bin; colliding for ``reject`` means every such pose
    collides: ``reject``'s body at the centre lies inside each of theirs.
    """
    table, bins, accept, reject, can_reject, stats = memo
    stats[0] += 1
    if bins == 0:
        stats[2] += 1
        return _exact(cm, wx, wy, x, y, th)
    res, ox, oy = cm[3], cm[4], cm[5]
    W = cm[1].shape[1]
    c = int(math.floor((x - ox) / res))
    r = int(math.floor((y - oy) / res))
    if r < 0 or c < 0 or r >= cm[1].shape[0] or c >= W:
        return False
    w = 2 * math.pi / bins
    b = int(math.floor(th / w + 0.5)) % bins
    k = (r * W + c) * bins + b
    v = table[k]
    if v == UNKNOWN:
        stats[3] += 1
        cx, cy, ch = ox + (c + 0.5) * res, oy + (r + 0.5) * res, b * w
        if _exact(accept, wx, wy, cx, cy, ch):
            v = ALL_FREE
        elif can_reject and not _exact(reject, wx, wy, cx, cy, ch):
            v = ALL_HIT
        else:
            v = MIXED
        table[k] = v
    if v == ALL_FREE or v == ALL_HIT:
        stats[1] += 1
        return v == ALL_FREE
    stats[2] += 1
    return _exact(cm, wx, wy, x, y, th)


@nb.njit(cache=True)
def _fine_walk(fine, wx, wy, x, y, th, ty, sg, s0, s1, R):
    """The footprint of ``fine`` is free at ``s1`` and at ``FINE`` even sub-steps of ``(s0, s1]`` along the segment."""
    px, py, pth = advance(x, y, th, ty, sg * s1, R)
    if not _exact(fine, wx, wy, px, py, pth):  # the likeliest place of a real collision first
        return False
    for j in range(1, FINE):
        q = s0 + j * (s1 - s0) / FINE
        qx, qy, qth = advance(x, y, th, ty, sg * q, R)
        if not _exact(fine, wx, wy, qx, qy, qth):
            return False
    return True


@nb.njit(cache=True)
def segment_walk(cm, fine, memo, cost, wx, wy, x, y, th, ty, seg_len, R, ds, first, last, with_cost):
    """``(free, integral)`` of one segment of signed length ``seg_len`` from pose ``(x, y, th)`` (known free).

    ``first`` / ``last``: the segment starts / ends at an endpoint checked
    only without the margin; its neighbouring step is then walked finely.
    Elsewhere a pose whose grown footprint collides is not yet a collision:
    the step before it (and the step after, unless the next pose is free
    grown again) is walked finely, so a curve that grazes an obstacle by less
    than the margin is refused only when it comes within ``fine``'s margin.
    The segment's start needs only be free for ``fine``: its first step is
    walked finely when it is not free grown.
    ``integral`` (when ``with_cost``) is the cost's integral along the
    segment (metres), by the midpoint rule on pieces of at most a cell:
    ``cost = (field, probes)``, the cost at a pose the largest value of
    ``field`` under the ``probes`` (body-frame points: the centres of the
    discs that cover the body); it is only meaningful when ``free``.
    """
    prefix, clr, wall, res, ox, oy, inner, outer, kind, radius, verts = cm
    H, W = clr.shape
    L = abs(seg_len)
    if L < EMPTY_SEGMENT * R:
        return True, 0.0
    sg = 1.0 if seg_len >= 0 else -1.0
    n = max(1, int(math.ceil(L / ds - 1e-9)))
    h = L / n
    half = res * 0.7071067811865476
    free_until = 0.0
    # the pose before is free for the grown footprint (so the motion from it is covered); a segment's start is
    # free at least for the fine one (a bare endpoint, or the end of a segment walked finely)
    prev_grown = (not first) and pose_ok(cm, memo, wx, wy, x, y, th)
    k = 1
    while k <= n:
        s = k * h
        px, py, pth = advance(x, y, th, ty, sg * s, R)
        c = int(math.floor((px - ox) / res))
        r = int(math.floor((py - oy) / res))
        if r < 0 or c < 0 or r >= H or c >= W:
            return False, 0.0
        if last and k == n:  # the step into a bare endpoint, which the caller checks: in fine sub-steps
            for j in range(1, FINE):
                qx, qy, qth = advance(x, y, th, ty, sg * (s - h + j * h / FINE), R)
                if not _exact(fine, wx, wy, qx, qy, qth):
                    return False, 0.0
            k += 1
            continue
        grown = pose_ok(cm, memo, wx, wy, px, py, pth)
        if not (grown and prev_grown):  # the motion from the pose before is not covered: walk it finely
            if not _fine_walk(fine, wx, wy, x, y, th, ty, sg, s - h, s, R):
                return False, 0.0
        prev_grown = grown
        if grown:
            # free here and for the next d metres whatever the heading, with the reference point still on the map
            d = min(clr[r, c] - half - outer, px - ox, ox + W * res - px, py - oy, oy + H * res - py)
            if d >= h:  # skip the poses in between
                free_until = s + d
                k = max(k + 1, int(math.floor(free_until / h)) + 1)
                if last and k > n - 1:
                    k = min(k, n)  # the step before a bare goal is still walked finely
                continue
        k += 1
    total = 0.0
    if with_cost:
        field, probes = cost
        m = max(1, int(math.ceil(L / res - 1e-9)))
        for j in range(m):
            px, py, pth = advance(x, y, th, ty, sg * (j + 0.5) * L / m, R)
            cs, sn = math.cos(pth), math.sin(pth)
            worst = 0.0
            for q in range(probes.shape[0]):  # the body's part nearest an obstacle sets the cost
                qx = px + cs * probes[q, 0] - sn * probes[q, 1]
                qy = py + sn * probes[q, 0] + cs * probes[q, 1]
                c = min(max(int(math.floor((qx - ox) / res)), 0), W - 1)
                r = min(max(int(math.floor((qy - oy) / res)), 0), H - 1)
                worst = max(worst, field[r, c])
            total += worst
        total *= L / m
    return True, total


@nb.njit(cache=True)
def word_walk(cm, fine, memo, cost, wx, wy, x, y, th, types, lens, n, R, ds, first, seg_cost, with_cost):
    """A whole word from ``(x, y, th)`` to the goal: free, with each segment's cost integral in ``seg_cost``.

    The goal, its very end, is checked by the caller (without the margin);
    ``first``: the word starts at the start pose.
    """
    last = -1
    for k in range(n):
        if abs(lens[k]) >= EMPTY_SEGMENT * R:
            last = k
    started = False
    for k in range(n):
        seg_cost[k] = 0.0
        if abs(lens[k]) < EMPTY_SEGMENT * R:
            continue
        ok, c = segment_walk(cm, fine, memo, cost, wx, wy, x, y, th, types[k], lens[k], R, ds, first and not started,
                             k == last, with_cost)
        if not ok:
            return False
        seg_cost[k] = c
        started = True
        x, y, th = advance(x, y, th, types[k], lens[k], R)
    return True


def scratch(cm) -> tuple[np.ndarray, np.ndarray]:
    """The per-call vertex arrays :func:`segment_walk` places the footprint in (for callers outside compiled code)."""
    n = max(len(cm[10]), 1)
    return np.empty(n), np.empty(n)
