// tubecert simulate-l1 FILE --x0 a,b --r 5: one run of the ℓ1 adaptive loop alone (plant (M1)
// under the ℓ1 controller (M3, M5, M6)), per step x, u, ρ̂ and the model error w (M21b).
#include <fmt/core.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/options.h"
#include "tubecert/design/design.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/io/l1_run_report.h"
#include "tubecert/io/problem_file.h"

namespace tubecert::cli {
namespace {

struct SimArgs {
  std::string file;
  std::string x0, r, theta;
  double xi = 0;
  bool xi_set = false;
  int steps = 0;
};

std::function<int(const GlobalOptions&)> setup_simulate_l1(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate-l1",
      "One run of the l1 adaptive loop alone: per step x, u, rho_hat and the one-step model error "
      "w(k) = x(k+1) - (A_m x(k) + b_l1 r(k))");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  sub->add_option("--x0", a->x0, "Initial state in X, comma-separated (default: evaluation.trajectory_x0)");
  sub->add_option("--r", a->r,
                  "Reference r(k): one value held for all k, or a comma-separated sequence whose last value "
                  "is held (default 0)");
  // Every step is kept (x, u, rho_hat, w per step): kMaxRunSteps.
  sub->add_option("--steps", a->steps, fmt::format("Number of steps (default: the problem's N; at most {})", kMaxRunSteps))
      ->check(run_steps());
  sub->add_option("--theta", a->theta, "True theta, comma-separated (default: uncertainty.theta_true)");
  sub->add_option("--xi", a->xi, "True xi (default: uncertainty.xi_true)")
      ->each([a](const std::string&) { a->xi_set = true; });
  return [a](const GlobalOptions& g) {
    const Problem p = io::load_problem(a->file);
    const design::Design d = design::make_design(p, design::DesignOptions::loop_only());
    const Eigen::Index n = p.n();
    eval::Scenario sc;
    sc.x0 = initial_state(a->x0, p);
    if (!a->theta.empty()) {
      sc.theta = number_vector(a->theta, "--theta", n);
    } else {
      sc.theta = to_double(p.theta_true);
    }
    sc.xi = a->xi_set ? a->xi : to_double(p.xi_true);
    const int steps = a->steps > 0 ? a->steps : p.N;
    const std::vector<double> given = a->r.empty() ? std::vector<double>{0.0} : parse_number_list(a->r, "--r");
    for (int k = 0; k < steps; ++k) sc.r.push_back(given[std::min<std::size_t>(k, given.size() - 1)]);

    const sim::L1Run run = eval::simulate_scenario(d.loop, sc);
    const std::string json = io::l1_run_report_json(p, d.loop, sc, run) + "\n";
    write_result(g, "simulate-l1.json", json);
    std::cout << (g.json ? json : io::l1_run_report_text(p, d.loop, sc, run));
    return kOk;
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("simulate-l1", setup_simulate_l1);
}  // namespace tubecert::cli
