#include "tubecert/geometry/polytope_text.h"

namespace tubecert {

std::string vector_text(const QVector& v, int digits) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + to_decimal_string(v(i), digits);
  return s + "]";
}

std::string inequality_text(const QVector& a, const Rational& b, const std::string& var, int digits) {
  std::string s;
  const bool scalar = a.size() == 1;
  for (Eigen::Index j = 0; j < a.size(); ++j) {
    if (a(j) == 0) continue;
    const bool negative = a(j) < 0;
    const Rational m = negative ? Rational(-a(j)) : a(j);
    s += s.empty() ? (negative ? "−" : "") : (negative ? " − " : " + ");
    if (m != 1) s += to_decimal_string(m, digits) + " ";
    s += var + (scalar ? std::string() : std::to_string(j + 1));
  }
  if (s.empty()) s = "0";
  return s + " ≤ " + to_decimal_string(b, digits);
}

std::string row_inequality_text(const Polytope& P, Eigen::Index i, const std::string& var, int digits) {
  return inequality_text(P.A().row(i).transpose(), P.b()(i), var, digits);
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
