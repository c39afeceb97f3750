// Certified floating-point membership filter (include/tubecert/geometry/filtered_rows.h).
#include "tubecert/geometry/filtered_rows.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tubecert {

FilteredRows::FilteredRows(const Polytope& P) : A_(P.A_double()), b_(P.b_double()) { absA_ = A_.cwiseAbs(); }

FilteredRows::Margin FilteredRows::margin(const Eigen::VectorXd& y, const Eigen::VectorXd& r) const {
  const Eigen::Index n = A_.cols();
  if (y.size() != n || (r.size() != 0 && r.size() != n))
    throw std::invalid_argument("FilteredRows::margin: the point's size is not the set's dimension");
  const double c = 2.0 * static_cast<double>(n + 4) * kUnitRoundoff;
  const double floor = static_cast<double>(n + 1) * kUnderflowFloor;
  Margin m;
  if (A_.rows() == 0) {  // R^n
    m.lo = m.hi = m.estimate = INFINITY;
    return m;
  }
  m.lo = m.hi = m.estimate = INFINITY;
  for (Eigen::Index i = 0; i < A_.rows(); ++i) {
    const double s = b_(i) - A_.row(i).dot(y);
    double e = c * (std::abs(b_(i)) + absA_.row(i).dot(y.cwiseAbs())) + floor;
    // The point's radius enters through |a|ᵀr, itself computed in floating point: (1 + c)
    // covers that computation's own rounding on top of the (1 + u) of rounding a to ã.
    if (r.size() != 0) e += (1 + c) * absA_.row(i).dot(r);
    // Overflow or a non-finite radius (inf − inf, 0·inf give NaN): nothing can be decided,
    // and a NaN row must not be skipped by the minima below.
    if (!std::isfinite(s) || !std::isfinite(e)) {
      m.lo = -INFINITY;
      m.hi = INFINITY;
      m.row = -1;
      m.estimate = std::numeric_limits<double>::quiet_NaN();
      return m;
    }
    if (s < m.estimate) {
      m.estimate = s;
      m.row = i;
    }
    m.lo = std::min(m.lo, s - e);
    m.hi = std::min(m.hi, s + e);
  }
  return m;
}

FilteredDecision filtered_contains(const Polytope& P, const FilteredRows& F, const Eigen::VectorXd& y) {
  if (!y.allFinite()) return {false, true};
  const FilteredRows::Margin m = F.margin(y);
  if (m.decided()) return {m.proves_inside(), true};
  return {P.contains(from_double(y)), false};
}

FilteredDecision filtered_contains_exact(const Polytope& P, const FilteredRows& F, const QVector& q) {
  const Eigen::VectorXd y = to_double(q);
  if (y.allFinite()) {
    const Eigen::VectorXd r = y.cwiseAbs() * kUnitRoundoff + Eigen::VectorXd::Constant(y.size(), kUnderflowFloor);
    const FilteredRows::Margin m = F.margin(y, r);
    if (m.decided()) return {m.proves_inside(), true};
  }
  return {P.contains(q), false};
}

}  // namespace tubecert
