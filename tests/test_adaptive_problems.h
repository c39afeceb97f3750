// Problems built in code for the ℓ1-layer and disturbance tests (no problem-file parsing,
// so these tests do not depend on io).
#pragma once

#include <string>

#include "tubecert/problem.h"

namespace tubecert::testing {

/// Exact value of a plain decimal literal such as "-0.0425" (sign, digits, optional point).
/// Parsed here with base-10 GMP integers rather than parse_decimal, so these tests do not
/// rest on the parser under test elsewhere.
inline Rational q(const char* text) {
  std::string s(text);
  bool neg = !s.empty() && s[0] == '-';
  if (neg || (!s.empty() && s[0] == '+')) s.erase(0, 1);
  std::string ip = s, fp;
  if (auto dot = s.find('.'); dot != std::string::npos) {
    ip = s.substr(0, dot);
    fp = s.substr(dot + 1);
  }
  mpz_class num(ip + fp, 10), den(1);
  for (std::size_t i = 0; i < fp.size(); ++i) den *= 10;
  Rational r(num, den);
  r.canonicalize();
  return neg ? Rational(-r) : r;
}

inline QVector qvec(std::initializer_list<const char*> xs) {
  QVector v(static_cast<Eigen::Index>(xs.size()));
  Eigen::Index i = 0;
  for (const char* x : xs) v(i++) = q(x);
  return v;
}

/// docs/reference-example.md's reference problem, exactly.
inline Problem reference_problem() {
  Problem p;
  p.name = "reference";
  p.A.resize(2, 2);
  p.A << q("1.0"), q("0.5"), q("-0.5"), q("-0.2");
  p.b = qvec({"0.5", "0.5"});
  p.c = qvec({"1", "0"});
  p.k_m = qvec({"0", "0"});
  p.X = HalfspaceSet::from_box(qvec({"-5", "-2"}), qvec({"5", "2"}));
  p.U = Interval{q("-5"), q("5")};
  p.theta_lo = qvec({"-0.05", "-0.05"});
  p.theta_hi = qvec({"0.05", "0.05"});
  p.Xi = Interval{q("-0.2"), q("0.2")};
  p.theta_true = qvec({"-0.0425", "-0.0425"});
  p.xi_true = q("-0.175");
  p.filter = FilterSpec::first_order(q("0.95"));
  p.Q.resize(2, 2);
  p.Q << q("1"), q("0"), q("0"), q("0.1");
  p.R = q("0.055");
  p.r_max = q("5");
  fill_defaults(p);
  return p;
}

/// The strictly proper first-order filter C(z) = ω z⁻¹ / (1 − (1−ω) z⁻¹):
/// s(k+1) = (1−ω) s(k) + ω v(k), y(k) = s(k); C(1) = 1.
inline FilterSpec strictly_proper_first_order(const Rational& omega) {
  FilterSpec f;
  f.kind = FilterSpec::Kind::StateSpace;
  f.Ac = QMatrix::Constant(1, 1, Rational(1) - omega);
  f.bc = QVector::Constant(1, omega);
  f.cc = QVector::Constant(1, Rational(1));
  f.dc = 0;
  return f;
}

}  // namespace tubecert::testing
