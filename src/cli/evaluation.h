// What the evaluation commands share: for sweep and merge, the problem with its design, sets,
// controllers and grid, built once per run with the wall time of each stage (certify and
// reproduce get theirs from certify::certify); for all four, the --grid-step / --threads options,
// the progress bar on stderr and the JSON of check lines and timings.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli/command.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/certify/certify.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::cli {

/// The stage timer of certify::certify (certify/certify.h).
using StageTimer = certify::StageTimer;

/// --grid-step and --threads, shared by the evaluation commands.
struct SweepArgs {
  std::string grid_step;  ///< "" = the problem's evaluation.grid_step
  int threads = 0;
  void add_to(CLI::App* sub);
  /// The grid step: --grid-step (exact decimal) or the problem's. Throws InputError naming
  /// --grid-step when it is not a positive number.
  Rational step(const Problem& p) const;
  /// make_grid's options, naming where the step came from.
  eval::GridOptions grid_options() const;
  /// --threads, checked against --memory-limit (throws InputError naming both).
  int threads_within(const GlobalOptions& g) const;
};

/// The problem and every stage before the sweep.
struct Prepared {
  std::string file;
  std::string file_bytes;  ///< for the fingerprint of partial results
  Problem problem;
  std::unique_ptr<design::Design> design;
  design::ModelSets sets;
  std::unique_ptr<control::ControllerSuite> suite;
  eval::Grid grid;
};

/// Loads the problem and derives the design, the tube sets (with `set_options`, see
/// set_bundle_options in command.h; an InvarianceError propagates: the caller reports it as
/// a finding), the controllers and the grid.
Prepared prepare(const std::string& file, const SweepArgs& args, StageTimer& timer,
                 const SetBundleOptions& set_options, control::ControllerOptions controller_options = {},
                 const design::DesignOptions& design_opts = {});

/// A progress callback that draws a bar on stderr when stderr is a terminal (else none).
std::function<void(std::int64_t, std::int64_t)> progress_bar(const std::string& label);

/// The check lines as the JSON array of certify and report.json ([{name, holds, finding_only,
/// detail}]) and the stage timings as an object {stage: seconds}.
nlohmann::json checks_json(const std::vector<io::CheckLine>& lines);
nlohmann::json timings_json(const std::vector<std::pair<std::string, double>>& stages);

/// The seconds of `stage` in `stages` (0 when it did not run).
double stage_seconds(const std::vector<std::pair<std::string, double>>& stages, const std::string& stage);

}  // namespace tubecert::cli
