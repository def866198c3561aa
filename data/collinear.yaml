# Robot, obstacle and goal on one straight line: the classic APF's local minimum
# (paper 000, Fig. 2; paper 001, Fig. 5a).  The line y = 25 is a symmetry axis of the
# rasterised disc, so the sideways pulls cancel and the resultant lies on the line.
name: collinear
paper: "000 (Fig. 2), 001 (Fig. 5a)"
size: [80, 50]
resolution: 1.0
robot_radius: 0.5
dilation: 0.5
obstacles:
  - circle: [40, 25, 6]
start: [8, 25, 0.0]
goal: [70, 25]
