"""The compiled core of Hybrid A* (numba): the heuristic, the analytic shot and the resumable search loop.

The search keeps its state in arrays the caller owns, so that it can run in
chunks of expansions and the caller can look at the clock (and grow the
arrays) between chunks.  Collision checks and cost integrals along curves
come from :mod:`._car_check_kernel`, the 2-D heuristic and the heap from
:mod:`._holonomic_kernel`, the shortest car paths from :mod:`._reeds_shepp`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._car_check_kernel import segment_walk, word_walk
from ._holonomic_kernel import heap_pop, heap_push
from ._reeds_shepp import EMPTY_SEGMENT, MAX_SEGMENTS, STRAIGHT, advance, relative_goal, shortest_word

# fp: float parameters; ip: integer parameters; nf / ni: node records; cnt: counters (see hybrid_astar.py)
(F_RES, F_OX, F_OY, F_R, F_BIN, F_TH0, F_REV, F_CUSP, F_ARC, F_PRIM, F_DS, F_GX, F_GY, F_GTH, F_BOUND, F_HW, F_SHOT,
 F_PEN, F_MRES) = range(19)
N_FLOAT = 19
I_B, I_REVERSE, I_GOAL_HEADING, I_GR, I_GC, I_GBIN, I_EVERY, I_NPRIM, I_LW, I_LH, I_START_FINE, I_REOPEN = range(12)
N_INT = 12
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
    res = fp[F_MRES]
    r = int(math.floor((y - fp[F_OY]) / res))
    c = int(math.floor((x - fp[F_OX]) / res))
    if r < 0 or c < 0 or r >= hol.shape[0] or c >= hol.shape[1]:
        return np.inf, False
    d2 = hol[r, c]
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
def word_cost(types, lens, n, seg_cost, fp, last_dir):
    """A word's cost: each segment's length (times the arc penalty) plus the cost penalty times its field integral,
    times the reverse penalty when driven backwards; a cusp (also from ``last_dir``, the node's motion) adds
    ``F_CUSP``."""
    cost = 0.0
    last = last_dir
    for k in range(n):
        seg_len = lens[k]
        if abs(seg_len) < EMPTY_SEGMENT * fp[F_R]:
            continue
        d = 1.0 if seg_len > 0 else -1.0
        w = abs(seg_len) * (fp[F_ARC] if types[k] != STRAIGHT else 1.0) + fp[F_PEN] * seg_cost[k]
        cost += w * (fp[F_REV] if d < 0 else 1.0)
        if last != 0.0 and d != last:
            cost += fp[F_CUSP]
        last = d
    return cost


@nb.njit(cache=True)
def try_analytic(node, nf, ni, fp, ip, cm, fine, memo, field, wx, wy, cand, wt, wl, seg_cost, an_t, an_l, bound):
    """The cheapest collision-free Reeds-Shepp / Dubins word from ``node`` to the goal that costs less than
    ``bound``: its cost (the word in ``an_t``, ``an_l``), or ``bound`` when there is none.

    Words are ranked by their penalised length (a lower bound of their cost),
    and only those that could beat ``bound`` are walked.  Without a goal
    heading the shots aim at the headings of :func:`free_goal_headings`.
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
    first = node == 0 and ip[I_START_FINE] != 0
    for k in range(n_try):
        gx, gy, gphi = relative_goal(x, y, th, fp[F_GX], fp[F_GY], heads[k], R)
        cost, _, n = shortest_word(gx, gy, gphi, ip[I_REVERSE] != 0, fp[F_REV], fp[F_ARC], fp[F_CUSP] / R, wt,
                                   wl, cand)
        if n == 0 or cost * R >= best:
            continue
        for j in range(n):
            wl[j] *= R
        for j in range(n):  # its lower bound with a cusp from the node's own motion into the word
            seg_cost[j] = 0.0
        low = word_cost(wt, wl, n, seg_cost, fp, float(ni[node, N_DIR]))
        if low >= best:
            continue
        if not word_walk(cm, fine, memo, field, wx, wy, x, y, th, wt, wl, n, R, fp[F_DS], first, seg_cost,
                         fp[F_PEN] > 0):
            continue
        total = word_cost(wt, wl, n, seg_cost, fp, float(ni[node, N_DIR]))
        if total < best:
            best = total
            for j in range(MAX_SEGMENTS):
                an_t[j] = wt[j] if j < n else STRAIGHT
                an_l[j] = wl[j] if j < n else 0.0
    return best


@nb.njit(cache=True)
def _buffers(cm):
    """A call's scratch: the analytic shot's candidate words and segment costs, and the placed footprint's vertices."""
    nv = max(cm[10].shape[0], 1)
    return (np.zeros((4, MAX_SEGMENTS)), np.zeros(MAX_SEGMENTS, dtype=np.int64), np.zeros(MAX_SEGMENTS),
            np.zeros(MAX_SEGMENTS), np.empty(nv), np.empty(nv))


@nb.njit(cache=True)
def search(cm, fine, memo, field, hol, fp, ip, ptype, plen, pshift, nf, ni, closed, hf, hn, slot, cnt, best, an_t,
           an_l, budget):
    """Run up to ``budget`` expansions; returns a status (``RUNNING``, ``FOUND_*``, ``EXHAUSTED``, ``FULL``)."""
    cand, wt, wl, seg_cost, wx, wy = _buffers(cm)
    B = ip[I_B]
    LW, LH = ip[I_LW], ip[I_LH]
    res, ox, oy, R = fp[F_RES], fp[F_OX], fp[F_OY], fp[F_R]
    n_prim = ip[I_NPRIM]
    with_cost = fp[F_PEN] > 0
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
        at_goal = cell == ip[I_GR] * LW + ip[I_GC] and (ip[I_GOAL_HEADING] == 0 or state % B == ip[I_GBIN])
        every = ip[I_EVERY]
        if every > 0:
            cnt[C_SINCE] += 1
            interval = min(every, max(1, int(nf[node, N_H] / (2.0 * fp[F_PRIM]))))
            if cnt[C_EXPANDED] == 1 or cnt[C_SINCE] >= interval or at_goal:
                cnt[C_SINCE] = 0
                cnt[C_TRIES] += 1
                bound = best[0] - g
                word = try_analytic(node, nf, ni, fp, ip, cm, fine, memo, field, wx, wy, cand, wt, wl, seg_cost,
                                    an_t, an_l, bound)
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
        first = node == 0 and ip[I_START_FINE] != 0
        for p in range(n_prim):
            ty, seg_len, ty2, l2 = ptype[p, 0], plen[p, 0], ptype[p, 1], plen[p, 1]
            ok, c1 = segment_walk(cm, fine, memo, field, wx, wy, x, y, th, ty, seg_len, R, fp[F_DS], first, False, with_cost)
            if not ok:
                continue
            nx, ny, mth = advance(x, y, th, ty, seg_len, R)
            c2 = 0.0
            if l2 != 0.0:
                ok, c2 = segment_walk(cm, fine, memo, field, wx, wy, nx, ny, mth, ty2, l2, R, fp[F_DS], False,
                                      False, with_cost)
                if not ok:
                    continue
                nx, ny, _ = advance(nx, ny, mth, ty2, l2, R)
            nbin = (b0 + pshift[p]) % B
            nth = fp[F_TH0] + nbin * fp[F_BIN]
            c = int(math.floor((nx - ox) / res))
            r = int(math.floor((ny - oy) / res))
            if r < 0 or c < 0 or r >= LH or c >= LW:
                continue
            nstate = (r * LW + c) * B + nbin
            d = 1 if seg_len > 0 else -1
            cost = (abs(seg_len) * (fp[F_ARC] if ty != STRAIGHT else 1.0) + abs(l2) + fp[F_PEN] * (c1 + c2)) * (
                fp[F_REV] if d < 0 else 1.0)
            if ni[node, N_DIR] != 0 and ni[node, N_DIR] != d:
                cost += fp[F_CUSP]
            ng = g + cost
            k = slot[nstate] - 1  # slots hold record + 1: 0 is a state never reached
            if k >= 0 and (ng >= nf[k, N_G] - 1e-12 or (ip[I_REOPEN] == 0 and closed[k])):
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


@nb.njit(cache=True)
def shortcut(cm, fine, memo, field, fp, ip, poses, g, dirs, n, tries, out_i, out_j, out_t, out_l, out_save):
    """Replace stretches of a found path by single Reeds-Shepp / Dubins words where they are free and cheaper.

    ``poses[0 .. n-1]`` are the path's nodes (start first, goal last),
    ``g[k]`` the cost of the path up to node ``k``, ``dirs[k]`` the direction
    (+1 / -1) of the motion into node ``k`` (0 at the start).  Greedily from
    the start: from node ``i`` the words to nodes ``j`` at halving distances
    from the goal back to ``i + 2`` are tried (at most ``tries`` per ``i``), the
    first that is free and costs less than the stretch it replaces (cusps at
    its two ends counted) is kept and the walk jumps to ``j``.  Writes the kept
    ``(i, j)`` pairs, their words (``out_t`` / ``out_l`` rows of
    ``MAX_SEGMENTS``) and what each saves (``out_save``) into the ``out_*``
    arrays and returns how many there are.
    """
    cand, wt, wl, seg_cost, wx, wy = _buffers(cm)
    R = fp[F_R]
    m = 0
    i = 0
    while i < n - 2:
        x, y, th = poses[i, 0], poses[i, 1], poses[i, 2]
        span = n - 1 - i
        found = False
        prev = -1
        for t in range(tries):
            j = min(i + max(2, (span + (1 << t) - 1) >> t), n - 1)
            if j == prev:
                continue
            prev = j
            gx, gy, gphi = relative_goal(x, y, th, poses[j, 0], poses[j, 1], poses[j, 2], R)
            cost, _, k = shortest_word(gx, gy, gphi, ip[I_REVERSE] != 0, fp[F_REV], fp[F_ARC], fp[F_CUSP] / R, wt,
                                       wl, cand)
            if k == 0:
                continue
            for q in range(k):
                wl[q] *= R
                seg_cost[q] = 0.0
            old = g[j] - g[i]
            first = 0.0
            last = 0.0
            for q in range(k):
                if abs(wl[q]) >= EMPTY_SEGMENT * R:
                    last = 1.0 if wl[q] > 0 else -1.0
                    if first == 0.0:
                        first = last
            # the direction after node j, if any, must join the word's end
            after = float(dirs[j + 1]) if j + 1 < n else 0.0
            extra = fp[F_CUSP] if (after != 0.0 and after != last) else 0.0
            if after != 0.0 and after != float(dirs[j]):
                extra -= fp[F_CUSP]  # the old path paid that cusp already
            low = word_cost(wt, wl, k, seg_cost, fp, float(dirs[i])) + extra
            if low >= old - 1e-9:
                continue
            if not word_walk(cm, fine, memo, field, wx, wy, x, y, th, wt, wl, k, R, fp[F_DS],
                             i == 0 and ip[I_START_FINE] != 0, seg_cost, fp[F_PEN] > 0):
                continue
            total = word_cost(wt, wl, k, seg_cost, fp, float(dirs[i])) + extra
            if total >= old - 1e-9:
                continue
            out_i[m], out_j[m], out_save[m] = i, j, old - total
            for q in range(MAX_SEGMENTS):
                out_t[m, q] = wt[q] if q < k else STRAIGHT
                out_l[m, q] = wl[q] if q < k else 0.0
            m += 1
            i = j
            found = True
            break
        if not found:
            i += 1
    return m
