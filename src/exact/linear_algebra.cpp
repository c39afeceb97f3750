// Exact elimination over Q and Z (see tubecert/exact/linear_algebra.h).
#include "tubecert/exact/linear_algebra.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace tubecert::exact {

namespace {

// Row operations on the optional right-hand side: none, a vector or a matrix.
struct NoRhs {
  void swap_rows(Eigen::Index, Eigen::Index) {}
  void scale_row(Eigen::Index, const Rational&) {}
  void sub_row(Eigen::Index, const Rational&, Eigen::Index) {}
};

template <class V>
struct RhsRef {
  V& v;
  void swap_rows(Eigen::Index p, Eigen::Index r) { v.row(p).swap(v.row(r)); }
  void scale_row(Eigen::Index r, const Rational& s) {
    for (Eigen::Index j = 0; j < v.cols(); ++j) v(r, j) *= s;
  }
  // row i −= factor · row r
  void sub_row(Eigen::Index i, const Rational& factor, Eigen::Index r) {
    for (Eigen::Index j = 0; j < v.cols(); ++j) v(i, j) -= factor * v(r, j);
  }
};

template <class Rhs>
Elimination eliminate_impl(QMatrix& M, Rhs rhs, EliminationForm form) {
  const Eigen::Index rows = M.rows(), cols = M.cols();
  Elimination e;
  Eigen::Index r = 0;
  for (Eigen::Index c = 0; c < cols && r < rows; ++c) {
    Eigen::Index p = r;
    while (p < rows && sgn(M(p, c)) == 0) ++p;
    if (p == rows) continue;
    if (p != r) {
      M.row(p).swap(M.row(r));
      rhs.swap_rows(p, r);
      e.permutation_sign = -e.permutation_sign;
    }
    if (form == EliminationForm::kEchelon) {
      for (Eigen::Index i = r + 1; i < rows; ++i) {
        if (sgn(M(i, c)) == 0) continue;
        const Rational factor = M(i, c) / M(r, c);
        for (Eigen::Index j = c; j < cols; ++j) M(i, j) -= factor * M(r, j);
        rhs.sub_row(i, factor, r);
      }
    } else {
      const Rational inv = 1 / M(r, c);
      for (Eigen::Index j = c; j < cols; ++j) M(r, j) *= inv;
      rhs.scale_row(r, inv);
      for (Eigen::Index i = 0; i < rows; ++i) {
        if (i == r || sgn(M(i, c)) == 0) continue;
        const Rational factor = M(i, c);
        for (Eigen::Index j = c; j < cols; ++j) M(i, j) -= factor * M(r, j);
        rhs.sub_row(i, factor, r);
      }
    }
    e.pivots.push_back(c);
    ++r;
  }
  return e;
}

void check_rhs(const QMatrix& M, Eigen::Index rhs_rows) {
  if (rhs_rows != M.rows())
    throw std::invalid_argument("exact::eliminate: the right-hand side has " + std::to_string(rhs_rows) +
                                " rows, the matrix has " + std::to_string(M.rows()));
}

void check_square(Eigen::Index rows, Eigen::Index cols, const char* who) {
  if (rows != cols)
    throw std::invalid_argument(std::string(who) + ": the matrix is " + std::to_string(rows) + "×" +
                                std::to_string(cols) + ", not square");
}

}  // namespace

Elimination eliminate(QMatrix& M, EliminationForm form) { return eliminate_impl(M, NoRhs{}, form); }

Elimination eliminate(QMatrix& M, QVector& rhs, EliminationForm form) {
  check_rhs(M, rhs.rows());
  return eliminate_impl(M, RhsRef<QVector>{rhs}, form);
}

Elimination eliminate(QMatrix& M, QMatrix& rhs, EliminationForm form) {
  check_rhs(M, rhs.rows());
  return eliminate_impl(M, RhsRef<QMatrix>{rhs}, form);
}

Eigen::Index rank(QMatrix M) { return eliminate(M, EliminationForm::kEchelon).rank(); }

std::vector<Eigen::Index> rref(QMatrix& E, QVector& f) {
  const Elimination e = eliminate(E, f, EliminationForm::kReduced);
  const Eigen::Index r = e.rank();
  for (Eigen::Index i = r; i < E.rows(); ++i)
    if (sgn(f(i)) != 0) throw std::logic_error("rref: inconsistent affine hull equations");
  E.conservativeResize(r, E.cols());
  f.conservativeResize(r);
  return e.pivots;
}

Rational determinant(QMatrix M) {
  check_square(M.rows(), M.cols(), "exact::determinant");
  const Eigen::Index n = M.rows();
  const Elimination e = eliminate(M, EliminationForm::kEchelon);
  if (e.rank() < n) return 0;
  Rational det = e.permutation_sign;
  for (Eigen::Index i = 0; i < n; ++i) det *= M(i, i);
  return det;
}

std::optional<QVector> solve_square(QMatrix M, QVector r) {
  check_square(M.rows(), M.cols(), "exact::solve_square");
  const Elimination e = eliminate(M, r, EliminationForm::kReduced);
  if (e.rank() < M.rows()) return std::nullopt;
  return r;
}

std::optional<QMatrix> inverse(const QMatrix& M_in) {
  check_square(M_in.rows(), M_in.cols(), "exact::inverse");
  QMatrix M = M_in;
  QMatrix X = QMatrix::Identity(M.rows(), M.rows());
  const Elimination e = eliminate(M, X, EliminationForm::kReduced);
  if (e.rank() < M.rows()) return std::nullopt;
  return X;
}

long bareiss_eliminate(IntMatrix& M, int* permutation_sign) {
  const std::size_t rows = M.size();
  int sign = 1;
  std::size_t r = 0;
  if (rows != 0) {
    const std::size_t cols = M[0].size();
    mpz_class prev = 1, t;
    for (std::size_t c = 0; c < cols && r < rows; ++c) {
      std::size_t p = r;
      while (p < rows && sgn(M[p][c]) == 0) ++p;
      if (p == rows) continue;
      if (p != r) {
        std::swap(M[p], M[r]);
        sign = -sign;
      }
      for (std::size_t i = r + 1; i < rows; ++i) {
        for (std::size_t j = c + 1; j < cols; ++j) {
          t = M[i][j] * M[r][c];
          t -= M[i][c] * M[r][j];
          mpz_divexact(M[i][j].get_mpz_t(), t.get_mpz_t(), prev.get_mpz_t());
        }
        M[i][c] = 0;
      }
      prev = M[r][c];
      ++r;
    }
  }
  if (permutation_sign) *permutation_sign = sign;
  return static_cast<long>(r);
}

long bareiss_rank(IntMatrix M) { return bareiss_eliminate(M); }

mpz_class bareiss_determinant(IntMatrix M) {
  const std::size_t n = M.size();
  for (const auto& row : M) check_square(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(row.size()), "exact::bareiss_determinant");
  if (n == 0) return 1;
  int sign = 1;
  if (bareiss_eliminate(M, &sign) < static_cast<long>(n)) return 0;
  // The last pivot of a full-rank Bareiss elimination is the determinant up to the swaps.
  return sign > 0 ? mpz_class(M[n - 1][n - 1]) : mpz_class(-M[n - 1][n - 1]);
}

}  // namespace tubecert::exact
