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

/// A claimed facet a·x <= c as the integer row [a_1, …, a_n, c].
using IntFacet = std::vector<mpz_class>;

/// The independent check that certified_hull runs on its quickhull output, exposed so that
/// tests can hand it wrong answers. `facets` are claimed to be all the facets of the
/// n-dimensional polytope conv(rows of V listed in `points`), n = V.cols() >= 2, given as
/// distinct rows (certified_hull passes primitive, deduplicated rows, and as `points` the
/// points of its triangulation, which include every extreme point). Checks (1) every listed
/// point is on or below every facet, (2) the sets of listed points on the facets form a closed
/// face structure (face_structure_closed with d = n). These reject a missing facet, a plane
/// that is not a facet (slack, or touching a lower-dimensional face), and a listed point
/// outside. On success: the hull, with vertex_rows the listed points that are extreme (rows
/// of V). std::nullopt if a check fails; std::invalid_argument on malformed input.
std::optional<CertifiedHull> certify_hull(const QMatrix& V, const std::vector<IntFacet>& facets,
                                          const std::vector<Eigen::Index>& points);

/// The face-structure check alone (the recursive ridge argument above): `facets[f]` lists the
/// rows of V on the f-th claimed facet of a d-dimensional polytope whose points are the rows
/// of V. True iff, recursively, every claimed facet's (d−2)-dimensional intersections with the
/// others form a closed facet list of it, down to edges with exactly two end points. When
/// every claimed set is a true face (certify_hull ensures it: each is the set of points on an
/// inequality that all points satisfy), this holds iff the list is exactly the facets: a list
/// missing a facet, or with a lower-dimensional face in it, leaves some ridge unmatched. On
/// its own it is combinatorial: it rejects many wrong point sets (a vertex missing or added)
/// but accepts, e.g., the crossed quadrilateral {0,2}, {2,1}, {1,3}, {3,0} of a square.
bool face_structure_closed(const QMatrix& V, const std::vector<std::vector<Eigen::Index>>& facets, long d);

/// Vertices of the bounded, full-dimensional set {x : A x <= b}, n >= 2.
std::optional<QMatrix> certified_vertices(const QMatrix& A, const QVector& b);

}  // namespace tubecert::geometry_detail
