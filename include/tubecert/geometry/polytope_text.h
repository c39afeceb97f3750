// Short human-readable descriptions of exact vectors and polytopes, for reports and messages.
#pragma once

#include <string>

#include "tubecert/geometry/polytope.h"

namespace tubecert {

/// "[v1, v2, …]" with each entry as a decimal of at most `digits` significant digits.
std::string vector_text(const QVector& v, int digits = 6);

/// The bounding box "[lo1, hi1] x [lo2, hi2] …" of P (decimals), or "empty".
std::string box_text(const Polytope& P, int digits = 6);

}  // namespace tubecert
