// tubecert certify FILE: the CI entry point (docs/evaluation.md "certify"). One line per
// check; exit 0 only if all hold (1 a check failed, 2 bad input, 3 internal error).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/evaluation.h"
#include "cli/options.h"
#include "tubecert/certify/certify.h"
#include "tubecert/io/problem_file.h"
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
    const Problem p = io::load_problem(a->file);
    certify::Options o;
    o.grid_step = a->sweep.step(p);
    o.grid = a->sweep.grid_options();
    // The run logs first: a bad log is bad input before any work (certify() checks the grid
    // before its first stage).
    std::vector<certify::LoggedRun> logged;
    for (const std::string& f : a->runs) logged.push_back(certify::read_logged_run(p, f, a->run_model));
    o.design = design_options(g);
    o.sets = set_bundle_options(g);
    o.adversarial = !a->no_adversarial;
    o.sweep = !a->no_sweep;
    o.strict = a->strict;
    o.threads = a->sweep.threads_within(g);
    o.run_logs = &logged;
    o.progress = progress_bar("certify: sweep of the tube controllers");
    const certify::Report rep = certify::certify(p, o);
    const std::vector<io::CheckLine>& lines = rep.checks;
    const bool pass = rep.passed();
    nlohmann::json j;
    io::put_envelope(j, "certify", p);
    j["strict"] = a->strict;
    j["passed"] = pass;
    j["checks"] = checks_json(lines);
    j["timings"] = timings_json(rep.timings);
    const std::string json = io::dump_json(j, 2) + "\n";
    write_result(g, "certify.json", json);
    if (g.json) {
      std::cout << json;
    } else {
      for (const io::CheckLine& c : lines) std::cout << fmt::format("{:<8} {}: {}\n", status_word(c), c.name, c.detail);
      std::cout << fmt::format("certify {}: {} checks, {} failed, {} findings{}; ", pass ? "PASSED" : "FAILED", lines.size(),
                               eval::count_failed(lines), eval::count_findings(lines),
                               a->strict ? " (--strict: findings fail)" : " (findings fail only with --strict)");
      for (const auto& [stage, s] : rep.timings) std::cout << fmt::format("{} {:.2f} s ", stage, s);
      std::cout << "\n";
    }
    return pass ? int(kOk) : int(kCertificateFailed);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("certify", setup_certify);
}  // namespace tubecert::cli
