# Paper 000, Fig. 12: "a complex scene" with a U-trap on the way.  Rectangles and circles as in
# Fig. 1, with a U-shaped obstacle open towards the start in the middle of the map.
name: complex-u
paper: "000 (Fig. 12, Table 1)"
size: [100, 50]
resolution: 1.0
robot_radius: 1.0
dilation: 1.5
vehicle:                 # paper 000's robot is an Ackermann car, but the paper gives no dimensions: the
  model: ackermann       # car chosen here is a small patrol platform, wheelbase 1.2 m, steering up to 30 deg,
  wheelbase: 1.2         # so R_min = 1.2 / tan(30 deg) = 2.078 m (README, "Paper 000's car"); the footprint
  max_steer_deg: 30      # stays the disc of robot_radius; it does not back up
obstacles:
  - rect: [54, 14, 3, 22]      # the U's back wall
  - rect: [40, 33, 17, 3]      # upper arm
  - rect: [40, 14, 17, 3]      # lower arm
  - circle: [20, 40, 5]
  - circle: [22, 9, 4]
  - rect: [70, 0, 5, 15]
  - rect: [70, 36, 5, 14]
  - circle: [85, 25, 4]
start: [5, 25, 0.0]
goal: [95, 25]
