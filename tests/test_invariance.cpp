// Invariance algorithms: the mRPI outer approximation (M20), tightening, Gilbert–Tan maximal
// invariant sets, Pre(S) and the robust controllable sets (M24). Known answers worked out by
// hand, exact identities, and cross-checks between independent methods.
#include <boost/test/unit_test.hpp>

#include <Eigen/LU>
#include <random>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/zonotope.h"
#include "tubecert/invariance/max_invariant.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/invariance/pre.h"
#include "tubecert/invariance/tightening.h"

using namespace tubecert;

namespace {

// p/d in canonical form (mpq_class(p, d) does NOT reduce the fraction, and GMP's equality
// test assumes reduced operands).
Rational q(long p, long d = 1) {
  Rational r(p, d);
  r.canonicalize();
  return r;
}

QVector vec(std::initializer_list<Rational> v) {
  QVector r(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const Rational& x : v) r(i++) = x;
  return r;
}

QMatrix mat(Eigen::Index rows, Eigen::Index cols, std::initializer_list<Rational> v) {
  QMatrix M(rows, cols);
  Eigen::Index k = 0;
  for (const Rational& x : v) {
    M(k / cols, k % cols) = x;
    ++k;
  }
  return M;
}

Polytope box(std::initializer_list<Rational> lo, std::initializer_list<Rational> hi) {
  return Polytope::box(vec(lo), vec(hi));
}

Polytope interval(const Rational& lo, const Rational& hi) { return Polytope::box(vec({lo}), vec({hi})); }

Rational abs_q(const Rational& x) { return x < 0 ? Rational(-x) : x; }

// Matrix power, exact.
QMatrix power(const QMatrix& A, int k) {
  QMatrix P = QMatrix::Identity(A.rows(), A.cols());
  for (int i = 0; i < k; ++i) P = (A * P).eval();
  return P;
}

// A random polygon: the hull of `k` random rational points of the square [−r, r]², around c.
Polytope random_polygon(std::mt19937& rng, int k, int r, const QVector& c) {
  std::uniform_int_distribution<int> d(-8 * r, 8 * r);
  QMatrix V(k, 2);
  for (int i = 0; i < k; ++i) {
    V(i, 0) = c(0) + q(d(rng), 8);
    V(i, 1) = c(1) + q(d(rng), 8);
  }
  return Polytope::from_vertices(V);
}

Polytope random_polytope(std::mt19937& rng, int n, int k, int r) {
  std::uniform_int_distribution<int> d(-8 * r, 8 * r);
  QMatrix V(k, n);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < n; ++j) V(i, j) = q(d(rng), 8);
  return Polytope::from_vertices(V);
}

}  // namespace

// ---- mRPI (M20) -----------------------------------------------------------------------------

BOOST_AUTO_TEST_SUITE(mrpi)

// x+ = a x + w, |w| <= 1: F∞ = [−1/(1−|a|), 1/(1−|a|)]. By hand: α°(s) = |a|^s,
// M(s) = Σ_{i<s} |a|^i = (1 − |a|^s)/(1 − |a|), so s is the smallest s with
// |a|^s (ε + M(s)) <= ε, and Z = (1 − α)⁻¹ [−M, M] = F∞ exactly.
BOOST_AUTO_TEST_CASE(scalar_system_has_the_closed_form_answer) {
  const Rational eps = q(1, 1000);
  for (const Rational& a : {q(1, 2), q(-3, 5), q(9, 10), q(-1, 7), q(0)}) {
    const Rational aa = abs_q(a);
    // Independent search of s from the closed forms.
    int s_hand = 0;
    Rational pw = 1;
    for (int s = 1; s < 1000; ++s) {
      pw *= aa;                                  // |a|^s
      const Rational M = (aa == 0) ? Rational(1) : (1 - pw) / (1 - aa);
      if (pw * (eps + M) <= eps) {
        s_hand = s;
        break;
      }
    }
    MrpiResult r = mrpi_outer_approximation(mat(1, 1, {a}), interval(-1, 1), eps);
    BOOST_TEST_CONTEXT("a = " << a.get_str()) {
      BOOST_TEST(r.s == s_hand);
      Rational alpha_hand = 1;
      for (int i = 0; i < s_hand; ++i) alpha_hand *= aa;
      BOOST_TEST(r.alpha == alpha_hand);
      const Rational f = 1 / (1 - aa);
      const Polytope F_inf = interval(-f, f);
      BOOST_TEST(r.Z.contains(F_inf));                         // F∞ ⊆ Z
      BOOST_TEST(F_inf.minkowski_sum(interval(-eps, eps)).contains(r.Z));  // Z ⊆ F∞ ⊕ εB
      BOOST_TEST((r.Z == F_inf));                              // in 1-D even equal
      BOOST_TEST(r.achieved_precision <= eps);
      BOOST_TEST(r.epsilon == eps);
    }
  }
}

// Diagonal A_K and a box W: A_K^i W is the box with half-widths |a_j|^i, so F∞ is the box
// with half-widths 1/(1 − |a_j|) and F_s the box with half-widths Σ_{i<s} |a_j|^i.
BOOST_AUTO_TEST_CASE(diagonal_system_with_box_disturbance) {
  const QMatrix A = mat(2, 2, {q(1, 2), 0, 0, q(-1, 3)});
  const Polytope W = box({-1, -1}, {1, 1});
  const Rational eps = q(1, 10000);
  MrpiResult r = mrpi_outer_approximation(A, W, eps);
  const Polytope F_inf = box({-2, q(-3, 2)}, {2, q(3, 2)});
  BOOST_TEST(r.Z.contains(F_inf));
  BOOST_TEST(F_inf.minkowski_sum(box({-eps, -eps}, {eps, eps})).contains(r.Z));
  // F_s by hand.
  Rational h1 = 0, h2 = 0, p1 = 1, p2 = 1;
  for (int i = 0; i < r.s; ++i) {
    h1 += p1;
    h2 += p2;
    p1 *= q(1, 2);
    p2 *= q(1, 3);
  }
  BOOST_TEST((r.F_s == box({-h1, -h2}, {h1, h2})));
  BOOST_TEST(r.alpha == (p1 > p2 ? p1 : p2));  // α°(s) = max_j |a_j|^s for a box W
  BOOST_TEST(r.M == h1);                       // M(s) = the largest half-width
  // s is the smallest admissible index: the test fails at s − 1.
  BOOST_REQUIRE(r.s >= 2);
  auto [a_prev, M_prev] = mrpi_alpha_and_M(A, W, r.s - 1);
  BOOST_TEST(!(a_prev * (eps + M_prev) <= eps));
  auto [a_now, M_now] = mrpi_alpha_and_M(A, W, r.s);
  BOOST_TEST(a_now == r.alpha);
  BOOST_TEST(M_now == r.M);
}

// A contracting rotation (ρ = 4/5, cos = 3/5): Z is RPI, contains F_s, and the index is minimal.
BOOST_AUTO_TEST_CASE(rotation_scaled_system_is_rpi) {
  const QMatrix A = q(4, 5) * mat(2, 2, {q(3, 5), q(-4, 5), q(4, 5), q(3, 5)});
  const Polytope W = box({q(-1, 10), q(-1, 5)}, {q(1, 5), q(1, 10)});  // asymmetric, 0 inside
  const Rational eps = q(1, 1000);
  MrpiResult r = mrpi_outer_approximation(A, W, eps);
  // A Z ⊕ W ⊆ Z, with the sum formed explicitly.
  BOOST_TEST(r.Z.contains(r.Z.linear_map(A).minkowski_sum(W)));
  BOOST_TEST(r.Z.contains(r.F_s));
  BOOST_TEST((r.Z == r.F_s.scale(1 / (1 - r.alpha))));
  BOOST_TEST(r.achieved_precision <= eps);
  BOOST_TEST(r.achieved_precision == r.alpha * r.M / (1 - r.alpha));
  // F_s = W ⊕ A W ⊕ … ⊕ A^{s−1} W by a second route: support function additivity.
  for (const QVector& d : {vec({1, 0}), vec({0, 1}), vec({1, 1}), vec({-2, 1}), vec({q(1, 3), -1})}) {
    Rational h = 0;
    for (int i = 0; i < r.s; ++i) h += W.support(QVector(power(A, i).transpose() * d));
    BOOST_TEST(r.F_s.support(d) == h);
  }
  auto [a_prev, M_prev] = mrpi_alpha_and_M(A, W, r.s - 1);
  BOOST_TEST(!(a_prev * (eps + M_prev) <= eps));
}

// Nilpotent A_K: A_K² = 0, so F∞ = W ⊕ A_K W and α°(2) = 0.
BOOST_AUTO_TEST_CASE(nilpotent_system_gives_the_exact_mrpi) {
  const QMatrix A = mat(2, 2, {0, 1, 0, 0});
  const Polytope W = box({-1, -1}, {1, 1});
  MrpiResult r = mrpi_outer_approximation(A, W, q(1, 100));
  // By hand: Aᵀ e1 = e2 and Aᵀ e2 = 0, so α°(1) = max(h_W(±e2), h_W(0)) / 1 = 1 and M(1) = 1:
  // the test 1 · (ε + 1) <= ε fails at s = 1. A² = 0 gives α°(2) = 0, which passes, with
  // M(2) = max(h_W(e1) + h_W(e2), h_W(e2) + h_W(0)) = 2. So s = 2, α = 0, δ = 0 and
  // Z = F_2 = W ⊕ A W = [−2, 2] × [−1, 1] = F∞.
  BOOST_TEST(r.s == 2);
  BOOST_TEST(r.alpha == 0);
  BOOST_TEST(r.M == 2);
  BOOST_TEST(r.achieved_precision == 0);
  const Polytope F_inf = box({-2, -1}, {2, 1});
  BOOST_TEST((W.minkowski_sum(W.linear_map(A)) == F_inf));
  BOOST_TEST((r.F_s == F_inf));
  BOOST_TEST((r.Z == F_inf));
  auto [a1, M1] = mrpi_alpha_and_M(A, W, 1);
  BOOST_TEST(a1 == 1);
  BOOST_TEST(M1 == 1);
}

// The stopping rule of (M20) with ε comparable to M(s), where it differs from the weaker
// α M <= ε. A_K = a I in R², W = [−1, 1]²: by hand α°(s) = |a|^s and M(s) = Σ_{i<s} |a|^i,
// and (1 − α)⁻¹ F_s is the box of half-width M(s) / (1 − |a|^s) = 1 / (1 − |a|) = F∞.
// For |a| = 1/2: α° = 1/2, 1/4, 1/8 and M = 1, 3/2, 7/4 at s = 1, 2, 3, so
//   ε = 2/5: α(ε + M) = 7/10, 19/40, 43/160 — first <= 2/5 at s = 3
//            (α M = 1/2, 3/8: the weak rule would stop at s = 2);
//   ε = 1/2: α(ε + M) = 3/4, 1/2 — s = 2, with equality (the weak rule: s = 1; a strict
//            test: s = 3);
//   ε = 1:   α(ε + M) = 1 — s = 1, with equality, δ = α M / (1 − α) = 1 = ε.
BOOST_AUTO_TEST_CASE(stopping_rule_with_epsilon_comparable_to_M) {
  struct Case {
    Rational eps;
    int s;
    Rational alpha, M, delta;
  };
  const Case cases[] = {{q(2, 5), 3, q(1, 8), q(7, 4), q(1, 4)},
                        {q(1, 2), 2, q(1, 4), q(3, 2), q(1, 2)},
                        {q(1), 1, q(1, 2), q(1), q(1)}};
  const Polytope W = box({-1, -1}, {1, 1});
  for (const Rational& a : {q(1, 2), q(-1, 2)}) {
    const QMatrix A = mat(2, 2, {a, 0, 0, a});
    for (const Case& c : cases) {
      BOOST_TEST_CONTEXT("a = " << a.get_str() << ", eps = " << c.eps.get_str()) {
        MrpiResult r = mrpi_outer_approximation(A, W, c.eps);
        BOOST_TEST(r.s == c.s);
        BOOST_TEST(r.alpha == c.alpha);
        BOOST_TEST(r.M == c.M);
        BOOST_TEST(r.achieved_precision == c.delta);
        BOOST_TEST((r.F_s == box({-c.M, -c.M}, {c.M, c.M})));
        BOOST_TEST((r.Z == box({-2, -2}, {2, 2})));
      }
    }
    // α°(s), M(s) for s = 1..6 in closed form.
    Rational pw = 1, M = 0;
    for (int s = 1; s <= 6; ++s) {
      M += pw;
      pw *= q(1, 2);
      auto [al, Ms] = mrpi_alpha_and_M(A, W, s);
      BOOST_TEST(al == pw, "s = " << s);
      BOOST_TEST(Ms == M, "s = " << s);
    }
  }
}

// Unequal rates and widths, so that α° and M come from different coordinates: A_K =
// diag(1/2, −1/3), W = [−1, 1] × [−2, 2]. By hand α°(s) = max(2^−s, 3^−s) = 2^−s (rows of x1)
// and M(s) = max(Σ_{i<s} 2^−i, 2 Σ_{i<s} 3^−i) = max(2 − 2^{1−s}, 3 − 3^{1−s}) (row of x2):
// M(1) = 2, M(2) = 8/3. With ε = 1: α(ε + M) = 3/2 at s = 1, 11/12 at s = 2, so s = 2 (the weak
// rule: α M = 1 <= 1 at s = 1). F_2 = W ⊕ A W = [−3/2, 3/2] × [−8/3, 8/3], α = 1/4,
// Z = (4/3) F_2 = [−2, 2] × [−32/9, 32/9], δ = (1/4)(8/3)/(3/4) = 8/9.
BOOST_AUTO_TEST_CASE(stopping_rule_with_alpha_and_M_from_different_rows) {
  const QMatrix A = mat(2, 2, {q(1, 2), 0, 0, q(-1, 3)});
  const Polytope W = box({-1, -2}, {1, 2});
  MrpiResult r = mrpi_outer_approximation(A, W, q(1));
  BOOST_TEST(r.s == 2);
  BOOST_TEST(r.alpha == q(1, 4));
  BOOST_TEST(r.M == q(8, 3));
  BOOST_TEST(r.achieved_precision == q(8, 9));
  BOOST_TEST((r.F_s == box({q(-3, 2), q(-8, 3)}, {q(3, 2), q(8, 3)})));
  BOOST_TEST((r.Z == box({-2, q(-32, 9)}, {2, q(32, 9)})));
  auto [a1, M1] = mrpi_alpha_and_M(A, W, 1);
  BOOST_TEST(a1 == q(1, 2));
  BOOST_TEST(M1 == 2);
}

// An asymmetric W, so that M(s) comes from the sums of h_W(−(A_K^i)ᵀ e_j): x+ = x/2 + w,
// W = [−3, 1]. By hand α°(s) = max(h_W(2^−s)/1, h_W(−2^−s)/3) = 2^−s and
// M(s) = max(Σ_{i<s} 2^−i, 3 Σ_{i<s} 2^−i) = 3 (2 − 2^{1−s}): M = 3, 9/2, 21/4 at s = 1, 2, 3.
// With ε = 1: α(ε + M) = 2, 11/8, 25/32, so s = 3 (with M taken from the upper side only,
// α(ε + M) = (1/2)(1 + 1) = 1 would stop at s = 1). F_3 = (7/4) W = [−21/4, 7/4],
// Z = (8/7) F_3 = [−6, 2] = F∞ = 2 W, δ = (1/8)(21/4)/(7/8) = 3/4.
BOOST_AUTO_TEST_CASE(asymmetric_disturbance_takes_M_from_the_lower_side) {
  const QMatrix A = mat(1, 1, {q(1, 2)});
  const Polytope W = interval(-3, 1);
  MrpiResult r = mrpi_outer_approximation(A, W, q(1));
  BOOST_TEST(r.s == 3);
  BOOST_TEST(r.alpha == q(1, 8));
  BOOST_TEST(r.M == q(21, 4));
  BOOST_TEST(r.achieved_precision == q(3, 4));
  BOOST_TEST((r.F_s == interval(q(-21, 4), q(7, 4))));
  BOOST_TEST((r.Z == interval(-6, 2)));
  auto [a2, M2] = mrpi_alpha_and_M(A, W, 2);
  BOOST_TEST(a2 == q(1, 4));
  BOOST_TEST(M2 == q(9, 2));
}

// The predicate itself, on numbers where α°(s) <= ε / (ε + M(s)) and α M <= ε disagree.
BOOST_AUTO_TEST_CASE(stopping_rule_predicate) {
  BOOST_TEST(!mrpi_stopping_rule_holds(q(3, 5), 1, 1));      // 3/5 > 1/2, though α M = 3/5 <= 1
  BOOST_TEST(mrpi_stopping_rule_holds(q(1, 2), 1, 1));       // equality: 1/2 = 1/(1 + 1)
  BOOST_TEST(!mrpi_stopping_rule_holds(q(1, 2) + q(1, 1000000), 1, 1));
  BOOST_TEST(mrpi_stopping_rule_holds(0, q(7), q(1, 1000)));  // α = 0 always stops
  BOOST_TEST(!mrpi_stopping_rule_holds(1, 1, 1));             // α = 1 with M > 0 never does
  BOOST_TEST(mrpi_stopping_rule_holds(q(1, 8), q(7, 4), q(2, 5)));
  BOOST_TEST(!mrpi_stopping_rule_holds(q(1, 4), q(3, 2), q(2, 5)));  // α M = 3/8 <= 2/5 though
}

BOOST_AUTO_TEST_CASE(bad_inputs_are_rejected) {
  const QMatrix A = mat(2, 2, {q(1, 2), 0, 0, q(1, 2)});
  const Polytope W = box({-1, -1}, {1, 1});
  BOOST_CHECK_THROW(mrpi_outer_approximation(A, W, 0), std::invalid_argument);
  BOOST_CHECK_THROW(mrpi_outer_approximation(A, box({0, -1}, {1, 1}), q(1, 10)), std::invalid_argument);  // 0 on the boundary
  BOOST_CHECK_THROW(mrpi_outer_approximation(A, box({-1, 0}, {1, 0}), q(1, 10)), std::invalid_argument);  // flat W
  BOOST_CHECK_THROW(mrpi_outer_approximation(mat(2, 2, {1, 0, 0, q(1, 2)}), W, q(1, 10)), std::invalid_argument);  // not Schur
  BOOST_CHECK_THROW(mrpi_outer_approximation(mat(1, 1, {q(1, 2)}), W, q(1, 10)), std::invalid_argument);  // sizes
  MrpiOptions few;
  few.max_terms = 3;
  BOOST_CHECK_THROW(mrpi_outer_approximation(mat(2, 2, {q(99, 100), 0, 0, q(1, 2)}), W, q(1, 1000), few),
                    IterationLimitError);
}

BOOST_AUTO_TEST_SUITE_END()

// ---- tightening ------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(tightening_of_boxes_by_hand) {
  const Polytope X = box({-5, -2}, {5, 2});
  const Polytope Z = box({-1, q(-1, 2)}, {1, q(1, 2)});
  BOOST_TEST((tighten_state_constraints(X, Z) == box({-4, q(-3, 2)}, {4, q(3, 2)})));
  // K Z = [−2, 2] for K = [1, 2]  (|x1| + 2|x2| <= 1 + 1).
  BOOST_TEST((tighten_input_constraints(interval(-5, 5), mat(1, 2, {1, 2}), Z) == interval(-3, 3)));
  BOOST_TEST((tighten_input_constraints(interval(-5, 4), mat(1, 2, {-1, 2}), Z) == interval(-3, 2)));
  // Too large a tube leaves nothing.
  BOOST_TEST(tighten_state_constraints(X, box({-6, -1}, {6, 1})).is_empty());
  // The admissible set {x ∈ X : |x1 + 2 x2| <= 3}.
  const Polytope adm = admissible_set(X, mat(1, 2, {1, 2}), interval(-3, 3));
  BOOST_TEST(adm.contains(vec({3, 0})));
  BOOST_TEST(adm.contains(vec({-1, 2})));
  BOOST_TEST(!adm.contains(vec({0, 2})));
  BOOST_TEST(adm.support(vec({1, 2})) == 3);
}

// ---- maximal positively invariant sets (Gilbert–Tan) --------------------------------------------

BOOST_AUTO_TEST_SUITE(max_invariant)

// x+ = ρ R(90°) x = (−ρ x2, ρ x1) in C = [−1, 1] × [−c, c]: the second step rotates back, so
// by hand O∞ = {|x1| <= min(1, c/ρ), |x2| <= min(c, 1/ρ)} = [−5/8, 5/8] × [−1/2, 1/2] for
// ρ = 4/5, c = 1/2, determined after one step.
BOOST_AUTO_TEST_CASE(quarter_turn_by_hand) {
  const QMatrix A = mat(2, 2, {0, q(-4, 5), q(4, 5), 0});
  MaxInvariantResult r = max_invariant_set(A, box({-1, q(-1, 2)}, {1, q(1, 2)}));
  BOOST_TEST((r.set == box({q(-5, 8), q(-1, 2)}, {q(5, 8), q(1, 2)})));
  BOOST_TEST(r.iterations == 1);
  // max_iterations = 1 is enough (step 1 only confirms that nothing new comes); 0 is not.
  MaxInvariantOptions one;
  one.max_iterations = 1;
  BOOST_TEST((max_invariant_set(A, box({-1, q(-1, 2)}, {1, q(1, 2)}), one).set == r.set));
  MaxInvariantOptions none;
  none.max_iterations = 0;
  BOOST_CHECK_THROW(max_invariant_set(A, box({-1, q(-1, 2)}, {1, q(1, 2)}), none), IterationLimitError);
}

// A generic rotation-scaled system: invariant, inside C, and maximal — every point just
// outside O∞ leaves C within t* steps (O∞ = {x : A^k x ∈ C, k = 0..t*}).
BOOST_AUTO_TEST_CASE(rotation_scaled_invariance_and_maximality) {
  const QMatrix A = q(19, 20) * mat(2, 2, {q(3, 5), q(-4, 5), q(4, 5), q(3, 5)});
  const Polytope C = box({-1, q(-1, 2)}, {2, q(3, 4)});
  MaxInvariantResult r = max_invariant_set(A, C);
  const Polytope& O = r.set;
  BOOST_REQUIRE(!O.is_empty());
  BOOST_TEST(C.contains(O));
  BOOST_TEST(O.contains(O.linear_map(A)));  // A O ⊆ O
  BOOST_TEST(O.contains(QVector(QVector::Zero(2))));
  BOOST_TEST(r.iterations >= 1);  // C itself is not invariant here
  BOOST_TEST(!C.contains(C.linear_map(A)));
  // Vertices of O stay in C for many steps.
  const QMatrix& V = O.vertices();
  for (Eigen::Index k = 0; k < V.rows(); ++k) {
    QVector x = V.row(k).transpose();
    for (int t = 0; t < 60; ++t) {
      BOOST_TEST(C.contains(x));
      x = A * x;
    }
  }
  // Maximality: points pushed 1/1000 outside each vertex (radially) leave C within t* steps.
  const Rational push = q(1001, 1000);
  for (Eigen::Index k = 0; k < V.rows(); ++k) {
    QVector x = push * V.row(k).transpose();
    BOOST_TEST(!O.contains(x));
    bool left = false;
    for (int t = 0; t <= r.iterations && !left; ++t) {
      if (!C.contains(x)) left = true;
      x = A * x;
    }
    BOOST_TEST(left, "vertex " << k << " pushed outward never leaves C");
  }
}

// Nilpotent A = [[0, 1], [0, 0]]: A x = (x2, 0), A² = 0, so in C = [−1, 1] × [−2, 2] by hand
// O∞ = {x ∈ C : |x2| <= 1} = [−1, 1]².
BOOST_AUTO_TEST_CASE(nilpotent_by_hand) {
  MaxInvariantResult r = max_invariant_set(mat(2, 2, {0, 1, 0, 0}), box({-1, -2}, {1, 2}));
  BOOST_TEST((r.set == box({-1, -1}, {1, 1})));
}

// 3-D: a diagonal contraction inside a box is invariant at once (t* = 0).
BOOST_AUTO_TEST_CASE(box_invariant_under_diagonal_contraction) {
  const Polytope C = box({-1, -2, -3}, {1, 2, 3});
  MaxInvariantResult r = max_invariant_set(mat(3, 3, {q(1, 2), 0, 0, 0, q(-2, 3), 0, 0, 0, q(9, 10)}), C);
  BOOST_TEST((r.set == C));
  BOOST_TEST(r.iterations == 0);
  MaxInvariantOptions none;
  none.max_iterations = 0;  // C is invariant at once: no step is needed
  BOOST_TEST((max_invariant_set(mat(3, 3, {q(1, 2), 0, 0, 0, q(-2, 3), 0, 0, 0, q(9, 10)}), C, none).set == C));
}

// A shear x+ = (x1 + x2, x2) is not stable: its maximal invariant set in a box is the segment
// x2 = 0, reached only in the limit, so the iteration never terminates.
BOOST_AUTO_TEST_CASE(iteration_cap_is_a_clear_error) {
  MaxInvariantOptions opt;
  opt.max_iterations = 15;
  BOOST_CHECK_THROW(max_invariant_set(mat(2, 2, {1, 1, 0, 1}), box({-1, -1}, {1, 1}), opt), IterationLimitError);
  // An unreachable constraint set (0 ∉ C) with a contraction: empty, not an error.
  MaxInvariantResult r = max_invariant_set(mat(2, 2, {q(1, 2), 0, 0, q(1, 2)}), box({1, 1}, {2, 2}));
  BOOST_TEST(r.set.is_empty());
}

BOOST_AUTO_TEST_SUITE_END()

// ---- Pre(S) --------------------------------------------------------------------------------------

BOOST_AUTO_TEST_SUITE(pre)

// A = diag(2, 1/2), B = [1; 1], S = [−1, 1]², U = [−1, 1]. Eliminating u by hand from
// |2 x1 + u| <= 1, |x2/2 + u| <= 1, |u| <= 1 gives
//   |x1| <= 1, |x2| <= 4, |2 x1 − x2/2| <= 2.
BOOST_AUTO_TEST_CASE(diagonal_dynamics_by_hand) {
  const QMatrix A = mat(2, 2, {2, 0, 0, q(1, 2)});
  const QMatrix B = mat(2, 1, {1, 1});
  const Polytope S = box({-1, -1}, {1, 1});
  const Polytope U = interval(-1, 1);
  const Polytope hand = Polytope::from_halfspaces(
      mat(6, 2, {1, 0, -1, 0, 0, 1, 0, -1, 2, q(-1, 2), -2, q(1, 2)}), vec({1, 1, 4, 4, 2, 2}));
  BOOST_TEST((pre_set(S, A, B, U) == hand));
  BOOST_TEST((pre_set_by_vertices(S, A, B, U) == hand));
  BOOST_TEST((pre_set_by_inverse(S, A, B, U) == hand));
  // Without input authority (B = 0) Pre(S) = A⁻¹ S = [−1/2, 1/2] × [−2, 2].
  const QMatrix B0 = QMatrix::Zero(2, 1);
  BOOST_TEST((pre_set(S, A, B0, U) == box({q(-1, 2), -2}, {q(1, 2), 2})));
}

// A = [[0, 1], [0, 0]] (nilpotent), B = [1; 0]: A x + B u = (x2 + u, 0). With S = [−1, 1]²
// and U = [−1/2, 1/2], Pre(S) = {x : |x2| <= 3/2}, unbounded in x1; intersected with
// [−3, 3]² it is [−3, 3] × [−3/2, 3/2].
BOOST_AUTO_TEST_CASE(nilpotent_dynamics_by_hand) {
  const QMatrix A = mat(2, 2, {0, 1, 0, 0});
  const QMatrix B = mat(2, 1, {1, 0});
  const Polytope S = box({-1, -1}, {1, 1});
  const Polytope U = interval(q(-1, 2), q(1, 2));
  const Polytope X = box({-3, -3}, {3, 3});
  const Polytope hand = box({-3, q(-3, 2)}, {3, q(3, 2)});
  BOOST_TEST((pre_set(S, A, B, U, X) == hand));
  BOOST_TEST((pre_set_by_vertices(S, A, B, U, X) == hand));
  // The unbounded H-representation: exactly the two rows ±x2 <= 3/2.
  HalfspaceSet h = pre_set_halfspaces(S, A, B, U);
  BOOST_REQUIRE(h.A.rows() == 2);
  for (Eigen::Index i = 0; i < 2; ++i) {
    BOOST_TEST(h.A(i, 0) == 0);
    BOOST_TEST(abs_q(h.A(i, 1)) == 1);
    BOOST_TEST(h.b(i) == q(3, 2));
  }
  BOOST_CHECK_THROW(pre_set(S, A, B, U), std::invalid_argument);
  BOOST_CHECK_THROW(pre_set_by_inverse(S, A, B, U), std::invalid_argument);
  // B = [0; 1]: A x + B u = (x2, u); u must lie in U ∩ [−1, 1] (non-empty), so Pre = {|x2| <= 1}.
  BOOST_TEST((pre_set(S, A, mat(2, 1, {0, 1}), U, X) == box({-3, -1}, {3, 1})));
  // ... and with S's second side out of reach of U, Pre is empty.
  const Polytope S_far = box({-1, 1}, {1, 2});
  BOOST_TEST(pre_set(S_far, A, mat(2, 1, {0, 1}), U, X).is_empty());
  HalfspaceSet he = pre_set_halfspaces(S_far, A, mat(2, 1, {0, 1}), U);
  BOOST_TEST((he.A.rows() == 1 && he.A.row(0).isZero() && he.b(0) < 0));
}

// Elimination == vertex enumeration of the lifted polytope == A⁻¹(S ⊕ (−B U)) on random
// instances (fixed seeds), in 2-D and 3-D, with one and two inputs.
BOOST_AUTO_TEST_CASE(three_methods_agree_on_random_instances) {
  std::mt19937 rng(20240);
  std::uniform_int_distribution<int> d(-12, 12);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = trial < 28 ? 2 : 3;
    const int m = (trial % 4 == 3) ? 2 : 1;
    QMatrix A(n, n), B(n, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = q(d(rng), 8);
      for (int j = 0; j < m; ++j) B(i, j) = q(d(rng), 6);
    }
    if (Eigen::FullPivLU<QMatrix>(A).rank() < n) continue;
    const Polytope S = n == 2 ? random_polygon(rng, 7, 3, vec({q(1, 4), q(-1, 3)})) : random_polytope(rng, 3, 9, 3);
    QVector lo(m), hi(m);
    for (int j = 0; j < m; ++j) {
      lo(j) = q(-1 - (d(rng) + 12) % 5, 2);
      hi(j) = q(1 + (d(rng) + 12) % 4, 3);
    }
    const Polytope U = Polytope::box(lo, hi);
    const Polytope p1 = pre_set(S, A, B, U);
    const Polytope p2 = pre_set_by_vertices(S, A, B, U);
    const Polytope p3 = pre_set_by_inverse(S, A, B, U);
    BOOST_TEST_CONTEXT("trial " << trial << " (n = " << n << ", m = " << m << ")") {
      BOOST_TEST((p1 == p2));
      BOOST_TEST((p1 == p3));
      BOOST_TEST(!p1.is_empty());
      // With a bounding set, the intersection commutes.
      const Polytope X = Polytope::box(QVector::Constant(n, Rational(-1)), QVector::Constant(n, Rational(2)));
      BOOST_TEST((pre_set(S, A, B, U, X) == p1.intersect(X)));
      BOOST_TEST((pre_set_by_vertices(S, A, B, U, X) == p1.intersect(X)));
    }
    ++checked;
  }
  BOOST_TEST(checked >= 30);
}

// Singular, non-nilpotent A (rank 1) with a bounding set: elimination == vertex method.
BOOST_AUTO_TEST_CASE(singular_dynamics_with_bounding_set) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 10; ++trial) {
    std::uniform_int_distribution<int> d(-9, 9);
    QVector u1(2), v1(2);
    u1 << q(d(rng), 4), q(d(rng), 4);
    v1 << q(d(rng), 5), q(1 + (d(rng) + 9) % 3, 5);
    const QMatrix A = u1 * v1.transpose();  // rank <= 1
    const QMatrix B = mat(2, 1, {q(d(rng), 3), q(1, 2)});
    const Polytope S = random_polygon(rng, 6, 2, vec({0, 0}));
    const Polytope X = box({-4, -3}, {3, 4});
    const Polytope U = interval(q(-3, 2), q(1, 1));
    BOOST_TEST((pre_set(S, A, B, U, X) == pre_set_by_vertices(S, A, B, U, X)), "trial " << trial);
  }
}

// Scalar x+ = 2x + u, |u| <= 1: Pre([−c, c]) = [−(c+1)/2, (c+1)/2]. From K̄_0 = [−1/2, 1/2]
// inside X̄ = [−10, 10] the recursion (M24) gives K̄_j = [−c_j, c_j], c_j = 1 − 2^{−(j+1)}.
BOOST_AUTO_TEST_CASE(controllable_sets_of_a_scalar_system) {
  std::vector<Polytope> K = robust_controllable_sets(interval(q(-1, 2), q(1, 2)), mat(1, 1, {2}), mat(1, 1, {1}),
                                                     interval(-1, 1), interval(-10, 10), 6);
  BOOST_REQUIRE(K.size() == 7u);
  Rational c = q(1, 2);
  for (int j = 0; j <= 6; ++j) {
    BOOST_TEST((K[static_cast<std::size_t>(j)] == interval(-c, c)), "j = " << j);
    c = (c + 1) / 2;
  }
  // With a tight X̄ the sequence saturates at X̄.
  std::vector<Polytope> K2 = robust_controllable_sets(interval(q(-1, 2), q(1, 2)), mat(1, 1, {2}), mat(1, 1, {1}),
                                                      interval(-1, 1), interval(q(-3, 5), q(7, 10)), 3);
  BOOST_TEST((K2[1] == interval(q(-3, 5), q(7, 10))));
  BOOST_CHECK_THROW(robust_controllable_sets(interval(-1, 1), mat(1, 1, {2}), mat(1, 1, {1}), interval(-1, 1),
                                             interval(-2, 2), -1),
                    std::invalid_argument);
}

// From kPreVertexMethodFacets facets of K̄_{j−1} in n >= 3 the recursion switches to the vertex
// method: on a 3-D zonotope with 11 generic generators (2·C(11, 2) = 110 facets) it must give
// exactly the sets of the elimination chain.
BOOST_AUTO_TEST_CASE(controllable_sets_switch_methods_without_changing_the_sets) {
  std::mt19937 rng(424242);
  std::uniform_int_distribution<int> d(-9, 9);
  QMatrix G(3, 11);
  for (int j = 0; j < 11; ++j)
    for (int i = 0; i < 3; ++i) G(i, j) = q(d(rng) == 0 ? 1 : d(rng), 40);
  const Polytope S = Zonotope(QVector::Zero(3), G).to_polytope();
  BOOST_REQUIRE(S.num_facets() >= kPreVertexMethodFacets);
  const QMatrix A = mat(3, 3, {q(9, 10), q(1, 10), 0, 0, q(9, 10), q(1, 10), 0, 0, q(4, 5)});
  const QMatrix B = mat(3, 1, {0, q(1, 20), q(1, 10)});
  const Polytope U = interval(-1, 1);
  const Polytope X = Polytope::box(QVector::Constant(3, Rational(-3)), QVector::Constant(3, Rational(3)));
  const std::vector<Polytope> K = robust_controllable_sets(S, A, B, U, X, 2);
  BOOST_REQUIRE(K.size() == 3u);
  Polytope chain = S;
  for (int j = 1; j <= 2; ++j) {
    chain = pre_set(chain, A, B, U, X);
    BOOST_TEST((K[static_cast<std::size_t>(j)] == chain), "j = " << j);
  }
}

BOOST_AUTO_TEST_SUITE_END()
