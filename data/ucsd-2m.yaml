# Paper 003 (UCSD CSE276A HW4), Fig. 1: a 2.0 m x 2.0 m world with a
# 0.3 m x 0.3 m obstacle at its centre.  The paper dilates by the robot radius
# of 0.3 m; its grid resolution is not stated (5 cm is chosen here).
name: ucsd-2m
paper: "003 (Fig. 1, Fig. 3, Table 1)"
size: [40, 40]
resolution: 0.05
robot_radius: 0.3
obstacles:
  - rect: [0.85, 0.85, 0.3, 0.3]
start: [1.5, 0.5, 1.5707963267948966]
goal: [0.55, 1.55, 3.141592653589793]
