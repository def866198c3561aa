"""The compiled core of Hybrid A* (numba): the 2-D obstacle heuristic and the resumable search loop.

The search keeps its state in arrays the caller owns, so that it can run in
chunks of expansions and the caller can look at the clock (and grow the
arrays) between chunks.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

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


@nb.njit(cache=True)
def grid_distance(occ, gr, gc, res):
    """Metres from every free cell centre to the goal cell's over 16 moves (inf where unreachable)."""
    h, w = occ.shape
    dist = np.full((h, w), np.inf)
    cap = h * w * 4 + 16
    hk = np.empty(cap)
    hs = np.empty(cap, dtype=np.int64)
    size = 0
    dist[gr, gc] = 0.0
    hk[0], hs[0] = 0.0, gr * w + gc
    size = 1
    costs = np.empty(16)
    for m in range(16):
        costs[m] = math.sqrt(float(MOVES16[m, 0] ** 2 + MOVES16[m, 1] ** 2)) * res
    while size > 0:
        key, s, size = heap_pop(hk, hs, size)
        r, c = s // w, s % w
        if key > dist[r, c]:
            continue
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
                if size >= cap:
                    continue  # cannot happen: each cell is pushed at most 16 times
                size = heap_push(hk, hs, size, nd, nr * w + nc)
    return dist


# -- collision checks -------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def square_free(occ, x, y, half, res, ox, oy):
    """No obstacle cell (and not off the map) within the square of half-width ``half`` around ``(x, y)``."""
    c0 = int(math.floor((x - half - ox) / res))
    c1 = int(math.floor((x + half - ox) / res))
    r0 = int(math.floor((y - half - oy) / res))
    r1 = int(math.floor((y + half - oy) / res))
    if r0 < 0 or c0 < 0 or r1 >= occ.shape[0] or c1 >= occ.shape[1]:
        return False
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if occ[r, c]:
                return False
    return True


@nb.njit(cache=True)
def segment_free(occ, x, y, th, ty, l, radius, step, res, ox, oy):
    """Samples at most ``step`` apart along one segment (not its start) each have a free square of half-width
    ``step / 2``: together the squares cover every point of the segment."""
    n = max(1, int(math.ceil(abs(l) / step)))
    for j in range(1, n + 1):
        px, py, _ = advance(x, y, th, ty, l * j / n, radius)
        if not square_free(occ, px, py, 0.5 * step, res, ox, oy):
            return False
    return True


@nb.njit(cache=True)
def word_free(occ, x, y, th, types, lens, n, radius, step, res, ox, oy, gx, gy):
    """A whole word from ``(x, y, th)`` is collision-free; its very end (the goal) is checked as a point."""
    for k in range(n):
        if abs(lens[k]) < EMPTY_SEGMENT * radius:
            continue
        last = True
        for j in range(k + 1, n):
            if abs(lens[j]) >= EMPTY_SEGMENT * radius:
                last = False
        if last:  # all but the final sample as squares, the goal itself as a point
            m = max(1, int(math.ceil(abs(lens[k]) / step)))
            for j in range(1, m):
                px, py, _ = advance(x, y, th, types[k], lens[k] * j / m, radius)
                if not square_free(occ, px, py, 0.5 * step, res, ox, oy):
                    return False
            return square_free(occ, gx, gy, 0.0, res, ox, oy)
        if not segment_free(occ, x, y, th, types[k], lens[k], radius, step, res, ox, oy):
            return False
        x, y, th = advance(x, y, th, types[k], lens[k], radius)
    return True


# -- the search -----------------------------------------------------------------------------------
# fp: float parameters; ip: integer parameters; nf / ni: node records; cnt: counters (see hybrid_astar.py)
F_RES, F_OX, F_OY, F_R, F_BIN, F_TH0, F_REV, F_CUSP, F_ARC, F_PRIM, F_STEP, F_GX, F_GY, F_GTH, F_BOUND = range(15)
I_B, I_REVERSE, I_GOAL_HEADING, I_GR, I_GC, I_GBIN, I_EVERY, I_NPRIM = range(8)
N_X, N_Y, N_TH, N_G, N_H = range(5)
N_PARENT, N_PRIM, N_DIR, N_STATE = range(4)
C_NODES, C_HEAP, C_EXPANDED, C_SINCE, C_TRIES, C_FOUND = range(6)
RUNNING, FOUND_LATTICE, FOUND_ANALYTIC, EXHAUSTED, FULL = range(5)


@nb.njit(cache=True)
def heuristic(x, y, th, fp, ip, hol, cand, wt, wl):
    """max(car length without obstacles, 2-D distance with obstacles); inf where the goal cannot be reached."""
    res = fp[F_RES]
    c = int(math.floor((x - fp[F_OX]) / res))
    r = int(math.floor((y - fp[F_OY]) / res))
    d2 = hol[r, c]
    if d2 == np.inf:
        return np.inf
    dx, dy = fp[F_GX] - x, fp[F_GY] - y
    e = math.sqrt(dx * dx + dy * dy)
    if ip[I_GOAL_HEADING] == 0:
        return max(d2, e)
    if d2 >= e + fp[F_BOUND]:  # the car's length is at most e + bound: the 2-D distance is the max
        return d2
    R = fp[F_R]
    gx, gy, gphi = relative_goal(x, y, th, fp[F_GX], fp[F_GY], fp[F_GTH], R)
    car = shortest_word(gx, gy, gphi, ip[I_REVERSE] != 0, 1.0, 1.0, 0.0, wt, wl, cand)[1] * R
    return max(d2, car)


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
def try_analytic(node, nf, ni, fp, ip, occ, cand, wt, wl, an_t, an_l):
    """The cheapest collision-free Reeds-Shepp / Dubins word from ``node`` to the goal; its cost, or inf.

    Without a goal heading three goal headings are tried: the bearing from the
    node to the goal, its reverse (when reversing is allowed), and the node's
    own heading.
    """
    x, y, th = nf[node, N_X], nf[node, N_Y], nf[node, N_TH]
    R = fp[F_R]
    best = np.inf
    n_try = 1
    heads = np.empty(3)
    if ip[I_GOAL_HEADING]:
        heads[0] = fp[F_GTH]
    else:
        b = math.atan2(fp[F_GY] - y, fp[F_GX] - x)
        heads[0], heads[1], heads[2] = b, th, b + math.pi
        n_try = 3 if ip[I_REVERSE] else 2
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
        if word_free(occ, x, y, th, wt, wl, n, R, fp[F_STEP], fp[F_RES], fp[F_OX], fp[F_OY], fp[F_GX], fp[F_GY]):
            best = cost * R + extra
            for j in range(MAX_SEGMENTS):
                an_t[j] = wt[j] if j < n else STRAIGHT
                an_l[j] = wl[j] if j < n else 0.0
    return best


@nb.njit(cache=True)
def search(occ, hol, fp, ip, ptype, plen, pshift, nf, ni, closed, hf, hn, slot, cnt, an_t, an_l, budget):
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
            return EXHAUSTED
        key, node, cnt[C_HEAP] = heap_pop(hf, hn, cnt[C_HEAP])
        if closed[node] or key > nf[node, N_G] + nf[node, N_H] + 1e-9:
            continue  # stale entry: the state was reached more cheaply after it was pushed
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
                if try_analytic(node, nf, ni, fp, ip, occ, cand, wt, wl, an_t, an_l) < np.inf:
                    cnt[C_FOUND] = node
                    return FOUND_ANALYTIC
        if at_goal:
            cnt[C_FOUND] = node
            return FOUND_LATTICE
        b0 = state % B
        for p in range(n_prim):
            ty, l, ty2, l2 = ptype[p, 0], plen[p, 0], ptype[p, 1], plen[p, 1]
            if not segment_free(occ, x, y, th, ty, l, R, fp[F_STEP], res, ox, oy):
                continue
            nx, ny, mth = advance(x, y, th, ty, l, R)
            if l2 != 0.0:
                if not segment_free(occ, nx, ny, mth, ty2, l2, R, fp[F_STEP], res, ox, oy):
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
            k = slot[nstate]
            if k >= 0:
                if closed[k] or ng >= nf[k, N_G] - 1e-12:
                    continue
            else:
                k = cnt[C_NODES]
                cnt[C_NODES] += 1
                slot[nstate] = k
                closed[k] = False
                ni[k, N_STATE] = nstate
            h = heuristic(nx, ny, nth, fp, ip, hol, cand, wt, wl)
            nf[k, N_X], nf[k, N_Y], nf[k, N_TH], nf[k, N_G], nf[k, N_H] = nx, ny, nth, ng, h
            ni[k, N_PARENT], ni[k, N_PRIM], ni[k, N_DIR] = node, p, d
            if h < np.inf:
                cnt[C_HEAP] = heap_push(hf, hn, cnt[C_HEAP], ng + h, k)
    return RUNNING
