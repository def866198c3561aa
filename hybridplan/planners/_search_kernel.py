"""The compiled core of grid A* and jump point search (numba); their buffers are in :mod:`._search_workspace`."""

from __future__ import annotations

import math

import numba as nb
import numpy as np


#: The eight moves ``(drow, dcol)`` counter-clockwise from east; index = heading.
DIRECTIONS = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)], dtype=np.int64)

#: Heuristic names and the codes the kernel uses.
HEURISTICS = {"zero": 0, "manhattan": 1, "euclidean": 2, "octile": 3, "chebyshev": 4}
HEURISTIC_ALIASES = {"dijkstra": "zero", "none": "zero", "euclid": "euclidean", "diagonal": "octile"}

SIX_MODES = ("steer", "hex")
_SQRT2 = math.sqrt(2.0)
EMPTY = np.empty(0, dtype=np.float64)


# ---------------------------------------------------------------------------
# Compiled kernel
# ---------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _heuristic(code, r, c, gr, gc):
    dr = abs(r - gr)
    dc = abs(c - gc)
    if code == 3:  # octile first: the default
        lo = min(dr, dc)
        return float(max(dr, dc) - lo) + 1.4142135623730951 * lo
    if code == 0:
        return 0.0
    if code == 1:
        return float(dr + dc)
    if code == 2:
        return math.sqrt(float(dr * dr + dc * dc))
    return float(max(dr, dc))


#: Heuristic inflation that breaks the many ties of grid costs towards the goal.  With a
#: consistent heuristic the path is within a factor (1 + 1e-9) of the optimum (weighted A*).
TIE = 1e-9

_STEP = np.array([math.sqrt(2.0) if dr and dc else 1.0 for dr, dc in DIRECTIONS])
DIR_R = DIRECTIONS[:, 0].copy()
DIR_C = DIRECTIONS[:, 1].copy()
# For each 8-bit move mask, its set bits in order: the expansion loop visits legal moves only.
_BIT_COUNT = np.array([bin(m).count("1") for m in range(256)], dtype=np.int64)
_BIT_LIST = np.array([[d for d in range(8) if m >> d & 1] + [0] * (8 - bin(m).count("1")) for m in range(256)],
                     dtype=np.int64)


def _parent_reach_table():
    """``table[a, mp]``: the moves from a cell entered by move ``a`` that lead to its parent or to a neighbour of it.

    The parent ``p`` sits at ``-DIRECTIONS[a]``; ``mp`` is ``p``'s mask of legal moves.  A move ``k`` is in the
    table when ``DIRECTIONS[a] + DIRECTIONS[k]`` is zero (back to ``p``) or is a move that ``mp`` allows.
    """
    total = DIRECTIONS[:, None, :] + DIRECTIONS[None, :, :]  # (a, k, 2): from p to the cell move k reaches
    weights = 1 << np.arange(8)
    back = (total == 0).all(axis=-1) @ weights  # (a,): the move back to p, as a bit
    # (a, j): the moves k whose cell p reaches by its own move j, as bits
    by_move = (total[:, :, None, :] == DIRECTIONS[None, None, :, :]).all(axis=-1).transpose(0, 2, 1) @ weights
    allowed = (np.arange(256)[:, None] >> np.arange(8)) & 1  # (mp, j)
    return back[:, None] | np.bitwise_or.reduce(allowed[None] * by_move[:, None, :], axis=-1)  # (a, mp)


#: Moves the bucketed A* skips after arriving by move ``a`` (:func:`bucket_astar_kernel`).
_PARENT_REACH = _parent_reach_table()


@nb.njit(cache=True, error_model="numpy")
def _jump_straight(moves_ok, off, cell, d, goal, scanned):
    """Walk straight in direction ``d`` from ``cell``; the first jump point, or -1.

    A cell is a jump point when it is the goal or has a forced neighbour: a
    side cell that is free here but blocked beside the previous cell, so the
    corner rule kept the diagonal from reaching it more cheaply.
    ``scanned[0]`` counts the cells walked (the search's work besides
    expansions).
    """
    left = (d + 2) & 7
    right = (d + 6) & 7
    n = 0
    found = -1
    while (moves_ok[cell] >> d) & 1:
        back = cell
        cell += off[d]
        n += 1
        if cell == goal:
            found = cell
            break
        m = moves_ok[cell]
        mb = moves_ok[back]
        if ((m >> left) & 1 and not (mb >> left) & 1) or ((m >> right) & 1 and not (mb >> right) & 1):
            found = cell
            break
    scanned[0] += n
    return found


#: Diagonal steps after which a diagonal jump stops although it found nothing (:func:`_jump`).
DIAGONAL_REACH = 8


@nb.njit(cache=True, error_model="numpy")
def _jump(moves_ok, off, cell, d, goal, scanned):
    """The first jump point from ``cell`` in direction ``d`` (straight or diagonal), or -1.

    A diagonal jump also stops after :data:`DIAGONAL_REACH` steps and returns
    the cell it reached.  That keeps the search exact: the cell lies on the
    diagonal at its true cost, and its expansion (the diagonal and its two
    straight components) goes on where the jump stopped.  Unbounded, the
    first expansion in open ground scans every cell of the four quadrants
    before the goal can be popped: 260,000 cells for a query of three cells
    on an empty 512 x 512 map (0.8 ms, against 0.05 ms bounded).  On the
    benchmark's maps, where diagonals are short, it changed no time.
    """
    if d & 1 == 0:
        return _jump_straight(moves_ok, off, cell, d, goal, scanned)
    a = (d + 7) & 7
    b = (d + 1) & 7
    for _ in range(DIAGONAL_REACH):
        if not (moves_ok[cell] >> d) & 1:
            return -1
        cell += off[d]
        scanned[0] += 1
        if cell == goal:
            return cell
        # a diagonal step stops where one of its straight components finds something
        if (_jump_straight(moves_ok, off, cell, a, goal, scanned) >= 0
                or _jump_straight(moves_ok, off, cell, b, goal, scanned) >= 0):
            return cell
    return cell


@nb.njit(cache=True, error_model="numpy")
def _jps_directions(moves_ok, off, cell, d_in):
    """Directions jump point search keeps at ``cell`` after arriving in direction ``d_in``."""
    if d_in & 1:  # diagonal arrival: the diagonal and its two straight components
        return (1 << d_in) | (1 << ((d_in + 1) & 7)) | (1 << ((d_in + 7) & 7))
    keep = 1 << d_in  # straight arrival: straight on, and each forced side with its diagonal
    m = moves_ok[cell]
    mb = moves_ok[cell - off[d_in]]
    left = (d_in + 2) & 7
    right = (d_in + 6) & 7
    if (m >> left) & 1 and not (mb >> left) & 1:
        keep |= (1 << left) | (1 << ((d_in + 1) & 7))
    if (m >> right) & 1 and not (mb >> right) & 1:
        keep |= (1 << right) | (1 << ((d_in + 7) & 7))
    return keep


@nb.njit(cache=True, error_model="numpy")
def astar_kernel(moves_ok, width, start, goal, n_head, start_heading, dir_mask, turn_mask,
                  hcode, h_weight, f_bias, cell_cost, jump_points, g, parent, stamp, came,
                  heap_key, heap_state, cur, size, expanded, scanned):
    """A* over states ``cell * n_head + heading`` (``n_head`` 1: cells only; 9: with heading).

    ``moves_ok[cell]`` has bit ``d`` set where move ``d`` (``DIRECTIONS``) from
    the cell is legal (on the map, free, corner rule applied), so the loop
    makes no bounds or obstacle test.  Heading 8 is "no previous move".
    ``stamp[s] == cur`` marks an open state (``g``, ``parent`` valid),
    ``-cur`` a closed one.  The heap is lazy: a state improved while open is
    pushed again and its stale entry skipped when popped.  Returns
    ``(goal_state, expanded, heap_size)``: ``goal_state`` is -1 when the open
    list runs dry, -2 when the heap is full (grow it and call again with the
    returned size and count to resume).  The heap is 4-ary (fewer levels than
    a binary heap, for the same comparisons).

    With ``jump_points`` the successors of a cell are not its neighbours but
    the jump points found along the directions that survive pruning (jump
    point search, Harabor and Grastien): straight on, plus each forced side
    and its diagonal, after a straight arrival; the diagonal and its two
    components after a diagonal one.  ``came[cell]`` keeps the arrival
    direction; ``n_head`` must be 1 and the heuristic octile, and
    ``scanned[0]`` adds up the cells the jumps walk.
    """
    off = DIR_R * width + DIR_C
    gr = goal // width
    gc = goal - gr * width
    inv_width = 1.0 / width
    use_bias = f_bias.shape[0] > 0
    use_cost = cell_cost.shape[0] > 0
    if size == 0:  # a new search; otherwise resume one whose heap was grown
        s0 = start * n_head + start_heading if n_head > 1 else start
        stamp[s0] = cur
        g[s0] = 0.0
        parent[s0] = -1
        came[s0] = 8
        sr = start // width
        heap_key[0] = h_weight * _heuristic(hcode, sr, start - sr * width, gr, gc)
        heap_state[0] = s0
        size = 1
    while size > 0:
        if size + 8 > heap_key.shape[0]:  # an expansion pushes at most 8 entries
            return -2, expanded, size
        # pop the 4-ary heap, written out: as a function call it costs a quarter of the run time
        s = heap_state[0]
        size -= 1
        if size > 0:  # move the last entry down from the root
            key = heap_key[size]
            st = heap_state[size]
            i = 0
            while True:
                child = 4 * i + 1
                if child >= size:
                    break
                best = child
                bk = heap_key[child]
                last = min(child + 4, size)
                for j in range(child + 1, last):
                    if heap_key[j] < bk:
                        bk = heap_key[j]
                        best = j
                if bk < key:
                    heap_key[i] = bk
                    heap_state[i] = heap_state[best]
                    i = best
                else:
                    break
            heap_key[i] = key
            heap_state[i] = st
        if stamp[s] != cur:  # a stale entry of a state already closed
            continue
        stamp[s] = -cur
        if n_head == 1:
            cell = s
            head = 8
        else:
            cell = s // n_head
            head = s - cell * n_head
        if cell == goal:
            return s, expanded, size
        expanded += 1
        m = moves_ok[cell] & dir_mask
        if head < 8:  # heading-relative rule: rotate the allowed turns onto this heading
            m &= ((turn_mask << head) | (turn_mask >> (8 - head))) & 0xFF
        if jump_points and came[cell] < 8:
            m &= _jps_directions(moves_ok, off, cell, came[cell])
        if m == 0:
            continue
        r = int((cell + 0.5) * inv_width)  # exact, and cheaper than an integer division
        c = cell - r * width
        gs = g[s]
        for k in range(_BIT_COUNT[m]):
            d = _BIT_LIST[m, k]
            if jump_points:
                ncell = _jump(moves_ok, off, cell, d, goal, scanned)
                if ncell < 0:
                    continue
                n_steps = (ncell - cell) // off[d]
                nr = r + n_steps * DIR_R[d]
                nc = c + n_steps * DIR_C[d]
                step = n_steps * _STEP[d]
            else:
                nr = r + DIR_R[d]
                nc = c + DIR_C[d]
                ncell = nr * width + nc
                step = _STEP[d]
            ns = ncell if n_head == 1 else ncell * n_head + d
            if stamp[ns] == -cur:
                continue
            if use_cost:
                step *= 1.0 + cell_cost[ncell]
            ng = gs + step
            if stamp[ns] == cur and ng >= g[ns]:
                continue
            stamp[ns] = cur
            g[ns] = ng
            parent[ns] = s
            if jump_points:
                came[ns] = d
            key = ng + h_weight * _heuristic(hcode, nr, nc, gr, gc)
            if use_bias:
                key += f_bias[ncell]
            i = size  # push: sift the new entry up
            size += 1
            while i > 0:
                p = (i - 1) >> 2
                if key < heap_key[p]:
                    heap_key[i] = heap_key[p]
                    heap_state[i] = heap_state[p]
                    i = p
                else:
                    break
            heap_key[i] = key
            heap_state[i] = ns
    return -1, expanded, size


#: The bucketed open list (:func:`bucket_astar_kernel`): buckets ``BUCKET_WIDTH`` wide in ``f``, in a ring of
#: ``N_BUCKETS``.  With a consistent heuristic a successor's ``f`` exceeds its parent's by at most twice the
#: step (2 sqrt 2), so every open entry lies within 2.83 of the lowest: 32 buckets of 1/8 span 4.
BUCKET_WIDTH = 0.125
N_BUCKETS = 32
#: Tags of :func:`bucket_astar_kernel`: ``tag[cell] - base`` is the arrival move (8 at the start), plus this bit
#: once the cell has been expanded.  A tag below ``base`` is left over from an earlier query.
EXPANDED = 16
TAG_STRIDE = 32


@nb.njit(cache=True, error_model="numpy")
def bucket_astar_kernel(moves_ok, width, start, goal, dir_mask, hcode, h_weight, g, tag,
                        e_state, e_g, e_next, head, base):
    """Exact A* over cells with a bucketed open list instead of a heap.

    The open list is a ring of buckets by ``f = g + h``, each a LIFO stack
    (linked entries ``e_state``, ``e_g``, ``e_next``; ``head`` the ring): a
    push and a pop cost O(1) where a heap pays O(log n), and LIFO order
    breaks ties towards the deepest entry.  Inside the lowest bucket the
    entries are not sorted, so a cell may be expanded before its cheapest
    path is known; a later cheaper path reopens it (label correcting).
    Every path cheaper than the best found so far is kept open, and the
    search stops once the lowest bucket starts at or above that best, so
    the result is the shortest path (to within 1e-9 relative, the tolerance
    against rounding of equal sums) whenever ``h_weight * h`` is consistent.

    A cell entered from parent ``p`` does not try the cells ``p`` itself
    reaches in one legal move (``p`` and up to four of its neighbours): ``p``
    was expanded with the ``g`` that ``s`` was reached by, and one move costs
    less than two (1 or sqrt 2 against at least 2), so those tries would all
    fail.  The search does the same work with 3-5 fewer tries per expansion.

    ``g`` and ``tag`` are per cell; ``tag[c] >= base`` marks a cell reached
    by this query and says from which move (:data:`EXPANDED` set once
    expanded), so no per-query clearing is needed.  Returns
    ``(goal, expanded)``, ``goal`` -1 when unreachable and -2 when the entry
    pool is full (grow it and search again with a new ``base``).
    """
    off = DIR_R * width + DIR_C
    gr = goal // width
    gc = goal - gr * width
    inv_width = 1.0 / width
    inv_delta = 1.0 / BUCKET_WIDTH
    ring = head.shape[0] - 1
    cap = e_state.shape[0]
    head[:] = -1
    tag[start] = base + 8
    g[start] = 0.0
    if start == goal:
        return goal, 0
    sr = start // width
    cb = int(h_weight * _heuristic(hcode, sr, start - sr * width, gr, gc) * inv_delta)  # the lowest bucket
    e_state[0] = start
    e_g[0] = 0.0
    e_next[0] = -1
    head[cb & ring] = 0
    free = -1  # recycled entries
    top = 1
    count = 1
    expanded = 0
    cut = np.inf  # entries with f >= cut cannot improve on the best path to the goal found so far
    while count > 0:
        b = cb & ring
        e = head[b]
        if e < 0:
            cb += 1
            if cb * BUCKET_WIDTH >= cut:
                break
            continue
        head[b] = e_next[e]
        count -= 1
        s = e_state[e]
        gs = e_g[e]
        e_next[e] = free
        free = e
        if gs != g[s] or s == goal:  # stale (improved since it was pushed), or the goal
            continue
        tag[s] |= EXPANDED
        expanded += 1
        m = moves_ok[s] & dir_mask
        a = (tag[s] - base) & 15
        if a < 8:  # skip the cells the parent reaches in one move: via s they cost more (see the docstring)
            m &= ~_PARENT_REACH[a, moves_ok[s - off[a]] & dir_mask]
        r = int((s + 0.5) * inv_width)
        c = s - r * width
        for k in range(_BIT_COUNT[m]):
            d = _BIT_LIST[m, k]
            ns = s + off[d]
            ng = gs + _STEP[d]
            if tag[ns] >= base and ng + 1e-9 * (1.0 + ng) >= g[ns]:
                continue
            f = ng + h_weight * _heuristic(hcode, r + DIR_R[d], c + DIR_C[d], gr, gc)
            if f >= cut:
                continue
            if ns == goal:
                cut = ng - 1e-9 * (1.0 + ng)
            t = tag[ns]
            tag[ns] = base + d + ((t - base) & EXPANDED if t >= base else 0)  # a reopened cell stays searched
            g[ns] = ng
            if free >= 0:
                ne = free
                free = e_next[free]
            elif top < cap:
                ne = top
                top += 1
            else:
                return -2, expanded
            nb_ = max(int(f * inv_delta), cb) & ring  # never below the lowest bucket (rounding)
            e_state[ne] = ns
            e_g[ne] = ng
            e_next[ne] = head[nb_]
            head[nb_] = ne
            count += 1
    return (goal if cut < np.inf else -1), expanded


@nb.njit(cache=True)
def trace_tags(tag, goal, width, base):
    """The cells ``(row, col)`` from the start to ``goal`` by the arrival moves in ``tag`` (:func:`bucket_astar_kernel`)."""
    off = DIR_R * width + DIR_C
    n = 1
    s = goal
    while (tag[s] - base) & 15 != 8:
        s -= off[(tag[s] - base) & 15]
        n += 1
    cells = np.empty((n, 2), dtype=np.int64)  # (row, col), so the caller needs no unflattening
    s = goal
    for i in range(n - 1, -1, -1):
        r = s // width
        cells[i, 0] = r
        cells[i, 1] = s - r * width
        if i:
            s -= off[(tag[s] - base) & 15]
    return cells


@nb.njit(cache=True)
def trace(parent, goal_state, n_head):
    n = 0
    s = goal_state
    while s >= 0:
        n += 1
        s = parent[s]
    cells = np.empty(n, dtype=np.int64)
    s = goal_state
    for i in range(n - 1, -1, -1):
        cells[i] = s // n_head
        s = parent[s]
    return cells


@nb.njit(cache=True)
def trace_jumps(parent, goal, width):
    """The cells ``(row, col)`` from the start to ``goal`` along the jump points' ``parent`` chain (jump point
    search), every cell between two jump points filled in: consecutive jump points lie on one row, column or
    diagonal."""
    n = 1
    s = goal
    while parent[s] >= 0:  # cells on the way: the larger of the row and column gaps of each leg
        p = parent[s]
        n += max(abs(s // width - p // width), abs(s % width - p % width))
        s = p
    cells = np.empty((n, 2), dtype=np.int64)
    i = n - 1
    s = goal
    cells[i, 0] = s // width
    cells[i, 1] = s % width
    while parent[s] >= 0:
        p = parent[s]
        r, c = s // width, s % width
        dr, dc = np.sign(p // width - r), np.sign(p % width - c)
        for _ in range(max(abs(p // width - r), abs(p % width - c))):
            r += dr
            c += dc
            i -= 1
            cells[i, 0] = r
            cells[i, 1] = c
        s = p
    return cells
