// The cost of check-run on a long log (not a test; built, not run by ctest):
//   build/tests/bench_check_run [steps=100000] [controller=RMPC] [problem.yaml]
//
// Runs the controller (RMPC or RMPC-L1) of the problem (default examples/reference.yaml) for
// `steps` steps from its trajectory_x0 with simulate's code, writes the run as a CSV run log
// (io::run_log_csv, what simulate --out writes), and times, on one thread:
//   parse     io::parse_run_log of the CSV text
//   exact     sim::check_run_log with exact margins at every step (what check-run does)
//   filtered  the same with the certified floating-point filter first (what certify --run does;
//             the same verdicts, margins estimated where the filter decides)
// and checks that both give the simulated run's verdicts. No timed assertion: it reports.
#include <fmt/core.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/run_log_file.h"
#include "tubecert/sim/check_run.h"
#include "tubecert/sim/run_log.h"

using namespace tubecert;
using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 100000;
  const std::string controller = argc > 2 ? argv[2] : "RMPC";
  const std::string file = argc > 3 ? argv[3] : std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
  const std::optional<control::ControllerKind> kind = control::parse_controller(controller);
  if (steps < 1 || !kind || !control::is_tube(*kind)) {
    fmt::print(stderr, "usage: bench_check_run [steps >= 1] [RMPC|RMPC-L1] [problem.yaml]\n");
    return 2;
  }
  const Problem p = io::load_problem(file);
  if (!p.trajectory_x0) {
    fmt::print(stderr, "{}: no evaluation.trajectory_x0\n", file);
    return 2;
  }
  auto t0 = Clock::now();
  const design::Design d = design::make_design(p);
  const design::ModelSets sets = design::compute_tube_sets(d);
  const control::ControllerSuite suite(d, sets);
  const double prepare_s = seconds_since(t0);

  sim::ClosedLoopSpec spec = suite.spec(*kind);
  spec.N = steps;
  spec.record = sim::RecordLevel::Summary;
  sim::RunLog log;
  t0 = Clock::now();
  const std::unique_ptr<sim::OuterController> outer = suite.make_outer(*kind);
  const sim::ClosedLoopRun run = sim::run_closed_loop(spec, outer.get(), to_double(*p.trajectory_x0), &log);
  const double simulate_s = seconds_since(t0);
  const std::string csv = io::run_log_csv(log, "bench_check_run");

  io::RunLogReadOptions ro;
  ro.n = p.n();
  t0 = Clock::now();
  const io::RunLogFile f = io::parse_run_log(csv, "bench.csv", ro);
  const double parse_s = seconds_since(t0);

  sim::CheckRunOptions co;
  co.sets = &sets[control::model_of(*kind)].sets;
  co.k_m = p.k_m;
  t0 = Clock::now();
  const sim::CheckRunResult exact = sim::check_run_log(spec, f.log, co);
  const double exact_s = seconds_since(t0);
  spec.exact_margins = false;
  spec.filters = sim::prepare_filters(spec);
  t0 = Clock::now();
  const sim::CheckRunResult filtered = sim::check_run_log(spec, f.log, co);
  const double filtered_s = seconds_since(t0);

  bool same = exact.certificates.size() == run.certificates.size() &&
              filtered.certificates.size() == run.certificates.size();
  for (std::size_t i = 0; same && i < run.certificates.size(); ++i)
    same = exact.certificates[i].holds == run.certificates[i].holds &&
           filtered.certificates[i].holds == run.certificates[i].holds &&
           exact.certificates[i].margin == run.certificates[i].margin;
  fmt::print("bench_check_run: {} ({}), {} {} steps; the log {:.1f} MB, {} rows\n", p.name, file, controller,
             log.steps(), csv.size() / 1e6, f.log.rows());
  fmt::print("  design, sets, controllers  {:8.3f} s\n", prepare_s);
  fmt::print("  simulate (with the log)    {:8.3f} s\n", simulate_s);
  fmt::print("  parse the CSV              {:8.3f} s  ({:.2f} µs per row)\n", parse_s, 1e6 * parse_s / f.log.rows());
  fmt::print("  check, exact margins       {:8.3f} s  ({:.2f} µs per step)\n", exact_s, 1e6 * exact_s / f.log.steps());
  fmt::print("  check, filtered            {:8.3f} s  ({:.2f} µs per step)\n", filtered_s,
             1e6 * filtered_s / f.log.steps());
  fmt::print("  verdicts and exact margins as simulate's: {}; all certificates hold: {}\n", same ? "yes" : "NO",
             exact.all_certificates_hold() ? "yes" : "no");
  return same ? 0 : 1;
}
