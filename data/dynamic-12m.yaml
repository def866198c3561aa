# Paper 001, Figs. 7b and 9, Table 3: A*_APF among 7 moving and 17 static obstacles, goal (10, 10).
# The figure is lost: the static squares are a fixed seeded layout, the discs move on given tracks.
# The room's edge is a wall (border: wall).  Five tracks of the first version ran their discs through
# a square; they were moved to the nearest tracks that keep clear, and the seventh disc, which went
# straight on (and would have left the room through its wall), now shuttles on a diagonal.
# Planner parameters follow Table 3 (repulsion 0.75, gravity 1.5, influence 2, step 0.1); sigma, the
# relative-velocity gain, is Table 1's kind of term with a value chosen here (1.5).
name: dynamic-12m
paper: 001 (Figs. 7b, 9, Table 3)
description: 17 static squares and 7 moving discs in a 12 m x 12 m room; goal (10,
  10) as in Table 3
size: [120, 120]
resolution: 0.1
robot_radius: 0.2
dilation: 0.2
border: wall
obstacles:
- rect: [8.7, 2.9, 0.6, 0.6]
- rect: [6.2, 4.6, 0.6, 0.6]
- rect: [3.3, 4.8, 0.6, 0.6]
- rect: [5.1, 6.7, 0.6, 0.6]
- rect: [3.7, 6.6, 0.6, 0.6]
- rect: [2.2, 10.0, 0.6, 0.6]
- rect: [1.6, 3.0, 0.6, 0.6]
- rect: [9.3, 8.4, 0.6, 0.6]
- rect: [4.9, 3.2, 0.6, 0.6]
- rect: [4.5, 8.8, 0.6, 0.6]
- rect: [7.1, 7.1, 0.6, 0.6]
- rect: [7.6, 5.7, 0.6, 0.6]
- rect: [3.5, 3.2, 0.6, 0.6]
- rect: [5.9, 1.6, 0.6, 0.6]
- rect: [1.6, 6.3, 0.6, 0.6]
- rect: [6.8, 9.2, 0.6, 0.6]
- rect: [3.0, 1.6, 0.6, 0.6]
moving_obstacles:          # every track keeps its disc clear of the squares and the walls (the loader checks)
- circle: [3.0, 9.0, 0.3]
  track:
  - [3.0, 9.0]
  - [3.0, 2.5]
  speed: 0.4
- circle: [4.4, 1.2, 0.3]
  track:
  - [4.4, 1.2]
  - [4.8, 8.1]
  speed: 0.5
- circle: [1.0, 5.8, 0.3]
  track:
  - [1.0, 5.8]
  - [7.0, 5.8]
  speed: 0.35
- circle: [11.0, 4.0, 0.3]
  track:
  - [11.0, 4.0]
  - [6.0, 4.0]
  speed: 0.3
- circle: [8.6, 11.0, 0.3]
  track:
  - [8.6, 11.0]
  - [8.6, 5.0]
  speed: 0.45
- circle: [9.0, 8.1, 0.3]
  track:
  - [9.0, 8.1]
  - [4.0, 8.1]
  speed: 0.25
- circle: [4.5, 5.8, 0.3]
  track:
  - [4.5, 5.8]
  - [8.7, 1.6]
  speed: 0.4
start: [1.0, 1.0, 0.785398]
goal: [10.0, 10.0]
planner:
  astar-apf: {k_att: 1.5, k_rep: 0.75, rho0: 2.0, step: 0.1, sigma: 1.5, speed: 1.0}
