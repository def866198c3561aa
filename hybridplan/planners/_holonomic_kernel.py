"""The compiled 2-D obstacle heuristic of the car-like searches (numba): a 16-move Dijkstra search from the goal.

Hybrid A*'s second heuristic (Dolgov et al. 2010, "non-holonomic-without-
obstacles" beside "holonomic-with-obstacles") is the distance from each cell to
the goal's through the cells the car's reference point can use.  The search
runs in slices of cells, so that its caller can keep a time budget, and on
the heap below, which the lattice search shares.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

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
def grid_distance_run(occ, weight, res, dist, hk, hs, size, budget):
    """Settle up to ``budget`` cells of the search :func:`grid_distance_start` began.

    Returns ``DIJKSTRA_DONE``, ``DIJKSTRA_RUNNING`` (the budget ran out) or
    ``DIJKSTRA_FULL`` (the heap needs more room for one cell's 16 pushes).

    ``dist`` ends as the cost from every free cell centre to the goal cell's
    over 16 moves (inf where unreachable): a move's length times ``1 +`` the
    smaller ``weight`` of its two cells (all zero: metres).  A diagonal or
    knight move needs the cells its segment crosses free as well.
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
            nd = key + costs[m] * (1.0 + min(weight[r, c], weight[nr, nc]))
            if nd < dist[nr, nc]:
                dist[nr, nc] = nd
                n = heap_push(hk, hs, n, nd, nr * w + nc)
    size[0] = n
    return DIJKSTRA_DONE if n == 0 else DIJKSTRA_RUNNING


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


