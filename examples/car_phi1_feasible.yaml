# car_phi1_feasible: car_phi1.yaml without the walls around g2 (Sec. V, 'Feasibility Generalization'):
# phi_1,inf is feasible here and a plan must have violation 0.
# Dubins car workspace of the paper's Sec. V (2D, 10 x 10 m, cluttered obstacles), robot = disc of radius 0.2.
# Goal regions g1, g2, g3; ginit is a disc of radius 0.4 around the start (start_label).
#
dimension: 2
bounds: [[0, 10], [0, 10]]
robot: {radius: 0.2}
start: [1, 1]
start_label: {name: ginit, radius: 0.4}
obstacle_label: o
obstacles:
  # clutter
  - {type: sphere, center: [5.07, 5.79], radius: 0.31}
  - {type: box, min: [5.45, 3.56], max: [6.27, 4.57]}
  - {type: sphere, center: [3.44, 5.82], radius: 0.32}
  - {type: box, min: [5.28, 1.12], max: [5.86, 1.82]}
  - {type: box, min: [4.34, 9.05], max: [5.12, 9.6]}
  - {type: box, min: [0.18, 4.2], max: [1.02, 5.17]}
  - {type: box, min: [1.85, 3.57], max: [2.95, 4.52]}
  - {type: sphere, center: [8.44, 5.93], radius: 0.4}
  - {type: box, min: [3.03, 0.7], max: [3.55, 1.87]}
  - {type: box, min: [7.97, 3.6], max: [8.88, 4.32]}
  - {type: box, min: [4.76, 7.73], max: [5.65, 8.45]}
  - {type: sphere, center: [6.38, 5.73], radius: 0.41}
  - {type: sphere, center: [0.72, 6.59], radius: 0.45}
  - {type: sphere, center: [4.55, 2.72], radius: 0.4}
  - {type: polygon, vertices: [[4.79, 4.03], [3.78, 4.07], [3.53, 3.67]]}
  - {type: box, min: [6.74, 0.31], max: [7.36, 1.12]}
  - {type: sphere, center: [4.32, 1.19], radius: 0.26}
  - {type: box, min: [0.3, 3.12], max: [1.07, 3.68]}
  - {type: sphere, center: [3.43, 7.44], radius: 0.43}
  - {type: polygon, vertices: [[2.66, 2.56], [2.26, 2.99], [1.89, 2.82], [1.82, 2.44]]}
  - {type: sphere, center: [5.98, 9.38], radius: 0.33}
  - {type: box, min: [1.79, 6.48], max: [2.4, 7.34]}
  - {type: sphere, center: [8.62, 0.56], radius: 0.3}
  - {type: polygon, vertices: [[6.3, 8.48], [6.17, 7.87], [6.43, 7.67]]}
  - {type: sphere, center: [3.4, 8.9], radius: 0.42}
  - {type: box, min: [6.69, 2.04], max: [7.32, 3.01]}
regions:
  g1: {type: sphere, center: [2, 8.5], radius: 0.5}
  g2: {type: box, min: [7.5, 7.5], max: [8.5, 8.5]}
  g3: {type: polygon, vertices: [[7.9, 1.4], [9.1, 1.4], [9.1, 2.6], [8.5, 3], [7.9, 2.6]]}
task: "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"
planner: {step: 0.5, iterations: 5000, seed: 0}
