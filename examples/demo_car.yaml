# demo_car: the built-in example of `mvltl demo` (and `make demo`).
# The paper's phi_1,inf (surveillance: g1 -> g2 -> g3 -> back to the start, forever) for the
# Dubins-type car in a 6 x 6 m workspace with two obstacles, and g2 SEALED inside a ring of four
# walls: the task is infeasible, and a minimally-violating plan skips g2 once per lap (violation
# 1 in the prefix, 1 per suffix lap) and does everything else. Smaller than car_phi1.yaml (the
# paper's cluttered 10 x 10 m workspace) so that the whole pipeline (plan, train every segment,
# evaluate 50 episodes) fits in about 15 minutes on 2 CPU cores.
dimension: 2
bounds: [[0, 6], [0, 6]]
robot: {radius: 0.2}
start: [1, 1]
start_label: {name: ginit, radius: 0.4}
obstacle_label: o
obstacles:
  - {type: box, min: [2.6, 2.0], max: [3.3, 3.0]}
  - {type: sphere, center: [2.2, 4.6], radius: 0.35}
  # g2 ring
  - {type: box, min: [4.0, 4.0], max: [5.4, 4.15]}
  - {type: box, min: [4.0, 5.25], max: [5.4, 5.4]}
  - {type: box, min: [4.0, 4.15], max: [4.15, 5.25]}
  - {type: box, min: [5.25, 4.15], max: [5.4, 5.25]}
regions:
  g1: {type: sphere, center: [1.0, 4.8], radius: 0.5}
  g2: {type: box, min: [4.35, 4.35], max: [5.05, 5.05]}
  g3: {type: box, min: [4.4, 0.6], max: [5.4, 1.6]}
task: "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"
planner: {step: 0.5, iterations: 5000, seed: 0}
