// The uncertain plant (M1) with matched uncertainty, in double.
#pragma once

#include <Eigen/Core>

namespace tubecert {
struct Problem;
}

namespace tubecert::sim {

/// x(k+1) = A x(k) + b ( u(k) + θᵀx(k) + ξ )          (M1)
///
/// θ and ξ are constants fixed for the run (the plant's true parameters; the controller
/// does not see them). next() evaluates m = u + θᵀx + ξ first and then A x + b m. No
/// constraint is enforced here: checking x ∈ X, u ∈ U is the closed loop's business.
class Plant {
 public:
  /// Throws std::invalid_argument when the sizes do not agree.
  Plant(Eigen::MatrixXd A, Eigen::VectorXd b, Eigen::VectorXd theta, double xi);
  /// The problem's plant with its true parameters θ_true, ξ_true.
  static Plant from_problem(const Problem& p);
  /// The problem's plant with the given parameters (sizes checked, membership in Θ×Ξ not).
  static Plant from_problem(const Problem& p, const Eigen::VectorXd& theta, double xi);

  /// x(k+1) for x(k) = x and plant input u(k) = u.
  Eigen::VectorXd next(const Eigen::VectorXd& x, double u) const;
  /// The matched uncertainty θᵀx + ξ at x.
  double uncertainty(const Eigen::VectorXd& x) const { return theta_.dot(x) + xi_; }

  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  const Eigen::VectorXd& theta() const { return theta_; }
  double xi() const { return xi_; }
  Eigen::Index n() const { return A_.rows(); }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_, theta_;
  double xi_ = 0.0;
};

}  // namespace tubecert::sim
