# drone_small_feasible: examples/drone_small.yaml with the cage around g2 removed (the
# feasibility-generalisation experiment): phi_2 is feasible here (plan violation 0).
dimension: 3
bounds: [[0, 6], [0, 6], [0, 3]]
robot: {radius: 0.15}
start: [1, 1, 1]
start_label: {name: ginit, radius: 0.4}
obstacle_label: o
obstacles:
  - {type: cylinder, center: [3.0, 2.6], radius: 0.35, height: [0, 3]}
  - {type: box, min: [1.6, 3.4, 0], max: [2.4, 4.0, 1.8]}
  - {type: sphere, center: [4.2, 1.6, 1.4], radius: 0.35}
regions:
  g1: {type: sphere, center: [1.0, 4.8, 1.5], radius: 0.5}
  g2: {type: box, min: [4.45, 4.45, 0.9], max: [5.15, 5.15, 1.6]}
  g3: {type: cylinder, center: [5.0, 1.0], radius: 0.5, height: [0.5, 2.0]}
task: "G !o & G F g1 & G F g2 & G F g3"
planner: {step: 0.5, iterations: 5000, seed: 0}
