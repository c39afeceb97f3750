# A slow input that is valid (issue 24, item 14: it replaces mrpi_epsilon 1e-300, now refused):
# examples/reference.yaml with A = diag(0.97, 0.5) and R = 100, so the LQR gain barely moves the
# slow pole and A_K's spectral radius stays near 0.97. At the reference's ε = 5e-5 the mRPI
# search (M20) needs s = 194 terms; their exact Minkowski sum takes about 11 s on 2 cores and
# the set certificates minutes more. Used by tests/test_cli_hardening.cpp (the time limit
# stops it in the mRPI sum) and tests/test_output_files.cpp (a run long enough to be signalled).
# The reference example (docs/reference-example.md): the problem the method's authors evaluated.
# Every value below is read exactly ("0.2" is the rational 1/5). The format of each key,
# its default and the docs/method.md equation it feeds are in docs/problem-file.md.
# A comment "given" marks a value stated by the source (table "What the source gives" in
# docs/reference-example.md); every other value is the toolkit's choice, said so where it is made.
name: probe2_slow_pole

plant:                         # (M1)  x(k+1) = A x(k) + b (u(k) + θᵀx(k) + ξ)
  A: [[0.97, 0],               # probe: diagonal, a slow pole 0.97
      [0, 0.5]]
  b: [0.5, 0.5]                # given "Plant"
  c: [1, 0]                    # given "Plant"; y = cᵀx, used by k_g (M4)
  k_m: [0, 0]                  # given "Plant": k_m = 0, so A_m = A (M3)

constraints:
  X: {box: {lo: [-5, -2], hi: [5, 2]}}   # given "Sets": |x1| <= 5, |x2| <= 2
  U: {lo: -5, hi: 5}                     # given "Sets": |u| <= 5 (plant input)
  # V (bound on the MPC's output, the reference r of the ℓ1 layer) defaults to U
  # (docs/method.md §4); given: the MPC and RMPC layers also impose |r| <= 5.

uncertainty:                   # (M2)
  theta: {lo: [-0.05, -0.05], hi: [0.05, 0.05]}   # given "Sets": ‖θ‖∞ <= 0.05
  xi: {lo: -0.2, hi: 0.2}                          # given "Sets": |ξ| <= 0.2
  theta_true: [-0.0425, -0.0425]                   # given "Sets": true θ
  xi_true: -0.175                                  # given "Sets": true ξ

l1:
  filter: {first_order: {omega: 0.95}}   # given "ℓ1 adaptive layer": C(z) = ω/(1 + (ω−1)z⁻¹) (M7)
  rho_hat0: [0, 0, 0]                    # given "ℓ1 adaptive layer": ρ̂0 = 0 (M5)
  lyapunov_R: identity                   # not fixed by the source; default I (M11)
  cbar: [1, 0]                           # c̄(z) = z, the default z^(n−1) (M16); not in the source

mpc:
  Q: {diag: [1, 0.1]}          # given "MPC layer": Q = diag(1, 0.1)
  R: 100                       # probe: a large input weight, a small LQR gain
  N: 15                        # given: simulation length N = 15
  H: 9                         # given: prediction horizon H = 9
  mrpi_epsilon: 5e-5           # given: mRPI precision ε = 5·10⁻⁵ (M20)

evaluation:
  grid_step: 0.05              # given: δ = 0.05 (0.1 for quick runs)
  sublevels: [10, 20, 30, 40, 50, 60]    # given: ζ ∈ {10, …, 60} (M23)
  ball_sides: 32               # B(δ) as the inscribed regular 32-gon, the docs/method.md §5 default (M22)
  trajectory_x0: [-3.0, -1.0]  # given: single-trajectory comparison from x0

disturbance:
  r_max: 5                     # given: steps of +5 and −5 for W_ℓ1 (M21b)
  # W and W_l1 are not given: the toolkit computes them by (M21a) and (M21b).
