// The normalised projection estimator of the discrete-time ℓ1 adaptive controller (M5).
#pragma once

#include <Eigen/Core>

namespace tubecert::adaptive {

/// Estimates ρ = [θ; ξ] ∈ Θ×Ξ of the plant (M1) from measured states, in double.
///
/// Regressor φ(k) = [x(k); 1] ∈ R^{n+1}; estimate ρ̂ = [θ̂; ξ̂]; b0 = b / (bᵀb). One update:
///
///   e(k)    = b0ᵀ( x(k+1) − A_m x(k) − b u_a(k) ) − ρ̂(k)ᵀφ(k)
///   ρ̂(k+1) = Π( ρ̂(k) + φ(k) · ( e(k) / (1 + x(k)ᵀx(k)) ) )                      (M5)
///
/// Π clips every component to its interval [rho_lo_i, rho_hi_i] (the Euclidean projection
/// onto the box Θ×Ξ). The "1 +" keeps the update defined at x = 0 (then only ξ̂ moves,
/// by e(k)). Intervals with lo = hi are allowed: that component is then fixed.
/// Order of floating-point operations: the residual d = x(k+1) − A_m x(k) − b u_a(k) is
/// formed first, e = b0ᵀd − ρ̂ᵀφ, then the gain g = e / (1 + xᵀx) and ρ̂_i += φ_i g.
class Estimator {
 public:
  Estimator() = default;
  /// A_m n×n, b ≠ 0 of size n, rho_lo ≤ rho_hi of size n+1, rho_hat0 inside the box.
  /// Throws std::invalid_argument otherwise.
  Estimator(Eigen::MatrixXd A_m, Eigen::VectorXd b, Eigen::VectorXd rho_lo, Eigen::VectorXd rho_hi,
            Eigen::VectorXd rho_hat0);

  /// One step of (M5) from x(k), u_a(k) and x(k+1); returns ρ̂(k+1) (also rho_hat()).
  const Eigen::VectorXd& update(const Eigen::VectorXd& x, double u_a, const Eigen::VectorXd& x_next);

  /// η̂ = ρ̂ᵀφ with φ = [x; 1] (M6).
  double eta(const Eigen::VectorXd& x) const;

  /// Π of (M5): component-wise clip to the box.
  Eigen::VectorXd project(const Eigen::VectorXd& rho) const;

  const Eigen::VectorXd& rho_hat() const { return rho_hat_; }
  /// e(k) of the last update (0 before the first).
  double last_error() const { return last_error_; }
  /// Back to ρ̂ = rho_hat0.
  void reset();

  const Eigen::VectorXd& b0() const { return b0_; }
  const Eigen::VectorXd& rho_lo() const { return rho_lo_; }
  const Eigen::VectorXd& rho_hi() const { return rho_hi_; }
  Eigen::Index n() const { return A_m_.rows(); }

 private:
  Eigen::MatrixXd A_m_;
  Eigen::VectorXd b_, b0_, rho_lo_, rho_hi_, rho_hat0_, rho_hat_;
  double last_error_ = 0.0;
  Eigen::VectorXd d_;  // x(k+1) − A_m x(k) − b u_a(k) of the last update (no allocation per step)
};

}  // namespace tubecert::adaptive
