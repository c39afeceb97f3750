// Certificates (docs/method.md §6): true on the computed sets, false on deliberately perturbed ones,
// and margins equal to values worked out by hand.
#include <boost/test/unit_test.hpp>

#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/pre.h"
#include "tubecert/invariance/set_bundle.h"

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

// The reference plant (docs/reference-example.md) with a fixed stabilising rational gain (A_K has
// eigenvalues near 0.32 and −0.27) and W the box of (M21a) for the reference data.
SetModel small_model() {
  SetModel m;
  m.A = mat(2, 2, {1, q(1, 2), q(-1, 2), q(-1, 5)});
  m.B = mat(2, 1, {q(1, 2), q(1, 2)});
  m.K = mat(1, 2, {q(-9, 10), q(-3, 5)});
  m.W = box({q(-11, 40), q(-11, 40)}, {q(11, 40), q(11, 40)});
  m.X = box({-5, -2}, {5, 2});
  m.U = interval(-5, 5);
  m.H = 4;
  m.epsilon = q(1, 1000);
  return m;
}

const Certificate& find(const std::vector<Certificate>& c, const std::string& name) {
  for (const Certificate& x : c)
    if (x.name == name) return x;
  throw std::runtime_error("no certificate named " + name);
}

const SetBundle& bundle() {
  static const SetBundle b = compute_set_bundle(small_model());
  return b;
}

}  // namespace

BOOST_AUTO_TEST_CASE(margins_of_simple_containments_by_hand) {
  // [−1, 1]² in [−2, 3] × [−2, 2]: every facet is 1 away.
  Certificate c = certify_subset("box", box({-1, -1}, {1, 1}), box({-2, -2}, {3, 2}), "outer");
  BOOST_TEST(c.holds);
  BOOST_TEST(c.margin == 1);
  // [−1, 5/2] sticks out of [−2, 2] by 1/2.
  Certificate d = certify_subset("interval", interval(-1, q(5, 2)), interval(-2, 2), "outer");
  BOOST_TEST(!d.holds);
  BOOST_TEST(d.margin == q(-1, 2));
  BOOST_TEST(!d.where.empty());
  // Empty inner set: vacuous.
  Certificate e = certify_subset("empty", Polytope::empty(2), box({0, 0}, {1, 1}), "outer");
  BOOST_TEST(e.holds);
  // A sum of images without forming it: [−1,1] ⊕ 2·[−1,1] ⊆ [−3, 3] with margin 0, ⊆ [−4, 4] with 1.
  std::vector<MappedPolytope> terms{{QMatrix(), interval(-1, 1)}, {mat(1, 1, {2}), interval(-1, 1)}};
  BOOST_TEST(certify_sum_subset("sum", terms, interval(-3, 3), "o").margin == 0);
  BOOST_TEST(certify_sum_subset("sum", terms, interval(-4, 4), "o").margin == 1);
  BOOST_TEST(!certify_sum_subset("sum", terms, interval(-3, q(29, 10)), "o").holds);
  // P ⊆ Q1 ⊕ Q2 by the vertex LPs: [−2, 2] = [−1, 1] ⊕ [−1, 1] (margin 0), [−3, 3] is not.
  BOOST_TEST(certify_subset_of_sum("s", interval(-2, 2), interval(-1, 1), interval(-1, 1)).margin == 0);
  // For v = 1 the LP max t s.t. |q| + t <= 1, |1 − q| + t <= 1 splits v = 1/2 + 1/2: t* = 1/2.
  BOOST_TEST(certify_subset_of_sum("s", interval(-1, 1), interval(-1, 1), interval(-1, 1)).margin == q(1, 2));
  BOOST_TEST(!certify_subset_of_sum("s", interval(-3, 3), interval(-1, 1), interval(-1, 1)).holds);
}

BOOST_AUTO_TEST_CASE(point_certificates_take_doubles_exactly) {
  const Polytope P = box({-1, -1}, {1, 1});
  Eigen::VectorXd x(2);
  x << 0.5, 0.25;
  Certificate c = certify_point("x in P", x, P, "P");
  BOOST_TEST(c.holds);
  BOOST_TEST(c.margin == q(1, 2));
  x << 1.5, 0.0;
  Certificate d = certify_point("x in P", x, P, "P");
  BOOST_TEST(!d.holds);
  BOOST_TEST(d.margin == q(-1, 2));
  // 0.1 is not 1/10: the double 0.1 is slightly above it, so it is outside [0, 1/10].
  Eigen::VectorXd y(1);
  y << 0.1;
  Certificate e = certify_point("0.1 in [0, 1/10]", y, interval(0, q(1, 10)), "I");
  BOOST_TEST(!e.holds);
  BOOST_TEST(e.margin == q(1, 10) - from_double(0.1));
  Eigen::Index row = -1;
  BOOST_TEST(point_margin(P, vec({q(1, 3), q(-9, 10)}), &row) == q(1, 10));
  BOOST_TEST(row >= 0);
}

// x+ = 2x + u, |u| <= 1, S = [−1/2, 1/2]: Pre(S) = [−3/4, 3/4] (the input −1 brings 3/4 to 1/2).
BOOST_AUTO_TEST_CASE(pre_recursion_certificates_by_hand) {
  const QMatrix A = mat(1, 1, {2}), B = mat(1, 1, {1});
  const Polytope S = interval(q(-1, 2), q(1, 2)), U = interval(-1, 1), X = interval(-10, 10);
  const Polytope exact = interval(q(-3, 4), q(3, 4));
  Certificate sub = certify_subset_of_pre("K ⊆ Pre", exact, S, A, B, U, X);
  Certificate sup = certify_pre_subset_of("Pre ⊆ K", S, A, B, U, X, exact);
  BOOST_TEST(sub.holds);
  BOOST_TEST(sup.holds);
  BOOST_TEST(sub.margin == 0);
  BOOST_TEST(sup.margin == 0);
  // A claimed set too large fails the first, too small fails the second; margins by hand:
  // x = 1: best u = −1 gives |2 − 1| = 1 vs 1/2, and the LP max t s.t. |2 + u| + t <= 1/2,
  // |u| + t <= 1 has t* = −1/4 at u = −5/4 … limited by |u| <= 1 − t: t* = −1/4.
  Certificate big = certify_subset_of_pre("K ⊆ Pre", interval(-1, 1), S, A, B, U, X);
  BOOST_TEST(!big.holds);
  BOOST_TEST(big.margin == q(-1, 4));
  Certificate small = certify_pre_subset_of("Pre ⊆ K", S, A, B, U, X, interval(q(-1, 2), q(1, 2)));
  BOOST_TEST(!small.holds);
  BOOST_TEST(small.margin == q(-1, 4));
}

BOOST_AUTO_TEST_CASE(all_certificates_hold_on_the_computed_sets) {
  const SetBundle& b = bundle();
  BOOST_REQUIRE(!b.certificates.empty());
  for (const Certificate& c : b.certificates) BOOST_TEST(c.holds, c.name << ": margin " << c.margin.get_str() << " at " << c.where);
  BOOST_TEST(b.all_certificates_hold());
  BOOST_TEST(b.K_bar.size() == 5u);
  // Sanity of the construction: the sets are nested as the theory says.
  BOOST_TEST(b.X_bar.contains(b.Xf_bar));
  for (std::size_t j = 1; j < b.K_bar.size(); ++j) BOOST_TEST(b.K_bar[j].contains(b.K_bar[j - 1]));
  BOOST_TEST(b.K_H.contains(b.K_bar.back()));  // 0 ∈ Z
  BOOST_TEST(b.Xf_nominal.contains(b.Xf_bar));
  // Recomputing the certificates from scratch gives the same verdicts and margins.
  std::vector<Certificate> again = certify_set_bundle(small_model(), b);
  BOOST_REQUIRE(again.size() == b.certificates.size());
  for (std::size_t i = 0; i < again.size(); ++i) BOOST_TEST(again[i].margin == b.certificates[i].margin);
}

BOOST_AUTO_TEST_CASE(shrunk_Z_is_caught) {
  SetBundle b = bundle();
  b.Z = b.Z.scale(q(99, 100));
  std::vector<Certificate> c = certify_set_bundle(small_model(), b);
  BOOST_TEST(!find(c, "A_K Z ⊕ W ⊆ Z").holds);
  BOOST_TEST(find(c, "A_K Z ⊕ W ⊆ Z").margin < 0);
  BOOST_TEST(!all_hold(c));
}

BOOST_AUTO_TEST_CASE(enlarged_Z_breaks_the_tightening_certificates) {
  SetBundle b = bundle();
  b.Z = b.Z.scale(q(11, 10));  // still RPI, but X̄ ⊕ Z ⊄ X
  std::vector<Certificate> c = certify_set_bundle(small_model(), b);
  BOOST_TEST(find(c, "A_K Z ⊕ W ⊆ Z").holds);
  BOOST_TEST(!find(c, "X̄ ⊕ Z ⊆ X").holds);
  BOOST_TEST(!find(c, "V̄ ⊕ K Z ⊆ V").holds);
}

// Dropping a facet of X̄f enlarges it (the remaining rows are closed off by X̄, so the set
// stays bounded and inside X̄; facets that X̄f shares with X̄ change nothing and are skipped).
// Since X̄f is the MAXIMAL admissible invariant set, the enlarged set must fail invariance
// or the input constraint.
BOOST_AUTO_TEST_CASE(dropping_a_facet_of_Xf_bar_is_caught) {
  const SetBundle& b0 = bundle();
  const SetModel m = small_model();
  const QMatrix& A = b0.Xf_bar.A();
  const QVector& g = b0.Xf_bar.b();
  BOOST_REQUIRE(A.rows() >= 3);
  int tried = 0;
  for (Eigen::Index drop = 0; drop < A.rows(); ++drop) {
    QMatrix A2(A.rows() - 1 + b0.X_bar.A().rows(), A.cols());
    QVector g2(A2.rows());
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      if (i != drop) {
        A2.row(k) = A.row(i);
        g2(k) = g(i);
        ++k;
      }
    A2.bottomRows(b0.X_bar.A().rows()) = b0.X_bar.A();
    g2.tail(b0.X_bar.A().rows()) = b0.X_bar.b();
    const Polytope bigger = Polytope::from_halfspaces(A2, g2);
    BOOST_REQUIRE(bigger.contains(b0.Xf_bar));
    if (bigger == b0.Xf_bar) continue;
    ++tried;
    SetBundle b = b0;
    b.Xf_bar = bigger;
    std::vector<Certificate> c = certify_set_bundle(m, b);
    BOOST_TEST(find(c, "X̄f ⊆ X̄").holds);
    const bool caught = !find(c, "A_K X̄f ⊆ X̄f").holds || !find(c, "K X̄f ⊆ V̄").holds;
    BOOST_TEST(caught, "dropping facet " << drop << " of X̄f went unnoticed");
    BOOST_TEST(!all_hold(c));
  }
  BOOST_TEST(tried >= 2);
}

BOOST_AUTO_TEST_CASE(perturbed_controllable_sets_are_caught) {
  const SetBundle& b0 = bundle();
  for (std::size_t j = 1; j < b0.K_bar.size(); ++j) {
    const std::string up = "K̄_" + std::to_string(j) + " ⊆ Pre(K̄_" + std::to_string(j - 1) + ") ∩ X̄";
    const std::string down = "Pre(K̄_" + std::to_string(j - 1) + ") ∩ X̄ ⊆ K̄_" + std::to_string(j);
    SetBundle grown = b0;
    grown.K_bar[j] = b0.K_bar[j].scale(q(101, 100));
    std::vector<Certificate> c1 = certify_set_bundle(small_model(), grown);
    BOOST_TEST(!find(c1, up).holds, "grown K̄_" << j);
    SetBundle shrunk = b0;
    shrunk.K_bar[j] = b0.K_bar[j].scale(q(99, 100));
    std::vector<Certificate> c2 = certify_set_bundle(small_model(), shrunk);
    BOOST_TEST(!find(c2, down).holds, "shrunk K̄_" << j);
  }
  // K_H replaced by K̄_H alone (Z forgotten) is caught.
  SetBundle noZ = b0;
  noZ.K_H = b0.K_bar.back();
  BOOST_TEST(!find(certify_set_bundle(small_model(), noZ), "K̄_4 ⊕ Z ⊆ K_H").holds);
  SetBundle fat = b0;
  fat.K_H = b0.K_H.scale(q(101, 100));
  BOOST_TEST(!find(certify_set_bundle(small_model(), fat), "K_H ⊆ K̄_4 ⊕ Z").holds);
}

BOOST_AUTO_TEST_CASE(perturbed_nominal_terminal_set_is_caught) {
  SetBundle b = bundle();
  b.Xf_nominal = b.Xf_nominal.scale(q(101, 100));
  std::vector<Certificate> c = certify_set_bundle(small_model(), b);
  const bool caught = !find(c, "A_K Xf ⊆ Xf").holds || !find(c, "Xf ⊆ X").holds || !find(c, "K Xf ⊆ V").holds;
  BOOST_TEST(caught);
}

BOOST_AUTO_TEST_CASE(a_tube_that_does_not_fit_is_an_invariance_error) {
  SetModel m = small_model();
  m.W = box({-2, -2}, {2, 2});  // the tube is wider than X in x2
  BOOST_CHECK_THROW(compute_set_bundle(m), InvarianceError);
}
