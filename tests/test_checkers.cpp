// The independent checkers of the exact kernels, handed wrong answers (issue 8): the face-
// structure check of the n-D hull (geometry/hull_nd.h: certify_hull, face_structure_closed) and
// the certificate of the planar half-plane intersection (geometry/polygon2d.h:
// certify_halfplane_polygon). Every wrong answer below is built by hand and must be rejected;
// the right answer next to it must be accepted, so a checker that rejects everything fails too.
// The (M20) stopping rule, the third checker of the issue, is tested in test_invariance.cpp.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <vector>

#include "geometry/hull_nd.h"
#include "geometry/polygon2d.h"
#include "test_polytope_util.h"

using namespace tubecert;
using namespace tubecert::test;
namespace gd = tubecert::geometry_detail;
namespace pl = tubecert::geometry_detail::planar;

namespace {

using Facets = std::vector<gd::IntFacet>;
using Index = Eigen::Index;

gd::IntFacet facet(std::initializer_list<long> row) {
  gd::IntFacet f;
  for (long x : row) f.emplace_back(x);
  return f;
}

std::vector<Index> all_rows(const QMatrix& V) {
  std::vector<Index> r;
  for (Index i = 0; i < V.rows(); ++i) r.push_back(i);
  return r;
}

// The unit cube [0, 1]³: vertex i has coordinates (bit 0, bit 1, bit 2) of i; row 8 is the
// centre (1/2, 1/2, 1/2), a point of the set that is not extreme.
QMatrix cube_with_centre() {
  QMatrix V(9, 3);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 3; ++j) V(i, j) = (i >> j) & 1;
  for (int j = 0; j < 3; ++j) V(8, j) = qq(1, 2);
  return V;
}

// Its six facets, x_j <= 1 and −x_j <= 0, as integer rows [a, c].
Facets cube_facets() {
  return {facet({1, 0, 0, 1}), facet({-1, 0, 0, 0}), facet({0, 1, 0, 1}),
          facet({0, -1, 0, 0}), facet({0, 0, 1, 1}), facet({0, 0, -1, 0})};
}

// The vertices of the cube on facet x_j = v (v = 0 or 1), by hand from the bit pattern.
std::vector<Index> cube_face(int j, int v) {
  std::vector<Index> r;
  for (int i = 0; i < 8; ++i)
    if (((i >> j) & 1) == v) r.push_back(i);
  return r;
}

std::vector<std::vector<Index>> cube_incidences() {
  std::vector<std::vector<Index>> F;
  for (int j = 0; j < 3; ++j)
    for (int v = 0; v < 2; ++v) F.push_back(cube_face(j, v));
  return F;
}

}  // namespace

// ---- the n-D hull: certify_hull and the face-structure check ---------------------------------

BOOST_AUTO_TEST_SUITE(hull_checker)

BOOST_AUTO_TEST_CASE(the_right_cube_is_accepted) {
  const QMatrix V = cube_with_centre();
  auto H = gd::certify_hull(V, cube_facets(), all_rows(V));
  BOOST_TEST_REQUIRE(H.has_value());
  BOOST_TEST(H->A.rows() == 6);
  std::vector<Index> got = H->vertex_rows;
  std::sort(got.begin(), got.end());
  BOOST_TEST(got == (std::vector<Index>{0, 1, 2, 3, 4, 5, 6, 7}));  // not the centre
  // And the face structure by incidence lists.
  BOOST_TEST(gd::face_structure_closed(V, cube_incidences(), 3));
}

// Any five of the six facets are a closed face structure nowhere: the facets next to the
// missing one lose an edge, that edge's neighbours an end point.
BOOST_AUTO_TEST_CASE(a_facet_list_missing_a_facet_is_rejected) {
  const QMatrix V = cube_with_centre();
  for (std::size_t drop = 0; drop < 6; ++drop) {
    Facets F = cube_facets();
    F.erase(F.begin() + static_cast<std::ptrdiff_t>(drop));
    BOOST_TEST(!gd::certify_hull(V, F, all_rows(V)).has_value(), "without facet " << drop);
    auto I = cube_incidences();
    I.erase(I.begin() + static_cast<std::ptrdiff_t>(drop));
    BOOST_TEST(!gd::face_structure_closed(V, I, 3), "incidences without facet " << drop);
  }
  // Two opposite facets missing (the remaining four form a closed "tube" of edges).
  Facets F = cube_facets();
  F.erase(F.begin(), F.begin() + 2);
  BOOST_TEST(!gd::certify_hull(V, F, all_rows(V)).has_value());
}

// Valid inequalities that are not facets: through an edge, through a vertex, through no point.
BOOST_AUTO_TEST_CASE(a_plane_that_is_not_a_facet_is_rejected) {
  const QMatrix V = cube_with_centre();
  for (const gd::IntFacet& extra : {facet({1, 1, 0, 2}),    // x + y <= 2: the edge x = y = 1
                                    facet({1, 1, 1, 3}),    // x + y + z <= 3: the vertex (1, 1, 1)
                                    facet({1, 0, 0, 2}),    // x <= 2: slack everywhere
                                    facet({-1, -1, 0, 0})}) {  // −x − y <= 0: the edge x = y = 0
    Facets F = cube_facets();
    F.push_back(extra);
    BOOST_TEST(!gd::certify_hull(V, F, all_rows(V)).has_value());
    // The same plane in place of a true facet.
    Facets G = cube_facets();
    G[0] = extra;
    BOOST_TEST(!gd::certify_hull(V, G, all_rows(V)).has_value());
  }
  // A plane that cuts the cube (some points beyond it) in place of x <= 1.
  Facets F = cube_facets();
  F[0] = facet({2, 0, 0, 1});  // x <= 1/2: the centre is on it, four vertices beyond
  BOOST_TEST(!gd::certify_hull(V, F, all_rows(V)).has_value());
}

BOOST_AUTO_TEST_CASE(a_point_outside_is_rejected) {
  QMatrix V = cube_with_centre();
  V.conservativeResize(10, 3);
  V(9, 0) = qq(3, 2);  // (3/2, 1/2, 1/2): beyond x <= 1
  V(9, 1) = qq(1, 2);
  V(9, 2) = qq(1, 2);
  BOOST_TEST(!gd::certify_hull(V, cube_facets(), all_rows(V)).has_value());
  // A point just beyond a facet by 1/10⁹.
  V(9, 0) = 1;
  V(9, 2) = 1 + qq(1, 1000000000);
  BOOST_TEST(!gd::certify_hull(V, cube_facets(), all_rows(V)).has_value());
  // The check covers the points it is given: without row 9 the cube is right.
  BOOST_TEST(gd::certify_hull(V, cube_facets(), {0, 1, 2, 3, 4, 5, 6, 7, 8}).has_value());
}

// Incidence lists with a wrong point set on one facet (what a wrong plane or a wrong
// incidence computation would produce); each must be rejected, the right lists accepted.
BOOST_AUTO_TEST_CASE(a_facet_with_the_wrong_vertex_set_is_rejected) {
  const QMatrix V = cube_with_centre();
  using L = std::vector<Index>;
  // Facet x = 0 is {0, 2, 4, 6}.
  BOOST_TEST((cube_face(0, 0) == L{0, 2, 4, 6}));
  for (const L& wrong : {L{0, 2, 4},           // a vertex missing
                         L{0, 2, 4, 6, 1},     // a vertex of x = 1 added
                         L{0, 2, 4, 6, 8},     // the centre added
                         L{0, 2, 5, 7},        // a diagonal rectangle (x = z), not a facet
                         L{0, 2}}) {           // an edge
    auto I = cube_incidences();
    I[1] = wrong;  // index 1 is (j = 0, v = 0)
    BOOST_TEST(!gd::face_structure_closed(V, I, 3));
  }
  // A square (d = 2) missing an edge, and a segment (d = 1) with one end point.
  const QMatrix S = mat({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  BOOST_TEST(gd::face_structure_closed(S, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}, 2));
  BOOST_TEST(!gd::face_structure_closed(S, {{0, 1}, {1, 2}, {2, 3}}, 2));
  BOOST_TEST(!gd::face_structure_closed(S, {{0, 1}, {1, 2}, {2, 3}, {3}}, 2));
  // The crossed quadrilateral 0-2-1-3 is closed combinatorially (the documented limit of the
  // face check alone); certify_hull rejects it because points lie beyond its diagonal lines.
  BOOST_TEST(gd::face_structure_closed(S, {{0, 2}, {2, 1}, {1, 3}, {3, 0}}, 2));
  BOOST_TEST(!gd::certify_hull(S, {facet({1, -1, 0}), facet({-1, 1, 0}), facet({1, 1, 1}), facet({-1, -1, -1})},
                               all_rows(S))
                  .has_value());
  BOOST_TEST(gd::certify_hull(S, {facet({0, -1, 0}), facet({1, 0, 1}), facet({0, 1, 1}), facet({-1, 0, 0})},
                              all_rows(S))
                 .has_value());
  BOOST_TEST(gd::face_structure_closed(S, {{0}, {1}}, 1));
  BOOST_TEST(!gd::face_structure_closed(S, {{0}}, 1));
  BOOST_TEST(!gd::face_structure_closed(S, {{0}, {1}, {2}}, 1));
}

// The 4-simplex conv{0, e1, …, e4} with the non-extreme point (1/5, …, 1/5) and a
// non-simplicial 3-D prism: every facet list missing one facet is rejected.
BOOST_AUTO_TEST_CASE(missing_facets_in_4d_and_on_a_prism) {
  {
    QMatrix V = QMatrix::Zero(6, 4);
    for (int j = 0; j < 4; ++j) V(j + 1, j) = 1;
    for (int j = 0; j < 4; ++j) V(5, j) = qq(1, 5);
    Facets F;
    for (int j = 0; j < 4; ++j) {
      gd::IntFacet f(5, mpz_class(0));
      f[static_cast<std::size_t>(j)] = -1;  // −x_j <= 0
      F.push_back(f);
    }
    F.push_back(facet({1, 1, 1, 1, 1}));  // Σ x <= 1
    auto H = gd::certify_hull(V, F, all_rows(V));
    BOOST_TEST_REQUIRE(H.has_value());
    BOOST_TEST(H->vertex_rows == (std::vector<Index>{0, 1, 2, 3, 4}));
    for (std::size_t drop = 0; drop < F.size(); ++drop) {
      Facets G = F;
      G.erase(G.begin() + static_cast<std::ptrdiff_t>(drop));
      BOOST_TEST(!gd::certify_hull(V, G, all_rows(V)).has_value(), "without facet " << drop);
    }
    Facets G = F;
    G.push_back(facet({1, 1, 0, 0, 1}));  // x1 + x2 <= 1: valid, touches a 2-face
    BOOST_TEST(!gd::certify_hull(V, G, all_rows(V)).has_value());
  }
  {
    // Triangle {(0,0), (2,0), (0,2)} × [0, 1]: two triangles and three quadrilaterals.
    const QMatrix V = mat({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}, {2, 0, 1}, {0, 2, 1}});
    const Facets F = {facet({0, 0, -1, 0}), facet({0, 0, 1, 1}), facet({-1, 0, 0, 0}),
                      facet({0, -1, 0, 0}), facet({1, 1, 0, 2})};
    BOOST_TEST_REQUIRE(gd::certify_hull(V, F, all_rows(V)).has_value());
    for (std::size_t drop = 0; drop < F.size(); ++drop) {
      Facets G = F;
      G.erase(G.begin() + static_cast<std::ptrdiff_t>(drop));
      BOOST_TEST(!gd::certify_hull(V, G, all_rows(V)).has_value(), "without facet " << drop);
    }
  }
}

// What the production path computes agrees with the hand answer (the checker is the one
// certified_hull runs).
BOOST_AUTO_TEST_CASE(certified_hull_of_the_cube_is_the_hand_answer) {
  const QMatrix V = cube_with_centre();
  auto H = gd::certified_hull(V);
  BOOST_TEST_REQUIRE(H.has_value());
  BOOST_TEST(H->A.rows() == 6);
  for (Index f = 0; f < H->A.rows(); ++f) {
    // Each row is ±e_j with offset 1 (for +) or 0 (for −).
    Index nz = 0, j = -1;
    for (Index c = 0; c < 3; ++c)
      if (sgn(H->A(f, c)) != 0) {
        ++nz;
        j = c;
      }
    BOOST_TEST_REQUIRE(nz == 1);
    BOOST_TEST((H->A(f, j) == 1 ? H->b(f) == 1 : (H->A(f, j) == -1 && H->b(f) == 0)));
  }
  BOOST_CHECK_THROW(gd::certify_hull(V, {facet({1, 0, 1})}, all_rows(V)), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

// ---- the planar half-plane intersection: certify_halfplane_polygon -----------------------------

BOOST_AUTO_TEST_SUITE(polygon_checker)

namespace {

// The line through p → q with the feasible side on the left: normal (d_y, −d_x), d = q − p.
pl::Line edge_line(const pl::Pt& p, const pl::Pt& q) {
  const Rational dx = q.x - p.x, dy = q.y - p.y;
  return pl::Line{dy, Rational(-dx), Rational(dy * p.x - dx * p.y)};
}

pl::Pt pt(const Rational& x, const Rational& y) { return pl::Pt{x, y}; }

// The unit square, counter-clockwise from the origin, and its four edge lines (line j carries
// edge j → j+1), by hand.
pl::Polygon unit_square() { return {pt(0, 0), pt(1, 0), pt(1, 1), pt(0, 1)}; }
std::vector<pl::Line> square_lines() {
  return {pl::Line{0, -1, 0}, pl::Line{1, 0, 1}, pl::Line{0, 1, 1}, pl::Line{-1, 0, 0}};
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_right_square_is_accepted) {
  auto P = pl::certify_halfplane_polygon(square_lines(), unit_square(), {0, 1, 2, 3});
  BOOST_TEST_REQUIRE(P.has_value());
  BOOST_TEST((*P == unit_square()));
  // Extra lines that hold: slack (x + y <= 3), and touching a vertex (x + y <= 2).
  std::vector<pl::Line> L = square_lines();
  L.push_back(pl::Line{1, 1, 3});
  L.push_back(pl::Line{1, 1, 2});
  P = pl::certify_halfplane_polygon(L, unit_square(), {0, 1, 2, 3});
  BOOST_TEST_REQUIRE(P.has_value());
  BOOST_TEST((*P == unit_square()));
  // Starting elsewhere on the cycle gives the same canonical polygon.
  P = pl::certify_halfplane_polygon(L, {pt(1, 1), pt(0, 1), pt(0, 0), pt(1, 0)}, {2, 3, 0, 1});
  BOOST_TEST_REQUIRE(P.has_value());
  BOOST_TEST((*P == unit_square()));
}

// A half-plane left out of the claimed polygon that the polygon violates: the square is not
// ∩ lines when x + y <= 3/2 is among them (it cuts off the corner (1, 1)).
BOOST_AUTO_TEST_CASE(a_violated_half_plane_is_rejected) {
  for (const pl::Line& cut : {pl::Line{1, 1, qq(3, 2)},           // cuts the corner (1, 1)
                              pl::Line{-1, 0, qq(-1, 1000000)},   // x >= 10⁻⁶: cuts the left edge
                              pl::Line{1, -1, qq(1, 2)},          // x − y <= 1/2: cuts (1, 0)
                              pl::Line{0, 1, qq(999999, 1000000)}}) {  // y <= 1 − 10⁻⁶
    std::vector<pl::Line> L = square_lines();
    L.push_back(cut);
    BOOST_TEST(!pl::certify_halfplane_polygon(L, unit_square(), {0, 1, 2, 3}).has_value());
    // The same line first in the list.
    L.insert(L.begin(), cut);
    L.pop_back();
    BOOST_TEST(!pl::certify_halfplane_polygon(L, unit_square(), {1, 2, 3, 4}).has_value());
  }
  // The true intersection with x + y <= 3/2 is certified.
  std::vector<pl::Line> L = square_lines();
  L.push_back(pl::Line{1, 1, qq(3, 2)});
  const pl::Polygon pent = {pt(0, 0), pt(1, 0), pt(1, qq(1, 2)), pt(qq(1, 2), 1), pt(0, 1)};
  auto P = pl::certify_halfplane_polygon(L, pent, {0, 1, 4, 2, 3});
  BOOST_TEST_REQUIRE(P.has_value());
  BOOST_TEST((*P == pent));
}

BOOST_AUTO_TEST_CASE(wrong_orientation_incidence_or_convexity_is_rejected) {
  // Clockwise order with the lines' feasible sides outside.
  const pl::Polygon cw = {pt(0, 0), pt(0, 1), pt(1, 1), pt(1, 0)};
  BOOST_TEST(!pl::certify_halfplane_polygon(square_lines(), cw, {3, 2, 1, 0}).has_value());
  // Clockwise with lines flipped to make the edges lie on them: the feasible side is outside.
  std::vector<pl::Line> flipped;
  for (const pl::Line& l : square_lines()) flipped.push_back(pl::Line{-l.ax, -l.ay, -l.b});
  BOOST_TEST(!pl::certify_halfplane_polygon(flipped, cw, {3, 2, 1, 0}).has_value());
  // An edge assigned to the wrong line.
  BOOST_TEST(!pl::certify_halfplane_polygon(square_lines(), unit_square(), {0, 2, 1, 3}).has_value());
  // A vertex off its lines: (1, 1) moved to (1, 2).
  BOOST_TEST(!pl::certify_halfplane_polygon(square_lines(), {pt(0, 0), pt(1, 0), pt(1, 2), pt(0, 1)}, {0, 1, 2, 3})
                  .has_value());
  // A non-convex quadrilateral (the arrowhead (0,0), (2,1), (0,2), (1,1)) with its own edge
  // lines: the turn at (1, 1) is to the right.
  const pl::Polygon arrow = {pt(0, 0), pt(2, 1), pt(0, 2), pt(1, 1)};
  std::vector<pl::Line> La;
  for (std::size_t j = 0; j < 4; ++j) La.push_back(edge_line(arrow[j], arrow[(j + 1) % 4]));
  BOOST_TEST(!pl::certify_halfplane_polygon(La, arrow, {0, 1, 2, 3}).has_value());
  // Too few edges: a segment traversed both ways.
  BOOST_TEST(!pl::certify_halfplane_polygon({pl::Line{0, -1, 0}, pl::Line{0, 1, 0}}, {pt(0, 0), pt(1, 0)}, {0, 1})
                  .has_value());
  // Malformed input.
  BOOST_CHECK_THROW(pl::certify_halfplane_polygon(square_lines(), unit_square(), {0, 1, 2}), std::invalid_argument);
  BOOST_CHECK_THROW(pl::certify_halfplane_polygon(square_lines(), unit_square(), {0, 1, 2, 9}), std::invalid_argument);
}

// A pentagram: the five points of the convex pentagon (0,0), (2,0), (3,2), (1,3), (−1,2) taken
// in star order 0, 2, 4, 1, 3, with each edge's own line. Every turn is to the left and every
// edge lies on its line with the feasible side on its left, but the edges go round twice; the
// intersection of the five lines is the inner pentagon, not the star.
BOOST_AUTO_TEST_CASE(a_star_polygon_winding_twice_is_rejected) {
  const pl::Polygon hull = {pt(0, 0), pt(2, 0), pt(3, 2), pt(1, 3), pt(-1, 2)};
  const pl::Polygon star = {hull[0], hull[2], hull[4], hull[1], hull[3]};
  std::vector<pl::Line> L;
  for (std::size_t j = 0; j < 5; ++j) L.push_back(edge_line(star[j], star[(j + 1) % 5]));
  BOOST_TEST(!pl::certify_halfplane_polygon(L, star, {0, 1, 2, 3, 4}).has_value());
  // The convex pentagon with its own edge lines is accepted.
  std::vector<pl::Line> Lh;
  for (std::size_t j = 0; j < 5; ++j) Lh.push_back(edge_line(hull[j], hull[(j + 1) % 5]));
  auto P = pl::certify_halfplane_polygon(Lh, hull, {0, 1, 2, 3, 4});
  BOOST_TEST_REQUIRE(P.has_value());
  BOOST_TEST((*P == hull));
}

// A line through a vertex, carried as an edge of zero length (the vertex repeated): the zero
// edge is dropped and its line checked like a line left out.
BOOST_AUTO_TEST_CASE(zero_length_edges_are_checked_like_left_out_lines) {
  std::vector<pl::Line> L = square_lines();
  L.push_back(pl::Line{1, 1, 2});  // through (1, 1), holds
  const pl::Polygon P5 = {pt(0, 0), pt(1, 0), pt(1, 1), pt(1, 1), pt(0, 1)};
  auto P = pl::certify_halfplane_polygon(L, P5, {0, 1, 4, 2, 3});
  BOOST_TEST_REQUIRE(P.has_value());
  BOOST_TEST((*P == unit_square()));
  // Through (1, 1) but with the square on the wrong side: (0, 0) violates −x − y <= −2.
  L.back() = pl::Line{-1, -1, -2};
  BOOST_TEST(!pl::certify_halfplane_polygon(L, P5, {0, 1, 4, 2, 3}).has_value());
}

// The production path (halfplane_intersection) on the same lines gives the polygons the
// checker accepts, and its answer is certified again by the exposed checker.
BOOST_AUTO_TEST_CASE(halfplane_intersection_agrees_with_the_hand_answers) {
  const QMatrix A = mat({{0, -1}, {1, 0}, {0, 1}, {-1, 0}, {1, 1}});
  const QVector b = vec({0, 1, 1, 0, qq(3, 2)});
  auto P = pl::halfplane_intersection(A, b);
  BOOST_TEST_REQUIRE(P.has_value());
  const pl::Polygon pent = {pt(0, 0), pt(1, 0), pt(1, qq(1, 2)), pt(qq(1, 2), 1), pt(0, 1)};
  BOOST_TEST((*P == pent));
}

BOOST_AUTO_TEST_SUITE_END()
