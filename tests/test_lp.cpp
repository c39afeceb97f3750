// Exact LP: planted optima, infeasible and unbounded statuses.
#include <boost/test/unit_test.hpp>

#include "test_polytope_util.h"
#include "tubecert/geometry/lp.h"

using namespace tubecert;
using namespace tubecert::test;

BOOST_AUTO_TEST_SUITE(exact_lp)

BOOST_AUTO_TEST_CASE(planted_optimum) {
  // Plant x*: n rows tight at x*, the rest with positive slack, c a positive combination
  // of the tight rows. Then x* is optimal (KKT with multipliers λ > 0) and the value is cᵀx*.
  std::mt19937 g(5);
  for (int n : {1, 2, 3, 5}) {
    for (int trial = 0; trial < 6; ++trial) {
      const int m = n + 6;
      QMatrix A(m, n);
      QVector b(m), xs = random_vec(g, n, 4, 3), c = QVector::Zero(n);
      for (int i = 0; i < m; ++i) A.row(i) = random_vec(g, n, 3, 2).transpose();
      // The tight rows form I + (small) to be independent.
      for (int i = 0; i < n; ++i) A(i, i) += Rational(7);
      for (int i = 0; i < m; ++i) {
        b(i) = (A.row(i) * xs)(0);
        if (i >= n) b(i) += qq(1 + i, 3);
      }
      for (int i = 0; i < n; ++i) c += qq(1 + i, 2) * A.row(i).transpose();
      LpResult r = lp_maximize(A, b, c);
      BOOST_TEST_REQUIRE(r.optimal());
      BOOST_TEST(r.value == (c.transpose() * xs)(0));
      BOOST_TEST(same(r.x, xs));  // unique: the tight rows are independent, λ > 0
      BOOST_TEST(satisfies(A, b, r.x));
      LpResult rm = lp_minimize(A, b, QVector(-c));
      BOOST_TEST_REQUIRE(rm.optimal());
      BOOST_TEST(rm.value == Rational(-(c.transpose() * xs)(0)));
    }
  }
}

BOOST_AUTO_TEST_CASE(small_known) {
  // max x + y s.t. x + 2y <= 4, 3x + y <= 6, x, y >= 0: optimum at (8/5, 6/5), value 14/5.
  QMatrix A = mat({{q(1), q(2)}, {q(3), q(1)}, {q(-1), q(0)}, {q(0), q(-1)}});
  QVector b = vec({q(4), q(6), q(0), q(0)});
  LpResult r = lp_maximize(A, b, vec({q(1), q(1)}));
  BOOST_TEST_REQUIRE(r.optimal());
  BOOST_TEST(r.value == q("14/5"));
  BOOST_TEST(same(r.x, vec({q("8/5"), q("6/5")})));
  // A degenerate vertex (three rows through the optimum) does not matter.
  QMatrix A2(5, 2);
  A2 << q(1), q(2), q(3), q(1), q(-1), q(0), q(0), q(-1), q(4), q(3);
  QVector b2(5);
  b2 << q(4), q(6), q(0), q(0), q(10);  // 4·8/5 + 3·6/5 = 10: also tight
  BOOST_TEST(lp_maximize(A2, b2, vec({q(1), q(1)})).value == q("14/5"));
}

BOOST_AUTO_TEST_CASE(differences_below_double_precision) {
  // Two rows that doubles cannot tell apart: x <= 1 and x <= 1 − 10⁻³⁰ (and 0 <= y <= 1).
  // A floating-point basis may pick either; only the exact one is optimal.
  Rational tiny(1);
  for (int i = 0; i < 30; ++i) tiny /= 10;
  QMatrix A = mat({{q(1), q(0)}, {q(1), q(0)}, {q(0), q(1)}, {q(0), q(-1)}, {q(-1), q(0)}});
  for (int order = 0; order < 2; ++order) {
    QVector b = vec({q(1), Rational(1 - tiny), q(1), q(0), q(0)});
    if (order == 1) std::swap(b(0), b(1));
    LpResult r = lp_maximize(A, b, vec({q(1), q(0)}));
    BOOST_TEST_REQUIRE(r.optimal());
    BOOST_TEST(r.value == Rational(1 - tiny));
    BOOST_TEST(satisfies(A, b, r.x));
  }
  // A direction that differs from a facet normal by 10⁻³⁰: the optimum moves to the other
  // end of that facet.
  QMatrix B = mat({{q(1), q(1)}, {q(-1), q(0)}, {q(0), q(-1)}});
  QVector bb = vec({q(1), q(0), q(0)});
  LpResult r1 = lp_maximize(B, bb, vec({Rational(1 + tiny), q(1)}));
  LpResult r2 = lp_maximize(B, bb, vec({q(1), Rational(1 + tiny)}));
  BOOST_TEST_REQUIRE(r1.optimal());
  BOOST_TEST_REQUIRE(r2.optimal());
  BOOST_TEST(same(r1.x, vec({q(1), q(0)})));
  BOOST_TEST(same(r2.x, vec({q(0), q(1)})));
  BOOST_TEST(r1.value == Rational(1 + tiny));
}

BOOST_AUTO_TEST_CASE(infeasible_and_unbounded) {
  // x <= 0 and x >= 1.
  LpResult r = lp_maximize(mat({{q(1)}, {q(-1)}}), vec({q(0), q(-1)}), vec({q(1)}));
  BOOST_TEST((r.status == LpResult::Status::Infeasible));
  BOOST_TEST(!lp_feasible(mat({{q(1)}, {q(-1)}}), vec({q(0), q(-1)})));
  // Infeasible with a direction that would be unbounded: x − y <= −1, −x + y <= −1.
  LpResult r2 = lp_maximize(mat({{q(1), q(-1)}, {q(-1), q(1)}}), vec({q(-1), q(-1)}), vec({q(1), q(1)}));
  BOOST_TEST((r2.status == LpResult::Status::Infeasible));
  // Unbounded: max x s.t. x >= 0, y in [0, 1].
  LpResult r3 = lp_maximize(mat({{q(-1), q(0)}, {q(0), q(1)}, {q(0), q(-1)}}), vec({q(0), q(1), q(0)}), vec({q(1), q(0)}));
  BOOST_TEST((r3.status == LpResult::Status::Unbounded));
  BOOST_TEST(satisfies(mat({{q(-1), q(0)}, {q(0), q(1)}, {q(0), q(-1)}}), vec({q(0), q(1), q(0)}), r3.x));
  // The same feasible set, bounded objective: optimum 1 along y.
  LpResult r4 = lp_maximize(mat({{q(-1), q(0)}, {q(0), q(1)}, {q(0), q(-1)}}), vec({q(0), q(1), q(0)}), vec({q(0), q(1)}));
  BOOST_TEST_REQUIRE(r4.optimal());
  BOOST_TEST(r4.value == 1);
  // No constraints.
  BOOST_TEST((lp_maximize(QMatrix(0, 2), QVector(0), vec({q(1), q(0)})).status == LpResult::Status::Unbounded));
  BOOST_TEST(lp_maximize(QMatrix(0, 2), QVector(0), vec({q(0), q(0)})).optimal());
  // Misuse.
  BOOST_CHECK_THROW(lp_maximize(mat({{q(1)}}), vec({q(1), q(2)}), vec({q(1)})), std::invalid_argument);
  BOOST_CHECK_THROW(lp_maximize(mat({{q(1)}}), vec({q(1)}), vec({q(1), q(2)})), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(lp_agrees_with_vertex_enumeration) {
  // The LP optimum over a random polytope equals the support function from its vertices.
  std::mt19937 g(77);
  for (Eigen::Index n : {2, 3, 4})
    for (int t = 0; t < 5; ++t) {
      Polytope P = random_hpoly(g, n, 8, 6);
      QVector c = random_vec(g, n);
      LpResult r = lp_maximize(P.A(), P.b(), c);
      BOOST_TEST_REQUIRE(r.optimal());
      BOOST_TEST(r.value == brute_support(P.vertices(), c));
    }
}

BOOST_AUTO_TEST_SUITE_END()
