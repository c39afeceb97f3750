// Benchmark of the evaluation of docs/method.md §5 on the reference example: each stage's wall time
// (design, sets, controllers, grid, sweep with 1 and 2 threads, metrics), the QP count and
// the time per QP, at δ = 0.1 and δ = 0.05 (or the steps given on the command line); then, at
// the last δ, each controller's sweep alone on one thread (runs, steps, QPs, time per step).
//
//   build/tests/bench_sweep [problem.yaml] [delta...]
//
// The numbers are reported in docs/evaluation.md. Not a test: nothing is asserted.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
  std::vector<Rational> steps;
  for (int i = 2; i < argc; ++i) steps.push_back(*parse_decimal(argv[i]));
  if (steps.empty()) steps = {Rational(1, 10), Rational(1, 20)};

  auto t = std::chrono::steady_clock::now();
  const Problem p = io::load_problem(file);
  const design::Design d = design::make_design(p);
  const double t_design = since(t);
  t = std::chrono::steady_clock::now();
  const design::ModelSets sets = design::compute_tube_sets(d);
  const double t_sets = since(t);
  t = std::chrono::steady_clock::now();
  control::ControllerOptions opt;
  opt.record = sim::RecordLevel::Summary;
  opt.exact_margins = false;
  const control::ControllerSuite suite(d, sets, opt);
  const double t_suite = since(t);
  fmt::print("problem {}: design {:.3f} s, sets {:.3f} s, controllers {:.3f} s\n", p.name, t_design, t_sets, t_suite);
  fmt::print("{:>7} {:>8} {:>9} {:>9} {:>12} {:>12} {:>10} {:>9}\n", "delta", "points", "QPs", "grid s", "sweep 1T s",
             "sweep 2T s", "metrics s", "us/QP 1T");
  for (const Rational& step : steps) {
    t = std::chrono::steady_clock::now();
    const eval::Grid g = eval::make_grid(d.rmpc.X, step);
    const double t_grid = since(t);
    double t_sweep[2] = {0, 0};
    eval::SweepResult r;
    for (int threads : {1, 2}) {
      eval::SweepOptions so;
      so.threads = threads;
      t = std::chrono::steady_clock::now();
      r = eval::run_sweep(suite, g, so);
      t_sweep[threads - 1] = since(t);
    }
    t = std::chrono::steady_clock::now();
    const eval::Metrics m = eval::compute_metrics(r, g, sets, p);
    const double t_metrics = since(t);
    fmt::print("{:>7} {:>8} {:>9} {:>9.3f} {:>12.3f} {:>12.3f} {:>10.3f} {:>9.2f}\n", to_decimal_string(step, 4), g.size(),
               r.qp_count, t_grid, t_sweep[0], t_sweep[1], t_metrics, 1e6 * t_sweep[0] / static_cast<double>(r.qp_count));
    (void)m;
  }
  // Each controller alone at the last δ, one thread: where the sweep's time goes.
  const eval::Grid g = eval::make_grid(d.rmpc.X, steps.back());
  fmt::print("\nat delta {}, one thread:\n{:>8} {:>8} {:>9} {:>9} {:>9} {:>10}\n", to_decimal_string(steps.back(), 4),
             "ctrl", "runs", "steps", "QPs", "sweep s", "us/step");
  for (const control::ControllerKind k : suite.available_of({control::kAllControllers.begin(), control::kAllControllers.end()})) {
    eval::SweepOptions so;
    so.threads = 1;
    so.controllers = {k};
    t = std::chrono::steady_clock::now();
    const eval::SweepResult r = eval::run_sweep(suite, g, so);
    const double s = since(t);
    long steps_taken = 0;
    for (const eval::PointOutcome& o : r.controllers.front().points) steps_taken += o.steps;
    fmt::print("{:>8} {:>8} {:>9} {:>9} {:>9.3f} {:>10.2f}\n", control::name(k), g.size(), steps_taken, r.qp_count, s,
               1e6 * s / static_cast<double>(std::max(1L, steps_taken)));
  }
  return 0;
}
