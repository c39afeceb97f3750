// Internal: canonical forms of polytopes (H-representations, sorted vertex lists), affine
// dimension and exact volume, used in every dimension. The exact linear algebra they rest on
// (rank, RREF, determinants, solves) lives in tubecert/exact/linear_algebra.h; exact_rank and
// rref are re-exported here under their old names.
#pragma once

#include <utility>
#include <vector>

#include "tubecert/exact/linear_algebra.h"
#include "tubecert/geometry/rational.h"

namespace tubecert::geometry_detail {

/// Rank of M, exactly: exact::rank.
inline Eigen::Index exact_rank(QMatrix M) { return exact::rank(std::move(M)); }

/// RREF of the consistent system E x = f in place, zero rows dropped: exact::rref.
using exact::rref;

/// Lexicographic order on rows (then on the right-hand side when given).
bool row_less(const QMatrix& M, Eigen::Index i, Eigen::Index j);

/// Sorts the rows of V lexicographically and removes duplicates.
QMatrix sorted_unique_rows(const QMatrix& V);

/// Canonical H-representation from facets (A x <= b) and an affine hull (E x = f) of a
/// non-empty set: E to RREF, facet normals reduced to zero in the pivot columns and scaled to
/// max-norm 1, duplicates and trivial rows dropped, facets sorted lexicographically; the
/// output stacks the equality pairs (e, f), (−e, −f) first. Sets n_eq.
void canonical_h(const QMatrix& A, const QVector& b, QMatrix E, QVector f, QMatrix& outA, QVector& outb,
                 Eigen::Index& n_eq);

/// Affine dimension of conv(rows of V) (−1 if V has no rows).
int affine_dimension(const QMatrix& V);

/// Exact volume of a full-dimensional polytope (n >= 1) given its vertices and its facet
/// rows (A x <= b, facets only), by a pulling triangulation of the boundary.
Rational volume_nd(const QMatrix& V, const QMatrix& A, const QVector& b);

}  // namespace tubecert::geometry_detail
