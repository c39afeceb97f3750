// certify::certify: every stage of the verdict in one place (certify/certify.h).
#include "tubecert/certify/certify.h"

#include <fmt/format.h>

#include "tubecert/control/controllers.h"

namespace tubecert::certify {

double StageTimer::mark(const std::string& stage) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  stages_.emplace_back(stage, s);
  return s;
}

namespace {

void append(std::vector<eval::CheckLine>& to, std::vector<eval::CheckLine> lines) {
  for (eval::CheckLine& c : lines) to.push_back(std::move(c));
}

// The proofs-check verdict as one line: no violation of a check whose premise holds.
eval::CheckLine proofs_check_line(const proofs::ProofsCheckReport& rep) {
  return {"proofs-check: every inequality of the l1 analysis (docs/method.md §2.5) on simulated runs",
          rep.violations_premise_holds == 0, false,
          fmt::format("{} scenarios, {} checks, {} violations where the premise holds ({} in all)", rep.scenarios_run,
                      rep.checks.size(), rep.violations_premise_holds, rep.violations_total)};
}

}  // namespace

Report certify(const Problem& p, const Options& o) {
  std::optional<BudgetScope> budget;  // before any work: the budget counts from the call's start
  if (o.budget) budget.emplace(*o.budget);
  Report r;
  r.problem = p;
  r.strict = o.strict;
  StageTimer stages;
  // The grid first, before minutes of work: a step too fine for the grid limit is bad input.
  r.grid = eval::make_grid(design::to_polytope(p.X), o.grid_step ? *o.grid_step : p.grid_step, o.grid);

  // The premises of the theory: the same verdicts as `bounds`.
  r.bounds = compute_bounds(p, BoundsOptions{});
  append(r.checks, eval::bounds_checks(r.bounds));
  stages.mark("bounds");
  r.design = std::make_shared<const design::Design>(design::make_design(p, o.design));
  const design::Design& d = *r.design;
  stages.mark("design");
  // Both models; one whose tube does not fit is a failing line and its tube controller does not run.
  SetBundleOptions set_options = o.sets;
  if (o.threads == 1) set_options.threads = 1;  // one thread asked for: the two models one after the other
  r.sets = design::compute_tube_sets_all(d, set_options);
  append(r.checks, eval::set_checks(r.sets));
  stages.mark("sets");

  eval::DisturbanceOptions dopt;
  dopt.run_adversarial = o.adversarial;
  r.disturbance = eval::estimate_disturbances(p, d.loop, dopt);
  append(r.checks, eval::disturbance_checks(d, r.disturbance));
  stages.mark("disturbance");

  proofs::ProofsCheckOptions popt;
  popt.threads = o.threads;
  r.proofs = proofs::run_proofs_check(p, popt);
  r.checks.push_back(proofs_check_line(r.proofs));
  stages.mark("proofs-check");

  control::ControllerOptions copt;
  copt.record = sim::RecordLevel::Summary;
  copt.exact_margins = false;  // the sweep needs verdicts; the certified filter decides them
  const control::ControllerSuite suite(d, r.sets, copt);
  r.unavailable = io::unavailable_controllers(suite);
  stages.mark("controllers");
  if (o.run_logs && !o.run_logs->empty()) {
    for (LoggedRun& run : *o.run_logs) {
      certify_logged_run(run, p, d, r.sets, suite);
      r.checks.push_back({"run log " + run.log_path, run.result && run.result->all_certificates_hold(), false,
                          io::check_run_summary(run.report())});
    }
    stages.mark("run logs");
  }

  if (o.sweep) {
    // The tube controllers whose tube fits (their runs carry the certificates, the plant input
    // u(k) ∈ U among them, and their K_H is validated), or all seven for the comparison.
    const std::vector<control::ControllerKind> kinds =
        o.sweep_all_controllers
            ? suite.available_of({control::kAllControllers.begin(), control::kAllControllers.end()})
            : suite.available_of(o.tube_controllers);
    bool any_tube = false;
    for (control::ControllerKind k : kinds) any_tube = any_tube || control::is_tube(k);
    if (any_tube || o.sweep_all_controllers) {
      eval::SweepOptions so;
      so.controllers = kinds;
      so.threads = o.threads;
      so.progress = o.progress;
      r.sweep = eval::run_sweep(suite, r.grid, so);
      stages.mark("sweep");
      r.metrics = eval::compute_metrics(*r.sweep, r.grid, r.sets, p);
      append(r.checks, eval::sweep_checks(*r.sweep, r.grid, r.metrics, kinds));
      stages.mark("metrics");
    }
  }

  if (o.trajectories && p.trajectory_x0) {
    const control::ControllerSuite exact_suite(d, r.sets);  // full records, exact margins
    const Eigen::VectorXd x0 = eval::start_inside(design::to_polytope(p.X), *p.trajectory_x0);
    for (control::ControllerKind k :
         exact_suite.available_of({control::kAllControllers.begin(), control::kAllControllers.end()}))
      r.trajectories.emplace_back(k, exact_suite.run(k, x0));
    for (const auto& [k, run] : r.trajectories)
      if (control::is_tube(k)) r.checks.push_back(eval::trajectory_check(k, run));
    stages.mark("trajectories");
  }
  r.timings = stages.stages();
  return r;
}

}  // namespace tubecert::certify
