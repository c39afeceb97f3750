// The certification verdict as a library call: every stage `tubecert certify` runs (the
// premises of the ℓ1 theory, the exact set certificates of both tube models, the disturbance
// sets against their estimators, proofs-check, run logs, the grid sweep of the tube
// controllers with the validation of K_H, the runs from trajectory_x0), their check lines and
// the one rule that turns the lines into PASS or FAIL. `tubecert certify`, `tubecert
// reproduce`, `tubecert tune` and the Python module all call certify(); docs/evaluation.md
// ("certify") lists the lines and says what each proves.
//
// Library target tubecert::certify (it sits above tubecert::proofs_check, whose verdict is one
// of its lines).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tubecert/adaptive/bounds.h"
#include "tubecert/budget.h"
#include "tubecert/certify/run_logs.h"
#include "tubecert/design/design.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/checks.h"
#include "tubecert/eval/disturbance.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/simulate_report.h"
#include "tubecert/proofs_check/engine.h"

namespace tubecert::certify {

/// Wall time of named stages, in run order: certify's timings, and those of the commands.
class StageTimer {
 public:
  StageTimer() : last_(std::chrono::steady_clock::now()) {}
  /// Records the time since the previous mark (or construction) under `stage`; returns it.
  double mark(const std::string& stage);
  const std::vector<std::pair<std::string, double>>& stages() const { return stages_; }

 private:
  std::chrono::steady_clock::time_point last_;
  std::vector<std::pair<std::string, double>> stages_;
};

/// Which parts run and how. The defaults are `tubecert certify problem.yaml`.
struct Options {
  /// The grid step δ of X_δ; none: the problem's evaluation.grid_step.
  std::optional<Rational> grid_step;
  /// make_grid's options (which key the step came from, for its messages).
  eval::GridOptions grid;
  design::DesignOptions design;
  SetBundleOptions sets;
  /// The adversarial W_ℓ1 search (the slowest estimator).
  bool adversarial = true;
  /// The grid sweep with its trajectory certificates and the validation of K_H.
  bool sweep = true;
  /// Sweep all seven controllers (reproduce's comparison) instead of only the tube controllers
  /// (certify's checks). The check lines are the same: only tube controllers have certificates.
  bool sweep_all_controllers = false;
  /// The tube controllers swept without sweep_all_controllers (those whose tube fits): both by
  /// default; a caller that reads only one model's lines (tune's model gate) may name one.
  std::vector<control::ControllerKind> tube_controllers{control::ControllerKind::Rmpc,
                                                        control::ControllerKind::RmpcL1};
  /// The runs from evaluation.trajectory_x0 of every controller that can run, with one check
  /// line per tube controller (reproduce's trajectory table).
  bool trajectories = false;
  /// Findings (the random and adversarial estimators, W given against (M21a)) fail too.
  bool strict = false;
  /// Threads of the sweep and of proofs-check's scenarios (0: all cores); 1 also computes the two
  /// models' sets one after the other.
  int threads = 0;
  /// Run logs certified as check-run certifies them, one line each (read_logged_run first: a
  /// bad log is bad input before any work). Certified in place.
  std::vector<LoggedRun>* run_logs = nullptr;
  /// The sweep's progress (points done, total); may be empty.
  std::function<void(std::int64_t, std::int64_t)> progress;
  /// What the call may spend (its time from the call's start, the size limits of the exact
  /// sets), in force for the call only (BudgetScope); reaching it throws LimitError. None: the
  /// budget already in force in the process (the CLI's --time-limit and --max-* options).
  std::optional<Budget> budget;
};

/// Everything certify() computed, with its lines and verdict. Owned by the report.
struct Report {
  Problem problem;
  TheoremBounds bounds;
  std::shared_ptr<const design::Design> design;
  /// A model whose tube does not fit is a stand-in (TubeSets::fits() false).
  design::ModelSets sets;
  eval::DisturbanceReport disturbance;
  proofs::ProofsCheckReport proofs;
  eval::Grid grid;
  /// The controllers of the seven that cannot run on this problem (with the reason).
  std::vector<io::UnavailableController> unavailable;
  /// With Options::sweep (and a tube controller that can run, or sweep_all_controllers).
  std::optional<eval::SweepResult> sweep;
  std::optional<eval::Metrics> metrics;
  /// With Options::trajectories and evaluation.trajectory_x0: kAllControllers order.
  std::vector<io::NamedRun> trajectories;
  /// In stage order: bounds, sets, disturbance, proofs-check, run logs, sweep, trajectories.
  std::vector<eval::CheckLine> checks;
  /// Wall time of each stage in run order (seconds).
  std::vector<std::pair<std::string, double>> timings;
  bool strict = false;

  /// The one pass rule: every line holds, or it is a finding and the run is not strict.
  bool passed() const { return eval::passes(checks, strict); }
};

/// Runs every stage of `options` on `problem`. Bad input throws InputError (kind bad input),
/// a limit LimitError; a premise that fails or a tube that does not fit is a failing line of the
/// report, not an exception.
Report certify(const Problem& problem, const Options& options = {});

}  // namespace tubecert::certify
