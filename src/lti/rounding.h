// Floating-point rounding-error constants for the certified computations of the lti module
// (internal header). Standard model (Higham, "Accuracy and Stability of Numerical Algorithms",
// §2.2, §3.1): fl(a op b) = (a op b)(1 + δ), |δ| <= u, without underflow; a computed sum or dot
// product of k terms in any order has |error| <= γ_k Σ|terms|, γ_k = k u / (1 − k u).
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tubecert::lti::detail {

/// Unit roundoff of T (2⁻⁵³ for double, 2⁻⁶⁴ for x87 long double).
template <class T>
constexpr T unit_roundoff() {
  return std::numeric_limits<T>::epsilon() / 2;
}

/// γ_k in precision T. Throws std::logic_error when k u >= 1/2 (no useful bound).
template <class T>
T gamma(long double k) {
  const T ku = static_cast<T>(k) * unit_roundoff<T>();
  if (!(ku < T(0.5))) throw std::logic_error("rounding bound gamma_k undefined for this k");
  return ku / (T(1) - ku);
}

/// The smallest double >= x (x finite or +inf).
inline double round_up(long double x) {
  double d = static_cast<double>(x);
  if (static_cast<long double>(d) < x) d = std::nextafter(d, std::numeric_limits<double>::infinity());
  return d;
}

/// The largest double <= x.
inline double round_down(long double x) {
  double d = static_cast<double>(x);
  if (static_cast<long double>(d) > x) d = std::nextafter(d, -std::numeric_limits<double>::infinity());
  return d;
}

}  // namespace tubecert::lti::detail
