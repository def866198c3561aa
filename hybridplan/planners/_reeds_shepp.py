"""The compiled core of shortest car paths: Reeds-Shepp (forward and reverse) and Dubins (forward only).

Everything here works at unit turning radius with the start at the origin
facing +x; :mod:`.car_paths` scales and places the result.  A path is a short
list of segments, each a type (``LEFT``, ``STRAIGHT``, ``RIGHT``) and a signed
length (negative: driven in reverse).

Derivation (the words of J. A. Reeds and L. A. Shepp, "Optimal paths for a car
that goes both forwards and backwards", Pacific J. Math. 145(2), 1990, and of
L. E. Dubins, Amer. J. Math. 79, 1957).  At unit radius a left arc through a
pose with heading ``h`` turns about the centre ``p + i e^{ih}`` (complex
numbers), a right arc about ``p - i e^{ih}``.  Walking a word from the start
circle's centre ``C1 = (0, 1)`` to the centre of the circle through the goal
(``(x - sin phi, y + cos phi)`` for a left end arc, ``(x + sin phi,
y - cos phi)`` for a right one) gives the centre-to-centre vector
``d = rho e^{i theta}`` as a function of the segment lengths; solving it for
them gives each base word in closed form:

========================  ==============================================  =================================
base word                 ``d`` as the lengths make it                    solved
========================  ==============================================  =================================
L+ S+ L+   (CSC)          ``u e^{it}``                                    ``u = rho``, ``t = theta``
L+ S+ R+   (CSC)          ``e^{it} (u - 2i)``                             ``u = sqrt(rho^2 - 4)``
L+ R- L+   (C|C|C)        ``-4 sin(u/2) e^{i(t + u/2)}``                  ``u = 2 asin(rho / 4)``
L+ R- L-   (C|CC)         the same circles as C|C|C                       the same ``t, u``
L+ R+ L- R- (CC|CC)       ``2 (2 cos u - 1) e^{i(t - u - pi/2)}``         ``cos u = (2 +- rho) / 4``
L+ R- L- R+ (C|CC|C)      ``-2i e^{it} (2 - e^{iu})``                     ``cos u = (20 - rho^2) / 16``
L+ R-(pi/2) S- L- (C|CSC) ``e^{it} (-2 - (2 + u) i)``                     ``u = sqrt(rho^2 - 4) - 2``
L+ R-(pi/2) S- R-         ``-(2 + u) i e^{it}``                           ``u = rho - 2``
L+ R-(pi/2) S- L-(pi/2) R+ ``e^{it} (-2 - (4 + u) i)``                    ``u = sqrt(rho^2 - 4) - 4``
L+ R+ L+   (Dubins CCC)   ``4 sin(u/2) e^{i(t - u/2)}``                   ``u = 2 asin(rho / 4)``
========================  ==============================================  =================================

The last arc follows from the heading.  The other words come from three maps
of the goal that are automorphisms of the plane's motions: *time flip*
``(x, y, phi) -> (-x, y, -phi)`` (every segment driven the other way),
*reflection* ``(x, -y, -phi)`` (left and right swapped), and *backwards*
``(x cos phi + y sin phi, x sin phi - y cos phi, phi)`` (the segments in the
opposite order).  Flip and reflection on every base word and backwards on
C|CC and the two C|CSC words give the 48 Reeds-Shepp words; reflection on LSL,
LSR and LRL gives the six Dubins words.  Where an equation has two roots
(``u`` and ``2 pi - u``, both signs of ``cos u``) both are tried; every one is
a real path, so extra candidates can never beat the true optimum.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

LEFT, STRAIGHT, RIGHT = 0, 1, 2
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
#: Segments at most in one word.
MAX_SEGMENTS = 5
#: Lengths below this (at unit radius) are empty segments: no cusp, no samples.
EMPTY_SEGMENT = 1e-10

# Base words: segment types, directions (+1 forward, -1 reverse), count; the last one is Dubins' LRL.
BASE_TYPES = np.array([[0, 1, 0, 0, 0], [0, 1, 2, 0, 0], [0, 2, 0, 0, 0], [0, 2, 0, 0, 0], [0, 2, 0, 2, 0],
                       [0, 2, 0, 2, 0], [0, 2, 1, 0, 0], [0, 2, 1, 2, 0], [0, 2, 1, 0, 2], [0, 2, 0, 0, 0]],
                      dtype=np.int64)
BASE_SIGNS = np.array([[1, 1, 1, 0, 0], [1, 1, 1, 0, 0], [1, -1, 1, 0, 0], [1, -1, -1, 0, 0], [1, 1, -1, -1, 0],
                       [1, -1, -1, 1, 0], [1, -1, -1, -1, 0], [1, -1, -1, -1, 0], [1, -1, -1, -1, 1],
                       [1, 1, 1, 0, 0]], dtype=np.float64)
BASE_COUNT = np.array([3, 3, 3, 3, 4, 4, 4, 4, 5, 3], dtype=np.int64)
#: Base words used with their backwards form as well (the others map onto themselves).
RS_BACKWARDS = np.array([False, False, False, True, False, False, True, True, False, False])
RS_WORDS = 9
DUBINS_WORDS = np.array([0, 1, 9], dtype=np.int64)


@nb.njit(cache=True, inline="always")
def mod2pi(a):
    """``a`` in ``[0, 2 pi)``."""
    v = a - TWO_PI * math.floor(a / TWO_PI)
    return 0.0 if v >= TWO_PI else v


@nb.njit(cache=True, inline="always")
def end_circles(x, y, c, s):
    """Polar ``(rho, theta)`` of the vector from ``(0, 1)`` to the left and to the right turning centre of the
    goal ``(x, y)`` whose heading has cosine ``c`` and sine ``s``."""
    lx, ly = x - s, y - 1.0 + c
    rx, ry = x + s, y - 1.0 - c
    return math.sqrt(lx * lx + ly * ly), math.atan2(ly, lx), math.sqrt(rx * rx + ry * ry), math.atan2(ry, rx)


@nb.njit(cache=True)
def solve_base(word, phi, rho_l, th_l, rho_r, th_r, cand):
    """Segment magnitudes of base ``word`` to a goal of heading ``phi`` whose turning centres are at
    ``(rho_l, th_l)`` (left) and ``(rho_r, th_r)`` (right) from ``(0, 1)``; writes rows of ``cand``,
    returns their count."""
    n = 0
    if word == 0:  # L+ S+ L+
        t = mod2pi(th_l)
        cand[0, 0], cand[0, 1], cand[0, 2] = t, rho_l, mod2pi(phi - t)
        return 1
    if word == 1:  # L+ S+ R+
        if rho_r < 2.0:
            return 0
        u = math.sqrt(rho_r * rho_r - 4.0)
        t = mod2pi(th_r + math.atan2(2.0, u))
        cand[0, 0], cand[0, 1], cand[0, 2] = t, u, mod2pi(t - phi)
        return 1
    if word == 2 or word == 3 or word == 9:  # three arcs on two equal circles
        if rho_l > 4.0 + 1e-12:
            return 0
        a = 2.0 * math.asin(min(rho_l / 4.0, 1.0))
        for u in (a, TWO_PI - a):
            if word == 9:  # L+ R+ L+
                t = mod2pi(th_l + 0.5 * u)
                v = mod2pi(phi - t + u)
            else:
                t = mod2pi(th_l - 0.5 * u + math.pi)
                v = mod2pi(phi - t - u) if word == 2 else mod2pi(t + u - phi)
            cand[n, 0], cand[n, 1], cand[n, 2] = t, u, v
            n += 1
        return n
    if word == 4:  # L+ R+ L- R-: 2 cos u - 1 = +rho/2 or -rho/2
        for sgn in (1.0, -1.0):
            c = (2.0 + sgn * rho_r) / 4.0
            if c > 1.0 + 1e-12 or c < -1.0 - 1e-12:
                continue
            a = math.acos(max(-1.0, min(1.0, c)))
            for u in (a, TWO_PI - a):
                t = mod2pi(th_r + u + (HALF_PI if sgn > 0 else -HALF_PI))
                cand[n, 0], cand[n, 1], cand[n, 2], cand[n, 3] = t, u, u, mod2pi(phi - t + 2.0 * u)
                n += 1
        return n
    if word == 5:  # L+ R- L- R+
        c = (20.0 - rho_r * rho_r) / 16.0
        if c > 1.0 + 1e-12 or c < -1.0 - 1e-12:
            return 0
        a = math.acos(max(-1.0, min(1.0, c)))
        for u in (a, TWO_PI - a):
            t = mod2pi(th_r + HALF_PI + math.atan2(math.sin(u), 2.0 - math.cos(u)))
            cand[n, 0], cand[n, 1], cand[n, 2], cand[n, 3] = t, u, u, mod2pi(t - phi)
            n += 1
        return n
    if word == 6:  # L+ R-(pi/2) S- L-
        if rho_l * rho_l < 8.0:
            return 0
        r = math.sqrt(rho_l * rho_l - 4.0)
        t = mod2pi(th_l + math.atan2(r, -2.0))
        cand[0, 0], cand[0, 1], cand[0, 2], cand[0, 3] = t, HALF_PI, r - 2.0, mod2pi(t + HALF_PI - phi)
        return 1
    if word == 7:  # L+ R-(pi/2) S- R-
        if rho_r < 2.0:
            return 0
        t = mod2pi(th_r + HALF_PI)
        cand[0, 0], cand[0, 1], cand[0, 2], cand[0, 3] = t, HALF_PI, rho_r - 2.0, mod2pi(phi - t - HALF_PI)
        return 1
    # word 8: L+ R-(pi/2) S- L-(pi/2) R+
    if rho_r * rho_r < 20.0:
        return 0
    r = math.sqrt(rho_r * rho_r - 4.0)
    t = mod2pi(th_r + math.atan2(r, -2.0))
    cand[0, 0], cand[0, 1], cand[0, 2], cand[0, 3], cand[0, 4] = t, HALF_PI, r - 4.0, HALF_PI, mod2pi(t - phi)
    return 1


@nb.njit(cache=True, inline="always")
def candidate_cost(cand, c, word, flip, reverse_weight, arc_weight, cusp_cost):
    """Weighted cost of candidate row ``c`` of base ``word`` (time-flipped when ``flip``): reverse and arc
    lengths weighted, plus ``cusp_cost`` per change of direction between non-empty segments."""
    cost = 0.0
    last = 0.0
    for k in range(BASE_COUNT[word]):
        seg_len = cand[c, k]
        if seg_len < EMPTY_SEGMENT:
            continue
        d = -BASE_SIGNS[word, k] if flip else BASE_SIGNS[word, k]
        w = reverse_weight if d < 0 else 1.0
        if BASE_TYPES[word, k] != STRAIGHT:
            w *= arc_weight
        cost += seg_len * w
        if last != 0.0 and d != last:
            cost += cusp_cost
        last = d
    return cost


@nb.njit(cache=True)
def shortest_word(x, y, phi, reverse, reverse_weight, arc_weight, cusp_cost, out_types, out_lengths, cand):
    """The cheapest word from the origin to ``(x, y, phi)`` at unit radius.

    ``reverse`` selects Reeds-Shepp (True) or Dubins (False).  With unit
    weights and no cusp cost the cheapest word is the shortest path.  Writes
    the word into ``out_types`` / ``out_lengths`` (signed; ``cand`` is a
    ``(4, 5)`` scratch array) and returns ``(cost, length, segments)``;
    ``segments`` is 0 only when no word exists.
    """
    plain = reverse_weight == 1.0 and arc_weight == 1.0 and cusp_cost == 0.0
    best_cost = np.inf
    best_len = np.inf
    best_n = 0
    cphi, sphi = math.cos(phi), math.sin(phi)
    for back in range(2 if reverse else 1):
        if back:
            gx, gy, gphi = x * cphi + y * sphi, x * sphi - y * cphi, phi
        else:
            gx, gy, gphi = x, y, phi
        for flip in range(2 if reverse else 1):
            for refl in range(2):
                fx = -gx if flip else gx
                fy = -gy if refl else gy
                fphi = -gphi if (flip != refl) else gphi
                rho_l, th_l, rho_r, th_r = end_circles(fx, fy, cphi, -sphi if (flip != refl) else sphi)
                for wi in range(RS_WORDS if reverse else 3):
                    word = wi if reverse else DUBINS_WORDS[wi]
                    if back and not RS_BACKWARDS[word]:
                        continue
                    nb_ = BASE_COUNT[word]
                    m = solve_base(word, fphi, rho_l, th_l, rho_r, th_r, cand)
                    for c in range(m):
                        total = 0.0
                        for k in range(nb_):
                            total += cand[c, k]
                        cost = total if plain else candidate_cost(cand, c, word, flip, reverse_weight, arc_weight,
                                                                  cusp_cost)
                        if cost < best_cost:
                            best_cost, best_len, best_n = cost, total, nb_
                            for k in range(nb_):
                                j = nb_ - 1 - k if back else k
                                ty = BASE_TYPES[word, k]
                                out_types[j] = 2 - ty if (refl and ty != STRAIGHT) else ty
                                out_lengths[j] = cand[c, k] * (-BASE_SIGNS[word, k] if flip else BASE_SIGNS[word, k])
    return best_cost, best_len, best_n


@nb.njit(cache=True)
def path_length(x, y, phi, reverse):
    """Shortest Reeds-Shepp (``reverse``) or Dubins length from the origin to ``(x, y, phi)``, unit radius."""
    t = np.zeros(MAX_SEGMENTS, dtype=np.int64)
    seg_len = np.zeros(MAX_SEGMENTS)
    return shortest_word(x, y, phi, reverse, 1.0, 1.0, 0.0, t, seg_len, np.zeros((4, MAX_SEGMENTS)))[1]


@nb.njit(cache=True)
def relative_goal(x0, y0, th0, x1, y1, th1, radius):
    """The goal in the start's frame, scaled to unit radius."""
    dx, dy = (x1 - x0) / radius, (y1 - y0) / radius
    c, s = math.cos(th0), math.sin(th0)
    return c * dx + s * dy, -s * dx + c * dy, th1 - th0


@nb.njit(cache=True, inline="always")
def advance(x, y, th, ty, seg_len, radius):
    """The pose after driving signed length ``seg_len`` (metres) on a segment of type ``ty`` at ``radius``."""
    if ty == STRAIGHT:
        return x + seg_len * math.cos(th), y + seg_len * math.sin(th), th
    a = seg_len / radius
    if ty == LEFT:
        return (x + radius * (math.sin(th + a) - math.sin(th)), y - radius * (math.cos(th + a) - math.cos(th)),
                th + a)
    return x - radius * (math.sin(th - a) - math.sin(th)), y + radius * (math.cos(th - a) - math.cos(th)), th - a


@nb.njit(cache=True)
def sample_word(x0, y0, th0, radius, types, lengths, n, step):
    """Samples every ``step`` metres of driven length along a word (``lengths`` in metres, signed).

    Each stretch driven in one direction is sampled from its start at
    multiples of ``step``, and its end (a cusp, or the goal) is always a
    sample, so every gap is ``step`` except the last of each stretch, which
    is at most ``step``.  Returns an ``(N, 6)`` array of ``x, y, heading,
    direction (+1 / -1), driven distance, segment index``.
    """
    total = 0.0
    for k in range(n):
        total += abs(lengths[k])
    cap = int(total / step) + 2 * n + 3
    out = np.empty((cap, 6))
    out[0, 0], out[0, 1], out[0, 2], out[0, 4], out[0, 5] = x0, y0, th0, 0.0, 0.0
    out[0, 3] = 1.0
    for k in range(n):
        if abs(lengths[k]) >= EMPTY_SEGMENT * radius:
            out[0, 3] = 1.0 if lengths[k] > 0 else -1.0
            break
    m = 1
    x, y, th = x0, y0, th0
    s_seg = 0.0        # driven distance at the current segment's start
    s_piece = 0.0      # ... and at the current one-direction stretch's start
    last_dir = 0.0
    tol = 1e-9 * max(step, 1.0)
    for k in range(n):
        seg_len = lengths[k]
        a = abs(seg_len)
        if a < EMPTY_SEGMENT * radius:
            continue
        d = 1.0 if seg_len > 0 else -1.0
        if last_dir != 0.0 and d != last_dir:
            s_piece = s_seg
        last_dir = d
        # the stretch goes on after this segment unless the next non-empty one turns back (or there is none)
        ends_piece = True
        for j in range(k + 1, n):
            if abs(lengths[j]) >= EMPTY_SEGMENT * radius:
                ends_piece = (lengths[j] > 0) != (seg_len > 0)
                break
        q = s_piece + step * math.floor((s_seg - s_piece) / step)
        while q <= s_seg + a + tol:
            if q > s_seg + tol:
                px, py, pth = advance(x, y, th, types[k], d * min(q - s_seg, a), radius)
                out[m, 0], out[m, 1], out[m, 2], out[m, 3], out[m, 4], out[m, 5] = px, py, pth, d, q, k
                m += 1
            q += step
        x, y, th = advance(x, y, th, types[k], seg_len, radius)
        s_seg += a
        if ends_piece and out[m - 1, 4] < s_seg - tol:
            out[m, 0], out[m, 1], out[m, 2], out[m, 3], out[m, 4], out[m, 5] = x, y, th, d, s_seg, k
            m += 1
    return out[:m]


def warm() -> None:
    """Compile (or load) the kernels once."""
    t = np.zeros(MAX_SEGMENTS, dtype=np.int64)
    lens = np.zeros(MAX_SEGMENTS)
    for rev in (True, False):
        shortest_word(3.0, 1.0, 0.5, rev, 2.0, 1.0, 0.5, t, lens, np.zeros((4, MAX_SEGMENTS)))
        path_length(3.0, 1.0, 0.5, rev)
    relative_goal(0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0)
    sample_word(0.0, 0.0, 0.0, 1.0, t, lens, 3, 0.1)
