# demo_car_feasible: examples/demo_car.yaml with the ring of walls around g2 removed (the
# feasibility-generalisation experiment, Sec. V): the same task is now feasible, and a
# minimally-violating plan must have violation 0.
dimension: 2
bounds: [[0, 6], [0, 6]]
robot: {radius: 0.2}
start: [1, 1]
start_label: {name: ginit, radius: 0.4}
obstacle_label: o
obstacles:
  - {type: box, min: [2.6, 2.0], max: [3.3, 3.0]}
  - {type: sphere, center: [2.2, 4.6], radius: 0.35}
regions:
  g1: {type: sphere, center: [1.0, 4.8], radius: 0.5}
  g2: {type: box, min: [4.35, 4.35], max: [5.05, 5.05]}
  g3: {type: box, min: [4.4, 0.6], max: [5.4, 1.6]}
task: "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"
planner: {step: 0.5, iterations: 5000, seed: 0}
