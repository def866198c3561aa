# A scene on a ROS map_server base map, with one extra obstacle (a parked cart) drawn on top.
name: warehouse
description: shelf rows from a map_server PGM; the cart is added in world coordinates
map: maps/warehouse.yaml
robot_radius: 0.3
dilation: 0.35
obstacles:
  - rect: [10.6, 3.2, 0.5, 0.8]
start: [1.0, 6.5, 0.0]
goal: [11.0, 1.0]
