# A yard (issue 28): 30 m x 20 m inside walls, with stacks of pallets, a post, a container and a skip.  The
# vehicle is a small car (wheelbase 1.0 m, steering up to 30 degrees: a turning radius of 1.73 m) whose body is
# the disc of robot_radius 0.4 m; it may reverse.  The issue's eight queries (forward only and reversing) are in
# notebooks/drivability.ipynb.
name: yard-30x20
paper: "none (issue 28: the car drives what it plans)"
description: >
  A walled 30 m x 20 m yard with pallets, a post, a container and a skip; a small car goes from the gate to the
  far corner.
size: [300, 200]          # cells of 0.1 m
resolution: 0.1
border: wall
robot_radius: 0.4
vehicle: {model: ackermann, wheelbase: 1.0, max_steer_deg: 30, reverse: true}
obstacles:
  - rect: [5, 4, 2, 6]                       # pallets
  - rect: [12, 0, 1.5, 8]                    # a wall from the south
  - rect: [12, 12, 1.5, 8]                   # and one from the north: a 4 m gap between them
  - circle: [20, 10, 1.5]                    # the post
  - rect: [24, 4, 3, 2]                      # the container
  - rect: [24, 14, 3, 2]
  - polygon: [[7, 14], [10, 13], [9, 17]]    # the skip
start: [2, 2, 0.0]
goal: [28, 18, 3.14159]
