# tests/tutorial/wide_uncertainty.yaml: docs/tutorial.md's draft with Θ and Ξ 2.5 times wider
# (|θ_i| <= 0.25, |ξ| <= 0.25). Assumption A2 fails at R = I and the tube of the ℓ1 model does not fit in X.
name: wide_uncertainty

plant:
  A: [[1.0, 0.2],             # eigenvalues 0.8 and 0.6: Schur stable, so k_m = 0 (M3)
      [-0.4, 0.4]]
  b: [0.04, 0.4]
  c: [1, 0]                   # the position; k_g = 1/(cᵀ(I − A)⁻¹b) = 10/13 (M4)

constraints:
  X: {box: {lo: [-2, -2], hi: [2, 2]}}   # |position| <= 2, |velocity| <= 2
  U: {lo: -4, hi: 4}                     # |force| <= 4 (V defaults to U, docs/method.md §4)

uncertainty:
  theta: {lo: [-0.25, -0.25], hi: [0.25, 0.25]} # Θ; L_theta = 0.5 (M2)
  xi: {lo: -0.25, hi: 0.25}                   # Ξ
  theta_true: [0.2, -0.15]                    # used in simulations only
  xi_true: 0.2

l1:
  filter: {first_order: {omega: 0.9}}   # C(z) = ω/(1 + (ω − 1)z⁻¹) (M7)
  # lyapunov_R and cbar keep their defaults: identity (M11) and z (M16)

mpc:
  Q: {diag: [10, 1]}
  R: 0.1
  N: 20
  H: 8

evaluation:
  grid_step: 0.1
  trajectory_x0: [-1.5, -1.5]
