// Exact polynomial tools for stability decisions: characteristic polynomials and the
// Schur–Cohn test, all in rational arithmetic (no tolerance anywhere).
//
// Polynomial convention: a QVector of coefficients, HIGHEST degree first,
//   p = [p_0, p_1, …, p_d]  means  p(z) = p_0 z^d + p_1 z^{d−1} + … + p_d,
// the same convention as Problem::cbar. The leading coefficient p_0 must be non-zero.
//
// "Schur stable" means every root lies strictly inside the unit circle |z| < 1; a root on
// the circle (e.g. z = 1, z = ±i) is NOT stable. These decisions are exact: they use only
// the signs of rational numbers.
#pragma once

#include "tubecert/geometry/rational.h"

namespace tubecert {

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

}  // namespace tubecert
