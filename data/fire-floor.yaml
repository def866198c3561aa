# Paper 004 (section 4, Fig. 1): a fire robot plans with A* on a known indoor map and
# smooths the path by polynomial fitting.  The paper shows no scene, so this one is built
# from its words ("complex scenes", sharp corners, many turning points): one floor of a
# building, a corridor along the bottom, two rooms above it, walls with doors, furniture,
# and a fire to keep away from.  The goal room has no door to the corridor, so the path
# runs east along the corridor, north through the other room and back west: it turns back
# in x, which a single y = f(x) cannot follow.
name: fire-floor
paper: "004 (Fig. 1, section 3)"
description: >
  A 40 m x 24 m floor at 0.5 m per cell: corridor, two rooms joined by an inner door,
  shelves, desks, a pillar, boxes and a fire; start in the corridor, goal in the far room.
size: [80, 48]
resolution: 0.5
robot_radius: 0.5
dilation: 0.7            # the robot's radius and a margin
obstacles:
  # outer walls
  - rect: [0, 0, 40, 0.5]
  - rect: [0, 23.5, 40, 0.5]
  - rect: [0, 0, 0.5, 24]
  - rect: [39.5, 0, 0.5, 24]
  # corridor wall, door to room B at x 29-32
  - rect: [0.5, 6, 28.5, 0.5]
  - rect: [32, 6, 7.5, 0.5]
  # wall between room A (west) and room B (east), door at y 17-20
  - rect: [20, 6.5, 0.5, 10.5]
  - rect: [20, 20, 0.5, 3.5]
  # corridor: a pillar and a stack of boxes
  - circle: [10, 3.25, 0.6]
  - rect: [22, 0.5, 3, 2]
  # room B: two shelf rows and a round table
  - rect: [24, 9, 10, 1.5]
  - rect: [24, 14, 10, 1.5]
  - circle: [35, 19.5, 1.5]
  # room A: two desks, the fire, a heap of debris
  - rect: [3, 10, 6, 2]
  - rect: [3, 16, 6, 2]
  - circle: [13, 13, 1.5]
  - polygon: [[14, 19], [17, 18.5], [17.5, 21], [15, 22]]
start: [3, 3, 0.0]
goal: [6, 14]
