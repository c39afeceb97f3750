// tubecert check-run FILE LOG [--model rmpc|rmpc_l1]: a trajectory recorded elsewhere (or by
// simulate --out) certified against the computed tube, with the certificates of simulate
// (docs/check-run.md). Exit 0 every certificate holds, 1 one fails (or the tube does not fit),
// 2 a bad log (the message names the file, the row and the column).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/options.h"
#include "io/text_escape.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/simulate_report.h"
#include "tubecert/certify/run_logs.h"

namespace tubecert::cli {

using certify::LoggedRun;
using certify::read_logged_run;
using certify::certify_logged_run;

namespace {

struct CheckRunArgs {
  std::string file, log, model, svg_dir;
  bool fast = false;
};

// The log as a run of simulate, for its figure: the states, the inputs and (with the nominal
// columns) x̄0*(k) at every step, so that the tube x̄0*(k) ⊕ Z is drawn as for simulate.
sim::ClosedLoopRun figure_run(const sim::RunLog& log, const sim::CheckRunResult& result) {
  sim::ClosedLoopRun run;
  run.x0 = log.x.front();
  run.x = log.x;
  run.u = log.u;
  run.v = log.v;
  run.completed = true;  // the log ran as far as it goes
  run.feasible = result.feasible;
  run.feasible_outer = result.feasible_outer;
  run.violation = result.violation;
  run.violation_outer = result.violation_outer;
  run.certificates = result.certificates;
  if (!log.has_nominal()) return run;  // no plans: no tube to draw (nor to list in the legend)
  for (std::size_t k = 0; k < log.steps(); ++k) {
    sim::StepRecord s;
    s.k = static_cast<int>(log.k[k]);
    s.x = log.x[k];
    s.u = log.u[k];
    s.v = log.v[k];
    s.has_plan = true;
    s.x0_star = log.xbar[k];
    run.steps.push_back(std::move(s));
  }
  return run;
}

std::function<int(const GlobalOptions&)> setup_check_run(CLI::App& app) {
  auto a = std::make_shared<CheckRunArgs>();
  CLI::App* sub = app.add_subcommand(
      "check-run",
      "Certify a run recorded elsewhere (a log: CSV with a header row, or JSON; docs/check-run.md) against the tube "
      "of a model, with the trajectory certificates of simulate in exact arithmetic: x(k) in X, u(k) in U, v(k) in V, "
      "w(k) in W (the premise), and with the nominal columns x(k) - xbar(k) in Z, xbar(k) in X_bar and the tube's "
      "claim; without them x(0) in K_H and what recursive feasibility gives for the log's start. Exit 0 every "
      "certificate holds, 1 one fails, 2 a bad log (the message names the file, the row and the column).");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  sub->add_option("log", a->log, "Run log (CSV or JSON, docs/check-run.md)")->required();
  sub->add_option("--model", a->model,
                  "The tube model: rmpc (B = b, W) or rmpc_l1 (B = b_l1, W_l1) (default: the log's own '# model:' "
                  "line, else rmpc)")
      ->check(one_of({"rmpc", "rmpc_l1"}));
  sub->add_option("--svg", a->svg_dir,
                  "Write the figure check-run.svg into DIR (2-D problems): X, X_bar, the logged trajectory and, with the "
                  "nominal columns, the tube xbar(k) + Z, drawn as simulate draws its runs");
  sub->add_flag("--fast", a->fast,
                "Decide each membership by the certified floating-point filter first, exactly only where it cannot "
                "(the same verdicts; the margins are then estimates, marked ~; what certify --run does): for long logs");
  return [a](const GlobalOptions& g) {
    const Problem p = io::load_problem(a->file);
    require_planar_for_svg(p, a->svg_dir);
    LoggedRun run = read_logged_run(p, a->log, a->model);  // a bad log fails before any set is computed
    const design::Design d = design::make_design(p, design_options(g));
    const design::ModelSets sets = design::compute_tube_sets_all(d, set_bundle_options(g));
    control::ControllerOptions copt;
    copt.exact_margins = !a->fast;  // by default exact margins at every step, as simulate
    const control::ControllerSuite suite(d, sets, copt);
    certify_logged_run(run, p, d, sets, suite);
    const io::CheckRunReport r = run.report();
    const std::string json = io::check_run_report_json(p, r) + "\n";
    write_result(g, "check-run.json", json);
    if (!a->svg_dir.empty() && run.result) {
      const control::ControllerKind kind =
          run.model == "rmpc_l1" ? control::ControllerKind::RmpcL1 : control::ControllerKind::Rmpc;
      g.outputs->stage(std::filesystem::path(a->svg_dir) / "check-run.svg",
                       io::simulate_figure_svg(d, sets, {{kind, figure_run(run.file.log, *run.result)}}), "--svg");
    }
    std::cout << (g.json ? json : io::check_run_report_text(p, r));
    if (!run.result) {
      std::cerr << "tubecert: finding: " << io::text_escape(a->file) << ": model " << run.model
                << ": the tube does not fit, so the log cannot be certified against it: " << run.finding << "\n";
      return int(kCertificateFailed);
    }
    return run.result->all_certificates_hold() ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("check-run", setup_check_run);
}  // namespace tubecert::cli
