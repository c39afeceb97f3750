# A 4-state two-mass drive (issue 11; docs/sets.md "Cost in n dimensions"), sampled at 0.1 s:
#   (x1, x2) the rigid-body mode (position and speed of the common motion): a double
#            integrator, so A has a double eigenvalue at 1;
#   (x3, x4) the torsional mode: a lightly damped rotation (eigenvalues 0.851 ± 0.465i,
#            modulus about 0.97).
# k_m = [0.3, 1.085, 0, 0] places the rigid-body poles of A_m = A − b k_mᵀ at 0.95 and 0.94
# and leaves the torsional mode as it is (A_m is block triangular). With R = 1 the LQR keeps
# A_K's slow poles near 0.95, so the mRPI sum (M20) needs s in the hundreds (176 and 286
# terms): Z is a zonotope with 4·s generators, which the exact H-form could not handle.
# Every value below is read exactly; see docs/problem-file.md for each key.
name: two_mass_drive

plant:
  A: [[1, 0.1,  0,      0    ],
      [0, 1,    0,      0    ],
      [0, 0,    0.851,  0.465],
      [0, 0,   -0.465,  0.851]]
  b: [0.005, 0.1, 0.01, 0.05]
  c: [1, 0, 0, 0]
  k_m: [0.3, 1.085, 0, 0]

constraints:
  X: {box: {lo: [-2, -1, -0.5, -0.5], hi: [2, 1, 0.5, 0.5]}}
  U: {lo: -3, hi: 3}
  V: {lo: -2, hi: 2}

uncertainty:
  theta: {lo: [-0.01, -0.01, -0.01, -0.01], hi: [0.01, 0.01, 0.01, 0.01]}
  xi: {lo: -0.02, hi: 0.03}
  theta_true: [0.005, -0.004, 0.002, 0.001]
  xi_true: 0.01

l1:
  filter: {first_order: {omega: 0.98}}
  rho_hat0: [0, 0, 0, 0, 0]

mpc:
  Q: identity
  R: 1
  N: 30
  H: 4
  mrpi_epsilon: 5e-5

evaluation:
  grid_step: 0.5

disturbance:
  r_max: 2
