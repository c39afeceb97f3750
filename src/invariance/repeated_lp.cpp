// Exact maxima of many objectives over one polytope, by a warm-started floating-point simplex
// whose final basis is proven exactly (repeated_lp.h).
#include "invariance/repeated_lp.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/filtered_rows.h"

namespace tubecert::invariance_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxPivots = 400;
constexpr int kDantzigPivots = 40;  // then Bland's rule (smallest row index), which cannot cycle
// Tolerances of the floating-point walk only (it proposes, the exact check decides).
constexpr double kDualTol = 1e-12;
constexpr double kPivotTol = 1e-11;
constexpr double kTieTol = 1e-12;

}  // namespace

RepeatedLp::RepeatedLp(const QMatrix& L, const QVector& b)
    : L_(exact::canonical(L)), b_(exact::canonical(b)), Ld_(to_double(L_)), bd_(to_double(b_)) {
  if (b.size() != L.rows() || L.cols() == 0) throw std::invalid_argument("RepeatedLp: L and b do not match");
  absLd_ = Ld_.cwiseAbs();
  float_ok_ = Ld_.allFinite() && bd_.allFinite();
}

void RepeatedLp::seed(const QVector& z) {
  const Eigen::Index R = L_.rows(), d = L_.cols();
  if (!float_ok_ || z.size() != d) return;
  std::vector<Eigen::Index> chosen;
  Eigen::MatrixXd M(0, d);
  for (Eigen::Index i = 0; i < R && static_cast<Eigen::Index>(chosen.size()) < d; ++i) {
    Rational s = 0;
    for (Eigen::Index j = 0; j < d; ++j)
      if (sgn(L_(i, j)) != 0) s += L_(i, j) * z(j);
    if (s != b_(i)) continue;
    Eigen::MatrixXd M2(M.rows() + 1, d);
    M2.topRows(M.rows()) = M;
    M2.row(M.rows()) = Ld_.row(i);
    if (Eigen::FullPivLU<Eigen::MatrixXd>(M2).rank() > M.rows()) {
      M = M2;
      chosen.push_back(i);
    }
  }
  if (static_cast<Eigen::Index>(chosen.size()) == d) basis_ = std::move(chosen);
}

bool RepeatedLp::walk(const Eigen::VectorXd& c) {
  const Eigen::Index R = Ld_.rows(), d = Ld_.cols();
  std::vector<char> in_basis(static_cast<std::size_t>(R), 0);
  for (Eigen::Index i : basis_) in_basis[static_cast<std::size_t>(i)] = 1;
  Eigen::MatrixXd LB(d, d);
  Eigen::VectorXd bB(d);
  for (int iter = 0; iter < kMaxPivots; ++iter) {
    for (Eigen::Index k = 0; k < d; ++k) {
      LB.row(k) = Ld_.row(basis_[static_cast<std::size_t>(k)]);
      bB(k) = bd_(basis_[static_cast<std::size_t>(k)]);
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(LB);
    if (!lu.isInvertible()) return false;
    const Eigen::MatrixXd inv = lu.inverse();
    const Eigen::VectorXd z = inv * bB;
    const Eigen::VectorXd y = inv.transpose() * c;
    if (!z.allFinite() || !y.allFinite()) return false;
    // Leaving row: a negative multiplier (the most negative, later the lowest row index).
    const double ytol = kDualTol * (1 + y.cwiseAbs().maxCoeff());
    const bool bland = iter >= kDantzigPivots;
    Eigen::Index k = -1;
    for (Eigen::Index q = 0; q < d; ++q) {
      if (y(q) >= -ytol) continue;
      if (k < 0 || (bland ? basis_[static_cast<std::size_t>(q)] < basis_[static_cast<std::size_t>(k)] : y(q) < y(k))) k = q;
    }
    if (k < 0) return true;  // optimal in floating point
    // Move along the edge that leaves row k: L_B dz = −e_k, so cᵀdz = −y_k > 0.
    const Eigen::VectorXd dz = -inv.col(k);
    const Eigen::VectorXd adz = dz.cwiseAbs();
    Eigen::Index enter = -1;
    double best = kInf, best_a = 0;
    for (Eigen::Index i = 0; i < R; ++i) {
      if (in_basis[static_cast<std::size_t>(i)]) continue;
      const double a = Ld_.row(i).dot(dz);
      if (!(a > kPivotTol * absLd_.row(i).dot(adz))) continue;
      const double slack = std::max(0.0, bd_(i) - Ld_.row(i).dot(z));
      const double step = slack / a;
      const double tie = kTieTol * (1 + best);
      if (enter < 0 || step < best - tie) {
        best = step;
        best_a = a;
        enter = i;
      } else if (step <= best + tie && (bland ? i < enter : a > best_a)) {
        best = std::min(best, step);
        best_a = a;
        enter = i;
      }
    }
    if (enter < 0) return false;  // unbounded in floating point: not for a polytope
    in_basis[static_cast<std::size_t>(basis_[static_cast<std::size_t>(k)])] = 0;
    in_basis[static_cast<std::size_t>(enter)] = 1;
    basis_[static_cast<std::size_t>(k)] = enter;
    ++stats_.pivots;
  }
  return false;
}

const RepeatedLp::Basis& RepeatedLp::exact_basis(const std::vector<Eigen::Index>& rows) {
  auto [it, inserted] = cache_.try_emplace(rows);
  Basis& B = it->second;
  if (!inserted) return B;
  ++stats_.bases;
  const Eigen::Index R = L_.rows(), d = L_.cols();
  QMatrix LB(d, d);
  QVector bB(d);
  for (Eigen::Index k = 0; k < d; ++k) {
    LB.row(k) = L_.row(rows[static_cast<std::size_t>(k)]);
    bB(k) = b_(rows[static_cast<std::size_t>(k)]);
  }
  std::optional<QMatrix> inv = exact::inverse(LB);
  if (!inv) return B;
  B.inverse = std::move(*inv);
  B.z = B.inverse * bB;
  // Every row at z: the basis rows hold with equality by construction; for the others the
  // bound of geometry/filtered_rows.h (row [L̃_i], b̃_i at z̃ with radius 2u|z̃| + 2⁻¹⁰²²,
  // dimension d: E = c·(|b̃| + |L̃_i|ᵀ|z̃|) + (1 + c)·|L̃_i|ᵀr + (d + 1)·2⁻¹⁰²², c = 2(d + 4)u)
  // proves b_i − L_i z >= 0 when s >= E, and the exact product decides the rest.
  Eigen::VectorXd zd(d), rz(d);
  for (Eigen::Index j = 0; j < d; ++j) {
    zd(j) = to_double(B.z(j));
    if (!std::isfinite(zd(j))) return B;
    rz(j) = 2 * kUnitRoundoff * std::abs(zd(j)) + kUnderflowFloor;
  }
  const Eigen::VectorXd azd = zd.cwiseAbs();
  const double dd = static_cast<double>(d);
  const double c = 2.0 * (dd + 4) * kUnitRoundoff;
  const double floor = (dd + 1) * kUnderflowFloor;
  std::vector<char> in_basis(static_cast<std::size_t>(R), 0);
  for (Eigen::Index i : rows) in_basis[static_cast<std::size_t>(i)] = 1;
  for (Eigen::Index i = 0; i < R; ++i) {
    if (in_basis[static_cast<std::size_t>(i)]) continue;
    double s = bd_(i), S = std::abs(bd_(i)), T = 0;
    for (Eigen::Index j = 0; j < d; ++j) {
      s -= Ld_(i, j) * zd(j);
      S += absLd_(i, j) * azd(j);
      T += absLd_(i, j) * rz(j);
    }
    const double e = c * S + (1 + c) * T + floor;
    if (std::isfinite(s) && std::isfinite(e) && s >= e) continue;
    Rational lhs = 0;
    for (Eigen::Index j = 0; j < d; ++j)
      if (sgn(L_(i, j)) != 0) lhs += L_(i, j) * B.z(j);
    if (lhs > b_(i)) return B;
  }
  B.ok = true;
  return B;
}

std::optional<Rational> RepeatedLp::maximize(const QVector& c) {
  const Eigen::Index d = L_.cols();
  if (c.size() != d) throw std::invalid_argument("RepeatedLp::maximize: the objective has the wrong size");
  const Eigen::VectorXd cd = to_double(c);
  if (!float_ok_ || basis_.empty() || !cd.allFinite()) {
    ++stats_.unproven;
    return std::nullopt;
  }
  const std::vector<Eigen::Index> start = basis_;
  if (!walk(cd)) {
    basis_ = start;
    ++stats_.unproven;
    return std::nullopt;
  }
  std::vector<Eigen::Index> sorted = basis_;
  std::sort(sorted.begin(), sorted.end());
  const Basis& B = exact_basis(sorted);
  if (!B.ok) {
    ++stats_.unproven;
    return std::nullopt;
  }
  // Dual feasibility: y = L_B⁻ᵀ c >= 0, i.e. y_k = Σ_j (L_B⁻¹)_jk c_j.
  for (Eigen::Index k = 0; k < d; ++k) {
    Rational y = 0;
    for (Eigen::Index j = 0; j < d; ++j)
      if (sgn(c(j)) != 0) y += B.inverse(j, k) * c(j);
    if (y < 0) {
      ++stats_.unproven;
      return std::nullopt;
    }
  }
  Rational value = 0;
  for (Eigen::Index j = 0; j < d; ++j)
    if (sgn(c(j)) != 0) value += c(j) * B.z(j);
  ++stats_.proven;
  return value;
}

}  // namespace tubecert::invariance_detail
