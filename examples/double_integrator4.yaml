# A 4-state example for the set benchmark (tests/bench/bench_sets.cpp): a chain of four
# integrators (x1' = x2, x2' = x3, x3' = x4, x4' = u) sampled exactly with T = 1/2, so
# A = exp(T·J) and b = [T⁴/24, T³/6, T²/2, T]ᵀ. The chain is not stable; the ℓ1 layer's
# static feedback k_m (Ackermann's formula, exact) puts all four poles of A_m = A − b k_mᵀ
# at 2/5 (M3). Every value below is read exactly; see docs/problem-file.md for each key.
name: double_integrator4

plant:
  A: [[1, 0.5, 0.125, 1/48],
      [0, 1,   0.5,   0.125],
      [0, 0,   1,     0.5],
      [0, 0,   0,     1]]
  b: [1/384, 1/48, 1/8, 1/2]
  c: [1, 0, 0, 0]
  k_m: [2.0736, 5.3568, 5.6592, 3.1512]   # det(zI − A_m) = (z − 2/5)⁴

constraints:
  X: {box: {lo: [-4, -3, -3, -3], hi: [4, 3, 3, 3]}}
  U: {lo: -40, hi: 40}         # plant input u = −k_mᵀx + u_a (k_m is large)
  V: {lo: -5, hi: 5}           # the MPC layer's own signal v = r (METHOD §4)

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
  H: 3
  mrpi_epsilon: 1e-3

evaluation:
  grid_step: 0.5

disturbance:
  r_max: 5
