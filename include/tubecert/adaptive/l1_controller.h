// The discrete-time ℓ1 adaptive controller (docs/method.md §2): structure (M3), estimator (M5),
// filtered control law (M6), with the predictor (M8) and the ideal model (M9) tracked
// alongside for analysis.
#pragma once

#include <Eigen/Core>

#include "tubecert/adaptive/estimator.h"
#include "tubecert/adaptive/filter.h"
#include "tubecert/geometry/rational.h"

namespace tubecert {
struct Problem;
}

namespace tubecert::adaptive {

/// k_g = 1 / (cᵀ(I − A_m)⁻¹ b) of (M4), exactly. Throws InputError (key "plant.c") when
/// cᵀ(I − A_m)⁻¹b = 0 and std::invalid_argument when I − A_m is singular (an unvalidated
/// problem: a Schur-stable A_m never has the eigenvalue 1).
Rational exact_k_g(const Problem& p);
/// b_ℓ1 = k_g b of (M4), exactly.
QVector exact_b_l1(const Problem& p);

/// Everything the ℓ1 loop needs, in double. Sign convention of the ℓ1 layer (docs/method.md §0):
/// u = −k_mᵀx + u_a, A_m = A − b k_mᵀ.
struct L1Design {
  Eigen::MatrixXd A_m;       // n×n, Schur stable
  Eigen::VectorXd b;         // n
  Eigen::VectorXd k_m;       // n
  double k_g = 1.0;          // (M4)
  Eigen::VectorXd b_l1;      // k_g b (M4)
  Filter filter;             // C(z), zero initial state
  Eigen::VectorXd rho_lo, rho_hi;  // the box Θ×Ξ, n+1 each ([θ; ξ])
  Eigen::VectorXd rho_hat0;        // ρ̂(0) ∈ Θ×Ξ

  Eigen::Index n() const { return A_m.rows(); }
  /// A_m, k_g and b_ℓ1 computed exactly (exact_k_g) and then rounded to double.
  static L1Design from_problem(const Problem& p);
};

/// The ℓ1 adaptive controller as an object that takes x(k) and r(k) and returns u(k).
///
/// Step k (docs/method.md §2.3), called with the measured x(k) and the reference r(k):
///   k ≥ 1: x̂(k)   = A_m x̂(k−1) + b (u_a(k−1) + ρ̂(k−1)ᵀφ(k−1))            (M8)
///          x_id(k) = A_m x_id(k−1) + b_ℓ1 r(k−1)                             (M9)
///          ρ̂(k)   from ρ̂(k−1), x(k−1), u_a(k−1), x(k) by (M5)
///   k = 0: x̂(0) = x_id(0) = x(0), ρ̂(0) = rho_hat0
///   η̂(k) = ρ̂(k)ᵀ[x(k); 1];  v(k) = k_g r(k) − η̂(k);  u_a(k) = C applied to v at time k (M6)
///   returns u(k) = −k_mᵀ x(k) + u_a(k)                                          (M3)
/// After step k the observers report the time-k quantities (ρ̂(k), x̂(k), x_id(k), η̂(k),
/// v(k), u_a(k)); filter_state() is s(k+1), the state the filter carries into step k+1.
/// reset() returns to the state before step 0 (ρ̂ = rho_hat0, filter state 0).
class L1Controller {
 public:
  explicit L1Controller(L1Design design);

  /// Throws std::invalid_argument when x has the wrong size.
  double step(const Eigen::VectorXd& x, double r);
  void reset();

  /// Steps taken since construction or reset() (the k of the next step).
  int steps_taken() const { return k_; }
  const Eigen::VectorXd& rho_hat() const { return estimator_.rho_hat(); }
  const Eigen::VectorXd& filter_state() const { return filter_.state(); }
  const Eigen::VectorXd& x_hat() const { return x_hat_; }
  const Eigen::VectorXd& x_id() const { return x_id_; }
  double eta_hat() const { return eta_hat_; }
  double v() const { return v_; }
  double u_a() const { return u_a_; }
  /// e(k−1) of (M5), the residual used for the latest update (0 at k = 0).
  double estimation_error() const { return estimator_.last_error(); }
  const L1Design& design() const { return design_; }

 private:
  L1Design design_;
  Estimator estimator_;
  Filter filter_;
  int k_ = 0;
  Eigen::VectorXd x_prev_, x_hat_, x_id_;
  Eigen::VectorXd scratch_;  // A_m x̂ and A_m x_id before the update (no allocation per step)
  double u_a_ = 0.0, r_prev_ = 0.0, eta_hat_ = 0.0, v_ = 0.0;
};

}  // namespace tubecert::adaptive
