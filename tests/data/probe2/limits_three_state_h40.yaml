# Issue 24 probe input: examples/three_state.yaml with H = 40, for the --memory-limit scan.
# A 3-state example (issue 11; docs/sets.md "Cost in n dimensions"): an unstable chain
# stabilised by the nominal feedback k_m, with an asymmetric Ξ and the reference example's
# mRPI precision ε = 5·10⁻⁵.
#   A has eigenvalues 1.05, 0.9, 0.8 (unstable); A_m = A − b k_mᵀ is Schur stable (M3).
#   b = [0, 0, 1]: the input and the matched uncertainty enter the last state only, so the
#   (M21a) box W is flat in x1 and x2; the design widens it by η (docs/sets.md, "Flat W").
# With Z kept as a zonotope (n ≥ 3), `tubecert sets` computes and certifies both models'
# sets in about half a second (tests/bench/bench_sets.cpp; the table is in docs/sets.md).
# Every value below is read exactly; see docs/problem-file.md for each key.
name: three_state

plant:
  A: [[1.05, 0.2, 0  ],
      [0,    0.9, 0.2],
      [0,    0,   0.8]]
  b: [0, 0, 1]
  c: [1, 0, 0]
  k_m: [0.6, 0.5, 0.3]

constraints:
  X: {box: {lo: [-3, -3, -3], hi: [3, 3, 3]}}
  U: {lo: -4, hi: 4}
  V: {lo: -2, hi: 2}          # the MPC layer's own signal v

uncertainty:
  theta: {lo: [-0.005, -0.005, -0.005], hi: [0.005, 0.005, 0.005]}
  xi: {lo: -0.02, hi: 0.04}   # asymmetric
  theta_true: [0.003, -0.002, 0.001]
  xi_true: 0.01

l1:
  filter: {first_order: {omega: 0.98}}
  rho_hat0: [0, 0, 0, 0]

mpc:
  Q: identity
  R: 0.1
  N: 15
  H: 40
  mrpi_epsilon: 5e-5

evaluation:
  grid_step: 0.5

disturbance:
  r_max: 2
