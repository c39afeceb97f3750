// Exact rational numbers and matrices over them.
//
// Trap: mpq_class(p, q) does NOT reduce the fraction, and GMP's equality test assumes reduced
// operands (mpq_class(50, 130) == mpq_class(5, 13) is false). Call canonicalize() after
// constructing from a numerator and a denominator; parse_decimal and from_double already do.
//
// tubecert computes and certifies sets in exact arithmetic. The scalar is GMP's mpq_class;
// GMP's arithmetic returns canonical results (reduced fraction, positive denominator), and
// every Rational the library hands out is canonical, but one built from a numerator and a
// denominator is not until canonicalize() (the trap above). Matrices are Eigen matrices
// of that scalar; Eigen's dense products, sums and LU work on them exactly (no pivoting
// tolerance applies because NumTraits<Rational>::epsilon() is 0).
//
// Conversions:
//   parse_decimal("0.2")      -> 1/5 exactly; also "1e-3", "-3/4", "5", "+.5", "2.5E+2".
//   from_double(x)            -> the rational the double *is* (exact, e.g. 0.1 -> 3602879701896397/36028797018963968).
//   to_double(q)              -> nearest double (round-to-nearest by GMP's mpq_get_d truncation + fix-up).
#pragma once

#include <gmpxx.h>

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tubecert {
using Rational = mpq_class;
}  // namespace tubecert

namespace Eigen {
template <>
struct NumTraits<mpq_class> : GenericNumTraits<mpq_class> {
  typedef mpq_class Real;
  typedef mpq_class NonInteger;
  typedef mpq_class Nested;
  typedef mpq_class Literal;
  static inline Real epsilon() { return 0; }
  static inline Real dummy_precision() { return 0; }
  static inline int digits10() { return 0; }
  enum {
    IsInteger = 0,
    IsSigned = 1,
    IsComplex = 0,
    RequireInitialization = 1,
    ReadCost = 6,
    AddCost = 150,
    MulCost = 100
  };
};
}  // namespace Eigen

namespace tubecert {

using QMatrix = Eigen::Matrix<Rational, Eigen::Dynamic, Eigen::Dynamic>;
using QVector = Eigen::Matrix<Rational, Eigen::Dynamic, 1>;

/// Parses a decimal or fraction literal exactly. Accepts an optional sign, digits with an
/// optional decimal point, an optional exponent (e/E), or "p/q" with integer p, q (q != 0).
/// Returns std::nullopt for anything else (including "nan", "inf", "", "1.2.3").
std::optional<Rational> parse_decimal(std::string_view text);

/// The exact rational value of a finite double. Throws std::invalid_argument for NaN/inf.
Rational from_double(double x);

/// Nearest double to q.
double to_double(const Rational& q);

/// Decimal text of q with `digits` significant digits (for reports), e.g. "0.2", "-1.5e-05".
std::string to_decimal_string(const Rational& q, int digits = 17);

/// Decimal text of x with at most `digits` significant digits, rounded down (up = false) or
/// up (up = true) exactly: the text's value is <= x (resp. >= x), for printing the ends of a
/// proven enclosure. "inf"/"-inf" for infinities, "nan" for NaN.
std::string to_directed_decimal(double x, int digits, bool up);

/// Exact text "p/q" (or "p" when q = 1).
std::string to_exact_string(const Rational& q);

/// The largest bit length of a numerator or denominator among the entries (0 for none): what
/// the size limit max_bits (limits.h) bounds.
std::int64_t max_bit_length(const QMatrix& m);
std::int64_t max_bit_length(const QVector& v);

Eigen::MatrixXd to_double(const QMatrix& m);
Eigen::VectorXd to_double(const QVector& v);
QMatrix from_double(const Eigen::MatrixXd& m);
QVector from_double(const Eigen::VectorXd& v);

}  // namespace tubecert
