# A second example (not from the literature): an open-loop unstable plant that the ℓ1
# layer's static feedback k_m stabilises, a strictly proper filter, a non-box X and an
# outer-signal bound V tighter than U. It exercises the paths the reference example does
# not: k_m ≠ 0 (u and v differ, docs/method.md §4), an H-polytope X, a state-space filter.
name: stabilised_km

plant:
  A: [[1.1, 0.4],              # eigenvalues 1.1 and 0: unstable
      [0,   0.9]]
  b: [0, 1]
  c: [1, 0]
  k_m: [0.75, 0.9]             # A_m = A − b k_mᵀ = [[1.1, 0.4], [−0.75, 0]]: poles 0.5, 0.6 (M3)

constraints:
  X: {A: [[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [-1, -1]],   # |x1| <= 4, |x2| <= 4,
      b: [4, 4, 4, 4, 5, 5]}                                   # |x1 + x2| <= 5
  U: {lo: -3, hi: 3}           # plant input u
  V: {lo: -2, hi: 2}           # outer signal v = r (docs/method.md §4)

uncertainty:
  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}
  xi: {lo: -0.1, hi: 0.1}
  theta_true: [0.03, -0.02]
  xi_true: 0.05

l1:
  # Strictly proper C(z) = ω z⁻¹ / (1 − (1 − ω) z⁻¹) with ω = 0.6: C(1) = 0.6 / 0.6 = 1.
  filter: {state_space: {A: [[0.4]], b: [1], c: [0.6], d: 0}}
  rho_hat0: [0, 0, 0]

mpc:
  Q: identity
  R: 0.1
  N: 15
  H: 6

evaluation:
  grid_step: 0.1
  trajectory_x0: [2, -1]
