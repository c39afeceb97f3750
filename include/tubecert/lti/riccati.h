// The discrete algebraic Riccati equation (LQR gains, MPC terminal costs P_f, docs/method.md §3) and
// the discrete Lyapunov equation (the P of (M11)).
//
// Sign convention (docs/method.md §0): state feedback u = K x, closed loop A + B K.
#pragma once

#include <Eigen/Core>

#include "tubecert/lti/errors.h"

namespace tubecert::lti {

struct RiccatiOptions {
  /// dlqr() succeeds only when the relative DARE residual (LqrResult::residual) is at most this;
  /// otherwise it throws RiccatiError.
  double residual_tolerance = 1e-9;
  /// Cap on the doubling (SDA) iterations; each squares the horizon covered, so 60 is far more
  /// than any well-posed problem needs (it converges quadratically).
  int max_iterations = 60;
  /// The doubling stops when ‖H_{k+1} − H_k‖_F <= convergence_tolerance · ‖H_{k+1}‖_F.
  double convergence_tolerance = 1e-14;
  /// Newton (Hewer) refinement steps applied after the doubling; each solves one Lyapunov
  /// equation and is kept only if it lowers the residual.
  int refinement_steps = 2;
  /// Q and R must be symmetric: ‖M − Mᵀ‖_F <= symmetry_tolerance · ‖M‖_F, else invalid_argument.
  double symmetry_tolerance = 1e-12;
  /// Q counts as positive semidefinite when λ_min(Q) >= −definiteness_tolerance · ‖Q‖_F, and R
  /// as positive definite when λ_min(R) > definiteness_tolerance · ‖R‖_F.
  double definiteness_tolerance = 1e-12;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// DARE P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q, stabilising solution. LQR gain in the MPC sign
/// convention u = K x: K = −(R + BᵀPB)⁻¹ BᵀPA, so A + B K is Schur.
struct LqrResult {
  Eigen::MatrixXd K, P;
  /// Relative residual ‖Res(P)‖_F / (‖P‖_F + ‖AᵀPA‖_F + ‖Q‖_F) with Res(P) the difference of
  /// the two sides of the DARE (0 when the denominator is 0).
  double residual;
  /// Spectral radius of A + B K (< 1).
  double closed_loop_radius;
  int iterations;  // doubling iterations used
};

/// Solves the DARE by the structure-preserving doubling algorithm, then Newton refinement.
/// Needs A n×n, B n×m, Q n×n symmetric positive semidefinite, R m×m symmetric positive
/// definite (std::invalid_argument otherwise). Throws RiccatiError when no stabilising solution
/// is found to RiccatiOptions::residual_tolerance ((A, B) not stabilisable, (A, Q) with
/// unobservable modes on the unit circle, …).
LqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& R, const RiccatiOptions& opt = {});

/// Relative DARE residual of a candidate P (the LqrResult::residual formula).
double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

/// Discrete Lyapunov equation P = AᵀPA + Q (A Schur), by complex-Schur Bartels–Stewart in
/// O(n³). Q need not be symmetric; for symmetric Q the result is symmetrised. Where Eigen's
/// complex Schur iteration does not converge (high-order companion matrices with repeated
/// poles), the real Schur form is triangularised instead. Throws UnstableError if A is not
/// Schur (spectral radius >= 1), std::invalid_argument on sizes, std::runtime_error naming the
/// matrix's size, spectral radius and norm when no Schur form can be computed.
Eigen::MatrixXd dlyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

/// Relative residual ‖AᵀPA + Q − P‖_F / (‖P‖_F + ‖AᵀPA‖_F + ‖Q‖_F) (0 when all vanish).
double dlyap_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& P);

}  // namespace tubecert::lti
