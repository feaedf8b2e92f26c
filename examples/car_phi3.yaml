# car_phi3: the infeasibility study of Sec. V-5.5 on the car workspace: 12 obstacle-free goal regions
# g1..g12 (discs of radius 0.35) in a cluttered 10 x 10 m workspace, task phi_3,fin (visit them in order).
# INFEASIBLE as the paper's random trials can be: g4 and g9 are each sealed inside a ring of walls,
# so the minimum violation is that of the g4 and g9 steps.
# GF variant phi_3,inf: G !o & G F g1 & G F g2 & G F g3 & G F g4 & G F g5 & G F g6 & G F g7 & G F g8 & G F g9 & G F g10 & G F g11 & G F g12
#
dimension: 2
bounds: [[0, 10], [0, 10]]
robot: {radius: 0.2}
start: [1, 1]
obstacle_label: o
obstacles:
  # clutter
  - {type: box, min: [1.13, 2.38], max: [2.02, 3.05]}
  - {type: box, min: [8.94, 4.16], max: [9.63, 5]}
  - {type: sphere, center: [2.97, 4.73], radius: 0.47}
  - {type: sphere, center: [2.71, 0.86], radius: 0.24}
  - {type: box, min: [6.65, 2.57], max: [7.34, 3.57]}
  - {type: sphere, center: [9.31, 9.49], radius: 0.41}
  - {type: box, min: [5.32, 1.18], max: [5.96, 1.95]}
  - {type: box, min: [5.65, 8.3], max: [6.47, 9.11]}
  - {type: polygon, vertices: [[4.59, 9.66], [3.95, 9.41], [4.19, 8.88]]}
  - {type: polygon, vertices: [[1.92, 3.72], [1.49, 3.87], [1.08, 3.63]]}
  - {type: sphere, center: [6.81, 0.93], radius: 0.26}
  - {type: sphere, center: [3.92, 7.42], radius: 0.2}
  - {type: box, min: [2.58, 6.36], max: [3.15, 6.8]}
  - {type: sphere, center: [3.93, 1.34], radius: 0.32}
  - {type: sphere, center: [2.83, 3.19], radius: 0.2}
  - {type: box, min: [6.85, 6.36], max: [7.53, 7.26]}
  - {type: box, min: [6.68, 4.3], max: [7.57, 4.73]}
  - {type: box, min: [0.42, 8.98], max: [1.07, 9.48]}
  - {type: sphere, center: [2.1, 9.47], radius: 0.23}
  - {type: sphere, center: [2.01, 8.23], radius: 0.21}
  - {type: polygon, vertices: [[9.69, 3.46], [9.19, 3.63], [9.14, 3.09]]}
  - {type: sphere, center: [2.8, 1.91], radius: 0.24}
  - {type: box, min: [6.65, 5.26], max: [7.37, 5.78]}
  - {type: sphere, center: [4.91, 7.68], radius: 0.2}
  # rings sealing g4 and g9
  - {type: box, min: [4.2, 4.2], max: [5.8, 4.4]}
  - {type: box, min: [4.2, 5.6], max: [5.8, 5.8]}
  - {type: box, min: [4.2, 4.4], max: [4.4, 5.6]}
  - {type: box, min: [5.6, 4.4], max: [5.8, 5.6]}
  - {type: box, min: [7.8, 0.6], max: [9.4, 0.8]}
  - {type: box, min: [7.8, 2], max: [9.4, 2.2]}
  - {type: box, min: [7.8, 0.8], max: [8, 2]}
  - {type: box, min: [9.2, 0.8], max: [9.4, 2]}
regions:
  g1: {type: sphere, center: [6.03, 7.03], radius: 0.35}
  g2: {type: sphere, center: [7.48, 8.72], radius: 0.35}
  g3: {type: sphere, center: [1.04, 4.71], radius: 0.35}
  g4: {type: sphere, center: [5, 5], radius: 0.35}
  g5: {type: sphere, center: [8.72, 6.25], radius: 0.35}
  g6: {type: sphere, center: [4.74, 2.87], radius: 0.35}
  g7: {type: sphere, center: [3.15, 8.5], radius: 0.35}
  g8: {type: sphere, center: [0.81, 8.12], radius: 0.35}
  g9: {type: sphere, center: [8.6, 1.4], radius: 0.35}
  g10: {type: sphere, center: [9.05, 8.13], radius: 0.35}
  g11: {type: sphere, center: [8.31, 3.31], radius: 0.35}
  g12: {type: sphere, center: [0.83, 6.49], radius: 0.35}
task: "G !o & F (g1 & F (g2 & F (g3 & F (g4 & F (g5 & F (g6 & F (g7 & F (g8 & F (g9 & F (g10 & F (g11 & F (g12))))))))))))"
planner: {step: 0.5, iterations: 10000, seed: 0}
