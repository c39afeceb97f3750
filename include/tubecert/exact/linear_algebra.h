// Exact linear algebra over the rationals and the integers: the one implementation of
// elimination (rank, reduced row echelon form, determinant, square solves), fraction-free
// (Bareiss) elimination on integer matrices, and canonicalisation of rational entries.
//
// Conventions:
// - Every function here is exact: no tolerance, decisions use only signs of exact numbers.
// - Rational inputs must be canonical (reduced, positive denominator; GMP's arithmetic and
//   equality assume it). canonical() makes them so; mpq_class(p, q) alone does not.
// - Pivoting takes the first non-zero entry of a column (rows in order), so results that are
//   not unique (the permutation behind an echelon form) are deterministic.
// - Matrices may have zero rows or zero columns: rank 0, det of the 0×0 matrix is 1.
#pragma once

#include <gmpxx.h>

#include <optional>
#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert::exact {

// ---- canonicalisation ----------------------------------------------------------------------

/// A copy of the Eigen matrix or vector m with every entry canonicalised (reduced fraction,
/// positive denominator). Use on every rational entering through a public API.
template <class M>
M canonical(M m) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j).canonicalize();
  return m;
}

/// The canonical form of q.
inline Rational canonical(Rational q) {
  q.canonicalize();
  return q;
}

// ---- elimination over Q ----------------------------------------------------------------------

/// The outcome of eliminate(): pivot column of each pivot row (rows 0..rank−1 of the result)
/// and the sign (+1 or −1) of the row permutation applied.
struct Elimination {
  std::vector<Eigen::Index> pivots;
  int permutation_sign = 1;
  Eigen::Index rank() const { return static_cast<Eigen::Index>(pivots.size()); }
};

/// How far eliminate() goes.
enum class EliminationForm {
  kEchelon,  ///< zeros below each pivot only (Gaussian elimination); pivots not scaled
  kReduced,  ///< zeros above and below each pivot, pivots scaled to 1 (Gauss–Jordan, RREF)
};

/// The one elimination kernel over Q. Works column by column on M in place, taking as pivot
/// the first row (at or below the current pivot row) with a non-zero entry, swapping it up and
/// clearing the column in the other rows as `form` says. The overloads with a right-hand side
/// apply every row operation to it too (it must have M.rows() rows; std::invalid_argument
/// otherwise). Afterwards rows rank()..M.rows()−1 of M are zero; M is not resized.
Elimination eliminate(QMatrix& M, EliminationForm form);
Elimination eliminate(QMatrix& M, QVector& rhs, EliminationForm form);
Elimination eliminate(QMatrix& M, QMatrix& rhs, EliminationForm form);

/// Rank of M.
Eigen::Index rank(QMatrix M);

/// Brings the system E x = f to reduced row echelon form in place and drops the zero rows;
/// returns the pivot column of each remaining row. Throws std::logic_error if the system is
/// inconsistent (a zero row with a non-zero right-hand side). f.size() must equal E.rows().
std::vector<Eigen::Index> rref(QMatrix& E, QVector& f);

/// Determinant of the square matrix M (std::invalid_argument otherwise); 1 for 0×0.
Rational determinant(QMatrix M);

/// The solution z of M z = r for square M, or std::nullopt if M is singular.
/// std::invalid_argument if M is not square or r does not have M.rows() entries.
std::optional<QVector> solve_square(QMatrix M, QVector r);

/// The inverse of the square matrix M, or std::nullopt if M is singular.
std::optional<QMatrix> inverse(const QMatrix& M);

// ---- fraction-free elimination over Z (Bareiss) ------------------------------------------------

/// A dense integer matrix as a list of rows (all rows of one length).
using IntRow = std::vector<mpz_class>;
using IntMatrix = std::vector<IntRow>;

/// Bareiss' fraction-free elimination in place: for each pivot step k (pivot in row k, column
/// c_k, first non-zero entry of the column at or below row k), rows below are replaced by
/// (M_ij M_kc − M_ic M_kj) / p_{k−1} with p the previous pivot (p_{−1} = 1); every division is
/// exact and every entry stays a minor of the input. Entries below the pivots are set to 0.
/// Returns the rank and sets *permutation_sign (if given) to the sign of the row swaps.
long bareiss_eliminate(IntMatrix& M, int* permutation_sign = nullptr);

/// Rank of the integer matrix M by Bareiss elimination (0 for no rows).
long bareiss_rank(IntMatrix M);

/// Determinant of the square integer matrix M by Bareiss elimination (1 for 0×0).
/// std::invalid_argument if M is not square.
mpz_class bareiss_determinant(IntMatrix M);

}  // namespace tubecert::exact
