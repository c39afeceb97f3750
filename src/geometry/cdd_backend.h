// Internal: thin exact wrappers around cddlib (GMP rationals). Not a public header; cddlib's
// own headers are included only in cdd_backend.cpp.
//
// Every call takes a process-wide mutex (cdd_mutex()): cddlib keeps global state
// (dd_set_global_constants(), statistics counters), so calls are serialised.
#pragma once

#include <mutex>

#include "tubecert/geometry/lp.h"
#include "tubecert/geometry/rational.h"

namespace tubecert::geometry_detail {

/// The mutex serialising all cddlib calls in the library (also for other modules' use).
std::mutex& cdd_mutex();
/// Calls dd_set_global_constants() exactly once (thread-safe).
void ensure_cdd_initialised();

/// Vertex enumeration of {x : A x <= b} by the double description method.
struct CddVertices {
  QMatrix vertices;        // one per row (not sorted); 0 rows if the set is empty
  bool unbounded = false;  // the set is non-empty and has a ray or a line
};
CddVertices cdd_h_to_v(const QMatrix& A, const QVector& b);

/// Facet enumeration of conv(rows of V) (V non-empty) by the double description method.
/// Returns the facets `A x <= b` (irredundant) and the affine hull `E x = f` (cdd's
/// linearity rows; a basis, not yet in echelon form). Trivial rows 0 <= c are dropped.
struct CddFacets {
  QMatrix A;
  QVector b;
  QMatrix E;
  QVector f;
};
CddFacets cdd_v_to_h(const QMatrix& V);

/// max cᵀx s.t. A x <= b through cddlib's exact LP (dual simplex, then criss-cross).
LpResult cdd_lp_maximize(const QMatrix& A, const QVector& b, const QVector& c);

}  // namespace tubecert::geometry_detail
