// Polytope: the empty set, points, segments, lower-dimensional sets, unbounded input.
#include <boost/test/unit_test.hpp>

#include <thread>

#include "test_polytope_util.h"

using namespace tubecert;
using namespace tubecert::test;

BOOST_AUTO_TEST_SUITE(polytope_degenerate)

BOOST_AUTO_TEST_CASE(empty_set) {
  for (Eigen::Index n : {1, 2, 3}) {
    BOOST_TEST_CONTEXT("n=" << n) {
      Polytope U = Polytope::box(QVector::Constant(n, Rational(-1)), QVector::Constant(n, Rational(1)));
      Polytope V = U.translate(QVector::Constant(n, Rational(3)));
      Polytope E = U.intersect(V);  // disjoint boxes
      BOOST_TEST(E.is_empty());
      BOOST_TEST(E.dim() == n);
      BOOST_TEST(E.affine_dim() == -1);
      BOOST_TEST(E.volume() == 0);
      BOOST_TEST(E.num_vertices() == 0);
      BOOST_TEST(E.num_facets() == 0);
      BOOST_TEST(E.A().rows() == 1);
      BOOST_TEST(E.A().isZero());
      BOOST_TEST(E.b()(0) == -1);
      BOOST_TEST(!E.contains(QVector::Zero(n)));
      BOOST_TEST(U.contains(E));
      BOOST_TEST(E.contains(E));
      BOOST_TEST(!E.contains(U));
      BOOST_TEST((E == Polytope::empty(n)));
      BOOST_TEST(E.minkowski_sum(U).is_empty());
      BOOST_TEST((E.hull(U) == U));
      BOOST_TEST(U.pontryagin_difference(U.scale(Rational(2))).is_empty());
      BOOST_CHECK_THROW(U.pontryagin_difference(E), std::invalid_argument);
      BOOST_CHECK_THROW(E.support(QVector::Zero(n)), std::invalid_argument);
      BOOST_CHECK_THROW(E.interior_point(), std::invalid_argument);
      BOOST_CHECK_THROW(E.bounding_box(), std::invalid_argument);
      BOOST_CHECK_THROW(E.chebyshev_center(), std::invalid_argument);
      BOOST_TEST(E.linear_map(QMatrix::Identity(n, n)).is_empty());
      BOOST_TEST(E.project({0}).is_empty());
      auto m = U.containment_margin(E);
      BOOST_TEST(m.holds);
      BOOST_TEST(m.row == -1);
      auto m2 = E.containment_margin(U);
      BOOST_TEST(!m2.holds);
      BOOST_TEST(m2.margin == -1);
      // Infeasible H-input (with normals that do not span) is the empty set, not an error.
      QMatrix A = QMatrix::Zero(2, n);
      A(0, 0) = 1;
      A(1, 0) = -1;
      QVector b(2);
      b << 0, -1;  // x_0 <= 0 and x_0 >= 1
      BOOST_TEST(Polytope::from_halfspaces(A, b).is_empty());
      // A zero row with a negative right-hand side.
      BOOST_TEST(Polytope::from_halfspaces(QMatrix::Zero(1, n), vec({q(-1)})).is_empty());
    }
  }
  Polytope D;
  BOOST_TEST(D.dim() == 0);
  BOOST_TEST(D.is_empty());
}

BOOST_AUTO_TEST_CASE(unbounded_input_rejected) {
  // Half-line, half-plane, strip, slab in 3-D, no rows at all.
  BOOST_CHECK_THROW(Polytope::from_halfspaces(mat({{q(1)}}), vec({q(2)})), std::invalid_argument);
  BOOST_CHECK_THROW(Polytope::from_halfspaces(mat({{q(1), q(1)}}), vec({q(2)})), std::invalid_argument);
  BOOST_CHECK_THROW(Polytope::from_halfspaces(mat({{q(1), q(0)}, {q(-1), q(0)}}), vec({q(1), q(1)})), std::invalid_argument);
  BOOST_CHECK_THROW(Polytope::from_halfspaces(mat({{q(0), q(0), q(1)}, {q(0), q(0), q(-1)}}), vec({q(1), q(1)})),
                    std::invalid_argument);
  BOOST_CHECK_THROW(Polytope::from_halfspaces(QMatrix(0, 2), QVector(0)), std::invalid_argument);
  // A cone that is bounded in 3 of 4 axis directions in 2-D: x >= 0, y >= 0, y <= x.
  BOOST_CHECK_THROW(Polytope::from_halfspaces(mat({{q(-1), q(0)}, {q(0), q(-1)}, {q(-1), q(1)}}), vec({q(0), q(0), q(0)})),
                    std::invalid_argument);
  // Size errors.
  BOOST_CHECK_THROW(Polytope::from_halfspaces(mat({{q(1), q(0)}}), vec({q(1), q(2)})), std::invalid_argument);
  BOOST_CHECK_THROW(Polytope::from_vertices(QMatrix(3, 0)), std::invalid_argument);
  Polytope S = Polytope::box(vec({q(0), q(0)}), vec({q(1), q(1)}));
  BOOST_CHECK_THROW(S.intersect(Polytope::box(vec({q(0)}), vec({q(1)}))), std::invalid_argument);
  BOOST_CHECK_THROW(S.linear_map(QMatrix::Identity(3, 3)), std::invalid_argument);
  BOOST_CHECK_THROW(S.contains(vec({q(0)})), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(single_point) {
  for (Eigen::Index n : {1, 2, 3}) {
    BOOST_TEST_CONTEXT("n=" << n) {
      QVector p(n);
      for (Eigen::Index j = 0; j < n; ++j) p(j) = qq(static_cast<long>(j) + 1, 3);
      Polytope P = Polytope::point(p);
      BOOST_TEST(P.affine_dim() == 0);
      BOOST_TEST(P.num_vertices() == 1);
      BOOST_TEST(P.num_equalities() == n);
      BOOST_TEST(P.num_facets() == 0);
      BOOST_TEST(P.A().rows() == 2 * n);
      BOOST_TEST(P.volume() == 0);
      BOOST_TEST(P.contains(p));
      BOOST_TEST(!P.contains(QVector(p + QVector::Constant(n, Rational(1, 1000)))));
      // The same point from other descriptions.
      BOOST_TEST((Polytope::box(p, p) == P));
      QMatrix V(3, n);
      V.row(0) = V.row(1) = V.row(2) = p.transpose();
      BOOST_TEST((Polytope::from_vertices(V) == P));
      BOOST_TEST((Polytope::from_halfspaces(P.A(), P.b()) == P));
      auto [E, f] = P.affine_hull();
      BOOST_TEST(same(E, QMatrix::Identity(n, n)));
      BOOST_TEST(same(f, p));
      // Point ⊕ set = translation; set ⊖ point = translation back.
      Polytope U = Polytope::box(QVector::Constant(n, Rational(-1)), QVector::Constant(n, Rational(1)));
      BOOST_TEST((U.minkowski_sum(P) == U.translate(p)));
      BOOST_TEST((U.pontryagin_difference(P) == U.translate(-p)));
      BOOST_TEST(U.contains(P));
      BOOST_TEST(!P.contains(U));
      BOOST_TEST(same(P.support_vertex(QVector::Constant(n, Rational(1))), p));
      BOOST_TEST(same(P.interior_point(), p));
      auto [c, r] = P.chebyshev_center();
      BOOST_TEST(r == 0);
      BOOST_TEST(same(c, p));
    }
  }
}

BOOST_AUTO_TEST_CASE(segment_in_the_plane) {
  Polytope S = Polytope::from_vertices(mat({{q(2), q(3)}, {q(0), q(0)}, {q(1), q("3/2")}}));
  BOOST_TEST(S.affine_dim() == 1);
  BOOST_TEST(S.num_vertices() == 2);
  BOOST_TEST(same(S.vertices(), mat({{q(0), q(0)}, {q(2), q(3)}})));
  BOOST_TEST(S.num_equalities() == 1);
  BOOST_TEST(S.num_facets() == 2);
  // Affine hull x − (2/3) y = 0 (pivot in column 0).
  auto [E, f] = S.affine_hull();
  BOOST_TEST(same(E, mat({{q(1), q("-2/3")}})));
  BOOST_TEST(f(0) == 0);
  // Facets relative to the line: 0 <= y <= 3.
  BOOST_TEST(same(S.A().bottomRows(2), mat({{q(0), q(1)}, {q(0), q(-1)}})));
  BOOST_TEST(same(S.b().tail(2), vec({q(3), q(0)})));
  BOOST_TEST(S.contains(vec({q(1), q("3/2")})));
  BOOST_TEST(!S.contains(vec({q(1), q("3/2") + q("1/1000000")})));
  BOOST_TEST(!S.contains(vec({q(-2), q(-3)})));
  BOOST_TEST(S.volume() == 0);
  // The same segment from H-input with an equality pair, and from redundant rows.
  Polytope H = Polytope::from_halfspaces(mat({{q(3), q(-2)}, {q(-3), q(2)}, {q(1), q(0)}, {q(-1), q(0)}, {q(1), q(1)}}),
                                         vec({q(0), q(0), q(2), q(0), q(100)}));
  BOOST_TEST((H == S));
  BOOST_TEST(same(H.A(), S.A()));
  // Horizontal segment: equality y = 1, facets ±x.
  Polytope Hz = Polytope::box(vec({q(-1), q(1)}), vec({q(2), q(1)}));
  BOOST_TEST(Hz.affine_dim() == 1);
  BOOST_TEST(same(Hz.A(), mat({{q(0), q(1)}, {q(0), q(-1)}, {q(1), q(0)}, {q(-1), q(0)}})));
  BOOST_TEST(same(Hz.b(), vec({q(1), q(-1), q(2), q(1)})));
  // Segment ⊕ segment: a parallelogram of area |cross| = |(2,3) × (−1,1)| = 5.
  Polytope T = Polytope::from_vertices(mat({{q(0), q(0)}, {q(-1), q(1)}}));
  Polytope Pg = S.minkowski_sum(T);
  BOOST_TEST(Pg.num_vertices() == 4);
  BOOST_TEST(Pg.volume() == 5);
  // Parallel segments: the sum is a segment.
  Polytope S2 = S.scale(q(2)).translate(vec({q(1), q(0)}));
  Polytope Ss = S.minkowski_sum(S2);
  BOOST_TEST(Ss.affine_dim() == 1);
  BOOST_TEST((Ss == Polytope::from_vertices(mat({{q(1), q(0)}, {q(7), q(9)}}))));
  // Containment with lower-dimensional sets.
  Polytope Sq = Polytope::box(vec({q(0), q(0)}), vec({q(2), q(3)}));
  BOOST_TEST(Sq.contains(S));
  BOOST_TEST(!S.contains(Sq));
  BOOST_TEST(S.contains(Polytope::point(vec({q("1/2"), q("3/4")}))));
  BOOST_TEST(!S.contains(Polytope::point(vec({q("1/2"), q("1/2")}))));
  BOOST_TEST(S.contains(Polytope::from_vertices(mat({{q("1/2"), q("3/4")}, {q(1), q("3/2")}}))));
  auto m = S.containment_margin(Sq);
  BOOST_TEST(!m.holds);
  BOOST_TEST(m.row < 2);  // the violated rows are the equality pair
  // Intersections that produce lower-dimensional sets.
  Polytope A = Polytope::box(vec({q(0), q(0)}), vec({q(1), q(1)}));
  Polytope Bx = Polytope::box(vec({q(1), q(0)}), vec({q(2), q(1)}));
  Polytope edge = A.intersect(Bx);
  BOOST_TEST(edge.affine_dim() == 1);
  BOOST_TEST((edge == Polytope::from_vertices(mat({{q(1), q(0)}, {q(1), q(1)}}))));
  Polytope C = Polytope::box(vec({q(1), q(1)}), vec({q(2), q(2)}));
  BOOST_TEST((A.intersect(C) == Polytope::point(vec({q(1), q(1)}))));
  // Segment ⊖ shorter parallel segment: a segment; ⊖ a non-parallel one: empty.
  Polytope half = Polytope::from_vertices(mat({{q(0), q(0)}, {q(1), q("3/2")}}));
  BOOST_TEST((S.pontryagin_difference(half) == half));
  BOOST_TEST(S.pontryagin_difference(T).is_empty());
  // Projection of a segment and the segment's support.
  BOOST_TEST(S.support(vec({q(1), q(1)})) == 5);
  BOOST_TEST(S.support(vec({q(-3), q(2)})) == 0);
  BOOST_TEST((S.project({1}) == Polytope::box(vec({q(0)}), vec({q(3)}))));
}

BOOST_AUTO_TEST_CASE(lower_dimensional_in_3d) {
  // A triangle in the plane z = 1.
  Polytope T = Polytope::from_vertices(mat({{q(0), q(0), q(1)}, {q(2), q(0), q(1)}, {q(0), q(2), q(1)}, {q("1/2"), q("1/2"), q(1)}}));
  BOOST_TEST(T.affine_dim() == 2);
  BOOST_TEST(T.num_vertices() == 3);
  BOOST_TEST(T.num_equalities() == 1);
  BOOST_TEST(T.num_facets() == 3);
  BOOST_TEST(T.volume() == 0);
  auto [E, f] = T.affine_hull();
  BOOST_TEST(same(E, mat({{q(0), q(0), q(1)}})));
  BOOST_TEST(f(0) == 1);
  // The same set from H-input with implicit equalities z <= 1, z >= 1.
  Polytope H = Polytope::from_halfspaces(
      mat({{q(0), q(0), q(1)}, {q(0), q(0), q(-1)}, {q(-1), q(0), q(0)}, {q(0), q(-1), q(0)}, {q(1), q(1), q(0)}}),
      vec({q(1), q(-1), q(0), q(0), q(2)}));
  BOOST_TEST((H == T));
  BOOST_TEST(same(H.A(), T.A()));
  BOOST_TEST(same(H.b(), T.b()));
  BOOST_TEST(T.contains(vec({q("1/2"), q("1/2"), q(1)})));
  BOOST_TEST(!T.contains(vec({q("1/2"), q("1/2"), q("1001/1000")})));
  Polytope C = Polytope::box(vec({q(0), q(0), q(0)}), vec({q(2), q(2), q(2)}));
  BOOST_TEST(C.contains(T));
  BOOST_TEST(!T.contains(C));
  BOOST_TEST((T.project({0, 1}) == Polytope::from_vertices(mat({{q(0), q(0)}, {q(2), q(0)}, {q(0), q(2)}}))));
  // A segment in 3-D, and T ⊕ segment across the plane: a prism of volume 2 · 1 = 2.
  Polytope Sg = Polytope::from_vertices(mat({{q(0), q(0), q(0)}, {q(0), q(0), q(1)}}));
  BOOST_TEST(Sg.affine_dim() == 1);
  BOOST_TEST(Sg.num_equalities() == 2);
  BOOST_TEST(T.minkowski_sum(Sg).volume() == 2);
  BOOST_TEST((T.minkowski_sum(Sg).pontryagin_difference(Sg) == T));
}

BOOST_AUTO_TEST_CASE(concurrent_lazy_cache) {
  // Several threads query the same lazily described 3-D set at once.
  Polytope C = Polytope::box(vec({q(-1), q(-1), q(-1)}), vec({q(1), q(1), q(1)}));
  Polytope P = C.intersect_halfspaces(mat({{q(1), q(1), q(1)}}), vec({q(1)}));
  std::vector<std::thread> ts;
  std::vector<int> nv(4, 0);
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([&, t] { nv[static_cast<std::size_t>(t)] = static_cast<int>(P.num_vertices() + P.num_facets()); });
  for (auto& th : ts) th.join();
  for (int v : nv) BOOST_TEST(v == 7 + 7);  // cube cut by x+y+z <= 1: 7 vertices, 7 facets
}

BOOST_AUTO_TEST_SUITE_END()
