# drone_small: the paper's quadrotor task phi_2 (g1, g2, g3 infinitely often) in a compact
# 6 x 6 x 3 m workspace, small enough for `mvltl experiment ... --budget small` on 2 CPU cores.
# INFEASIBLE as in the paper: g2 is sealed inside a closed cage (four walls and a roof).
# Finite-horizon variant phi_2,fin: G !o & F g1 & F g2 & F g3. drone_small_feasible.yaml is the
# same world without the cage. (drone_phi2.yaml is the paper-size 10 x 10 x 4 m world.)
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
  # g2 cage
  - {type: box, min: [4.0, 4.0, 0], max: [5.6, 4.15, 2.4]}
  - {type: box, min: [4.0, 5.45, 0], max: [5.6, 5.6, 2.4]}
  - {type: box, min: [4.0, 4.15, 0], max: [4.15, 5.45, 2.4]}
  - {type: box, min: [5.45, 4.15, 0], max: [5.6, 5.45, 2.4]}
  - {type: box, min: [4.0, 4.0, 2.25], max: [5.6, 5.6, 2.4]}
regions:
  g1: {type: sphere, center: [1.0, 4.8, 1.5], radius: 0.5}
  g2: {type: box, min: [4.45, 4.45, 0.9], max: [5.15, 5.15, 1.6]}
  g3: {type: cylinder, center: [5.0, 1.0], radius: 0.5, height: [0.5, 2.0]}
task: "G !o & G F g1 & G F g2 & G F g3"
planner: {step: 0.5, iterations: 5000, seed: 0}
