// The tube sets with Z in generator form (issue 11): the zonotope support in integers against
// the Polytope engine, (M20) in generator form against the explicit construction, the
// premise-based certificate of A_K Z ⊕ W ⊆ Z on the true set and on planted faults (checked
// also facet by facet), the inward rounding of X̄ and Ū, and a 3-state SetBundle computed
// both ways (implicit Z and K_H vs their H-forms).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <iomanip>
#include <random>

#include "tubecert/budget.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/invariance/certificates.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/invariance/tightening.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

namespace {

QMatrix mat3(std::initializer_list<std::initializer_list<int>> rows, int den) {
  QMatrix M(3, 3);
  int i = 0;
  for (const auto& r : rows) {
    int j = 0;
    for (int v : r) M(i, j++) = Rational(v, den);
    ++i;
  }
  for (Eigen::Index a = 0; a < 9; ++a) M.data()[a].canonicalize();
  return M;
}

QVector vec(std::initializer_list<Rational> v) {
  QVector x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const Rational& q : v) {
    x(i) = q;
    x(i++).canonicalize();
  }
  return x;
}

// A 3-state model whose mRPI sum has few terms (ε large), so the explicit H-form is cheap.
SetModel small_model() {
  SetModel m;
  m.A = mat3({{5, 1, 0}, {0, 6, 1}, {0, 0, 4}}, 10);
  m.B = QMatrix::Zero(3, 1);
  m.B(2, 0) = 1;
  m.K = QMatrix::Zero(1, 3);
  m.K(0, 0) = Rational(-1, 10);
  m.K(0, 1) = Rational(-1, 5);
  m.K(0, 2) = Rational(-3, 10);
  m.W = Polytope::box(vec({Rational(-1, 10), Rational(-1, 20), Rational(-3, 20)}),
                      vec({Rational(1, 10), Rational(1, 10), Rational(1, 10)}));  // asymmetric
  m.X = Polytope::box(QVector::Constant(3, Rational(-3)), QVector::Constant(3, Rational(3)));
  m.U = Polytope::box(QVector::Constant(1, Rational(-2)), QVector::Constant(1, Rational(2)));
  m.H = 3;
  m.epsilon = Rational(1, 20);
  return m;
}

}  // namespace

BOOST_AUTO_TEST_CASE(integer_support_and_support_point_match_the_polytope_engine) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> v(-7, 7), d(1, 9);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + trial % 2, m = 1 + trial % 5;
    QVector c(n);
    QMatrix G(n, m);
    for (int i = 0; i < n; ++i) c(i) = Rational(v(rng), d(rng));
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i) G(i, j) = Rational(v(rng), d(rng));
    if (trial % 4 == 0) G.col(0).setZero();  // a degenerate generator
    for (Eigen::Index i = 0; i < c.size(); ++i) c(i).canonicalize();
    for (Eigen::Index i = 0; i < G.size(); ++i) G.data()[i].canonicalize();
    const Zonotope z(c, G);
    const Polytope P = z.to_polytope();
    BOOST_TEST_CONTEXT("trial " << trial) {
      for (int t = 0; t < 8; ++t) {
        QVector a(n);
        for (int i = 0; i < n; ++i) a(i) = Rational(v(rng), d(rng));  // rational directions
        for (Eigen::Index i = 0; i < a.size(); ++i) a(i).canonicalize();
        BOOST_TEST(z.support(a) == P.support(a));
        const QVector p = z.support_point(a);
        BOOST_TEST(P.contains(p));
        BOOST_TEST(Rational(a.dot(p)) == P.support(a));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(from_box_polytope_recognises_boxes_only) {
  const QVector lo = vec({-1, Rational(-1, 3), 0}), hi = vec({2, Rational(1, 3), 0});
  const auto z = Zonotope::from_box_polytope(Polytope::box(lo, hi));
  BOOST_REQUIRE(z.has_value());
  BOOST_TEST(z->same_representation(Zonotope::box(lo, hi)));
  // A square turned by 45 degrees is a zonotope but not an axis-aligned box.
  QMatrix V(4, 2);
  V << 1, 0, 0, 1, -1, 0, 0, -1;
  BOOST_TEST(!Zonotope::from_box_polytope(Polytope::from_vertices(V)).has_value());
  BOOST_TEST(!Zonotope::from_box_polytope(Polytope::empty(2)).has_value());
}

BOOST_AUTO_TEST_CASE(mrpi_generator_form_is_the_explicit_set) {
  const SetModel m = small_model();
  const QMatrix A_K = m.A + m.B * m.K;
  const MrpiResult r = mrpi_outer_approximation(A_K, m.W, m.epsilon);  // explicit_form by default
  BOOST_REQUIRE(r.has_explicit);
  BOOST_REQUIRE(r.Z_zonotope.has_value());
  BOOST_TEST(r.s >= 2);
  BOOST_TEST(r.Z_zonotope->num_generators() == 3 * r.s);
  BOOST_TEST((r.Z_zonotope->to_polytope() == r.Z));
  MrpiOptions implicit;
  implicit.explicit_form = false;
  const MrpiResult q = mrpi_outer_approximation(A_K, m.W, m.epsilon, implicit);
  BOOST_TEST(!q.has_explicit);
  BOOST_TEST(q.s == r.s);
  BOOST_TEST(q.alpha == r.alpha);
  BOOST_TEST(q.Z_zonotope->same_representation(*r.Z_zonotope));
}

BOOST_AUTO_TEST_CASE(premise_certificate_holds_and_catches_planted_faults) {
  const SetModel m = small_model();
  const QMatrix A_K = m.A + m.B * m.K;
  const MrpiResult r = mrpi_outer_approximation(A_K, m.W, m.epsilon);
  const Zonotope& Z = *r.Z_zonotope;
  // The true set: the premise holds, and so does the facet-by-facet check on its H-form.
  const Certificate ok = certify_mrpi_premise("A_K Z ⊕ W ⊆ Z", A_K, m.W, r.s, r.alpha, Z);
  BOOST_TEST(ok.holds);
  BOOST_TEST(ok.margin >= 0);
  BOOST_TEST(certify_sum_subset("facets", {{A_K, r.Z}, {QMatrix(), m.W}}, r.Z, "Z").holds);

  // α taken too small (0): the set is F_s itself, which is the construction for α = 0, so (ii)
  // passes and (iii) A_K^s W ⊆ 0·W must fail; F_s is not RPI facet by facet either.
  const Zonotope F_s = mrpi_zonotope(A_K, *Zonotope::from_box_polytope(m.W), r.s, Rational(0));
  const Certificate small = certify_mrpi_premise("alpha 0", A_K, m.W, r.s, Rational(0), F_s);
  BOOST_TEST(!small.holds);
  BOOST_TEST(small.margin < 0);
  const Polytope F_poly = F_s.to_polytope();
  BOOST_TEST(!certify_sum_subset("facets", {{A_K, F_poly}, {QMatrix(), m.W}}, F_poly, "F_s").holds);

  // A generator dropped (the last one, of the smallest term A_K^{s−1} W).
  const QMatrix G = Z.generators();
  const Zonotope dropped(Z.centre(), QMatrix(G.leftCols(G.cols() - 1)));
  const Certificate d = certify_mrpi_premise("dropped", A_K, m.W, r.s, r.alpha, dropped);
  BOOST_TEST(!d.holds);
  const Polytope D = dropped.to_polytope();
  BOOST_TEST(!certify_sum_subset("facets", {{A_K, D}, {QMatrix(), m.W}}, D, "Z").holds);

  // α out of range, and a different s, fail rather than pass.
  BOOST_TEST(!certify_mrpi_premise("alpha 1", A_K, m.W, r.s, Rational(1), Z).holds);
  BOOST_TEST(!certify_mrpi_premise("s - 1", A_K, m.W, r.s - 1, r.alpha, Z).holds);
}

BOOST_AUTO_TEST_CASE(inward_rounding_is_inside_and_close) {
  const Polytope P = Polytope::from_halfspaces(
      (QMatrix(4, 2) << 1, 0, -1, 0, 0, 1, Rational(-1, 2), -1).finished(),
      vec({Rational(1, 3), Rational(2, 7), Rational(5, 11), Rational(1, 13)}));
  for (int bits : {1, 8, 40}) {
    const Polytope R = round_offsets_inward(P, bits);
    BOOST_TEST_CONTEXT("bits " << bits) {
      BOOST_TEST(P.contains(R));
      const Rational step = Rational(1, mpz_class(1) << bits);
      for (Eigen::Index i = 0; i < R.b().size(); ++i) {
        const QVector a = R.A().row(i).transpose();
        BOOST_TEST(P.support(a) - R.b()(i) < step);  // within one step per facet
        BOOST_TEST(R.b()(i).get_den() <= (mpz_class(1) << bits));
      }
    }
  }
  BOOST_CHECK_THROW(round_offsets_inward(P, 0), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(implicit_and_explicit_set_bundles_agree_in_3d) {
  const SetModel m = small_model();
  SetBundleOptions imp, exp;
  imp.explicit_sets = ExplicitSets::Auto;  // n = 3: generator form
  imp.tightening_round_bits = 0;           // exact, so the two must coincide
  exp.explicit_sets = ExplicitSets::Always;
  exp.tightening_round_bits = 0;
  const SetBundle a = compute_set_bundle(m, imp), b = compute_set_bundle(m, exp);
  BOOST_TEST(!a.explicit_sets);
  BOOST_TEST(b.explicit_sets);
  BOOST_TEST(a.all_certificates_hold());
  BOOST_TEST(b.all_certificates_hold());
  BOOST_TEST(a.certificates.size() + 2 == b.certificates.size());  // K_H's two are by representation
  BOOST_TEST((a.X_bar == b.X_bar));
  BOOST_TEST((a.U_bar == b.U_bar));
  BOOST_REQUIRE(a.K_bar.size() == b.K_bar.size());
  for (std::size_t j = 0; j < a.K_bar.size(); ++j) BOOST_TEST((a.K_bar[j] == b.K_bar[j]));
  // K_H membership by the LP against the explicit K_H: its vertices, points pushed out past
  // them, and points on a lattice.
  const QMatrix& V = b.K_H.vertices();
  const QVector centre = b.K_H.interior_point();
  for (Eigen::Index r = 0; r < V.rows(); r += 3) {
    const QVector x = V.row(r).transpose();
    BOOST_TEST(a.K_H_contains(x));
    const QVector out = QVector(centre + Rational(101, 100) * (x - centre));
    BOOST_TEST(!a.K_H_contains(out));
  }
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; j += 2) {
      const QVector x = vec({Rational(i, 2), Rational(j, 2), Rational(i - j, 3)});
      BOOST_TEST(a.K_H_contains(x) == b.K_H.contains(x));
    }

  // Rounded (budget 0: always; this model's offsets fit the default budget of 128 bits, so by
  // default they stay exact) the sets are inner approximations, still certified.
  SetBundleOptions rounding;
  rounding.tightening_bit_budget = 0;
  const SetBundle c = compute_set_bundle(m, rounding);
  BOOST_TEST(c.tightening_round_bits == 40);
  BOOST_TEST(c.all_certificates_hold());
  BOOST_TEST(b.X_bar.contains(c.X_bar));
  BOOST_TEST(b.K_bar.back().contains(c.K_bar.back()));
}

BOOST_AUTO_TEST_CASE(reference_sets_with_the_rounded_gain_match_the_full_double_gain) {
  // DesignOptions::gain_significant_bits = 27 (the default) against 0 (the LQR double as is):
  // the same certificates and facet counts, and K_H areas within 1e-6 relative (K moves by at
  // most 2^-27 ≈ 7.5e-9 relative per entry; docs/sets.md records the measured change).
  const Problem p = io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml");
  design::DesignOptions full;
  full.gain_significant_bits = 0;
  const design::Design d27 = design::make_design(p), d53 = design::make_design(p, full);
  BOOST_TEST(d27.rmpc.gain_significant_bits == 27);
  BOOST_TEST(d53.rmpc.gain_significant_bits == 0);
  const double k27 = d27.rmpc.K_double(0, 0), k53 = d53.rmpc.K_double(0, 0);
  BOOST_TEST(k27 != k53);  // the rounding did something
  BOOST_TEST(std::abs(k27 - k53) <= std::ldexp(std::abs(k53), -27));
  const auto s27 = design::compute_tube_sets(d27), s53 = design::compute_tube_sets(d53);
  for (const design::ModelId m : design::kModelIds) {
    const SetBundle &a = s27[m].sets, &b = s53[m].sets;
    BOOST_TEST(a.all_certificates_hold());
    BOOST_TEST(b.all_certificates_hold());
    BOOST_REQUIRE(a.certificates.size() == b.certificates.size());
    for (std::size_t i = 0; i < a.certificates.size(); ++i) BOOST_TEST(a.certificates[i].name == b.certificates[i].name);
    BOOST_TEST(a.mrpi.s == b.mrpi.s);
    BOOST_TEST(a.Z.num_facets() == b.Z.num_facets());
    BOOST_TEST(a.Xf_bar.num_facets() == b.Xf_bar.num_facets());
    BOOST_REQUIRE(a.K_bar.size() == b.K_bar.size());
    for (std::size_t j = 0; j < a.K_bar.size(); ++j) BOOST_TEST(a.K_bar[j].num_facets() == b.K_bar[j].num_facets());
    BOOST_TEST(a.K_H.num_facets() == b.K_H.num_facets());
    const double va = to_double(a.K_H.volume()), vb = to_double(b.K_H.volume());
    BOOST_TEST_MESSAGE("model " << design::model_key(m) << ": K_H area " << std::setprecision(17) << va << " (27 bits) vs " << vb
                                << " (53 bits), relative change " << std::abs(va - vb) / vb);
    BOOST_TEST(std::abs(va - vb) <= 1e-6 * vb);
  }
}

BOOST_AUTO_TEST_CASE(the_two_models_on_two_threads_give_the_sets_of_one_thread) {
  // compute_tube_sets_each with threads = 2 computes rmpc_l1 on a second thread: the sets, the
  // certificates and the failures must be those of the one-thread computation, and an error must
  // be rmpc's first, as when the models run one after the other.
  for (const char* name : {"reference", "three_state"}) {
    const design::Design d =
        design::make_design(io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + name + ".yaml"));
    SetBundleOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const design::PerModel<design::TubeSetsOutcome> a = design::compute_tube_sets_each(d, one);
    const design::PerModel<design::TubeSetsOutcome> b = design::compute_tube_sets_each(d, two);
    for (const design::ModelId id : design::kModelIds) {
      BOOST_TEST_CONTEXT(name << " / " << design::model_key(id)) {
        BOOST_REQUIRE(a[id].sets.has_value() == b[id].sets.has_value());
        BOOST_TEST(a[id].failure == b[id].failure);
        if (!a[id].sets) continue;
        const SetBundle& x = a[id].sets->sets;
        const SetBundle& y = b[id].sets->sets;
        BOOST_TEST((x.X_bar == y.X_bar));
        BOOST_TEST((x.U_bar == y.U_bar));
        BOOST_REQUIRE(x.K_bar.size() == y.K_bar.size());
        for (std::size_t j = 0; j < x.K_bar.size(); ++j) BOOST_TEST((x.K_bar[j] == y.K_bar[j]));
        BOOST_TEST(x.explicit_sets == y.explicit_sets);
        if (x.explicit_sets) BOOST_TEST((x.K_H == y.K_H));
        BOOST_TEST(x.mrpi.s == y.mrpi.s);
        BOOST_REQUIRE(x.certificates.size() == y.certificates.size());
        BOOST_TEST(!x.certificates.empty());
        for (std::size_t c = 0; c < x.certificates.size(); ++c) {
          BOOST_TEST(x.certificates[c].name == y.certificates[c].name);
          BOOST_TEST(x.certificates[c].holds == y.certificates[c].holds);
          BOOST_TEST((x.certificates[c].margin == y.certificates[c].margin));
          BOOST_TEST(x.certificates[c].where == y.certificates[c].where);
        }
      }
    }
  }
  // A size budget that both models exceed: the error is rmpc's with either count of threads.
  const design::Design d = design::make_design(io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml"));
  for (int threads : {1, 2}) {
    Budget budget;
    budget.sizes.max_facets = 4;
    const BudgetScope scope(budget);
    SetBundleOptions o;
    o.threads = threads;
    std::string message;
    try {
      (void)design::compute_tube_sets_each(d, o);
    } catch (const LimitError& e) {
      message = e.what();
    }
    BOOST_TEST(message.find("model rmpc,") != std::string::npos, threads << " thread(s): " << message);
  }
}
