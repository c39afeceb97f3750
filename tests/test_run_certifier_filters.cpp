// The run certificates' floating-point shortcuts against exact arithmetic (sim/run_certificates.h):
//  - e_u(k) = u_a(k) − k_g v(k) ∈ E_u decided in double (a radius for the roundings of k_g, the
//    product and the difference) must give the exact verdict at every probe, including values a
//    few ulps from either end, and must decide the clear cases itself;
//  - the interval ends prepared once per spec (RunFilters) are used only for the interval they
//    were taken from: filters of another spec do not change a verdict;
//  - a summary run keeps the where-text of failing certificates only, a full one of all (and
//    RunCertifier::take(false) / take(true) likewise); a summary run (which skips the predicted
//    trajectory) applies the same inputs as a full one;
//  - the edges of the double range (a subnormal k_g, an end beyond the doubles, NaN inputs).
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/sim/run_certificates.h"

using namespace tubecert;

namespace {

// RMPC-ℓ1 with the plant input in its tube: the spec carries E_u and k_g.
struct PendulumEu {
  design::Design d;
  design::ModelSets sets;
  std::unique_ptr<control::ControllerSuite> suite;
  PendulumEu() : d(design::make_design(io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/tests/data/pendulum_eu.yaml"))) {
    sets = design::compute_tube_sets(d);
    suite = std::make_unique<control::ControllerSuite>(d, sets);
  }
};

const PendulumEu& pendulum() {
  static const PendulumEu p;
  return p;
}

// The E-certificate of one step with u_a, v at state x (next state x, no plan), from a fresh
// certifier on `spec` with `filters`; `texts` as RunCertifier::take's.
sim::RunCertificate e_certificate(const sim::ClosedLoopSpec& spec, const sim::RunFilters& filters, double u_a,
                                  double v, const Eigen::VectorXd& x, bool texts = true) {
  sim::RunCertifier c(spec, filters, true);
  sim::StepInput in;
  in.k = 0;
  in.x = &x;
  in.u = u_a;
  in.v = v;
  in.x_next = &x;
  in.u_a = &u_a;
  c.step(in);
  for (sim::RunCertificate& r : c.take(texts))
    if (r.name == sim::kCertEinE) return r;
  BOOST_FAIL("no e_u certificate");
  return {};
}

bool exact_in_E(const sim::ClosedLoopSpec& spec, double u_a, double v) {
  const Rational e = from_double(u_a) - spec.input_error->k_g * from_double(v);
  return e >= spec.input_error->E.lo && e <= spec.input_error->E.hi;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(run_certifier_filters)

BOOST_AUTO_TEST_CASE(e_u_in_E_u_by_the_filter_is_the_exact_verdict) {
  const PendulumEu& P = pendulum();
  sim::ClosedLoopSpec spec = P.suite->spec(control::ControllerKind::RmpcL1);
  BOOST_REQUIRE(spec.input_error.has_value());
  spec.exact_margins = false;
  const std::shared_ptr<const sim::RunFilters> filters = sim::prepare_filters(spec);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(spec.plant.n());
  const double kg = to_double(spec.input_error->k_g);
  const double lo = to_double(spec.input_error->E.lo), hi = to_double(spec.input_error->E.hi);
  BOOST_REQUIRE(lo < hi);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> vd(-2, 2);
  int decided_by_filter = 0, decided_exactly = 0, inside = 0, outside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double v = trial % 5 == 0 ? 0.0 : vd(rng);
    std::vector<double> targets = {lo, hi, 0.5 * (lo + hi), lo - 1, hi + 1, lo + 1e-3 * (hi - lo), hi - 1e-3 * (hi - lo)};
    for (double end : {lo, hi})
      for (int ulps = 1; ulps <= 3; ++ulps) {
        double a = end, b = end;
        for (int i = 0; i < ulps; ++i) a = std::nextafter(a, -INFINITY), b = std::nextafter(b, INFINITY);
        targets.push_back(a), targets.push_back(b);
      }
    for (const double e : targets) {
      const double u_a = e + kg * v;  // rounded: the exact e_u is whatever these doubles give
      const bool expected = exact_in_E(spec, u_a, v);
      const sim::RunCertificate c = e_certificate(spec, *filters, u_a, v, x);
      BOOST_TEST_INFO("v = " << v << ", u_a = " << u_a);
      BOOST_TEST(c.holds == expected);
      BOOST_TEST(c.evaluations == 1);
      BOOST_TEST((c.margin >= 0) == expected);
      // A value well clear of both ends needs no rationals.
      if (std::min(std::abs(e - lo), std::abs(e - hi)) > 1e-6 * (hi - lo)) BOOST_TEST(!c.margin_exact);
      (c.margin_exact ? decided_exactly : decided_by_filter) += 1;
      (expected ? inside : outside) += 1;
    }
  }
  BOOST_TEST(inside > 0);
  BOOST_TEST(outside > 0);
  BOOST_TEST(decided_by_filter >= 1000);  // the five clear targets of each trial
  BOOST_TEST(decided_exactly > 0);         // a value an ulp from an end goes exact

  // Exact margins asked for: never the filter, the same verdicts.
  spec.exact_margins = true;
  const double u_a = 0.5 * (lo + hi) + kg * 0.25;
  const sim::RunCertificate c = e_certificate(spec, *filters, u_a, 0.25, x);
  BOOST_TEST(c.margin_exact);
  BOOST_TEST(c.holds == exact_in_E(spec, u_a, 0.25));
}

BOOST_AUTO_TEST_CASE(prepared_ends_of_another_interval_are_not_used) {
  const PendulumEu& P = pendulum();
  sim::ClosedLoopSpec spec = P.suite->spec(control::ControllerKind::RmpcL1);
  spec.exact_margins = false;
  // Filters prepared for a spec whose U, V and E_u are a tenth as wide.
  sim::ClosedLoopSpec narrow = spec;
  for (Interval* I : {&narrow.U, &narrow.V, &narrow.input_error->E}) I->lo /= 10, I->hi /= 10;
  const std::shared_ptr<const sim::RunFilters> wrong = sim::prepare_filters(narrow);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(spec.plant.n());
  const double hi = to_double(spec.input_error->E.hi);
  const double u_a = 0.9 * hi;  // in E_u, outside the narrow one
  BOOST_REQUIRE(exact_in_E(spec, u_a, 0));
  BOOST_REQUIRE(!exact_in_E(narrow, u_a, 0));
  BOOST_TEST(e_certificate(spec, *wrong, u_a, 0, x).holds);
  // u and v the same way: a step with u = v = 0.9 · U.hi is in U and V, not in the narrow ones.
  sim::RunCertifier c(spec, *wrong, true);
  const double u = 0.9 * std::min(to_double(spec.U.hi), to_double(spec.V.hi));
  sim::StepInput in;
  in.x = &x;
  in.u = u;
  in.v = u;
  in.x_next = &x;
  const double ua = to_double(spec.input_error->k_g) * u;  // e_u ≈ 0
  in.u_a = &ua;
  const sim::StepVerdicts sv = c.step(in);
  BOOST_TEST(sv.u.holds);
  BOOST_TEST(sv.v.holds);
}

// Cases at the edges of the double range, each against the exact verdict: a k_g below the normal
// range (its rounding is absolute there, and |v| multiplies it), filters of a spec with another
// k_g, an end of E_u beyond the doubles, and a non-finite u_a (no exception: outside E_u).
BOOST_AUTO_TEST_CASE(edge_cases_of_the_double_range_keep_the_exact_verdict) {
  const PendulumEu& P = pendulum();
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(P.suite->spec(control::ControllerKind::RmpcL1).plant.n());
  {  // k_g = 2^-1080 rounds to 0; v = 2^1000: e_u = −2^-80, outside [−2^-100, 1]
    sim::ClosedLoopSpec spec = P.suite->spec(control::ControllerKind::RmpcL1);
    spec.exact_margins = false;
    Rational kg(1);
    mpq_div_2exp(kg.get_mpq_t(), kg.get_mpq_t(), 1080);
    spec.input_error->k_g = kg;
    Rational lo(-1);
    mpq_div_2exp(lo.get_mpq_t(), lo.get_mpq_t(), 100);
    spec.input_error->E = Interval{lo, Rational(1)};
    const double v = std::ldexp(1.0, 1000);
    BOOST_REQUIRE(!exact_in_E(spec, 0.0, v));
    BOOST_TEST(!e_certificate(spec, *sim::prepare_filters(spec), 0.0, v, x).holds);
  }
  {  // filters prepared with k_g, used for a spec with 2 k_g and the same E_u
    sim::ClosedLoopSpec spec = P.suite->spec(control::ControllerKind::RmpcL1);
    spec.exact_margins = false;
    const std::shared_ptr<const sim::RunFilters> other = sim::prepare_filters(spec);
    spec.input_error->k_g *= 2;
    const double v = 0.5, u_a = to_double(spec.input_error->k_g) * v;  // e_u ≈ 0
    BOOST_REQUIRE(exact_in_E(spec, u_a, v));
    BOOST_TEST(e_certificate(spec, *other, u_a, v, x).holds);
  }
  {  // E_u = [−2^1100, 1]: its lower end is no double
    sim::ClosedLoopSpec spec = P.suite->spec(control::ControllerKind::RmpcL1);
    spec.exact_margins = false;
    Rational lo(-1);
    mpq_mul_2exp(lo.get_mpq_t(), lo.get_mpq_t(), 1100);
    spec.input_error->E = Interval{lo, Rational(1)};
    std::shared_ptr<const sim::RunFilters> f;
    BOOST_REQUIRE_NO_THROW(f = sim::prepare_filters(spec));
    BOOST_TEST(e_certificate(spec, *f, 0.5, 0, x).holds);
    BOOST_TEST(!e_certificate(spec, *f, 1.5, 0, x).holds);
  }
  {  // a non-finite u_a
    sim::ClosedLoopSpec spec = P.suite->spec(control::ControllerKind::RmpcL1);
    for (const bool ex : {false, true}) {
      spec.exact_margins = ex;
      const std::shared_ptr<const sim::RunFilters> f = sim::prepare_filters(spec);
      sim::RunCertificate c;
      BOOST_REQUIRE_NO_THROW(c = e_certificate(spec, *f, NAN, 0, x));
      BOOST_TEST(!c.holds);
      BOOST_REQUIRE_NO_THROW(c = e_certificate(spec, *f, INFINITY, 0, x));
      BOOST_TEST(!c.holds);
    }
  }
}

BOOST_AUTO_TEST_CASE(summary_runs_keep_the_texts_of_failures_and_the_inputs_of_full_runs) {
  const PendulumEu& P = pendulum();
  const sim::ClosedLoopSpec& full = P.suite->spec(control::ControllerKind::RmpcL1);
  BOOST_REQUIRE(full.record == sim::RecordLevel::Full);
  const std::shared_ptr<const sim::RunFilters> filters = sim::prepare_filters(full);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(full.plant.n());
  const double hi = to_double(full.input_error->E.hi);
  for (const double u_a : {0.5 * hi, 2 * hi + 1}) {  // e_u in E_u, then outside
    const sim::RunCertificate f = e_certificate(full, *filters, u_a, 0, x);
    const sim::RunCertificate s = e_certificate(full, *filters, u_a, 0, x, false);
    BOOST_TEST(f.holds == s.holds);
    BOOST_TEST(!f.where.empty());
    BOOST_TEST(s.where.empty() == s.holds);
    if (!s.holds) BOOST_TEST(s.where == f.where);
  }

  // Whole runs of the four MPC controllers from a few states: summary ones skip the predicted
  // trajectory; the inputs, states and verdicts must be the full runs', bit for bit.
  control::ControllerOptions so;
  so.record = sim::RecordLevel::Summary;
  const control::ControllerSuite summary_suite(P.d, P.sets, so);
  const Polytope& K_H = P.sets.rmpc_l1.sets.K_H;
  const QMatrix& V = K_H.vertices();
  int compared = 0;
  for (Eigen::Index i = 0; i < V.rows(); i += std::max<Eigen::Index>(1, V.rows() / 6)) {
    const Eigen::VectorXd x0 = to_double(QVector(V.row(i).transpose() * Rational(9, 10)));
    for (control::ControllerKind k : {control::ControllerKind::Mpc, control::ControllerKind::Rmpc,
                                      control::ControllerKind::MpcL1, control::ControllerKind::RmpcL1}) {
      const sim::ClosedLoopRun a = P.suite->run(k, x0), b = summary_suite.run(k, x0);
      BOOST_TEST_INFO(control::name(k) << " from " << x0.transpose());
      BOOST_TEST(a.u == b.u);
      BOOST_TEST(a.v == b.v);
      BOOST_REQUIRE(a.x.size() == b.x.size());
      for (std::size_t j = 0; j < a.x.size(); ++j) BOOST_TEST(a.x[j] == b.x[j]);
      BOOST_TEST(a.feasible == b.feasible);
      BOOST_TEST(a.all_certificates_hold() == b.all_certificates_hold());
      BOOST_TEST(b.steps.empty());
      for (std::size_t j = 0; j < a.certificates.size(); ++j) {  // texts: all in full runs, failures' in summaries
        if (a.certificates[j].evaluations == 0) continue;
        BOOST_TEST(!a.certificates[j].where.empty());
        BOOST_TEST(b.certificates[j].where.empty() == b.certificates[j].holds);
      }
      compared += a.u.empty() ? 0 : 1;
    }
  }
  BOOST_TEST(compared >= 12);
}

BOOST_AUTO_TEST_SUITE_END()
