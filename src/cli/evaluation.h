// What the evaluation commands (sweep, merge, certify, reproduce) share: the problem with
// its design, sets, controllers and grid, built once per run with the wall time of each
// stage; the --grid-step / --threads options; the progress bar on stderr.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli/command.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::proofs {
struct ProofsCheckReport;
}

namespace tubecert::cli {

/// Wall time of named stages, in run order.
class StageTimer {
 public:
  StageTimer() : last_(std::chrono::steady_clock::now()) {}
  /// Records the time since the previous mark (or construction) under `stage`.
  double mark(const std::string& stage);
  const std::vector<std::pair<std::string, double>>& stages() const { return stages_; }

 private:
  std::chrono::steady_clock::time_point last_;
  std::vector<std::pair<std::string, double>> stages_;
};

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
  std::vector<design::TubeSets> sets;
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

/// The sweep's check lines: one per tube controller ("sweep RMPC-L1: trajectory
/// certificates at every feasible grid point") and the validation.
std::vector<io::CheckLine> sweep_checks(const eval::SweepResult& sweep, const eval::Grid& grid,
                                        const std::optional<eval::Metrics>& metrics,
                                        const std::vector<control::ControllerKind>& kinds);

/// One line per set certificate of docs/method.md §6, for both tube models ("sets rmpc_l1: A_K Z ⊕ W ⊆ Z"),
/// and for a model whose tube does not fit (a stand-in of compute_tube_sets_all) the failing
/// line of tube_fit_checks instead.
std::vector<io::CheckLine> set_checks(const std::vector<design::TubeSets>& sets);

/// A failing line per model whose tube does not fit: "sets rmpc_l1: the tube fits in the
/// constraints and a terminal set exists", with the numbers of the InvarianceError.
std::vector<io::CheckLine> tube_fit_checks(const std::vector<design::TubeSets>& sets);

/// The premises of the ℓ1 theory that `bounds` reports as findings, as check lines
/// (λθ < 1 (M10), Assumption A2 (M13)): certify and reproduce list the same verdicts.
std::vector<io::CheckLine> bounds_checks(const TheoremBounds& bounds);

/// The disturbance sets against the estimates (docs/evaluation.md, `certify`): W_ℓ1 contains
/// the (M21b) experiment's box (a check: it fails when a given W_ℓ1 is too small); W contains
/// the (M21a) box when W is given, and W_ℓ1 contains the random and adversarial estimates'
/// boxes (findings: they fail `certify` only with --strict).
std::vector<io::CheckLine> disturbance_checks(const design::Design& design, const eval::DisturbanceReport& report);

/// The check lines as the JSON array of certify and report.json ([{name, holds, finding_only,
/// detail}]) and the stage timings as an object {stage: seconds}, both as JSON text.
std::string checks_json_text(const std::vector<io::CheckLine>& lines);
std::string timings_json_text(const std::vector<std::pair<std::string, double>>& stages);

/// The proofs-check verdict as one line: no violation of a check whose premise holds.
std::vector<io::CheckLine> proofs_check_lines(const proofs::ProofsCheckReport& report);

}  // namespace tubecert::cli
