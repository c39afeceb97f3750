# The reference problem (examples/reference.yaml) in other units: x, u, xi scaled by 1e6
# (x -> s x, u -> s u, xi -> s xi with s = 1e6). Scaled by s: X, U, Xi (xi lo/hi, xi_true),
# r_max, mrpi_epsilon (a distance), grid_step and trajectory_x0; by s^2: the sublevels (cost
# levels, the cost is quadratic). Unchanged: A, b, c, k_m, theta and theta_true (theta^T x
# multiplies x), Q, R (the cost scales by s^2, its minimiser does not), the l1 filter,
# lyapunov_R, cbar, rho_hat0 (zero), N, H, ball_sides. tests/test_units.cpp runs it.
name: reference_units_1e6

plant:
  A: [[ 1.0,  0.5],
      [-0.5, -0.2]]
  b: [0.5, 0.5]
  c: [1, 0]
  k_m: [0, 0]

constraints:
  X: {box: {lo: [-5e6, -2e6], hi: [5e6, 2e6]}}
  U: {lo: -5e6, hi: 5e6}

uncertainty:
  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}
  xi: {lo: -2e5, hi: 2e5}
  theta_true: [-0.0425, -0.0425]
  xi_true: -1.75e5

l1:
  filter: {first_order: {omega: 0.95}}
  rho_hat0: [0, 0, 0]
  lyapunov_R: identity
  cbar: [1, 0]

mpc:
  Q: {diag: [1, 0.1]}
  R: 0.055
  N: 15
  H: 9
  mrpi_epsilon: 5e1

evaluation:
  grid_step: 5e4
  sublevels: [1e13, 2e13, 3e13, 4e13, 5e13, 6e13]
  ball_sides: 32
  trajectory_x0: [-3e6, -1e6]

disturbance:
  r_max: 5e6
