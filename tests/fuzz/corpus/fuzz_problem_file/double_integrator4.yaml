# A 4-state example for the set benchmark (tests/bench/bench_sets.cpp; docs/sets.md): a
# damped integrator chain in discrete time, each state a leaky integrator of the next one,
#   x_i(k+1) = 0.2 x_i(k) + 0.1 x_{i+1}(k)  (i = 1..3),   x_4(k+1) = 0.2 x_4(k) + (input),
# with the input reaching every state directly as well (b = [0.1, 0.2, 0.5, 1]).
# A is Schur stable (all four eigenvalues at 0.2), so k_m = 0 and A_m = A (M3).
# W is given explicitly as a box (disturbance.W, |w_i| <= 0.1); W_ℓ1 is estimated by the
# experiment (M21b) (about |w_i| <= 0.66 here). ε = 0.03 keeps the mRPI sums at two and three
# terms: in 4-D every term adds four zonotope generators, and the facet count of Z grows like
# the cube of their number (docs/sets.md, "Cost in n dimensions").
# Every value below is read exactly; see docs/problem-file.md for each key.
name: double_integrator4

plant:
  A: [[0.2, 0.1, 0,   0  ],
      [0,   0.2, 0.1, 0  ],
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
