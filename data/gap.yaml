# A wall with a 4 m gap (paper 000, Fig. 3, second half): a point robot passes it, but with
# the robot's 2.5 m radius taken into account (the dilated map) the gap is closed.
name: gap
paper: "000 (Fig. 3)"
size: [90, 50]
resolution: 1.0
robot_radius: 2.5
obstacles:
  - rect: [40, 0, 2, 23]
  - rect: [40, 27, 2, 23]
start: [10, 25, 0.0]
goal: [80, 25]
