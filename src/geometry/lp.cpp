// Exact LP front end (lp.h) over cddlib's GMP-rational simplex.
#include "tubecert/geometry/lp.h"

#include <stdexcept>
#include <string>

#include "cdd_backend.h"

namespace tubecert {

namespace {

void check_sizes(const QMatrix& A, const QVector& b, const QVector& c, const char* who) {
  if (A.cols() == 0) throw std::invalid_argument(std::string(who) + ": the LP needs at least one variable");
  if (b.size() != A.rows())
    throw std::invalid_argument(std::string(who) + ": b has " + std::to_string(b.size()) + " entries, A has " +
                                std::to_string(A.rows()) + " rows");
  if (c.size() != A.cols())
    throw std::invalid_argument(std::string(who) + ": c has " + std::to_string(c.size()) + " entries, A has " +
                                std::to_string(A.cols()) + " columns");
}

bool is_zero(const QVector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (sgn(v(i)) != 0) return false;
  return true;
}

/// Exact post-check of an optimal point (guards against misuse of the cddlib interface).
void verify_point(const QMatrix& A, const QVector& b, const QVector& x) {
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    Rational s = 0;
    for (Eigen::Index j = 0; j < A.cols(); ++j) s += A(i, j) * x(j);
    if (s > b(i)) throw std::logic_error("lp: cddlib returned an infeasible point");
  }
}

template <class M>
M canon(M m) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j).canonicalize();
  return m;
}

}  // namespace

LpResult lp_maximize(const QMatrix& A_in, const QVector& b_in, const QVector& c_in) {
  check_sizes(A_in, b_in, c_in, "lp_maximize");
  // GMP needs canonical operands; mpq_class(p, q) does not reduce.
  const QMatrix A = canon(A_in);
  const QVector b = canon(b_in), c = canon(c_in);
  const Eigen::Index n = A.cols();
  if (A.rows() == 0) {
    LpResult r;
    r.x = QVector::Zero(n);
    r.status = is_zero(c) ? LpResult::Status::Optimal : LpResult::Status::Unbounded;
    r.value = 0;
    return r;
  }
  LpResult r = geometry_detail::cdd_lp_maximize(A, b, c);
  if (r.status == LpResult::Status::Unbounded) {
    // Dual infeasibility alone does not prove primal feasibility: decide it separately.
    LpResult feas = geometry_detail::cdd_lp_maximize(A, b, QVector::Zero(n));
    if (feas.status != LpResult::Status::Optimal) {
      r.status = LpResult::Status::Infeasible;
      r.x.resize(0);
    } else {
      verify_point(A, b, feas.x);
      r.x = feas.x;
    }
    r.value = 0;
  } else if (r.status == LpResult::Status::Optimal) {
    verify_point(A, b, r.x);
    Rational v = 0;
    for (Eigen::Index j = 0; j < n; ++j) v += c(j) * r.x(j);
    if (v != r.value) throw std::logic_error("lp_maximize: cddlib's optimal value does not match its point");
  }
  return r;
}

LpResult lp_minimize(const QMatrix& A, const QVector& b, const QVector& c) {
  check_sizes(A, b, c, "lp_minimize");
  QVector neg = -c;
  LpResult r = lp_maximize(A, b, neg);
  if (r.status == LpResult::Status::Optimal) r.value = -r.value;
  return r;
}

bool lp_feasible(const QMatrix& A, const QVector& b) {
  if (A.cols() == 0) throw std::invalid_argument("lp_feasible: the LP needs at least one variable");
  return lp_maximize(A, b, QVector::Zero(A.cols())).status != LpResult::Status::Infeasible;
}

}  // namespace tubecert
