"""The compiled core of D* Lite (:mod:`hybridplan.planners.dstar`): its priority queue, vertex update and search.

Koenig and Likhachev's optimised D* Lite (AAAI 2002, Fig. 4) over the eight-direction grid without corner
cutting, read top to bottom: :func:`update_vertex` is ``UpdateVertex``, :func:`compute` is
``ComputeShortestPath``.  The state lives in flat arrays indexed by ``r * w + c``:

``g``, ``rhs``
    cost-to-goal estimates, in integer units of 2**-30 cells (``UNIT``) so every sum is exact;
``blocked``
    the edited map;
``q_k1``, ``q_k2``, ``q_u``, ``q_size``
    the open list, a binary heap ordered by ``(k1, k2, u)``; ``q_size[0]`` is its length;
``open_``, ``open_k1``, ``open_k2``
    which vertices are open and under which key: a heap entry whose key differs is stale and skipped
    (lazy deletion), as ``heapq`` with a dictionary did before.

The order ``(k1, k2, u)`` is total, so the vertices come off the heap in one sequence whatever its layout.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._search_kernel import DIR_C, DIR_R

#: Costs in integer units of 2**-30 cells, so that every g, rhs, key and k_m is a whole number below 2**53 and
#: float arithmetic on them is exact: with rounded sums of sqrt(2) two equal keys can differ in the last bit,
#: and the search then stops before a cell it needed.
UNIT = float(2**30)
DIAG = float(round(math.sqrt(2.0) * 2**30))

#: What :func:`compute` returns.
DONE, FULL = 0, 1


@nb.njit(cache=True)
def heuristic(a, b, w):
    """The octile distance between flat cells ``a`` and ``b``, in units."""
    dr = abs(a // w - b // w)
    dc = abs(a % w - b % w)
    lo = min(dr, dc)
    return (max(dr, dc) - lo) * UNIT + lo * DIAG


#: The eight moves of ``DIRECTIONS`` as tuples: indexed in a loop they compile to constants, and the vertex
#: update ran 3.6 times faster than with the arrays.
MOVE_R = tuple(int(v) for v in DIR_R)
MOVE_C = tuple(int(v) for v in DIR_C)


@nb.njit(cache=True)
def neighbour(r, c, d, w, h):
    """The flat cell the move ``d`` leads to from the cell ``(r, c)``, or -1 off the map."""
    rr = r + MOVE_R[d]
    cc = c + MOVE_C[d]
    if rr < 0 or rr >= h or cc < 0 or cc >= w:
        return -1
    return rr * w + cc


@nb.njit(cache=True)
def step_cost(blocked, r, c, d, w):
    """The cost of the move ``d`` from ``(r, c)`` (on the map): inf into or past a blocked cell (no corner
    cutting: both cells beside a diagonal must be free)."""
    rr = r + MOVE_R[d]
    cc = c + MOVE_C[d]
    if blocked[r * w + c] or blocked[rr * w + cc]:
        return np.inf
    if d & 1:
        if blocked[rr * w + c] or blocked[r * w + cc]:
            return np.inf
        return DIAG
    return UNIT


@nb.njit(cache=True)
def _less(a1, a2, au, b1, b2, bu):
    return a1 < b1 or (a1 == b1 and (a2 < b2 or (a2 == b2 and au < bu)))


@nb.njit(cache=True)
def _put(q_k1, q_k2, q_u, i, k1, k2, u):
    q_k1[i] = k1
    q_k2[i] = k2
    q_u[i] = u


@nb.njit(cache=True)
def push(u, k1, k2, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2):
    """Open ``u`` under the key ``(k1, k2)`` (the caller keeps room in the heap)."""
    open_[u] = True
    open_k1[u] = k1
    open_k2[u] = k2
    i = q_size[0]
    q_size[0] = i + 1
    while i > 0:  # sift up
        p = (i - 1) >> 1
        if not _less(k1, k2, u, q_k1[p], q_k2[p], q_u[p]):
            break
        _put(q_k1, q_k2, q_u, i, q_k1[p], q_k2[p], q_u[p])
        i = p
    _put(q_k1, q_k2, q_u, i, k1, k2, u)


@nb.njit(cache=True)
def pop(q_k1, q_k2, q_u, q_size):
    """Remove the heap's smallest entry."""
    n = q_size[0] - 1
    q_size[0] = n
    k1, k2, u = q_k1[n], q_k2[n], q_u[n]
    i = 0
    while True:  # sift the last entry down from the root
        child = 2 * i + 1
        if child >= n:
            break
        if child + 1 < n and _less(q_k1[child + 1], q_k2[child + 1], q_u[child + 1],
                                   q_k1[child], q_k2[child], q_u[child]):
            child += 1
        if not _less(q_k1[child], q_k2[child], q_u[child], k1, k2, u):
            break
        _put(q_k1, q_k2, q_u, i, q_k1[child], q_k2[child], q_u[child])
        i = child
    _put(q_k1, q_k2, q_u, i, k1, k2, u)


@nb.njit(cache=True)
def top(q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2):
    """The smallest open vertex (stale entries dropped on the way), or -1 when none is open."""
    while q_size[0] > 0:
        u = q_u[0]
        if open_[u] and open_k1[u] == q_k1[0] and open_k2[u] == q_k2[0]:
            return u
        pop(q_k1, q_k2, q_u, q_size)
    return -1


@nb.njit(cache=True)
def best_successor(g, blocked, u, w, h):
    """``(min over the neighbours v of c(u, v) + g(v), that v)``: the first of equal ones in ``DIRECTIONS``
    order, and ``(inf, -1)`` when every move is blocked."""
    best = np.inf
    nxt = -1
    ur = u // w
    uc = u - ur * w
    for d in range(8):
        v = neighbour(ur, uc, d, w, h)
        if v >= 0:
            c = step_cost(blocked, ur, uc, d, w) + g[v]
            if c < best:
                best = c
                nxt = v
    return best, nxt


@nb.njit(cache=True)
def update_vertex(u, g, rhs, blocked, w, h, s, goal, km, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2):
    """``UpdateVertex(u)``: its one-step lookahead ``rhs``, and open under its key while inconsistent."""
    if u != goal:
        rhs[u] = best_successor(g, blocked, u, w, h)[0]
    open_[u] = False
    if g[u] != rhs[u]:
        m = min(g[u], rhs[u])
        push(u, m + heuristic(s, u, w) + km, m, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2)


@nb.njit(cache=True)
def compute(g, rhs, blocked, w, h, s, goal, km, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2, expanded):
    """``ComputeShortestPath``: expand until ``s`` is consistent and no open key is below its own.

    ``expanded[0]`` counts the vertices taken off the open list.  Returns :data:`DONE`, or :data:`FULL` when
    the heap may not hold another expansion's pushes: grow it and call again, the search resumes where it stopped.
    """
    while True:
        if q_size[0] + 10 > q_u.shape[0]:  # an expansion pushes at most nine entries
            return FULL
        u = top(q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2)
        if u < 0:
            return DONE
        k1, k2 = q_k1[0], q_k2[0]
        ms = min(g[s], rhs[s])
        s1 = ms + km  # key(s): h(s, s) is 0
        if not _less(k1, k2, 0, s1, ms, 0) and rhs[s] == g[s]:  # k_old >= key(s)
            return DONE
        pop(q_k1, q_k2, q_u, q_size)
        open_[u] = False
        expanded[0] += 1
        m = min(g[u], rhs[u])
        n1 = m + heuristic(s, u, w) + km
        if k1 < n1 or (k1 == n1 and k2 < m):  # its key rose (k_m grew): queue it again
            push(u, n1, m, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2)
            continue
        if g[u] > rhs[u]:
            g[u] = rhs[u]
        else:
            g[u] = np.inf
            update_vertex(u, g, rhs, blocked, w, h, s, goal, km, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2)
        ur = u // w
        uc = u - ur * w
        for d in range(8):
            v = neighbour(ur, uc, d, w, h)
            if v >= 0:
                update_vertex(v, g, rhs, blocked, w, h, s, goal, km, q_k1, q_k2, q_u, q_size, open_, open_k1, open_k2)


@nb.njit(cache=True)
def extract_path(g, blocked, w, h, s, goal):
    """The flat cells from ``s`` to ``goal``, each step to the neighbour of least cost plus ``g`` (the first
    of equal ones, in ``DIRECTIONS`` order); ``g[s]`` must be finite."""
    path = np.empty(g.shape[0], dtype=np.int64)
    path[0] = s
    n = 1
    u = s
    while u != goal and n < g.shape[0]:
        nxt = best_successor(g, blocked, u, w, h)[1]
        if nxt < 0:
            break
        u = nxt
        path[n] = u
        n += 1
    return path[:n]
