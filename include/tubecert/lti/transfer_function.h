// Polynomials in z and SISO rational transfer functions, and the passage to and from
// state space.
//
// Conventions: coefficients are stored HIGHEST degree first, coeffs[0] z^d + … + coeffs[d].
// Leading zero coefficients are allowed in storage; degree() skips exact zeros (use trim() to
// also drop coefficients that are numerically zero). The zero polynomial (no coefficients, or
// all exactly zero) has degree −1.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

#include "tubecert/lti/errors.h"
#include "tubecert/lti/state_space.h"

namespace tubecert::lti {

/// Polynomial in z with real coefficients, HIGHEST degree first (coeffs[0] z^d + ... + coeffs[d]).
struct Polynomial {
  std::vector<double> coeffs;

  Polynomial() = default;
  explicit Polynomial(std::vector<double> c) : coeffs(std::move(c)) {}
  /// The constant polynomial c.
  static Polynomial constant(double c) { return Polynomial({c}); }
  /// Monic polynomial Π (z − r_i). The caller gives a conjugate-closed list (complex roots in
  /// conjugate pairs); the imaginary parts of the product's coefficients are dropped.
  static Polynomial from_roots(const std::vector<std::complex<double>>& roots);

  /// Degree, ignoring leading exact zeros; −1 for the zero polynomial.
  int degree() const;
  /// Coefficient of z^power (0 when power > degree or < 0).
  double coefficient(int power) const;
  /// Leading (highest nonzero) coefficient; 0 for the zero polynomial.
  double leading() const;
  /// Horner evaluation.
  std::complex<double> eval(std::complex<double> z) const;
  double eval(double z) const;
  /// Roots (eigenvalues of the companion matrix), degree() of them with multiplicity.
  std::vector<std::complex<double>> roots() const;
  /// Copy without leading coefficients |c| <= abs_tolerance (exact zeros with the default).
  Polynomial trim(double abs_tolerance = 0.0) const;
  /// Copy divided by the leading coefficient. Throws std::invalid_argument for the zero polynomial.
  Polynomial monic() const;

  Polynomial operator+(const Polynomial& o) const;
  Polynomial operator-(const Polynomial& o) const;
  Polynomial operator*(const Polynomial& o) const;
  Polynomial operator*(double s) const;
  Polynomial operator-() const;
};

/// det(zI − A), monic of degree n (the constant 1 for n = 0). Computed by Hessenberg reduction
/// and the La Budde recurrence; a matrix already in upper Hessenberg form (e.g. a companion
/// matrix) is used as it is, so a companion matrix with exactly representable entries gives
/// its coefficients back exactly.
Polynomial characteristic_polynomial(const Eigen::MatrixXd& A);

/// SISO rational function num(z)/den(z); may be improper (deg num > deg den).
/// No cancellation of common factors is attempted.
struct TransferFunction {
  Polynomial num, den;

  TransferFunction() = default;
  TransferFunction(Polynomial n, Polynomial d) : num(std::move(n)), den(std::move(d)) {}
  /// From coefficient lists in z⁻¹, ascending powers: (b0 + b1 z⁻¹ + … + bq z⁻q) /
  /// (a0 + a1 z⁻¹ + … + ap z⁻p), the form filters are usually written in (e.g. (M7)).
  static TransferFunction from_z_inverse(const std::vector<double>& b, const std::vector<double>& a);

  /// deg den − deg num.
  int relative_degree() const { return den.degree() - num.degree(); }
  bool proper() const { return relative_degree() >= 0; }
  bool strictly_proper() const { return relative_degree() > 0; }
  std::complex<double> eval(std::complex<double> z) const { return num.eval(z) / den.eval(z); }
};

/// The (output, input) entry of C (zI − A)⁻¹ B + D, with den = det(zI − A) (monic, degree n,
/// no cancellation) and num from the Markov parameters: num = den · G truncated to its
/// polynomial part. Throws std::invalid_argument for an out-of-range index.
TransferFunction to_transfer_function(const StateSpace& g, int output = 0, int input = 0);

/// Controllable-canonical realisation (den made monic; A has first row −a1..−an and ones on the
/// subdiagonal, B = e1, D = the direct feedthrough). Throws ImproperError (message
/// "not proper: relative degree -d") when deg num > deg den, std::invalid_argument for a zero
/// denominator.
StateSpace realize(const TransferFunction& tf);

}  // namespace tubecert::lti
