// Short human-readable descriptions of exact vectors and polytopes, for reports and messages.
#pragma once

#include <string>

#include "tubecert/geometry/polytope.h"

namespace tubecert {

/// "[v1, v2, …]" with each entry as a decimal of at most `digits` significant digits.
std::string vector_text(const QVector& v, int digits = 6);

/// A row a·x <= b written as the inequality a user reads ("x2 ≤ 2", "−x1 ≤ 0.6",
/// "x1 − 0.25 x2 ≤ 0.75"; `var` names the coordinates: "x" gives x1, x2, …; "u" for an input
/// interval gives u). Decimals of at most `digits` significant digits.
std::string inequality_text(const QVector& a, const Rational& b, const std::string& var = "x", int digits = 6);

/// Row i of P's canonical H-form as inequality_text.
std::string row_inequality_text(const Polytope& P, Eigen::Index i, const std::string& var = "x", int digits = 6);

/// The bounding box "[lo1, hi1] x [lo2, hi2] …" of P (decimals), or "empty".
std::string box_text(const Polytope& P, int digits = 6);

}  // namespace tubecert
