"""The compiled stepping core of the continuous potential-field planners (numba)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..world.grid import GridMap

#: Outcome names by the compiled core's codes.
OUTCOMES = ("reached", "stalled", "oscillating", "collided", "max_steps")
REACHED, STALLED, OSCILLATING, COLLIDED, MAX_STEPS = range(5)


# ---------------------------------------------------------------------------
# The obstacle points the robot senses, binned for range queries
# ---------------------------------------------------------------------------
class Boundary:
    """Centres of obstacle squares with a free 8-neighbour, in buckets of side ``bucket``.

    On a ``border="wall"`` map the ring of squares just outside the map is an
    obstacle too, so the wall repels like any other obstacle.
    """

    def __init__(self, grid: GridMap, bucket: float):
        wall = grid.border == "wall"
        occ = np.pad(grid.occupancy, 1, constant_values=True) if wall else grid.occupancy
        pad = np.pad(occ, 1, constant_values=True)
        free_nb = np.zeros(occ.shape, dtype=bool)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr or dc:
                    free_nb |= ~pad[1 + dr:1 + dr + occ.shape[0], 1 + dc:1 + dc + occ.shape[1]]
        cells = np.argwhere(occ & free_nb) - (1 if wall else 0)
        pts = grid.cell_to_world(cells) if len(cells) else np.zeros((0, 2))
        x0, x1, y0, y1 = grid.extent
        self.bucket = float(max(bucket, grid.resolution))
        self.origin = (x0 - self.bucket, y0 - self.bucket)  # one bucket of margin all round
        self.nx = int(math.ceil((x1 - x0) / self.bucket)) + 2
        self.ny = int(math.ceil((y1 - y0) / self.bucket)) + 2
        bx = np.floor((pts[:, 0] - self.origin[0]) / self.bucket).astype(np.int64)
        by = np.floor((pts[:, 1] - self.origin[1]) / self.bucket).astype(np.int64)
        key = by * self.nx + bx
        order = np.argsort(key, kind="stable")
        self.points = np.ascontiguousarray(pts[order])
        self.start = np.searchsorted(key[order], np.arange(self.nx * self.ny + 1)).astype(np.int64)


def boundary_points(grid: GridMap, rho0: float) -> Boundary:
    return grid.cached(("apf_boundary", float(rho0)), lambda: Boundary(grid, rho0))


# ---------------------------------------------------------------------------
# Compiled core
# ---------------------------------------------------------------------------
@nb.njit(cache=True, error_model="numpy")
def repulsion_force(px, py, gx, gy, pts, bstart, box, boy, bsize, nbx, nby, half, weight, k_rep, rho0,
               nearest, m_d, theta, law, eta):
    """Repulsive force at (px, py) with the target at (gx, gy).

    ``law`` 0 is paper 000's: eqs. 3-5 (``m_d < 0``) or eqs. 8-10 (``m_d >= 0``); ``law`` 1 is paper 001's
    repulsion scaled by the distance to the target (eqs. 7 and 10, the power ``eta`` of Tables 2-3).
    """
    fx = 0.0
    fy = 0.0
    ix = int(math.floor((px - box) / bsize))
    iy = int(math.floor((py - boy) / bsize))
    best = rho0
    bex = 0.0
    bey = 0.0
    ax = gx - px
    ay = gy - py
    an = math.hypot(ax, ay)
    for by in range(max(iy - 1, 0), min(iy + 2, nby)):
        for bx in range(max(ix - 1, 0), min(ix + 2, nbx)):
            b = by * nbx + bx
            for k in range(bstart[b], bstart[b + 1]):
                # nearest point of the obstacle square centred at pts[k]
                qx = min(max(px, pts[k, 0] - half), pts[k, 0] + half)
                qy = min(max(py, pts[k, 1] - half), pts[k, 1] + half)
                dx = px - qx
                dy = py - qy
                rho = math.hypot(dx, dy)
                if rho >= rho0 or rho <= 0.0:
                    continue
                ex = dx / rho
                ey = dy / rho
                if nearest:
                    if rho < best:
                        best = rho
                        bex = ex
                        bey = ey
                    continue
                fx, fy = add_term(fx, fy, ex, ey, rho, ax, ay, an, weight, k_rep, rho0, m_d, theta, law, eta)
    if nearest and best < rho0:
        fx, fy = add_term(fx, fy, bex, bey, best, ax, ay, an, 1.0, k_rep, rho0, m_d, theta, law, eta)
    return fx, fy


@nb.njit(cache=True, inline="always")
def add_term(fx, fy, ex, ey, rho, ax, ay, an, weight, k_rep, rho0, m_d, theta, law, eta):
    """One obstacle point's repulsion added to (fx, fy); (ex, ey) points from it to the robot, (ax, ay) to the target."""
    if law == 1:  # paper 001: -grad of U = k/2 (1/rho - 1/rho0)^2 rho_g^eta (eq. 7; eta = 2 as printed)
        inv = 1.0 / rho - 1.0 / rho0
        if inv <= 0.0:
            return fx, fy
        away = k_rep * inv * an ** eta / (rho * rho) * weight                # along obstacle -> robot
        fx += away * ex
        fy += away * ey
        if an > 0.0:
            pull = 0.5 * eta * k_rep * inv * inv * an ** (eta - 1.0) * weight  # along robot -> target
            fx += pull * ax / an
            fy += pull * ay / an
        return fx, fy
    kd = 1.0
    if m_d >= 0.0:  # distance factor, eq. 9: phi between repulsion and attraction
        cphi = (ex * ax + ey * ay) / an if an > 0.0 else 1.0
        phi = math.acos(min(max(cphi, -1.0), 1.0))
        kd = math.sin(phi) + m_d if 0.0 < phi < theta else 1.0 + m_d
    inv = 1.0 / (kd * rho) - 1.0 / rho0
    if inv <= 0.0:
        return fx, fy
    mag = 0.5 * k_rep * inv * inv * weight
    return fx + mag * ex, fy + mag * ey


@nb.njit(cache=True, error_model="numpy")
def segment_hits(occ, ox, oy, res, x0, y0, x1, y1):
    """True if the segment enters an obstacle cell or leaves the map.

    Every cell the segment runs through is visited (a grid traversal, cell boundary by cell boundary, in the
    order the segment crosses them), so a corner it clips by any length is found; sampling every res/4 missed
    clips shorter than that.  A crossing exactly through a cell corner goes on to the diagonal cell: the two
    cells beside it are only touched at that point.
    """
    h, w = occ.shape
    gx0, gy0 = (x0 - ox) / res, (y0 - oy) / res
    gx1, gy1 = (x1 - ox) / res, (y1 - oy) / res
    c, r = int(math.floor(gx0)), int(math.floor(gy0))
    c_end, r_end = int(math.floor(gx1)), int(math.floor(gy1))
    dx, dy = gx1 - gx0, gy1 - gy0
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    # the segment's parameter (0 to 1) at its next vertical and horizontal cell boundary, and between two of them
    t_c = ((c + 1 - gx0) / dx if dx > 0 else (gx0 - c) / -dx) if dx != 0 else math.inf
    t_r = ((r + 1 - gy0) / dy if dy > 0 else (gy0 - r) / -dy) if dy != 0 else math.inf
    dt_c = 1.0 / abs(dx) if dx != 0 else math.inf
    dt_r = 1.0 / abs(dy) if dy != 0 else math.inf
    for _ in range(abs(c_end - c) + abs(r_end - r) + 1):  # the cells between the two ends, at most
        if r < 0 or r >= h or c < 0 or c >= w or occ[r, c]:
            return True
        if c == c_end and r == r_end:
            return False
        if t_c < t_r:
            c += step_c
            t_c += dt_c
        elif t_r < t_c:
            r += step_r
            t_r += dt_r
        else:
            c += step_c
            r += step_r
            t_c += dt_c
            t_r += dt_r
    return r < 0 or r >= h or c < 0 or c >= w or occ[r, c]  # the cell the last crossing entered


@nb.njit(cache=True, inline="always")
def _sinc(x):
    """sin(x) / x, 1 at 0."""
    return 1.0 - x * x / 6.0 if abs(x) < 1e-4 else math.sin(x) / x


@nb.njit(cache=True, inline="always")
def arc_end(px, py, hd, turn, length, back):
    """The end of an arc of ``length`` metres over which the heading turns by ``turn``, driven forwards or ``back``.

    Its chord is ``length * sin(turn / 2) / (turn / 2)`` long along the mean direction of travel (stable as
    ``turn -> 0``); backing up, the direction of travel is the heading turned round.
    """
    chord = length * _sinc(0.5 * turn)
    a = hd + 0.5 * turn + (math.pi if back else 0.0)
    return px + chord * math.cos(a), py + chord * math.sin(a)


#: A braking car drives its arc in this many pieces, stopping before the first one that is not clear.
BRAKE_PIECES = 8


@nb.njit(cache=True)
def clear_fraction(px, py, hd, turn, step, back, it, occ, ox, oy, res, mpos, mrad):
    """The share of this tick's arc (in ``1 / BRAKE_PIECES`` steps) a car can drive before the first blocked piece.

    A piece is blocked when its chord enters an obstacle cell or leaves the map, or when its end lies on a
    moving disc where that disc is at the piece's time within the tick.
    """
    x0, y0 = px, py
    for i in range(1, BRAKE_PIECES + 1):
        f = i / BRAKE_PIECES
        x1, y1 = arc_end(px, py, hd, turn * f, step * f, back)
        if segment_hits(occ, ox, oy, res, x0, y0, x1, y1):
            return (i - 1) / BRAKE_PIECES
        for j in range(mrad.shape[0]):
            cx = mpos[it - 1, j, 0] + f * (mpos[it, j, 0] - mpos[it - 1, j, 0])
            cy = mpos[it - 1, j, 1] + f * (mpos[it, j, 1] - mpos[it - 1, j, 1])
            if math.hypot(x1 - cx, y1 - cy) <= mrad[j]:
                return (i - 1) / BRAKE_PIECES
        x0, y0 = x1, y1
    return 1.0


@nb.njit(cache=True)
def disc_hits_still(px, py, it, mpos, mrad):
    """``j + 1`` when moving disc ``j`` runs onto a robot standing at ``(px, py)`` during tick ``it``, else 0."""
    for j in range(mrad.shape[0]):
        for f in (0.5, 1.0):
            cx = mpos[it - 1, j, 0] + f * (mpos[it, j, 0] - mpos[it - 1, j, 0])
            cy = mpos[it - 1, j, 1] + f * (mpos[it, j, 1] - mpos[it - 1, j, 1])
            if math.hypot(px - cx, py - cy) <= mrad[j]:
                return j + 1
    return 0


@nb.njit(cache=True, error_model="numpy")
def run_field(sx, sy, gx, gy, heading0, k_att, k_rep, rho0, step, max_steps, tol, window, nearest,
         theta1, m_d, theta, n_virtual, virtual_distance,
         pts, bstart, box, boy, bsize, nbx, nby, half, weight,
         occ, ox, oy, res, traj, virt, mpos, mvel, mrad, sigma, speed, kappa_max, stats, law, eta,
         brake, reverse):
    """Step the robot; returns (outcome, steps, virtual targets used, what was hit).

    ``mpos``/``mvel`` hold the moving discs' positions and velocities at
    each step (``(max_steps + 1, M, 2)``), ``mrad`` their radii; they repel
    like static points, plus ``sigma`` times the speed at which they close in
    (paper 001, eqs. 6 and 9).  The robot moves at ``speed`` m/s, so a step
    lasts ``step / speed`` seconds.  "What was hit": -1 nothing, 0 a static
    obstacle or the map's edge, ``j + 1`` moving disc ``j``.

    ``theta1 <= 0`` means no steering limit; ``m_d < 0`` the classic
    repulsion; ``law`` and ``eta`` choose the repulsion (:func:`repulsion_force`);
    ``n_virtual`` how many virtual targets may be set.
    ``kappa_max > 0`` makes the robot an Ackermann car: every step is an arc
    of length ``step`` and curvature at most ``kappa_max``, and it never turns
    in place; when the force points behind it, it drives on at full lock
    towards the force's side, or backs up towards the force when ``reverse``.
    A car that can ``brake`` drives, each tick, only the part of its arc that
    is clear (in eighths of ``step``), and stops when none is; it goes on when
    the way clears or the force turns it (a stopped car makes no progress, so
    it ends stalled after ``window`` ticks, or takes a virtual target).  A car
    that cannot brake collides where its full step would.
    ``stats`` receives the counts of turns in place, of steps at the steering
    limit, of steps with the force behind, of braked ticks, stopped ticks and
    reversing ticks.
    ``traj`` receives the positions and headings (row 0 is the start),
    ``virt`` the virtual target points.
    """
    px = sx
    py = sy
    hd = heading0
    traj[0, 0] = px
    traj[0, 1] = py
    traj[0, 2] = hd
    tx = gx  # the point attracting the robot: the goal or a virtual target
    ty = gy
    used = 0
    on_virtual = False
    best = math.hypot(tx - px, ty - py)
    last_gain = 0
    n_moving = mrad.shape[0]
    vx = 0.0  # the robot's velocity, for the relative-velocity repulsion
    vy = 0.0
    for it in range(1, max_steps + 1):
        if math.hypot(gx - px, gy - py) <= tol:
            return REACHED, it - 1, used, -1
        if on_virtual and (math.hypot(tx - px, ty - py) <= step or it - last_gain >= window):
            on_virtual = False  # the real goal takes over again
            tx = gx
            ty = gy
            best = math.hypot(tx - px, ty - py)
            last_gain = it
        fx = k_att * (tx - px)
        fy = k_att * (ty - py)
        rx, ry = repulsion_force(px, py, tx, ty, pts, bstart, box, boy, bsize, nbx, nby, half, weight, k_rep,
                            rho0, nearest, m_d, theta, law, eta)
        fx += rx
        fy += ry
        for j in range(n_moving):  # the moving discs where they are now
            dx = px - mpos[it - 1, j, 0]
            dy = py - mpos[it - 1, j, 1]
            dc = math.hypot(dx, dy)
            rho = dc - mrad[j]
            if rho >= rho0 or rho <= 0.0:
                continue
            ex = dx / dc
            ey = dy / dc
            fx, fy = add_term(fx, fy, ex, ey, rho, tx - px, ty - py, math.hypot(tx - px, ty - py), 1.0,
                               k_rep, rho0, m_d, theta, law, eta)
            closing = (mvel[it - 1, j, 0] - vx) * ex + (mvel[it - 1, j, 1] - vy) * ey
            if closing > 0.0:
                fx += sigma * closing * ex
                fy += sigma * closing * ey
        fn = math.hypot(fx, fy)
        stuck = fn <= 1e-12 * max(k_att, 1.0)
        if not stuck and it - last_gain >= window:
            stuck = True
        if stuck:
            if used < n_virtual and not on_virtual:
                # virtual target on the robot's left of the line to the goal (Fig. 5)
                ux = gx - px
                uy = gy - py
                un = math.hypot(ux, uy)
                tx = px - uy / un * virtual_distance
                ty = py + ux / un * virtual_distance
                virt[used, 0] = tx
                virt[used, 1] = ty
                used += 1
                on_virtual = True
                best = math.hypot(tx - px, ty - py)
                last_gain = it
                fx = k_att * (tx - px)
                fy = k_att * (ty - py)
                fn = math.hypot(fx, fy)
            else:
                return classify(traj, it - 1, window, step), it - 1, used, -1
        want = math.atan2(fy, fx)
        turn = (want - hd + math.pi) % (2.0 * math.pi) - math.pi
        if abs(turn) > 0.5 * math.pi:
            stats[2] += 1  # the force points behind the robot
        arc = False  # a car's step is an arc: its chord is checked in two halves, through the arc's midpoint
        checked = False  # a braking car's move was checked piece by piece
        mx = 0.0
        my = 0.0
        if kappa_max > 0.0:  # an Ackermann car: an arc no tighter than the turning radius
            back = reverse and abs(turn) > 0.5 * math.pi
            if back:  # back up: the direction of travel is the heading turned round
                turn = (want - hd) % (2.0 * math.pi) - math.pi
                stats[5] += 1
            lim = step * kappa_max
            if 0.0 < theta1 < lim:
                lim = theta1
            if abs(turn) > lim:
                stats[1] += 1
                turn = lim if turn > 0 else -lim
            if brake:
                frac = clear_fraction(px, py, hd, turn, step, back, it, occ, ox, oy, res, mpos, mrad)
                if frac < 1.0:
                    stats[3 if frac > 0.0 else 4] += 1
                turn *= frac
                nx, ny = arc_end(px, py, hd, turn, step * frac, back)
                checked = True
                hit = disc_hits_still(nx, ny, it, mpos, mrad) if frac < 1.0 else 0
                if hit > 0:  # stopped short, and a moving disc runs onto the car
                    return COLLIDED, it - 1, used, hit
            else:
                nx, ny = arc_end(px, py, hd, turn, step, back)
            if turn != 0.0 and not checked:
                mx, my = arc_end(px, py, hd, 0.5 * turn, 0.5 * step, back)
                arc = True
            hd = hd + turn
        else:
            move = step
            if theta1 > 0.0:  # steering limit, eq. 7
                if abs(turn) > 0.5 * math.pi:
                    move = 0.0  # the force points backwards: turn in place rather than drive on
                    stats[0] += 1
                if abs(turn) > theta1:
                    stats[1] += 1
                turn = min(max(turn, -theta1), theta1)
                hd = hd + turn
            else:
                hd = want
            nx = px + move * math.cos(hd)
            ny = py + move * math.sin(hd)
        if not checked:  # a full step: its chord (two halves for an arc), then the moving discs along it
            if arc:
                if segment_hits(occ, ox, oy, res, px, py, mx, my) or segment_hits(occ, ox, oy, res, mx, my, nx, ny):
                    return COLLIDED, it - 1, used, 0
            elif segment_hits(occ, ox, oy, res, px, py, nx, ny):
                return COLLIDED, it - 1, used, 0
            for j in range(n_moving):
                for f in (0.5, 1.0):  # midpoint and end of the step, the disc moving meanwhile
                    cx = mpos[it - 1, j, 0] + f * (mpos[it, j, 0] - mpos[it - 1, j, 0])
                    cy = mpos[it - 1, j, 1] + f * (mpos[it, j, 1] - mpos[it - 1, j, 1])
                    if math.hypot(px + f * (nx - px) - cx, py + f * (ny - py) - cy) <= mrad[j]:
                        return COLLIDED, it - 1, used, j + 1
        vx = (nx - px) / step * speed
        vy = (ny - py) / step * speed
        px = nx
        py = ny
        traj[it, 0] = px
        traj[it, 1] = py
        traj[it, 2] = hd
        d = math.hypot(tx - px, ty - py)
        if d < best - 0.25 * step:
            best = d
            last_gain = it
    if math.hypot(gx - px, gy - py) <= tol:
        return REACHED, max_steps, used, -1
    return MAX_STEPS, max_steps, used, -1


@nb.njit(cache=True)
def classify(traj, n, window, step):
    """No progress for ``window`` steps: oscillating if the heading keeps reversing over a spread, else stalled."""
    lo = max(n - window, 0)
    cx = 0.0
    cy = 0.0
    for i in range(lo, n + 1):
        cx += traj[i, 0]
        cy += traj[i, 1]
    cx /= n + 1 - lo
    cy /= n + 1 - lo
    spread = 0.0
    for i in range(lo, n + 1):
        spread = max(spread, math.hypot(traj[i, 0] - cx, traj[i, 1] - cy))
    flips = 0
    for i in range(lo + 2, n + 1):
        ax = traj[i - 1, 0] - traj[i - 2, 0]
        ay = traj[i - 1, 1] - traj[i - 2, 1]
        bx = traj[i, 0] - traj[i - 1, 0]
        by = traj[i, 1] - traj[i - 1, 1]
        if ax * bx + ay * by < 0.0:  # the heading turned by more than 90 degrees
            flips += 1
    if spread >= 2.0 * step and flips * 4 >= window:
        return OSCILLATING
    return STALLED


