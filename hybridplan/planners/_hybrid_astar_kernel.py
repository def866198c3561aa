"""The compiled core of Hybrid A* (numba): the 2-D obstacle heuristic and the resumable search loop.

The search keeps its state in arrays the caller owns, so that it can run in
chunks of expansions and the caller can look at the clock (and grow the
arrays) between chunks.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._motion_kernel import square_free
from ._reeds_shepp import (EMPTY_SEGMENT, MAX_SEGMENTS, STRAIGHT, advance, relative_goal, shortest_word)

# -- the 2-D heuristic ----------------------------------------------------------------------------
#: 16 moves (drow, dcol): 4 straight, 4 diagonal, 8 knight moves; a diagonal or knight move needs the
#: cells its segment crosses free as well.
MOVES16 = np.array([(0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1),
                    (1, 2), (2, 1), (-1, 2), (-2, 1), (1, -2), (2, -1), (-1, -2), (-2, -1)], dtype=np.int64)
#: The largest ratio of the 16-move grid distance to the straight-line distance in free space,
#: ``sqrt(10 - 4 sqrt 5)`` (halfway in angle between a straight and a knight move).
GRID16_EXCESS = math.sqrt(10.0 - 4.0 * math.sqrt(5.0))


@nb.njit(cache=True)
def _free(occ, r, c):
    return 0 <= r < occ.shape[0] and 0 <= c < occ.shape[1] and not occ[r, c]


DIJKSTRA_DONE, DIJKSTRA_RUNNING, DIJKSTRA_FULL = range(3)


@nb.njit(cache=True)
def grid_distance_start(occ, gr, gc):
    """The state of a 16-move Dijkstra search from the goal cell: distances (inf), heap keys, heap cells, size."""
    h, w = occ.shape
    dist = np.full((h, w), np.inf)
    cap = h * w // 4 + 64  # the caller grows the heap when it fills
    hk = np.empty(cap)
    hs = np.empty(cap, dtype=np.int64)
    dist[gr, gc] = 0.0
    hk[0], hs[0] = 0.0, gr * w + gc
    size = np.ones(1, dtype=np.int64)
    return dist, hk, hs, size


@nb.njit(cache=True)
def grid_distance_run(occ, res, dist, hk, hs, size, budget):
    """Settle up to ``budget`` cells of the search :func:`grid_distance_start` began.

    Returns ``DIJKSTRA_DONE``, ``DIJKSTRA_RUNNING`` (the budget ran out) or
    ``DIJKSTRA_FULL`` (the heap needs more room for one cell's 16 pushes).

    ``dist`` ends as the metres from every free cell centre to the goal cell's
    over 16 moves (inf where unreachable); a diagonal or knight move needs the
    cells its segment crosses free as well.
    """
    h, w = occ.shape
    costs = np.empty(16)
    for m in range(16):
        costs[m] = math.sqrt(float(MOVES16[m, 0] ** 2 + MOVES16[m, 1] ** 2)) * res
    n = size[0]
    done = 0
    while n > 0 and done < budget:
        if n + 16 > hk.shape[0]:
            size[0] = n
            return DIJKSTRA_FULL
        key, s, n = heap_pop(hk, hs, n)
        r, c = s // w, s % w
        if key > dist[r, c]:
            continue
        done += 1
        for m in range(16):
            dr, dc = MOVES16[m, 0], MOVES16[m, 1]
            nr, nc = r + dr, c + dc
            if not _free(occ, nr, nc):
                continue
            if m >= 4:
                if abs(dr) == 1 and abs(dc) == 1:
                    if not (_free(occ, r + dr, c) and _free(occ, r, c + dc)):
                        continue
                elif abs(dc) == 2:
                    if not (_free(occ, r, c + dc // 2) and _free(occ, r + dr, c + dc // 2)):
                        continue
                elif not (_free(occ, r + dr // 2, c) and _free(occ, r + dr // 2, c + dc)):
                    continue
            nd = key + costs[m]
            if nd < dist[nr, nc]:
                dist[nr, nc] = nd
                n = heap_push(hk, hs, n, nd, nr * w + nc)
    size[0] = n
    return DIJKSTRA_DONE if n == 0 else DIJKSTRA_RUNNING


# -- collision checks -------------------------------------------------------------------------------
@nb.njit(cache=True)
def segment_free(occ, clr, x, y, th, ty, l, radius, step, res, ox, oy, end_point):
    """Every point of one segment after its start lies in free cells (the start is known to).

    The walk keeps ``s``, the arc length up to which the segment is known
    free.  Where the cell of the point at ``s`` has clearance ``d >= step``,
    every point less than ``d`` further along lies within ``d`` of it (an arc
    is never shorter than its chord), so ``s`` jumps by ``d``; elsewhere the
    square of half-width ``step / 2`` centred half a step on must be free,
    which covers the next full step.  With ``end_point`` the last half step is
    not swept: the end itself (the goal, which may lie closer than half a step
    to an obstacle) is checked as a point.
    """
    L = abs(l)
    sg = 1.0 if l >= 0 else -1.0
    half = 0.5 * step
    s = 0.0
    while s < L:
        if end_point and L - s <= half:
            ex, ey, _ = advance(x, y, th, ty, l, radius)
            return square_free(occ, ex, ey, 0.0, res, ox, oy)
        px, py, _ = advance(x, y, th, ty, sg * s, radius)
        c = int(math.floor((px - ox) / res))
        r = int(math.floor((py - oy) / res))
        if r < 0 or c < 0 or r >= clr.shape[0] or c >= clr.shape[1]:
            return False
        d = clr[r, c]
        if d >= step:
            s += d
            continue
        t = min(s + half, L)
        qx, qy, _ = advance(x, y, th, ty, sg * t, radius)
        if not square_free(occ, qx, qy, half, res, ox, oy):
            return False
        s = t + half
    return True


@nb.njit(cache=True)
def word_free(occ, clr, x, y, th, types, lens, n, radius, step, res, ox, oy):
    """A whole word from ``(x, y, th)`` is collision-free; its very end (the goal) is checked as a point."""
    last = -1
    for k in range(n):
        if abs(lens[k]) >= EMPTY_SEGMENT * radius:
            last = k
    for k in range(last + 1):
        if abs(lens[k]) < EMPTY_SEGMENT * radius:
            continue
        if not segment_free(occ, clr, x, y, th, types[k], lens[k], radius, step, res, ox, oy, k == last):
            return False
        x, y, th = advance(x, y, th, types[k], lens[k], radius)
    return True


# -- the search -----------------------------------------------------------------------------------
# fp: float parameters; ip: integer parameters; nf / ni: node records; cnt: counters (see hybrid_astar.py)
F_RES, F_OX, F_OY, F_R, F_BIN, F_TH0, F_REV, F_CUSP, F_ARC, F_PRIM, F_STEP, F_GX, F_GY, F_GTH, F_BOUND, F_HW, F_SHOT = range(17)
I_B, I_REVERSE, I_GOAL_HEADING, I_GR, I_GC, I_GBIN, I_EVERY, I_NPRIM = range(8)
N_X, N_Y, N_TH, N_G, N_H = range(5)
N_PARENT, N_PRIM, N_DIR, N_STATE, N_LAZY = range(5)
C_NODES, C_HEAP, C_EXPANDED, C_SINCE, C_TRIES, C_FOUND, C_AT_BEST = range(7)
#: A shot in hand ends the search once the search has run PATIENCE times as long as it took to find it, and at
#: least PATIENCE_MIN expansions more.
PATIENCE, PATIENCE_MIN = 2, 1000
RUNNING, FOUND_LATTICE, FOUND_ANALYTIC, EXHAUSTED, FULL = range(5)


@nb.njit(cache=True)
def cheap_heuristic(x, y, fp, ip, hol):
    """A lower bound of :func:`heuristic` without the car's length, and whether that length could exceed it."""
    res = fp[F_RES]
    d2 = hol[int(math.floor((y - fp[F_OY]) / res)), int(math.floor((x - fp[F_OX]) / res))]
    if d2 == np.inf:
        return np.inf, False
    e = math.hypot(fp[F_GX] - x, fp[F_GY] - y)
    return max(d2, e), ip[I_GOAL_HEADING] != 0 and d2 < e + fp[F_BOUND]


@nb.njit(cache=True)
def heuristic(x, y, th, fp, ip, hol, cand, wt, wl):
    """max(car length without obstacles, 2-D distance with obstacles); inf where the goal cannot be reached."""
    h, pending = cheap_heuristic(x, y, fp, ip, hol)
    if not pending:  # no goal heading, or the 2-D distance exceeds any car path without obstacles
        return h
    R = fp[F_R]
    gx, gy, gphi = relative_goal(x, y, th, fp[F_GX], fp[F_GY], fp[F_GTH], R)
    return max(h, shortest_word(gx, gy, gphi, ip[I_REVERSE] != 0, 1.0, 1.0, 0.0, wt, wl, cand)[1] * R)


@nb.njit(cache=True)
def heap_push(hf, hn, size, key, node):
    j = size
    while j > 0:
        p = (j - 1) // 2
        if hf[p] <= key:
            break
        hf[j], hn[j] = hf[p], hn[p]
        j = p
    hf[j], hn[j] = key, node
    return size + 1


@nb.njit(cache=True)
def heap_pop(hf, hn, size):
    key, node = hf[0], hn[0]
    size -= 1
    lk, ln = hf[size], hn[size]
    i = 0
    while True:
        ch = 2 * i + 1
        if ch >= size:
            break
        if ch + 1 < size and hf[ch + 1] < hf[ch]:
            ch += 1
        if hf[ch] >= lk:
            break
        hf[i], hn[i] = hf[ch], hn[ch]
        i = ch
    if size > 0:
        hf[i], hn[i] = lk, ln
    return key, node, size


@nb.njit(cache=True)
def free_goal_headings(x, y, th, gx, gy, R, reverse, heads):
    """Goal headings worth a shot when the goal's heading is free; fills ``heads``, returns how many.

    The bearing from the pose to the goal and the pose's own heading, and the
    headings at which a turn on either of the car's two turning circles leaves
    on the tangent through the goal (the end headings of the arc-then-straight
    paths that are shortest to a point); with reverse, the same backwards.
    """
    b = math.atan2(gy - y, gx - x)
    heads[0], heads[1] = b, th
    n = 2
    for side in (1.0, -1.0):  # left circle, right circle
        cx, cy = x - side * R * math.sin(th), y + side * R * math.cos(th)
        d = math.hypot(gx - cx, gy - cy)
        if d <= R:
            continue
        beta, tilt = math.atan2(gy - cy, gx - cx), math.asin(R / d)
        heads[n] = beta + side * tilt  # forward: the centre stays on the side of the turn
        n += 1
        if reverse:  # backwards round the same circle: the motion turns the other way, the car faces back
            heads[n] = beta - side * tilt + math.pi
            n += 1
    if reverse:
        heads[n] = b + math.pi
        n += 1
    return n


@nb.njit(cache=True)
def try_analytic(node, nf, ni, fp, ip, occ, clr, cand, wt, wl, an_t, an_l, bound):
    """The cheapest collision-free Reeds-Shepp / Dubins word from ``node`` to the goal that costs less than
    ``bound``: its cost (the word in ``an_t``, ``an_l``), or ``bound`` when there is none.

    Without a goal heading the shots aim at the headings of
    :func:`free_goal_headings`, and the cheapest that is free wins.
    """
    x, y, th = nf[node, N_X], nf[node, N_Y], nf[node, N_TH]
    R = fp[F_R]
    best = bound
    n_try = 1
    heads = np.empty(7)
    if ip[I_GOAL_HEADING]:
        heads[0] = fp[F_GTH]
    else:
        n_try = free_goal_headings(x, y, th, fp[F_GX], fp[F_GY], R, ip[I_REVERSE] != 0, heads)
    for k in range(n_try):
        gx, gy, gphi = relative_goal(x, y, th, fp[F_GX], fp[F_GY], heads[k], R)
        cost, _, n = shortest_word(gx, gy, gphi, ip[I_REVERSE] != 0, fp[F_REV], fp[F_ARC], fp[F_CUSP] / R, wt,
                                      wl, cand)
        if n == 0 or cost * R >= best:
            continue
        for j in range(n):
            wl[j] *= R
        # a change of direction from the node's own motion into the word counts as a cusp too
        first = 0.0
        for j in range(n):
            if abs(wl[j]) >= EMPTY_SEGMENT * R:
                first = 1.0 if wl[j] > 0 else -1.0
                break
        extra = fp[F_CUSP] if (ni[node, N_DIR] != 0 and first != 0.0 and first != ni[node, N_DIR]) else 0.0
        if cost * R + extra >= best:
            continue
        if word_free(occ, clr, x, y, th, wt, wl, n, R, fp[F_STEP], fp[F_RES], fp[F_OX], fp[F_OY]):
            best = cost * R + extra
            for j in range(MAX_SEGMENTS):
                an_t[j] = wt[j] if j < n else STRAIGHT
                an_l[j] = wl[j] if j < n else 0.0
    return best


@nb.njit(cache=True)
def search(occ, clr, hol, fp, ip, ptype, plen, pshift, nf, ni, closed, hf, hn, slot, cnt, best, an_t, an_l, budget):
    """Run up to ``budget`` expansions; returns a status (``RUNNING``, ``FOUND_*``, ``EXHAUSTED``, ``FULL``)."""
    cand = np.zeros((4, MAX_SEGMENTS))
    wt = np.zeros(MAX_SEGMENTS, dtype=np.int64)
    wl = np.zeros(MAX_SEGMENTS)
    B = ip[I_B]
    H, W = occ.shape
    res, ox, oy, R = fp[F_RES], fp[F_OX], fp[F_OY], fp[F_R]
    n_prim = ip[I_NPRIM]
    done = 0
    while done < budget:
        if cnt[C_NODES] + n_prim >= nf.shape[0] or cnt[C_HEAP] + n_prim >= hf.shape[0]:
            return FULL
        if cnt[C_HEAP] == 0:
            return EXHAUSTED if best[0] == np.inf else FOUND_ANALYTIC
        key, node, cnt[C_HEAP] = heap_pop(hf, hn, cnt[C_HEAP])
        if closed[node] or key > nf[node, N_G] + fp[F_HW] * nf[node, N_H] + 1e-9:
            continue  # stale entry: the state was reached more cheaply after it was pushed
        if ni[node, N_LAZY]:  # its car length was put off until it came up: add it now, and queue it again
            ni[node, N_LAZY] = 0
            h = heuristic(nf[node, N_X], nf[node, N_Y], nf[node, N_TH], fp, ip, hol, cand, wt, wl)
            nf[node, N_H] = h
            full = nf[node, N_G] + fp[F_HW] * h
            if full > key + 1e-12:
                cnt[C_HEAP] = heap_push(hf, hn, cnt[C_HEAP], full, node)
                continue
        if best[0] <= fp[F_SHOT] * key or (best[0] < np.inf and cnt[C_EXPANDED] >= max(
                PATIENCE * cnt[C_AT_BEST], cnt[C_AT_BEST] + PATIENCE_MIN)):
            return FOUND_ANALYTIC  # the shot in hand is within the tolerance of every path still open, or
            # the search has tried long enough to beat it
        closed[node] = True
        cnt[C_EXPANDED] += 1
        done += 1
        x, y, th, g = nf[node, N_X], nf[node, N_Y], nf[node, N_TH], nf[node, N_G]
        state = ni[node, N_STATE]
        cell = state // B
        at_goal = cell == ip[I_GR] * W + ip[I_GC] and (ip[I_GOAL_HEADING] == 0 or state % B == ip[I_GBIN])
        every = ip[I_EVERY]
        if every > 0:
            cnt[C_SINCE] += 1
            interval = min(every, max(1, int(nf[node, N_H] / (2.0 * fp[F_PRIM]))))
            if cnt[C_EXPANDED] == 1 or cnt[C_SINCE] >= interval or at_goal:
                cnt[C_SINCE] = 0
                cnt[C_TRIES] += 1
                bound = best[0] - g
                word = try_analytic(node, nf, ni, fp, ip, occ, clr, cand, wt, wl, an_t, an_l, bound)
                if word < bound:
                    best[0] = g + word
                    cnt[C_FOUND] = node
                    cnt[C_AT_BEST] = cnt[C_EXPANDED]
                    if best[0] <= fp[F_SHOT] * key:
                        return FOUND_ANALYTIC
        if at_goal and best[0] == np.inf:
            cnt[C_FOUND] = node
            return FOUND_LATTICE
        b0 = state % B
        d0 = clr[cell // W, cell % W]
        for p in range(n_prim):
            ty, l, ty2, l2 = ptype[p, 0], plen[p, 0], ptype[p, 1], plen[p, 1]
            clear = d0 > abs(l) + abs(l2)  # the whole primitive lies within the node's clearance
            if not (clear or segment_free(occ, clr, x, y, th, ty, l, R, fp[F_STEP], res, ox, oy, False)):
                continue
            nx, ny, mth = advance(x, y, th, ty, l, R)
            if l2 != 0.0:
                if not (clear or segment_free(occ, clr, nx, ny, mth, ty2, l2, R, fp[F_STEP], res, ox, oy, False)):
                    continue
                nx, ny, _ = advance(nx, ny, mth, ty2, l2, R)
            nbin = (b0 + pshift[p]) % B
            nth = fp[F_TH0] + nbin * fp[F_BIN]
            c = int(math.floor((nx - ox) / res))
            r = int(math.floor((ny - oy) / res))
            if r < 0 or c < 0 or r >= H or c >= W:
                continue
            nstate = (r * W + c) * B + nbin
            d = 1 if l > 0 else -1
            cost = (abs(l) * (fp[F_ARC] if ty != STRAIGHT else 1.0) + abs(l2)) * (fp[F_REV] if d < 0 else 1.0)
            if ni[node, N_DIR] != 0 and ni[node, N_DIR] != d:
                cost += fp[F_CUSP]
            ng = g + cost
            k = slot[nstate] - 1  # slots hold record + 1: 0 is a state never reached
            if k >= 0 and ng >= nf[k, N_G] - 1e-12:
                continue
            if k < 0 or closed[k]:  # a new state, or a cheaper way into an expanded one: a new record (the old
                k = cnt[C_NODES]    # one's children keep the pose they were driven from)
                cnt[C_NODES] += 1
                slot[nstate] = k + 1
                closed[k] = False
                ni[k, N_STATE] = nstate
            h, lazy = cheap_heuristic(nx, ny, fp, ip, hol)  # the car's length only when the node comes up
            nf[k, N_X], nf[k, N_Y], nf[k, N_TH], nf[k, N_G], nf[k, N_H] = nx, ny, nth, ng, h
            ni[k, N_PARENT], ni[k, N_PRIM], ni[k, N_DIR], ni[k, N_LAZY] = node, p, d, lazy
            if h < np.inf:
                cnt[C_HEAP] = heap_push(hf, hn, cnt[C_HEAP], ng + fp[F_HW] * h, k)
    return RUNNING
