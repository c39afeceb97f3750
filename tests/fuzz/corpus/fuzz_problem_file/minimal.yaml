# Fixture: only the required keys; everything else takes its documented default.
plant:
  A: [[1.0, 0.5], [-0.5, -0.2]]
  b: [0.5, 0.5]
constraints:
  X: {box: {lo: [-5, -2], hi: [5, 2]}}
  U: {lo: -5, hi: 5}
uncertainty:
  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}
  xi: {lo: -0.2, hi: 0.2}
  theta_true: [-0.0425, -0.0425]
  xi_true: -0.175
l1:
  filter: {first_order: {omega: 0.95}}
