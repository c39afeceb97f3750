// Shared pieces of the evaluation commands (cli/evaluation.h).
#include "cli/evaluation.h"
#include "cli/options.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "tubecert/io/problem_file.h"
#include "tubecert/io/user_number.h"
#include "io/json_util.h"

namespace tubecert::cli {

void SweepArgs::add_to(CLI::App* sub) {
  sub->add_option("--grid-step", grid_step,
                  "Grid spacing delta of X_delta and of B(delta) (M22), e.g. 0.1 (default: the problem's "
                  "evaluation.grid_step)");
  // Each thread holds its own QP solvers; more threads than this only cost memory.
  sub->add_option("--threads", threads, "Threads of the sweep and of proofs-check's scenarios (0: all cores; at most 1024); 1 also computes the two "
                  "models' sets one after the other")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
}

Rational SweepArgs::step(const Problem& p) const {
  if (grid_step.empty()) return p.grid_step;
  const io::UserNumber u = io::read_user_number(grid_step);  // the problem file's rule
  if (!u.value) throw InputError("", "--grid-step", u.expected, grid_step);
  if (*u.value <= 0) throw InputError("", "--grid-step", "a number > 0 (e.g. 0.05)", grid_step);
  return *u.value;
}

// Address space one sweep thread takes: its stack (8 MiB) and its share of malloc's arenas. With
// --memory-limit 4 sweeps of 300 threads ran and 400 failed (libgomp cannot create the thread
// and exits, or a bad_alloc in a thread aborts): about 10-13 MiB each; this allows 16.
constexpr double kThreadAddressSpaceGiB = 16.0 / 1024;

int SweepArgs::threads_within(const GlobalOptions& g) const {
  if (g.memory_limit_gib > 0 && threads > 0 && threads * kThreadAddressSpaceGiB > g.memory_limit_gib / 2)
    throw InputError("", "--threads",
                     fmt::format("at most {} threads under --memory-limit {} (each takes about 16 MiB of address "
                                 "space; half the limit is left for the work)",
                                 static_cast<int>(g.memory_limit_gib / 2 / kThreadAddressSpaceGiB), g.memory_limit_gib),
                     std::to_string(threads));
  return threads;
}

eval::GridOptions SweepArgs::grid_options() const {
  eval::GridOptions o;
  if (!grid_step.empty()) o.step_key = "--grid-step";
  return o;
}

Prepared prepare(const std::string& file, const SweepArgs& args, StageTimer& timer,
                 const SetBundleOptions& set_options, control::ControllerOptions controller_options,
                 const design::DesignOptions& design_opts) {
  Prepared r;
  r.file = file;
  r.problem = io::load_problem(file);
  {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    r.file_bytes = s.str();
  }
  const Rational step = args.step(r.problem);
  timer.mark("problem");
  r.design = std::make_unique<design::Design>(design::make_design(r.problem, design_opts));
  timer.mark("design");
  SetBundleOptions so = set_options;
  if (args.threads == 1) so.threads = 1;  // --threads 1: the two models one after the other too
  r.sets = design::compute_tube_sets_all(*r.design, so);
  timer.mark("sets");
  controller_options.record = sim::RecordLevel::Summary;
  controller_options.exact_margins = false;  // the sweep needs verdicts; the filter decides them (certified)
  r.suite = std::make_unique<control::ControllerSuite>(*r.design, r.sets, controller_options);
  r.grid = eval::make_grid(r.design->rmpc.X, step, args.grid_options());
  timer.mark("controllers and grid");
  return r;
}

std::function<void(std::int64_t, std::int64_t)> progress_bar(const std::string& label) {
  if (!isatty(STDERR_FILENO)) return {};
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  return [label, last](std::int64_t done, std::int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - *last < std::chrono::milliseconds(100)) return;
    *last = now;
    const int width = 30;
    const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
    std::fprintf(stderr, "\r%s [%s%s] %lld/%lld points", label.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), static_cast<long long>(done), static_cast<long long>(total));
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

nlohmann::json checks_json(const std::vector<io::CheckLine>& lines) {
  nlohmann::json arr = nlohmann::json::array();
  for (const io::CheckLine& c : lines)
    arr.push_back({{"name", c.name}, {"holds", c.holds}, {"finding_only", c.finding_only}, {"detail", c.detail}});
  return arr;
}

nlohmann::json timings_json(const std::vector<std::pair<std::string, double>>& stages) {
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, s] : stages) t[stage] = s;
  return t;
}

double stage_seconds(const std::vector<std::pair<std::string, double>>& stages, const std::string& stage) {
  for (const auto& [name, s] : stages)
    if (name == stage) return s;
  return 0;
}

}  // namespace tubecert::cli
