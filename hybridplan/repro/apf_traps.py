"""Measures for the potential-field traps and their fixes, over perturbed instances.

Paper 000 (section 2.2, Figs. 2-4; section 3.1, eqs. 7-9) and paper 001
(section 2.2, Figs. 4-5) describe where the classic APF fails and how the
improved APF helps, each on one drawn scene.  The functions here turn those
pictures into tests that can fail:

* :func:`shifted_queries`: seeded start and goal shifts around a scene's own
  query (off a symmetry axis, along it, or both);
* :func:`balance_point`: whether a stalled robot jitters across a point where
  the resultant force vanishes (eq. 6: ``F_att + F_rep = 0``), measured on the
  force field itself rather than on the run's outcome label;
* :func:`driven_corners_deg`: the heading changes of the path a robot drives,
  the turn from its start heading and every turn in place included, so a
  steering limit (eq. 7) is checked on the motion and not on the heading the
  code clips;
* :func:`reversals_within`: heading reversals inside a band of x, for the
  narrow passage of paper 001, Fig. 5b;
* :func:`best_setting` and :func:`tuning_control`: a variant against a
  baseline given the same number of parameter settings, for the distance
  factor of eqs. 8-9 against a classic APF with its own ``rho0`` and ``k_rep``.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from ..checks import number, numbers, whole
from ..exceptions import ParameterError
from ..paths import moving_segments, sign_reversals, signed_turn_angles

__all__ = ["shifted_queries", "balance_point", "driven_corners_deg", "reversals_within", "best_setting",
           "tuning_control"]


def shifted_queries(scene, n: int, *, seed=0, start_shift=(0.0, 0.0), goal_shift=(0.0, 0.0),
                    dilation: float | None = None, attempts: int = 100) -> list[tuple]:
    """``n`` seeded copies of a scene's query with the start and goal moved by uniform random shifts.

    Each end moves by ``(u * dx, v * dy)`` with ``u, v`` uniform in
    ``[-1, 1]``; an end that lands in an obstacle of the planning grid, or off
    the map, is drawn again.  The start keeps the scene's heading.

    Parameters
    ----------
    scene : Scene
        Its ``start`` and ``goal`` are the centre of the shifts.
    n : int
        How many queries.
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed gives the same queries.
    start_shift, goal_shift : (float, float)
        Largest shift along x and along y, metres (0 keeps that coordinate).
    dilation : float, optional
        The planning grid's dilation (default the scene's).
    attempts : int
        Draws per query before giving up.

    Returns
    -------
    list of ((x, y, heading), (x, y))

    Raises
    ------
    ParameterError
        A negative shift, ``n < 1``, or no free place within ``attempts`` draws.

    Examples
    --------
    >>> from hybridplan import data_path, load_scene
    >>> from hybridplan.repro.apf_traps import shifted_queries
    >>> scene = load_scene(data_path("collinear.yaml"))
    >>> qs = shifted_queries(scene, 3, seed=1, start_shift=(0, 2))
    >>> [q[0][0] for q in qs], all(abs(q[0][1] - 25) <= 2 for q in qs), qs[0][1]
    ([8.0, 8.0, 8.0], True, (70.0, 25.0))
    """
    n = whole(n, "n", low=1)
    attempts = whole(attempts, "attempts", low=1)
    shifts = []
    for what, s in (("start_shift", start_shift), ("goal_shift", goal_shift)):
        dx, dy = numbers(s, 2, what)
        if dx < 0 or dy < 0:
            raise ParameterError(f"{what} must be two shifts >= 0 metres, got {s!r}")
        shifts.append((dx, dy))
    grid = scene.planning_grid(dilation)
    rng = np.random.default_rng(seed)
    heading = float(scene.start[2]) if len(scene.start) > 2 else 0.0

    def draw(centre, shift, what):
        for _ in range(attempts):
            p = (float(centre[0]) + shift[0] * rng.uniform(-1, 1), float(centre[1]) + shift[1] * rng.uniform(-1, 1))
            cell = grid.world_to_cell(p)
            if grid.in_bounds(cell) and not grid.occupancy[cell]:
                return p
        raise ParameterError(f"no free {what} within {shift} m of {tuple(centre[:2])} in {attempts} draws")

    out = []
    for _ in range(n):
        s = draw(scene.start, shifts[0], "start")
        g = draw(scene.goal, shifts[1], "goal")
        out.append(((s[0], s[1], heading), g))
    return out


def balance_point(grid, goal, points, *, k_att=1.0, k_rep=100.0, rho0=5.0, m_d=None) -> dict:
    """Does a robot that stopped sit across a zero of the resultant force (paper 000, eq. 6)?

    A fixed-step APF never lands on the balance point; it jitters about it.
    The test is therefore whether, over the given positions (the last steps of
    a run), the component of ``F = F_att + F_rep`` towards the goal takes both
    signs: then a point where that component vanishes lies among them.

    Parameters
    ----------
    grid : GridMap
        The obstacles the robot senses (its planning grid).
    goal : (x, y)
    points : array (N, 2)
        The positions, for example the last ``window`` positions of a run.
    k_att, k_rep, rho0, m_d
        The gains of the run (``m_d=None``: the classic repulsion).

    Returns
    -------
    dict
        ``bracketed`` (bool: the forward component changes sign),
        ``min_ratio`` (the smallest ``|F|`` over the attraction ``k_att * d``),
        ``sideways`` (the largest component of ``F`` across the line to the
        goal, over the attraction there).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.repro.apf_traps import balance_point
    >>> occ = np.zeros((20, 40), dtype=bool); occ[8:12, 20:24] = True
    >>> b = balance_point(GridMap(occ), (35.0, 10.0), [(15.0, 10.0), (19.5, 10.0)], k_rep=100.0, rho0=5.0)
    >>> b["bracketed"], b["sideways"] < 1e-9
    (True, True)
    """
    from ..planners.potential import force_field

    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] < 2 or not len(pts):
        raise ParameterError(f"points must be an (N, 2) array of positions, got shape {pts.shape}")
    pts = pts[:, :2]
    gx, gy = float(goal[0]), float(goal[1])
    f = force_field(grid, (gx, gy), pts, k_att=k_att, k_rep=k_rep, rho0=rho0, m_d=m_d)
    to_goal = np.array([gx, gy]) - pts
    d = np.hypot(to_goal[:, 0], to_goal[:, 1])
    if np.any(d == 0):
        raise ParameterError("a position is on the goal itself: there is nothing to balance")
    u = to_goal / d[:, None]
    forward = (f * u).sum(axis=1)
    across = np.abs(f[:, 0] * u[:, 1] - f[:, 1] * u[:, 0])
    att = k_att * d
    return {"bracketed": bool(forward.min() <= 0 <= forward.max()),
            "min_ratio": float((np.hypot(f[:, 0], f[:, 1]) / att).min()),
            "sideways": float((across / att).max())}


def driven_corners_deg(result, exempt_in_place: bool = False) -> np.ndarray:
    """The heading changes of the path an APF run drove, degrees, the first from its start heading.

    The positions are the run's steps (a point robot's last hop onto the goal
    is not driven and is left out).  Repeated positions (turns in place) are
    skipped, so a turn in place and the move after it count as one corner of
    their summed angle.  The first entry is the turn from the start heading
    (``result.arrays["heading"][0]``) to the first move; nothing is read from
    the clipped heading after that, so a steering limit (paper 000, eq. 7)
    that holds only on the heading the code stores does not hold here.
    With ``exempt_in_place`` the corners that contain a turn in place are
    left out: what remains are the corners of normal driving, the ones the
    paper's limit speaks of (it exempts turning on the spot).

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.world.grid import GridMap
    >>> from hybridplan.planners.potential import iapf
    >>> res = iapf(GridMap(np.zeros((20, 40), dtype=bool)), (5.0, 10.0, np.pi), (35.0, 10.0),
    ...            theta1=np.radians(30), m_d=None, virtual_target=False)
    >>> c = driven_corners_deg(res)
    >>> res.info["turns_in_place"] > 0, bool(c.max() > 30)     # it turned on the spot: more than 30 deg at once
    (True, True)
    >>> bool(driven_corners_deg(res, exempt_in_place=True).max() <= 30 + 1e-9)   # normal driving stays within
    True
    """
    steps = int(result.info.get("steps", len(result.points) - 1))
    pts = np.asarray(result.points, dtype=float)[: steps + 1, :2]
    heading = result.arrays.get("heading") if result.arrays else None
    seg, at = moving_segments(pts)
    if not len(seg):
        return np.zeros(0)
    inner = np.degrees(np.abs(signed_turn_angles(pts)))
    inner_driving = np.diff(at) == 1                  # no repeated position (a turn in place) between the moves
    if heading is None or not len(heading):
        return inner[inner_driving] if exempt_in_place else inner
    first = seg[0]
    a = math.atan2(first[1], first[0]) - float(heading[0])
    start = abs(math.degrees((a + math.pi) % (2 * math.pi) - math.pi))
    corners = np.concatenate([[start], inner])
    return corners[np.concatenate([[at[0] == 0], inner_driving])] if exempt_in_place else corners


def reversals_within(points, x_low: float, x_high: float, min_deg: float = 10.0) -> int:
    """Heading reversals (sign changes between turns above ``min_deg``) at vertices with ``x_low <= x <= x_high``.

    Each turn is measured between the full segments around a vertex, so
    weaving is counted where it happens (inside a passage) and not where the
    path merely bends.

    Examples
    --------
    >>> from hybridplan.repro.apf_traps import reversals_within
    >>> zig = [(0, 0), (1, 1), (2, 0), (3, 1), (4, 0), (5, 0), (6, 0)]
    >>> reversals_within(zig, 0, 10), reversals_within(zig, 2.5, 10)
    (3, 1)
    """
    x_low, x_high = number(x_low, "x_low"), number(x_high, "x_high")
    if x_high < x_low:
        raise ParameterError(f"x_high ({x_high:g}) must not be below x_low ({x_low:g})")
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    _, starts = moving_segments(pts)
    if len(starts) < 2:
        return 0
    turns = signed_turn_angles(pts)            # turn i is at the vertex where moving segment i + 1 starts
    x = pts[starts[1:], 0]
    inside = (x >= x_low) & (x <= x_high)
    return sign_reversals(turns[inside], min_deg)


def best_setting(reached: Mapping) -> tuple:
    """The parameter setting that reaches the most goals (the first in order on a tie).

    ``reached`` maps a setting to one boolean per goal.

    >>> best_setting({(5, 100): [True, False], (3, 100): [True, True]})
    (3, 100)
    """
    if not reached:
        raise ParameterError("no settings to choose from")
    counts = {k: int(np.count_nonzero(np.asarray(v, dtype=bool))) for k, v in reached.items()}
    return max(counts, key=lambda k: (counts[k], -list(counts).index(k)))


def tuning_control(variant: Mapping, baseline: Mapping) -> dict:
    """A variant against a baseline that had the same tuning budget, on the same goals.

    Both map parameter settings to one boolean per goal (the same goals, in
    the same order).  Each side is taken at its best setting
    (:func:`best_setting`); what remains of the variant's effect is the goals
    its best setting reaches and the best baseline does not.

    Returns
    -------
    dict
        ``variant_best``, ``baseline_best`` (the settings), ``variant_reached``,
        ``baseline_reached`` (counts at those settings), ``only_variant`` and
        ``only_baseline`` (goal indices), ``budget`` (settings per side).

    Raises
    ------
    ParameterError
        Unequal budgets, or goal lists of different lengths.

    Examples
    --------
    >>> from hybridplan.repro.apf_traps import tuning_control
    >>> c = tuning_control({"a": [1, 1, 0], "b": [0, 1, 1]}, {"x": [1, 0, 0], "y": [1, 1, 0]})
    >>> c["variant_best"], c["baseline_best"], c["only_variant"], c["only_baseline"]
    ('a', 'y', [], [])
    """
    if len(variant) != len(baseline):
        raise ParameterError(f"the baseline must get the variant's tuning budget: {len(baseline)} settings "
                             f"against {len(variant)}")
    arrays = [np.asarray(v, dtype=bool) for v in (*variant.values(), *baseline.values())]
    if len({a.shape for a in arrays}) != 1 or arrays[0].ndim != 1:
        raise ParameterError("every setting must give one boolean per goal, the same goals for both sides")
    vb, bb = best_setting(variant), best_setting(baseline)
    v, b = np.asarray(variant[vb], dtype=bool), np.asarray(baseline[bb], dtype=bool)
    return {"variant_best": vb, "baseline_best": bb, "variant_reached": int(v.sum()), "baseline_reached": int(b.sum()),
            "only_variant": np.flatnonzero(v & ~b).tolist(), "only_baseline": np.flatnonzero(b & ~v).tolist(),
            "budget": len(variant)}
