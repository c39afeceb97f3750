// tubecert sweep FILE [--grid-step δ] [--threads T] [--shard i/N] and tubecert merge FILE
// PART…: the grid evaluation of docs/method.md §5 (docs/evaluation.md).
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>

#include <iostream>
#include <memory>

#include "cli/command.h"
#include "cli/evaluation.h"
#include "cli/mpi_sweep.h"
#include "io/text_escape.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/io/sweep_report.h"

namespace tubecert::cli {
namespace {

struct SweepCmdArgs {
  std::string file;
  SweepArgs sweep;
  std::string shard = "1/1";
  std::string controllers = "all";
  bool points = false;
};

std::vector<control::ControllerKind> parse_controllers(const std::string& text) {
  std::vector<control::ControllerKind> kinds;
  if (text == "all" || text == "ALL") return {control::kAllControllers.begin(), control::kAllControllers.end()};
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    start = comma + 1;
    const auto k = control::parse_controller(item);
    if (!k)
      throw InputError("", "--controllers",
                       "comma-separated names of LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1, or all",
                       (item.empty() ? std::string("an empty name") : "'" + item + "'") + " in '" + text + "'");
    for (control::ControllerKind e : kinds)
      if (e == *k) throw InputError("", "--controllers", "each controller once", "'" + item + "' twice");
    kinds.push_back(*k);
  }
  if (kinds.empty()) throw InputError("", "--controllers", "at least one controller", "none");
  return kinds;
}

// --points writes a file and nothing else: without --out it would be dropped without a word.
void require_out_for_points(const GlobalOptions& g, bool points) {
  if (points && g.out_dir.empty())
    throw InputError("", "--points", "--out DIR with it (the outcomes go to DIR/sweep-points.json)", "no --out");
}

// The complete sweep's outputs: metrics, comparison JSON / text, checks. Returns the exit status.
int report_complete(const GlobalOptions& g, const Prepared& P, const eval::SweepResult& r, bool points,
                    StageTimer& timer) {
  const eval::Metrics metrics = eval::compute_metrics(r, P.grid, P.sets, P.problem);
  timer.mark("metrics");
  io::Evaluation e;
  e.design = P.design.get();
  e.sets = &P.sets;
  e.grid = &P.grid;
  e.sweep = &r;
  e.metrics = &metrics;
  e.unavailable = io::unavailable_controllers(*P.suite);
  std::vector<control::ControllerKind> kinds;
  for (const eval::ControllerSweep& c : r.controllers) kinds.push_back(c.kind);
  e.checks = eval::tube_fit_checks(P.sets);
  for (io::CheckLine& c : eval::sweep_checks(r, P.grid, metrics, kinds)) e.checks.push_back(std::move(c));
  const std::string json = io::comparison_json(e, false) + "\n";
  write_result(g, "sweep.json", json);
  if (points)
    write_result(g, "sweep-points.json", io::sweep_points_json(r, io::file_fingerprint(P.file_bytes), P.problem) + "\n");
  const bool all = eval::passes(e.checks, /*strict=*/true);  // the one pass rule; a sweep's lines are no findings
  if (g.json) {
    std::cout << json;
  } else {
    if (!r.controllers.empty()) std::cout << io::comparison_text(e) << "\n";  // none: the failed check says why
    for (const io::CheckLine& c : e.checks) std::cout << (c.holds ? "[ ok ] " : "[FAIL] ") << c.name << ": " << c.detail << "\n";
    std::cout << "\ntimings:";
    for (const auto& [stage, s] : timer.stages()) std::cout << fmt::format(" {} {:.3f} s;", stage, s);
    std::cout << fmt::format(" ({} threads)\n", r.threads_used);
  }
  return all ? int(kOk) : int(kCertificateFailed);
}

std::function<int(const GlobalOptions&)> setup_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepCmdArgs>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "The grid evaluation of docs/method.md §5: a certified closed-loop run of every controller from every point of the grid "
      "X_delta; feasibility, costs, final errors, certificate verdicts; the metrics (M22)-(M24) and the validation. "
      "Deterministic: the same JSON for any --threads and any --shard split. Exit 1 if a certificate or the "
      "validation fails.");
  sub->add_option("file", a->file, "Problem file (YAML)")->required();
  a->sweep.add_to(sub);
  sub->add_option("--shard", a->shard,
                  "Compute only shard i of N (1-based, points i-1, i-1+N, ...) and write the partial result "
                  "sweep-shard-I-of-N.json (with --out; --json prints it); combine the N parts with `tubecert merge`")
      ->capture_default_str();
  sub->add_option("--controllers", a->controllers, "Comma-separated controllers to sweep (default all seven)")
      ->capture_default_str();
  sub->add_flag("--points", a->points, "Also write every point's outcome to sweep-points.json (with --out)");
  return [a](const GlobalOptions& g) {
    const auto shard = eval::parse_shard(a->shard);
    if (!shard)
      throw InputError("", "--shard", fmt::format("i/N with 1 <= i <= N <= {} (e.g. 2/4)", eval::kMaxShards), a->shard);
    // A shard's file holds every point's outcome already; merge --points writes sweep-points.json.
    if (a->points && shard->count > 1)
      throw InputError("", "--points", "no --shard with it (merge --points writes sweep-points.json)",
                       "--shard " + a->shard);
    const std::vector<control::ControllerKind> kinds = parse_controllers(a->controllers);
    require_out_for_points(g, a->points);
    StageTimer timer;
    Prepared P = prepare(a->file, a->sweep, timer, set_bundle_options(g), {}, design_options(g));
    // A model whose tube does not fit: a finding (a failed check line below); its tube
    // controller does not run, the others do.
    for (const design::TubeSets& t : P.sets)
      if (!t.fits()) std::cerr << "tubecert: finding: " << io::text_escape(a->file) << ": " << t.failure << "\n";
    // When every controller asked for needs such a tube, the sweep runs none: its result has the
    // sweep's shape with no controller, the reasons under "unavailable", and the failed check.
    eval::SweepOptions so;
    so.controllers = P.suite->available_of(kinds);
    so.threads = a->sweep.threads_within(g);
    so.shard = *shard;
    so.progress = progress_bar("sweep");
    // Under mpirun (when built with MPI) the ranks split the grid and rank 0 gets the whole.
    std::optional<eval::SweepResult> r = mpi_sweep(*P.suite, P.grid, so);
    if (!r) return int(kOk);  // a rank other than 0: rank 0 reports
    timer.mark("sweep");
    if (shard->count > 1) {
      const std::string json = io::sweep_points_json(*r, io::file_fingerprint(P.file_bytes), P.problem) + "\n";
      write_result(g, fmt::format("sweep-shard-{}-of-{}.json", shard->index + 1, shard->count), json);
      if (g.json) std::cout << json;
      else
        std::cout << fmt::format("shard {}/{}: {} of {} grid points, {} QPs, {:.3f} s\n", shard->index + 1, shard->count,
                                 r->point_ids.size(), r->n_grid, r->qp_count, r->seconds);
      const bool all = eval::tube_fit_checks(P.sets).empty() &&
                       eval::passes(eval::sweep_checks(*r, P.grid, std::nullopt, so.controllers), /*strict=*/true);
      return all ? int(kOk) : int(kCertificateFailed);
    }
    return report_complete(g, P, *r, a->points, timer);
  };
}

// A partial result holds a few hundred bytes per grid point and controller: 1 GiB is far above
// any sweep of the grid limit's size that a machine like ours can run.
constexpr std::size_t kMaxPartBytes = std::size_t{1} << 30;

// The parts are parsed whole (a JSON tree of nlohmann::json nodes, 16 bytes each plus the heap
// blocks of their strings, arrays and objects): up to about 24 bytes of memory per byte of JSON,
// measured on the issue-24 probe, whose 80 MB part took 1.9 GB (23.8 a byte); the reference
// example's two shards at δ = 0.05, 10.3 MB together, took 59 MB resident (5.7 a byte, the
// program's own 13 MB included).
constexpr double kMergeBytesPerJsonByte = 24;

// Without --memory-limit (under it an allocation past the limit ends the run cleanly, exit 3),
// parts that could not fit in the machine's memory at kMergeBytesPerJsonByte are refused up
// front, before the machine swaps or its out-of-memory killer ends the run.
void require_parts_fit_in_memory(const std::vector<std::string>& parts, double memory_limit_gib) {
  if (memory_limit_gib > 0) return;
  double total = 0;
  for (const std::string& f : parts) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(f, ec);
    if (!ec) total += static_cast<double>(size);
  }
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (memory > 0 && kMergeBytesPerJsonByte * total > memory)
    throw InputError("", "parts",
                     fmt::format("partial results that merge can hold in this machine's {:.3g} GB of memory (about "
                                 "{:g} bytes per byte of JSON: at most {:.3g} GB of parts; a coarser grid gives smaller "
                                 "parts, or give --memory-limit to try anyway)",
                                 memory / 1e9, kMergeBytesPerJsonByte, memory / kMergeBytesPerJsonByte / 1e9),
                     fmt::format("{} parts of {:.3g} GB together", parts.size(), total / 1e9));
}

struct MergeArgs {
  std::string file;
  std::vector<std::string> parts;
  bool points = false;
};

std::function<int(const GlobalOptions&)> setup_merge(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* sub = app.add_subcommand(
      "merge",
      "Combine the partial results of `tubecert sweep --shard i/N` (all N of them, any order) into the result of the "
      "unsplit sweep, byte for byte, and report it like `tubecert sweep`");
  sub->add_option("file", a->file, "The problem file the shards were computed from (YAML)")->required();
  sub->add_option("parts", a->parts, "The N partial results (sweep-shard-I-of-N.json)")->required();
  sub->add_flag("--points", a->points, "Also write every point's outcome to sweep-points.json (with --out)");
  return [a](const GlobalOptions& g) {
    require_out_for_points(g, a->points);
    // The parts first: they carry the grid step, so the grid is built once, at that step.
    StageTimer timer;
    std::vector<eval::SweepResult> parts;
    std::vector<std::string> fingerprints;
    std::vector<std::pair<int, std::string>> shard_files;  // (shard index, its file), for the record check
    require_parts_fit_in_memory(a->parts, g.memory_limit_gib);
    for (const std::string& f : a->parts) {
      fingerprints.emplace_back();
      parts.push_back(io::sweep_from_json(io::read_input_file(f, kMaxPartBytes, "partial result"), f,
                                          &fingerprints.back()));
      shard_files.emplace_back(parts.back().shard.index, f);
    }
    eval::SweepResult r;
    try {
      r = eval::merge_shards(std::move(parts));
    } catch (const std::invalid_argument& e) {
      throw InputError("", "parts", "the N partial results of one sweep", e.what());
    }
    timer.mark("read parts");
    SweepArgs args;
    args.grid_step = r.grid_step.get_str();
    Prepared P = prepare(a->file, args, timer, set_bundle_options(g), {}, design_options(g));
    const std::string fp = io::file_fingerprint(P.file_bytes);
    for (std::size_t i = 0; i < fingerprints.size(); ++i)
      if (fingerprints[i] != fp)
        throw InputError(a->parts[i], "problem_fingerprint", "the fingerprint " + fp + " of " + a->file, fingerprints[i]);
    if (P.grid.size() != r.n_grid)
      throw InputError("", "parts", fmt::format("a grid of {} points at this step", P.grid.size()),
                       fmt::format("{} points", r.n_grid));
    // Every record must be one that a run of the problem's N steps can produce (merge_shards
    // checked that each shard is given once, so every index has its file).
    std::vector<std::string> files(shard_files.size());
    for (const auto& [index, f] : shard_files) files[static_cast<std::size_t>(index)] = f;
    io::check_sweep_records(r, P.problem.N, files);
    return report_complete(g, P, r, a->points, timer);
  };
}

}  // namespace
TUBECERT_REGISTER_COMMAND("sweep", setup_sweep);
TUBECERT_REGISTER_COMMAND("merge", setup_merge);
}  // namespace tubecert::cli
