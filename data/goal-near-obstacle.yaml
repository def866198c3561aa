# The goal just in front of an obstacle (paper 001, Fig. 4a; paper 000, eqs. 8-9): near the
# goal the obstacle's repulsion outweighs the attraction, which vanishes at the goal itself.
name: goal-near-obstacle
paper: "001 (Fig. 4a), 000 (eqs. 8-9)"
size: [80, 50]
resolution: 1.0
robot_radius: 0.5
dilation: 0.5
obstacles:
  - rect: [64, 15, 3, 20]
start: [8, 25, 0.0]
goal: [59.5, 25]
planner:
  apf: {k_att: 1.0, k_rep: 400.0, rho0: 8.0, step: 0.5}
  iapf: {k_att: 1.0, k_rep: 400.0, rho0: 8.0, step: 0.5}
