// Hard numerical cases (issue 12, item 3), each with the behaviour it must have:
//   - A_K nearly marginally stable: (M20) needs many terms; a small term limit ends the
//     search with IterationLimitError naming the limit, and a generous one finishes with a
//     certified Z (generator form);
//   - W flat in one direction: refused by (M20) with the reason;
//   - nearly parallel facets (slopes 10⁻¹² apart): decided exactly, checked against vertex
//     enumeration by hand;
//   - coefficients spanning ten orders of magnitude: exact volumes and Minkowski identities;
//   - a long Pre sequence (H = 25) whose rationals grow: every step certified both ways, and
//     the same sets by the vertex method.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <string>

#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/errors.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/invariance/pre.h"

using namespace tubecert;

namespace {

QVector v2(const Rational& a, const Rational& b) {
  QVector x(2);
  x << a, b;
  return x;
}

QMatrix m2(const Rational& a, const Rational& b, const Rational& c, const Rational& d) {
  QMatrix M(2, 2);
  M << a, b, c, d;
  return M;
}

Rational q(long p, long r) {
  Rational x(p, r);
  x.canonicalize();
  return x;
}

}  // namespace

BOOST_AUTO_TEST_CASE(nearly_marginal_A_K_hits_the_term_limit_with_a_message_then_finishes) {
  // A_K = [[c, −s], [s, c]]: a rotation by about 0.07 rad scaled to spectral radius
  // sqrt(c² + s²) = sqrt(0.985) ≈ 0.9925, so α°(s) shrinks like 0.9925^s.
  const Rational c = q(99, 100), s = q(7, 100);
  const QMatrix A_K = m2(c, -s, s, c);
  const Polytope W = Polytope::box(v2(q(-1, 100), q(-1, 100)), v2(q(1, 100), q(1, 100)));
  MrpiOptions few;
  few.max_terms = 40;
  few.explicit_form = false;
  try {
    mrpi_outer_approximation(A_K, W, q(1, 1000), few);
    BOOST_FAIL("expected IterationLimitError");
  } catch (const IterationLimitError& e) {
    const std::string m = e.what();
    BOOST_TEST(m.find("max_terms = 40") != std::string::npos);
    BOOST_TEST(m.find("spectral radius") != std::string::npos);
  }
  // With ε = 0.1 the search finishes after a few hundred terms; the generator form is certified.
  MrpiOptions many;
  many.max_terms = 20000;
  many.explicit_form = false;
  const MrpiResult r = mrpi_outer_approximation(A_K, W, q(1, 10), many);
  BOOST_TEST(r.s > 40);
  BOOST_REQUIRE(r.Z_zonotope.has_value());
  BOOST_TEST(certify_mrpi_premise("A_K Z ⊕ W ⊆ Z", A_K, W, r.s, r.alpha, *r.Z_zonotope).holds);
  BOOST_TEST(r.achieved_precision <= q(1, 10));
}

BOOST_AUTO_TEST_CASE(a_flat_W_is_refused_by_M20_with_the_reason) {
  const Polytope W = Polytope::box(v2(q(-1, 10), 0), v2(q(1, 10), 0));  // flat in x2
  const std::string defect = mrpi_disturbance_defect(W);
  BOOST_TEST(defect.find("lower-dimensional") != std::string::npos);
  BOOST_CHECK_THROW(mrpi_outer_approximation(m2(q(1, 2), 0, 0, q(1, 2)), W, q(1, 100)), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(nearly_parallel_facets_are_decided_exactly) {
  // x <= 1, x + 10⁻¹² y <= 1 + 10⁻¹² (through (1, 1)), and the box |x|, |y| <= 2. In double
  // the two normals are nearly the same; exactly, the lines cross at y = 1: for y > 1 the second
  // row is tighter, for y < 1 the first. Vertices by hand: (−2, −2), (1, −2), (1, 1), the point
  // (1 − 10⁻¹², 2) where the second line meets y = 2, and (−2, 2).
  const Rational e = Rational(1, mpz_class("1000000000000"));
  QMatrix A(6, 2);
  QVector b(6);
  A << 1, 0, 1, e, 1, 0, -1, 0, 0, 1, 0, -1;
  b << 1, Rational(1 + e), 2, 2, 2, 2;
  const Polytope P = Polytope::from_halfspaces(A, b);
  BOOST_TEST(P.num_vertices() == 5);
  BOOST_TEST(P.contains(v2(1, 1)));
  BOOST_TEST(P.contains(v2(1, -2)));
  BOOST_TEST(P.contains(v2(Rational(1 - e), 2)));
  BOOST_TEST(!P.contains(v2(1, 2)));             // cut off by the second row, by 10⁻¹²
  BOOST_TEST(P.contains(v2(1, Rational(1 - e))));  // the first row is the tighter one below y = 1
  // Area by hand: the box part [−2, 1] × [−2, 2] minus the triangle with legs 10⁻¹² and 1.
  BOOST_TEST(P.volume() == Rational(12) - e / 2);
}

BOOST_AUTO_TEST_CASE(coefficients_across_ten_orders_of_magnitude) {
  const Rational tiny = Rational(1, 100000), huge = 100000;  // 10⁻⁵ and 10⁵
  const Polytope B = Polytope::box(v2(-tiny, -huge), v2(tiny, huge));
  BOOST_TEST(B.volume() == 4 * tiny * huge);
  const Polytope C = Polytope::box(v2(-huge, -tiny), v2(huge, tiny));
  const Polytope S = B.minkowski_sum(C);
  BOOST_TEST(S.volume() == Rational(4) * (tiny + huge) * (tiny + huge));
  BOOST_TEST((S.pontryagin_difference(C) == B));  // (B ⊕ C) ⊖ C = B for convex B, C
  // A skewed map with entries 10⁻⁵ .. 10⁵ scales volume by |det| exactly.
  const QMatrix M = m2(huge, tiny, tiny, tiny);
  const Rational det = huge * tiny - tiny * tiny;
  BOOST_TEST(B.linear_map(M).volume() == abs(det) * B.volume());
}

BOOST_AUTO_TEST_CASE(a_long_Pre_sequence_with_growing_rationals_stays_exact) {
  // x+ = A x + B u with decimal A (the denominators of K̄_j grow with j), |u| <= 1/3.
  const QMatrix A = m2(q(11, 10), q(3, 10), q(-1, 7), q(9, 10));
  QMatrix B(2, 1);
  B << q(1, 3), q(5, 7);
  const Polytope U = Polytope::box(QVector::Constant(1, q(-1, 3)), QVector::Constant(1, q(1, 3)));
  const Polytope X = Polytope::box(v2(-3, -3), v2(3, 3));
  const Polytope K0 = Polytope::box(v2(q(-1, 10), q(-1, 10)), v2(q(1, 10), q(1, 10)));
  const int H = 25;
  const std::vector<Polytope> K = robust_controllable_sets(K0, A, B, U, X, H);
  BOOST_REQUIRE(K.size() == H + 1u);
  std::size_t max_bits = 0;
  for (int j = 1; j <= H; ++j) {
    BOOST_TEST_CONTEXT("j " << j) {
      BOOST_TEST(certify_subset_of_pre("K_j ⊆ Pre", K[j], K[j - 1], A, B, U, X).holds);
      BOOST_TEST(certify_pre_subset_of("Pre ⊆ K_j", K[j - 1], A, B, U, X, K[j]).holds);
      if (j % 8 == 0) BOOST_TEST((pre_set_by_vertices(K[j - 1], A, B, U, X) == K[j]));
    }
    for (Eigen::Index i = 0; i < K[j].b().size(); ++i)
      max_bits = std::max(max_bits, mpz_sizeinbase(K[j].b()(i).get_den_mpz_t(), 2));
  }
  BOOST_TEST_MESSAGE("largest offset denominator of K_1..K_" << H << ": " << max_bits << " bits");
  BOOST_TEST(max_bits > 64);  // the growth is real: beyond any fixed-width integer
}
