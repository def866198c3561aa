# Paper 003 (UCSD CSE276A HW4), section 1 and Fig. 1: a 2.0 m x 2.0 m world with a
# 0.3 m x 0.3 m obstacle at its centre, start (1.5, 0.5, pi/2), goal (0.55, 1.55, pi).
# Checked against the text: the extent, the obstacle [0.85, 1.15] x [0.85, 1.15], both poses
# and the robot radius of 0.3 m (section 2.1) are the paper's.  The AprilTags of Fig. 1 serve
# localisation only and are left out.  The grid resolution is not stated: 5 cm is chosen here,
# which holds the obstacle exactly (6 x 6 cells); start and goal fall on cell corners and plan
# from the cells above and to the right of them.  hybridplan.studies.world_2m rebuilds this
# scene at any resolution.
name: ucsd-2m
paper: "003 (Fig. 1, Fig. 3, Table 1)"
size: [40, 40]
resolution: 0.05
robot_radius: 0.3
obstacles:
  - rect: [0.85, 0.85, 0.3, 0.3]
start: [1.5, 0.5, 1.5707963267948966]
goal: [0.55, 1.55, 3.141592653589793]
