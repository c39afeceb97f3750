// Exact LP front end (lp.h): a floating-point simplex proposes an optimal basis that is then
// proven optimal in rational arithmetic; otherwise cddlib's GMP-rational simplex decides.
#include "tubecert/geometry/lp.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cdd_backend.h"
#include "cdd_float.h"
#include "tubecert/exact/linear_algebra.h"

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

/// A floating-point filter for "a_iᵀx <= b_i" that is never wrong when it says yes.
///
/// With u = 2⁻⁵², â, x̂, b̂ the doubles mpq_get_d gives (truncation: relative errors < u for
/// values in the normal range), ŝ = fl(Σ â_j x̂_j) and Ŝ = fl(Σ |â_j x̂_j|) by recursive
/// summation, the standard bounds give |ŝ − aᵀx| <= ((n + 3) u + O(u²)) Ŝ + n·2⁻¹⁰⁷⁴
/// (underflow) and |b̂ − b| <= u |b̂| (1 + O(u)). So b̂ − ŝ > 4 (n + 4) u (Ŝ + |b̂|) + n·2⁻¹⁰⁰⁰
/// proves b − aᵀx > 0. Inputs outside [2⁻¹⁰⁰⁰, 2¹⁰⁰⁰] in magnitude (other than 0) are not
/// filtered.
class RowFilter {
 public:
  explicit RowFilter(const QVector& x) : xd_(static_cast<std::size_t>(x.size())) {
    ok_ = true;
    for (Eigen::Index j = 0; j < x.size(); ++j) ok_ = ok_ && convert(x(j), xd_[static_cast<std::size_t>(j)]);
  }
  bool clearly_satisfied(const QMatrix& A, const QVector& b, Eigen::Index i) const {
    if (!ok_) return false;
    const std::size_t n = xd_.size();
    double bd, s = 0, S = 0;
    if (!convert(b(i), bd)) return false;
    for (std::size_t j = 0; j < n; ++j) {
      double a;
      if (!convert(A(i, static_cast<Eigen::Index>(j)), a)) return false;
      const double p = a * xd_[j];
      s += p;
      S += std::fabs(p);
    }
    if (!std::isfinite(s) || !std::isfinite(S) || S > kBig) return false;
    const double u = std::ldexp(1.0, -52);
    const double margin = 4.0 * static_cast<double>(n + 4) * u * (S + std::fabs(bd)) + static_cast<double>(n) * std::ldexp(1.0, -1000);
    return bd - s > margin;
  }

 private:
  static constexpr double kBig = 0x1p1000;
  static bool convert(const Rational& q, double& out) {
    if (sgn(q) == 0) {
      out = 0;
      return true;
    }
    out = mpq_get_d(q.get_mpq_t());
    const double m = std::fabs(out);
    return std::isfinite(out) && m >= 0x1p-1000 && m <= kBig;
  }
  std::vector<double> xd_;
  bool ok_ = true;
};

/// Fast path: a floating-point LP proposes an optimal basis; it is accepted only if it is
/// proven optimal exactly: x = A_B⁻¹ b_B satisfies every row (primal feasible) and
/// y = A_B⁻ᵀ c >= 0 (dual feasible), so cᵀx = b_Bᵀy is the optimum (weak duality).
bool certified_optimum(const QMatrix& A, const QVector& b, const QVector& c, LpResult& out) {
  const Eigen::Index n = A.cols();
  std::vector<Eigen::Index> tight;
  if (!geometry_detail::float_lp_basis(A, b, c, tight)) return false;
  if (static_cast<Eigen::Index>(tight.size()) != n) return false;
  QMatrix AB(n, n);
  QVector bB(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    AB.row(k) = A.row(tight[static_cast<std::size_t>(k)]);
    bB(k) = b(tight[static_cast<std::size_t>(k)]);
  }
  std::optional<QVector> xs = exact::solve_square(AB, bB);
  if (!xs) return false;
  std::optional<QVector> ys = exact::solve_square(AB.transpose(), c);
  if (!ys) return false;
  QVector x = std::move(*xs);
  const QVector y = std::move(*ys);
  for (Eigen::Index k = 0; k < n; ++k)
    if (sgn(y(k)) < 0) return false;
  // Primal feasibility of every row; rows that a rigorous floating-point filter proves
  // satisfied skip the rational arithmetic.
  const RowFilter filter(x);
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    if (filter.clearly_satisfied(A, b, i)) continue;
    Rational s = 0;
    for (Eigen::Index j = 0; j < n; ++j) s += A(i, j) * x(j);
    if (s > b(i)) return false;
  }
  out.status = LpResult::Status::Optimal;
  out.x = std::move(x);
  out.value = 0;
  for (Eigen::Index j = 0; j < n; ++j) out.value += c(j) * out.x(j);
  return true;
}

}  // namespace

LpResult lp_maximize(const QMatrix& A_in, const QVector& b_in, const QVector& c_in) {
  check_sizes(A_in, b_in, c_in, "lp_maximize");
  // GMP needs canonical operands; mpq_class(p, q) does not reduce.
  const QMatrix A = exact::canonical(A_in);
  const QVector b = exact::canonical(b_in), c = exact::canonical(c_in);
  const Eigen::Index n = A.cols();
  if (A.rows() == 0) {
    LpResult r;
    r.x = QVector::Zero(n);
    r.status = is_zero(c) ? LpResult::Status::Optimal : LpResult::Status::Unbounded;
    r.value = 0;
    return r;
  }
  LpResult fast;
  if (certified_optimum(A, b, c, fast)) return fast;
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
