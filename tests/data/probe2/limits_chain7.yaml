# Issue 24 probe input: a 7-state chain whose sweep metrics (M22) form exact 7-D hulls.
name: limits_chain7
plant:
  A: [[0.5, 0.3, 0, 0, 0, 0, 0],
      [0, 0.5, 0.3, 0, 0, 0, 0],
      [0, 0, 0.5, 0.3, 0, 0, 0],
      [0, 0, 0, 0.5, 0.3, 0, 0],
      [0, 0, 0, 0, 0.5, 0.3, 0],
      [0, 0, 0, 0, 0, 0.5, 0.3],
      [0, 0, 0, 0, 0, 0, 0.5]]
  b: [0, 0, 0, 0, 0, 0, 1]
  c: [1, 0, 0, 0, 0, 0, 0]
  k_m: [0, 0, 0, 0, 0, 0, 0]
constraints:
  X: {box: {lo: [-5, -5, -5, -5, -5, -5, -5], hi: [5, 5, 5, 5, 5, 5, 5]}}
  U: {lo: -5, hi: 5}
uncertainty:
  theta: {lo: [-0.01, -0.01, -0.01, -0.01, -0.01, -0.01, -0.01], hi: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]}
  xi: {lo: -0.1, hi: 0.1}
  theta_true: [0, 0, 0, 0, 0, 0, 0]
  xi_true: 0.05
l1:
  filter: {first_order: {omega: 0.95}}
mpc:
  Q: identity
  R: 0.1
  N: 15
  H: 4
  mrpi_epsilon: 1e-2
