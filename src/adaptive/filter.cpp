#include "tubecert/adaptive/filter.h"

#include <Eigen/LU>
#include <stdexcept>
#include <string>

#include "tubecert/problem.h"

namespace tubecert::adaptive {

Filter::Filter() : Ac_(0, 0), bc_(0), cc_(0), dc_(1.0), s_(0) {}

Filter::Filter(Eigen::MatrixXd Ac, Eigen::VectorXd bc, Eigen::VectorXd cc, double dc)
    : Ac_(std::move(Ac)), bc_(std::move(bc)), cc_(std::move(cc)), dc_(dc) {
  const Eigen::Index m = Ac_.rows();
  if (Ac_.cols() != m || bc_.size() != m || cc_.size() != m)
    throw std::invalid_argument("Filter: A_c must be square and b_c, c_c of its order (got A_c " +
                                std::to_string(Ac_.rows()) + "x" + std::to_string(Ac_.cols()) +
                                ", b_c " + std::to_string(bc_.size()) + ", c_c " +
                                std::to_string(cc_.size()) + ")");
  s_ = Eigen::VectorXd::Zero(m);
}

Filter Filter::first_order(double omega) {
  // (M7): y(k) = (1−ω) y(k−1) + ω v(k); state s(k) = y(k−1).
  return Filter(Eigen::MatrixXd::Constant(1, 1, 1.0 - omega), Eigen::VectorXd::Constant(1, omega),
                Eigen::VectorXd::Constant(1, 1.0 - omega), omega);
}

Filter Filter::from_spec(const FilterSpec& spec) {
  if (spec.kind == FilterSpec::Kind::FirstOrder) {
    // (M7) from the exact ω: 1 − ω is formed exactly and then rounded once.
    const double w = to_double(spec.omega), one_minus_w = to_double(Rational(1) - spec.omega);
    return Filter(Eigen::MatrixXd::Constant(1, 1, one_minus_w), Eigen::VectorXd::Constant(1, w),
                  Eigen::VectorXd::Constant(1, one_minus_w), w);
  }
  return Filter(to_double(spec.Ac), to_double(spec.bc), to_double(spec.cc), to_double(spec.dc));
}

double Filter::output(double v) const { return cc_.dot(s_) + dc_ * v; }

double Filter::step(double v) {
  const double y = output(v);
  if (s_.size() > 0) s_ = Ac_ * s_ + bc_ * v;
  return y;
}

void Filter::reset() { s_.setZero(); }

void Filter::set_state(const Eigen::VectorXd& s) {
  if (s.size() != s_.size())
    throw std::invalid_argument("Filter::set_state: expected a state of size " +
                                std::to_string(s_.size()) + ", got " + std::to_string(s.size()));
  s_ = s;
}

double Filter::dc_gain() const {
  if (order() == 0) return dc_;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(order(), order());
  return cc_.dot((I - Ac_).partialPivLu().solve(bc_)) + dc_;
}

}  // namespace tubecert::adaptive
