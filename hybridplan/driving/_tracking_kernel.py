"""The compiled core of path tracking (numba): the bicycle step, the path queries, the steering laws, the speed
and the control loop (one module, so that numba's cache of the loop is renewed whenever any of it changes).

:func:`hybridplan.driving.tracking.track` checks the arguments, prepares the
arrays and calls :func:`drive`; :mod:`hybridplan.driving.controllers`
describes the controllers.  The steering laws work in the **frame of
motion**: for a piece driven in reverse the car's heading is turned by pi
(the direction it moves in) and its steering negated, which makes a
reversing car a forward one (see :mod:`.controllers`).

The loop asks about obstacles only for Regulated Pure Pursuit, and only near
them: it keeps a lower bound of the footprint's clearance (each step lowers it
by the farthest any body point moved, ``|ds| (1 + reach |kappa|)``), and while
the bound is above the proximity distance and above what the look-ahead arc
could reach, no question is needed.  Otherwise it writes the current pose and
the arc's poses into ``query`` and returns :data:`NEED_WORLD`; the caller
answers with the collision model (the clearance of ``query[0]``, the index of
the first colliding arc pose) into ``answer``, marks it answered
(:func:`answered`) and calls again, and the loop goes on from the same state.
So the obstacles are always judged by the one collision model, exactly, and
the loop stays compiled.

The path is a table of segments (:func:`hybridplan.driving.path_pieces.piece_table`):
start x, y; direction x, y (the whole segment); length; arc length from the
piece's start; signed curvature.  Each query is given the rows ``r0 .. r1``
of one piece (``r1`` its straight extension past the piece's end).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True)
def bicycle_step(x, y, theta, kappa, speed, dt):
    """One exact step of the kinematic bicycle model at constant curvature ``kappa = tan(delta) / L``.

    The rear axle runs along the arc of curvature ``kappa`` and signed length
    ``speed * dt`` (backwards along it when negative; a straight segment when
    ``kappa`` is 0): exact for a steering held over the step, whatever the
    speed does within it.

    Examples
    --------
    >>> import math
    >>> x, y, th = bicycle_step(0.0, 0.0, 0.0, 0.5, 1.0, 2 * math.pi)   # half a circle of radius 2
    >>> round(x, 9) + 0.0, round(y, 9), round(th, 9)
    (0.0, 4.0, 3.141592654)
    >>> [round(v, 9) + 0.0 for v in bicycle_step(0.0, 0.0, 0.0, 0.5, -1.0, math.pi)]   # backwards: a quarter
    [-2.0, 2.0, -1.570796327]
    """
    ds = speed * dt
    dth = kappa * ds
    if abs(dth) < 1e-9:  # straight (the arc formula loses precision)
        mid = theta + dth / 2
        return x + ds * math.cos(mid), y + ds * math.sin(mid), theta + dth
    return (x + (math.sin(theta + dth) - math.sin(theta)) / kappa,
            y - (math.cos(theta + dth) - math.cos(theta)) / kappa, theta + dth)


@nb.njit(cache=True, inline="always")
def wrap(a):
    """The angle in ``[-pi, pi)``."""
    return (a + math.pi) % (2 * math.pi) - math.pi


@nb.njit(cache=True)
def nearest(seg, px, py, i0, ahead, r1):
    """Nearest point to ``p`` on rows ``i0 .. r1``, up to ``ahead`` m of arc on: (row, qx, qy, dist, arc).

    A tie at a shared vertex goes to the later segment: progress.
    """
    best, bj, bqx, bqy, bs = math.inf, i0, 0.0, 0.0, 0.0
    stop = seg[i0, 5] + ahead
    for j in range(i0, r1 + 1):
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
def at_arc(seg, s, r0, r1):
    """The point at arc ``s`` of the piece on rows ``r0 .. r1`` (its end if ``s`` runs past it)."""
    j = min(np.searchsorted(seg[r0:r1 + 1, 5], s, side="right") - 1, r1 - r0) + r0
    j = max(j, r0)
    u = min(1.0, (s - seg[j, 5]) / seg[j, 4])
    return seg[j, 0] + u * seg[j, 2], seg[j, 1] + u * seg[j, 3]


@nb.njit(cache=True)
def lookahead_target(seg, px, py, i, qx, qy, dist, s, Ld, r0, r1):
    """The first point past the progress point ``q`` (on row ``i``) at distance ``Ld`` from ``p``."""
    if dist >= Ld:  # the car is farther off than the look-ahead: aim ``Ld`` down the path
        return at_arc(seg, s + Ld, r0, r1)
    m = r1 + 1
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
def polyline_distances(pts, line, upper):
    """For each point, the distance to the nearest point of the polyline ``line`` (exact).

    ``upper[i]`` bounds point ``i``'s distance from above (the distance to
    some point of the line): a segment whose bounding box lies farther off
    cannot be nearest and is skipped.  Should no segment come within it (a
    wrong bound), every segment is measured.
    """
    out = np.empty(pts.shape[0])
    for i in range(pts.shape[0]):
        x, y = pts[i, 0], pts[i, 1]
        for attempt in range(2):
            best = upper[i] * (1.0 + 1e-12) + 1e-12 if attempt == 0 else math.inf
            found = False
            for k in range(line.shape[0] - 1):
                ax, ay, bx, by = line[k, 0], line[k, 1], line[k + 1, 0], line[k + 1, 1]
                if (x < min(ax, bx) - best or x > max(ax, bx) + best or y < min(ay, by) - best
                        or y > max(ay, by) + best):
                    continue
                dx, dy = bx - ax, by - ay
                den = max(dx * dx + dy * dy, 1e-300)
                t = ((x - ax) * dx + (y - ay) * dy) / den
                t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
                d = math.hypot(x - (ax + t * dx), y - (ay + t * dy))
                if d <= best:
                    best, found = d, True
            if found:
                break
        out[i] = best
    return out


@nb.njit(cache=True)
def pursuit_curvature(x, y, phi, tx, ty):
    """Pure pursuit: the curvature of the circle through the rear axle, tangent to ``phi``, through the target
    (``2 sin(alpha) / d``; a target behind the car, ``|alpha| > pi/2``, asks the full turn towards it).
    Returns ``(kappa, d)``."""
    alpha = wrap(math.atan2(ty - y, tx - x) - phi)
    d = max(math.hypot(tx - x, ty - y), 1e-9)
    sin_a = math.sin(alpha) if abs(alpha) <= math.pi / 2 else math.copysign(1.0, alpha)
    return 2 * sin_a / d, d


@nb.njit(cache=True)
def stanley_front(seg, i, qx, qy, fx, fy, phi, gain, softening, u):
    """Stanley's law at the leading, steered axle ``f`` (forward driving): the heading error plus
    ``atan(gain * e / (u + softening))``."""
    dx, dy, ln = seg[i, 2], seg[i, 3], seg[i, 4]
    left = (dx * (fy - qy) - dy * (fx - qx)) / ln   # > 0: the axle left of the path
    return wrap(math.atan2(dy, dx) - phi) + math.atan2(-gain * left, u + softening)


@nb.njit(cache=True)
def stanley_rear(seg, i, qx, qy, x, y, phi, gain, softening, u, L):
    """Stanley's law at the leading *rear* axle (reverse driving, frame of motion): heading error, the
    cross-track term, and the path's curvature fed forward, ``atan(L kappa_path)`` (the rear axle's heading is
    tangent to the circle it drives, so without it a circle leaves an offset ``(u + softening) L / (gain R)``)."""
    dx, dy, ln = seg[i, 2], seg[i, 3], seg[i, 4]
    left = (dx * (y - qy) - dy * (x - qx)) / ln
    return (wrap(math.atan2(dy, dx) - phi) + math.atan2(-gain * left, u + softening)
            + math.atan(L * seg[i, 6]))


@nb.njit(cache=True)
def speed_step(u0, ut, accel, decel, dt, dstop):
    """The next speed magnitude towards ``ut``, within ``+accel`` / ``-decel`` (m/s^2), able to stop within
    ``dstop`` m (``inf``: no stop ahead).  Returns ``(u1, h, a)``: the speed after the step, the step's
    duration (``dt``, or less when the car comes to rest inside it), the acceleration held over it.

    Before a stop the car brakes, once it must, at the constant deceleration ``u0^2 / (2 dstop)`` that ends
    exactly at the stop (at most ``decel``: beyond that it overshoots), and until then runs no faster than the
    speed from which it still can, ``u1^2 <= 2 decel (dstop - (u0 + u1) dt / 2)``.

    >>> [round(v, 9) for v in speed_step(0.1, 1.0, 2.5, 2.5, 0.05, 0.002)]   # 2 mm to go: at rest after 0.04 s
    [0.0, 0.04, -2.5]
    >>> speed_step(1.0, 1.0, 2.5, 2.5, 0.05, 0.2)      # 0.2 m to stop from 1 m/s at 2.5 m/s^2: brake now
    (0.875, 0.05, -2.5)
    >>> round(speed_step(0.0, 1.0, 2.5, 2.5, 0.05, math.inf)[0], 9)   # from rest, nothing ahead: accelerate
    0.125
    """
    if dstop < math.inf:
        if dstop <= 0.0:
            ut = 0.0
        elif u0 > 0.0 and u0 * u0 >= 2.0 * decel * dstop * (1.0 - 1e-12):
            a_req = min(u0 * u0 / (2.0 * dstop), decel)
            t_stop = u0 / a_req
            if t_stop <= dt * (1.0 + 1e-9):
                return 0.0, min(t_stop, dt), -a_req
            return u0 - a_req * dt, dt, -a_req
        else:
            b = decel * dt
            room = dstop - u0 * dt / 2.0
            cap = (-b + math.sqrt(max(b * b + 8.0 * decel * room, 0.0))) / 2.0
            ut = min(ut, max(cap, 0.0))
    if ut >= u0:
        u1 = min(ut, u0 + accel * dt)
        return u1, dt, (u1 - u0) / dt
    u1 = ut if ut > u0 - decel * dt else u0 - decel * dt
    if u1 <= 0.0:
        if u0 <= 0.0:
            return 0.0, dt, 0.0
        return 0.0, u0 / decel, -decel
    return u1, dt, (u1 - u0) / dt


#: What :func:`drive` returns: a question for the collision model, or how the run ended.
NEED_WORLD, TIMEOUT, CROSSED, BLOCKED = -1, 0, 1, 2
#: The controllers' codes.
PURE_PURSUIT, STANLEY, REGULATED = 0, 1, 2

# the float parameters ``prm``
(P_L, P_STEER, P_RATE, P_SPEED, P_DT, P_TMAX, P_WINDOW, P_ACCEL, P_DECEL, P_CUSP_TOL, P_LD, P_GAIN, P_SOFT,
 P_LA_TIME, P_LA_MIN, P_LA_MAX, P_R_REG, P_V_MIN, P_COST_DIST, P_COST_GAIN, P_V_APPROACH, P_D_APPROACH,
 P_T_COLLISION, P_ARC_STEP, P_REACH, P_WORLD) = range(26)
N_PRM = 26
# the float state ``st``: the car, the clearance bound, the last step (to cut it on the goal line), the block
(S_X, S_Y, S_TH, S_V, S_T, S_CLB, S_X0, S_Y0, S_TH0, S_V0, S_A, S_K, S_H, S_BX, S_BY, S_BTH) = range(16)
N_ST = 16
# the int state ``ist``
(I_N, I_P, I_REAR, I_FRONT, I_BLOCKED, I_MOVED, I_NQ, I_ANSWERED, I_CTRL) = range(9)
N_IST = 9


@nb.njit(cache=True)
def _cut_on_line(st, traj, spd, tim, upper, n, ex, ey, ux, uy):
    """End the last step (state ``n - 1``) where it crosses the line through ``e`` across ``u``."""
    x0, y0, h0, v0, a, k, h = st[S_X0], st[S_Y0], st[S_TH0], st[S_V0], st[S_A], st[S_K], st[S_H]
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = (lo + hi) / 2
        tau = mid * h
        xm, ym, _ = bicycle_step(x0, y0, h0, k, v0 * tau + 0.5 * a * tau * tau, 1.0)
        if (xm - ex) * ux + (ym - ey) * uy >= 0:
            hi = mid
        else:
            lo = mid
    tau = hi * h
    x, y, th = bicycle_step(x0, y0, h0, k, v0 * tau + 0.5 * a * tau * tau, 1.0)
    traj[n - 1, 0], traj[n - 1, 1], traj[n - 1, 2] = x, y, th
    spd[n - 1] = v0 + a * tau
    tim[n - 1] = tim[n - 2] + tau
    upper[n - 1] = math.hypot(x - ex, y - ey)
    st[S_X], st[S_Y], st[S_TH], st[S_V], st[S_T] = x, y, th, spd[n - 1], tim[n - 1]


@nb.njit(cache=True)
def drive(seg, first, last, pdir, pend, prm, st, ist, traj, spd, steer, curv, cmd, tim, piece, upper,
          cusp_log, query, answer):
    """Drive from the state in ``st``/``ist`` until the run ends or a question is due (module docstring).

    ``seg``: the pieces' rows; ``first``/``last``: each piece's rows (the
    last its extension); ``pdir``: +1/-1 per piece; ``pend``: each piece's
    end point and the unit direction of its last segment.  The outputs,
    filled up to ``ist[I_N]`` states: ``traj`` (x, y, heading), ``spd``
    (signed m/s), ``tim`` (s), ``piece`` (the piece whose step reached the
    state: a cusp's state ends the piece before it), ``upper`` (a
    bound on each state's distance to its piece, for the lateral error), and
    per step ``steer``, ``curv`` and ``cmd`` (the speed the controller asked
    for, before the car's limits); ``cusp_log[k]``: where and when the car
    stopped at the end of piece ``k`` (x, y, t, distance to the cusp).
    Returns :data:`CROSSED` (the goal line), :data:`BLOCKED` (at rest before an
    obstacle its look-ahead arc met), :data:`TIMEOUT` or :data:`NEED_WORLD`.
    """
    L, limit, max_rate, v_des, dt = prm[P_L], prm[P_STEER], prm[P_RATE], prm[P_SPEED], prm[P_DT]
    t_max, window, accel, decel, cusp_tol = prm[P_TMAX], prm[P_WINDOW], prm[P_ACCEL], prm[P_DECEL], prm[P_CUSP_TOL]
    gain, soft = prm[P_GAIN], prm[P_SOFT]
    ctrl = ist[I_CTRL]
    world = prm[P_WORLD] > 0
    reach = prm[P_REACH]
    cap = traj.shape[0]
    n_pieces = first.shape[0]
    while True:
        n, p = ist[I_N], ist[I_P]
        x, y, th, v, t = st[S_X], st[S_Y], st[S_TH], st[S_V], st[S_T]
        d, r0, r1 = pdir[p], first[p], last[p]
        i_rear, qx, qy, dist, s = nearest(seg, x, y, ist[I_REAR], window, r1)
        ist[I_REAR] = i_rear
        ex, ey, ux, uy = pend[p, 0], pend[p, 1], pend[p, 2], pend[p, 3]
        to_end = math.hypot(x - ex, y - ey)
        if piece[n - 1] == p:   # (a state at a cusp keeps its bound on the piece it ended)
            upper[n - 1] = dist if i_rear < r1 else to_end   # distance to some point of the piece
        line = (x - ex) * ux + (y - ey) * uy             # >= 0: across the piece's end line
        d_rem = seg[r1, 5] - s                           # arc left to the piece's end
        final = p == n_pieces - 1
        if final and i_rear >= r1 - 1 and line >= -1e-9:   # across the goal line
            if ist[I_MOVED] == 1 and n > 1:
                _cut_on_line(st, traj, spd, tim, upper, n, ex, ey, ux, uy)
            return CROSSED
        # at rest at the cusp (or past its line, near the piece's end: not a piece that loops back past it)
        if not final and v == 0.0 and (d_rem <= cusp_tol or (i_rear >= r1 - 1 and line >= -1e-9)):
            cusp_log[p, 0], cusp_log[p, 1], cusp_log[p, 2], cusp_log[p, 3] = x, y, t, to_end
            p += 1
            ist[I_P], ist[I_REAR], ist[I_FRONT], ist[I_MOVED] = p, first[p], first[p], 0
            ist[I_BLOCKED] = 0   # a block was met driving the other way: the new direction's arc is checked anew
            continue
        if ist[I_BLOCKED] == 1 and v == 0.0:
            return BLOCKED
        if t >= t_max - 1e-9 * dt or n >= cap:
            return TIMEOUT
        u0 = abs(v)
        phi = th if d > 0 else wrap(th + math.pi)   # the frame of motion
        target_dist = 0.0
        if ctrl == STANLEY:
            if d > 0:
                fx, fy = x + L * math.cos(phi), y + L * math.sin(phi)
                i_front, fqx, fqy, _, _ = nearest(seg, fx, fy, ist[I_FRONT], window, r1)
                ist[I_FRONT] = i_front
                delta = stanley_front(seg, i_front, fqx, fqy, fx, fy, phi, gain, soft, u0)
            else:
                delta = stanley_rear(seg, i_rear, qx, qy, x, y, phi, gain, soft, u0, L)
            k_want = math.tan(min(max(delta, -limit), limit)) / L
        else:
            Ld = prm[P_LD] if ctrl == PURE_PURSUIT else min(max(u0 * prm[P_LA_TIME], prm[P_LA_MIN]), prm[P_LA_MAX])
            if not final:   # nearing a cusp, aim at it (Nav2's rule), not closer than half the wheelbase
                Ld = min(Ld, max(to_end, L / 2))
            tx, ty = lookahead_target(seg, x, y, i_rear, qx, qy, dist, s, Ld, r0, r1)
            alpha = wrap(math.atan2(ty - y, tx - x) - phi)
            target_dist = max(math.hypot(tx - x, ty - y), 1e-9)
            sin_a = math.sin(alpha) if abs(alpha) <= math.pi / 2 else math.copysign(1.0, alpha)
            delta = math.atan(2 * L * sin_a / target_dist)
            k_want = 2 * sin_a / target_dist
        delta = min(max(delta, -limit), limit)
        kappa = math.tan(delta) / L
        ut = v_des
        if ctrl == REGULATED:
            ut = _regulated_speed(seg, prm, st, ist, query, answer, world, reach, x, y, th, d, u0, k_want, kappa,
                                  target_dist, d_rem, to_end)
            if ut < 0.0:
                return NEED_WORLD
        if ist[I_BLOCKED] == 1:
            ut = 0.0
        u1, h, a = speed_step(u0, ut, accel, decel, dt, math.inf if final else max(d_rem, 0.0))
        u_avg = (u0 + u1) / 2
        if abs(kappa) * u_avg > max_rate:
            kappa = math.copysign(max_rate / u_avg, kappa)
            delta = math.atan(kappa * L)
        k_phys = d * kappa                 # reversing: the steering is negated in the frame of motion
        x1, y1, th1 = bicycle_step(x, y, th, k_phys, d * u_avg, h)
        traj[n, 0], traj[n, 1], traj[n, 2] = x1, y1, th1
        spd[n], tim[n], piece[n] = d * u1, t + h, p
        steer[n - 1], curv[n - 1], cmd[n - 1] = d * delta, k_phys, ut
        st[S_X0], st[S_Y0], st[S_TH0], st[S_V0], st[S_A], st[S_K], st[S_H] = x, y, th, d * u0, d * a, k_phys, h
        st[S_CLB] -= u_avg * h * (1.0 + reach * abs(k_phys))
        st[S_X], st[S_Y], st[S_TH], st[S_V], st[S_T] = x1, y1, th1, d * u1, t + h
        ist[I_N] = n + 1
        ist[I_MOVED] = 1


@nb.njit(cache=True)
def _regulated_speed(seg, prm, st, ist, query, answer, world, reach, x, y, th, d, u0, k_want, kappa, target_dist,
                     d_rem, to_end):
    """Regulated Pure Pursuit's speed target (m/s), or -1 when the collision model must be asked first.

    Curvature: below ``regulated_linear_scaling_min_radius`` the speed
    scales with the commanded radius; proximity: below ``cost_scaling_dist``
    of footprint clearance it scales with ``cost_scaling_gain * c / dist``;
    not below ``regulated_linear_scaling_min_speed``; then the approach
    slow-down within ``approach_velocity_scaling_dist`` of the piece's end (a
    cusp or the goal), not below ``min_approach_linear_velocity``.  The
    look-ahead arc (the commanded curvature, up to the carrot and no farther
    than the piece's end, for at most
    ``max_allowed_time_to_collision_up_to_carrot`` at the commanded speed,
    and never shorter than the distance to stop in unless the piece ends
    first) is checked by the
    collision model; a hit makes the car brake, and the block lifts when a
    later arc is clear (the car steered back towards the path while braking);
    at rest and still blocked, the run ends ``"blocked"``.  The arc's length is
    taken at the speed before the proximity term (which needs the answer):
    at least the commanded speed's, as every term only lowers it.
    """
    v_des, v_min, d_app = prm[P_SPEED], prm[P_V_MIN], prm[P_D_APPROACH]
    u_reg = v_des
    r_reg = prm[P_R_REG]
    if r_reg > 0.0 and k_want != 0.0 and 1.0 / abs(k_want) < r_reg:
        u_reg = v_des * (1.0 / abs(k_want)) / r_reg
    c = st[S_CLB]
    cost_dist = prm[P_COST_DIST]
    if world:
        reach_d = 0.0
        if prm[P_T_COLLISION] > 0.0:
            u_arc = _approach(max(u_reg, v_min), d_app, d_rem, to_end, prm[P_V_APPROACH])
            reach_d = min(target_dist, to_end, min(u_arc, v_des) * prm[P_T_COLLISION])
            # never shorter than the distance to stop in, and never past the piece's end: the car stops at a
            # cusp (it brakes for it) and the run ends at the goal line, so what lies beyond is not driven
            reach_d = min(max(reach_d, u0 * u0 / (2.0 * prm[P_DECEL]) + u0 * prm[P_DT]), to_end)
        need = (cost_dist > 0.0 and c < cost_dist) or (reach_d > 0.0 and c <= reach_d * (1.0 + reach * abs(kappa)))
        if not (reach_d > 0.0 and c <= reach_d * (1.0 + reach * abs(kappa))):
            ist[I_BLOCKED] = 0   # the arc cannot reach an obstacle: a block lifts
        if need:
            if ist[I_ANSWERED] == 0:
                query[0, 0], query[0, 1], query[0, 2] = x, y, th
                m = 0
                if reach_d > 0.0:
                    m = min(max(1, int(math.ceil(min(reach_d / prm[P_ARC_STEP], 1e9)))), query.shape[0] - 1)
                for j in range(1, m + 1):
                    px, py, pth = bicycle_step(x, y, th, d * kappa, d * reach_d * j / m, 1.0)
                    query[j, 0], query[j, 1], query[j, 2] = px, py, pth
                ist[I_NQ] = m + 1
                return -1.0
            ist[I_ANSWERED] = 0
            c = answer[0]
            st[S_CLB] = c
            hit = int(answer[1])
            if hit >= 0:
                if ist[I_BLOCKED] == 0:
                    st[S_BX], st[S_BY], st[S_BTH] = query[hit + 1, 0], query[hit + 1, 1], query[hit + 1, 2]
                ist[I_BLOCKED] = 1
            elif reach_d > 0.0:
                ist[I_BLOCKED] = 0   # the arc is clear again (the car steered back onto the path while braking)
    u_cost = v_des
    if world and cost_dist > 0.0 and c < cost_dist:
        u_cost = v_des * prm[P_COST_GAIN] * c / cost_dist
    u = _approach(max(min(u_reg, u_cost), v_min), d_app, d_rem, to_end, prm[P_V_APPROACH])
    return min(max(u, 0.0), v_des)


@nb.njit(cache=True, inline="always")
def _approach(u, d_app, d_rem, to_end, v_app):
    """Nav2's approach slow-down: within ``d_app`` of path left, ``u`` scaled by the straight distance to the end
    over ``d_app``, not below ``v_app`` (nor above ``u``)."""
    if d_app > 0.0 and d_rem < d_app:
        return min(u, max(u * to_end / d_app, v_app))
    return u


def pack_params(**values) -> np.ndarray:
    """The loop's float parameters, by name (``L``, ``STEER``, ... as the ``P_`` constants; missing ones 0)."""
    prm = np.zeros(N_PRM)
    for k, v in values.items():
        prm[globals()["P_" + k.upper()]] = v
    return prm


def new_state(x, y, th, v, controller: int):
    """``(st, ist)`` of a run starting at pose ``(x, y, th)`` with signed speed ``v``."""
    st, ist = np.zeros(N_ST), np.zeros(N_IST, dtype=np.int64)
    st[S_X], st[S_Y], st[S_TH], st[S_V], st[S_CLB] = x, y, th, v, -math.inf
    ist[I_N], ist[I_CTRL] = 1, controller
    return st, ist


def question_rows(ist) -> int:
    """How many rows of ``query`` the pending question fills (the pose, then the arc)."""
    return int(ist[I_NQ])


def answered(ist) -> None:
    ist[I_ANSWERED] = 1


def outcome_state(st, ist):
    """``(states written, the blocking arc pose or None)`` after :func:`drive` ended."""
    block = [float(st[S_BX]), float(st[S_BY]), float(st[S_BTH])] if ist[I_BLOCKED] else None
    return int(ist[I_N]), block
