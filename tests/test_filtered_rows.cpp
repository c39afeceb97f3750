// The certified floating-point fast path (geometry/filtered_rows.h) on planted margins: a facet
// placed at exactly aᵀy + δ from a double point y, with δ from well above to far below double
// precision, above and below zero. The fast path must never decide wrongly: it decides only
// when its proven bound clears the margin, and otherwise falls back to the exact margin.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/invariance/certificates.h"

using namespace tubecert;

namespace {

Rational pow2(int e) {
  Rational r = 1;
  if (e >= 0) mpz_mul_2exp(r.get_num_mpz_t(), r.get_num_mpz_t(), static_cast<mp_bitcnt_t>(e));
  else mpz_mul_2exp(r.get_den_mpz_t(), r.get_den_mpz_t(), static_cast<mp_bitcnt_t>(-e));
  return r;
}

/// {x : aᵀx <= β} ∩ [−10, 10]ⁿ, bounded.
Polytope halfspace_in_box(const QVector& a, const Rational& beta) {
  const Eigen::Index n = a.size();
  QMatrix A(2 * n + 1, n);
  QVector b(2 * n + 1);
  A.setZero();
  A.row(0) = a.transpose();
  b(0) = beta;
  for (Eigen::Index j = 0; j < n; ++j) {
    A(1 + 2 * j, j) = 1;
    A(2 + 2 * j, j) = -1;
    b(1 + 2 * j) = b(2 + 2 * j) = 10;
  }
  return Polytope::from_halfspaces(A, b);
}

/// A normal of n entries p/q (|p| < 1000, 1 <= q < 1000: not doubles, mostly), none zero.
QVector random_normal(std::mt19937_64& rng, Eigen::Index n) {
  std::uniform_int_distribution<long> num(-999, 999), den(1, 997);
  QVector a(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    a(j) = Rational(num(rng), den(rng));
    a(j).canonicalize();
    if (sgn(a(j)) == 0) a(j) = Rational(1, 3);
  }
  return a;
}

}  // namespace

BOOST_AUTO_TEST_CASE(planted_margins_above_and_below_zero_are_never_decided_wrongly) {
  std::mt19937_64 rng(1215);
  std::uniform_real_distribution<double> coord(-2, 2);
  int by_filter_far = 0, far = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index n = 2 + trial % 3;
    const QVector a = random_normal(rng, n);
    Eigen::VectorXd y(n);
    for (Eigen::Index j = 0; j < n; ++j) y(j) = coord(rng);
    const QVector yq = from_double(y);
    const Rational ay = a.dot(yq);
    // δ = ±2^e: 2^-4 is far above the rounding bound, 2^-60 .. 2^-300 far below it.
    for (int e : {-4, -30, -52, -60, -90, -300}) {
      for (int side : {+1, -1}) {
        const Rational delta = side * pow2(e);
        const Polytope P = halfspace_in_box(a, ay + delta);
        const FilteredRows F(P);
        const FilteredDecision d = filtered_contains(P, F, y);
        BOOST_TEST_CONTEXT("trial " << trial << ", delta = " << side << "·2^" << e) {
          BOOST_TEST(d.holds == (side > 0));  // the exact answer, whichever path decided
          const FilteredRows::Margin m = F.margin(y);
          const double exact = to_double(point_margin(P, yq));
          BOOST_TEST(m.lo <= exact);  // the proven interval contains the exact margin
          BOOST_TEST(exact <= m.hi);
          if (e <= -60) BOOST_TEST(!d.by_filter);  // below double precision: the exact fallback
        }
        if (e == -4) {
          ++far;
          by_filter_far += d.by_filter ? 1 : 0;
        }
      }
    }
    // δ = 0: the point on the facet is inside, and only exact arithmetic can say so.
    const Polytope P0 = halfspace_in_box(a, ay);
    const FilteredDecision d0 = filtered_contains(P0, FilteredRows(P0), y);
    BOOST_TEST(d0.holds);
    BOOST_TEST(!d0.by_filter);
  }
  BOOST_TEST(by_filter_far == far);  // the fast path is useful where it can be: margins of 2^-4
}

// An exact point that is no double (y + 2^-70 (1/3, …), between the doubles): the filter on its
// nearest doubles must give the exact verdict, deciding the far cases itself.
BOOST_AUTO_TEST_CASE(an_exact_point_between_the_doubles_is_decided_exactly) {
  std::mt19937_64 rng(1225);
  std::uniform_real_distribution<double> coord(-2, 2);
  int by_filter_far = 0, far = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index n = 2 + trial % 3;
    const QVector a = random_normal(rng, n);
    QVector q(n);
    for (Eigen::Index j = 0; j < n; ++j) q(j) = from_double(coord(rng)) + pow2(-70) / Rational(3);
    const Rational aq = a.dot(q);
    for (int e : {-4, -40, -60, -120}) {
      for (int side : {+1, -1}) {
        const Polytope P = halfspace_in_box(a, aq + side * pow2(e));
        const FilteredDecision d = filtered_contains_exact(P, FilteredRows(P), q);
        BOOST_TEST_CONTEXT("trial " << trial << ", delta = " << side << "·2^" << e) {
          BOOST_TEST(d.holds == (side > 0));
          BOOST_TEST(d.holds == P.contains(q));
          if (e <= -60) BOOST_TEST(!d.by_filter);
        }
        if (e == -4) ++far, by_filter_far += d.by_filter ? 1 : 0;
      }
    }
  }
  BOOST_TEST(by_filter_far == far);
}

BOOST_AUTO_TEST_CASE(a_non_finite_point_is_outside) {
  const Polytope P = halfspace_in_box(QVector::Ones(2), Rational(1));
  const FilteredRows F(P);
  for (double bad : {NAN, INFINITY, -INFINITY}) {
    const FilteredDecision d = filtered_contains(P, F, Eigen::Vector2d(0, bad));
    BOOST_TEST(!d.holds);
  }
}
