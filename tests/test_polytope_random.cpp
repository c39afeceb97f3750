// Polytope: exact identities on random polytopes (fixed seeds), and the 2-D fast paths
// against the general cddlib path.
#include <boost/test/unit_test.hpp>

#include "geometry/cdd_backend.h"
#include "geometry/polytope_nd.h"
#include "test_polytope_util.h"

using namespace tubecert;
using namespace tubecert::test;

namespace {

/// Mixed area V(P, Q) = ½ Σ_j h_P(n_j) over the edges of Q, n_j the outward edge normal of
/// Euclidean length |e_j| (h_P(u)·|e| = h_P(|e| u)); needs Q's vertices counter-clockwise.
Rational mixed_area(const Polytope& P, const Polytope& Q) {
  const QMatrix& V = Q.vertices();
  const Eigen::Index k = V.rows();
  Rational s = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Index j = (i + 1) % k;
    QVector n(2);
    n(0) = V(j, 1) - V(i, 1);
    n(1) = -(V(j, 0) - V(i, 0));
    s += brute_support(P.vertices(), n);
  }
  return s / 2;
}

/// Twice the area by the shoelace formula over an independent (sorted-by-angle) order.
Rational area_shoelace(const QMatrix& V) {
  Rational s = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Index j = (i + 1) % V.rows();
    s += V(i, 0) * V(j, 1) - V(j, 0) * V(i, 1);
  }
  return s / 2;
}

std::vector<Eigen::Index> dims_to_test() { return {2, 3, 4}; }

int trials_for(Eigen::Index n) { return n == 2 ? 40 : n == 3 ? 8 : 3; }
int points_for(Eigen::Index n) { return n == 2 ? 12 : n == 3 ? 10 : 9; }

}  // namespace

BOOST_AUTO_TEST_SUITE(polytope_identities)

BOOST_AUTO_TEST_CASE(minkowski_then_pontryagin_gives_back_p) {
  std::mt19937 g(20240611);
  for (Eigen::Index n : dims_to_test())
    for (int t = 0; t < trials_for(n); ++t) {
      Polytope P = random_vpoly(g, n, points_for(n));
      Polytope Q = random_vpoly(g, n, points_for(n) / 2 + 1, 3, 4);
      Polytope S = P.minkowski_sum(Q);
      BOOST_TEST_CONTEXT("n=" << n << " trial " << t) {
        BOOST_TEST((S.pontryagin_difference(Q) == P));
        BOOST_TEST(S.contains(P.translate(Q.vertices().row(0).transpose())));
      }
    }
}

BOOST_AUTO_TEST_CASE(support_of_sum_is_sum_of_supports) {
  std::mt19937 g(7);
  for (Eigen::Index n : dims_to_test())
    for (int t = 0; t < trials_for(n); ++t) {
      Polytope P = random_vpoly(g, n, points_for(n));
      // (In 4-D an H-polytope with ~20 vertices makes the exact facet enumeration of the
      // sum slow; a small V-polytope keeps the test quick.)
      Polytope Q = n <= 3 ? random_hpoly(g, n, 6, 4) : random_vpoly(g, n, 6, 3, 2);
      Polytope S = P.minkowski_sum(Q);
      for (int k = 0; k < 10; ++k) {
        QVector a = random_vec(g, n);
        BOOST_TEST(S.support(a) == Rational(P.support(a) + Q.support(a)));
        BOOST_TEST(P.support(a) == brute_support(P.vertices(), a));
        BOOST_TEST(S.support(a) == brute_support(S.vertices(), a));
      }
    }
}

BOOST_AUTO_TEST_CASE(h_to_v_to_h_round_trip) {
  std::mt19937 g(99);
  for (Eigen::Index n : dims_to_test())
    for (int t = 0; t < trials_for(n); ++t) {
      Polytope P = random_vpoly(g, n, points_for(n));
      Polytope H = Polytope::from_halfspaces(P.A(), P.b());
      BOOST_TEST((H == P));
      BOOST_TEST(same(H.A(), P.A()));
      BOOST_TEST(same(H.b(), P.b()));
      Polytope V = Polytope::from_vertices(H.vertices());
      BOOST_TEST(same(V.A(), P.A()));
      // Every vertex lies on at least n facets; every facet holds at least n vertices.
      for (Eigen::Index i = 0; i < P.num_vertices(); ++i) {
        int tight = 0;
        for (Eigen::Index j = 0; j < P.A().rows(); ++j)
          if ((P.A().row(j) * P.vertices().row(i).transpose())(0) == P.b()(j)) ++tight;
        BOOST_TEST(tight >= n);
      }
      for (Eigen::Index j = 0; j < P.A().rows(); ++j) {
        int tight = 0;
        for (Eigen::Index i = 0; i < P.num_vertices(); ++i)
          if ((P.A().row(j) * P.vertices().row(i).transpose())(0) == P.b()(j)) ++tight;
        BOOST_TEST(tight >= n);
      }
      // H-described random sets too (redundant input rows).
      Polytope R = random_hpoly(g, n, 8, 5);
      BOOST_TEST((Polytope::from_vertices(R.vertices()) == R));
      BOOST_TEST((Polytope::from_halfspaces(R.A(), R.b()) == R));
    }
}

BOOST_AUTO_TEST_CASE(image_and_preimage_containment) {
  std::mt19937 g(4242);
  int true_cases = 0, false_cases = 0;
  for (Eigen::Index n : dims_to_test())
    for (int t = 0; t < 2 * trials_for(n); ++t) {
      QMatrix M(n, n);
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) M(i, j) = rand_q(g, 2, 3);
      M += QMatrix::Identity(n, n) * Rational(3);  // keeps M invertible in practice
      Polytope P = random_vpoly(g, n, points_for(n), 3);
      // Q: sometimes a superset of M P, sometimes not.
      Polytope Q = (t % 2 == 0) ? P.linear_map(M).minkowski_sum(random_vpoly(g, n, n + 1, 1, 2))
                                : random_hpoly(g, n, 5, 12);
      const bool image_inside = Q.contains(P.linear_map(M));
      const bool inside_preimage = Q.preimage(M).contains(P);
      BOOST_TEST(image_inside == inside_preimage);
      (image_inside ? true_cases : false_cases)++;
      // M·preimage(Q) ⊆ Q always, and P ⊆ preimage(M·P).
      BOOST_TEST(Q.contains(Q.preimage(M).linear_map(M)));
      BOOST_TEST(P.linear_map(M).preimage(M).contains(P));
    }
  BOOST_TEST(true_cases > 3);
  BOOST_TEST(false_cases > 3);
}

BOOST_AUTO_TEST_CASE(mixed_area_formula_2d) {
  std::mt19937 g(314159);
  for (int t = 0; t < 60; ++t) {
    Polytope P = random_vpoly(g, 2, 3 + t % 9, 8, 5);
    Polytope Q = random_vpoly(g, 2, 3 + (t * 7) % 11, 5, 3);
    const Rational vpq = mixed_area(P, Q);
    BOOST_TEST(vpq == mixed_area(Q, P));  // symmetry of the mixed area
    BOOST_TEST(mixed_area(P, P) == P.volume());
    BOOST_TEST(P.minkowski_sum(Q).volume() == Rational(P.volume() + 2 * vpq + Q.volume()));
    BOOST_TEST(P.volume() == area_shoelace(P.vertices()));
  }
}

BOOST_AUTO_TEST_CASE(planar_paths_equal_the_cdd_path) {
  // The 2-D kernel (clipping, monotone chain, edge merge) against the n-D path: cddlib's
  // vertex/facet enumeration directly, and 2-D sets lifted to prisms in 3-D.
  std::mt19937 g(2718);
  for (int t = 0; t < 25; ++t) {
    Polytope P = random_hpoly(g, 2, 10, 6);
    Polytope Q = random_vpoly(g, 2, 8, 3, 2);
    // H→V: the planar halfplane intersection equals cddlib's vertex enumeration.
    auto cv = geometry_detail::cdd_h_to_v(P.A(), P.b());
    BOOST_TEST(!cv.unbounded);
    BOOST_TEST(same(geometry_detail::sorted_unique_rows(cv.vertices), geometry_detail::sorted_unique_rows(P.vertices())));
    // V→H: the planar facets equal cddlib's facet enumeration (as sets of normalised rows).
    auto cf = geometry_detail::cdd_v_to_h(Q.vertices());
    QMatrix cA, hA;
    QVector cb, hb;
    Eigen::Index ne = 0, ne2 = 0;
    geometry_detail::canonical_h(cf.A, cf.b, cf.E, cf.f, cA, cb, ne);
    geometry_detail::canonical_h(Q.A(), Q.b(), QMatrix(0, 2), QVector(0), hA, hb, ne2);
    BOOST_TEST(same(cA, hA));
    BOOST_TEST(same(cb, hb));
    // Operations through prisms in 3-D (cddlib) projected back to 2-D.
    const Polytope P3 = prism(P), Q3 = prism(Q);
    BOOST_TEST((P3.minkowski_sum(Q3).project({0, 1}) == P.minkowski_sum(Q)));
    BOOST_TEST((P3.intersect(Q3).project({0, 1}) == P.intersect(Q)));
    BOOST_TEST((P3.hull(Q3).project({0, 1}) == P.hull(Q)));
    if (!P.pontryagin_difference(Q).is_empty()) {
      // (P×[0,1]) ⊖ (Q×[0,1]) = (P ⊖ Q)×{0}.
      BOOST_TEST((P3.pontryagin_difference(Q3).project({0, 1}) == P.pontryagin_difference(Q)));
    }
    BOOST_TEST(P3.volume() == P.volume());
    QVector a = random_vec(g, 2);
    QVector a3(3);
    a3 << a(0), a(1), 0;
    BOOST_TEST(P3.support(a3) == P.support(a));
  }
}

BOOST_AUTO_TEST_CASE(lazy_fourier_motzkin_equals_vertex_projection) {
  std::mt19937 g(11);
  for (Eigen::Index n : {3, 4})
    for (int t = 0; t < 4; ++t) {
      Polytope P = random_hpoly(g, n, 6, 4);
      QMatrix A(3, n);
      QVector b(3);
      for (int i = 0; i < 3; ++i) {
        A.row(i) = random_vec(g, n, 2, 3).transpose();
        b(i) = qq(1 + i, 2);
      }
      Polytope lazy1 = P.intersect_halfspaces(A, b);  // H-form only: FM path
      Polytope lazy2 = P.intersect_halfspaces(A, b);
      (void)lazy2.vertices();  // forces the vertex path
      std::vector<int> keep;
      for (int j = 1; j < n; ++j) keep.push_back(j);
      BOOST_TEST((lazy1.project(keep) == lazy2.project(keep)));
    }
}

BOOST_AUTO_TEST_CASE(operations_in_3d_and_4d) {
  std::mt19937 g(123);
  for (Eigen::Index n : {3, 4}) {
    Polytope P = random_vpoly(g, n, points_for(n), 4);
    Polytope Q = random_hpoly(g, n, 5, 3);
    // Intersection ⊆ both, and every vertex of each operand inside the other is in it.
    Polytope I = P.intersect(Q);
    BOOST_TEST(P.contains(I));
    BOOST_TEST(Q.contains(I));
    for (Eigen::Index i = 0; i < P.num_vertices(); ++i) {
      QVector v = P.vertices().row(i).transpose();
      BOOST_TEST(I.contains(v) == Q.contains(v));
    }
    // Hull ⊇ both; its vertices come from the operands.
    Polytope H = P.hull(Q);
    BOOST_TEST(H.contains(P));
    BOOST_TEST(H.contains(Q));
    for (Eigen::Index i = 0; i < H.num_vertices(); ++i) {
      QVector v = H.vertices().row(i).transpose();
      BOOST_TEST((P.contains(v) || Q.contains(v)));
    }
    // Volume: inclusion–exclusion bound and scaling.
    BOOST_TEST(H.volume() >= P.volume());
    BOOST_TEST(Rational(P.scale(Rational(1, 2)).volume() * Rational(1 << n)) == P.volume());
    BOOST_TEST(P.translate(random_vec(g, n)).volume() == P.volume());
    // Linear map: volume scales with |det M|.
    QMatrix M = QMatrix::Identity(n, n) * Rational(2);
    M(0, 1) = 1;
    M(n - 1, 0) = Rational(-1, 3);
    Polytope MP = P.linear_map(M);
    Rational det = 1;
    {
      // det by the exact rank-revealing elimination in the test (independent of the library).
      QMatrix T = M;
      for (Eigen::Index c = 0; c < n; ++c) {
        det *= T(c, c);
        for (Eigen::Index r = c + 1; r < n; ++r) {
          Rational f = T(r, c) / T(c, c);
          T.row(r) -= f * T.row(c);
        }
      }
    }
    BOOST_TEST(MP.volume() == Rational(abs(det) * P.volume()));
    BOOST_TEST((MP.preimage(M) == P));
    // Chebyshev centre: the cube fits, and a slightly larger one does not.
    auto [c, r] = Q.chebyshev_center();
    BOOST_TEST(r > 0);
    Polytope cube = Polytope::box(c - QVector::Constant(n, r), c + QVector::Constant(n, r));
    BOOST_TEST(Q.contains(cube));
    Rational r2 = r * Rational(101, 100);
    BOOST_TEST(!Q.contains(Polytope::box(c - QVector::Constant(n, r2), c + QVector::Constant(n, r2))));
    // Containment margins agree with contains().
    auto m = Q.containment_margin(I);
    BOOST_TEST(m.holds == Q.contains(I));
    auto m2 = I.containment_margin(Q);
    BOOST_TEST(m2.holds == I.contains(Q));
    if (!m2.holds) {
      BOOST_TEST(m2.margin < 0);
      BOOST_TEST(!I.contains(m2.witness));
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
