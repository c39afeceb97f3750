# A scalar problem whose premises and gamma0* are closed-form functions of the filter bandwidth
# (tests/test_tune.cpp, docs/tune.md "Tests with known answers"): A_m = A - b k_m = 0, so
# H(z) = b/z and, with p = 1 - omega, ||G|| = ||H (1 - C)|| = 2|b|(1 - omega) for omega <= 1 and
# 2|b|(omega - 1)/(2 - omega) above; ||k_g H C|| = 1 for omega <= 1 and omega/(2 - omega) above.
# gamma0* is smallest at omega = 1, where C(z) = 1; A2 fails from omega = 1.759 on.
name: tune_scalar

plant:
  A: [[0.5]]
  b: [1]
  c: [1]
  k_m: [0.5]

constraints:
  X: {lo: [-2], hi: [2]}
  U: {lo: -3, hi: 3}

uncertainty:
  theta: {lo: [-0.1], hi: [0.1]}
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
    l1.filter.first_order.omega: {lo: 0.3, hi: 1.8}
  objective: gamma0
  model: rmpc    # RMPC's sets do not depend on the filter: the premises alone decide
  budget: 40
  seed: 3
