# Paper 000, Fig. 1: "a 100x50 grid map by lidar SLAM mapping ... The obstacles
# consist of rectangle and circle".  The figure is lost; this layout is fixed
# here once and reused by every notebook that needs paper 000's map.
name: patrol-100x50
paper: "000 (Fig. 1, Figs. 7-16, Table 1)"
description: >
  Rectangles and circles on a 100 m x 50 m floor at 1 m per cell, with gaps
  narrow enough that the dilation layer changes which ones a robot can pass.
size: [100, 50]
resolution: 1.0
robot_radius: 1.5
dilation: 2.0            # "a little bit larger" than the robot's radius
vehicle:                 # paper 000's robot is an Ackermann car, but the paper gives no dimensions: the
  model: ackermann       # car chosen here is a small patrol platform, wheelbase 1.2 m, steering up to 30 deg,
  wheelbase: 1.2         # so R_min = 1.2 / tan(30 deg) = 2.078 m (README, "Paper 000's car"); the footprint
  max_steer_deg: 30      # stays the disc of robot_radius; it does not back up
obstacles:
  - rect: [12, 6, 6, 16]
  - rect: [12, 30, 6, 14]
  - circle: [30, 38, 5]
  - circle: [31, 13, 6]
  - rect: [43, 19, 8, 19]
  - rect: [43, 0, 4, 11]
  - circle: [61, 10, 5]
  - rect: [58, 28, 12, 6]
  - circle: [78, 38, 6]
  - rect: [75, 6, 6, 17]
  - circle: [89, 27, 3]
start: [3, 5, 0.0]
goal: [96, 45]
