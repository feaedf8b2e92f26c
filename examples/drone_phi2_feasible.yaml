# drone_phi2_feasible: examples/drone_phi2.yaml with the cage around g2 removed (the
# feasibility-generalisation experiment, Sec. V): phi_2 is now feasible (plan violation 0).
dimension: 3
bounds: [[0, 10], [0, 10], [0, 4]]
robot: {radius: 0.15}
start: [1, 1, 1]
start_label: {name: ginit, radius: 0.4}
obstacle_label: o
obstacles:
  # clutter
  - {type: sphere, center: [5.83, 1.67, 2.08], radius: 0.42}
  - {type: box, min: [8.36, 4.22, 0], max: [9, 5.22, 2.37]}
  - {type: cylinder, center: [4.75, 6.97], radius: 0.29, height: [0, 3.5]}
  - {type: box, min: [3.33, 5.43, 0], max: [4.47, 6.13, 1.09]}
  - {type: box, min: [0.87, 5.51, 0], max: [1.51, 6.29, 1.39]}
  - {type: cylinder, center: [0.6, 4.24], radius: 0.15, height: [0, 3.5]}
  - {type: cylinder, center: [7.14, 0.7], radius: 0.29, height: [0, 3.5]}
  - {type: cylinder, center: [2.76, 4.61], radius: 0.21, height: [0, 3.5]}
  - {type: cylinder, center: [2.17, 7.32], radius: 0.2, height: [0, 3.5]}
  - {type: box, min: [3.16, 2.25, 0], max: [3.99, 3.3, 1.49]}
  - {type: cylinder, center: [8.5, 3.27], radius: 0.31, height: [0, 3.5]}
  - {type: cylinder, center: [6.61, 3.82], radius: 0.28, height: [0, 3.5]}
  - {type: sphere, center: [6.78, 5.6, 2.96], radius: 0.39}
  - {type: sphere, center: [2.32, 2.75, 2.57], radius: 0.26}
  - {type: box, min: [4.18, 8.19, 0], max: [4.92, 8.95, 2]}
  - {type: box, min: [5.59, 7.32, 0], max: [6.27, 8.29, 2.81]}
  - {type: cylinder, center: [5.47, 3.02], radius: 0.15, height: [0, 3.5]}
  - {type: box, min: [8.61, 0.15, 0], max: [9.21, 0.98, 2.37]}
  - {type: cylinder, center: [4.82, 4.3], radius: 0.32, height: [0, 3.5]}
  - {type: cylinder, center: [3.33, 8.24], radius: 0.29, height: [0, 3.5]}
  - {type: box, min: [5.15, 5.62, 0], max: [5.67, 6.14, 1.49]}
  - {type: box, min: [2.42, 0.28, 0], max: [3.15, 1.05, 1.7]}
regions:
  g1: {type: sphere, center: [2, 8.5, 2], radius: 0.5}
  g2: {type: box, min: [7.5, 7.5, 1], max: [8.5, 8.5, 2]}
  g3: {type: cylinder, center: [8.5, 2], radius: 0.5, height: [0.5, 2.5]}
task: "G !o & G F g1 & G F g2 & G F g3"
planner: {step: 0.6, iterations: 5000, seed: 0}
