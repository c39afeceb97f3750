# The tutorial's plant (docs/tutorial.md), not from the literature: a mass–spring–damper
# sampled at h = 0.2 s, position x1 and velocity x2, force input u. Continuous model
# ẍ = −2x − 3ẋ + 2u; A is its forward-Euler step [[1, h], [−2h, 1 − 3h]], and b is
# [h²·2/2, h·2] so that the input reaches the position within one step.
# The unknown part is matched (it enters through the input channel, (M1)): θᵀx is a
# spring/damper mismatch, ξ a constant force offset. Equation tags: docs/method.md.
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

# Added in step 5 of the tutorial. Without it W_l1 is the (M21b) experiment's cube
# ‖w‖∞ <= 0.3231, which is (a) as wide in w1 as in w2 although every model error lies
# along b = [0.04, 0.4], and (b) broken by the adversarial search (0.4108, a reference
# that reverses from +4 to −4 and back). This box covers the largest errors any estimator
# found, per component, with about 10% to spare; `tubecert certify --strict` checks it
# against all of them. It is still an estimate, not a bound.
# E_u, the l1 layer's input error u_a − k_g r in the plant-input tightening of RMPC-l1
# (docs/method.md "The plant input in the tube"), likewise: the experiment's ±0.5388 is
# broken by the random estimate (0.9107) and the adversarial search (1.366); ±1.5 covers
# them with about 10% to spare. Also an estimate, checked by `certify --strict`.
disturbance:
  W_l1: {box: {lo: [-0.045, -0.45], hi: [0.045, 0.45]}}
  E_u: {lo: -1.5, hi: 1.5}
