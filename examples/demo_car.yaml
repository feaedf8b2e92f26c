# demo_car: the built-in example of `mvltl demo` (and `make demo`).
# The paper's phi_1,inf (surveillance: g1 -> g2 -> g3 -> back to the start, forever) for the
# Dubins-type car in a 10 x 10 m workspace with a few obstacles, and g2 SEALED inside a ring of
# four walls: the task is infeasible, a minimally-violating plan skips g2 once per lap (violation
# 1 in the prefix, 1 per suffix lap) and does everything else. Smaller and less cluttered than
# car_phi1.yaml so the whole pipeline (plan, train every segment, evaluate 50 episodes) fits in
# about 15 minutes on 2 CPU cores.
dimension: 2
bounds: [[0, 10], [0, 10]]
robot: {radius: 0.2}
start: [2, 2]
start_label: {name: ginit, radius: 0.5}
obstacle_label: o
obstacles:
  - {type: box, min: [4.2, 0.0], max: [5.0, 3.0]}
  - {type: sphere, center: [3.2, 6.0], radius: 0.6}
  - {type: box, min: [6.0, 4.2], max: [7.2, 5.0]}
  # g2 ring
  - {type: box, min: [6.9, 6.9], max: [9.1, 7.1]}
  - {type: box, min: [6.9, 8.9], max: [9.1, 9.1]}
  - {type: box, min: [6.9, 7.1], max: [7.1, 8.9]}
  - {type: box, min: [8.9, 7.1], max: [9.1, 8.9]}
regions:
  g1: {type: sphere, center: [2.0, 8.0], radius: 0.6}
  g2: {type: box, min: [7.5, 7.5], max: [8.5, 8.5]}
  g3: {type: box, min: [7.6, 1.4], max: [8.8, 2.6]}
task: "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"
planner: {step: 0.5, iterations: 5000, seed: 0}
