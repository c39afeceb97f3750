// The design stage (design/design.h): the models it derives, checked against independent
// derivations (hand values for the reference example, separate calls of the lower stages).
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <fstream>
#include <sstream>

#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/invariance/mrpi.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/lti/riccati.h"

using namespace tubecert;

namespace {

const std::string kReference = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The reference problem with `extra` inserted under `disturbance:` (after r_max).
Problem reference_with(const std::string& extra) {
  std::string text = read_file(kReference);
  const auto pos = text.find("  r_max: 5");
  BOOST_REQUIRE(pos != std::string::npos);
  text.insert(text.find('\n', pos) + 1, extra);
  return io::parse_problem(text, "reference_variant.yaml");
}

QVector vec2(const Rational& a, const Rational& b) {
  QVector v(2);
  v << a, b;
  return v;
}

}  // namespace

BOOST_AUTO_TEST_CASE(reference_models_match_independent_derivations) {
  const Problem p = io::load_problem(kReference);
  const design::Design d = design::make_design(p);
  BOOST_REQUIRE(d.has_tube_models);
  // k_g = 1 / (cᵀ (I − A)⁻¹ b): (I − A)⁻¹ b = [3.4, −1], so k_g = 5/17 (by hand).
  BOOST_TEST((d.k_g == Rational(5, 17)));
  BOOST_TEST((d.b_l1 == vec2(Rational(5, 34), Rational(5, 34))));
  BOOST_TEST((d.rmpc.B == QMatrix(p.b)));
  BOOST_TEST((d.rmpc_l1.B == QMatrix(d.b_l1)));
  // K and P_f are dlqr's for each pair; K rounded to 27 significant bits (a double), taken exactly.
  Eigen::MatrixXd R(1, 1);
  R(0, 0) = 0.055;
  for (const design::TubeModel* m : {&d.rmpc, &d.rmpc_l1}) {
    const lti::LqrResult lqr = lti::dlqr(to_double(p.A_m()), to_double(m->B), to_double(p.Q), R);
    BOOST_TEST(m->gain_significant_bits == 27);
    for (Eigen::Index j = 0; j < lqr.K.size(); ++j) {
      const double k = m->K_double(0, j), k0 = lqr.K(0, j);
      BOOST_TEST(std::abs(k - k0) <= std::ldexp(std::abs(k0), -27));  // within half an ulp of 27 bits (and a margin)
      int e = 0;
      std::frexp(k, &e);
      const double mant = std::ldexp(k, 27 - e);  // an integer when k has at most 27 significant bits
      BOOST_TEST(mant == std::trunc(mant));
    }
    BOOST_TEST((m->K_double - lqr.K).norm() > 0.0);  // the rounding moved something
    BOOST_TEST((m->P_f - lqr.P).norm() == 0.0);
    BOOST_TEST((m->K == from_double(Eigen::MatrixXd(m->K_double))));
    BOOST_TEST(m->closed_loop_radius < 1.0);
    BOOST_TEST((m->V == Polytope::box(QVector::Constant(1, Rational(-5)), QVector::Constant(1, Rational(5)))));
    BOOST_TEST(m->H == 9);
  }
  // W (M21a) by hand: q = θᵀx + ξ ranges over ±(0.05·5 + 0.05·2 + 0.2) = ±0.55, w = b q.
  BOOST_TEST((d.rmpc.W == Polytope::box(vec2(Rational(-11, 40), Rational(-11, 40)), vec2(Rational(11, 40), Rational(11, 40)))));
  BOOST_TEST(d.rmpc.W_key == "disturbance.W");
  // W_ℓ1 is the box of the (M21b) experiment run on the same loop.
  BOOST_REQUIRE(d.W_l1_experiment.has_value());
  const eval::ExperimentResult ex = eval::run_experiment(eval::DisturbanceSetup::from_problem(p));
  BOOST_TEST(d.W_l1_experiment->inf == ex.inf);
  const Rational w = from_double(ex.inf);
  BOOST_TEST((d.rmpc_l1.W == Polytope::box(vec2(-w, -w), vec2(w, w))));
  BOOST_TEST(d.rmpc_l1.W_key == "disturbance.W_l1");
  // set_model carries the same data into the set stage.
  const SetModel sm = d.rmpc_l1.set_model();
  BOOST_TEST((sm.B == d.rmpc_l1.B));
  BOOST_TEST((sm.K == d.rmpc_l1.K));
  BOOST_TEST((sm.U == d.rmpc_l1.V));
  BOOST_TEST((sm.epsilon == p.mrpi_epsilon));
}

BOOST_AUTO_TEST_CASE(given_disturbance_sets_are_used_and_no_experiment_runs) {
  const Problem p = reference_with(
      "  W: {lo: [-0.3, -0.2], hi: [0.3, 0.25]}\n  W_l1: {lo: [-0.01, -0.02], hi: [0.01, 0.02]}\n  E_u: {lo: -0.1, hi: 0.2}\n");
  const design::Design d = design::make_design(p);
  BOOST_TEST(!d.W_l1_experiment.has_value());
  BOOST_TEST((*d.rmpc_l1.E_u == design::to_polytope(Interval{Rational(-1, 10), Rational(1, 5)})));
  // W_l1 given, E_u not: the experiment runs for E_u alone and leaves the given W_l1 alone.
  const design::Design d2 = design::make_design(
      reference_with("  W_l1: {lo: [-0.01, -0.02], hi: [0.01, 0.02]}\n"));
  BOOST_REQUIRE(d2.W_l1_experiment.has_value());
  const Rational e = from_double(d2.W_l1_experiment->e_u.max_abs());
  BOOST_TEST((*d2.rmpc_l1.E_u == design::to_polytope(Interval{Rational(-e), e})));
  BOOST_TEST((d2.rmpc_l1.W == d.rmpc_l1.W));
  BOOST_TEST((d.rmpc.W == Polytope::box(vec2(Rational(-3, 10), Rational(-1, 5)), vec2(Rational(3, 10), Rational(1, 4)))));
  BOOST_TEST((d.rmpc_l1.W ==
              Polytope::box(vec2(Rational(-1, 100), Rational(-1, 50)), vec2(Rational(1, 100), Rational(1, 50)))));
  BOOST_TEST(d.rmpc.W_source.find("given") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_disturbance_set_with_the_origin_on_its_boundary_is_bad_input) {
  const Problem p = reference_with("  W_l1: {lo: [0, -0.02], hi: [0.01, 0.02]}\n");
  try {
    design::make_design(p);
    BOOST_FAIL("expected InputError");
  } catch (const InputError& e) {
    BOOST_TEST(e.key() == "disturbance.W_l1");
    BOOST_TEST(e.file() == "reference_variant.yaml");
  }
}

BOOST_AUTO_TEST_CASE(a_flat_computed_W_is_widened_to_the_smallest_outer_box_that_serves) {
  // stabilised_km: b = [0, 1], so w_1 = 0 exactly and the (M21a) box is flat. The design
  // widens it to [−η, η] in that component, η = 1e-6 × the largest halfwidth, and nothing else.
  const Problem p = io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/stabilised_km.yaml");
  const eval::WBox wb = eval::compute_W(p);
  const Polytope flat = Polytope::box(wb.lo, wb.hi);
  BOOST_REQUIRE(!mrpi_disturbance_defect(flat).empty());  // as computed it cannot serve (M20)
  const design::Design d = design::make_design(p);
  const Rational eta = Rational(1, 1000000) * wb.inf;
  BOOST_TEST((d.rmpc.W_margin == eta));
  QVector lo = wb.lo, hi = wb.hi;
  lo(0) = -eta;
  hi(0) = eta;
  BOOST_TEST((d.rmpc.W == Polytope::box(lo, hi)));
  BOOST_TEST(d.rmpc.W.contains(flat));  // an outer box: the tube's claim stays sound
  BOOST_TEST(mrpi_disturbance_defect(d.rmpc.W).empty());
  BOOST_TEST(d.rmpc.W_source.find("widened") != std::string::npos);
  // A box that already serves is left alone.
  const design::Design ref = design::make_design(io::load_problem(kReference));
  BOOST_TEST((ref.rmpc.W_margin == 0));
  BOOST_TEST(ref.rmpc.W_source.find("widened") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(loop_only_design_has_no_tube_models) {
  const Problem p = io::load_problem(kReference);
  const design::Design d = design::make_design(p, design::DesignOptions::loop_only());
  BOOST_TEST(!d.has_tube_models);
  BOOST_TEST(!d.W_l1_experiment.has_value());
  BOOST_TEST(d.loop.design.k_g == 5.0 / 17.0);
  BOOST_CHECK_THROW(design::compute_tube_sets(d), std::invalid_argument);
}
