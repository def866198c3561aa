"""The fusion studies' paired test and instance samplers (hybridplan.repro.fusion_study)."""

from __future__ import annotations

import pytest

from hybridplan import data_path, load_scene
from hybridplan.repro import fusion_study as fs


def test_mcnemar_counts_only_the_discordant_instances():
    t = fs.mcnemar([True] * 8 + [True, False], [False] * 8 + [True, False])
    assert (t["n"], t["only_a"], t["only_b"]) == (10, 8, 0)
    assert t["p"] == pytest.approx(2 * 0.5 ** 8)            # exact two-sided binomial, 8 of 8 discordant one way
    assert fs.mcnemar([True, False], [True, False])["p"] == 1.0
    assert fs.mcnemar([True, False, True], [False, True, False])["p"] == pytest.approx(1.0)


def test_mcnemar_refuses_runs_on_different_instances():
    with pytest.raises(ValueError, match="same instances"):
        fs.mcnemar([True, False], [True])


def test_trap_queries_are_seeded_off_axis_and_free():
    s = load_scene(data_path("u-trap.yaml")).with_border("wall")
    a, b = fs.trap_queries(s, 5, [3, 1]), fs.trap_queries(s, 5, [3, 1])
    assert a == b and a != fs.trap_queries(s, 5, [4, 1])
    assert all(abs(st[1] - 25) >= 0.5 and st[0] < 28 and g[0] > 62 for st, g in a)


def test_phase_instances_shift_every_disc_and_keep_the_scene_first():
    s = load_scene(data_path("dynamic-12m.yaml"))
    inst = fs.phase_instances(s, 3, 9)
    assert inst[0] is s and len(inst) == 4
    assert all(m.phase != m0.phase for m, m0 in zip(inst[1].moving, s.moving))


def test_the_apf_alone_follows_the_fusions_law():
    assert fs.alone_planner({**fs.TABLE1, "force_law": "paper001", "eta": 0.5}) == (
        "apf-goal", {"m": 15.0, "k": 50.0, "eta": 0.5, "max_steps": 5000, "rho0": 2.5, "step": 0.2})
    assert fs.alone_planner(dict(fs.TABLE1))[0] == "apf"
