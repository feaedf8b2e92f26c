# The example floor plan as map_server writes maps (ROS navigation): drawn by
# scripts/draw_floor_plan.py. 20 x 12 m, 5 cm per cell.
image: floor.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
