description: >
  An office floor from an occupancy grid map (maps/floor.yaml, map_server format): a corridor,
  an office, a lab, a kitchen, a meeting room, and a store room whose door (0.3 m) is narrower
  than the robot. Visit the lab and the kitchen, then the meeting room, collect from the store
  room, and return to the office, never touching a wall. The store room is sealed: the least
  violating plan skips it (violation 1), certified.
dimension: 2
map: maps/floor.yaml
robot: {radius: 0.2}
start: [3.0, 2.5]
regions:
  office:  {type: box, min: [1.0, 1.0], max: [5.0, 4.0]}
  lab:     {type: box, min: [7.5, 1.0], max: [11.5, 4.0]}
  store:   {type: box, min: [14.5, 1.0], max: [18.5, 4.0]}
  kitchen: {type: box, min: [1.0, 8.0], max: [8.5, 11.0]}
  meeting: {type: box, min: [11.5, 8.0], max: [18.5, 11.0]}
task: "G !o & F (lab & F (kitchen & F (meeting & F (store & F office))))"
planner: {step: 0.5, iterations: 4000, seed: 0}
