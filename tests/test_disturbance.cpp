// The disturbance sets: W (M21a) against brute force, the experiment (M21b) against closed
// forms, the randomised estimate's replay and scenario statement, the adversarial search's
// reproducibility, and a strictly proper filter through all of them.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <set>

#include "test_adaptive_problems.h"
#include "tubecert/eval/disturbance.h"

using namespace tubecert;
using namespace tubecert::eval;
using tubecert::testing::q;
using tubecert::testing::qvec;

namespace {

// The largest ‖w(j)‖∞ of a re-simulation, with where it occurs.
struct Replay {
  double inf = -1;
  int step = -1, component = -1;
  Eigen::VectorXd w;
};
Replay replay(const DisturbanceSetup& setup, const Scenario& s) {
  const sim::L1Run run = simulate_scenario(setup, s);
  Replay r;
  for (int k = 0; k < static_cast<int>(run.w.size()); ++k)
    for (int i = 0; i < run.w[k].size(); ++i)
      if (std::abs(run.w[k](i)) > r.inf) {
        r.inf = std::abs(run.w[k](i));
        r.step = k;
        r.component = i;
        r.w = run.w[k];
      }
  return r;
}

bool scenario_in_sets(const DisturbanceSetup& s, const Scenario& sc) {
  for (int j = 0; j < s.n(); ++j)
    if (!(sc.theta(j) >= s.theta_lo(j) && sc.theta(j) <= s.theta_hi(j))) return false;
  if (!(sc.xi >= s.xi_lo && sc.xi <= s.xi_hi)) return false;
  if (!s.in_X(sc.x0)) return false;
  for (double r : sc.r)
    if (!(r >= s.r_lo && r <= s.r_hi)) return false;
  return true;
}

// A problem whose X is the triangle conv{(−1,−1), (2,−1), (−1,2)} (not a box), with an
// asymmetric Θ, Ξ and a b with a negative component: enough for (M21a) and for the
// estimators' handling of a general polytope.
Problem triangle_problem() {
  Problem p = tubecert::testing::reference_problem();
  p.b = qvec({"1", "-2"});
  QMatrix A(3, 2);
  A << q("-1"), q("0"), q("0"), q("-1"), q("1"), q("1");
  p.X = HalfspaceSet{A, qvec({"1", "1", "1"}), std::nullopt, std::nullopt};
  p.theta_lo = qvec({"-0.1", "0.05"});
  p.theta_hi = qvec({"0.3", "0.2"});
  p.Xi = Interval{q("-0.1"), q("0.4")};
  p.theta_true = qvec({"0", "0.1"});
  p.xi_true = 0;
  p.rho_hat0 = qvec({"0", "0.1", "0"});  // ρ̂0 must lie in Θ×Ξ
  p.U = Interval{q("-1"), q("1")};
  p.V = p.U;
  p.r_max = 1;
  // keep A_m Schur stable for the simulations: A_m = A (k_m = 0) has spectral radius < 1
  return p;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(W_m21a)

BOOST_AUTO_TEST_CASE(reference_example_by_hand) {
  // q_max = 0.05·5 + 0.05·2 + 0.2 = 0.55, w_i = 0.5 q ⇒ halfwidth 0.275 = 11/40 in both components.
  const WBox W = compute_W(tubecert::testing::reference_problem());
  BOOST_TEST(W.q_max == Rational(11, 20));
  BOOST_TEST(W.q_min == Rational(-11, 20));
  for (int i = 0; i < 2; ++i) {
    BOOST_TEST(W.hi(i) == Rational(11, 40));
    BOOST_TEST(W.lo(i) == Rational(-11, 40));
    BOOST_TEST(W.halfwidth(i) == Rational(11, 40));
  }
  BOOST_TEST(W.inf == Rational(11, 40));
}

BOOST_AUTO_TEST_CASE(general_polytope_matches_brute_force_sampling) {
  for (const Problem& p : {tubecert::testing::reference_problem(), triangle_problem()}) {
    const WBox W = compute_W(p);
    const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
    // Brute force over a lattice of step 1/20 in the bounding box of X (it contains the
    // vertices of both sets), 9 values per θ component and Ξ (ends included).
    const int nt = 9;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
    const double step = 0.05;
    for (double x1 = s.X_lo(0); x1 <= s.X_hi(0) + 1e-9; x1 += step) {
      for (double x2 = s.X_lo(1); x2 <= s.X_hi(1) + 1e-9; x2 += step) {
        const Eigen::Vector2d x(std::round(x1 / step) * step, std::round(x2 / step) * step);
        if (!s.in_X(x)) continue;
        for (int a = 0; a < nt; ++a)
          for (int c = 0; c < nt; ++c)
            for (int e = 0; e < nt; ++e) {
              const Eigen::Vector2d th(s.theta_lo(0) + (s.theta_hi(0) - s.theta_lo(0)) * a / (nt - 1),
                                       s.theta_lo(1) + (s.theta_hi(1) - s.theta_lo(1)) * c / (nt - 1));
              const double xi = s.xi_lo + (s.xi_hi - s.xi_lo) * e / (nt - 1);
              const Eigen::Vector2d w = s.design.b * (th.dot(x) + xi);
              lo = lo.cwiseMin(w);
              hi = hi.cwiseMax(w);
            }
      }
    }
    for (int i = 0; i < 2; ++i) {
      BOOST_TEST(std::abs(hi(i) - to_double(W.hi(i))) <= 1e-12);
      BOOST_TEST(std::abs(lo(i) - to_double(W.lo(i))) <= 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(triangle_uses_its_vertices_not_its_bounding_box) {
  // By hand: over the vertices (−1,−1), (2,−1), (−1,2), max θᵀx = 0.3·2 − 0.05·1 at (2,−1)
  // or −0.1·(−1) + 0.2·2 = 0.5 at (−1,2) ⇒ q_max = 0.55 + 0.4 = 0.95. (The box corner (2,2)
  // would give 1.0 + 0.4.) min θᵀx = −0.1·2 − 0.2 at ... : at (2,−1): −0.2 − 0.2 = −0.4;
  // at (−1,−1): −0.3 − 0.2 = −0.5; at (−1,2): −0.3 + 0.1 = −0.2 ⇒ q_min = −0.5 − 0.1 = −0.6.
  const WBox W = compute_W(triangle_problem());
  BOOST_TEST(W.q_max == Rational(19, 20));
  BOOST_TEST(W.q_min == Rational(-3, 5));
  // b = [1, −2]: component 2 swaps the ends
  BOOST_TEST(W.lo(0) == Rational(-3, 5));
  BOOST_TEST(W.hi(0) == Rational(19, 20));
  BOOST_TEST(W.lo(1) == Rational(-19, 10));
  BOOST_TEST(W.hi(1) == Rational(6, 5));
  BOOST_TEST(W.inf == Rational(19, 10));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(experiment_m21b)

BOOST_AUTO_TEST_CASE(reference_experiment_covers_the_closed_form_first_step) {
  const Problem p = tubecert::testing::reference_problem();
  const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
  const ExperimentResult ex = run_experiment(s);
  BOOST_TEST(ex.runs == 4 * 2 * 8);
  BOOST_TEST(ex.steps == 15);
  BOOST_TEST(ex.r_max == 5.0);
  // w(0) = b(θᵀx0 + ξ) − (1 − ω) b_ℓ1 r(0) at every vertex run; its maximum is a lower bound.
  double w0max = 0;
  for (double x1 : {-5.0, 5.0})
    for (double x2 : {-2.0, 2.0})
      for (double t1 : {-0.05, 0.05})
        for (double t2 : {-0.05, 0.05})
          for (double xi : {-0.2, 0.2})
            for (double r : {-5.0, 5.0})
              w0max = std::max(w0max, std::abs(0.5 * (t1 * x1 + t2 * x2 + xi) - 0.05 * (5.0 / 34.0) * r));
  BOOST_TEST(std::abs(w0max - (0.275 + 0.05 * 25.0 / 34.0)) <= 1e-15);
  BOOST_TEST(ex.inf >= w0max - 1e-15);
  BOOST_TEST(ex.inf == ex.per_component.maxCoeff());
  for (int i = 0; i < 2; ++i) {
    BOOST_TEST(ex.lo(i) <= ex.hi(i));
    BOOST_TEST(std::max(-ex.lo(i), ex.hi(i)) == ex.per_component(i));
  }
  // The argmax is a vertex run and re-simulates to the reported value.
  const Replay r = replay(s, ex.argmax.scenario);
  BOOST_TEST(r.inf == ex.inf);
  BOOST_TEST(r.step == ex.argmax.step);
  BOOST_TEST(r.component == ex.argmax.component);
  BOOST_TEST(std::abs(std::abs(ex.argmax.scenario.x0(0)) - 5.0) == 0.0);
  BOOST_TEST(std::abs(std::abs(ex.argmax.scenario.r[0]) - 5.0) == 0.0);
  for (double rk : ex.argmax.scenario.r) BOOST_TEST(rk == ex.argmax.scenario.r[0]);
  for (int i = 0; i < 2; ++i) {
    const Replay rc = replay(s, ex.argmax_per_component[i].scenario);
    const sim::L1Run run = simulate_scenario(s, ex.argmax_per_component[i].scenario);
    BOOST_TEST(std::abs(run.w[ex.argmax_per_component[i].step](i)) == ex.per_component(i));
    (void)rc;
  }
}

BOOST_AUTO_TEST_CASE(without_uncertainty_the_error_is_the_filter_lag) {
  // Θ×Ξ = {0}, r ≡ ±r_max: u_a(k) = k_g r (1 − (1−ω)^{k+1}) ⇒ w(k) = −(1−ω)^{k+1} b_ℓ1 r,
  // largest at k = 0: ‖w‖∞ = (1 − ω) k_g b r_max = 0.05 · (5/34) · 5.
  Problem p = tubecert::testing::reference_problem();
  p.theta_lo = p.theta_hi = qvec({"0", "0"});
  p.Xi = Interval{0, 0};
  p.theta_true = p.theta_lo;
  p.xi_true = 0;
  const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
  const ExperimentResult ex = run_experiment(s);
  BOOST_TEST(ex.runs == 4 * 2);
  BOOST_TEST(std::abs(ex.inf - 0.05 * (5.0 / 34.0) * 5.0) <= 1e-15);
  BOOST_TEST(ex.argmax.step == 0);
  const sim::L1Run run = simulate_scenario(s, ex.argmax.scenario);
  const double r = ex.argmax.scenario.r[0];
  for (int k = 0; k < 15; ++k)
    BOOST_TEST((run.w[k] + std::pow(0.05, k + 1) * s.design.b_l1 * r).lpNorm<Eigen::Infinity>() <= 1e-14);
  BOOST_TEST(compute_W(p).inf == 0);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(random_estimate)

BOOST_AUTO_TEST_CASE(scenario_statement_replay_and_counts) {
  const Problem p = tubecert::testing::reference_problem();
  const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
  const ExperimentResult ex = run_experiment(s);
  RandomOptions opt;
  opt.runs = 300;
  opt.seed = 42;
  opt.beta = 1e-3;
  const RandomResult rr = run_random(s, opt, &ex);
  BOOST_TEST(rr.runs == 300);
  // (1 − ε)^M = β
  BOOST_TEST(std::abs(std::pow(1 - rr.epsilon, 300) - 1e-3) <= 1e-15);
  BOOST_TEST(rr.epsilon > 0.0);
  BOOST_TEST(rr.epsilon < 1.0);
  // replay of the argmax run from (seed, index) alone
  const Scenario sc = random_scenario(s, opt, rr.argmax_index);
  const Replay r = replay(s, sc);
  BOOST_TEST(r.inf == rr.max_inf);
  BOOST_TEST(r.step == rr.argmax.step);
  BOOST_TEST(rr.max_inf == rr.per_component.maxCoeff());
  // counts against the experiment are consistent with the maxima
  BOOST_TEST(rr.runs_outside_hypercube >= 0);
  BOOST_TEST((rr.runs_outside_hypercube > 0) == (rr.max_inf > ex.inf));
  BOOST_TEST(rr.runs_outside_box >= rr.runs_outside_hypercube);
  // deterministic
  const RandomResult again = run_random(s, opt, &ex);
  BOOST_TEST(again.max_inf == rr.max_inf);
  BOOST_TEST(again.argmax_index == rr.argmax_index);
}

BOOST_AUTO_TEST_CASE(scenarios_lie_in_the_sets_and_are_piecewise_constant) {
  for (const Problem& p : {tubecert::testing::reference_problem(), triangle_problem()}) {
    const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
    RandomOptions opt;
    opt.switch_probability = 0.3;
    int switches = 0, total = 0;
    std::set<double> first_refs;
    for (int i = 0; i < 200; ++i) {
      const Scenario sc = random_scenario(s, opt, i);
      BOOST_TEST(scenario_in_sets(s, sc));
      BOOST_TEST(static_cast<int>(sc.r.size()) == s.steps);
      for (std::size_t k = 1; k < sc.r.size(); ++k, ++total) switches += sc.r[k] != sc.r[k - 1];
      first_refs.insert(sc.r[0]);
    }
    // switching frequency near 0.3 (2800 Bernoulli trials: ±5 standard deviations ≈ ±0.043)
    BOOST_TEST(std::abs(static_cast<double>(switches) / total - 0.3) <= 0.045);
    BOOST_TEST(first_refs.size() == 200u);  // distinct streams per index
  }
  const DisturbanceSetup tri = DisturbanceSetup::from_problem(triangle_problem());
  const RandomResult rr = run_random(tri, RandomOptions{});
  // the triangle fills half of its bounding box
  BOOST_TEST(std::abs(rr.x0_acceptance - 0.5) <= 0.05);
}

BOOST_AUTO_TEST_CASE(invalid_options_throw) {
  const DisturbanceSetup s = DisturbanceSetup::from_problem(tubecert::testing::reference_problem());
  RandomOptions opt;
  opt.beta = 1.0;
  BOOST_CHECK_THROW(run_random(s, opt), std::invalid_argument);
  opt = RandomOptions{};
  opt.runs = 0;
  BOOST_CHECK_THROW(run_random(s, opt), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(adversarial)

namespace {
std::vector<AdversarialOptions::Method> methods() {
  std::vector<AdversarialOptions::Method> m{AdversarialOptions::Method::PatternSearch};
  if (ipopt_available()) m.push_back(AdversarialOptions::Method::Ipopt);
  return m;
}
}  // namespace

BOOST_AUTO_TEST_CASE(reported_inputs_reproduce_exactly_and_lie_in_the_sets) {
  for (const Problem& p : {tubecert::testing::reference_problem(), triangle_problem()}) {
    const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
    for (auto method : methods()) {
      AdversarialOptions opt;
      opt.method = method;
      opt.steps = 3;
      opt.screen_samples = 6;
      opt.starts = 1;
      opt.max_iterations = 15;
      opt.pattern_max_evaluations = 200;
      const AdversarialResult ar = run_adversarial(s, opt);
      BOOST_TEST(ar.method == (method == AdversarialOptions::Method::Ipopt ? "ipopt" : "pattern-search"));
      BOOST_TEST(ar.targets == 3 * 2 * (2 + 1));  // steps × signs × (n components of w, then e_u)
      BOOST_TEST(ar.e_u.hi >= ar.e_u.lo);
      BOOST_TEST(ar.local_searches == ar.targets);
      BOOST_TEST(static_cast<int>(ar.worst.scenario.r.size()) > ar.worst.step);
      BOOST_TEST(static_cast<int>(ar.worst.scenario.r.size()) <= 3);
      BOOST_TEST(scenario_in_sets(s, ar.worst.scenario));
      const Replay r = replay(s, ar.worst.scenario);
      BOOST_TEST(r.inf == ar.max_inf);  // exactly: the reported value is a re-simulation
      BOOST_TEST(r.step == ar.worst.step);
      BOOST_TEST(r.component == ar.worst.component);
      BOOST_TEST((r.w - ar.worst.w).norm() == 0.0);
      BOOST_TEST(ar.max_inf == ar.per_component.maxCoeff());
    }
  }
}

BOOST_AUTO_TEST_CASE(never_below_its_warm_start) {
  // The experiment's argmax is a feasible candidate for its own target, so the search must
  // report at least the experiment's value whenever it covers that step.
  const DisturbanceSetup s = DisturbanceSetup::from_problem(tubecert::testing::reference_problem());
  const ExperimentResult ex = run_experiment(s);
  for (auto method : methods()) {
    AdversarialOptions opt;
    opt.method = method;
    opt.steps = ex.argmax.step + 1;
    opt.screen_samples = 2;
    opt.starts = 1;
    opt.max_iterations = 10;
    opt.pattern_max_evaluations = 100;
    opt.warm_starts = {ex.argmax.scenario};
    const AdversarialResult ar = run_adversarial(s, opt);
    BOOST_TEST(ar.max_inf >= ex.inf);
  }
}

BOOST_AUTO_TEST_CASE(first_step_search_finds_the_closed_form_maximum) {
  // Step 0 alone: w(0) = b(θᵀx0 + ξ) − (1−ω) b_ℓ1 r(0) is bilinear with its maximum
  // 0.275 + 0.05·(5/34)·5 at a vertex; a local search from the best of 16 samples must get
  // within 1e-6 of it (the objective is linear in each block of variables).
  const DisturbanceSetup s = DisturbanceSetup::from_problem(tubecert::testing::reference_problem());
  for (auto method : methods()) {
    AdversarialOptions opt;
    opt.method = method;
    opt.steps = 1;
    opt.screen_samples = 16;
    opt.starts = 2;
    const AdversarialResult ar = run_adversarial(s, opt);
    const double exact = 0.275 + 0.05 * 25.0 / 34.0;
    BOOST_TEST(ar.max_inf <= exact + 1e-15);
    BOOST_TEST(ar.max_inf >= exact - 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(ipopt_request_without_ipopt_throws) {
  if (ipopt_available()) return;
  const DisturbanceSetup s = DisturbanceSetup::from_problem(tubecert::testing::reference_problem());
  AdversarialOptions opt;
  opt.method = AdversarialOptions::Method::Ipopt;
  BOOST_CHECK_THROW(run_adversarial(s, opt), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(strictly_proper_filter)

BOOST_AUTO_TEST_CASE(all_estimators_work_with_a_strictly_proper_filter) {
  Problem p = tubecert::testing::reference_problem();
  p.filter = tubecert::testing::strictly_proper_first_order(q("0.95"));
  const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
  BOOST_TEST(s.design.filter.strictly_proper());
  const ExperimentResult ex = run_experiment(s);
  // no feedthrough: w(0) = b(θᵀx0 + ξ) − b_ℓ1 r(0), at most 0.275 + (5/34)·5 at a vertex run
  BOOST_TEST(ex.inf >= 0.275 + 25.0 / 34.0 - 1e-15);
  RandomOptions ro;
  ro.runs = 100;
  const RandomResult rr = run_random(s, ro, &ex);
  BOOST_TEST(replay(s, random_scenario(s, ro, rr.argmax_index)).inf == rr.max_inf);
  AdversarialOptions ao;
  ao.steps = 2;
  ao.screen_samples = 4;
  ao.starts = 1;
  ao.max_iterations = 10;
  ao.pattern_max_evaluations = 100;
  const AdversarialResult ar = run_adversarial(s, ao);
  BOOST_TEST(replay(s, ar.worst.scenario).inf == ar.max_inf);
  BOOST_TEST(ar.max_inf >= 0.275 + 25.0 / 34.0 - 1e-6);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(composition)

BOOST_AUTO_TEST_CASE(estimate_disturbances_runs_everything_and_flags_consistently) {
  DisturbanceOptions opt;
  opt.random.runs = 50;
  opt.adversarial.steps = 2;
  opt.adversarial.screen_samples = 4;
  opt.adversarial.starts = 1;
  opt.adversarial.max_iterations = 10;
  opt.adversarial.pattern_max_evaluations = 100;
  const DisturbanceReport rep = estimate_disturbances(tubecert::testing::reference_problem(), opt);
  BOOST_TEST(rep.has_random);
  BOOST_TEST(rep.has_adversarial);
  BOOST_TEST(rep.W.inf == Rational(11, 40));
  BOOST_TEST(rep.random_outside_experiment() == (rep.random.max_inf > rep.experiment.inf));
  BOOST_TEST(rep.adversarial_outside_experiment() == (rep.adversarial.max_inf > rep.experiment.inf));
}

BOOST_AUTO_TEST_SUITE_END()
