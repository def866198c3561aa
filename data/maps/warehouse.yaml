# A ROS map_server map (trinary): 12 m x 8 m at 0.1 m per pixel, origin at the lower-left corner.
image: warehouse.pgm
resolution: 0.1
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
