// Internal: cddlib's LP in floating point (the ddf_* API in libcddgmp), used only to
// *propose* an optimal basis that lp.cpp then certifies exactly (primal and dual feasibility
// in rational arithmetic). Nothing computed here is trusted.
#pragma once

#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert::geometry_detail {

/// Solves max cᵀx s.t. A x <= b in double precision. On an optimal outcome returns true and
/// the rows (0-based) that cddlib's final basis holds tight; false otherwise.
bool float_lp_basis(const QMatrix& A, const QVector& b, const QVector& c, std::vector<Eigen::Index>& tight_rows);

}  // namespace tubecert::geometry_detail
