// Certified contraction: a proof that ‖A x‖_P <= ρ ‖x‖_P for every x, with ρ < 1.
//
// The certificate is a symmetric matrix P and a number ρ such that, for the EXACT real
// matrices A and P (the doubles as stored):
//     P ≻ 0   and   ρ² P − AᵀPA ⪰ 0.
// Both are verified with floating-point Cholesky factorisations of matrices shifted by margins
// that exceed every rounding error committed in forming and factorising them (Demmel's bound
// for Cholesky, |ΔH| <= γ_{n+1}|Rᵀ||R|, with γ_k = k u / (1 − k u), u = 2⁻⁵³, plus the
// entrywise error of forming ρ²P − AᵀPA). No floating-point eigenvalue is trusted: eigenvalue
// estimates only pick the shifts that are then proven. Underflow is assumed absent (it cannot
// occur for matrices whose nonzero entries are within 1e±100 of each other).
//
// The P comes from the Lyapunov equation of the scaled matrix A / r: P = (A/r)ᵀ P (A/r) + I,
// so that AᵀPA = r²(P − I) ⪯ r²P. r = 1 is the plain Lyapunov certificate; r between the
// spectral radius and 1 trades a larger ρ for a better-conditioned P when A is far from
// normal. l1_norm() tries several r and keeps the best.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "tubecert/lti/errors.h"

namespace tubecert::lti {

struct ContractionOptions {
  /// ρ² is taken as s_est + slack · (1 − s_est), where s_est is the floating-point estimate
  /// λ_max(P⁻¹AᵀPA); the slack is multiplied by 10 (up to three times) while the Cholesky
  /// proof fails. Larger: easier proof, slower tail decay.
  double slack = 1e-3;
};

struct ContractionCertificate {
  Eigen::MatrixXd P;             // symmetric, as stored (exact doubles)
  double rho = 1.0;              // proven: ‖A x‖_P <= rho ‖x‖_P, rho < 1
  double lambda_min_lower = 0.0; // proven 0 < lambda_min_lower <= λ_min(P)
  double lambda_max_upper = 0.0; // proven λ_max(P) <= lambda_max_upper
  double p_abs_frobenius = 0.0;  // upper bound on ‖ |P| ‖_F (rounding bounds use it)
  double lyapunov_radius = 1.0;  // the r above
};

/// Tries to certify a contraction of A with the P of the Lyapunov equation for A / r
/// (0 < r <= 1). Returns std::nullopt when the proof fails (A not Schur, r <= spectral radius,
/// P too ill-conditioned to verify); throws std::invalid_argument for a non-square or
/// non-finite A or r outside (0, 1]. n = 0 gives P = [], rho = 0.
std::optional<ContractionCertificate> certify_contraction(const Eigen::MatrixXd& A, double r,
                                                          const ContractionOptions& opt = {});

/// Proven upper bound on ‖x‖_P = sqrt(xᵀPx).
double p_norm_upper(const ContractionCertificate& cert, const Eigen::VectorXd& x);

/// Proven upper bound on the dual norm ‖c‖_{P⁻¹} = sqrt(cᵀP⁻¹c) = max_{‖x‖_P <= 1} cᵀx,
/// so that |cᵀx| <= dual_norm_upper(c) · ‖x‖_P for every x.
double dual_norm_upper(const ContractionCertificate& cert, const Eigen::VectorXd& c);

/// Proven lower bound on λ_min(M) for every symmetric M with ‖M − M_hat‖_F <= error_frobenius,
/// or std::nullopt when no positive bound can be proven. `estimate` (a guess of λ_min, e.g.
/// from an eigen-solver) selects the Cholesky shifts tried: 0.9, 0.5, 0.1, 0.01 times it, then 0.
std::optional<double> certified_min_eigenvalue_lower(const Eigen::MatrixXd& M_hat,
                                                     double error_frobenius, double estimate);

}  // namespace tubecert::lti
