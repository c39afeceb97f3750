# An unstable plant whose plant input is not the outer signal: the inverted pendulum
# θ̈ = 10 θ + u (forward Euler, h = 0.05 s), stabilised by the ℓ1 layer's static feedback
# k_m = [20, 6]. Not from the literature; it is the example of the plant input in the tube.
#
# What it shows. With k_m ≠ 0 the plant input is u = −k_mᵀx + v (RMPC) or u = −k_mᵀx + u_a
# (RMPC-ℓ1), and −k_mᵀx alone spans ±(20·0.5 + 6·2) = ±22 over X, far beyond U = ±3. A tube
# that bounds only the outer signal v ∈ V (= ±0.5) lets u leave U from almost every state of
# its K_H. tubecert carries U in the tube as a mixed constraint on the nominal pair
# (docs/method.md, "The plant input in the tube"), so that K_H is the set of states from which
# the plant input provably stays in U; `tubecert certify` checks u(k) ∈ U on every run and
# fails a design whose tube covers only v (try `--no-plant-input-tube`).
name: pendulum

plant:
  A: [[1, 0.05],               # x = (θ, θ̇); θ̈ = 10 θ + u, Euler step h = 0.05:
      [0.5, 1]]                # eigenvalues 1 ± 0.158: unstable
  b: [0.00125, 0.05]           # (h²/2, h)
  c: [1, 0]
  k_m: [20, 6]                 # A_m = A − b k_mᵀ: Schur stable (M3)

constraints:
  X: {box: {lo: [-0.5, -2], hi: [0.5, 2]}}
  U: {lo: -3, hi: 3}           # plant input u
  V: {lo: -0.5, hi: 0.5}       # outer signal v = r (docs/method.md §4)

uncertainty:
  theta: {lo: [-1, -0.2], hi: [1, 0.2]}
  xi: {lo: -0.5, hi: 0.5}
  theta_true: [0.5, -0.1]
  xi_true: 0.2

l1:
  filter: {first_order: {omega: 0.9}}
  rho_hat0: [0, 0, 0]

mpc:
  Q: {diag: [10, 1]}
  R: 0.1
  N: 40
  H: 10

evaluation:
  grid_step: 0.05
  trajectory_x0: [0.1, 0]

disturbance:
  r_max: 0.5                   # steps of ±0.5 = the bound of V (the default)
  W_l1: {box: {lo: [-0.0028, -0.11], hi: [0.0028, 0.11]}}   # given; E_u is estimated (M21b)
