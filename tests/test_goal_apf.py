"""Paper 001's APF (eqs. 3-10): forces worked out by hand, the factor that vanishes at the goal, the fusion on it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridplan import Problem, data_path, load_scene, plan
from hybridplan.exceptions import ParameterError
from hybridplan.planners import PLANNERS
from hybridplan.planners.hybrids import astar_apf
from hybridplan.planners.potential import apf, apf_goal, force_field
from hybridplan.world.grid import GridMap

M, K, RHO0 = 15.0, 50.0, 2.5     # paper 001, Table 1


def one_square():
    """A 10 m x 10 m map, 1 m cells, one obstacle: the square [5, 6] x [5, 6]."""
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True
    return GridMap(occ)


def by_hand(robot, goal, nearest, eta):
    """Eq. 4's attraction plus -grad of eq. 7's potential for one obstacle point, written out term by term."""
    (px, py), (gx, gy), (qx, qy) = robot, goal, nearest
    rho = math.hypot(px - qx, py - qy)
    rho_g = math.hypot(gx - px, gy - py)
    e_away = ((px - qx) / rho, (py - qy) / rho)
    e_goal = ((gx - px) / rho_g, (gy - py) / rho_g)
    inv = 1 / rho - 1 / RHO0
    away = K * inv * rho_g ** eta / rho ** 2                  # eq. 10, second term
    pull = eta / 2 * K * inv ** 2 * rho_g ** (eta - 1)        # eq. 10, first term
    return np.array([M * (gx - px) + away * e_away[0] + pull * e_goal[0],
                     M * (gy - py) + away * e_away[1] + pull * e_goal[1]])


@pytest.mark.parametrize("robot, goal, nearest", [
    ((7.0, 5.5), (7.0, 8.5), (6.0, 5.5)),      # east of the square's face, goal to the north
    ((6.5, 6.5), (9.5, 6.5), (6.0, 6.0)),      # off its corner, goal to the east
    ((4.2, 4.0), (1.0, 9.0), (5.0, 5.0)),      # off the opposite corner
])
@pytest.mark.parametrize("eta", [2.0, 0.5])
@pytest.mark.parametrize("repulsion", ["nearest", "boundary"])
def test_the_force_is_eq_4_plus_eq_10_worked_out_by_hand(robot, goal, nearest, eta, repulsion):
    f = force_field(one_square(), goal, [robot], k_att=M, k_rep=K, rho0=RHO0, repulsion=repulsion,
                    law="paper001", eta=eta)[0]
    assert f == pytest.approx(by_hand(robot, goal, nearest, eta), rel=1e-9)


def test_the_first_point_by_hand_in_numbers():
    # rho = 1, rho_g = 3, 1/rho - 1/rho0 = 0.6: away 50 * 0.6 * 9 = 270, pull 50 * 0.36 * 3 = 54, attraction 45
    f = force_field(one_square(), (7.0, 8.5), [(7.0, 5.5)], k_att=M, k_rep=K, rho0=RHO0, law="paper001")[0]
    assert f.tolist() == pytest.approx([270.0, 99.0])


def test_the_force_is_minus_the_gradient_of_eq_7s_potential():
    goal = np.array([8.5, 2.0])

    def potential(p):
        q = np.clip(p, 5.0, 6.0)                         # nearest point of the square
        rho, rho_g = np.hypot(*(p - q)), np.hypot(*(goal - p))
        rep = 0.5 * K * (1 / rho - 1 / RHO0) ** 2 * rho_g ** 2 if rho < RHO0 else 0.0
        return 0.5 * M * rho_g ** 2 + rep

    for p in ([7.1, 5.3], [6.4, 7.2], [4.1, 5.8]):
        p = np.array(p)
        h = 1e-6
        grad = np.array([(potential(p + d) - potential(p - d)) / (2 * h) for d in (np.array([h, 0]), np.array([0, h]))])
        f = force_field(one_square(), goal, [p], k_att=M, k_rep=K, rho0=RHO0, repulsion="nearest", law="paper001")[0]
        assert f == pytest.approx(-grad, rel=1e-5)


def test_the_repulsion_vanishes_at_the_goal_and_paper_000s_does_not():
    g = one_square()
    goal = (7.0, 5.5)                                    # 1 m east of the square, well inside rho0

    def repulsion(point, law):
        f = force_field(g, goal, [point], k_att=M, k_rep=K, rho0=RHO0, law=law)[0]
        return f - M * (np.asarray(goal) - np.asarray(point))

    assert np.allclose(repulsion(goal, "paper001"), 0.0, atol=1e-12)
    assert repulsion(goal, "paper000") == pytest.approx([0.5 * K * 0.6 ** 2, 0.0])   # 9 away from the square
    # d metres east of the goal (rho = 1 + d, rho_g = d): away K inv d^2 / rho^2, towards the goal K inv^2 d
    for d in (0.4, 0.2, 0.1, 0.01):
        inv = 1 / (1 + d) - 1 / RHO0
        assert repulsion((7.0 + d, 5.5), "paper001") == pytest.approx([K * inv * d ** 2 / (1 + d) ** 2 - K * inv ** 2 * d,
                                                                       0.0], abs=1e-9)
    near = [np.hypot(*repulsion((7.0 + d, 5.5), "paper001")) for d in (0.4, 0.2, 0.1, 0.01)]
    assert near[1] > near[2] > near[3] > 0 and near[3] < 0.2      # linear in d near the goal


def wall_map():
    occ = np.zeros((20, 40), dtype=bool)
    occ[:, 30:] = True                                   # a wall whose face is x = 30
    return GridMap(occ)


@pytest.mark.parametrize("gap", [0.3, 0.5, 1.0])
def test_a_goal_beside_a_wall_is_reached_where_the_classic_apf_stalls(gap):
    g = wall_map()
    start, goal = (5.0, 10.0), (30.0 - gap, 10.5)
    classic = apf(g, start, goal, k_att=M, k_rep=K, rho0=RHO0, step=0.2)
    assert classic.outcome == "stalled" and classic.info["goal_distance"] > 0.2
    ours = apf_goal(g, start, goal)
    assert ours.outcome == "reached" and ours.info["force_law"] == "paper001"
    assert np.allclose(ours.points[-1], goal)
    assert ours.points[:, 0].max() < 30.0                # never into the wall


def test_far_from_obstacles_it_is_pure_attraction_and_moves_straight_to_the_goal():
    g = GridMap(np.zeros((20, 40), dtype=bool))
    res = apf_goal(g, (2.0, 10.0), (35.0, 12.0))
    assert res.outcome == "reached"
    assert res.length == pytest.approx(math.hypot(33.0, 2.0), abs=0.2)


def test_registered_with_the_papers_names_and_checked_parameters():
    spec = PLANNERS["apf-goal"]
    assert spec.param_names[:5] == ["m", "k", "rho0", "eta", "step"]
    assert spec.defaults()["m"] == 15.0 and spec.defaults()["k"] == 50.0 and spec.defaults()["eta"] == 2.0
    s = load_scene(data_path("goal-near-obstacle.yaml"))
    res = plan(s, "apf-goal", eta=0.5)
    assert res.metrics.effort_unit == "steps" and res.info["eta"] == 0.5
    with pytest.raises(ParameterError, match="eta"):
        plan(s, "apf-goal", eta=0)
    with pytest.raises(ParameterError, match="force_law"):
        plan(s, "astar-apf", force_law="paper002")


def test_the_fusion_runs_on_either_law_and_says_which():
    s = load_scene(data_path("u-trap.yaml")).with_border("wall")
    runs = {law: plan(s, "astar-apf", force_law=law) for law in ("paper000", "paper001")}
    for law, r in runs.items():
        assert r.reached and r.info["force_law"] == law and set(r.info["legs"]) == {"reached"}
    # the two laws drive different paths between the same inflection points
    assert runs["paper000"].info["waypoints"] == runs["paper001"].info["waypoints"]
    assert abs(runs["paper000"].length - runs["paper001"].length) > 0.1
    assert not plan(s, "apf-goal").reached                 # alone, paper 001's law is still trapped by the U


def test_the_virtual_point_gain_drives_the_legs_to_the_inflection_points_only():
    s = load_scene(data_path("u-trap.yaml")).with_border("wall")
    g, c = s.planning_grid(), s.grid
    base = astar_apf(g, s.start_xy, s.goal_xy, collision_grid=c, force_law="paper001", eta=0.5)
    weak = astar_apf(g, s.start_xy, s.goal_xy, collision_grid=c, force_law="paper001", eta=0.5, k_virtual=0.5)
    assert weak.info["k_virtual"] == 0.5 and "k_virtual" not in base.info
    assert base.info["steps"] != weak.info["steps"]


def test_it_never_steps_into_a_real_obstacle():
    s = load_scene(data_path("patrol-100x50.yaml"))
    rng = np.random.default_rng(5)
    free = np.argwhere(~s.planning_grid().occupancy)
    for _ in range(6):
        a, b = (s.grid.cell_to_world(free[rng.integers(len(free))]) for _ in range(2))
        res = plan(Problem.from_scene(s, start=tuple(a), goal=tuple(b)), "apf-goal")
        assert res.outcome in ("reached", "stalled", "oscillating", "max_steps")
        assert not s.grid.blocked(res.points).any()
