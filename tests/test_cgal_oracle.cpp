// CGAL as an independent oracle for our exact geometry kernels (issue 12, item 7): the same
// exact constructions computed by CGAL 5.5 and by the Polytope engine on random rational
// inputs, degenerate ones included (duplicates, collinear and coplanar points). Any
// disagreement is a bug in one of the two. The one translation unit of the project that
// includes CGAL (it costs about 30 s and 1.3 GB to compile: docs/geometry.md, "Why the project's own kernels and not CGAL").
#include <boost/test/unit_test.hpp>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/gmpxx.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/minkowski_sum_2.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polyhedron_3.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "tubecert/geometry/polytope.h"

using namespace tubecert;

namespace {

using K = CGAL::Simple_cartesian<mpq_class>;  // exact: every coordinate a GMP rational
using P2 = K::Point_2;
using P3 = K::Point_3;

Rational q(int num, int den) {
  Rational r(num, den);
  r.canonicalize();
  return r;
}

// Random points on a small rational lattice, with planted duplicates and collinear points.
std::vector<std::vector<Rational>> random_points(std::mt19937& rng, int n, int count) {
  std::uniform_int_distribution<int> v(-6, 6), d(1, 3);
  std::vector<std::vector<Rational>> pts;
  for (int i = 0; i < count; ++i) {
    std::vector<Rational> p(static_cast<std::size_t>(n));
    for (Rational& x : p) x = q(v(rng), d(rng));
    pts.push_back(p);
  }
  if (count >= 3) {
    pts.push_back(pts[0]);  // a duplicate
    std::vector<Rational> mid(static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) mid[c] = (pts[0][c] + pts[1][c]) / 2;  // on a segment between two points
    pts.push_back(mid);
  }
  return pts;
}

QMatrix to_matrix(const std::vector<std::vector<Rational>>& pts) {
  QMatrix V(static_cast<Eigen::Index>(pts.size()), static_cast<Eigen::Index>(pts[0].size()));
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t c = 0; c < pts[i].size(); ++c) V(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = pts[i][c];
  return V;
}

std::set<std::vector<Rational>> rows_of(const QMatrix& V) {
  std::set<std::vector<Rational>> s;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    std::vector<Rational> r;
    for (Eigen::Index c = 0; c < V.cols(); ++c) r.push_back(V(i, c));
    s.insert(r);
  }
  return s;
}

}  // namespace

BOOST_AUTO_TEST_CASE(planar_hulls_and_areas_agree_with_cgal) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 60; ++trial) {
    const auto pts = random_points(rng, 2, 3 + trial % 12);
    std::vector<P2> in, hull;
    for (const auto& p : pts) in.emplace_back(p[0], p[1]);
    CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(hull));  // extreme points only
    const Polytope P = Polytope::from_vertices(to_matrix(pts));
    std::set<std::vector<Rational>> cgal;
    for (const P2& h : hull) cgal.insert({h.x(), h.y()});
    BOOST_TEST_CONTEXT("trial " << trial) {
      BOOST_TEST((rows_of(P.vertices()) == cgal));
      if (hull.size() >= 3) {
        const CGAL::Polygon_2<K> poly(hull.begin(), hull.end());
        BOOST_TEST((P.volume() == abs(poly.area())));
      } else {
        BOOST_TEST((P.volume() == 0));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(planar_minkowski_sums_agree_with_cgal) {
  std::mt19937 rng(5);
  int compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const auto a = random_points(rng, 2, 4 + trial % 5), b = random_points(rng, 2, 3 + trial % 4);
    std::vector<P2> ia, ib, ha, hb;
    for (const auto& p : a) ia.emplace_back(p[0], p[1]);
    for (const auto& p : b) ib.emplace_back(p[0], p[1]);
    CGAL::convex_hull_2(ia.begin(), ia.end(), std::back_inserter(ha));
    CGAL::convex_hull_2(ib.begin(), ib.end(), std::back_inserter(hb));
    if (ha.size() < 3 || hb.size() < 3) continue;  // minkowski_sum_2 wants simple polygons
    const CGAL::Polygon_2<K> pa(ha.begin(), ha.end()), pb(hb.begin(), hb.end());
    const CGAL::Polygon_with_holes_2<K> sum = CGAL::minkowski_sum_2(pa, pb);
    const Polytope ours = Polytope::from_vertices(to_matrix(a)).minkowski_sum(Polytope::from_vertices(to_matrix(b)));
    // CGAL's boundary may keep collinear vertices: compare the area and the hull of its vertices.
    std::vector<P2> boundary(sum.outer_boundary().vertices_begin(), sum.outer_boundary().vertices_end()), extreme;
    CGAL::convex_hull_2(boundary.begin(), boundary.end(), std::back_inserter(extreme));
    std::set<std::vector<Rational>> cgal;
    for (const P2& h : extreme) cgal.insert({h.x(), h.y()});
    BOOST_TEST_CONTEXT("trial " << trial) {
      BOOST_TEST(sum.number_of_holes() == 0u);
      BOOST_TEST((ours.volume() == abs(sum.outer_boundary().area())));
      BOOST_TEST((rows_of(ours.vertices()) == cgal));
    }
    ++compared;
  }
  BOOST_TEST(compared >= 20);
}

BOOST_AUTO_TEST_CASE(spatial_hulls_agree_with_cgal_including_coplanar_points) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 25; ++trial) {
    auto pts = random_points(rng, 3, 6 + trial % 10);
    if (trial % 5 == 0) {  // a coplanar face: points in the plane x3 = 2 spanning a square
      for (const auto& xy : {std::pair{-7, -7}, std::pair{7, -7}, std::pair{7, 7}, std::pair{-7, 7}, std::pair{0, 0}})
        pts.push_back({Rational(xy.first), Rational(xy.second), Rational(7)});
    }
    std::vector<P3> in;
    for (const auto& p : pts) in.emplace_back(p[0], p[1], p[2]);
    CGAL::Polyhedron_3<K> poly;
    CGAL::convex_hull_3(in.begin(), in.end(), poly);
    std::set<std::vector<Rational>> cgal;
    for (auto v = poly.vertices_begin(); v != poly.vertices_end(); ++v)
      cgal.insert({v->point().x(), v->point().y(), v->point().z()});
    const Polytope P = Polytope::from_vertices(to_matrix(pts));
    BOOST_TEST_CONTEXT("trial " << trial) {
      if (P.affine_dim() == 3) BOOST_TEST((rows_of(P.vertices()) == cgal));
    }
  }
}
