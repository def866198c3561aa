# A U-shaped obstacle open towards the start, the goal behind it: the trap of
# paper 000 (Figs. 3, 12) and paper 001 (Fig. 4b).
name: u-trap
paper: "000 (Figs. 3, 12), 001 (Fig. 4b)"
size: [100, 50]
resolution: 1.0
robot_radius: 1.0
dilation: 1.5
obstacles:
  - rect: [50, 12, 3, 26]     # back wall
  - rect: [34, 35, 19, 3]     # upper arm
  - rect: [34, 12, 19, 3]     # lower arm
start: [10, 25, 0.0]
goal: [85, 25]
