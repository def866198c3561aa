# The demo world of PythonRobotics' HybridAStar (PathPlanning/HybridAStar), rebuilt here from its
# description: 60 m x 60 m inside outer walls, a wall along x = 20 m from y = 0 to 40 m and one
# along x = 40 m from y = 20 m to 60 m (walls 0.2 m thick, one cell); the car goes from (10, 10)
# facing +y to (50, 50) facing -y.  Its car: wheelbase 3.0 m, steering up to 0.6 rad (R_min
# 3.0 / tan 0.6 = 4.39 m), a 4.3 m x 2.0 m body reaching 1.0 m behind the rear axle, and it may
# reverse.  The car planners check that body itself; robot_radius is its half width, and the grid
# planners' map is dilated by the disc about the rear axle that holds the body: hypot(3.3, 1.0) =
# 3.45 m.
name: pythonrobotics-60m
paper: "none (issue 16's speed reference: PythonRobotics' Hybrid A* demo)"
description: >
  Two staggered walls split a 60 m square room into an S-shaped corridor 20 m wide; the car starts
  in the lower left facing up and must arrive in the upper right facing down.
size: [300, 300]          # cells of 0.2 m
resolution: 0.2
border: wall
robot_radius: 1.0
dilation: 3.45
vehicle:
  model: ackermann
  wheelbase: 3.0
  max_steer_deg: 34.377468       # 0.6 rad
  reverse: true
  length: 4.3
  width: 2.0
  rear_overhang: 1.0
obstacles:
  - rect: [19.9, 0, 0.2, 40]
  - rect: [39.9, 20, 0.2, 40]
start: [10, 10, 1.5707963267948966]
goal: [50, 50, -1.5707963267948966]
