// to_double (geometry/rational.h) rounds a rational to the nearest double. The library's version
// compares |q| with the midpoint of two neighbouring doubles in integers; this test checks it
// against an independent answer, the candidate doubles around q compared by their exact
// rational errors, on random rationals of every size, planted midpoints (exact ties, which keep
// the candidate nearer zero), subnormal and below-subnormal magnitudes, values beside the
// largest double, and exact doubles.
#include <boost/test/unit_test.hpp>

#include <cfloat>
#include <cmath>
#include <random>

#include "tubecert/geometry/rational.h"

using namespace tubecert;

namespace {

// The nearest double by exact errors among the neighbours of mpq_get_d's truncation; ties keep
// the candidate nearer zero (the truncation).
double nearest_by_errors(const Rational& q) {
  const double t = q.get_d();
  if (!std::isfinite(t)) return t;
  double best = t;
  Rational best_err = abs(Rational(t) - q);
  for (double c : {std::nextafter(t, -INFINITY), std::nextafter(t, INFINITY)}) {
    if (!std::isfinite(c)) continue;
    const Rational err = abs(Rational(c) - q);
    if (err < best_err) best = c, best_err = err;
  }
  return best;
}

Rational pow2(int e) {
  Rational r = 1;
  if (e >= 0) mpz_mul_2exp(r.get_num_mpz_t(), r.get_num_mpz_t(), static_cast<mp_bitcnt_t>(e));
  else mpz_mul_2exp(r.get_den_mpz_t(), r.get_den_mpz_t(), static_cast<mp_bitcnt_t>(-e));
  return r;
}

void check(const Rational& q) {
  const double got = to_double(q), want = nearest_by_errors(q);
  BOOST_TEST((got == want && std::signbit(got) == std::signbit(want)), q.get_str() << ": " << got << " vs " << want);
}

}  // namespace

BOOST_AUTO_TEST_CASE(random_rationals_round_to_the_nearest_double) {
  std::mt19937_64 rng(91);
  for (int bits : {3, 20, 53, 54, 64, 120, 400}) {
    for (int k = 0; k < 400; ++k) {
      mpz_class num = 0, den = 0;
      for (int w = 0; w < bits; w += 60) num = (num << 60) + mpz_class(static_cast<unsigned long>(rng() >> 4));
      for (int w = 0; w < bits; w += 60) den = (den << 60) + mpz_class(static_cast<unsigned long>(rng() >> 4));
      if (den == 0) den = 1;
      Rational q(num, den);
      q.canonicalize();
      if (rng() & 1) q = -q;
      check(q);
      check(q * pow2(static_cast<int>(rng() % 2000) - 1000));  // every binade, subnormals included
    }
  }
}

BOOST_AUTO_TEST_CASE(midpoints_exact_doubles_and_extremes) {
  std::mt19937_64 rng(92);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int k = 0; k < 2000; ++k) {
    double d = u(rng) * std::ldexp(1.0, static_cast<int>(rng() % 1400) - 700);
    if (k % 7 == 0) d = std::ldexp(static_cast<double>(rng() % 1000 + 1), -1074 + static_cast<int>(rng() % 40));  // subnormal
    const double a = std::nextafter(d, d > 0 ? INFINITY : -INFINITY);
    const Rational dq(d), mid = (Rational(d) + Rational(a)) / 2;
    check(dq);                                    // an exact double is itself
    BOOST_TEST(to_double(dq) == d);
    check(mid);                                   // a tie: the candidate nearer zero
    BOOST_TEST(to_double(mid) == d);
    const Rational tiny = pow2(-1200);
    check(mid + (d > 0 ? tiny : -tiny));          // just past the tie: away from zero
    BOOST_TEST(to_double(mid + (d > 0 ? tiny : -tiny)) == a);
    check(mid - (d > 0 ? tiny : -tiny));
  }
  // Below half the smallest subnormal: 0 (with the sign of q); at and above it.
  const Rational half_min = pow2(-1075);
  check(half_min);
  check(half_min + pow2(-1300));
  check(-half_min / 3);
  BOOST_TEST(to_double(half_min + pow2(-1300)) == std::ldexp(1.0, -1074));
  BOOST_TEST(to_double(Rational(0)) == 0.0);
  // Beside the largest double.
  const Rational max(DBL_MAX);
  check(max);
  check(max - pow2(960));
  check(max + pow2(960));
  check(-(max + pow2(969)));
  BOOST_TEST(to_double(max - pow2(969)) == DBL_MAX);                     // a quarter of its ulp below
  BOOST_TEST(to_double(max - pow2(970)) == std::nextafter(DBL_MAX, 0.0));  // the tie below it
}
