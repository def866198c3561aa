# A narrow passage between two obstacles (paper 001, Fig. 5b): the repulsions of the two walls
# push the robot from side to side, and its heading swings back and forth.
name: narrow-passage
paper: "001 (Fig. 5b)"
size: [90, 50]
resolution: 1.0
robot_radius: 0.5
dilation: 0.5
obstacles:
  - rect: [35, 0, 20, 23]
  - rect: [35, 26, 20, 24]
start: [8, 12, 0.0]
goal: [82, 36]
planner:
  apf: {k_att: 1.0, k_rep: 300.0, rho0: 4.0, step: 0.5}
  iapf: {k_att: 1.0, k_rep: 300.0, rho0: 4.0, step: 0.5}
