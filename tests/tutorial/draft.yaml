# tests/tutorial/draft.yaml: the first draft of docs/tutorial.md, i.e. examples/tutorial.yaml
# without its disturbance section (W_l1 comes from the (M21b) experiment).
name: tutorial

plant:
  A: [[1.0, 0.2],             # eigenvalues 0.8 and 0.6: Schur stable, so k_m = 0 (M3)
      [-0.4, 0.4]]
  b: [0.04, 0.4]
  c: [1, 0]                   # the position; k_g = 1/(cᵀ(I − A)⁻¹b) = 10/13 (M4)

constraints:
  X: {box: {lo: [-2, -2], hi: [2, 2]}}   # |position| <= 2, |velocity| <= 2
  U: {lo: -4, hi: 4}                     # |force| <= 4 (V defaults to U, docs/method.md §4)

uncertainty:
  theta: {lo: [-0.1, -0.1], hi: [0.1, 0.1]}   # Θ; L_theta = 0.2 (M2)
  xi: {lo: -0.1, hi: 0.1}                     # Ξ
  theta_true: [0.08, -0.06]                   # used in simulations only
  xi_true: 0.05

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
