// tubecert proofs-check FILE: every inequality of the ℓ1 analysis evaluated on simulated runs
// (docs/proofs-check.md). Exit status 1 when a check whose premise holds is violated.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli/command.h"
#include "cli/options.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/proofs_check/engine.h"
#include "tubecert/proofs_check/report.h"

namespace tubecert::cli {
namespace {

struct ProofsArgs {
  std::string file;
  proofs::ProofsCheckOptions opt;
  double gamma0 = 0;
  int scenario = -1;
};

std::function<int(const GlobalOptions&)> setup_proofs_check(CLI::App& app) {
  auto a = std::make_shared<ProofsArgs>();
  proofs::ScenarioOptions& so = a->opt.scenarios;
  proofs::CheckOptions& co = a->opt.checks;
  CLI::App* sub = app.add_subcommand(
      "proofs-check",
      "Simulate the l1 loop over scenarios (vertices and random points of Theta x Xi and X, step and random "
      "references) and evaluate every inequality of the l1 analysis (docs/method.md §2.5) at every step: evaluations, "
      "minimum slack, tightness, violations");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  sub->add_option("--seed", so.seed, "Seed of every random scenario")->capture_default_str();
  // Each run's trajectory is kept while it is checked: kMaxRunSteps.
  sub->add_option("--steps", so.steps, fmt::format("Transitions analysed per run (at most {})", kMaxRunSteps))
      ->check(run_steps())
      ->capture_default_str();
  sub->add_option("--random-parameters", so.random_parameters, "Random interior points of Theta x Xi")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--random-x0", so.random_initial_states, "Random initial states in X")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--random-references", so.random_references, "Random piecewise-constant references in V")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--max-hold", so.max_hold, "Longest hold of a random reference level")
      ->check(greater_than(0))
      ->capture_default_str();
  sub->add_option("--gamma0", a->gamma0, "gamma0 for the gamma0-dependent checks (default: gamma0*)")
      ->check(greater_than(0));
  sub->add_option("--threads", a->opt.threads, "Threads the scenarios run on (0: all cores; at most 1024); the report is the same for any number")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  sub->add_option("--scenario", a->scenario, "Run only this scenario id (reproduces a reported violation)")
      ->check(at_least(0));
  sub->add_option("--identity-rel-tol", co.identity_rel_tol,
                  "An identity is violated when |residual| > this * scale")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--inequality-rel-tol", co.inequality_rel_tol,
                  "value <= bound is violated when value - bound > this * scale")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--max-violations", co.max_recorded_violations, "Violations shown per check")
      ->check(at_least(0))
      ->capture_default_str();
  sub->add_option("--l1-tol", a->opt.bounds.l1_tolerance, "Certified accuracy of every l1 norm (> 0, at most 0.01)")
      ->check(l1_tolerance())
      ->capture_default_str();
  return [a](const GlobalOptions& g) {
    Problem p = io::load_problem(a->file);
    proofs::ProofsCheckOptions opt = a->opt;
    opt.bounds.lyapunov_scales.clear();  // the sensitivity table is not used here
    if (a->gamma0 > 0) opt.gamma0 = a->gamma0;
    if (a->scenario >= 0) opt.only_scenario = a->scenario;
    if (a->scenario >= 0) {
      const std::size_t total = proofs::make_scenarios(p, opt.scenarios).size();
      if (static_cast<std::size_t>(a->scenario) >= total)
        throw InputError(a->file, "--scenario", "a scenario id in 0.." + std::to_string(total - 1),
                         std::to_string(a->scenario));
    }
    proofs::ProofsCheckReport rep = proofs::run_proofs_check(p, opt);
    rep.problem_file = a->file;
    const std::string json = proofs::proofs_report_json(rep) + "\n";
    write_result(g, "proofs-check.json", json);
    std::cout << (g.json ? json : proofs::proofs_report_text(rep));
    return rep.violations_premise_holds > 0 ? kCertificateFailed : kOk;
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("proofs-check", setup_proofs_check);
}  // namespace tubecert::cli
