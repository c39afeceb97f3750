// tubecert certify FILE: the CI entry point (docs/evaluation.md "certify"). One line per
// check; exit 0 only if all hold (1 a check failed, 2 bad input, 3 internal error).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/check_run.h"
#include "cli/command.h"
#include "cli/evaluation.h"
#include "cli/options.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/proofs_check/engine.h"
#include "io/json_envelope.h"
#include "io/json_util.h"

namespace tubecert::cli {
namespace {

struct CertifyArgs {
  std::string file;
  SweepArgs sweep;
  bool strict = false;
  bool no_adversarial = false;
  bool no_sweep = false;
  std::vector<std::string> runs;  // --run FILE: run logs certified like check-run
  std::string run_model;          // --run-model (default: each log's own, else rmpc)
};

std::string status_word(const io::CheckLine& c) { return c.holds ? "PASS" : c.finding_only ? "FINDING" : "FAIL"; }

}  // namespace

namespace {

std::function<int(const GlobalOptions&)> setup_certify(CLI::App& app) {
  auto a = std::make_shared<CertifyArgs>();
  CLI::App* sub = app.add_subcommand(
      "certify",
      "The CI entry point: the exact set certificates of both tube models, the disturbance sets against the (M21b) "
      "experiment and the stronger estimators, proofs-check, the premises of the l1 theory (lambda_theta < 1, A2), and "
      "the trajectory certificates (the plant input u(k) in U among them) and validation of RMPC and RMPC-L1 on the "
      "problem's grid (a model whose tube does not fit is a failed check; the other still runs). One line per check; exit 0 only if every check holds (1 a check failed, 2 bad input, "
      "3 internal error). The random and adversarial estimators are findings that fail only with --strict.");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  a->sweep.add_to(sub);
  sub->add_flag("--strict", a->strict, "Also fail when a stronger W_l1 estimator finds an error outside W_l1");
  sub->add_flag("--no-adversarial", a->no_adversarial, "Skip the adversarial W_l1 search (the slowest check)");
  sub->add_flag("--no-sweep", a->no_sweep, "Skip the grid sweep of the tube controllers");
  sub->add_option("--run", a->runs,
                  "A run log (CSV or JSON, docs/check-run.md) to certify as check-run does; one check line per log, "
                  "failing when a certificate of the log fails (repeatable)");
  sub->add_option("--run-model", a->run_model,
                  "The tube model of the --run logs: rmpc or rmpc_l1 (default: each log's own '# model:', else rmpc)")
      ->check(one_of({"rmpc", "rmpc_l1"}));
  return [a](const GlobalOptions& g) {
    StageTimer timer;
    const Problem p = io::load_problem(a->file);
    const Rational step = a->sweep.step(p);
    // The grid now, before minutes of work: a step too fine for the grid limit is bad input.
    const eval::Grid grid = eval::make_grid(design::to_polytope(p.X), step, a->sweep.grid_options());
    // The run logs too: a bad log is bad input before any work.
    std::vector<LoggedRun> logged;
    for (const std::string& f : a->runs) logged.push_back(read_logged_run(p, f, a->run_model));
    // The premises of the theory: the same verdicts as `bounds` and `reproduce`.
    std::vector<io::CheckLine> lines = bounds_checks(compute_bounds(p, BoundsOptions{}));
    timer.mark("bounds");
    const design::Design d = design::make_design(p, design_options(g));
    timer.mark("design");
    // Both models; one whose tube does not fit is a failing line and its tube controller does not run.
    const std::vector<design::TubeSets> sets = design::compute_tube_sets_all(d, set_bundle_options(g));
    for (io::CheckLine& c : set_checks(sets)) lines.push_back(std::move(c));
    timer.mark("sets");

    eval::DisturbanceOptions dopt;
    dopt.run_adversarial = !a->no_adversarial;
    const eval::DisturbanceReport dist = eval::estimate_disturbances(p, d.loop, dopt);
    for (io::CheckLine& c : disturbance_checks(d, dist)) lines.push_back(std::move(c));
    timer.mark("disturbance");

    const proofs::ProofsCheckReport rep = proofs::run_proofs_check(p);
    for (io::CheckLine& c : proofs_check_lines(rep)) lines.push_back(std::move(c));
    timer.mark("proofs-check");

    control::ControllerOptions copt;
    copt.record = sim::RecordLevel::Summary;
    copt.exact_margins = false;
    const control::ControllerSuite suite(d, sets, copt);
    // The tube controllers whose tube fits: their runs from the grid (certificates, the plant
    // input u(k) ∈ U among them) and the validation of their K_H.
    const std::vector<control::ControllerKind> tubes =
        suite.available_of({control::ControllerKind::Rmpc, control::ControllerKind::RmpcL1});
    for (LoggedRun& run : logged) {
      certify_logged_run(run, p, d, sets, suite);
      lines.push_back({"run log " + run.log_path, run.result && run.result->all_certificates_hold(), false,
                       io::check_run_summary(run.report())});
    }
    if (!logged.empty()) timer.mark("run logs");
    if (!a->no_sweep && !tubes.empty()) {
      eval::SweepOptions so;
      so.controllers = tubes;
      so.threads = a->sweep.threads_within(g);
      so.progress = progress_bar(tubes.size() == 2 ? "certify: sweep RMPC, RMPC-L1"
                                                   : std::string("certify: sweep ") + control::name(tubes[0]));
      const eval::SweepResult r = eval::run_sweep(suite, grid, so);
      const eval::Metrics m = eval::compute_metrics(r, grid, sets, p);
      for (io::CheckLine& c : sweep_checks(r, grid, m, so.controllers)) lines.push_back(std::move(c));
      timer.mark("sweep");
    }

    bool pass = true;
    for (const io::CheckLine& c : lines) pass = pass && (c.holds || (c.finding_only && !a->strict));
    nlohmann::json j;
    io::put_envelope(j, "certify", p);
    j["strict"] = a->strict;
    j["passed"] = pass;
    j["checks"] = nlohmann::json::parse(checks_json_text(lines));
    j["timings"] = nlohmann::json::parse(timings_json_text(timer.stages()));
    const std::string json = io::dump_json(j, 2) + "\n";
    write_result(g, "certify.json", json);
    if (g.json) {
      std::cout << json;
    } else {
      for (const io::CheckLine& c : lines) std::cout << fmt::format("{:<8} {}: {}\n", status_word(c), c.name, c.detail);
      std::size_t failed = 0, findings = 0;
      for (const io::CheckLine& c : lines) (c.holds ? failed : c.finding_only ? findings : failed) += !c.holds;
      std::cout << fmt::format("certify {}: {} checks, {} failed, {} findings{}; ", pass ? "PASSED" : "FAILED", lines.size(),
                               failed, findings, a->strict ? " (--strict: findings fail)" : " (findings fail only with --strict)");
      for (const auto& [stage, s] : timer.stages()) std::cout << fmt::format("{} {:.2f} s ", stage, s);
      std::cout << "\n";
    }
    return pass ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("certify", setup_certify);
}  // namespace tubecert::cli
