// The proof checker's simulation and evaluation loop; see proofs_check/engine.h.
#include "proofs_check/engine.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tubecert/adaptive/filter.h"
#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/problem.h"
#include "tubecert/sim/plant.h"
#include "tubecert/limits.h"
#include "parallel_for.h"

namespace tubecert::proofs {

namespace {

using Eigen::VectorXd;

VectorXd phi_of(const VectorXd& x) {
  VectorXd phi(x.size() + 1);
  phi.head(x.size()) = x;
  phi(x.size()) = 1.0;
  return phi;
}

template <class T>
void keep(std::vector<T>& v, std::size_t n) {
  if (v.size() > n) v.resize(n);
}

// Scenarios [begin, end) evaluated together on one thread.
struct Block {
  std::size_t begin = 0, end = 0;
};

// Consecutive blocks of kBlock scenarios (the last shorter): enough blocks to keep the threads
// busy, few enough that their results cost nothing to merge.
std::vector<Block> scenario_blocks(std::size_t count) {
  constexpr std::size_t kBlock = 16;
  std::vector<Block> out;
  for (std::size_t b = 0; b < count; b += kBlock) out.push_back({b, std::min(count, b + kBlock)});
  return out;
}

// The threads for the scenarios: ProofsCheckOptions::threads, but one when a scenario has a
// closed-loop reference policy (a caller's function, which may keep state between calls).
int scenario_threads(const std::vector<Scenario>& scenarios, const ProofsCheckOptions& opt) {
  for (const Scenario& sc : scenarios)
    if (sc.policy) return 1;
  return opt.threads;
}

}  // namespace

StepData RunRecord::step_data(int k) const {
  if (k < 0 || k >= steps()) throw std::invalid_argument("RunRecord::step_data: k out of range");
  StepData s;
  s.x = x[k];
  s.x_next = x[k + 1];
  s.x_hat = x_hat[k];
  s.x_hat_next = x_hat[k + 1];
  s.rho_hat = rho_hat[k];
  s.rho_hat_unprojected = rho_hat_unprojected[k];
  s.rho_hat_next = rho_hat[k + 1];
  s.rho = rho;
  s.u_a = u_a[k];
  return s;
}

VectorXd m5_unprojected(const Eigen::MatrixXd& A_m, const VectorXd& b, const VectorXd& x, double u_a,
                        const VectorXd& x_next, const VectorXd& rho_hat) {
  const Eigen::Index n = A_m.rows();
  if (A_m.cols() != n || b.size() != n || x.size() != n || x_next.size() != n || rho_hat.size() != n + 1)
    throw std::invalid_argument("m5_unprojected: sizes do not agree");
  const VectorXd phi = phi_of(x);
  const VectorXd d = x_next - A_m * x - b * u_a;  // (M5), same order of operations as the estimator
  const double e = (b / b.squaredNorm()).dot(d) - rho_hat.dot(phi);
  return rho_hat + phi * (e / (1.0 + x.squaredNorm()));
}

RunRecord simulate_scenario(const Problem& p, const Scenario& sc, int steps) {
  if (steps < 1) throw std::invalid_argument("simulate_scenario: steps must be at least 1");
  const Eigen::Index n = p.n();
  if (sc.theta.size() != n || sc.x0.size() != n)
    throw std::invalid_argument("simulate_scenario: theta and x0 must have size n");
  if (!sc.policy && sc.r.size() < static_cast<std::size_t>(steps) + 1)
    throw std::invalid_argument("simulate_scenario: the reference needs steps + 1 values");
  const adaptive::L1Design design = adaptive::L1Design::from_problem(p);
  const sim::Plant plant = sim::Plant::from_problem(p, sc.theta, sc.xi);
  adaptive::L1Controller ctrl(design);
  adaptive::Filter c_ref = adaptive::Filter::from_spec(p.filter);  // C of the reference system
  const double vlo = to_double(p.V.lo), vhi = to_double(p.V.hi);
  // The analysis assumes ρ ∈ Θ×Ξ and r ∈ V; a scenario outside them is API misuse.
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(sc.theta(i) >= design.rho_lo(i) && sc.theta(i) <= design.rho_hi(i)))
      throw std::invalid_argument("simulate_scenario: theta outside Theta");
  if (!(sc.xi >= design.rho_lo(n) && sc.xi <= design.rho_hi(n)))
    throw std::invalid_argument("simulate_scenario: xi outside Xi");
  if (!sc.policy)
    for (int k = 0; k <= steps; ++k)
      if (!(sc.r[k] >= vlo && sc.r[k] <= vhi))
        throw std::invalid_argument("simulate_scenario: r(" + std::to_string(k) + ") outside V");

  RunRecord run;
  run.rho.resize(n + 1);
  run.rho.head(n) = sc.theta;
  run.rho(n) = sc.xi;
  VectorXd x = sc.x0, x_ref = sc.x0;
  run.x.push_back(x);
  for (int k = 0; k <= steps; ++k) {
    double r;
    if (sc.policy) {
      r = sc.policy(k, x);
      if (!(r >= vlo && r <= vhi))
        throw std::invalid_argument("simulate_scenario: policy reference r(" + std::to_string(k) + ") = " +
                                    std::to_string(r) + " leaves V; the bounds assume r in V");
    } else {
      r = sc.r[k];
    }
    const double u = ctrl.step(x, r);  // (M3), (M5), (M6); also x̂(k) (M8), x_id(k) (M9)
    run.r.push_back(r);
    run.u_a.push_back(ctrl.u_a());
    run.x_hat.push_back(ctrl.x_hat());
    run.x_id.push_back(ctrl.x_id());
    run.rho_hat.push_back(ctrl.rho_hat());

    // The reference system of (M17), with the true θ, ξ.
    const double eta_ref = sc.theta.dot(x_ref) + sc.xi;
    const double u_ref = c_ref.step(design.k_g * r - eta_ref);
    run.x_ref.push_back(x_ref);
    run.u_ref.push_back(u_ref);
    x_ref = design.A_m * x_ref + design.b * (u_ref + eta_ref);

    const VectorXd x_next = plant.next(x, u);  // (M1)
    const bool ok = x_next.allFinite() && x_ref.allFinite() && ctrl.x_hat().allFinite() && std::isfinite(u_ref);
    if (!ok) {
      run.finite = false;
      break;
    }
    if (k < steps) run.rho_hat_unprojected.push_back(m5_unprojected(design.A_m, design.b, x, ctrl.u_a(), x_next, ctrl.rho_hat()));
    run.x.push_back(x_next);
    x = x_next;
  }
  // Keep only complete transitions: T transitions need T+1 controller entries and T+2 states.
  std::size_t T = run.rho_hat_unprojected.size();
  T = std::min({T, run.rho_hat.size() ? run.rho_hat.size() - 1 : 0, run.x.size() >= 2 ? run.x.size() - 2 : 0});
  keep(run.rho_hat_unprojected, T);
  for (auto* v : {&run.x_hat, &run.x_id, &run.x_ref, &run.rho_hat}) keep(*v, T + 1);
  for (auto* v : {&run.r, &run.u_a, &run.u_ref}) keep(*v, T + 1);
  keep(run.x, T + 2);
  return run;
}

void check_run(const RunRecord& run, const AnalysisQuantities& q, const CheckOptions& opt, int sid,
               std::vector<CheckResult>& res) {
  if (res.size() != static_cast<std::size_t>(CheckId::kCount))
    throw std::invalid_argument("check_run: results must come from make_check_results");
  const int cap = opt.max_recorded_violations;
  auto R = [&](CheckId id) -> CheckResult& { return res[static_cast<int>(id)]; };
  auto add = [&](CheckId id, const Evaluation& e, int k) {
    CheckResult& r = R(id);
    if (r.evaluable) r.add(e, sid, k, cap);
  };
  const int T = run.steps();
  for (int k = 0; k < T; ++k) {
    const StepData s = run.step_data(k);
    add(CheckId::kPredictorErrorRecursion, predictor_error_recursion(q, s), k);
    add(CheckId::kEstimatorUpdate, estimator_update(q, s), k);
    if (projection_clips(q, s)) add(CheckId::kProjectionNonexpansive, projection_nonexpansive(s), k);
    add(CheckId::kEstimatorDecreaseUnprojected, estimator_decrease_unprojected(q, s), k);
    add(CheckId::kEstimatorDecreaseProjected, estimator_decrease_projected(q, s), k);
    add(CheckId::kLemma1, lemma1(q, s), k);
    if (q.gamma0) add(CheckId::kCompositeDecrease, composite_decrease(q, s), k);
  }
  for (int k = 0; k <= T; ++k) {
    const VectorXd& x = run.x[k];
    if (q.gamma0) {
      add(CheckId::kLemma2, lemma2(q, x, run.x_hat[k]), k);
      add(CheckId::kLyapunovLevel, lyapunov_level(q, x, run.x_hat[k], run.rho_hat[k], run.rho), k);
      add(CheckId::kPredictorErrorBound, norm_bound(run.x_hat[k] - x, *q.gamma0), k);
      add(CheckId::kPredictorStateBound, norm_bound(run.x_hat[k], *q.xhat_bound), k);
      add(CheckId::kReferenceStateError, norm_bound(run.x_ref[k] - x, *q.gamma1), k);
      add(CheckId::kReferenceInputError, norm_bound(VectorXd::Constant(1, run.u_ref[k] - run.u_a[k]), *q.gamma2), k);
      add(CheckId::kModelingError, norm_bound(run.x_id[k] - x, *q.modeling_error_bound), k);
    }
    if (q.x_ref_bound) add(CheckId::kReferenceStateBound, norm_bound(run.x_ref[k], *q.x_ref_bound), k);
  }
}

ProofsCheckReport run_proofs_check(const Problem& p, const ProofsCheckOptions& opt) {
  opt.checks.validate();
  opt.scenarios.validate();
  const TheoremBounds bounds = compute_bounds(p, opt.bounds);
  AnalysisQuantities q = analysis_quantities(p, bounds, opt.gamma0);
  std::vector<Scenario> scenarios = make_scenarios(p, opt.scenarios);
  if (!q.gamma0 && q.c1 && q.c2 && opt.observed_gamma0_fallback) {
    // No γ0* exists: evaluate the rest of the chain at the smallest γ0 the runs allow.
    const std::vector<Block> blocks = scenario_blocks(scenarios.size());
    std::vector<double> block_sup(blocks.size(), 0.0);
    detail::parallel_for(static_cast<int>(blocks.size()), scenario_threads(scenarios, opt), [&](int b) {
      const Block& bl = blocks[static_cast<std::size_t>(b)];
      double& sup = block_sup[static_cast<std::size_t>(b)];
      for (std::size_t i = bl.begin; i < bl.end; ++i) {
        const RunRecord run = simulate_scenario(p, scenarios[i], opt.scenarios.steps);
        for (std::size_t k = 0; k < run.x_hat.size(); ++k)
          sup = std::max(sup, (run.x_hat[k] - run.x[k]).cwiseAbs().maxCoeff());
      }
    });
    double sup = 0.0;
    for (const double s : block_sup) sup = std::max(sup, s);
    if (sup > 0.0 && std::isfinite(sup)) {
      const std::string why = q.gamma0_source;
      set_gamma0(q, sup);
      q.gamma0_source = "observed sup ||x~|| over all scenarios (" + why + ")";
    }
  }
  return run_proofs_check(p, q, scenarios, opt);
}

ProofsCheckReport run_proofs_check(const Problem& p, const AnalysisQuantities& q,
                                   const std::vector<Scenario>& scenarios, const ProofsCheckOptions& opt) {
  opt.checks.validate();
  ProofsCheckReport rep;
  rep.problem_name = p.name;
  rep.problem_file = p.source_file;
  rep.seed = opt.scenarios.seed;
  rep.steps = opt.scenarios.steps;
  rep.scenario_options = opt.scenarios;
  rep.gamma0_given = opt.gamma0;
  rep.scenarios_total = static_cast<int>(scenarios.size());
  rep.quantities = q;
  rep.checks = make_check_results(q, opt.checks);
  if (opt.only_scenario && (*opt.only_scenario < 0 || *opt.only_scenario >= rep.scenarios_total))
    throw std::invalid_argument("only_scenario " + std::to_string(*opt.only_scenario) + " is not in 0.." +
                                std::to_string(rep.scenarios_total - 1));
  // Constants: the Lyapunov equation (M11), once.
  rep.checks[static_cast<int>(CheckId::kLyapunovEquation)].add(lyapunov_equation(q), -1, -1,
                                                               opt.checks.max_recorded_violations);
  for (const Scenario& sc : scenarios) rep.scenario_labels.push_back(sc.label());
  // Blocks of scenarios in parallel, each into results of its own, merged in scenario order:
  // the same report as one loop over the scenarios (CheckResult::merge of consecutive runs is
  // their sequential accounting), for any number of threads.
  const std::vector<Block> blocks = scenario_blocks(scenarios.size());
  struct BlockResult {
    std::vector<CheckResult> checks;
    int run = 0, nonfinite = 0;
  };
  std::vector<BlockResult> results(blocks.size());
  detail::parallel_for(static_cast<int>(blocks.size()), scenario_threads(scenarios, opt), [&](int b) {
    const Block& bl = blocks[static_cast<std::size_t>(b)];
    BlockResult& out = results[static_cast<std::size_t>(b)];
    out.checks = make_check_results(q, opt.checks);
    for (std::size_t i = bl.begin; i < bl.end; ++i) {
      const Scenario& sc = scenarios[i];
      if (opt.only_scenario && sc.id != *opt.only_scenario) continue;
      if (time_limit_reached())
        check_time_limit("proofs-check at scenario " + std::to_string(sc.id) + " of " +
                         std::to_string(rep.scenarios_total));
      const RunRecord run = simulate_scenario(p, sc, opt.scenarios.steps);
      if (!run.finite) ++out.nonfinite;
      check_run(run, q, opt.checks, sc.id, out.checks);
      ++out.run;
    }
  });
  for (const BlockResult& br : results) {
    for (std::size_t c = 0; c < rep.checks.size(); ++c)
      rep.checks[c].merge(br.checks[c], opt.checks.max_recorded_violations);
    rep.scenarios_run += br.run;
    rep.nonfinite_runs += br.nonfinite;
  }
  for (const CheckResult& c : rep.checks) {
    rep.violations_total += c.violations;
    if (c.premise_holds) rep.violations_premise_holds += c.violations;
  }
  return rep;
}

}  // namespace tubecert::proofs
