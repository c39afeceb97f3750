// Exact polynomial tools for stability decisions: characteristic polynomials (with the
// adjugate coefficients of the same Faddeev–LeVerrier recursion) and the Schur–Cohn test,
// all in rational arithmetic (no tolerance anywhere).
//
// Polynomial convention: a QVector of coefficients, HIGHEST degree first,
//   p = [p_0, p_1, …, p_d]  means  p(z) = p_0 z^d + p_1 z^{d−1} + … + p_d,
// the same convention as Problem::cbar. The leading coefficient p_0 must be non-zero.
//
// "Schur stable" means every root lies strictly inside the unit circle |z| < 1; a root on
// the circle (e.g. z = 1, z = ±i) is NOT stable. These decisions are exact: they use only
// the signs of rational numbers.
#pragma once

#include <vector>

#include "tubecert/geometry/rational.h"

namespace tubecert::exact {

/// Both outputs of the Faddeev–LeVerrier recursion for a square n×n matrix A:
///   det(zI − A) = z^n + c_1 z^{n−1} + … + c_n            (`characteristic`, monic, n+1 entries)
///   adj(zI − A) = Σ_{k=0}^{n−1} z^{n−1−k} B_k              (`adjugate`, n matrices B_0 … B_{n−1})
/// with B_0 = I, c_k = −tr(A B_{k−1}) / k, B_k = A B_{k−1} + c_k I.
struct FaddeevLeVerrier {
  QVector characteristic;
  std::vector<QMatrix> adjugate;
};

/// The Faddeev–LeVerrier recursion, exact. A must be square (std::invalid_argument otherwise);
/// for n = 0 the characteristic polynomial is [1] and there are no adjugate coefficients.
FaddeevLeVerrier faddeev_leverrier(const QMatrix& A);

/// det(zI − A) by the Faddeev–LeVerrier recursion, exact. Monic, length n+1 (highest
/// degree first). A must be square (std::invalid_argument otherwise); for n = 0 returns [1].
QVector characteristic_polynomial(const QMatrix& A);

/// True iff every root of p lies strictly inside the unit circle (Schur–Cohn recursion,
/// exact). A non-zero constant (degree 0) has no roots and is stable. Throws
/// std::invalid_argument if p is empty or its leading coefficient is zero.
bool is_schur_polynomial(const QVector& p);

/// True iff every eigenvalue of the square matrix A lies strictly inside the unit circle:
/// is_schur_polynomial(characteristic_polynomial(A)). The empty matrix is stable.
bool is_schur_stable(const QMatrix& A);

/// p(x) by Horner's rule, exact.
Rational evaluate_polynomial(const QVector& p, const Rational& x);

/// Spectral radius of A computed in double (Eigen's EigenSolver on to_double(A)); for
/// messages and reports only — stability decisions use is_schur_stable. 0 for n = 0.
double spectral_radius_double(const QMatrix& A);

}  // namespace tubecert::exact

namespace tubecert {
// The names existing code uses unqualified in namespace tubecert.
using exact::characteristic_polynomial;
using exact::evaluate_polynomial;
using exact::is_schur_polynomial;
using exact::is_schur_stable;
using exact::spectral_radius_double;
}  // namespace tubecert
