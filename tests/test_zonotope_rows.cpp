// ZonotopeSumRows (geometry/zonotope_rows.h) against the Polytope engine: x ∈ Z and x ∈ P ⊕ Z
// decided by candidate-normal rows with the certified filter, compared with the exact H-form of
// the same set built by hulls (Zonotope::to_polytope, Polytope::minkowski_sum). Inside a set the
// normalised margin is the ℓ1 distance to the boundary, which the facets of the H-form give
// exactly: the two must be equal, not only of the same sign.
#include <boost/test/unit_test.hpp>

#include <random>
#include <thread>

#include "test_polytope_util.h"
#include "tubecert/geometry/zonotope_rows.h"
#include "tubecert/limits.h"

using namespace tubecert;
using tubecert::test::probe_points;
using tubecert::test::random_full_polytope;
using tubecert::test::random_zonotope;

namespace {

void check_against(const geometry_detail::ZonotopeSumRows& rows, const Polytope& K, const std::vector<QVector>& pts,
                   std::int64_t* exact_rows_used) {
  for (const QVector& y : pts) {
    const bool in = K.contains(y);
    const geometry_detail::ZonotopeSumRows::Decision fast = rows.decide(y, false);
    BOOST_TEST(fast.holds == in);
    const geometry_detail::ZonotopeSumRows::Decision ex = rows.decide(y, true);
    BOOST_TEST(ex.holds == in);
    BOOST_REQUIRE(ex.exact_margin.has_value());
    if (in) BOOST_TEST((*ex.exact_margin == tubecert::test::l1_margin(K, y)));  // the ℓ1 distance to the boundary
    else BOOST_TEST((*ex.exact_margin < 0));
    *exact_rows_used += fast.exact_rows;
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(zonotope_membership_matches_the_h_form) {
  std::mt19937 rng(11);
  std::int64_t exact_rows = 0;
  for (int n : {2, 3}) {
    for (int trial = 0; trial < 6; ++trial) {
      const Zonotope z = random_zonotope(rng, n, n + 1 + trial % 3);
      const geometry_detail::ZonotopeSumRows rows(z);
      const Polytope K = z.to_polytope();
      BOOST_TEST_CONTEXT("n = " << n << ", trial " << trial) { check_against(rows, K, probe_points(rng, K, z.centre()), &exact_rows); }
    }
  }
  // Points 2^−80 off the boundary cannot be decided in double: the exact rows must have run.
  BOOST_TEST(exact_rows > 0);
}

BOOST_AUTO_TEST_CASE(sum_membership_matches_the_minkowski_sum) {
  std::mt19937 rng(12);
  std::int64_t exact_rows = 0;
  for (int n : {2, 3}) {
    for (int trial = 0; trial < 4; ++trial) {
      const Zonotope z = random_zonotope(rng, n, n + trial % 2);
      const Polytope P = random_full_polytope(rng, n, n + 3 + trial);
      const geometry_detail::ZonotopeSumRows rows(P, z);
      const Polytope K = P.minkowski_sum(z.to_polytope());
      BOOST_TEST_CONTEXT("n = " << n << ", trial " << trial) {
        check_against(rows, K, probe_points(rng, K, K.interior_point()), &exact_rows);
      }
    }
  }
  BOOST_TEST(exact_rows > 0);
}

BOOST_AUTO_TEST_CASE(four_dimensional_box_sum) {
  // [−1, 1]^4 as a zonotope plus the box [0, 1]^4: the sum is [−1, 2]^4.
  QVector lo = QVector::Constant(4, Rational(-1)), hi = QVector::Constant(4, Rational(1));
  const Zonotope z = Zonotope::box(lo, hi);
  const Polytope P = Polytope::box(QVector::Constant(4, Rational(0)), QVector::Constant(4, Rational(1)));
  const geometry_detail::ZonotopeSumRows rows(P, z);
  QVector y = QVector::Constant(4, Rational(2));
  BOOST_TEST(rows.decide(y, true).holds);
  BOOST_TEST((*rows.decide(y, true).exact_margin == 0));
  y(2) = Rational(2) + Rational(1) / Rational(mpz_class(1) << 90);
  BOOST_TEST(!rows.decide(y, false).holds);
  y(2) = Rational(1, 2);
  BOOST_TEST((*rows.decide(y, true).exact_margin == 0));  // y(0) = 2 is on the boundary
  y = QVector::Constant(4, Rational(1, 2));
  BOOST_TEST((*rows.decide(y, true).exact_margin == Rational(3, 2)));
}

BOOST_AUTO_TEST_CASE(a_double_point_with_its_radius) {
  std::mt19937 rng(13);
  const Zonotope z = random_zonotope(rng, 3, 5);
  const geometry_detail::ZonotopeSumRows rows(z);
  const QVector v = z.support_point(QVector::Ones(3));  // a vertex: margin 0
  const Eigen::VectorXd vd = to_double(v);
  // With a radius that covers the point's own rounding, the verdict is that of the exact point.
  const auto d = rows.decide(vd, Eigen::VectorXd::Constant(3, 1e-300), [&] { return v; }, false);
  BOOST_TEST(d.holds);
  BOOST_TEST(d.exact_rows > 0);
  const Eigen::VectorXd far = vd * 1e6;
  BOOST_TEST(!rows.decide(far, Eigen::VectorXd(), [&] { return from_double(far); }, false).holds);
  BOOST_TEST(!rows.decide(Eigen::VectorXd::Constant(3, NAN), Eigen::VectorXd(), [&] { return v; }, false).holds);
}

BOOST_AUTO_TEST_CASE(flat_zonotopes_and_the_facet_limit) {
  QMatrix G(3, 2);
  G << 1, 0, 0, 1, 0, 0;
  BOOST_CHECK_THROW(geometry_detail::ZonotopeSumRows(Zonotope(QVector::Zero(3), G)), std::invalid_argument);
  std::mt19937 rng(14);
  const Zonotope z = random_zonotope(rng, 3, 12);  // 2·C(12, 2) = 132 candidate rows
  SizeLimits l;
  l.max_facets = 131;
  set_size_limits(l);
  BOOST_CHECK_THROW(geometry_detail::ZonotopeSumRows{z}, LimitError);
  l.max_facets = 132;
  set_size_limits(l);
  BOOST_CHECK_NO_THROW(geometry_detail::ZonotopeSumRows{z});
  set_size_limits(SizeLimits{});
}

BOOST_AUTO_TEST_CASE(the_cached_exact_rows_give_the_same_verdicts_in_copies_and_threads) {
  // Points on the boundary of P ⊕ Z leave their tight rows to the exact test; those rows' exact
  // normals and supports are computed once and kept. A copy shares them, two threads may fill
  // them at once, and every answer equals that of a fresh object (whose cache is empty).
  std::mt19937 rng(15);
  const Zonotope z = random_zonotope(rng, 4, 6);
  const Polytope P = random_full_polytope(rng, 4, 8);
  const geometry_detail::ZonotopeSumRows rows(P, z);
  const Polytope K = P.minkowski_sum(z.to_polytope());
  std::vector<QVector> pts;
  for (Eigen::Index i = 0; i < K.vertices().rows() && pts.size() < 12; ++i) pts.push_back(K.vertices().row(i).transpose());
  for (const QVector& p : probe_points(rng, K, K.interior_point())) pts.push_back(p);
  std::vector<Rational> fresh;
  for (const QVector& y : pts) fresh.push_back(*geometry_detail::ZonotopeSumRows(P, z).decide(y, true).exact_margin);
  const geometry_detail::ZonotopeSumRows copy = rows;
  std::vector<Rational> a(pts.size()), b(pts.size());
  std::thread t1([&] {
    for (std::size_t i = 0; i < pts.size(); ++i) a[i] = *rows.decide(pts[i], true).exact_margin;
  });
  std::thread t2([&] {
    for (std::size_t i = pts.size(); i-- > 0;) b[i] = *copy.decide(pts[i], true).exact_margin;
  });
  t1.join();
  t2.join();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    BOOST_TEST((a[i] == fresh[i]));
    BOOST_TEST((b[i] == fresh[i]));
    BOOST_TEST((*rows.decide(pts[i], true).exact_margin == fresh[i]));  // from the filled cache
  }
  BOOST_TEST((fresh[0] == 0));  // a vertex of the sum: on its boundary
}
