#include "tubecert/geometry/polytope_text.h"

namespace tubecert {

std::string vector_text(const QVector& v, int digits) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + to_decimal_string(v(i), digits);
  return s + "]";
}

std::string box_text(const Polytope& P, int digits) {
  if (P.is_empty()) return "empty";
  auto [lo, hi] = P.bounding_box();
  std::string s;
  for (Eigen::Index i = 0; i < lo.size(); ++i)
    s += (i ? " x " : "") + std::string("[") + to_decimal_string(lo(i), digits) + ", " +
         to_decimal_string(hi(i), digits) + "]";
  return s;
}

}  // namespace tubecert
