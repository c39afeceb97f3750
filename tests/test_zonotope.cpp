// Zonotopes (geometry/zonotope.h) against the Polytope engine: the same set computed both ways
// (H-form by generator subsets vs Minkowski sums of segments by hulls), support, membership,
// volume, in 2-D and 3-D, with degenerate generators (zero, parallel, rank-deficient).
#include <boost/test/unit_test.hpp>

#include <random>

#include "tubecert/geometry/zonotope.h"

using namespace tubecert;

namespace {

// The Polytope engine's own zonotope: c ⊕ [−g1, g1] ⊕ … by hulls of vertex sums.
Polytope by_segments(const QVector& c, const QMatrix& G) {
  Polytope P = Polytope::point(c);
  for (Eigen::Index i = 0; i < G.cols(); ++i) {
    QMatrix seg(2, G.rows());
    seg.row(0) = -G.col(i).transpose();
    seg.row(1) = G.col(i).transpose();
    P = P.minkowski_sum(Polytope::from_vertices(seg));
  }
  return P;
}

struct Case {
  QVector c;
  QMatrix G;
};

// Random small integer-ratio data; `degenerate` plants a zero generator, a parallel pair and
// (in 3-D, sometimes) all generators in a plane.
Case random_case(std::mt19937& rng, int n, int m, bool degenerate) {
  std::uniform_int_distribution<int> v(-4, 4), d(1, 3);
  Case k{QVector(n), QMatrix(n, m)};
  for (int i = 0; i < n; ++i) k.c(i) = Rational(v(rng), d(rng));
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) k.G(i, j) = Rational(v(rng), d(rng));
  for (Eigen::Index i = 0; i < k.c.size(); ++i) k.c(i).canonicalize();
  for (Eigen::Index j = 0; j < k.G.cols(); ++j)
    for (Eigen::Index i = 0; i < k.G.rows(); ++i) k.G(i, j).canonicalize();
  if (degenerate && m >= 3) {
    k.G.col(0).setZero();
    k.G.col(1) = Rational(-3, 2) * k.G.col(2);
    if (n == 3 && rng() % 2) k.G.row(2) = k.G.row(0) + k.G.row(1);  // every generator in a plane
  }
  return k;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_box_is_the_polytope_box) {
  QVector lo(3), hi(3);
  lo << -1, Rational(1, 2), 0;
  hi << 2, Rational(1, 2), 3;  // a flat side: no generator for it
  const Zonotope z = Zonotope::box(lo, hi);
  BOOST_TEST(z.num_generators() == 2);
  BOOST_TEST((z.to_polytope() == Polytope::box(lo, hi)));
  BOOST_TEST(z.volume() == 0);
  lo(1) = 0;
  BOOST_TEST((Zonotope::box(lo, hi).volume() == Rational(3 * 1 * 3, 2)));  // 3 × 1/2 × 3
}

BOOST_AUTO_TEST_CASE(both_engines_agree_on_random_zonotopes) {
  std::mt19937 rng(11);
  int compared = 0;
  for (int n : {2, 3})
    for (int trial = 0; trial < (n == 2 ? 40 : 12); ++trial) {
      const int m = 1 + static_cast<int>(rng() % (n == 2 ? 6 : 5));
      const Case k = random_case(rng, n, m, trial % 3 == 0);
      const Zonotope z(k.c, k.G);
      const Polytope ref = by_segments(k.c, k.G);
      BOOST_TEST_CONTEXT("n " << n << " trial " << trial << " m " << m) {
        const Polytope P = z.to_polytope();
        BOOST_TEST((P == ref));
        BOOST_TEST(z.volume() == ref.volume());
        std::uniform_int_distribution<int> v(-5, 5);
        for (int t = 0; t < 6; ++t) {
          QVector a(n);
          for (int i = 0; i < n; ++i) a(i) = v(rng);
          if (a.isZero()) continue;
          BOOST_TEST(z.support(a) == ref.support(a));
        }
        // Membership: the vertices (on the boundary), points pushed out past them, the centre.
        const QMatrix& V = ref.vertices();
        for (Eigen::Index r = 0; r < V.rows() && r < 6; ++r) {
          const QVector x = V.row(r).transpose();
          BOOST_TEST(z.contains(x));
          const QVector out = QVector(k.c + Rational(11, 10) * (x - k.c));
          if (out != x) BOOST_TEST(z.contains(out) == ref.contains(out));
        }
        BOOST_TEST(z.contains(k.c));
        ++compared;
      }
    }
  BOOST_TEST(compared == 52);
}

BOOST_AUTO_TEST_CASE(map_sum_scale_and_reduction_keep_the_set) {
  std::mt19937 rng(3);
  const Case a = random_case(rng, 2, 3, false), b = random_case(rng, 2, 2, false);
  const Zonotope za(a.c, a.G), zb(b.c, b.G);
  BOOST_TEST((za.sum(zb).to_polytope() == za.to_polytope().minkowski_sum(zb.to_polytope())));
  BOOST_TEST((za.scale(Rational(5, 2)).to_polytope() == za.to_polytope().scale(Rational(5, 2))));
  QMatrix M(2, 2);
  M << 1, Rational(1, 2), Rational(-1, 3), 2;
  const Polytope mapped = Polytope::from_vertices(QMatrix(za.to_polytope().vertices() * M.transpose()));
  BOOST_TEST((za.map(M).to_polytope() == mapped));
  // Zero and parallel generators merge into fewer generators and the same set.
  QMatrix G(2, 4);
  G << 1, 0, -2, Rational(1, 2), 1, 0, -2, 0;
  const Zonotope d(QVector::Zero(2), G);
  const Zonotope r = d.reduced();
  BOOST_TEST(r.num_generators() == 2);
  BOOST_TEST((r.to_polytope() == by_segments(QVector::Zero(2), G)));
}

BOOST_AUTO_TEST_CASE(misuse_throws) {
  BOOST_CHECK_THROW(Zonotope(QVector::Zero(2), QMatrix::Zero(3, 1)), std::invalid_argument);
  const Zonotope z = Zonotope::box(QVector::Zero(2), QVector::Ones(2));
  BOOST_CHECK_THROW(z.support(QVector::Zero(3)), std::invalid_argument);
  BOOST_CHECK_THROW(z.scale(Rational(-1)), std::invalid_argument);
  BOOST_CHECK_THROW(Zonotope::box(QVector::Ones(2), QVector::Zero(2)), std::invalid_argument);
}
