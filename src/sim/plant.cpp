#include "tubecert/sim/plant.h"

#include <stdexcept>
#include <string>

#include "tubecert/problem.h"

namespace tubecert::sim {

Plant::Plant(Eigen::MatrixXd A, Eigen::VectorXd b, Eigen::VectorXd theta, double xi)
    : A_(std::move(A)), b_(std::move(b)), theta_(std::move(theta)), xi_(xi) {
  const Eigen::Index n = A_.rows();
  if (A_.cols() != n || b_.size() != n || theta_.size() != n)
    throw std::invalid_argument("Plant: A must be n x n and b, theta of size n (n = " +
                                std::to_string(n) + ")");
}

Plant Plant::from_problem(const Problem& p) {
  return Plant(to_double(p.A), to_double(p.b), to_double(p.theta_true), to_double(p.xi_true));
}

Plant Plant::from_problem(const Problem& p, const Eigen::VectorXd& theta, double xi) {
  return Plant(to_double(p.A), to_double(p.b), theta, xi);
}

Eigen::VectorXd Plant::next(const Eigen::VectorXd& x, double u) const {
  if (x.size() != n())
    throw std::invalid_argument("Plant::next: x must have size " + std::to_string(n()));
  // (M1)
  const double m = u + theta_.dot(x) + xi_;
  Eigen::VectorXd next(x.size());
  next.noalias() = A_ * x;
  next += b_ * m;
  return next;
}

}  // namespace tubecert::sim
