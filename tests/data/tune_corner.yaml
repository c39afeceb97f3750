# A planted box for tests/test_tune.cpp: varying the filter bandwidth omega in [0.1, 0.98] and
# the factor s of the Lyapunov weight R (M11) in [0.01, 100], the premises of the l1 theory
# (lambda_theta < 1 (M10) and A2 (M13)) hold only near the corner (omega = 0.98, s = 0.01).
# With A_m = 0.5 and L_theta = 0.5, lambda_theta is about 1.2 (1 - omega) (at least 1 below
# omega = 0.17), and tau of (M11) grows with s (P = (s + 1)/0.75), so A2 needs omega above about
# 0.85 at s = 0.01, above 0.9 at s = 1 and above 0.98 from about s = 5 on (measured with
# `tubecert bounds`). omega = 1, where lambda_theta = 0 and A2 holds for every s, is outside the box.
name: tune_corner

plant:
  A: [[0.5]]
  b: [1]
  c: [1]

constraints:
  X: {lo: [-2], hi: [2]}
  U: {lo: -3, hi: 3}

uncertainty:
  theta: {lo: [-0.5], hi: [0.5]}
  xi: {lo: -0.1, hi: 0.1}
  theta_true: [0.05]
  xi_true: 0.05

l1:
  filter: {first_order: {omega: 0.5}}

mpc:
  Q: [[1]]
  R: 1
  N: 10
  H: 5

evaluation:
  grid_step: 0.1

tune:
  vary:
    l1.filter.first_order.omega: {lo: 0.1, hi: 0.98}
    l1.lyapunov_R: {lo: 0.01, hi: 100}
  objective: gamma0
  model: rmpc
  budget: 30
