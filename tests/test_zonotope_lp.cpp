// ZonotopeSumLp (geometry/zonotope_lp.h) against two independent answers: the exact H-form of the
// same set built by hulls (Zonotope::to_polytope, Polytope::minkowski_sum) on small random
// cases, and the candidate-normal rows (ZonotopeSumRows) on zonotopes with many generators.
// The verdicts must agree on every probe point, including points 2^−80 off the boundary (in a
// zonotope alone, only the exact simplex decides those: the test asserts that it ran; in a sum,
// P's rows moved out by Z and the crossover take some of them); on_boundary must agree
// with the H-form's exact ℓ1 margin being 0; the margin estimate must be the ℓ1 distance to
// the boundary up to rounding.
#include <boost/test/unit_test.hpp>

#include <random>

#include "test_polytope_util.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/geometry/zonotope_rows.h"

using namespace tubecert;
using tubecert::test::probe_points;
using tubecert::test::random_full_polytope;
using tubecert::test::random_zonotope;

namespace {

struct PathCount {
  int representation = 0, separation = 0, crossover = 0, exact = 0;
  void add(geometry_detail::ZonotopeSumLp::Path p) {
    representation += p == geometry_detail::ZonotopeSumLp::Path::kRepresentation;
    separation += p == geometry_detail::ZonotopeSumLp::Path::kSeparation;
    crossover += p == geometry_detail::ZonotopeSumLp::Path::kCrossover;
    exact += p == geometry_detail::ZonotopeSumLp::Path::kExactSimplex;
  }
};

void check_against(const geometry_detail::ZonotopeSumLp& lp, const Polytope& K, const std::vector<QVector>& pts, PathCount* paths) {
  for (const QVector& y : pts) {
    const bool in = K.contains(y);
    const geometry_detail::ZonotopeSumLp::Decision d = lp.decide(y, true);
    BOOST_TEST(d.holds == in);
    paths->add(d.path);
    if (in) {
      const Rational m = tubecert::test::l1_margin(K, y);
      BOOST_TEST(lp.on_boundary(y) == (m == 0));
      const double md = to_double(m);
      BOOST_TEST(std::abs(d.margin - md) <= 1e-9 * (1 + std::abs(md)));
    } else {
      BOOST_TEST(!lp.on_boundary(y));
      BOOST_TEST(d.margin <= 0);
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(lp_membership_in_a_zonotope_matches_the_h_form) {
  std::mt19937 rng(21);
  PathCount paths;
  for (int n : {2, 3}) {
    for (int trial = 0; trial < 6; ++trial) {
      const Zonotope z = random_zonotope(rng, n, n + 1 + trial % 3);
      const geometry_detail::ZonotopeSumLp lp(z);
      const Polytope K = z.to_polytope();
      BOOST_TEST_CONTEXT("n = " << n << ", trial " << trial) { check_against(lp, K, probe_points(rng, K, z.centre()), &paths); }
    }
  }
  // All three ways of deciding were exercised: points 2^−80 off the boundary need the exact simplex.
  BOOST_TEST(paths.representation > 0);
  BOOST_TEST(paths.separation > 0);
  BOOST_TEST(paths.exact > 0);
}

BOOST_AUTO_TEST_CASE(lp_membership_in_a_sum_matches_the_minkowski_sum) {
  std::mt19937 rng(22);
  PathCount paths;
  for (int n : {2, 3}) {
    for (int trial = 0; trial < 4; ++trial) {
      const Zonotope z = random_zonotope(rng, n, n + trial % 2);
      const Polytope P = random_full_polytope(rng, n, n + 3 + trial);
      const geometry_detail::ZonotopeSumLp lp(P, z);
      const Polytope K = P.minkowski_sum(z.to_polytope());
      BOOST_TEST_CONTEXT("n = " << n << ", trial " << trial) { check_against(lp, K, probe_points(rng, K, K.interior_point()), &paths); }
    }
  }
  // The vertices of the sum lie on its boundary: the ray shot alone leaves them to the steps after
  // it, and the crossover settles some of them (each verdict checked against K above).
  BOOST_TEST(paths.crossover > 0);
  BOOST_TEST(paths.exact > 0);
}

BOOST_AUTO_TEST_CASE(many_generators_agree_with_the_rows) {
  // Zonotopes with many generators (where the H-form by hulls is slow), in 3-D and 4-D, and a
  // sum with a polytope: the LP and the candidate-normal rows are independent exact methods.
  std::mt19937 rng(23);
  struct Case {
    int n, m;
    bool sum;
  };
  for (const Case c : {Case{3, 40, false}, Case{4, 14, false}, Case{3, 12, true}}) {
    const Zonotope z = random_zonotope(rng, c.n, c.m);
    const Polytope P = random_full_polytope(rng, c.n, c.n + 4);
    const geometry_detail::ZonotopeSumLp lp = c.sum ? geometry_detail::ZonotopeSumLp(P, z) : geometry_detail::ZonotopeSumLp(z);
    const geometry_detail::ZonotopeSumRows rows = c.sum ? geometry_detail::ZonotopeSumRows(P, z) : geometry_detail::ZonotopeSumRows(z);
    // Support points (vertices of the set: on the boundary), nudged by ±2^−80, and random points.
    const Rational tiny = Rational(1) / Rational(mpz_class(1) << 80);
    std::vector<QVector> pts;
    for (int k = 0; k < 10; ++k) {
      const QVector a = tubecert::test::random_vec(rng, c.n);
      if (a.isZero()) continue;
      QVector v = z.support_point(a);
      if (c.sum) {
        Eigen::Index best = 0;
        for (Eigen::Index j = 1; j < P.num_vertices(); ++j)
          if ((P.vertices().row(j) * a)(0) > (P.vertices().row(best) * a)(0)) best = j;
        v += P.vertices().row(best).transpose();
      }
      const QVector centre = c.sum ? QVector(z.centre() + P.interior_point()) : z.centre();
      pts.push_back(v);
      pts.push_back(QVector(v + tiny * (v - centre)));
      pts.push_back(QVector(v - tiny * (v - centre)));
    }
    for (int k = 0; k < 60; ++k) pts.push_back(tubecert::test::random_vec(rng, c.n, 2 * c.m, 3));
    BOOST_TEST_CONTEXT("n = " << c.n << ", m = " << c.m << (c.sum ? " (sum)" : "")) {
      for (const QVector& y : pts) {
        const geometry_detail::ZonotopeSumRows::Decision r = rows.decide(y, true);
        BOOST_TEST(lp.decide(y, false).holds == r.holds);
        if (r.holds) BOOST_TEST(lp.on_boundary(y) == (*r.exact_margin == 0));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(the_exact_proofs_never_claim_wrongly) {
  // The two exact proofs on their own, fed adversarial guesses: random weights near those of a
  // point 2^−80 inside or outside the boundary, random normals. A proof that claims "inside"
  // for a point outside the H-form (or "outside" for a point inside) is a bug.
  std::mt19937 rng(25);
  int inside_proofs = 0, outside_proofs = 0, row_proofs = 0;
  for (int n : {2, 3}) {
    for (int trial = 0; trial < 4; ++trial) {
      const Zonotope z = random_zonotope(rng, n, n + 2);
      const Polytope P = random_full_polytope(rng, n, n + 2);
      const geometry_detail::ZonotopeSumLp lp(P, z);
      const Polytope K = P.minkowski_sum(z.to_polytope());
      const Eigen::Index p = P.num_vertices(), g = z.num_generators();
      std::uniform_real_distribution<double> u(-1, 1);
      for (const QVector& y : probe_points(rng, K, K.interior_point())) {
        const bool in = K.contains(y);
        for (int k = 0; k < 4; ++k) {
          // Weights: μ a random point of the simplex, λ random in [−1, 1] and pushed to ±1.
          Eigen::VectorXd w(p + g);
          for (Eigen::Index j = 0; j < p; ++j) w(j) = std::abs(u(rng));
          w.head(p) /= w.head(p).sum();
          for (Eigen::Index i = 0; i < g; ++i) w(p + i) = k % 2 ? u(rng) : (u(rng) > 0 ? 1 : -1);
          const bool claims_in = lp.prove_inside(w, y);
          BOOST_TEST((!claims_in || in));
          inside_proofs += claims_in;
          Eigen::VectorXd a(n);
          for (int i = 0; i < n; ++i) a(i) = u(rng);
          const bool claims_out = lp.prove_outside(a, y);
          BOOST_TEST((!claims_out || !in));
          outside_proofs += claims_out;
        }
        // P's rows moved out by Z: each is a supporting hyperplane of P ⊕ Z (P's facet normals are
        // facet normals of the sum), so points 2^−80 beyond a facet of the sum are proven outside.
        const bool by_rows = lp.prove_outside_by_rows(to_double(y), y);
        BOOST_TEST((!by_rows || !in));
        row_proofs += by_rows;
      }
    }
  }
  BOOST_TEST(inside_proofs > 0);
  BOOST_TEST(outside_proofs > 0);
  BOOST_TEST(row_proofs > 0);
}

BOOST_AUTO_TEST_CASE(the_exact_proofs_succeed_on_planted_answers) {
  // Planted: y = c + Vᵀμ + Gλ for weights strictly inside their bounds is proven inside from
  // those very weights; y + 1·a for a facet normal a (scaled to ‖a‖∞ = 1) of a vertex of
  // the set is proven outside by a, by a violation of at least 1.
  std::mt19937 rng(26);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int n : {2, 3, 4}) {
    const Zonotope z = random_zonotope(rng, n, n + 3);
    const Polytope P = random_full_polytope(rng, n, n + 2);
    const geometry_detail::ZonotopeSumLp lp(P, z);
    const Eigen::Index p = P.num_vertices(), g = z.num_generators();
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd w(p + g);
      for (Eigen::Index j = 0; j < p; ++j) w(j) = 0.1 + std::abs(u(rng));
      w.head(p) /= w.head(p).sum();
      for (Eigen::Index i = 0; i < g; ++i) w(p + i) = u(rng);
      const QVector wq = from_double(w);
      QVector y = z.centre() + z.generators() * wq.tail(g);
      for (Eigen::Index j = 0; j < p; ++j) y += wq(j) * P.vertices().row(j).transpose();
      BOOST_TEST(lp.prove_inside(w, y));
      Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
      a(k % n) = (k / n) % 2 ? 1.0 : -1.0;
      const QVector aq = from_double(a);
      const QVector far = z.support_point(aq) + [&] {
        Eigen::Index best = 0;
        for (Eigen::Index j = 1; j < p; ++j)
          if ((P.vertices().row(j) * aq)(0) > (P.vertices().row(best) * aq)(0)) best = j;
        return QVector(P.vertices().row(best).transpose());
      }() + aq;
      double violation = 0;
      BOOST_TEST(lp.prove_outside(a, far, &violation));
      BOOST_TEST(violation == 1.0, boost::test_tools::tolerance(1e-12));
      BOOST_TEST(!lp.prove_outside(a, y));
      BOOST_TEST(!lp.prove_inside(w, far));  // the weights of y prove nothing about a point outside
    }
  }
}

BOOST_AUTO_TEST_CASE(four_dimensional_box_sum_in_closed_form) {
  // [−1, 1]^4 as a zonotope plus the box [0, 1]^4: the sum is [−1, 2]^4, and the ℓ1 distance of
  // an inside point to its boundary is its smallest distance to a side.
  const Zonotope z = Zonotope::box(QVector::Constant(4, Rational(-1)), QVector::Constant(4, Rational(1)));
  const Polytope P = Polytope::box(QVector::Constant(4, Rational(0)), QVector::Constant(4, Rational(1)));
  const geometry_detail::ZonotopeSumLp lp(P, z);
  QVector y = QVector::Constant(4, Rational(1, 2));
  y(3) = Rational(1, 4);
  geometry_detail::ZonotopeSumLp::Decision d = lp.decide(y, true);
  BOOST_TEST(d.holds);
  BOOST_TEST(d.margin == 1.25, boost::test_tools::tolerance(1e-12));
  BOOST_TEST((d.path == geometry_detail::ZonotopeSumLp::Path::kRepresentation));
  BOOST_TEST(!lp.on_boundary(y));
  // Ray shots from y: 3/2 to the side x1 = 2, 5/4 back to the side x4 = −1; from outside, none.
  Eigen::VectorXd e = Eigen::VectorXd::Zero(4);
  e(0) = 1;
  BOOST_TEST(lp.ray(to_double(y), e) == 1.5, boost::test_tools::tolerance(1e-12));
  e(0) = 0, e(3) = -1;
  BOOST_TEST(lp.ray(to_double(y), e) == 1.25, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(std::isnan(lp.ray(Eigen::VectorXd::Constant(4, 3.0), e)));
  y(1) = Rational(2);
  BOOST_TEST(lp.decide(y, false).holds);
  BOOST_TEST(lp.on_boundary(y));
  {
    // The weights of the vertex (0, 1, 0, 0) of P represent y with λ = (1/2, 1, 1/2, 1/4): a
    // proof that y is in the set, not that it is interior (λ_2 sits at its bound).
    Eigen::VectorXd w = Eigen::VectorXd::Zero(P.num_vertices() + 4);
    for (Eigen::Index j = 0; j < P.num_vertices(); ++j)
      if (tubecert::test::same(P.vertices().row(j), tubecert::test::vec({0, 1, 0, 0}).transpose())) w(j) = 1;
    BOOST_REQUIRE(w.sum() == 1.0);
    BOOST_TEST(lp.prove_inside(w, y));
    BOOST_TEST(!lp.prove_inside(w, y, /*strict=*/true));
    QVector y_in = y;
    y_in(1) = Rational(3, 2);
    BOOST_TEST(lp.prove_inside(w, y_in, /*strict=*/true));
  }
  // 2^−90 beyond the side x2 = 2, the row x2 <= 1 of P moved out by h_Z(e2) = 1: in double the ray
  // shot ends at y (t = 1), and the row proves y outside exactly, by its excess 2^−90. Without P
  // (Z alone, the side x2 = 1) the same kind of point goes to the exact simplex.
  y(1) = Rational(2) + Rational(1) / Rational(mpz_class(1) << 90);
  d = lp.decide(y, true);
  BOOST_TEST(!d.holds);
  BOOST_TEST((d.path == geometry_detail::ZonotopeSumLp::Path::kSeparation));
  BOOST_TEST(d.margin == -std::ldexp(1.0, -90), boost::test_tools::tolerance(1e-9));
  double excess = 0;
  BOOST_TEST(lp.prove_outside_by_rows(to_double(y), y, &excess));
  BOOST_TEST(excess == std::ldexp(1.0, -90), boost::test_tools::tolerance(1e-9));
  y(1) = Rational(2);
  BOOST_TEST(!lp.prove_outside_by_rows(to_double(y), y));  // on the side: not outside
  {
    const geometry_detail::ZonotopeSumLp lz(z);
    QVector yz = QVector::Zero(4);
    yz(1) = Rational(1) + Rational(1) / Rational(mpz_class(1) << 90);
    const geometry_detail::ZonotopeSumLp::Decision dz = lz.decide(yz, false);
    BOOST_TEST(!dz.holds);
    BOOST_TEST((dz.path == geometry_detail::ZonotopeSumLp::Path::kExactSimplex));
    BOOST_TEST(!lz.prove_outside_by_rows(to_double(yz), yz));  // no P, no rows
  }
  y(1) = Rational(5);
  d = lp.decide(y, true);
  BOOST_TEST(!d.holds);
  BOOST_TEST((d.path == geometry_detail::ZonotopeSumLp::Path::kSeparation));
  BOOST_TEST(d.margin == -3.0, boost::test_tools::tolerance(1e-9));  // 3 beyond the side x2 = 2
}

BOOST_AUTO_TEST_CASE(non_finite_points_flat_zonotopes_and_sizes) {
  std::mt19937 rng(24);
  const Zonotope z = random_zonotope(rng, 3, 5);
  const geometry_detail::ZonotopeSumLp lp(z);
  const QVector v = z.support_point(QVector::Ones(3));
  BOOST_TEST(!lp.decide(Eigen::VectorXd::Constant(3, NAN), [&] { return v; }, false).holds);
  BOOST_TEST(!lp.decide(Eigen::VectorXd::Constant(3, INFINITY), [&] { return v; }, false).holds);
  BOOST_CHECK_THROW(lp.decide(Eigen::VectorXd::Zero(2), [&] { return v; }, false), std::invalid_argument);
  QMatrix G(3, 2);
  G << 1, 0, 0, 1, 0, 0;
  BOOST_CHECK_THROW(geometry_detail::ZonotopeSumLp(Zonotope(QVector::Zero(3), G)), std::invalid_argument);
  BOOST_CHECK_THROW(geometry_detail::ZonotopeSumLp(random_full_polytope(rng, 2, 4), z), std::invalid_argument);
}
