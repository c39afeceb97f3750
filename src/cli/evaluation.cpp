// Shared pieces of the evaluation commands (cli/evaluation.h).
#include "cli/evaluation.h"
#include "cli/options.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "tubecert/invariance/certificates.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/user_number.h"
#include "tubecert/proofs_check/engine.h"
#include "io/json_util.h"

namespace tubecert::cli {

double StageTimer::mark(const std::string& stage) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  stages_.emplace_back(stage, s);
  return s;
}

void SweepArgs::add_to(CLI::App* sub) {
  sub->add_option("--grid-step", grid_step,
                  "Grid spacing delta of X_delta and of B(delta) (M22), e.g. 0.1 (default: the problem's "
                  "evaluation.grid_step)");
  // Each thread holds its own QP solvers; more threads than this only cost memory.
  sub->add_option("--threads", threads, "Threads of the sweep (0: all cores; at most 1024)")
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
  r.sets = design::compute_tube_sets_all(*r.design, set_options);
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

std::vector<io::CheckLine> sweep_checks(const eval::SweepResult& sweep, const eval::Grid& grid,
                                        const std::optional<eval::Metrics>& metrics,
                                        const std::vector<control::ControllerKind>& kinds) {
  std::vector<io::CheckLine> out;
  for (control::ControllerKind k : kinds) {
    const eval::ControllerSweep* cs = sweep.find(k);
    if (!cs || !control::is_tube(k)) continue;
    std::int64_t failed = 0, runs = 0;
    std::string first;
    for (std::size_t p = 0; p < cs->points.size(); ++p) {
      ++runs;
      if (cs->points[p].certificates_hold) continue;
      if (failed++ == 0) {
        const Eigen::VectorXd x = grid.points.row(sweep.point_ids[p]).transpose();
        first = fmt::format("; first at grid point {} x0 = ({:.6g}, {:.6g}…): {}", sweep.point_ids[p], x(0),
                            x.size() > 1 ? x(1) : 0.0, cs->points[p].failed_certificate);
      }
    }
    out.push_back({fmt::format("sweep {}: trajectory certificates (docs/method.md §6) of every run", control::name(k)),
                   failed == 0, false, fmt::format("{} runs, {} with a failed certificate{}", runs, failed, first)});
  }
  if (metrics)
    for (const eval::Validation& v : metrics->validation)
      out.push_back({fmt::format("sweep {}: every feasible grid point lies in K_H (validation, docs/method.md §5)",
                                 control::name(v.kind)),
                     v.feasible_outside_K_H.empty(), false,
                     fmt::format("{} feasible points outside K_H; {} of {} grid points in K_H were infeasible ({} on "
                                 "its boundary)",
                                 v.feasible_outside_K_H.size(), v.in_K_H_infeasible.size(), v.n_in_K_H,
                                 v.in_K_H_infeasible_on_boundary)});
  // A grid with no point in K_H runs no tube controller from where it is guaranteed: the checks
  // above would then pass without certifying anything.
  if (metrics)
    for (const eval::Validation& v : metrics->validation)
      if (v.n_in_K_H == 0)
        out.push_back({fmt::format("sweep {}: the grid has points in K_H, so its runs certify the tube",
                                   control::name(v.kind)),
                       false, false,
                       fmt::format("none of the {} grid points lies in K_H; a finer grid step is needed",
                                   grid.size())});
  return out;
}

std::vector<io::CheckLine> tube_fit_checks(const std::vector<design::TubeSets>& sets) {
  std::vector<io::CheckLine> out;
  for (const design::TubeSets& t : sets)
    if (!t.fits())
      out.push_back({"sets " + t.model.key + ": the tube fits in the constraints and a terminal set exists", false,
                     false, t.failure + " (its tube controller does not run)"});
  return out;
}

std::vector<io::CheckLine> bounds_checks(const TheoremBounds& bounds) {
  return {{"bounds: lambda_theta = ||G|| L_theta < 1 (M10)", bounds.lambda_condition_holds, false,
           fmt::format("lambda_theta = {:.6g}", bounds.lambda_theta)},
          {"bounds: Assumption A2 (M13), so that gamma0* and (M14)-(M18) exist", bounds.assumption2_holds, false,
           bounds.assumption2_holds ? "holds" : "fails: the bounds (M14)-(M18) are undefined"}};
}

std::vector<io::CheckLine> set_checks(const std::vector<design::TubeSets>& sets) {
  std::vector<io::CheckLine> out = tube_fit_checks(sets);
  for (const design::TubeSets& t : sets)
    for (const Certificate& c : t.sets.certificates)
      out.push_back({"sets " + t.model.key + ": " + c.name, c.holds, false,
                     "margin " + to_decimal_string(c.margin, 6) + (c.holds || c.where.empty() ? "" : " at " + c.where)});
  return out;
}

namespace {

// box(lo, hi) ⊆ W, exactly; the detail names the box.
io::CheckLine box_in(const std::string& name, const Polytope& W, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                     bool finding_only) {
  const Polytope box = Polytope::box(from_double(lo), from_double(hi));
  const ContainmentMargin m = W.containment_margin(box);
  std::string sides;
  for (Eigen::Index i = 0; i < lo.size(); ++i) sides += fmt::format("{}[{:.4g}, {:.4g}]", i ? " x " : "", lo(i), hi(i));
  return {name, m.holds, finding_only, fmt::format("box {}, margin {}", sides, to_decimal_string(m.margin, 4))};
}

}  // namespace

std::vector<io::CheckLine> disturbance_checks(const design::Design& d, const eval::DisturbanceReport& r) {
  std::vector<io::CheckLine> out;
  const Polytope& W_l1 = d.rmpc_l1.W;
  out.push_back(box_in(std::string("W_l1 (") + (d.problem.W_l1_given ? "given" : "the experiment") +
                           ") contains the (M21b) experiment's errors",
                       W_l1, r.experiment.lo, r.experiment.hi, false));
  if (d.problem.W_given)
    out.push_back(box_in("W (given) contains the (M21a) box of b(theta^T x + xi)", d.rmpc.W, to_double(r.W.lo),
                         to_double(r.W.hi), true));
  if (r.has_random)
    out.push_back(box_in(fmt::format("W_l1 contains the random estimate's errors ({} runs)", r.random.runs), W_l1,
                         r.random.lo, r.random.hi, true));
  if (r.has_adversarial && r.adversarial.lo.size() == W_l1.dim())
    out.push_back(box_in("W_l1 contains the adversarial search's errors (" + r.adversarial.method + ")", W_l1,
                         r.adversarial.lo, r.adversarial.hi, true));
  // E_u, the input error of the l1 layer in the plant-input tightening of RMPC-l1.
  if (d.rmpc_l1.E_u && d.rmpc_l1.plant_input) {
    const Polytope& E = *d.rmpc_l1.E_u;
    auto one = [](double v) { return Eigen::VectorXd::Constant(1, v); };
    auto e_in = [&](const std::string& name, const eval::InputErrorRange& e, bool finding_only) {
      if (e.hi >= e.lo) out.push_back(box_in(name, E, one(e.lo), one(e.hi), finding_only));
    };
    e_in(std::string("E_u (") + (d.problem.E_u_given ? "given" : "the experiment") +
             ") contains the (M21b) experiment's input errors u_a - k_g r",
         r.experiment.e_u, false);
    if (r.has_random)
      e_in(fmt::format("E_u contains the random estimate's input errors ({} runs)", r.random.runs), r.random.e_u, true);
    if (r.has_adversarial)
      e_in("E_u contains the adversarial search's input errors (" + r.adversarial.method + ")", r.adversarial.e_u, true);
  }
  return out;
}

std::string checks_json_text(const std::vector<io::CheckLine>& lines) {
  nlohmann::json arr = nlohmann::json::array();
  for (const io::CheckLine& c : lines)
    arr.push_back({{"name", c.name}, {"holds", c.holds}, {"finding_only", c.finding_only}, {"detail", c.detail}});
  return io::dump_json(arr);
}

std::string timings_json_text(const std::vector<std::pair<std::string, double>>& stages) {
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [stage, s] : stages) t[stage] = s;
  return io::dump_json(t);
}

std::vector<io::CheckLine> proofs_check_lines(const proofs::ProofsCheckReport& rep) {
  return {{"proofs-check: every inequality of the l1 analysis (docs/method.md §2.5) on simulated runs",
           rep.violations_premise_holds == 0, false,
           fmt::format("{} scenarios, {} checks, {} violations where the premise holds ({} in all)", rep.scenarios_run,
                       rep.checks.size(), rep.violations_premise_holds, rep.violations_total)}};
}

}  // namespace tubecert::cli
