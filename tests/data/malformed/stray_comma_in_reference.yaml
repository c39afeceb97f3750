# A 4-state example for the set benchmark (test, 0,   0  ],
      [0,   0.2, 0.GGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGGG1, 0  ],
      [0,   0,   0.2, 0.1],
      [0,   0,   0,   0.2]]
  b: [0.1, 0.2, 0.5, 1]
  c: [1, 0, 0, 0]
  k_m: [0, 0, 0, 0]

constraints:
  X: {box: {lo: [-4, -3, -3, -3], hi: [4, 3, 3, 3]}}
  U: {lo: -0.5, hi: 0.5}        # tight, so that K x ∈ Ū shapes the terminal sets

uncertainty:
  theta: {lo: [-0.02, -0.02, -0.02, -0.02], hi: [0.02, 0.02, 0.02, 0.02]}
  xi: {lo: -0.1, hi: 0.1}
  theta_true: [0.01, -0.01, 0.015, -0.005]
  xi_true: 0.05

l1:
  filter: {first_order: {omega: 0.9}}
  rho_hat0: [0, 0, 0, 0, 0]

mpc:
  Q: identity
  R: 0.1
  N: 15
  H: 2
  mrpi_epsilon: 3e-2

evaluation:
  grid_step: 0.5

disturbance:
  r_max: 0.5
  W: {box: {lo: [-0.1, -0.1, -0.1, -0.1], hi: [0.1, 0.1, 0.1, 0.1]}}
