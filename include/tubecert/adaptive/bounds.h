// The theorem bounds of the discrete-time ℓ1 adaptive controller (docs/method.md §2.5).
//
// Every quantity is reported separately so a designer sees which term dominates. ℓ1 norms
// are certified (lti::l1_norm): `value` is a proven upper bound and `error` the proven
// distance to the true norm; every bound below is computed from the upper bounds, so it
// stays a valid (conservative) bound. Quantities that do not exist for a design (λθ ≥ 1,
// Assumption A2 failing, an overflowing exponential) are std::nullopt with a reason.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/problem.h"

namespace tubecert {

struct BoundsOptions {
  /// Absolute accuracy requested of every ℓ1 norm (upper − lower ≤ this).
  double l1_tolerance = 1e-10;
  /// γ0 at which (M14)–(M18) are evaluated. Unset: γ0 = γ0* (the infimum of the admissible
  /// γ0 > γ0*; the bounds are continuous in γ0). Must be > 0 when set.
  std::optional<double> gamma0;
  /// ‖r‖ℓ∞ used in c2, (M15) and (M18). Unset: max |v| over V, the bound on the outer
  /// controller's signal that is the ℓ1 layer's reference (docs/method.md §4).
  std::optional<double> r_inf;
  /// Multiples s of the problem's Lyapunov design matrix R for the sensitivity table
  /// (γ0* and the (M18) total at s·R). Empty: no table.
  std::vector<double> lyapunov_scales = {0.01, 0.1, 1.0, 10.0, 100.0};
};

/// A certified ℓ1 norm as it enters the report.
struct NormEntry {
  double value = 0;  // certified upper bound
  double error = 0;  // certified accuracy (value − proven lower bound)
  int terms = 0;     // impulse-response taps summed
  std::string tail_bound;  // how the tail was bounded
  int noncausal_taps = 0;  // > 0: the operator is not proper; its two-sided response has this many taps before k = 0
};

/// A number that may not exist for a design.
struct MaybeValue {
  std::optional<double> value;
  std::string reason;  // why value is absent ("" when present)
};

struct LqrSummary {
  Eigen::MatrixXd K;  // u = K x (MPC sign convention), 1×n
  Eigen::MatrixXd P;  // Riccati solution (terminal cost P_f)
  double residual = 0;
};

struct SensitivityRow {
  double scale;  // R = scale · R_problem
  double sigma2, tau;
  MaybeValue gamma0_star, modeling_error_total;
};

struct TheoremBounds {
  // (M3)/(M4)
  Eigen::MatrixXd A_m;
  double k_g = 0;
  Rational k_g_exact;
  Eigen::VectorXd b_l1;
  // c0 of (M16) and the c̄ it came from (highest degree first)
  Eigen::VectorXd c0, cbar;
  // certified ℓ1 norms
  NormEntry G, C, kgHC, H_kg_C_minus_1, H_one_minus_C_kg, H_H1, H1;
  // (M2), (M10)
  double L_theta = 0, L_xi = 0, lambda_theta = 0, lambda_xi = 0;
  bool lambda_condition_holds = false;  // λθ < 1
  // (M11)
  Eigen::MatrixXd P;
  double lyapunov_residual = 0;
  double sigma2 = 0, tau = 0, rho_max = 0, lambda_min_P = 0, bPb = 0;
  // (M12)
  double r_inf = 0;
  double x_in = 0;       // sup_k ‖A_m^k x0‖∞ over the vertices x0 of X
  double x_in_error = 0;  // its certified accuracy; above l1_tolerance only where rounding limits it
  Eigen::VectorXd x_in_argmax;  // the vertex of X attaining it
  MaybeValue c1, c2;
  // (M13)
  MaybeValue a, assumption2_lhs;  // a = (e^{τρmax} − 1)/2, 4 n a c1²
  bool assumption2_holds = false;
  MaybeValue gamma0_star, gamma0;  // gamma0: where (M14)–(M18) are evaluated
  // (M15), (M17)
  MaybeValue xhat_bound, gamma1, gamma2;
  // (M18), term by term
  struct ModelingError {
    MaybeValue reference_term;  // ‖k_g H (C − 1)‖ ‖r‖
    MaybeValue h_h1_term;       // ‖H H1‖ γ0
    MaybeValue lambda_term;     // λθ (‖x̂‖ + γ0)
    MaybeValue xi_term;         // λξ
    MaybeValue total;
    MaybeValue alternative_reference_term;  // ‖H (1 − C k_g)‖ ‖r‖ (the circulated form, labelled)
  } modeling_error;
  // LQR for (A_m, b) and (A_m, b_ℓ1)
  LqrSummary lqr, lqr_l1;
  std::vector<SensitivityRow> sensitivity;
};

/// Evaluates every bound of docs/method.md §2.5 for a validated problem. Throws std::domain_error when
/// a norm cannot be certified (unstable or improper system where a proper one is required), and
/// LimitError (tubecert/limits.h) when a norm or the free-response peak needs more taps than
/// lti::L1NormOptions::max_terms allows (a pole too close to the unit circle): the message
/// names the quantity, the pole and what to change in the problem. Other failures of a norm
/// are prefixed with the quantity they concern.
TheoremBounds compute_bounds(const Problem& problem, const BoundsOptions& options = {});

/// c0 of (M16): c0 = N⁻ᵀ c̄, where (zI − A_m)⁻¹ b = N [z^{n−1}, …, 1]ᵀ / det(zI − A_m). Exact.
/// Then c0ᵀ (zI − A_m)⁻¹ b = c̄(z) / det(zI − A_m). Throws std::invalid_argument if N is singular
/// ((A_m, b) uncontrollable) or c̄ has the wrong length.
QVector h1_c0(const QMatrix& A_m, const QVector& b, const QVector& cbar);

/// N of the construction above (n×n, exact): column k holds the coefficients of z^{n−1−k}
/// in adj(zI − A_m) b (Faddeev–LeVerrier).
QMatrix h1_numerator_matrix(const QMatrix& A_m, const QVector& b);

}  // namespace tubecert
