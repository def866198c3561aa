"""Paper 001's fusion over perturbed instances: the runs and the evidence of T001-F7, F9 and F10.

Each study takes its instances from one seed, runs the planners under one
setting (the force law, its power ``eta``, the gains), and turns the runs into
the evidence the target's criterion (:mod:`hybridplan.repro.criteria.fusion`,
:mod:`~hybridplan.repro.criteria.hybrid`) takes.  Running a study again under
another setting on the *same* instances gives an alternative's evidence (the
sensitivity of a verdict), and :func:`mcnemar` compares two settings paired on
those instances.

* T001-F7: :func:`trap_queries` (starts in front of the U-trap, goals behind it,
  off its symmetry axis) and :func:`trap_study`;
* T001-F9: :func:`phase_instances` (the moving discs' clocks shifted) and
  :func:`dynamic_study`, whose pass is a conjunction per run (reached, the body
  never on a disc, near the global path), and whose smoothness is judged
  against the global A* path's turning per metre;
* T001-F10: :func:`comparison_study` (A*, the APF alone and A*_APF on every
  scene's own and perturbed queries).

Examples
--------
>>> from hybridplan.repro.fusion_study import mcnemar
>>> t = mcnemar([True] * 9 + [False], [False] * 8 + [True, False])
>>> t["only_a"], t["only_b"], round(t["p"], 4)
(8, 0, 0.0078)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..analysis.statistics import success_rate
from ..paths import point_to_polyline_distance, turn_angles
from ..planners.problem import Problem
from ..planners.registry import plan
from ..world.random_scenes import random_queries
from ..world.shapes import moving_gaps

__all__ = ["TABLE1", "mcnemar", "mcnemar_text", "alone_planner", "trap_queries", "trap_study", "phase_instances",
           "dynamic_study", "comparison_study", "turning"]

#: Paper 001's Table 1 in the fusion's names (m, k, influence distance, step; sigma is the fusion's default).
TABLE1 = {"k_att": 15.0, "k_rep": 50.0, "rho0": 2.5, "step": 0.2}


def mcnemar(a, b) -> dict:
    """McNemar's exact test of two settings run on the same instances (``a``, ``b``: passes per instance).

    Only the discordant instances carry information: ``only_a`` pass under
    ``a`` alone, ``only_b`` under ``b`` alone; ``p`` is the two-sided exact
    binomial test of ``only_a`` against half of them (1 when there are none).
    """
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    if a.shape != b.shape:
        raise ValueError(f"paired runs need the same instances: {a.shape} against {b.shape}")
    only_a, only_b = int((a & ~b).sum()), int((b & ~a).sum())
    if only_a + only_b == 0:
        p = 1.0
    else:
        from scipy.stats import binomtest

        p = float(binomtest(only_a, only_a + only_b, 0.5).pvalue)
    return {"n": int(a.size), "only_a": only_a, "only_b": only_b, "p": p}


def mcnemar_text(a, b, label_a: str, label_b: str) -> str:
    """:func:`mcnemar` as one line: the discordant counts and the exact p-value."""
    t = mcnemar(a, b)
    return (f"{label_a} alone {t['only_a']}, {label_b} alone {t['only_b']} of {t['n']} paired instances "
            f"(McNemar exact p = {t['p']:.2g})")


def alone_planner(fusion: dict) -> tuple[str, dict]:
    """The APF the fusion's legs use, run alone with the same force parameters: (planner name, its parameters)."""
    law = fusion.get("force_law", "paper000")
    shared = {k: fusion[k] for k in ("rho0", "step") if k in fusion}
    if law == "paper001":
        return "apf-goal", {"m": fusion["k_att"], "k": fusion["k_rep"], "eta": fusion.get("eta", 2.0),
                            "max_steps": 5000, **shared}
    return "apf", {"k_att": fusion["k_att"], "k_rep": fusion["k_rep"], "max_steps": 5000, **shared}


def turning(res) -> tuple[float, float, int]:
    """A path's largest turn at one vertex (deg), its total turning per metre (deg/m) and heading reversals."""
    t = np.degrees(turn_angles(res.points))
    return float(t.max()) if len(t) else 0.0, float(t.sum() / res.length), int(res.metrics.heading_reversals)


# -- T001-F7: the U-trap ---------------------------------------------------------------------------------------

def trap_queries(scene, n: int, seed) -> list[tuple]:
    """``n`` seeded queries of the U-trap: a start in front of the opening, off the axis, and a goal behind the U.

    Starts x in 5-28 m, y in 17-33 m, at least 0.5 m off the axis y = 25; goals x in 62-95 m, y in 8-42 m; both
    free on the dilated grid.
    """
    rng = np.random.default_rng(seed)
    grid = scene.planning_grid()
    out = []
    while len(out) < n:
        a = (float(rng.uniform(5, 28)), float(rng.uniform(17, 33)), 0.0)
        b = (float(rng.uniform(62, 95)), float(rng.uniform(8, 42)))
        if abs(a[1] - 25) < 0.5 or grid.blocked([a[:2], b]).any():
            continue
        out.append((a, b))
    return out


def trap_study(scene, queries, fusion: dict) -> dict:
    """T001-F7's runs under one fusion setting: the APF alone and the fusion on the own query and ``queries``.

    Returns ``evidence`` (the criterion's arguments), ``runs`` (one dict per
    perturbed query: outcomes, the failed leg, length ratio, clearance,
    largest turn) and ``own`` (the own query's two results).
    """
    name, alone_p = alone_planner(fusion)
    own_alone, own_fusion = plan(scene, name, **alone_p), plan(scene, "astar-apf", **fusion)
    runs = []
    for a, b in queries:
        pb = Problem.from_scene(scene, start=a, goal=b)
        al, fu = plan(pb, name, **alone_p), plan(pb, "astar-apf", **fusion)
        runs.append({"alone": al.outcome, "fusion": fu.outcome,
                     "failed leg": next((i for i, o in enumerate(fu.info["legs"]) if o != "reached"), None),
                     "length ratio": fu.length / fu.info["global_length"] if fu.reached else float("nan"),
                     "min clearance (m)": fu.metrics.min_clearance, "largest turn (deg)": fu.metrics.max_turn_deg})
    trapped = [r["fusion"] == "reached" for r in runs if r["alone"] != "reached"]
    evidence = {"own_alone": own_alone.outcome, "own_fusion": own_fusion.outcome,
                "trapped_reached": success_rate(np.asarray(trapped, dtype=bool))}
    return {"evidence": evidence, "runs": runs, "own": (own_alone, own_fusion)}


# -- T001-F9: moving discs ------------------------------------------------------------------------------------

def _period(m) -> float:
    (xa, ya), (xb, yb) = m.track
    return 2 * float(np.hypot(xb - xa, yb - ya)) / m.speed


def phase_instances(scene, n: int, seed) -> list:
    """The scene itself and ``n`` copies whose discs' clocks are shifted by seeded uniform shares of their periods."""
    rng = np.random.default_rng(seed)
    out = [scene]
    for _ in range(n):
        out.append(replace(scene, moving=[m.shifted(float(rng.uniform(0, _period(m)))) for m in scene.moving]))
    return out


def _dynamic_run(scene, fusion: dict, near_m: float) -> dict:
    seen = plan(scene, "astar-apf", **fusion)
    blind = plan(replace(scene, moving=[]), "astar-apf", **fusion)
    k = len(blind.arrays["time"])
    gaps = moving_gaps(blind.points[:k], blind.arrays["time"], scene.moving, scene.robot_radius).min(axis=1)
    glob = np.array(seen.info["global_path"])
    far = float(point_to_polyline_distance(seen.points, glob).max())
    mt, tpm, rev = turning(seen) if seen.reached else (float("nan"),) * 3
    gt = np.degrees(turn_angles(glob))
    g_tpm = float(gt.sum() / seen.info["global_length"])
    reached = seen.reached
    clear = reached and seen.info["min_moving_clearance"] > 0
    return {"outcome": seen.outcome, "body gap (m)": seen.info["min_moving_clearance"],
            "largest distance from the global path (m)": far, "blind body gap (m)": float(gaps.min()),
            "length ratio": seen.length / seen.info["global_length"], "largest turn (deg)": mt,
            "turning (deg/m)": tpm, "heading reversals": rev, "global turning (deg/m)": g_tpm,
            "avoided": bool(clear), "near": bool(reached and far <= near_m),
            "passes": bool(clear and far <= near_m), "smooth": bool(reached and tpm <= g_tpm),
            "result": seen, "blind": blind}


def dynamic_study(instances, fusion: dict, near_m: float = 1.0) -> dict:
    """T001-F9's runs under one fusion setting; a pass is a conjunction per run, counted over all runs.

    A run *passes* when it reaches the goal, the body never overlaps a disc
    and no point is more than ``near_m`` from the global A* path; it is
    *smooth* when it reached with a turning per metre (the mean curvature, in
    degrees per metre) no larger than the global A* path's, the polygonal
    path paper 001 says the fusion avoids.  The control: the same robot blind
    to the discs overlaps one.
    """
    runs = [_dynamic_run(s, fusion, near_m) for s in instances]
    col = lambda k: np.array([r[k] for r in runs], dtype=bool)  # noqa: E731
    evidence = {"passes": success_rate(col("passes")), "smooth": success_rate(col("smooth")),
                "blind_overlapped": success_rate(np.array([r["blind body gap (m)"] < 0 for r in runs]))}
    return {"evidence": evidence, "runs": runs, "avoided": success_rate(col("avoided")),
            "near": success_rate(col("near"))}


# -- T001-F10: A*, APF and A*_APF side by side ----------------------------------------------------------------

def comparison_study(scenes: dict, n_queries: int, seed, fusion: dict) -> dict:
    """T001-F10's runs: every scene's own query and ``n_queries`` seeded random ones, three planners each.

    ``scenes``: name -> scene (moving discs dropped: they are T001-F9's);
    ``fusion``: the fusion's settings, overridden per scene by the scene's
    ``planner: astar-apf`` entry; the APF alone runs with the same force
    parameters (:func:`alone_planner`).  One row per query: each planner's
    outcome, sharp turns (> 30 deg), length, clearance.  ``evidence`` counts
    queries: (1) of those where the APF alone fails, the share A*_APF
    reaches; (2) of those where A* and A*_APF both reach, the share where
    A*_APF turns sharply fewer times than A*.
    """
    rows = []
    for k, (name, s) in enumerate(scenes.items()):
        s = replace(s, moving=[])
        fus = {**fusion, **s.suggested_params("astar-apf")}
        alone, alone_p = alone_planner(fus)
        qs = [(s.start, s.goal)]
        qs += random_queries(s, n_queries, seed=[int(seed), k])
        for i, (a, b) in enumerate(qs):
            pb = Problem.from_scene(s, start=a, goal=b)
            res = {"A*": plan(pb, "astar"), "APF": plan(pb, alone, **alone_p), "A*_APF": plan(pb, "astar-apf", **fus)}
            row = {"scene": name, "query": i, "results": res}
            for p, r in res.items():
                row.update({f"{p} reached": r.reached, f"{p} outcome": r.outcome, f"{p} sharp turns": r.metrics.sharp_turns,
                            f"{p} length": r.length, f"{p} clearance": r.metrics.min_clearance})
            rows.append(row)
    apf_failed = [r["A*_APF reached"] for r in rows if not r["APF reached"]]
    both = [r for r in rows if r["A*_APF reached"] and r["A* reached"]]
    fewer = [r["A*_APF sharp turns"] < r["A* sharp turns"] for r in both]
    evidence = {"rescued": success_rate(np.asarray(apf_failed, dtype=bool)),
                "fewer_turns": success_rate(np.asarray(fewer, dtype=bool))}
    return {"evidence": evidence, "rows": rows}
