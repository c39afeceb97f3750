// The exact planar kernel behind 2-D Polytopes: the sorted-deque half-plane intersection
// (fast path, certified) against the clipping path and cddlib, on random and degenerate
// systems; support by binary search against brute force; edge-merge Minkowski sums.
#include <boost/test/unit_test.hpp>

#include "geometry/cdd_backend.h"
#include "geometry/polygon2d.h"
#include "geometry/polytope_nd.h"
#include "test_polytope_util.h"

using namespace tubecert;
using namespace tubecert::test;
namespace pl = tubecert::geometry_detail::planar;

namespace {

QMatrix rows_of(const pl::Polygon& P) { return pl::to_rows(P); }

/// Reference: cddlib's vertex enumeration, then the monotone-chain hull.
pl::Polygon by_cdd(const QMatrix& A, const QVector& b) {
  auto cv = geometry_detail::cdd_h_to_v(A, b);
  BOOST_TEST_REQUIRE(!cv.unbounded);
  return pl::convex_hull(pl::from_rows(cv.vertices));
}

/// Reference: clip a big box (known to contain the set) by every row.
pl::Polygon by_clipping(const QMatrix& A, const QVector& b, long big) {
  pl::Polygon box = pl::convex_hull({pl::Pt{q(-big), q(-big)}, pl::Pt{q(big), q(-big)}, pl::Pt{q(big), q(big)}, pl::Pt{q(-big), q(big)}});
  return pl::clip_all(box, A, b);
}

void check_all_agree(const QMatrix& A, const QVector& b, long big) {
  auto fast = pl::halfplane_intersection(A, b);
  BOOST_TEST_REQUIRE(fast.has_value());
  const pl::Polygon ref = by_cdd(A, b);
  BOOST_TEST(same(rows_of(*fast), rows_of(ref)));
  BOOST_TEST(same(rows_of(by_clipping(A, b, big)), rows_of(ref)));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(planar_kernel)

BOOST_AUTO_TEST_CASE(random_systems_three_ways) {
  std::mt19937 g(8128);
  for (int t = 0; t < 60; ++t) {
    const int m = 3 + t % 25;
    QMatrix A(m + 4, 2);
    QVector b(m + 4);
    for (int i = 0; i < m; ++i) {
      A(i, 0) = rand_q(g, 4, 3);
      A(i, 1) = rand_q(g, 4, 3);
      b(i) = rand_q(g, 3, 4) + (t % 3 == 0 ? q(0) : q(2));  // some systems are empty
    }
    // A box keeps it bounded; repeated and scaled copies of rows test the de-duplication.
    A.row(m) << 1, 0;
    A.row(m + 1) << -1, 0;
    A.row(m + 2) << 0, 1;
    A.row(m + 3) << 0, -1;
    b.tail(4) << 10, 10, 10, 10;
    if (m > 4) {
      A.row(1) = A.row(0) * q(3);
      b(1) = b(0) * q(3);
    }
    BOOST_TEST_CONTEXT("trial " << t) { check_all_agree(A, b, 100); }
  }
}

BOOST_AUTO_TEST_CASE(degenerate_systems) {
  // Lines through the corners of the unit square (zero-length edges for the deque pass).
  check_all_agree(mat({{q(1), q(0)}, {q(0), q(1)}, {q(-1), q(0)}, {q(0), q(-1)}, {q(1), q(1)}, {q(1), q(-1)}, {q(-1), q(1)}, {q(-1), q(-1)}}),
                  vec({q(1), q(1), q(0), q(0), q(2), q(1), q(1), q(0)}), 10);
  // A segment: x = 1 (two opposite rows), 0 <= y <= 2, plus a redundant row.
  check_all_agree(mat({{q(1), q(0)}, {q(-1), q(0)}, {q(0), q(1)}, {q(0), q(-1)}, {q(1), q(1)}}), vec({q(1), q(-1), q(2), q(0), q(5)}), 10);
  // A point: the triangle x <= 0, y <= 0, x + y >= 0.
  check_all_agree(mat({{q(1), q(0)}, {q(0), q(1)}, {q(-1), q(-1)}}), vec({q(0), q(0), q(0)}), 10);
  // A point where five lines meet.
  check_all_agree(mat({{q(1), q(0)}, {q(0), q(1)}, {q(-1), q(-1)}, {q(1), q(1)}, {q(-2), q(1)}}), vec({q(1), q(1), q(-2), q(2), q(-1)}), 10);
  // Empty: x <= 0, y <= 0, x + y >= 1.
  {
    QMatrix A = mat({{q(1), q(0)}, {q(0), q(1)}, {q(-1), q(-1)}});
    QVector b = vec({q(0), q(0), q(-1)});
    auto r = pl::halfplane_intersection(A, b);
    BOOST_TEST_REQUIRE(r.has_value());
    BOOST_TEST(r->empty());
    BOOST_TEST(geometry_detail::cdd_h_to_v(A, b).vertices.rows() == 0);
  }
  // Not positively spanning: reported as such (nullopt), both for unbounded and empty sets.
  BOOST_TEST(!pl::halfplane_intersection(mat({{q(1), q(0)}, {q(0), q(1)}}), vec({q(1), q(1)})).has_value());
  BOOST_TEST(!pl::halfplane_intersection(mat({{q(1), q(0)}, {q(-1), q(0)}}), vec({q(0), q(-1)})).has_value());
  // Many copies of the same line.
  check_all_agree(mat({{q(1), q(0)}, {q(2), q(0)}, {q(3), q(0)}, {q(0), q(1)}, {q(-1), q(-1)}, {q(-2), q(-2)}}),
                  vec({q(1), q(2), q(4), q(1), q(1), q(1)}), 10);
}

BOOST_AUTO_TEST_CASE(sorted_pass_with_and_without_container) {
  // Pontryagin-type systems: the facets of a polygon with shifted offsets, in sorted order.
  std::mt19937 g(99);
  for (int t = 0; t < 40; ++t) {
    Polytope P = random_vpoly(g, 2, 12, 6, 3);
    if (!P.is_full_dimensional()) continue;
    std::vector<pl::Line> L;
    QMatrix A = P.A();
    QVector b = P.b();
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      b(i) -= rand_q(g, 2, 3) * (t % 4 == 0 ? q(4) : q(1));  // sometimes empty or degenerate
      L.push_back(pl::Line{A(i, 0), A(i, 1), b(i)});
    }
    const pl::Polygon ref = by_cdd(A, b);
    const pl::Polygon container = pl::convex_hull(pl::from_rows(P.vertices()));
    BOOST_TEST(same(rows_of(pl::sorted_halfplane_intersection(L, nullptr)), rows_of(ref)));
    BOOST_TEST(same(rows_of(pl::sorted_halfplane_intersection(L, &container)), rows_of(ref)));
  }
}

BOOST_AUTO_TEST_CASE(support_binary_search_and_minkowski) {
  std::mt19937 g(31);
  for (int t = 0; t < 40; ++t) {
    const pl::Polygon P = pl::convex_hull(pl::from_rows(random_vpoly(g, 2, 2 + t % 15, 8, 4).vertices()));
    const pl::Polygon Q = pl::convex_hull(pl::from_rows(random_vpoly(g, 2, 2 + (t * 5) % 13, 3, 2).vertices()));
    const QMatrix VP = rows_of(P);
    const auto EP = pl::edge_directions(P);
    for (int k = 0; k < 12; ++k) {
      QVector a = random_vec(g, 2, 3, 3);
      if (k == 0) a << 0, 0;
      const std::size_t i1 = pl::support_index(P, a(0), a(1));
      const std::size_t i2 = pl::support_index(P, EP, a(0), a(1));
      const Rational h = brute_support(VP, a);
      BOOST_TEST(Rational(a(0) * P[i1].x + a(1) * P[i1].y) == h);
      BOOST_TEST(Rational(a(0) * P[i2].x + a(1) * P[i2].y) == h);
    }
    // Edge merge = hull of all pairwise sums.
    std::vector<pl::Pt> sums;
    for (const auto& p : P)
      for (const auto& r : Q) sums.push_back(pl::Pt{p.x + r.x, p.y + r.y});
    BOOST_TEST(same(rows_of(pl::minkowski_sum(P, Q)), rows_of(pl::convex_hull(sums))));
    // The propagated edge directions are positive multiples of the result's edges.
    pl::EdgeDirections E;
    const pl::Polygon S = pl::minkowski_sum(P, EP, Q, pl::edge_directions(Q), &E);
    if (S.size() >= 3) {
      const auto ES = pl::edge_directions(S);
      BOOST_TEST_REQUIRE(E.x.size() == S.size());
      for (std::size_t i = 0; i < S.size(); ++i) {
        BOOST_TEST(mpz_class(E.x[i] * ES.y[i] - E.y[i] * ES.x[i]) == 0);  // parallel
        BOOST_TEST(mpz_class(E.x[i] * ES.x[i] + E.y[i] * ES.y[i]) > 0);  // same direction
      }
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
