// Timing of the adversarial search of W_l1 and E_u (docs/performance.md).
//   bench_adversarial [FILE] [--method qn|ipopt|pattern|all] [--threads T] [--starts K] [--polish E] [--repeat R]
// FILE defaults to the reference example. Prints the cost of one simulation, of one exact
// gradient, and for each method the wall and CPU time of run_adversarial with the warm starts
// `tubecert disturbance` gives it (the experiment's and the random estimate's worst cases),
// its counts and the maxima it found (per component of w, and E_u).
#include <fmt/core.h>

#include <chrono>
#include <ctime>
#include <cstdlib>
#include <string>
#include <vector>

#include "eval/disturbance_internal.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
static double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int main(int argc, char** argv) {
  std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
  std::string which = "all";
  int threads = 0, starts = eval::AdversarialOptions{}.starts, repeat = 1;
  int polish = eval::AdversarialOptions{}.polish_max_evaluations;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--method" && i + 1 < argc) which = argv[++i];
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a == "--starts" && i + 1 < argc) starts = std::atoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (a == "--polish" && i + 1 < argc) polish = std::atoi(argv[++i]);
    else file = a;
  }
  const Problem p = io::load_problem(file);
  const eval::DisturbanceSetup s = eval::DisturbanceSetup::from_problem(p);
  const int N = s.steps;

  // One simulation of N steps and one exact gradient at the last step.
  eval::Scenario sc;
  sc.x0 = s.X_vertices.row(0).transpose();
  sc.theta = s.theta_hi;
  sc.xi = s.xi_hi;
  sc.r.assign(N, s.r_hi);
  const int sims = 20000;
  auto t0 = Clock::now();
  double acc = 0;
  for (int i = 0; i < sims; ++i) acc += eval::simulate_scenario(s, sc).w.back()(0);
  const double per_sim = since(t0) / sims;
  eval::detail::LoopGradient G(s, N - 1);
  std::vector<double> z(G.dim()), g(G.dim());
  for (Eigen::Index j = 0; j < s.n(); ++j) z[j] = sc.theta(j), z[s.n() + 1 + j] = sc.x0(j);
  z[s.n()] = sc.xi;
  for (int t = 0; t < N; ++t) z[2 * s.n() + 1 + t] = sc.r[t];
  t0 = Clock::now();
  for (int i = 0; i < sims; ++i) acc += G.evaluate(z.data(), 0, 1.0, g.data());
  const double per_grad = since(t0) / sims;
  t0 = Clock::now();
  for (int i = 0; i < sims; ++i) acc += G.evaluate(z.data(), 0, 1.0, nullptr);
  const double per_value = since(t0) / sims;
  fmt::print("{}: n = {}, N = {}\n", file, s.n(), N);
  fmt::print("simulate_scenario: {:.2f} us; LoopGradient value: {:.2f} us, value and gradient ({} variables): {:.2f} us "
             "(central differences: {} simulations)  [checksum {:.6g}]\n",
             1e6 * per_sim, 1e6 * per_value, G.dim(), 1e6 * per_grad, 2 * G.dim(), acc);

  const eval::ExperimentResult ex = eval::run_experiment(s);
  const eval::RandomResult rr = eval::run_random(s, eval::RandomOptions{}, &ex);
  using M = eval::AdversarialOptions::Method;
  std::vector<M> methods;
  if (which == "qn" || which == "all") methods.push_back(M::QuasiNewton);
  if ((which == "ipopt" || which == "all") && eval::ipopt_available()) methods.push_back(M::Ipopt);
  if (which == "pattern" || which == "all") methods.push_back(M::PatternSearch);
  for (M method : methods) {
    eval::AdversarialOptions ao;
    ao.method = method;
    ao.threads = threads;
    ao.starts = starts;
    ao.polish_max_evaluations = polish;
    // The warm starts estimate_disturbances gives it.
    ao.warm_starts.push_back(ex.argmax.scenario);
    for (const eval::WorstCase& wc : ex.argmax_per_component) ao.warm_starts.push_back(wc.scenario);
    ao.input_error_warm_starts = {ex.e_u.at_lo.scenario, ex.e_u.at_hi.scenario};
    ao.warm_starts.push_back(rr.argmax.scenario);
    for (int rep = 0; rep < repeat; ++rep) {
      const double c0 = cpu_now();
      t0 = Clock::now();
      const eval::AdversarialResult ar = eval::run_adversarial(s, ao);
      const double wall = since(t0), cpu = cpu_now() - c0;
      std::string comp;
      for (Eigen::Index i = 0; i < ar.per_component.size(); ++i) comp += fmt::format("{}{:.10g}", i ? ", " : "", ar.per_component(i));
      fmt::print("adversarial ({}, {} threads): {} targets, {} local searches, {} simulations, {:.3f} s wall, {:.3f} s CPU; "
                 "converged {} / other {}; max_inf = {:.12g} (step {}); per component {}; E_u [{:.10g}, {:.10g}]\n",
                 ar.method, ar.threads, ar.targets, ar.local_searches, ar.evaluations, wall, cpu, ar.solver_converged,
                 ar.solver_other, ar.max_inf, ar.worst.step, comp, ar.e_u.lo, ar.e_u.hi);
    }
  }
  return 0;
}
