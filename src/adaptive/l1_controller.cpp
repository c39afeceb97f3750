#include "tubecert/adaptive/l1_controller.h"

#include <Eigen/LU>
#include <stdexcept>
#include <string>

#include "tubecert/problem.h"

namespace tubecert::adaptive {

namespace {
// Exact solve of M y = rhs by Gaussian elimination with non-zero pivots (exact arithmetic
// needs no pivoting for size, only for zero).
QVector exact_solve(QMatrix M, QVector rhs) {
  const Eigen::Index n = M.rows();
  for (Eigen::Index col = 0; col < n; ++col) {
    Eigen::Index piv = col;
    while (piv < n && M(piv, col) == 0) ++piv;
    if (piv == n) throw std::invalid_argument("exact_k_g: I - A_m is singular");
    if (piv != col) {
      M.row(piv).swap(M.row(col));
      std::swap(rhs(piv), rhs(col));
    }
    for (Eigen::Index r = col + 1; r < n; ++r) {
      if (M(r, col) == 0) continue;
      const Rational f = M(r, col) / M(col, col);
      for (Eigen::Index j = col; j < n; ++j) M(r, j) -= f * M(col, j);
      rhs(r) -= f * rhs(col);
    }
  }
  QVector y(n);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    Rational s = rhs(i);
    for (Eigen::Index j = i + 1; j < n; ++j) s -= M(i, j) * y(j);
    y(i) = s / M(i, i);
  }
  return y;
}
}  // namespace

Rational exact_k_g(const Problem& p) {
  // (M4): k_g = 1 / (cᵀ (I − A_m)⁻¹ b)
  const QMatrix Am = p.A_m();
  const Eigen::Index n = Am.rows();
  if (p.b.size() != n || p.c.size() != n)
    throw std::invalid_argument("exact_k_g: b and c must have the size of A");
  QMatrix M = -Am;
  for (Eigen::Index i = 0; i < n; ++i) M(i, i) += 1;
  const QVector y = exact_solve(M, p.b);
  Rational dc = 0;
  for (Eigen::Index i = 0; i < n; ++i) dc += p.c(i) * y(i);
  if (dc == 0)
    throw InputError(p.source_file, "plant.c", "c^T (I - A_m)^-1 b != 0 (k_g of (M4) is its inverse)",
                     "0");
  return Rational(1) / dc;
}

QVector exact_b_l1(const Problem& p) {
  const Rational kg = exact_k_g(p);
  QVector bl1 = p.b;
  for (Eigen::Index i = 0; i < bl1.size(); ++i) bl1(i) *= kg;
  return bl1;
}

L1Design L1Design::from_problem(const Problem& p) {
  L1Design d;
  const Eigen::Index n = p.n();
  d.A_m = to_double(p.A_m());
  d.b = to_double(p.b);
  d.k_m = p.k_m.size() == n ? to_double(p.k_m) : Eigen::VectorXd::Zero(n);
  const Rational kg = exact_k_g(p);
  d.k_g = to_double(kg);
  d.b_l1 = to_double(exact_b_l1(p));
  d.filter = Filter::from_spec(p.filter);
  d.rho_lo.resize(n + 1);
  d.rho_hi.resize(n + 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    d.rho_lo(i) = to_double(p.theta_lo(i));
    d.rho_hi(i) = to_double(p.theta_hi(i));
  }
  d.rho_lo(n) = to_double(p.Xi.lo);
  d.rho_hi(n) = to_double(p.Xi.hi);
  d.rho_hat0 = p.rho_hat0.size() == n + 1 ? to_double(p.rho_hat0) : Eigen::VectorXd::Zero(n + 1);
  return d;
}

L1Controller::L1Controller(L1Design design)
    : design_(std::move(design)),
      estimator_(design_.A_m, design_.b, design_.rho_lo, design_.rho_hi, design_.rho_hat0),
      filter_(design_.filter) {
  const Eigen::Index n = design_.n();
  if (design_.k_m.size() != n || design_.b_l1.size() != n)
    throw std::invalid_argument("L1Controller: k_m and b_l1 must have size n = " + std::to_string(n));
  reset();
}

void L1Controller::reset() {
  estimator_.reset();
  filter_.reset();
  k_ = 0;
  const Eigen::Index n = design_.n();
  x_prev_ = Eigen::VectorXd::Zero(n);
  x_hat_ = Eigen::VectorXd::Zero(n);
  x_id_ = Eigen::VectorXd::Zero(n);
  u_a_ = r_prev_ = eta_hat_ = v_ = 0.0;
}

double L1Controller::step(const Eigen::VectorXd& x, double r) {
  const Eigen::Index n = design_.n();
  if (x.size() != n)
    throw std::invalid_argument("L1Controller::step: x must have size " + std::to_string(n));
  if (k_ == 0) {
    x_hat_ = x;
    x_id_ = x;
  } else {
    // (M8) with ρ̂(k−1), φ(k−1) = [x(k−1); 1] — before the estimator moves to ρ̂(k).
    const double eta_prev = estimator_.eta(x_prev_);
    scratch_.noalias() = design_.A_m * x_hat_;
    x_hat_ = scratch_ + design_.b * (u_a_ + eta_prev);
    // (M9)
    scratch_.noalias() = design_.A_m * x_id_;
    x_id_ = scratch_ + design_.b_l1 * r_prev_;
    // (M5): ρ̂(k) from ρ̂(k−1), x(k−1), u_a(k−1), x(k)
    estimator_.update(x_prev_, u_a_, x);
  }
  // (M6): η̂(k) = ρ̂(k)ᵀφ(k), v(k) = k_g r(k) − η̂(k), u_a(k) = output of C at time k
  eta_hat_ = estimator_.eta(x);
  v_ = design_.k_g * r - eta_hat_;
  u_a_ = filter_.step(v_);
  x_prev_ = x;
  r_prev_ = r;
  ++k_;
  // (M3)
  return -design_.k_m.dot(x) + u_a_;
}

}  // namespace tubecert::adaptive
