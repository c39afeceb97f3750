// Timing of the disturbance estimators on a problem file (default: the reference example).
//   bench_disturbance [FILE] [--sims N]
// Prints the cost of one ℓ1-loop simulation and the wall time of each estimator with its
// default options (the numbers docs/disturbance.md quotes).
#include <fmt/core.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "tubecert/eval/disturbance.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

int main(int argc, char** argv) {
  std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
  int sims = 20000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--sims" && i + 1 < argc) sims = std::atoi(argv[++i]);
    else file = a;
  }
  const Problem p = io::load_problem(file);
  const eval::DisturbanceSetup s = eval::DisturbanceSetup::from_problem(p);

  eval::Scenario sc;
  sc.x0 = s.X_vertices.row(0).transpose();
  sc.theta = s.theta_hi;
  sc.xi = s.xi_hi;
  sc.r.assign(s.steps, s.r_hi);
  auto t0 = Clock::now();
  double acc = 0;
  for (int i = 0; i < sims; ++i) acc += eval::simulate_scenario(s, sc).w.back()(0);
  const double per_sim = since(t0) / sims;
  fmt::print("simulate_scenario ({} steps): {:.2f} us per run ({:.3f} us per step)  [checksum {:.6g}]\n", s.steps,
             1e6 * per_sim, 1e6 * per_sim / s.steps, acc);

  t0 = Clock::now();
  const eval::ExperimentResult ex = eval::run_experiment(s);
  fmt::print("experiment (M21b): {} runs, {:.4f} s, inf = {:.12g}\n", ex.runs, since(t0), ex.inf);

  t0 = Clock::now();
  const eval::RandomResult rr = eval::run_random(s, eval::RandomOptions{}, &ex);
  fmt::print("random: {} runs, {:.4f} s, max_inf = {:.12g}\n", rr.runs, since(t0), rr.max_inf);

  for (auto method : {eval::AdversarialOptions::Method::Auto, eval::AdversarialOptions::Method::PatternSearch}) {
    eval::AdversarialOptions ao;
    ao.method = method;
    ao.warm_starts = {ex.argmax.scenario, rr.argmax.scenario};
    t0 = Clock::now();
    const eval::AdversarialResult ar = eval::run_adversarial(s, ao);
    fmt::print("adversarial ({}): {} targets, {} local searches, {} simulations, {:.3f} s, max_inf = {:.12g} "
               "(step {}), converged {} / other {}\n",
               ar.method, ar.targets, ar.local_searches, ar.evaluations, since(t0), ar.max_inf, ar.worst.step,
               ar.solver_converged, ar.solver_other);
  }
  return 0;
}
