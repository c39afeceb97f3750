// Internal: exact linear algebra and canonical forms for Polytope in dimension >= 3 (and the
// shared helpers used in every dimension).
#pragma once

#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert::geometry_detail {

/// Rank of M, exactly (Gaussian elimination over Q).
Eigen::Index exact_rank(QMatrix M);

/// Brings the consistent system E x = f to reduced row echelon form in place, dropping zero
/// rows; returns the pivot column of each remaining row.
std::vector<Eigen::Index> rref(QMatrix& E, QVector& f);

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
