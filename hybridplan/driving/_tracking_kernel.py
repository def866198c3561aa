"""The compiled core of path tracking (numba): the bicycle step, the path queries and the control loop.

:func:`hybridplan.driving.tracking.track` checks the arguments, builds the
path's segments and checks the footprint against the obstacles afterwards;
this module drives the car.  The controllers and the model are described
there.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: How a simulated run ends: at ``max_time``, or across the goal line.
TIMEOUT, CROSSED = 0, 1


@nb.njit(cache=True)
def bicycle_step(x, y, theta, kappa, speed, dt):
    """One exact step of the kinematic bicycle model at constant curvature ``kappa = tan(delta) / L``.

    The rear axle runs along the arc of curvature ``kappa`` and length
    ``speed * dt`` (a straight segment when ``kappa`` is 0): exact for a
    steering held over the step.

    Examples
    --------
    >>> import math
    >>> x, y, th = bicycle_step(0.0, 0.0, 0.0, 0.5, 1.0, 2 * math.pi)   # half a circle of radius 2
    >>> round(x, 9) + 0.0, round(y, 9), round(th, 9)
    (0.0, 4.0, 3.141592654)
    """
    ds = speed * dt
    dth = kappa * ds
    if abs(dth) < 1e-9:  # straight (the arc formula loses precision)
        mid = theta + dth / 2
        return x + ds * math.cos(mid), y + ds * math.sin(mid), theta + dth
    return (x + (math.sin(theta + dth) - math.sin(theta)) / kappa,
            y - (math.cos(theta + dth) - math.cos(theta)) / kappa, theta + dth)


@nb.njit(cache=True, inline="always")
def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


@nb.njit(cache=True)
def nearest(seg, px, py, i0, ahead):
    """Nearest point to ``p`` on segments ``i0 ..`` up to ``ahead`` m of arc on: (index, qx, qy, dist, arc).

    ``seg`` rows: start x, y, direction x, y (the whole segment), length, arc
    length at the start.  A tie at a shared vertex goes to the later segment:
    progress.
    """
    best, bj, bqx, bqy, bs = math.inf, i0, 0.0, 0.0, 0.0
    stop = seg[i0, 5] + ahead
    for j in range(i0, seg.shape[0]):
        if j > i0 + 1 and seg[j, 5] > stop:   # the next segment always, then up to ``ahead``
            break
        ax, ay, dx, dy, n = seg[j, 0], seg[j, 1], seg[j, 2], seg[j, 3], seg[j, 4]
        u = ((px - ax) * dx + (py - ay) * dy) / (n * n)
        u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
        qx, qy = ax + u * dx, ay + u * dy
        dist = math.hypot(qx - px, qy - py)
        if dist <= best:
            best, bj, bqx, bqy, bs = dist, j, qx, qy, seg[j, 5] + u * n
    return bj, bqx, bqy, best, bs


@nb.njit(cache=True)
def _at_arc(seg, s):
    j = min(np.searchsorted(seg[:, 5], s, side="right") - 1, seg.shape[0] - 1)
    u = min(1.0, (s - seg[j, 5]) / seg[j, 4])
    return seg[j, 0] + u * seg[j, 2], seg[j, 1] + u * seg[j, 3]


@nb.njit(cache=True)
def lookahead_target(seg, px, py, i, qx, qy, dist, s, Ld):
    """The first point past the progress point ``q`` (on segment ``i``) at distance ``Ld`` from ``p``."""
    if dist >= Ld:  # the car is farther off than the look-ahead: aim ``Ld`` down the path
        return _at_arc(seg, s + Ld)
    m = seg.shape[0]
    j = i
    while j < m:
        # |point - p| is convex along a segment, so the first segment ending outside holds the crossing
        if math.hypot(seg[j, 0] + seg[j, 2] - px, seg[j, 1] + seg[j, 3] - py) >= Ld:
            break
        j += 1
    if j == m:
        return seg[m - 1, 0] + seg[m - 1, 2], seg[m - 1, 1] + seg[m - 1, 3]
    ax, ay = (qx, qy) if j == i else (seg[j, 0], seg[j, 1])
    dx, dy = seg[j, 0] + seg[j, 2] - ax, seg[j, 1] + seg[j, 3] - ay
    wx, wy = ax - px, ay - py
    qa, qb, qc = dx * dx + dy * dy, 2 * (dx * wx + dy * wy), wx * wx + wy * wy - Ld * Ld
    u = (-qb + math.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa) if qa > 0 else 1.0
    u = min(max(u, 0.0), 1.0)
    return ax + u * dx, ay + u * dy


@nb.njit(cache=True)
def drive(seg, n_real, goal, start, pure_pursuit, Ld, gain, softening, L, limit, max_rate, v, dt, window,
          n_steps):
    """Drive until the rear axle crosses the goal line or ``n_steps`` steps have run.

    ``goal``: x, y and the unit direction of the last segment; ``start``: x, y,
    heading.  Returns ``(traj (N, 3), steer (N - 1), curv (N - 1), upper (N),
    end, t_last)``: ``upper`` bounds each pose's distance to the real path
    from above, ``end`` is ``CROSSED`` or ``TIMEOUT``, ``t_last`` the last
    step's duration (cut short to end on the goal line).
    """
    gx, gy, ux, uy = goal[0], goal[1], goal[2], goal[3]
    traj = np.empty((n_steps + 1, 3))
    steer = np.empty(n_steps)
    curv = np.empty(n_steps)
    upper = np.empty(n_steps + 1)
    x, y, th = start[0], start[1], start[2]
    traj[0, 0], traj[0, 1], traj[0, 2] = x, y, th
    n = 1
    i_rear = i_front = 0
    end, t_last = TIMEOUT, dt
    for step in range(n_steps + 1):
        i_rear, qx, qy, dist, s = nearest(seg, x, y, i_rear, window)
        to_goal = math.hypot(x - gx, y - gy)
        upper[n - 1] = dist if i_rear < n_real else to_goal   # distance to some point of the real path
        if i_rear >= n_real - 1 and (x - gx) * ux + (y - gy) * uy >= -1e-9:   # across the goal line
            if step > 0:  # end the last step on the line: bisect the arc's time
                x0, y0, h0 = traj[n - 2, 0], traj[n - 2, 1], traj[n - 2, 2]
                lo, hi = 0.0, 1.0
                for _ in range(40):
                    mid = (lo + hi) / 2
                    xm, ym, _ = bicycle_step(x0, y0, h0, curv[n - 2], v, mid * dt)
                    if (xm - gx) * ux + (ym - gy) * uy >= 0:
                        hi = mid
                    else:
                        lo = mid
                x, y, th = bicycle_step(x0, y0, h0, curv[n - 2], v, hi * dt)
                traj[n - 1, 0], traj[n - 1, 1], traj[n - 1, 2] = x, y, th
                t_last = hi * dt
                upper[n - 1] = math.hypot(x - gx, y - gy)
            end = CROSSED
            break
        if step == n_steps:
            break
        if pure_pursuit:
            tx, ty = lookahead_target(seg, x, y, i_rear, qx, qy, dist, s, Ld)
            alpha = _wrap(math.atan2(ty - y, tx - x) - th)
            d = max(math.hypot(tx - x, ty - y), 1e-9)
            sin_a = math.sin(alpha) if abs(alpha) <= math.pi / 2 else math.copysign(1.0, alpha)
            delta = math.atan(2 * L * sin_a / d)
        else:
            fx, fy = x + L * math.cos(th), y + L * math.sin(th)
            i_front, qx, qy, _, _ = nearest(seg, fx, fy, i_front, window)
            dx, dy, ln = seg[i_front, 2], seg[i_front, 3], seg[i_front, 4]
            left = (dx * (fy - qy) - dy * (fx - qx)) / ln   # > 0: the front axle left of the path
            delta = _wrap(math.atan2(dy, dx) - th) + math.atan2(-gain * left, v + softening)
        delta = min(max(delta, -limit), limit)
        kappa = math.tan(delta) / L
        if abs(kappa) * v > max_rate:
            kappa = math.copysign(max_rate / v, kappa)
            delta = math.atan(kappa * L)
        x, y, th = bicycle_step(x, y, th, kappa, v, dt)
        traj[n, 0], traj[n, 1], traj[n, 2] = x, y, th
        steer[n - 1], curv[n - 1] = delta, kappa
        n += 1
    return traj[:n], steer[:n - 1], curv[:n - 1], upper[:n], end, t_last
