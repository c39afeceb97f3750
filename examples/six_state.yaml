# A 6-state chain of leaky integrators (issue 11; docs/sets.md "Cost in n dimensions"):
#   x_i(k+1) = 0.3 x_i(k) + 0.1 x_{i+1}(k) (i = 1..5), x_6(k+1) = 0.3 x_6(k) + (input), with the
# input reaching every state (b = [0.05, 0.1, 0.2, 0.3, 0.5, 1]). A is Schur stable (all six
# eigenvalues at 0.3), so k_m = 0. With n = 6, Z is kept as a zonotope with 6·s generators.
# Every value below is read exactly; see docs/problem-file.md for each key.
name: six_state
plant:
  A: [[0.3, 0.1, 0,   0,   0,   0  ],
      [0,   0.3, 0.1, 0,   0,   0  ],
      [0,   0,   0.3, 0.1, 0,   0  ],
      [0,   0,   0,   0.3, 0.1, 0  ],
      [0,   0,   0,   0,   0.3, 0.1],
      [0,   0,   0,   0,   0,   0.3]]
  b: [0.05, 0.1, 0.2, 0.3, 0.5, 1]
  c: [1, 0, 0, 0, 0, 0]
  k_m: [0, 0, 0, 0, 0, 0]
constraints:
  X: {box: {lo: [-3, -3, -3, -3, -3, -3], hi: [3, 3, 3, 3, 3, 3]}}
  U: {lo: -1, hi: 1}
uncertainty:
  theta: {lo: [-0.01, -0.01, -0.01, -0.01, -0.01, -0.01], hi: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]}
  xi: {lo: -0.02, hi: 0.04}
  theta_true: [0.005, -0.004, 0.003, -0.002, 0.001, 0]
  xi_true: 0.01
l1:
  filter: {first_order: {omega: 0.98}}
  rho_hat0: [0, 0, 0, 0, 0, 0, 0]
mpc:
  Q: identity
  R: 0.1
  N: 15
  H: 2
  mrpi_epsilon: 5e-5
evaluation:
  grid_step: 1
disturbance:
  r_max: 1
