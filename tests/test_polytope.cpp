// Polytope: answers worked out by hand (boxes, simplices, maps, projections).
#include <boost/test/unit_test.hpp>

#include "test_polytope_util.h"

using namespace tubecert;
using namespace tubecert::test;

namespace {

Polytope B(std::initializer_list<Rational> lo, std::initializer_list<Rational> hi) { return Polytope::box(vec(lo), vec(hi)); }

}  // namespace

BOOST_AUTO_TEST_SUITE(polytope_known_answers)

BOOST_AUTO_TEST_CASE(box_canonical_forms_2d) {
  Polytope P = B({q(-1), q(-2)}, {q(3), q(5)});
  // Vertices counter-clockwise from the lowest (then leftmost) vertex.
  BOOST_TEST(same(P.vertices(), mat({{q(-1), q(-2)}, {q(3), q(-2)}, {q(3), q(5)}, {q(-1), q(5)}})));
  // Facets in edge order: bottom, right, top, left, with max-norm-1 normals.
  BOOST_TEST(same(P.A(), mat({{q(0), q(-1)}, {q(1), q(0)}, {q(0), q(1)}, {q(-1), q(0)}})));
  BOOST_TEST(same(P.b(), vec({q(2), q(3), q(5), q(1)})));
  BOOST_TEST(P.num_facets() == 4);
  BOOST_TEST(P.num_equalities() == 0);
  BOOST_TEST(P.affine_dim() == 2);
  BOOST_TEST(P.is_full_dimensional());
}

BOOST_AUTO_TEST_CASE(box_minkowski_and_pontryagin) {
  Polytope P = B({q(-1), q(-1)}, {q(1), q(1)});
  Polytope Q = B({q(-2), q(0)}, {q(3), q("1/2")});
  Polytope S = B({q(-3), q(-1)}, {q(4), q("3/2")});
  BOOST_TEST((P.minkowski_sum(Q) == S));
  BOOST_TEST((S.pontryagin_difference(Q) == P));
  BOOST_TEST((S.pontryagin_difference(P) == Q));
  // A box that does not fit gives the empty set.
  BOOST_TEST(P.pontryagin_difference(Q).is_empty());
  // 3-D and 4-D.
  Polytope P3 = B({q(-1), q(0), q(2)}, {q(1), q(1), q(5)});
  Polytope Q3 = B({q("-1/3"), q(-2), q(0)}, {q(0), q(2), q(1)});
  Polytope S3 = B({q("-4/3"), q(-2), q(2)}, {q(1), q(3), q(6)});
  BOOST_TEST((P3.minkowski_sum(Q3) == S3));
  BOOST_TEST((S3.pontryagin_difference(Q3) == P3));
  Polytope P4 = B({q(0), q(0), q(0), q(0)}, {q(1), q(2), q(3), q(4)});
  Polytope Q4 = B({q(-1), q(-1), q(-1), q(-1)}, {q(1), q(1), q(1), q(1)});
  Polytope S4 = B({q(-1), q(-1), q(-1), q(-1)}, {q(2), q(3), q(4), q(5)});
  BOOST_TEST((P4.minkowski_sum(Q4) == S4));
  BOOST_TEST((S4.pontryagin_difference(Q4) == P4));
}

BOOST_AUTO_TEST_CASE(box_support) {
  Polytope P = B({q(-1), q(2), q(-3)}, {q(4), q(5), q("1/2")});
  // h(a) = Σ_j max(a_j lo_j, a_j hi_j).
  BOOST_TEST(P.support(vec({q(1), q(0), q(0)})) == q(4));
  BOOST_TEST(P.support(vec({q(-1), q(0), q(0)})) == q(1));
  BOOST_TEST(P.support(vec({q(2), q(-1), q(3)})) == Rational(q(8) - q(2) + q("3/2")));
  BOOST_TEST(P.support(vec({q(0), q(0), q(0)})) == q(0));
  Polytope R = B({q(-1), q(2)}, {q(4), q(5)});
  BOOST_TEST(R.support(vec({q(1), q(1)})) == q(9));
  BOOST_TEST(R.support(vec({q(-1), q(1)})) == q(6));
  BOOST_TEST(R.support(vec({q(-1), q(-1)})) == q(-1));
  BOOST_TEST(R.support(vec({q(1), q(-1)})) == q(2));
  BOOST_TEST(R.support(vec({q(0), q(-3)})) == q(-6));
  BOOST_TEST(same(R.support_vertex(vec({q(1), q(1)})), vec({q(4), q(5)})));
}

BOOST_AUTO_TEST_CASE(volumes) {
  BOOST_TEST(B({q(-1), q(-2)}, {q(3), q(5)}).volume() == q(28));
  BOOST_TEST(B({q(0), q(0), q(0)}, {q(2), q(3), q("1/2")}).volume() == q(3));
  BOOST_TEST(B({q(0), q(0), q(0), q(0)}, {q(1), q(2), q(3), q(4)}).volume() == q(24));
  BOOST_TEST(B({q(2)}, {q(7)}).volume() == q(5));
  Polytope T = Polytope::from_vertices(mat({{q(0), q(0)}, {q(4), q(0)}, {q(0), q(3)}}));
  BOOST_TEST(T.volume() == q(6));
  // Standard simplices: 1/n!.
  Polytope S3 = Polytope::from_vertices(mat({{q(0), q(0), q(0)}, {q(1), q(0), q(0)}, {q(0), q(1), q(0)}, {q(0), q(0), q(1)}}));
  BOOST_TEST(S3.volume() == q("1/6"));
  QMatrix V4 = QMatrix::Zero(5, 4);
  for (int i = 0; i < 4; ++i) V4(i + 1, i) = 2;
  BOOST_TEST(Polytope::from_vertices(V4).volume() == q("2/3"));
  // Octahedron |x|+|y|+|z| <= 1: volume 4/3.
  QMatrix O = QMatrix::Zero(6, 3);
  for (int i = 0; i < 3; ++i) {
    O(2 * i, i) = 1;
    O(2 * i + 1, i) = -1;
  }
  BOOST_TEST(Polytope::from_vertices(O).volume() == q("4/3"));
}

BOOST_AUTO_TEST_CASE(linear_map_rotation_scaling) {
  // M = 2·R(θ) with cos θ = 3/5, sin θ = 4/5 maps the square [-1,1]² to a square of side 4
  // rotated by θ: area 16 (= det M · 4 = 4 · 4).
  Polytope S = B({q(-1), q(-1)}, {q(1), q(1)});
  QMatrix M = mat({{q("6/5"), q("-8/5")}, {q("8/5"), q("6/5")}});
  Polytope R = S.linear_map(M);
  BOOST_TEST(R.volume() == q(16));
  BOOST_TEST(R.num_vertices() == 4);
  // Corners: M·(1,1) = (-2/5, 14/5), M·(1,-1) = (14/5, 2/5), M·(-1,-1) = (2/5, -14/5),
  // M·(-1,1) = (-14/5, -2/5); listed counter-clockwise from the lowest.
  BOOST_TEST(same(R.vertices(), mat({{q("2/5"), q("-14/5")}, {q("14/5"), q("2/5")}, {q("-2/5"), q("14/5")}, {q("-14/5"), q("-2/5")}})));
  // A reflection reverses the orientation; the canonical form is still counter-clockwise.
  Polytope F = S.linear_map(mat({{q(0), q(1)}, {q(1), q(0)}}));
  BOOST_TEST((F == S));
  Polytope T = Polytope::from_vertices(mat({{q(0), q(0)}, {q(2), q(0)}, {q(0), q(1)}}));
  Polytope Tm = T.linear_map(mat({{q(-1), q(0)}, {q(0), q(1)}}));
  BOOST_TEST((Tm == Polytope::from_vertices(mat({{q(0), q(0)}, {q(-2), q(0)}, {q(0), q(1)}}))));
  // Singular map: the square collapses onto the segment y = x, x ∈ [-2, 2].
  Polytope D = S.linear_map(mat({{q(1), q(1)}, {q(1), q(1)}}));
  BOOST_TEST(D.affine_dim() == 1);
  BOOST_TEST((D == Polytope::from_vertices(mat({{q(-2), q(-2)}, {q(2), q(2)}}))));
  // Non-square: R² → R¹ and R² → R³.
  BOOST_TEST((S.linear_map(mat({{q(1), q(2)}})) == B({q(-3)}, {q(3)})));
  Polytope L = S.linear_map(mat({{q(1), q(0)}, {q(0), q(1)}, {q(1), q(1)}}));
  BOOST_TEST(L.dim() == 3);
  BOOST_TEST(L.affine_dim() == 2);
  BOOST_TEST(L.num_vertices() == 4);
}

BOOST_AUTO_TEST_CASE(preimage_known) {
  Polytope P = B({q(-1), q(-1)}, {q(1), q(1)});
  // {x : diag(2, 1/2) x ∈ [-1,1]²} = [-1/2, 1/2] × [-2, 2].
  BOOST_TEST((P.preimage(mat({{q(2), q(0)}, {q(0), q("1/2")}})) == B({q("-1/2"), q(-2)}, {q("1/2"), q(2)})));
  // {t : (t, 2t) ∈ [-1,1]²} = [-1/2, 1/2].
  BOOST_TEST((P.preimage(mat({{q(1)}, {q(2)}})) == B({q("-1/2")}, {q("1/2")})));
  // {x ∈ R² : x_1 + x_2 ∈ [-1, 1]} is unbounded.
  BOOST_CHECK_THROW(B({q(-1)}, {q(1)}).preimage(mat({{q(1), q(1)}})), std::invalid_argument);
  // 3-D: a shear.
  Polytope C = B({q(0), q(0), q(0)}, {q(1), q(1), q(1)});
  QMatrix Sh = mat({{q(1), q(1), q(0)}, {q(0), q(1), q(0)}, {q(0), q(0), q(1)}});
  Polytope Pre = C.preimage(Sh);
  BOOST_TEST(Pre.volume() == q(1));
  BOOST_TEST((Pre.linear_map(Sh) == C));
}

BOOST_AUTO_TEST_CASE(projection_known) {
  Polytope C = B({q(-1), q(2), q(-3)}, {q(4), q(5), q(6)});
  BOOST_TEST((C.project({0, 2}) == B({q(-1), q(-3)}, {q(4), q(6)})));
  BOOST_TEST((C.project({2, 0}) == B({q(-3), q(-1)}, {q(6), q(4)})));
  BOOST_TEST((C.project({1}) == B({q(2)}, {q(5)})));
  // Simplex conv(0, e1, e2, e3) onto (x, y): the triangle conv(0, e1, e2).
  Polytope S = Polytope::from_vertices(mat({{q(0), q(0), q(0)}, {q(1), q(0), q(0)}, {q(0), q(1), q(0)}, {q(0), q(0), q(1)}}));
  BOOST_TEST((S.project({0, 1}) == Polytope::from_vertices(mat({{q(0), q(0)}, {q(1), q(0)}, {q(0), q(1)}}))));
  // The same simplex in H-form, Fourier–Motzkin path: x, y, z >= 0, x + y + z <= 1.
  QMatrix A = mat({{q(-1), q(0), q(0)}, {q(0), q(-1), q(0)}, {q(0), q(0), q(-1)}, {q(1), q(1), q(1)}});
  QVector b = vec({q(0), q(0), q(0), q(1)});
  Polytope H = B({q(-5), q(-5), q(-5)}, {q(5), q(5), q(5)}).intersect_halfspaces(A, b);  // lazy H-form
  BOOST_TEST((H.project({1, 2}) == Polytope::from_vertices(mat({{q(0), q(0)}, {q(1), q(0)}, {q(0), q(1)}}))));
  BOOST_TEST((H == S));
  // 4-D box onto 2 coordinates.
  Polytope C4 = B({q(0), q(1), q(2), q(3)}, {q(1), q(2), q(3), q(4)});
  BOOST_TEST((C4.project({3, 1}) == B({q(3), q(1)}, {q(4), q(2)})));
  BOOST_CHECK_THROW(C4.project({0, 0}), std::invalid_argument);
  BOOST_CHECK_THROW(C4.project({4}), std::invalid_argument);
  BOOST_CHECK_THROW(C4.project({}), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(halfspaces_with_redundancy) {
  // Square with a redundant row, a duplicated row and a row touching a corner.
  QMatrix A = mat({{q(1), q(0)}, {q(-1), q(0)}, {q(0), q(1)}, {q(0), q(-1)}, {q(1), q(1)}, {q(2), q(0)}, {q(1), q(1)}});
  QVector b = vec({q(1), q(1), q(1), q(1), q(5), q(2), q(2)});
  Polytope P = Polytope::from_halfspaces(A, b);
  BOOST_TEST((P == B({q(-1), q(-1)}, {q(1), q(1)})));
  BOOST_TEST(P.num_facets() == 4);
  // A cut through the corner region: x + y <= 1 on the unit square [0,1]²: triangle.
  Polytope U = B({q(0), q(0)}, {q(1), q(1)}).intersect_halfspaces(mat({{q(1), q(1)}}), vec({q(1)}));
  BOOST_TEST(U.volume() == q("1/2"));
  BOOST_TEST(U.num_vertices() == 3);
  BOOST_TEST(same(U.A().row(1), mat({{q(1), q(1)}}).row(0)));  // the hypotenuse, max-norm 1
  // 3-D cube with redundant rows.
  QMatrix A3(8, 3);
  A3 << q(1), q(0), q(0), q(-1), q(0), q(0), q(0), q(1), q(0), q(0), q(-1), q(0), q(0), q(0), q(1), q(0), q(0), q(-1),
      q(1), q(1), q(1), q(3), q(0), q(0);
  QVector b3(8);
  b3 << q(1), q(1), q(1), q(1), q(1), q(1), q(3), q(3);
  Polytope C = Polytope::from_halfspaces(A3, b3);
  BOOST_TEST(C.num_facets() == 6);
  BOOST_TEST(C.num_vertices() == 8);
  BOOST_TEST(C.volume() == q(8));
}

BOOST_AUTO_TEST_CASE(scale_translate_chebyshev) {
  Polytope T = Polytope::from_vertices(mat({{q(0), q(0)}, {q(2), q(0)}, {q(0), q(2)}}));
  BOOST_TEST(T.scale(q(3)).volume() == q(18));
  BOOST_TEST((T.scale(q(-1)) == Polytope::from_vertices(mat({{q(0), q(0)}, {q(-2), q(0)}, {q(0), q(-2)}}))));
  BOOST_TEST((T.scale(q(0)) == Polytope::point(vec({q(0), q(0)}))));
  BOOST_TEST((T.translate(vec({q(1), q(-1)})) == Polytope::from_vertices(mat({{q(1), q(-1)}, {q(3), q(-1)}, {q(1), q(1)}}))));
  // Largest cube c + r[-1,1]² in the triangle x, y >= 0, x + y <= 2: the LP is
  // -c_x + r <= 0, -c_y + r <= 0, c_x + c_y + 2r <= 2 (the normal (1,1) has 1-norm 2), so
  // 4r <= 2: r = 1/2.
  auto [c, r] = T.chebyshev_center();
  BOOST_TEST(r == q("1/2"));
  BOOST_TEST(T.contains(c));
  // A box: the largest cube has half the shortest side.
  auto [c2, r2] = B({q(0), q(0), q(0)}, {q(4), q(2), q(6)}).chebyshev_center();
  BOOST_TEST(r2 == q(1));
  BOOST_TEST(c2(1) == q(1));
  // 3-D scale/translate keep the canonical forms.
  Polytope C = B({q(0), q(0), q(0)}, {q(1), q(2), q(3)});
  BOOST_TEST((C.scale(q(2)) == B({q(0), q(0), q(0)}, {q(2), q(4), q(6)})));
  BOOST_TEST((C.scale(q(-1)) == B({q(-1), q(-2), q(-3)}, {q(0), q(0), q(0)})));
  BOOST_TEST((C.translate(vec({q(1), q(1), q(1)})) == B({q(1), q(1), q(1)}, {q(2), q(3), q(4)})));
  BOOST_TEST(same(C.scale(q(2)).A(), B({q(0), q(0), q(0)}, {q(2), q(4), q(6)}).A()));
  BOOST_TEST(same(C.translate(vec({q(1), q(1), q(1)})).b(), B({q(1), q(1), q(1)}, {q(2), q(3), q(4)}).b()));
}

BOOST_AUTO_TEST_CASE(bounding_box_interior_point_and_export) {
  Polytope T = Polytope::from_vertices(mat({{q(0), q(0)}, {q(3), q(0)}, {q(0), q(3)}, {q(1), q(1)}}));
  auto [lo, hi] = T.bounding_box();
  BOOST_TEST(same(lo, vec({q(0), q(0)})));
  BOOST_TEST(same(hi, vec({q(3), q(3)})));
  BOOST_TEST(T.num_vertices() == 3);  // (1,1) is not extreme
  BOOST_TEST(same(T.interior_point(), vec({q(1), q(1)})));
  BOOST_TEST(B({q(-1), q(-1)}, {q(1), q("1/2")}).to_mpt3("X") ==
             "X = Polyhedron('H', [0, -1, 1; 1, 0, 1; 0, 1, 1/2; -1, 0, 1]);");
  BOOST_TEST(Polytope::point(vec({q(1), q(2)})).to_mpt3() == "P = Polyhedron('He', [1, 0, 1; 0, 1, 2]);");
  BOOST_TEST(Polytope::empty(2).to_mpt3() == "P = Polyhedron('H', [0, 0, -1]);");
  BOOST_TEST(B({q(-1), q(-1)}, {q(1), q("1/2")}).to_mpt3("X", false) ==
             "X = Polyhedron('H', [0, -1, 1; 1, 0, 1; 0, 1, 0.5; -1, 0, 1]);");
  Eigen::MatrixXd Ad = B({q(-1), q(-1)}, {q(1), q("1/2")}).A_double();
  BOOST_TEST(Ad(2, 1) == 1.0);
  BOOST_TEST(B({q(-1), q(-1)}, {q(1), q("1/2")}).b_double()(2) == 0.5);
  BOOST_TEST(T.vertices_double()(1, 0) == 3.0);
}

BOOST_AUTO_TEST_SUITE_END()
