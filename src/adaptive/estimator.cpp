#include "tubecert/adaptive/estimator.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tubecert::adaptive {

Estimator::Estimator(Eigen::MatrixXd A_m, Eigen::VectorXd b, Eigen::VectorXd rho_lo,
                     Eigen::VectorXd rho_hi, Eigen::VectorXd rho_hat0)
    : A_m_(std::move(A_m)),
      b_(std::move(b)),
      rho_lo_(std::move(rho_lo)),
      rho_hi_(std::move(rho_hi)),
      rho_hat0_(std::move(rho_hat0)) {
  const Eigen::Index n = A_m_.rows();
  if (A_m_.cols() != n || b_.size() != n)
    throw std::invalid_argument("Estimator: A_m must be n x n and b of size n");
  if (rho_lo_.size() != n + 1 || rho_hi_.size() != n + 1 || rho_hat0_.size() != n + 1)
    throw std::invalid_argument("Estimator: the box Θ×Ξ and rho_hat0 must have n+1 = " +
                                std::to_string(n + 1) + " components");
  const double bb = b_.squaredNorm();
  if (!(bb > 0.0)) throw std::invalid_argument("Estimator: b must be non-zero");
  for (Eigen::Index i = 0; i <= n; ++i) {
    if (!(rho_lo_(i) <= rho_hi_(i)))
      throw std::invalid_argument("Estimator: rho_lo must not exceed rho_hi (component " +
                                  std::to_string(i) + ")");
    if (!(rho_lo_(i) <= rho_hat0_(i) && rho_hat0_(i) <= rho_hi_(i)))
      throw std::invalid_argument("Estimator: rho_hat0 must lie in Θ×Ξ (component " +
                                  std::to_string(i) + ")");
  }
  b0_ = b_ / bb;
  rho_hat_ = rho_hat0_;
}

Eigen::VectorXd Estimator::project(const Eigen::VectorXd& rho) const {
  Eigen::VectorXd p = rho;
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) = std::clamp(p(i), rho_lo_(i), rho_hi_(i));
  return p;
}

double Estimator::eta(const Eigen::VectorXd& x) const {
  // η̂ = θ̂ᵀx + ξ̂
  const Eigen::Index n = A_m_.rows();
  return rho_hat_.head(n).dot(x) + rho_hat_(n);
}

const Eigen::VectorXd& Estimator::update(const Eigen::VectorXd& x, double u_a,
                                         const Eigen::VectorXd& x_next) {
  const Eigen::Index n = A_m_.rows();
  if (x.size() != n || x_next.size() != n)
    throw std::invalid_argument("Estimator::update: states must have size " + std::to_string(n));
  // (M5)
  d_.noalias() = A_m_ * x;
  d_ = x_next - d_ - b_ * u_a;
  const double e = b0_.dot(d_) - eta(x);
  const double g = e / (1.0 + x.squaredNorm());
  for (Eigen::Index i = 0; i < n; ++i) rho_hat_(i) = std::clamp(rho_hat_(i) + x(i) * g, rho_lo_(i), rho_hi_(i));
  rho_hat_(n) = std::clamp(rho_hat_(n) + g, rho_lo_(n), rho_hi_(n));
  last_error_ = e;
  return rho_hat_;
}

void Estimator::reset() {
  rho_hat_ = rho_hat0_;
  last_error_ = 0.0;
}

}  // namespace tubecert::adaptive
