// The exact n-D hull (quickhull in integer arithmetic) and the polar vertex enumeration
// against cddlib's exact double description, on random and degenerate input in 3-D to 5-D.
#include <boost/test/unit_test.hpp>

#include "geometry/cdd_backend.h"
#include "geometry/hull_nd.h"
#include "geometry/polytope_nd.h"
#include "test_polytope_util.h"

using namespace tubecert;
using namespace tubecert::test;
namespace gd = tubecert::geometry_detail;

namespace {

/// Canonical facet rows (sorted, max-norm 1) of a full-dimensional facet list.
std::pair<QMatrix, QVector> canon(const QMatrix& A, const QVector& b) {
  QMatrix cA;
  QVector cb;
  Eigen::Index ne = 0;
  gd::canonical_h(A, b, QMatrix(0, A.cols()), QVector(0), cA, cb, ne);
  return {cA, cb};
}

/// Checks certified_hull against cddlib on the point set V (distinct rows).
void check_hull(const QMatrix& V) {
  auto H = gd::certified_hull(V);
  BOOST_TEST_REQUIRE(H.has_value());
  auto ref = gd::cdd_v_to_h(V);
  BOOST_TEST_REQUIRE(ref.E.rows() == 0);
  auto [A1, b1] = canon(H->A, H->b);
  auto [A2, b2] = canon(ref.A, ref.b);
  BOOST_TEST(same(A1, A2));
  BOOST_TEST(same(b1, b2));
  // The extreme points: exactly the points on >= n facets whose tight normals have rank n.
  std::vector<Eigen::Index> expect;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    QMatrix act(A2.rows(), V.cols());
    Eigen::Index r = 0;
    for (Eigen::Index f = 0; f < A2.rows(); ++f)
      if ((A2.row(f) * V.row(i).transpose())(0) == b2(f)) act.row(r++) = A2.row(f);
    act.conservativeResize(r, V.cols());
    if (gd::exact_rank(act) == V.cols()) expect.push_back(i);
  }
  std::vector<Eigen::Index> got = H->vertex_rows;
  std::sort(got.begin(), got.end());
  BOOST_TEST(got == expect);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(exact_hull_nd)

BOOST_AUTO_TEST_CASE(random_point_sets) {
  std::mt19937 g(1618);
  for (Eigen::Index n : {3, 4, 5})
    for (int t = 0; t < (n == 5 ? 3 : 8); ++t) {
      const int k = static_cast<int>(n) + 2 + t * 3;
      QMatrix V(k, n);
      for (int i = 0; i < k; ++i)
        for (Eigen::Index j = 0; j < n; ++j) V(i, j) = rand_q(g, 6, 5);
      BOOST_TEST_CONTEXT("n=" << n << " trial " << t) { check_hull(gd::sorted_unique_rows(V)); }
    }
}

BOOST_AUTO_TEST_CASE(degenerate_point_sets) {
  // A 3x3x3 grid: 27 points, 8 extreme, 6 non-simplicial facets, many coplanar points.
  {
    QMatrix V(27, 3);
    int r = 0;
    for (int x = 0; x < 3; ++x)
      for (int y = 0; y < 3; ++y)
        for (int z = 0; z < 3; ++z) {
          V(r, 0) = x;
          V(r, 1) = y;
          V(r, 2) = z;
          ++r;
        }
    check_hull(V);
    BOOST_TEST(gd::certified_hull(V)->vertex_rows.size() == 8u);
  }
  // A 4-D cross-polytope with the midpoints of its edges and the origin.
  {
    std::vector<std::vector<Rational>> pts;
    for (int i = 0; i < 4; ++i)
      for (int s : {-1, 1}) {
        std::vector<Rational> p(4, Rational(0));
        p[static_cast<std::size_t>(i)] = s;
        pts.push_back(p);
      }
    const std::size_t base = pts.size();
    for (std::size_t a = 0; a < base; ++a)
      for (std::size_t c = a + 1; c < base; ++c) {
        std::vector<Rational> m(4);
        for (int j = 0; j < 4; ++j) m[static_cast<std::size_t>(j)] = (pts[a][static_cast<std::size_t>(j)] + pts[c][static_cast<std::size_t>(j)]) / 2;
        pts.push_back(m);
      }
    QMatrix V(static_cast<Eigen::Index>(pts.size()), 4);
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (int j = 0; j < 4; ++j) V(static_cast<Eigen::Index>(i), j) = pts[i][static_cast<std::size_t>(j)];
    check_hull(gd::sorted_unique_rows(V));
  }
  // A zonotope-like Minkowski sum of segments with double-valued directions (nearly
  // parallel facets), as the mRPI sums produce.
  {
    std::mt19937 g(5);
    Polytope Z = Polytope::point(QVector::Zero(4));
    for (int s = 0; s < 6; ++s) {
      QMatrix seg(2, 4);
      seg.row(0).setZero();
      for (int j = 0; j < 4; ++j) seg(1, j) = from_double(std::ldexp(1.0, -s) * (std::uniform_real_distribution<double>(-1, 1)(g)));
      Z = Z.minkowski_sum(Polytope::from_vertices(seg));
    }
    check_hull(Z.vertices());
  }
  // Lower-dimensional input is declined (the caller uses cddlib).
  BOOST_TEST(!gd::certified_hull(mat({{q(0), q(0), q(0)}, {q(1), q(0), q(0)}, {q(0), q(1), q(0)}, {q(1), q(1), q(0)}})).has_value());
}

// Integer points of 2^10 to 2^40 make the hyperplanes' entries (n×n minors, about 2^(n·b)) and
// the side values of the quickhull's pencils range from one machine word to several; rational
// points with large denominators do the same through the homogeneous coordinate W. The hull must
// equal cddlib's in every case.
BOOST_AUTO_TEST_CASE(coordinates_from_small_to_large_integers) {
  std::mt19937_64 g(58);
  for (Eigen::Index n : {3, 4})
    for (int bits : {10, 14, 19, 20, 21, 28, 29, 30, 40})
      for (int t = 0; t < 2; ++t) {
        const int k = 3 * static_cast<int>(n) + 6;
        QMatrix V(k, n);
        std::uniform_int_distribution<long> d(-(1L << bits), 1L << bits);
        for (int i = 0; i < k; ++i)
          for (Eigen::Index j = 0; j < n; ++j) V(i, j) = Rational(d(g));
        BOOST_TEST_CONTEXT("n=" << n << " 2^" << bits << " trial " << t) { check_hull(gd::sorted_unique_rows(V)); }
      }
  for (int bits : {12, 20, 28}) {
    QMatrix V(14, 3);
    std::uniform_int_distribution<long> num(-(1L << bits), 1L << bits), den(1, 1L << bits);
    for (int i = 0; i < V.rows(); ++i)
      for (int j = 0; j < 3; ++j) {
        Rational x(num(g), den(g));
        x.canonicalize();
        V(i, j) = x;
      }
    BOOST_TEST_CONTEXT("rational, denominators up to 2^" << bits) { check_hull(gd::sorted_unique_rows(V)); }
  }
  // A lattice cube's points times 2^56, a few moved off their facets: the 3×3 minors reach 2^112
  // before they are made primitive.
  {
    QMatrix V(27, 3);
    int r = 0;
    const Rational big = Rational(mpz_class(1) << 56);
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          V(r, 0) = big * x + (x * y == 1 ? 1 : 0);
          V(r, 1) = big * y;
          V(r, 2) = big * z + (z == 1 && x == 1 ? 3 : 0);
          ++r;
        }
    check_hull(gd::sorted_unique_rows(V));
  }
}

BOOST_AUTO_TEST_CASE(polar_vertex_enumeration) {
  std::mt19937 g(2024);
  for (Eigen::Index n : {3, 4})
    for (int t = 0; t < 6; ++t) {
      const int m = 2 * static_cast<int>(n) + 4 + t;
      QMatrix A(m + 2 * n, n);
      QVector b(m + 2 * n);
      for (int i = 0; i < m; ++i) {
        A.row(i) = random_vec(g, n, 3, 2).transpose();
        b(i) = qq(1 + i % 5, 2);
      }
      for (Eigen::Index j = 0; j < n; ++j) {
        A.row(m + 2 * j).setZero();
        A.row(m + 2 * j + 1).setZero();
        A(m + 2 * j, j) = 1;
        A(m + 2 * j + 1, j) = -1;
        b(m + 2 * j) = 3;
        b(m + 2 * j + 1) = 2;
      }
      A.row(1) = A.row(0);  // a duplicated row
      b(1) = b(0) + 1;      // (redundant)
      auto V = gd::certified_vertices(A, b);
      BOOST_TEST_REQUIRE(V.has_value());
      auto ref = gd::cdd_h_to_v(A, b);
      BOOST_TEST(same(gd::sorted_unique_rows(*V), gd::sorted_unique_rows(ref.vertices)));
    }
  // Declined: empty, unbounded, lower-dimensional.
  BOOST_TEST(!gd::certified_vertices(mat({{q(1), q(0), q(0)}, {q(-1), q(0), q(0)}, {q(0), q(1), q(0)}, {q(0), q(-1), q(0)}, {q(0), q(0), q(1)}, {q(0), q(0), q(-1)}}),
                                     vec({q(1), q(-2), q(1), q(1), q(1), q(1)}))
                  .has_value());
  BOOST_TEST(!gd::certified_vertices(mat({{q(1), q(0), q(0)}, {q(-1), q(0), q(0)}, {q(0), q(1), q(0)}, {q(0), q(-1), q(0)}, {q(0), q(0), q(1)}}),
                                     vec({q(1), q(1), q(1), q(1), q(1)}))
                  .has_value());
  BOOST_TEST(!gd::certified_vertices(mat({{q(1), q(0), q(0)}, {q(-1), q(0), q(0)}, {q(0), q(1), q(0)}, {q(0), q(-1), q(0)}, {q(0), q(0), q(1)}, {q(0), q(0), q(-1)}}),
                                     vec({q(1), q(1), q(1), q(1), q(0), q(0)}))
                  .has_value());
}

BOOST_AUTO_TEST_SUITE_END()
