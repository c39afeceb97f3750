// Internal: exact vertex and facet enumeration in dimension >= 2, faster than cddlib's
// double description in GMP rationals (which slows down badly with big rationals and with many
// non-extreme points, e.g. the candidate sums of an n-D Minkowski sum).
//   * certified_hull: quickhull (Barber, Dobkin, Huhdanpaa) with a triangulated boundary, in
//     integer homogeneous arithmetic: every predicate is the exact sign of an integer
//     expression, so degenerate input (coplanar or collinear points, non-simplicial facets) is
//     handled exactly: a point is added only when it is strictly beyond some boundary simplex,
//     and coplanar simplices are merged into facets at the end. The result is then checked
//     independently: every used point on or below every facet, and the face structure closed
//     (every facet's ridges, every ridge's sub-faces, ... down to edges with two end points,
//     found among intersections of the facets — a proper subset of the facets of a polytope
//     always leaves some ridge unmatched, since its facet graph is connected).
//   * certified_vertices: an interior point x0 by one exact LP, then the facets of the polar
//     set conv{a_i / (b_i − a_iᵀx0)} by certified_hull; each facet is a vertex.
// They return std::nullopt for input they do not handle (lower-dimensional, empty or
// unbounded sets, or a failed check); the caller then uses exact cddlib.
#pragma once

#include <optional>
#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert::geometry_detail {

struct CertifiedHull {
  QMatrix A;                               // facets A x <= b (primitive integer rows)
  QVector b;
  std::vector<Eigen::Index> vertex_rows;   // rows of the input that are extreme points
};

/// Facets of conv(rows of V) (distinct points, full-dimensional in Rⁿ, n >= 2).
std::optional<CertifiedHull> certified_hull(const QMatrix& V);

/// Vertices of the bounded, full-dimensional set {x : A x <= b}, n >= 2.
std::optional<QMatrix> certified_vertices(const QMatrix& A, const QVector& b);

}  // namespace tubecert::geometry_detail
