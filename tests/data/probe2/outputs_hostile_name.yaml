# Probe (issue 24, item 11): a problem name that holds what must never reach an output raw:
# an ANSI colour sequence (ESC [31m), a bell (BEL, 0x07), a Markdown image with a remote URL,
# an HTML script element, a bare URL and Markdown emphasis. Everything else is
# examples/reference.yaml. tests/test_probe2_outputs.cpp runs the text, SVG, Markdown and
# HTML outputs on it (and on a copy whose file name holds a control character).
name: "\e[31mred\a ![x](http://evil/a.png) <script>alert(1)</script> *bold* www.evil.example"

plant:                         # (M1)  x(k+1) = A x(k) + b (u(k) + θᵀx(k) + ξ)
  A: [[ 1.0,  0.5],            # given "Plant"; A is Schur stable
      [-0.5, -0.2]]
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
  R: 0.055                     # given "MPC layer": R = 0.055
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
