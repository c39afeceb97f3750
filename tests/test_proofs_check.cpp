// proofs_check: every inequality of the ℓ1 analysis evaluated on real runs.
//  - clean runs: on the reference example and on examples/unstable_km.yaml (unstable A,
//    k_m ≠ 0, strictly proper C) no check whose premise holds is violated;
//  - wrong quantities: each check, fed a deliberately wrong quantity (γ0 ten times too small,
//    a P that does not solve the Lyapunov equation, an estimator update with the wrong sign,
//    …), reports a violation;
//  - the engine: scenario set, reproducibility, the reference system against closed forms,
//    agreement with sim::simulate_l1_loop, the policy hook, the CLI and its JSON.
#include <boost/test/unit_test.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

// The test targets have src/ and tests/ on their include path, not the repository root.
#include "../proofs_check/engine.h"
#include "../proofs_check/report.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/adaptive/filter.h"
#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/lti/riccati.h"
#include "tubecert/sim/l1_loop.h"
#include "tubecert/sim/plant.h"

using namespace tubecert;
using namespace tubecert::proofs;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

Problem load(const std::string& name) { return io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + name); }

ProofsCheckOptions small_options() {
  ProofsCheckOptions o;
  o.scenarios.steps = 40;
  o.scenarios.random_parameters = 2;
  o.scenarios.random_initial_states = 2;
  o.scenarios.random_references = 2;
  o.bounds.lyapunov_scales.clear();
  return o;
}

const CheckResult& check(const ProofsCheckReport& r, CheckId id) { return r.checks[static_cast<int>(id)]; }

struct Fixture {
  Problem p;
  TheoremBounds bounds;
  AnalysisQuantities q;
  ProofsCheckOptions opt;
  std::vector<Scenario> scenarios;
  ProofsCheckReport baseline;
  explicit Fixture(const std::string& file) : p(load(file)) {
    opt = small_options();
    bounds = compute_bounds(p, opt.bounds);
    q = analysis_quantities(p, bounds);
    scenarios = make_scenarios(p, opt.scenarios);
    baseline = run_proofs_check(p, q, scenarios, opt);
  }
  ProofsCheckReport with(const AnalysisQuantities& wrong) const { return run_proofs_check(p, wrong, scenarios, opt); }
  // All records, for tests that tamper with observed data.
  std::vector<RunRecord> records() const {
    std::vector<RunRecord> out;
    for (const Scenario& s : scenarios) out.push_back(simulate_scenario(p, s, opt.scenarios.steps));
    return out;
  }
  std::vector<CheckResult> check_records(const std::vector<RunRecord>& recs) const {
    return check_records(recs, q, opt.checks);
  }
  // One loop over the records with quantities `qs` and options `co`.
  static std::vector<CheckResult> check_records(const std::vector<RunRecord>& recs, const AnalysisQuantities& qs,
                                                const CheckOptions& co) {
    std::vector<CheckResult> res = make_check_results(qs, co);
    for (std::size_t i = 0; i < recs.size(); ++i) check_run(recs[i], qs, co, static_cast<int>(i), res);
    return res;
  }
  // The quantities with γ0 a tenth of the smallest one these runs are consistent with
  // (tightness · γ0): (M14) is violated.
  AnalysisQuantities gamma0_ten_times_too_small() const {
    const CheckResult& base = baseline.checks[static_cast<int>(CheckId::kPredictorErrorBound)];
    BOOST_REQUIRE(base.tightness && *base.tightness > 0);
    AnalysisQuantities wrong = q;
    wrong.gamma0 = *base.tightness * *q.gamma0 / 10.0;
    return wrong;
  }
};

const Fixture& reference() {
  static const Fixture f("reference.yaml");
  return f;
}

void require_clean(const ProofsCheckReport& r) {
  BOOST_TEST(r.nonfinite_runs == 0);
  BOOST_TEST(r.scenarios_run == r.scenarios_total);
  for (const CheckResult& c : r.checks) {
    BOOST_TEST_INFO("check " << c.name);
    BOOST_TEST(c.evaluable);
    BOOST_TEST(c.evaluations > 0);  // a check that never ran proves nothing
    if (c.premise_holds) BOOST_TEST(c.violations == 0);
  }
  BOOST_TEST(r.violations_premise_holds == 0);
}

int run_cli(const std::string& args, std::string& out) {
  const std::string cmd = std::string(TUBECERT_CLI) + " " + args + " 2>/dev/null";
  FILE* f = popen(cmd.c_str(), "r");
  BOOST_REQUIRE(f != nullptr);
  char buf[4096];
  out.clear();
  std::size_t got;
  while ((got = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, got);
  const int status = pclose(f);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

// ---- quantities ------------------------------------------------------------------------

BOOST_AUTO_TEST_SUITE(proofs_check_quantities)

BOOST_AUTO_TEST_CASE(formulas_agree_with_the_bounds_module_at_gamma0_star) {
  const Fixture& f = reference();
  const TheoremBounds& B = f.bounds;
  const AnalysisQuantities& q = f.q;
  BOOST_REQUIRE(B.gamma0_star.value && q.gamma0);
  BOOST_TEST(*q.gamma0 == *B.gamma0_star.value);
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); };
  BOOST_TEST(close(*q.xhat_bound, *B.xhat_bound.value));
  BOOST_TEST(close(*q.gamma1, *B.gamma1.value));
  BOOST_TEST(close(*q.gamma2, *B.gamma2.value));
  BOOST_TEST(close(*q.modeling_error_bound, *B.modeling_error.total.value));
  // τ of (M11) is μ(1+α)(σ²+1)bᵀPb with μ = 2/(λ_min(P)(1+α)): (1+α) cancels.
  BOOST_TEST(close(q.tau, q.mu * (1.0 + *q.alpha) * (q.sigma2 + 1.0) * q.bPb));
  // The reference-system bound is (M15) with γ0 = 0.
  BOOST_TEST(close(*q.x_ref_bound, (q.norm_kgHC * q.r_inf + q.norm_G * q.L_xi + q.x_in) / (1 - q.lambda_theta)));
  BOOST_TEST(q.premises.lambda_condition);
  BOOST_TEST(q.premises.assumption2);
  BOOST_TEST(q.premises.gamma0_admissible);
  BOOST_TEST(!q.premises.c_strictly_proper);  // the first-order filter (M7) is biproper
}

BOOST_AUTO_TEST_CASE(gamma0_below_gamma0_star_is_flagged_not_admissible) {
  AnalysisQuantities q = reference().q;
  set_gamma0(q, *q.gamma0_star * 0.5);
  BOOST_TEST(!q.premises.gamma0_admissible);
  set_gamma0(q, *q.gamma0_star * 2.0);
  BOOST_TEST(q.premises.gamma0_admissible);
  // α grows with γ0 (Lemma 2): 4 n c1² γ0² + 4 n c2².
  const double g = *q.gamma0_star * 2.0, n = q.n;
  BOOST_TEST(std::abs(*q.alpha - (4 * n * *q.c1 * *q.c1 * g * g + 4 * n * *q.c2 * *q.c2)) <= 1e-9 * *q.alpha);
  BOOST_CHECK_THROW(set_gamma0(q, -1.0), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

// ---- clean runs (the CTest entry of issue 5) --------------------------------------------

BOOST_AUTO_TEST_SUITE(proofs_check_clean_runs)

BOOST_AUTO_TEST_CASE(reference_example_has_no_violation_of_checks_whose_premise_holds) {
  const ProofsCheckReport& r = reference().baseline;
  require_clean(r);
  // Only γ2 rests on a failing premise here (biproper C, non-causal H1).
  for (const CheckResult& c : r.checks)
    BOOST_CHECK_MESSAGE(c.premise_holds == (c.name != "reference_input_error"), c.name);
}

BOOST_AUTO_TEST_CASE(unstable_plant_stabilised_by_k_m_has_no_violation_of_checks_whose_premise_holds) {
  const Fixture f("unstable_km.yaml");
  // The premise of the example itself: A unstable, k_m ≠ 0, A_m Schur, C strictly proper.
  Eigen::EigenSolver<MatrixXd> ea(to_double(f.p.A)), em(to_double(f.p.A_m()));
  BOOST_TEST(ea.eigenvalues().cwiseAbs().maxCoeff() > 1.0);
  BOOST_TEST(em.eigenvalues().cwiseAbs().maxCoeff() < 1.0);
  BOOST_TEST(to_double(f.p.k_m).norm() > 0.0);
  BOOST_TEST(f.q.premises.c_strictly_proper);
  require_clean(f.baseline);
  for (const CheckResult& c : f.baseline.checks) BOOST_CHECK_MESSAGE(c.premise_holds, c.name);  // every premise holds
}

BOOST_AUTO_TEST_CASE(the_default_run_of_the_reference_example_is_clean) {
  const Problem p = load("reference.yaml");
  ProofsCheckOptions o;
  o.bounds.lyapunov_scales.clear();
  const ProofsCheckReport r = run_proofs_check(p, o);
  require_clean(r);
}

BOOST_AUTO_TEST_CASE(when_assumption_a2_fails_the_chain_is_evaluated_at_the_observed_gamma0) {
  // unstable_km with Θ = ±0.05², Ξ = ±0.1: λθ < 1 but 4 n a c1² ≈ 10 ≥ 1, so no γ0* exists.
  Problem p = load("unstable_km.yaml");
  p.theta_lo = QVector::Constant(2, Rational(-1, 20));
  p.theta_hi = QVector::Constant(2, Rational(1, 20));
  p.Xi = Interval{Rational(-1, 10), Rational(1, 10)};
  const ProofsCheckOptions o = small_options();
  const ProofsCheckReport r = run_proofs_check(p, o);
  const AnalysisQuantities& q = r.quantities;
  BOOST_TEST(q.premises.lambda_condition);
  BOOST_TEST(!q.premises.assumption2);
  BOOST_TEST(!q.gamma0_star.has_value());
  BOOST_REQUIRE(q.gamma0.has_value());
  BOOST_TEST(q.gamma0_source.find("observed") != std::string::npos);
  // γ0 is the observed sup of ‖x̃‖∞, so (M14) is met with equality somewhere.
  BOOST_TEST(*check(r, CheckId::kPredictorErrorBound).tightness == 1.0);
  for (const CheckResult& c : r.checks) {
    BOOST_TEST_INFO("check " << c.name);
    BOOST_TEST(c.evaluations > 0);
    if (c.premise_holds) BOOST_TEST(c.violations == 0);
  }
  BOOST_TEST(!check(r, CheckId::kModelingError).premise_holds);
  BOOST_TEST(check(r, CheckId::kLemma1).premise_holds);
  BOOST_TEST(check(r, CheckId::kReferenceStateBound).premise_holds);  // needs λθ < 1 only
  // Without the fallback the γ0-dependent checks are not evaluated, with the reason.
  ProofsCheckOptions off = o;
  off.observed_gamma0_fallback = false;
  const ProofsCheckReport r2 = run_proofs_check(p, off);
  BOOST_TEST(!check(r2, CheckId::kPredictorErrorBound).evaluable);
  BOOST_TEST(check(r2, CheckId::kPredictorErrorBound).evaluations == 0);
  BOOST_TEST(check(r2, CheckId::kPredictorErrorBound).not_evaluated.find("A2") != std::string::npos);
  BOOST_TEST(check(r2, CheckId::kLemma1).evaluations > 0);
}

BOOST_AUTO_TEST_SUITE_END()

// ---- each check fed a wrong quantity reports a violation --------------------------------

BOOST_AUTO_TEST_SUITE(proofs_check_wrong_quantities)

BOOST_AUTO_TEST_CASE(baseline_is_clean) { BOOST_TEST(reference().baseline.violations_total == 0); }

BOOST_AUTO_TEST_CASE(gamma0_ten_times_too_small_violates_m14) {
  const Fixture& f = reference();
  const ProofsCheckReport r = f.with(f.gamma0_ten_times_too_small());
  BOOST_TEST(check(r, CheckId::kPredictorErrorBound).violations > 0);
  BOOST_TEST(r.violations_premise_holds > 0);
  // The violation is reported with the scenario and step where ‖x̃‖ exceeds it.
  const Violation& v = check(r, CheckId::kPredictorErrorBound).recorded.at(0);
  BOOST_TEST(v.value > v.bound);
  BOOST_TEST(v.scenario >= 0);
  const RunRecord run = simulate_scenario(f.p, f.scenarios.at(v.scenario), f.opt.scenarios.steps);
  BOOST_TEST((run.x_hat.at(v.step) - run.x.at(v.step)).cwiseAbs().maxCoeff() == v.value);
}

BOOST_AUTO_TEST_CASE(bounds_ten_times_too_small_are_violated) {
  const Fixture& f = reference();
  struct Case {
    CheckId id;
    std::optional<double> AnalysisQuantities::*field;
  };
  for (const Case& c : {Case{CheckId::kPredictorStateBound, &AnalysisQuantities::xhat_bound},
                        Case{CheckId::kReferenceStateBound, &AnalysisQuantities::x_ref_bound},
                        Case{CheckId::kReferenceStateError, &AnalysisQuantities::gamma1},
                        Case{CheckId::kReferenceInputError, &AnalysisQuantities::gamma2},
                        Case{CheckId::kModelingError, &AnalysisQuantities::modeling_error_bound}}) {
    const CheckResult& base = check(f.baseline, c.id);
    BOOST_TEST_INFO("check " << base.name);
    BOOST_REQUIRE(base.tightness && *base.tightness > 0);
    AnalysisQuantities q = f.q;
    q.*c.field = *base.tightness * *(f.q.*c.field) / 10.0;
    const ProofsCheckReport r = f.with(q);
    BOOST_TEST(check(r, c.id).violations > 0);
    // γ2's premise fails for the biproper filter: its violation is reported but does not
    // count towards the exit status.
    if (c.id == CheckId::kReferenceInputError) BOOST_TEST(r.violations_premise_holds == 0);
    else BOOST_TEST(r.violations_premise_holds > 0);
  }
}

BOOST_AUTO_TEST_CASE(p_not_solving_the_lyapunov_equation_violates_m11_and_lemma1) {
  const Fixture& f = reference();
  AnalysisQuantities q = f.q;
  // P for the right-hand side 0.1·I instead of R + I (R = I), with σ², bᵀPb, λ_min(P)
  // recomputed from that P, as a consistent but wrong pipeline would.
  q.P = lti::dlyap(q.A_m, 0.1 * MatrixXd::Identity(q.n, q.n));
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(q.P), es2(q.A_m.transpose() * q.P * q.A_m);
  q.lambda_min_P = es.eigenvalues().minCoeff();
  q.sigma2 = es2.eigenvalues().maxCoeff();
  q.bPb = q.b.dot(q.P * q.b);
  q.mu = 2.0 / (q.lambda_min_P * (1.0 + *q.alpha));
  const ProofsCheckReport r = f.with(q);
  BOOST_TEST(check(r, CheckId::kLyapunovEquation).violations == 1);
  BOOST_TEST(check(r, CheckId::kLemma1).violations > 0);
  BOOST_TEST(check(f.baseline, CheckId::kLemma1).violations == 0);
}

BOOST_AUTO_TEST_CASE(alpha_without_the_state_bound_violates_lemma2) {
  const Fixture& f = reference();
  AnalysisQuantities q = f.q;
  q.alpha = 0.0;  // as if ‖x̂‖ were 0: then 1 + xᵀx ≤ 1 + 2x̃ᵀPx̃/λ_min fails at x̃(0) = 0, x0 ≠ 0
  q.mu = 2.0 / q.lambda_min_P;
  const ProofsCheckReport r = f.with(q);
  BOOST_TEST(check(r, CheckId::kLemma2).violations > 0);
  BOOST_TEST(check(r, CheckId::kLemma2).recorded.at(0).step == 0);
}

BOOST_AUTO_TEST_CASE(tau_without_the_factor_one_plus_alpha_violates_the_composite_decrease) {
  const Fixture& f = reference();
  AnalysisQuantities q = f.q;
  q.tau = q.mu * (q.sigma2 + 1.0) * q.bPb;  // τ of (M11) divided by (1 + α): too small
  const ProofsCheckReport r = f.with(q);
  BOOST_TEST(check(r, CheckId::kCompositeDecrease).violations > 0);
  BOOST_TEST(check(f.baseline, CheckId::kCompositeDecrease).violations == 0);
}

BOOST_AUTO_TEST_CASE(rho_max_ten_times_too_small_violates_the_lyapunov_level) {
  const Fixture& f = reference();
  AnalysisQuantities q = f.q;
  q.rho_max /= 10.0;
  const ProofsCheckReport r = f.with(q);
  BOOST_TEST(check(r, CheckId::kLyapunovLevel).violations > 0);
}

BOOST_AUTO_TEST_CASE(wrong_a_m_breaks_the_predictor_error_recursion) {
  const Fixture& f = reference();
  AnalysisQuantities q = f.q;
  q.A_m(0, 1) += 1e-3;
  const ProofsCheckReport r = f.with(q);
  BOOST_TEST(check(r, CheckId::kPredictorErrorRecursion).violations > 0);
  BOOST_TEST(check(f.baseline, CheckId::kPredictorErrorRecursion).max_rel_residual < 1e-12);
}

BOOST_AUTO_TEST_CASE(estimator_with_the_wrong_sign_is_caught) {
  // A local re-implementation of the ℓ1 loop whose estimator moves against the error:
  // ρ̂(k+1) = Π(ρ̂ − φ e/(1 + xᵀx)). The record holds what the engine would record: the
  // (M5) pre-projection value from the observed data, and the estimator's actual output.
  const Fixture& f = reference();
  const adaptive::L1Design d = adaptive::L1Design::from_problem(f.p);
  const int N = f.opt.scenarios.steps;
  std::vector<RunRecord> recs;
  for (int which : {0, 5, 17}) {
    const Scenario& sc = f.scenarios.at(which);
    const sim::Plant plant = sim::Plant::from_problem(f.p, sc.theta, sc.xi);
    adaptive::Filter C = d.filter, C_ref = d.filter;
    RunRecord rec;
    rec.rho.resize(3);
    rec.rho << sc.theta, sc.xi;
    VectorXd x = sc.x0, x_hat = sc.x0, x_id = sc.x0, x_ref = sc.x0, rho_hat = d.rho_hat0;
    rec.x.push_back(x);
    for (int k = 0; k <= N; ++k) {
      VectorXd phi(3);
      phi << x, 1.0;
      const double u_a = C.step(d.k_g * sc.r[k] - rho_hat.dot(phi));
      const double eta_ref = sc.theta.dot(x_ref) + sc.xi;
      const double u_ref = C_ref.step(d.k_g * sc.r[k] - eta_ref);
      rec.x_hat.push_back(x_hat);
      rec.x_id.push_back(x_id);
      rec.x_ref.push_back(x_ref);
      rec.rho_hat.push_back(rho_hat);
      rec.r.push_back(sc.r[k]);
      rec.u_a.push_back(u_a);
      rec.u_ref.push_back(u_ref);
      const VectorXd x_next = plant.next(x, -d.k_m.dot(x) + u_a);
      if (k < N) {
        const VectorXd m5 = m5_unprojected(d.A_m, d.b, x, u_a, x_next, rho_hat);
        rec.rho_hat_unprojected.push_back(m5);
        x_hat = d.A_m * x_hat + d.b * (u_a + rho_hat.dot(phi));
        x_id = d.A_m * x_id + d.b_l1 * sc.r[k];
        x_ref = d.A_m * x_ref + d.b * (u_ref + eta_ref);
        rho_hat = (rho_hat - (m5 - rho_hat)).cwiseMax(d.rho_lo).cwiseMin(d.rho_hi);  // wrong sign
        rec.x.push_back(x_next);
        x = x_next;
      }
    }
    recs.push_back(std::move(rec));
  }
  const std::vector<CheckResult> res = f.check_records(recs);
  BOOST_TEST(res[static_cast<int>(CheckId::kEstimatorUpdate)].violations > 0);
  BOOST_TEST(res[static_cast<int>(CheckId::kEstimatorDecreaseProjected)].violations > 0);
  BOOST_TEST(res[static_cast<int>(CheckId::kCompositeDecrease)].violations > 0);
  // The predictor recursion is an identity of (M1)/(M8) whatever the estimate: it holds.
  BOOST_TEST(res[static_cast<int>(CheckId::kPredictorErrorRecursion)].violations == 0);
}

BOOST_AUTO_TEST_CASE(negated_increment_in_the_recorded_update_breaks_the_unprojected_identity) {
  const Fixture& f = reference();
  std::vector<RunRecord> recs = f.records();
  recs.resize(10);
  for (RunRecord& rec : recs)
    for (int k = 0; k < rec.steps(); ++k)
      rec.rho_hat_unprojected[k] = 2.0 * rec.rho_hat[k] - rec.rho_hat_unprojected[k];  // ρ̂ − increment
  const std::vector<CheckResult> res = f.check_records(recs);
  BOOST_TEST(res[static_cast<int>(CheckId::kEstimatorDecreaseUnprojected)].violations > 0);
  BOOST_TEST(res[static_cast<int>(CheckId::kEstimatorUpdate)].violations > 0);
}

BOOST_AUTO_TEST_CASE(an_expanding_projection_violates_non_expansiveness) {
  const Fixture& f = reference();
  std::vector<RunRecord> recs = f.records();
  long clips = 0;
  for (RunRecord& rec : recs)
    for (int k = 0; k < rec.steps(); ++k) {
      const StepData s = rec.step_data(k);
      if (!projection_clips(f.q, s)) continue;
      ++clips;
      // The correction with the wrong sign: u + (u − Π(u)) moves further out instead of back.
      const VectorXd u = s.rho_hat_unprojected;
      rec.rho_hat[k + 1] = 2.0 * u - u.cwiseMax(f.q.rho_lo).cwiseMin(f.q.rho_hi);
    }
  BOOST_REQUIRE(clips > 0);
  const std::vector<CheckResult> res = f.check_records(recs);
  // Every clipped step moves further from ρ (by at least ‖u − Π(u)‖²); those that clip by
  // more than rounding are reported.
  BOOST_TEST(res[static_cast<int>(CheckId::kProjectionNonexpansive)].violations > 0);
  BOOST_TEST(res[static_cast<int>(CheckId::kProjectionNonexpansive)].violations <= clips);
  // A hand-made step: ρ at the centre, the update far outside, the output beyond it.
  StepData s = recs.at(0).step_data(0);
  s.rho = VectorXd::Zero(3);
  s.rho_hat_unprojected << 0.1, 0.0, 0.0;
  s.rho_hat_next << 0.05, 0.0, 0.0;
  BOOST_TEST(std::abs(projection_nonexpansive(s).slack() - 0.05) <= 1e-15);
  s.rho_hat_next << 0.15, 0.0, 0.0;
  BOOST_TEST(projection_nonexpansive(s).slack() < 0);
}

BOOST_AUTO_TEST_SUITE_END()

// ---- engine -----------------------------------------------------------------------------

BOOST_AUTO_TEST_SUITE(proofs_check_engine)

BOOST_AUTO_TEST_CASE(scenario_set_is_the_documented_product_and_reproducible) {
  const Problem p = load("reference.yaml");
  ScenarioOptions o;
  o.random_parameters = 3;
  o.random_initial_states = 2;
  o.random_references = 4;
  const std::vector<Scenario> s = make_scenarios(p, o);
  // (2^(n+1) vertices + 3) × (4 vertices of X + 2) × (2 steps + zero + 4 random)
  BOOST_TEST(s.size() == (8u + 3u) * (4u + 2u) * (3u + 4u));
  const std::vector<Scenario> again = make_scenarios(p, o);
  ScenarioOptions other = o;
  other.seed += 1;
  const std::vector<Scenario> different = make_scenarios(p, other);
  bool any_difference = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    BOOST_TEST(s[i].id == static_cast<int>(i));
    BOOST_TEST((s[i].theta == again[i].theta));
    BOOST_TEST((s[i].x0 == again[i].x0));
    BOOST_TEST((s[i].r == again[i].r));
    any_difference = any_difference || s[i].x0 != different[i].x0 || s[i].r != different[i].r;
    // Parameters in Θ×Ξ, x0 in X, references in V, steps + 1 values.
    BOOST_TEST((s[i].theta.array().abs() <= 0.05).all());
    BOOST_TEST(std::abs(s[i].xi) <= 0.2);
    BOOST_TEST(std::abs(s[i].x0(0)) <= 5.0);
    BOOST_TEST(std::abs(s[i].x0(1)) <= 2.0);
    BOOST_TEST(s[i].r.size() == static_cast<std::size_t>(o.steps) + 1);
    for (double r : s[i].r) BOOST_TEST(std::abs(r) <= 5.0);
  }
  BOOST_TEST(any_difference);
  // The first scenario: θ, ξ at the vertex of all lower bounds, x0 a vertex of X, r ≡ +5.
  BOOST_TEST((s[0].theta == Eigen::Vector2d(-0.05, -0.05)));
  BOOST_TEST(s[0].xi == -0.2);
  BOOST_TEST(s[0].r.front() == 5.0);
}

BOOST_AUTO_TEST_CASE(records_match_sim_simulate_l1_loop) {
  const Fixture& f = reference();
  const adaptive::L1Design d = adaptive::L1Design::from_problem(f.p);
  for (int which : {0, 3, 40}) {
    const Scenario& sc = f.scenarios.at(which);
    const RunRecord rec = simulate_scenario(f.p, sc, 30);
    const sim::L1Run run = sim::simulate_l1_loop(d, sim::Plant::from_problem(f.p, sc.theta, sc.xi), sc.x0, sc.r);
    BOOST_REQUIRE(rec.steps() == 30);
    for (int k = 0; k <= 30; ++k) {
      BOOST_TEST((rec.x[k] == run.x[k]));
      BOOST_TEST((rec.x_hat[k] == run.x_hat[k]));
      BOOST_TEST((rec.rho_hat[k] == run.rho_hat[k]));
      BOOST_TEST((rec.x_id[k] == run.x_id[k]));
      BOOST_TEST(rec.u_a[k] == run.u_a[k]);
    }
  }
}

BOOST_AUTO_TEST_CASE(reference_system_equals_the_loop_when_there_is_nothing_to_estimate) {
  // θ = 0, ξ = 0 and ρ̂0 = 0: e(k) = 0, so ρ̂ stays 0, η̂ = 0, and the ℓ1 loop is the
  // reference system x_ref(k+1) = A_m x_ref + b C k_g r.
  const Problem p = load("unstable_km.yaml");
  Scenario sc;
  sc.theta = VectorXd::Zero(2);
  sc.xi = 0.0;
  sc.x0 = Eigen::Vector2d(1.5, -0.5);
  for (int k = 0; k <= 25; ++k) sc.r.push_back(k % 7 < 3 ? 1.0 : -2.0);
  const RunRecord rec = simulate_scenario(p, sc, 25);
  // (Up to rounding: e(k) is a difference of O(1) terms, so ρ̂ moves by ~1e-16.)
  for (int k = 0; k <= 25; ++k) {
    BOOST_TEST((rec.x_ref[k] - rec.x[k]).cwiseAbs().maxCoeff() <= 1e-13);
    BOOST_TEST(std::abs(rec.u_ref[k] - rec.u_a[k]) <= 1e-13);
    BOOST_TEST(rec.rho_hat[k].norm() <= 1e-14);
    BOOST_TEST((rec.x_hat[k] - rec.x[k]).cwiseAbs().maxCoeff() <= 1e-13);
  }
}

BOOST_AUTO_TEST_CASE(policy_hook_reproduces_an_open_loop_step_and_rejects_references_outside_v) {
  const Problem p = load("reference.yaml");
  Scenario open;
  open.theta = Eigen::Vector2d(0.03, -0.01);
  open.xi = 0.1;
  open.x0 = Eigen::Vector2d(-3.0, -1.0);
  open.r.assign(21, 2.5);
  Scenario closed = open;
  closed.r.clear();
  closed.policy = [](int, const VectorXd&) { return 2.5; };
  const RunRecord a = simulate_scenario(p, open, 20), b = simulate_scenario(p, closed, 20);
  for (int k = 0; k <= 20; ++k) BOOST_TEST((a.x[k] == b.x[k]));
  closed.policy = [](int k, const VectorXd&) { return k < 5 ? 1.0 : 6.0; };  // V = [−5, 5]
  BOOST_CHECK_THROW(simulate_scenario(p, closed, 20), std::invalid_argument);
  // Scenarios outside the analysis' assumptions are rejected too.
  Scenario outside = open;
  outside.xi = 0.3;  // Ξ = [−0.2, 0.2]
  BOOST_CHECK_THROW(simulate_scenario(p, outside, 20), std::invalid_argument);
  outside = open;
  outside.r[3] = -5.5;
  BOOST_CHECK_THROW(simulate_scenario(p, outside, 20), std::invalid_argument);
  // Policies enter the scenario set as extra references.
  ScenarioOptions o;
  o.random_parameters = 0;
  o.random_initial_states = 0;
  o.random_references = 0;
  o.step_references = false;
  o.zero_reference = false;
  o.policies.push_back({"lqr-like", [](int, const VectorXd& x) { return std::clamp(-x(0), -5.0, 5.0); }});
  const std::vector<Scenario> s = make_scenarios(p, o);
  BOOST_TEST(s.size() == 8u * 4u);
  BOOST_TEST(s[0].reference_label == "policy lqr-like");
  ProofsCheckOptions po = small_options();
  po.scenarios = o;
  require_clean(run_proofs_check(p, po));
}

BOOST_AUTO_TEST_CASE(cli_prints_the_table_and_json_and_sets_the_exit_status) {
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
  const std::string small = " --steps 20 --random-parameters 1 --random-x0 1 --random-references 1";
  std::string out;
  BOOST_TEST(run_cli("proofs-check " + file + small, out) == 0);
  BOOST_TEST(out.find("predictor_error_bound") != std::string::npos);
  BOOST_TEST(out.find("tightness") != std::string::npos);

  BOOST_TEST(run_cli("--json proofs-check " + file + small, out) == 0);
  const nlohmann::json j = nlohmann::json::parse(out);
  BOOST_TEST(j.at("violations").get<long>() == 0);
  BOOST_TEST(j.at("checks").size() == static_cast<std::size_t>(CheckId::kCount));
  for (const auto& c : j.at("checks")) {
    for (const char* key : {"name", "tag", "premise_holds", "evaluations", "min_slack", "min_rel_slack",
                            "tightness", "violations"})
      BOOST_TEST(c.contains(key), key);
    BOOST_TEST(c.at("evaluations").get<long>() > 0);
  }
  // With a zero tolerance the identities' rounding residuals count as violations: exit 1.
  BOOST_TEST(run_cli("--json proofs-check " + file + small + " --identity-rel-tol 0", out) == 1);
  const nlohmann::json k = nlohmann::json::parse(out);
  BOOST_TEST(k.at("violations").get<long>() > 0);
  // A γ0 far below γ0* (premise flagged, so exit 0) gives (M14) violations whose printed
  // reproduce line reruns exactly that scenario and finds the same value at the same step.
  BOOST_TEST(run_cli("--json proofs-check " + file + small + " --gamma0 0.05", out) == 0);
  const nlohmann::json g = nlohmann::json::parse(out);
  const auto& m14 = g.at("checks").at(static_cast<int>(CheckId::kPredictorErrorBound));
  BOOST_TEST(m14.at("premise_holds").get<bool>() == false);
  BOOST_REQUIRE(m14.at("violations").get<long>() > 0);
  const auto& v = m14.at("recorded_violations").at(0);
  std::string cmd = v.at("reproduce").get<std::string>();
  BOOST_REQUIRE(cmd.rfind("tubecert ", 0) == 0);
  cmd = "--json " + cmd.substr(std::string("tubecert ").size());
  BOOST_TEST(run_cli(cmd, out) == 0);
  const nlohmann::json again = nlohmann::json::parse(out);
  BOOST_TEST(again.at("scenarios").at("run").get<int>() == 1);
  bool found = false;
  for (const auto& w : again.at("checks").at(static_cast<int>(CheckId::kPredictorErrorBound)).at("recorded_violations"))
    found = found || (w.at("scenario") == v.at("scenario") && w.at("step") == v.at("step") &&
                      w.at("value").get<double>() == v.at("value").get<double>());
  BOOST_TEST(found);
  // A scenario id that does not exist is bad input.
  BOOST_TEST(run_cli("proofs-check " + file + small + " --scenario 100000", out) == 2);
}

// The scenarios run in blocks on several threads and their results are merged: the report must
// be the one loop over the scenarios in order (check_records, one results vector) gives, down to
// which violations are recorded under the cap, where the worst slack and the tightness are, and
// the same for 1, 2 and 3 threads. γ0 a tenth of the observed sup makes violations in many
// scenarios, so the recorded list is cut by the cap after several blocks.
BOOST_AUTO_TEST_CASE(threaded_report_is_the_sequential_accounting) {
  const Fixture& f = reference();
  const AnalysisQuantities q = f.gamma0_ten_times_too_small();
  ProofsCheckOptions o = f.opt;
  o.checks.max_recorded_violations = 600;
  std::vector<CheckResult> seq = Fixture::check_records(f.records(), q, o.checks);
  seq[static_cast<int>(CheckId::kLyapunovEquation)].add(lyapunov_equation(q), -1, -1, o.checks.max_recorded_violations);
  BOOST_REQUIRE(f.scenarios.size() > 40);  // more than two blocks of 16
  const CheckResult& m14 = seq[static_cast<int>(CheckId::kPredictorErrorBound)];
  BOOST_REQUIRE(m14.violations > o.checks.max_recorded_violations);
  BOOST_REQUIRE(m14.recorded.back().scenario > 32);  // the cap is reached past the first two blocks
  for (const int threads : {1, 2, 3}) {
    o.threads = threads;
    const ProofsCheckReport r = run_proofs_check(f.p, q, f.scenarios, o);
    BOOST_TEST_INFO("threads " << threads);
    BOOST_TEST(r.scenarios_run == static_cast<int>(f.scenarios.size()));
    BOOST_REQUIRE(r.checks.size() == seq.size());
    for (std::size_t c = 0; c < seq.size(); ++c) {
      const CheckResult &a = r.checks[c], &b = seq[c];
      BOOST_TEST_INFO("check " << b.name);
      BOOST_TEST(a.evaluations == b.evaluations);
      BOOST_TEST(a.violations == b.violations);
      BOOST_TEST(a.min_slack == b.min_slack);
      BOOST_TEST(a.min_rel_slack == b.min_rel_slack);
      BOOST_TEST(a.min_rel_slack_scenario == b.min_rel_slack_scenario);
      BOOST_TEST(a.min_rel_slack_step == b.min_rel_slack_step);
      BOOST_TEST(a.tightness.has_value() == b.tightness.has_value());
      if (a.tightness && b.tightness) BOOST_TEST(*a.tightness == *b.tightness);
      BOOST_TEST(a.tightness_scenario == b.tightness_scenario);
      BOOST_TEST(a.tightness_step == b.tightness_step);
      BOOST_TEST(a.max_residual == b.max_residual);
      BOOST_TEST(a.max_rel_residual == b.max_rel_residual);
      BOOST_REQUIRE(a.recorded.size() == b.recorded.size());
      for (std::size_t v = 0; v < a.recorded.size(); ++v) {
        BOOST_TEST(a.recorded[v].scenario == b.recorded[v].scenario);
        BOOST_TEST(a.recorded[v].step == b.recorded[v].step);
        BOOST_TEST(a.recorded[v].value == b.recorded[v].value);
      }
    }
  }
}

// A NaN ratio (value = bound = inf gives inf/inf) is a violation and no tightness: the maximum is
// that of the other ratios whether the NaN comes first in one result or first in a merged block.
BOOST_AUTO_TEST_CASE(a_nan_ratio_does_not_hide_the_tightness_in_one_loop_or_merged) {
  CheckResult proto;
  proto.has_tightness = true;
  const Evaluation half{1, 2, 1}, nan_ratio{INFINITY, INFINITY, 1}, three_quarters{1.5, 2, 1};
  CheckResult seq = proto;
  seq.add(half, 0, 0, 10);
  seq.add(nan_ratio, 16, 0, 10);
  seq.add(three_quarters, 16, 1, 10);
  CheckResult a = proto, b = proto;
  a.add(half, 0, 0, 10);
  b.add(nan_ratio, 16, 0, 10);
  b.add(three_quarters, 16, 1, 10);
  a.merge(b, 10);
  for (const CheckResult* r : {&seq, &a}) {
    BOOST_REQUIRE(r->tightness.has_value());
    BOOST_TEST(*r->tightness == 0.75);
    BOOST_TEST(r->tightness_scenario == 16);
    BOOST_TEST(r->tightness_step == 1);
    BOOST_TEST(r->violations == 1);  // the NaN evaluation
    BOOST_TEST(r->evaluations == 3);
  }
  CheckResult only_nan = proto;
  only_nan.add(nan_ratio, 0, 0, 10);
  BOOST_TEST(!only_nan.tightness.has_value());
  BOOST_TEST(only_nan.violations == 1);
}

BOOST_AUTO_TEST_CASE(single_scenario_rerun_reproduces_the_same_evaluations) {
  const Fixture& f = reference();
  ProofsCheckOptions o = f.opt;
  o.only_scenario = 7;
  const ProofsCheckReport one = run_proofs_check(f.p, f.q, f.scenarios, o);
  BOOST_TEST(one.scenarios_run == 1);
  std::vector<CheckResult> res = make_check_results(f.q, f.opt.checks);
  check_run(simulate_scenario(f.p, f.scenarios[7], f.opt.scenarios.steps), f.q, f.opt.checks, 7, res);
  for (int i = 0; i < static_cast<int>(CheckId::kCount); ++i) {
    if (i == static_cast<int>(CheckId::kLyapunovEquation)) continue;  // evaluated once per report
    BOOST_TEST(one.checks[i].evaluations == res[i].evaluations);
    BOOST_TEST(one.checks[i].min_slack == res[i].min_slack);
  }
}

BOOST_AUTO_TEST_SUITE_END()
