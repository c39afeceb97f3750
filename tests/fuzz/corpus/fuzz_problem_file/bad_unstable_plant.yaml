# Fixture: A has the eigenvalue 1 exactly (a root on the unit circle): not Schur stable.
plant:
  A: [[1, 0], [0, 0.5]]
  b: [1, 1]
constraints:
  X: {box: {lo: [-5, -2], hi: [5, 2]}}
  U: {lo: -5, hi: 5}
uncertainty:
  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}
  xi: {lo: -0.2, hi: 0.2}
  theta_true: [0, 0]
  xi_true: 0
l1:
  filter: {first_order: {omega: 0.95}}
