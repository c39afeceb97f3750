// sum_volume (geometry/sum_volume.h): vol(P ⊕ Z) by the prism formula, against the exact volume
// of the same set built by hulls (Zonotope::to_polytope, Polytope::minkowski_sum), in 1-D to
// 4-D, with degenerate generators and flat sets; its three paths (exact, interval, reduction)
// must each contain the hull's exact volume, and the first must equal it.
#include <boost/test/unit_test.hpp>

#include <random>

#include "test_polytope_util.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/geometry/sum_volume.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using tubecert::test::qq;
using tubecert::test::random_full_polytope;
using tubecert::test::random_zonotope;

namespace {

Rational hull_volume(const Polytope& P, const Zonotope& Z) { return P.minkowski_sum(Z.to_polytope()).volume(); }

/// lo <= v <= hi, compared exactly.
bool encloses(const SumVolume& s, const Rational& v) { return Rational(s.lo) <= v && v <= Rational(s.hi); }

SumVolumeOptions interval_only() {
  SumVolumeOptions o;
  o.max_exact_work = 0;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_CASE(exact_and_interval_paths_agree_with_the_hull) {
  std::mt19937 rng(11);
  int cases = 0;
  for (int n = 1; n <= 4; ++n) {
    for (int trial = 0; trial < (n == 4 ? 4 : 8); ++trial) {
      const int m = 1 + trial % (n == 4 ? 4 : 6);
      const Polytope P = random_full_polytope(rng, n, n + 3);
      const Zonotope Z = random_zonotope(rng, n, std::max(m, n));
      const Rational v = hull_volume(P, Z);
      const SumVolume e = sum_volume(P, Z);
      BOOST_REQUIRE(e.exact.has_value());
      BOOST_TEST(*e.exact == v, "n = " << n << " trial " << trial << ": " << e.exact->get_str() << " vs " << v.get_str());
      BOOST_TEST(!e.reduced());
      const SumVolume f = sum_volume(P, Z, interval_only());
      BOOST_TEST(!f.exact.has_value());
      BOOST_TEST(encloses(f, v), "n = " << n << " trial " << trial << ": [" << f.lo << ", " << f.hi << "] vs " << to_double(v));
      BOOST_TEST(f.relative_width() < 1e-12);
      ++cases;
    }
  }
  BOOST_TEST(cases == 28);
}

BOOST_AUTO_TEST_CASE(many_vertices_in_four_dimensions) {
  // Enough vertices that the planar projections (k = 2) leave out deep points before the exact
  // hull, and that the facet search of Cauchy's formula sees many vertices off each facet.
  std::mt19937 rng(29);
  for (int trial = 0; trial < 3; ++trial) {
    const Polytope P = random_full_polytope(rng, 4, 40);
    BOOST_TEST(P.num_vertices() > 12);
    const Zonotope Z = random_zonotope(rng, 4, 6);
    const Rational v = hull_volume(P, Z);
    const SumVolume e = sum_volume(P, Z);
    BOOST_REQUIRE(e.exact.has_value());
    BOOST_TEST(*e.exact == v, "trial " << trial);
    BOOST_TEST(encloses(sum_volume(P, Z, interval_only()), v), "trial " << trial);
  }
}

BOOST_AUTO_TEST_CASE(degenerate_generators_and_flat_sets) {
  // Zero and parallel generators, a Z of rank < n, and a flat P: the formula must skip the
  // dependent subsets and still match the hull (to_polytope falls back to segment sums).
  std::mt19937 rng(5);
  for (int n = 2; n <= 3; ++n) {
    for (int trial = 0; trial < 6; ++trial) {
      const Polytope full = random_full_polytope(rng, n, n + 3);
      QMatrix G = random_zonotope(rng, n, n).generators();
      QMatrix Gd(n, G.cols() + 3);
      Gd << G, QVector(2 * G.col(0)), QVector::Zero(n), QVector(-G.col(1) / 3);
      if (trial % 2 == 1) {  // rank 1: every generator a multiple of the first
        for (Eigen::Index j = 1; j < Gd.cols(); ++j) Gd.col(j) = Rational(j - 2) * Gd.col(0);
      }
      const Zonotope Z(QVector::Zero(n), Gd);
      Polytope P = full;
      if (trial >= 3) {  // flat P: its vertices projected onto the hyperplane x_0 = 0
        QMatrix V = full.vertices();
        V.col(0).setZero();
        P = Polytope::from_vertices(V);
        BOOST_TEST(P.affine_dim() == n - 1);
      }
      const Rational v = hull_volume(P, Z);
      const SumVolume e = sum_volume(P, Z);
      BOOST_REQUIRE(e.exact.has_value());
      BOOST_TEST(*e.exact == v, "n = " << n << " trial " << trial);
      BOOST_TEST(encloses(sum_volume(P, Z, interval_only()), v), "n = " << n << " trial " << trial);
    }
  }
}

BOOST_AUTO_TEST_CASE(closed_forms) {
  // A box plus a box: Π (a_i + 2 h_i).
  const Polytope P = Polytope::box(QVector::Constant(3, Rational(0)), (QVector(3) << 2, qq(1, 2), 3).finished());
  const Zonotope B = Zonotope::box((QVector(3) << -1, qq(-1, 4), 0).finished(), (QVector(3) << 1, qq(1, 4), qq(1, 3)).finished());
  const Rational want = Rational(2 + 2) * Rational(qq(1, 2) + qq(1, 2)) * Rational(3 + qq(1, 3));
  BOOST_TEST(*sum_volume(P, B).exact == want);
  BOOST_TEST(encloses(sum_volume(P, B, interval_only()), want));
  // A point plus Z: the zonotope's own volume 2^n Σ |det G_S| (Zonotope::volume).
  std::mt19937 rng(3);
  const Zonotope Z = random_zonotope(rng, 3, 9);
  const Polytope pt = Polytope::point(QVector::Zero(3));
  BOOST_TEST(*sum_volume(pt, Z).exact == Z.volume());
  // The empty set stays empty.
  BOOST_TEST(*sum_volume(Polytope::empty(3), Z).exact == 0);
  // A square plus a segment: area + 2 |g| · (the square's width across g), here 1 + 2·1·1.
  const Polytope sq = Polytope::box(QVector::Zero(2), QVector::Ones(2));
  const Zonotope seg(QVector::Zero(2), (QMatrix(2, 1) << 1, 0).finished());
  BOOST_TEST(*sum_volume(sq, seg).exact == 3);
}

BOOST_AUTO_TEST_CASE(reduction_encloses_the_volume) {
  // A budget too small for all generators: the inner formula (largest generators) and the
  // outer one (those plus the box of the rest) must bracket the exact volume, strictly here.
  std::mt19937 rng(21);
  for (int n = 2; n <= 3; ++n) {
    for (int trial = 0; trial < 3; ++trial) {
      const Polytope P = random_full_polytope(rng, n, n + 4);
      const Zonotope Z = random_zonotope(rng, n, 9);
      const Rational v = hull_volume(P, Z);
      SumVolumeOptions small;
      small.max_work = n == 2 ? 30 : 60;  // C(m, n−1)·p + C(m, n) <= this: m well below 9
      const SumVolume r = sum_volume(P, Z, small);
      BOOST_TEST(r.reduced());
      BOOST_TEST(r.generators == Z.reduced().num_generators());
      BOOST_TEST(!r.exact.has_value());
      BOOST_TEST(encloses(r, v), "n = " << n << " trial " << trial << ": [" << r.lo << ", " << r.hi << "] vs " << to_double(v));
      BOOST_TEST(Rational(r.lo) < v);
      BOOST_TEST(v < Rational(r.hi));
      // The same with the interval path inside.
      small.max_exact_work = 0;
      BOOST_TEST(encloses(sum_volume(P, Z, small), v));
    }
  }
}

BOOST_AUTO_TEST_CASE(rounded_data_still_enclose) {
  // Long rationals (forced here: round_bits = 0) are rounded to doubles on the safe side; the
  // bounds must still hold, with and without the reduction. The inputs have entries like 1/3,
  // so the rounding errs and both boxes of the bound are non-zero.
  std::mt19937 rng(17);
  for (int trial = 0; trial < 4; ++trial) {
    const Polytope P = random_full_polytope(rng, 4, 8);
    const Zonotope Z = random_zonotope(rng, 4, 5 + trial);
    const Rational v = hull_volume(P, Z);
    SumVolumeOptions o;
    o.round_bits = 0;
    const SumVolume r = sum_volume(P, Z, o);
    BOOST_TEST(r.rounded);
    BOOST_TEST(!r.exact.has_value());
    BOOST_TEST(encloses(r, v), "trial " << trial << ": [" << r.lo << ", " << r.hi << "] vs " << to_double(v));
    BOOST_TEST(r.relative_width() < 1e-9);
    o.max_work = 200;  // and reduced
    const SumVolume rr = sum_volume(P, Z, o);
    BOOST_TEST(rr.reduced());
    BOOST_TEST(encloses(rr, v), "trial " << trial << " reduced: [" << rr.lo << ", " << rr.hi << "] vs " << to_double(v));
  }
}

BOOST_AUTO_TEST_CASE(three_state_K_H_against_monte_carlo) {
  // The 3-state example's K_H = K̄_6 ⊕ Z (333 and 198 generators: no hull to compare with): the
  // enclosure must be tight and agree with an independent estimate, the fraction of uniform
  // points of X = [−3, 3]^3 that the exact membership test (ZonotopeMembership) puts in K_H,
  // within 4 standard deviations (about 2.5 % here). A lost factor 2^k or term would not.
  const design::Design d =
      design::make_design(io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml"));
  std::mt19937 rng(7);
  int models = 0;
  for (const design::TubeSetsOutcome& o : design::compute_tube_sets_each(d)) {
    BOOST_REQUIRE(o.sets.has_value());
    const SetBundle& s = o.sets->sets;
    BOOST_REQUIRE(s.Z_zonotope.has_value());
    const SumVolume v = sum_volume(s.K_bar.back(), *s.Z_zonotope);
    BOOST_TEST(!v.reduced());
    BOOST_TEST(v.relative_width() < 1e-12);
    BOOST_TEST(v.lo > to_double(s.K_bar.back().volume()));  // Z has interior: K_H is larger than K̄_H
    const ZonotopeMembership in_K_H(s.K_bar.back(), *s.Z_zonotope);
    constexpr int kPoints = 6000;
    int hits = 0;
    std::uniform_int_distribution<int> coord(-3 * 4096, 3 * 4096);
    for (int k = 0; k < kPoints; ++k) {
      QVector x(3);
      for (int j = 0; j < 3; ++j) x(j) = Rational(coord(rng), 4096);
      hits += in_K_H.decide(to_double(x), Eigen::VectorXd(), [&] { return x; }, false).holds;
    }
    const double p = static_cast<double>(hits) / kPoints, sigma = 216 * std::sqrt(p * (1 - p) / kPoints);
    BOOST_TEST(std::abs(216 * p - v.estimate()) < 4 * sigma, o.model.key << ": Monte Carlo " << 216 * p << " ± " << sigma
                                                                       << " vs [" << v.lo << ", " << v.hi << "]");
    ++models;
  }
  BOOST_TEST(models == 2);
}

BOOST_AUTO_TEST_CASE(bad_arguments) {
  const Zonotope Z = Zonotope::box(QVector::Zero(2), QVector::Ones(2));
  BOOST_CHECK_THROW(sum_volume(Polytope::box(QVector::Zero(3), QVector::Ones(3)), Z), std::invalid_argument);
  SumVolumeOptions nan;
  nan.max_work = std::nan("");
  BOOST_CHECK_THROW(sum_volume(Polytope::box(QVector::Zero(2), QVector::Ones(2)), Z, nan), std::invalid_argument);
}
