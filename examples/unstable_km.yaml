# A second problem for the ℓ1 analysis: an open-loop UNSTABLE plant made Schur stable by the
# static feedback of the ℓ1 layer, k_m ≠ 0 (docs/method.md (M3)), with a STRICTLY PROPER filter C,
# so that every premise of the theory, including the causality of H1 (M16), holds.
# Format: docs/problem-file.md (as examples/reference.yaml). Numbers are read exactly.
name: unstable_km

plant:                         # (M1)  x(k+1) = A x(k) + b (u(k) + θᵀx(k) + ξ)
  A: [[1.1, 0.3],              # eigenvalues 1 ± sqrt(0.07) = 1.265, 0.735: unstable
      [0.2, 0.9]]
  b: [0, 1]                    # (A, b) controllable: det [b, Ab] = -0.3
  c: [1, 0]                    # y = x1, used by k_g (M4)
  k_m: [1.8, 1.2]              # A_m = A - b k_mᵀ = [[1.1, 0.3], [-1.6, -0.3]]:
                               # det(zI - A_m) = z² - 0.8 z + 0.15 = (z - 0.5)(z - 0.3)

constraints:
  X: {box: {lo: [-2, -2], hi: [2, 2]}}
  U: {lo: -10, hi: 10}         # plant input u = -k_mᵀx + u_a
  V: {lo: -2, hi: 2}           # the outer controller's signal = the ℓ1 reference r (docs/method.md §4)

uncertainty:                   # (M2)
  # Small enough for the theory: λθ = ‖G‖ Lθ ≈ 2.81 · 0.06 < 1 (M10) and Assumption A2,
  # 4 n a c1² ≈ 0.21 < 1 (M13). With ±0.05 on θ and ±0.1 on ξ, A2 fails (≈ 10.3).
  theta: {lo: [-0.03, -0.03], hi: [0.03, 0.03]}
  xi: {lo: -0.05, hi: 0.05}
  theta_true: [0.02, -0.025]
  xi_true: 0.04

l1:
  # C(z) = ω z⁻¹ / (1 - (1 - ω) z⁻¹) with ω = 0.6: s(k+1) = 0.4 s(k) + 0.6 v(k), u_a(k) = s(k).
  # No direct feedthrough (d = 0), C(1) = 0.6 / (1 - 0.4) = 1.
  filter: {state_space: {A: [[0.4]], b: [0.6], c: [1], d: 0}}
  rho_hat0: [0, 0, 0]
  lyapunov_R: identity
  cbar: [1, 0]

mpc:
  Q: {diag: [1, 1]}
  R: 0.1
  N: 15
  H: 9

disturbance:
  r_max: 2
