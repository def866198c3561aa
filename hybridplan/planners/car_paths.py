"""Shortest paths of a car between two poses on an empty plane: Reeds-Shepp and Dubins.

A car of minimum turning radius ``R`` drives arcs of radius ``R`` (left or
right) and straight lines.  Reeds and Shepp (Pacific J. Math. 145(2), 1990)
showed that when it may also reverse, a shortest path is one of 48 words of at
most five segments (CSC, CCC, CCCC, CCSC, CCSCC with their cusps); Dubins
(Amer. J. Math. 79, 1957) that forward only it is one of six (LSL, RSR, LSR,
RSL, RLR, LRL).  The closed forms and how the symmetries give all the words are
derived in :mod:`._reeds_shepp`; this module places them in the world.

Examples
--------
>>> import math
>>> from hybridplan.planners.car_paths import dubins_path, reeds_shepp_path
>>> p = dubins_path((0, 0, 0), (5, 3, math.pi), 1.732)
>>> round(p.length, 2), p.word                       # OMPL's DubinsStateSpace(1.732) says 10.46
(10.46, 'R+S+L+')
>>> q = reeds_shepp_path((0, 0, 0), (-4, 0, 0), 1.0)   # straight back
>>> q.word, round(q.length, 6), q.cusps
('S-', 4.0, 0)
>>> s = p.sample(0.5)
>>> [round(float(s[k][-1]), 9) for k in ("x", "y")], set(s["direction"].tolist()), float(s["s"][1])
([5.0, 3.0], {1.0}, 0.5)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import choice, number, point
from ..exceptions import ParameterError
from ._reeds_shepp import (EMPTY_SEGMENT, LEFT, MAX_SEGMENTS, RIGHT, STRAIGHT, advance, path_length,
    relative_goal, sample_word, shortest_word)
from ..text import excerpt

__all__ = ["CarPath", "reeds_shepp_path", "dubins_path", "car_path", "reeds_shepp_length", "dubins_length",
           "KINDS"]

#: Path kinds: ``"reeds-shepp"`` (forward and reverse) and ``"dubins"`` (forward only).
KINDS = ("reeds-shepp", "dubins")
_LETTER = {LEFT: "L", STRAIGHT: "S", RIGHT: "R"}


@dataclass(frozen=True)
class CarPath:
    """A car's path: segments from a start pose.

    Attributes
    ----------
    start : (float, float, float)
        ``x``, ``y`` (m) and heading (rad) of the start.
    radius : float
        The turning radius of every arc, metres.
    kind : {"reeds-shepp", "dubins"}
    types : tuple of str
        ``"L"``, ``"S"`` or ``"R"`` per segment.
    lengths : tuple of float
        Signed driven length of each segment, metres (negative: in reverse).
    """

    start: tuple
    radius: float
    kind: str
    types: tuple
    lengths: tuple

    @property
    def length(self) -> float:
        """Metres driven, forward and reverse."""
        return float(sum(abs(v) for v in self.lengths))

    @property
    def word(self) -> str:
        """The path's word without its empty segments, e.g. ``"L+R-L-"``."""
        return "".join(f"{t}{'+' if v > 0 else '-'}" for t, v in zip(self.types, self.lengths)
                       if abs(v) >= EMPTY_SEGMENT * self.radius)

    @property
    def cusps(self) -> int:
        """Changes between forward and reverse."""
        signs = [v > 0 for v in self.lengths if abs(v) >= EMPTY_SEGMENT * self.radius]
        return sum(a != b for a, b in zip(signs, signs[1:]))

    def _arrays(self):
        codes = {v: k for k, v in _LETTER.items()}
        return (np.array([codes[t] for t in self.types], dtype=np.int64),
                np.array(self.lengths, dtype=np.float64))

    def sample(self, step: float) -> dict:
        """Samples every ``step`` metres of driven length.

        Each stretch driven in one direction is sampled at multiples of
        ``step`` from its start, and its end (a cusp, or the goal) is always a
        sample, so consecutive samples are ``step`` apart along the path
        except the last of each stretch, which is closer.

        Returns
        -------
        dict of ndarray
            ``x``, ``y``, ``heading`` (rad, the car's orientation, also when
            reversing), ``direction`` (+1 forward, -1 reverse: how the car
            moves to reach the sample; the start takes the first segment's),
            ``s`` (metres driven so far) and ``segment`` (index of the segment
            the sample lies on).
        """
        step = number(step, "step", low=0, low_open=True, unit=" of metres")
        types, lengths = self._arrays()
        out = sample_word(*(float(v) for v in self.start), self.radius, types, lengths, len(types), step)
        return {"x": out[:, 0], "y": out[:, 1], "heading": out[:, 2], "direction": out[:, 3], "s": out[:, 4],
                "segment": out[:, 5].astype(np.int64)}

    @property
    def end(self) -> tuple:
        """The pose the path ends at (its heading not wrapped)."""
        x, y, th = (float(v) for v in self.start)
        for t, v in zip(*self._arrays()):
            x, y, th = advance(x, y, th, int(t), float(v), self.radius)
        return (x, y, th)


def _pose(value, what):
    p = point(value, what)
    if len(p) < 3:
        raise ParameterError(f"{what} needs a heading: (x, y, heading in radians), got {excerpt(value)}")
    return p


def car_path(start, goal, radius: float, kind: str = "reeds-shepp", *, reverse_weight: float = 1.0,
             arc_weight: float = 1.0, cusp_cost: float = 0.0) -> CarPath:
    """The cheapest Reeds-Shepp or Dubins word from ``start`` to ``goal`` (poses ``(x, y, heading)``).

    With the default weights that is the shortest path.  Otherwise the cost
    of a word is its forward length, plus ``reverse_weight`` times its reverse
    length, arcs weighted again by ``arc_weight``, plus ``cusp_cost`` metres
    per change of direction: the cheapest of the 48 (or 6) words under those
    weights, which is not in general the cheapest of all paths.
    """
    s, g = _pose(start, "start"), _pose(goal, "goal")
    radius = number(radius, "radius", low=0, low_open=True, unit=" of metres")
    choice(kind, KINDS, "kind")
    rw = number(reverse_weight, "reverse_weight", low=1)
    aw = number(arc_weight, "arc_weight", low=1)
    cc = number(cusp_cost, "cusp_cost", low=0, unit=" of metres")
    x, y, phi = relative_goal(*s, *g, radius)
    types = np.zeros(MAX_SEGMENTS, dtype=np.int64)
    lens = np.zeros(MAX_SEGMENTS)
    _, _, n = shortest_word(x, y, phi, kind == "reeds-shepp", rw, aw, cc / radius, types, lens,
                               np.zeros((4, MAX_SEGMENTS)))
    if n == 0:  # every pose pair has a Dubins and a Reeds-Shepp path
        raise RuntimeError(f"no {kind} word found from {s} to {g}")
    return CarPath(s, radius, kind, tuple(_LETTER[int(t)] for t in types[:n]),
                   tuple(float(v) * radius for v in lens[:n]))


def reeds_shepp_path(start, goal, radius: float) -> CarPath:
    """The shortest path forward and reverse (Reeds and Shepp, 1990) from ``start`` to ``goal``."""
    return car_path(start, goal, radius, "reeds-shepp")


def dubins_path(start, goal, radius: float) -> CarPath:
    """The shortest forward-only path (Dubins, 1957) from ``start`` to ``goal``."""
    return car_path(start, goal, radius, "dubins")


def _length(start, goal, radius, reverse):
    s, g = _pose(start, "start"), _pose(goal, "goal")
    radius = number(radius, "radius", low=0, low_open=True, unit=" of metres")
    return float(path_length(*relative_goal(*s, *g, radius), reverse)) * radius


def reeds_shepp_length(start, goal, radius: float) -> float:
    """Length of the shortest Reeds-Shepp path (what OMPL's ``ReedsSheppStateSpace(radius).distance`` gives).

    >>> import math
    >>> round(reeds_shepp_length((0, 0, 0), (0, 0, math.pi), 1.0), 6) == round(math.pi, 6)
    True
    """
    return _length(start, goal, radius, True)


def dubins_length(start, goal, radius: float) -> float:
    """Length of the shortest Dubins path (what OMPL's ``DubinsStateSpace(radius).distance`` gives)."""
    return _length(start, goal, radius, False)
