// Certified floating-point membership filter (include/tubecert/geometry/filtered_rows.h).
#include "tubecert/geometry/filtered_rows.h"

#include <cmath>
#include <stdexcept>

namespace tubecert {

FilteredRows::FilteredRows(const Polytope& P) : A_(P.A_double()), b_(P.b_double()) { absA_ = A_.cwiseAbs(); }

FilteredRows::Margin FilteredRows::margin(const Eigen::VectorXd& y, const Eigen::VectorXd& r) const {
  const Eigen::Index n = A_.cols();
  if (y.size() != n || (r.size() != 0 && r.size() != n))
    throw std::invalid_argument("FilteredRows::margin: the point's size is not the set's dimension");
  const double c = 2.0 * static_cast<double>(n + 4) * kUnitRoundoff;
  const double floor = static_cast<double>(n + 1) * kUnderflowFloor;
  const Eigen::VectorXd ay = y.cwiseAbs();
  Margin m;
  for (Eigen::Index i = 0; i < A_.rows(); ++i) {
    const double s = b_(i) - A_.row(i).dot(y);
    double e = c * (std::abs(b_(i)) + absA_.row(i).dot(ay)) + floor;
    if (r.size() != 0) e += (1 + 4 * kUnitRoundoff) * absA_.row(i).dot(r);
    if (m.row < 0 || s < m.estimate) {
      m.estimate = s;
      m.row = i;
    }
    const double lo = s - e, hi = s + e;
    if (i == 0 || lo < m.lo) m.lo = lo;
    if (i == 0 || hi < m.hi) m.hi = hi;
  }
  if (A_.rows() == 0) m.lo = m.hi = m.estimate = INFINITY;  // R^n
  if (!std::isfinite(m.estimate) && A_.rows() != 0) m.lo = -INFINITY, m.hi = INFINITY;  // overflow: undecided
  return m;
}

}  // namespace tubecert
