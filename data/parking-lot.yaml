# A parking lot (issue 28): two rows of perpendicular bays 3 m apart across a 7 m aisle, every bay taken but one.
# The car (4.0 m x 1.8 m, its rear axle 0.8 m from its back, wheelbase 2.5 m, steering up to 35 degrees, so a
# turning radius of 3.57 m; it may reverse) enters the aisle from the west and backs into the free bay of the
# lower row: the gap between its neighbours is 3.0 m, 1.2 m wider than the car.  robot_radius is the car's half
# width (the grid planners' disc); the car planners check the body itself.
name: parking-lot
paper: "none (issue 28: the car drives what it plans)"
description: >
  Back into a bay 1.2 m wider than the car between two parked cars, from the aisle of a 30 m x 20 m lot.
size: [300, 200]          # cells of 0.1 m
resolution: 0.1
border: wall
robot_radius: 0.9
vehicle: {model: ackermann, wheelbase: 2.5, max_steer_deg: 35, reverse: true, length: 4.0, width: 1.8,
          rear_overhang: 0.8}
obstacles:                # parked cars, 1.8 m x 4.4 m
  - rect: [4.2, 0.3, 1.8, 4.4]
  - rect: [7.2, 0.3, 1.8, 4.4]
  - rect: [10.2, 0.3, 1.8, 4.4]
  - rect: [15.0, 0.3, 1.8, 4.4]
  - rect: [18.0, 0.3, 1.8, 4.4]
  - rect: [21.0, 0.3, 1.8, 4.4]
  - rect: [24.0, 0.3, 1.8, 4.4]
  - rect: [4.2, 12.3, 1.8, 4.4]
  - rect: [7.2, 12.3, 1.8, 4.4]
  - rect: [10.2, 12.3, 1.8, 4.4]
  - rect: [13.2, 12.3, 1.8, 4.4]
  - rect: [16.2, 12.3, 1.8, 4.4]
  - rect: [19.2, 12.3, 1.8, 4.4]
  - rect: [22.2, 12.3, 1.8, 4.4]
start: [3.0, 8.5, 0.0]
goal: [13.5, 1.4, 1.5707963267948966]      # backed in: facing the aisle, the rear 0.6 m from the lot's edge
