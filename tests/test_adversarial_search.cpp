// The adversarial search's own machinery (src/eval/disturbance_gradient.cpp): the exact
// gradient through the ℓ1 loop against central differences and against simulate_scenario,
// the projected L-BFGS maximiser on problems with known maximisers, and the search as a
// whole: the same result on 1 and 2 threads, the time limit, the convergence counts, and the
// cross-check against Ipopt on the reference example (the new search must find at least
// Ipopt's maxima in every component of W_l1 and of E_u).
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "eval/disturbance_internal.h"
#include "test_adaptive_problems.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/limits.h"

using namespace tubecert;
using namespace tubecert::eval;
using tubecert::testing::q;
using tubecert::testing::qvec;

namespace {

// A general-polytope X (a triangle), asymmetric Θ, Ξ, a b with a negative component.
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
  return p;
}

Problem example(const char* name) { return io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + name); }

// A point strictly inside the box of target step k, from a fixed pseudo-random sequence.
std::vector<double> interior_point(const DisturbanceSetup& s, int k, std::uint64_t seed) {
  auto rng = detail::SplitMix64::stream(seed, 7);
  const Eigen::Index n = s.n();
  std::vector<double> z(2 * n + 2 + k);
  auto pick = [&](double lo, double hi) { return lo + (hi - lo) * (0.05 + 0.9 * rng.uniform01()); };
  for (Eigen::Index j = 0; j < n; ++j) z[j] = pick(s.theta_lo(j), s.theta_hi(j));
  z[n] = pick(s.xi_lo, s.xi_hi);
  // x0 inside X: a convex combination of its vertices, pulled towards their centroid.
  const Eigen::VectorXd c = s.X_vertices.colwise().mean().transpose();
  const Eigen::VectorXd v = s.X_vertices.row(static_cast<Eigen::Index>(rng.next() % s.X_vertices.rows())).transpose();
  const Eigen::VectorXd x0 = c + 0.6 * rng.uniform01() * (v - c);
  for (Eigen::Index j = 0; j < n; ++j) z[n + 1 + j] = x0(j);
  for (int t = 0; t <= k; ++t) z[2 * n + 1 + t] = pick(s.r_lo, s.r_hi);
  return z;
}

Scenario scenario_of(const DisturbanceSetup& s, const std::vector<double>& z, int k) {
  const Eigen::Index n = s.n();
  Scenario sc;
  sc.theta = Eigen::Map<const Eigen::VectorXd>(z.data(), n);
  sc.xi = z[n];
  sc.x0 = Eigen::Map<const Eigen::VectorXd>(z.data() + n + 1, n);
  sc.r.assign(z.begin() + 2 * n + 1, z.begin() + 2 * n + 2 + k);
  return sc;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(loop_gradient)

BOOST_AUTO_TEST_CASE(value_agrees_with_simulate_scenario_and_gradient_with_central_differences) {
  Problem sp = tubecert::testing::reference_problem();
  sp.filter = tubecert::testing::strictly_proper_first_order(q("0.95"));
  const std::vector<Problem> problems{tubecert::testing::reference_problem(), sp, triangle_problem(),
                                      example("pendulum.yaml"), example("stabilised_km.yaml"),
                                      example("three_state.yaml")};
  int checked = 0, kinked = 0;
  for (const Problem& p : problems) {
    const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
    const Eigen::Index n = s.n();
    for (int k : {0, 1, 4, 11}) {
      detail::LoopGradient G(s, k);
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const std::vector<double> z = interior_point(s, k, seed + 100 * static_cast<std::uint64_t>(k));
        const sim::L1Run run = simulate_scenario(s, scenario_of(s, z, k));
        for (int i = 0; i <= n; ++i)
          for (double sign : {1.0, -1.0}) {
            std::vector<double> g(G.dim());
            const double f = G.evaluate(z.data(), i, sign, g.data());
            const double ref = sign * (i < n ? run.w[k](i) : input_error(run, k, s.design.k_g));
            BOOST_TEST(std::abs(f - ref) <= 1e-12 * (1 + std::abs(ref)));
            BOOST_TEST(G.evaluate(z.data(), i, sign, nullptr) == f);  // the gradient does not change the value
            // Reverse mode against forward sensitivities (two derivations of the same derivative).
            std::vector<double> gf(G.dim());
            BOOST_TEST(G.evaluate_forward(z.data(), i, sign, gf.data()) == f);
            double gscale = 1e-300, gdiff = 0;
            for (Eigen::Index j = 0; j < G.dim(); ++j) {
              gscale = std::max(gscale, std::abs(gf[j]));
              gdiff = std::max(gdiff, std::abs(gf[j] - g[j]));
            }
            BOOST_TEST(gdiff <= 1e-10 * gscale);
            // Central differences with a step of 1e-6 of each variable's interval width.
            std::vector<double> zp = z;
            double worst = 0, scale = 1e-12;
            for (Eigen::Index j = 0; j < G.dim(); ++j) {
              const double width = j < n              ? s.theta_hi(j) - s.theta_lo(j)
                                   : j == n           ? s.xi_hi - s.xi_lo
                                   : j < 2 * n + 1    ? s.X_hi(j - n - 1) - s.X_lo(j - n - 1)
                                                      : s.r_hi - s.r_lo;
              const double h = 1e-6 * width;
              if (!(h > 0)) continue;
              zp[j] = z[j] + h;
              const double fp = G.evaluate(zp.data(), i, sign, nullptr);
              zp[j] = z[j] - h;
              const double fm = G.evaluate(zp.data(), i, sign, nullptr);
              zp[j] = z[j];
              const double fd = (fp - fm) / (2 * h);
              worst = std::max(worst, std::abs(fd - g[j]) * width);
              scale = std::max(scale, std::abs(g[j]) * width);
            }
            // A clip of Π between z − h and z + h makes the difference quotient disagree;
            // such points are counted, and must be rare.
            if (worst > 1e-5 * scale) ++kinked;
            ++checked;
          }
      }
    }
  }
  BOOST_TEST_MESSAGE(checked << " gradients checked, " << kinked << " across a kink");
  BOOST_TEST(checked > 400);
  BOOST_TEST(kinked <= checked / 50);
}

BOOST_AUTO_TEST_CASE(a_wrong_gradient_is_detected) {
  // The comparison above can fail: a derivative off by 1 % disagrees with the difference quotient.
  const DisturbanceSetup s = DisturbanceSetup::from_problem(tubecert::testing::reference_problem());
  detail::LoopGradient G(s, 3);
  const std::vector<double> z = interior_point(s, 3, 5);
  std::vector<double> g(G.dim());
  G.evaluate(z.data(), 0, 1.0, g.data());
  const Eigen::Index j = s.n() + 1;  // x0(0)
  std::vector<double> zp = z;
  const double h = 1e-6 * (s.X_hi(0) - s.X_lo(0));
  zp[j] += h;
  const double fp = G.evaluate(zp.data(), 0, 1.0, nullptr);
  zp[j] -= 2 * h;
  const double fm = G.evaluate(zp.data(), 0, 1.0, nullptr);
  const double fd = (fp - fm) / (2 * h);
  BOOST_TEST(std::abs(g[j]) > 1e-3);
  BOOST_TEST(std::abs(fd - g[j]) <= 1e-5 * std::abs(g[j]));
  BOOST_TEST(std::abs(fd - 1.01 * g[j]) > 1e-5 * std::abs(g[j]));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(projected_lbfgs)

BOOST_AUTO_TEST_CASE(finds_the_box_maximiser_of_a_concave_quadratic) {
  // f(z) = −Σ a_j (z_j − c_j)² − 0.3 (z_0 − c_0)(z_1 − c_1) on [0, 1]×[−2, 2]×[0, 0]×[−1, 1]: the
  // third variable is fixed; c_0 lies outside the box (the maximiser is on z_0 = 1).
  const std::vector<double> lo{0, -2, 0, -1}, hi{1, 2, 0, 1}, c{1.7, 0.4, 3.0, -0.25}, a{1, 2, 1, 5};
  const detail::ValueGradient f = [&](const std::vector<double>& z, std::vector<double>* g) {
    double v = -0.3 * (z[0] - c[0]) * (z[1] - c[1]);
    for (std::size_t j = 0; j < 4; ++j) v -= a[j] * (z[j] - c[j]) * (z[j] - c[j]);
    if (g) {
      for (std::size_t j = 0; j < 4; ++j) (*g)[j] = -2 * a[j] * (z[j] - c[j]);
      (*g)[0] -= 0.3 * (z[1] - c[1]);
      (*g)[1] -= 0.3 * (z[0] - c[0]);
    }
    return v;
  };
  const detail::Projection P = [](std::vector<double> z) { return z; };
  detail::LbfgsOptions o;
  o.max_iterations = 100;
  const detail::LbfgsResult r = detail::maximize_projected_lbfgs(f, P, lo, hi, {0.5, -1.5, 0, 0.9}, o);
  BOOST_TEST(r.converged);
  BOOST_TEST(r.z[0] == 1.0);
  BOOST_TEST(r.z[2] == 0.0);
  // With z_0 = 1 on its bound: ∂f/∂z_1 = −4(z_1 − 0.4) − 0.3(1 − 1.7) = 0.
  BOOST_TEST(std::abs(r.z[1] - (0.4 + 0.3 * 0.7 / 4)) <= 1e-6);
  BOOST_TEST(std::abs(r.z[3] + 0.25) <= 1e-6);
}

BOOST_AUTO_TEST_CASE(climbs_a_curved_valley) {
  // −Rosenbrock on [−2, 2]²: maximiser (1, 1); steepest ascent alone would not get there in 200 steps.
  const detail::ValueGradient f = [](const std::vector<double>& z, std::vector<double>* g) {
    const double a = 1 - z[0], b = z[1] - z[0] * z[0];
    if (g) {
      (*g)[0] = 2 * a + 400 * z[0] * b;
      (*g)[1] = -200 * b;
    }
    return -(a * a + 100 * b * b);
  };
  const detail::Projection P = [](std::vector<double> z) { return z; };
  detail::LbfgsOptions o;
  o.max_iterations = 200;
  const detail::LbfgsResult r = detail::maximize_projected_lbfgs(f, P, {-2, -2}, {2, 2}, {-1.2, 1}, o);
  BOOST_TEST(std::abs(r.z[0] - 1) <= 1e-4);
  BOOST_TEST(std::abs(r.z[1] - 1) <= 1e-4);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(search)

namespace {
AdversarialOptions small_options() {
  AdversarialOptions o;
  o.steps = 6;
  o.screen_samples = 8;
  o.starts = 2;
  return o;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_result_does_not_depend_on_the_number_of_threads) {
  for (const Problem& p : {tubecert::testing::reference_problem(), triangle_problem(), example("pendulum.yaml")}) {
    const DisturbanceSetup s = DisturbanceSetup::from_problem(p);
    AdversarialOptions o = small_options();
    o.threads = 1;
    const AdversarialResult a = run_adversarial(s, o);
    o.threads = 2;
    const AdversarialResult b = run_adversarial(s, o);
    BOOST_TEST(a.method == "projected-lbfgs");
    BOOST_TEST(a.threads == 1);
    BOOST_TEST(a.max_inf == b.max_inf);
    BOOST_TEST((a.per_component - b.per_component).norm() == 0.0);
    BOOST_TEST((a.lo - b.lo).norm() == 0.0);
    BOOST_TEST((a.hi - b.hi).norm() == 0.0);
    BOOST_TEST((a.max_inf_per_step - b.max_inf_per_step).norm() == 0.0);
    BOOST_TEST(a.e_u.lo == b.e_u.lo);
    BOOST_TEST(a.e_u.hi == b.e_u.hi);
    BOOST_TEST(a.evaluations == b.evaluations);
    BOOST_TEST(a.solver_converged == b.solver_converged);
    BOOST_TEST((a.worst.scenario.x0 - b.worst.scenario.x0).norm() == 0.0);
    BOOST_TEST(a.worst.scenario.r == b.worst.scenario.r);
    // Every local search is counted once, converged or not.
    BOOST_TEST(a.local_searches == a.targets * o.starts);
    BOOST_TEST(a.solver_converged + a.solver_other == a.local_searches);
    BOOST_TEST(a.solver_converged > 0);
  }
}

BOOST_AUTO_TEST_CASE(the_time_limit_stops_the_parallel_search) {
  struct TimeGuard {
    ~TimeGuard() { set_time_limit(0); }
  } guard;
  const DisturbanceSetup s = DisturbanceSetup::from_problem(example("pendulum.yaml"));
  set_time_limit(1e-6);
  BOOST_CHECK_THROW(run_adversarial(s, small_options()), LimitError);
  set_time_limit(0);
  BOOST_CHECK_NO_THROW(run_adversarial(s, small_options()));
}

BOOST_AUTO_TEST_CASE(at_least_ipopts_maxima_on_the_reference_example) {
  // The cross-check: both methods from the same candidates (the defaults of `tubecert
  // disturbance`, with the experiment's and the random estimate's warm starts). Every
  // component of W_l1 (signed lo/hi) and E_u found by the projected L-BFGS search must be at
  // least Ipopt's, exactly (no tolerance: both values are re-simulations of reported inputs).
  if (!ipopt_available()) return;
  const Problem p = example("reference.yaml");
  DisturbanceOptions base;
  base.adversarial.method = AdversarialOptions::Method::QuasiNewton;
  const DisturbanceReport qn = estimate_disturbances(p, base);
  base.adversarial.method = AdversarialOptions::Method::Ipopt;
  const DisturbanceReport ip = estimate_disturbances(p, base);
  const AdversarialResult& a = qn.adversarial;
  const AdversarialResult& b = ip.adversarial;
  BOOST_TEST(a.method == "projected-lbfgs");
  BOOST_TEST(b.method == "ipopt");
  BOOST_TEST(a.local_searches == 4 * b.local_searches);  // 8 starts per target against Ipopt's 2
  for (Eigen::Index i = 0; i < a.per_component.size(); ++i) {
    BOOST_TEST(a.per_component(i) >= b.per_component(i));
    BOOST_TEST(a.hi(i) >= b.hi(i));
    BOOST_TEST(a.lo(i) <= b.lo(i));
  }
  BOOST_TEST(a.max_inf >= b.max_inf);
  BOOST_TEST(a.e_u.hi >= b.e_u.hi);
  BOOST_TEST(a.e_u.lo <= b.e_u.lo);
  // Also step by step (the largest ‖w(k)‖∞ found at each k).
  BOOST_TEST(a.max_inf_per_step.size() == b.max_inf_per_step.size());
  for (Eigen::Index k = 0; k < a.max_inf_per_step.size(); ++k) BOOST_TEST(a.max_inf_per_step(k) >= b.max_inf_per_step(k));
  for (Eigen::Index k = 0; k < a.max_inf_per_step.size(); ++k)
    BOOST_TEST_MESSAGE("k = " << k << ": " << a.max_inf_per_step(k) << " vs Ipopt " << b.max_inf_per_step(k));
  BOOST_TEST_MESSAGE("E_u: [" << a.e_u.lo << ", " << a.e_u.hi << "] vs Ipopt [" << b.e_u.lo << ", " << b.e_u.hi << "]");
}

BOOST_AUTO_TEST_SUITE_END()
