// The evaluation report of `tubecert reproduce` (docs/method.md §5): the figures (SVG), the page
// (Markdown and one self-contained HTML file with the tables and the figures inline) and
// the comparison JSON of docs/evaluation.md.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/simulate_report.h"

namespace tubecert::io {

/// One verdict of `certify` and of the report's check table.
struct CheckLine {
  std::string name;    ///< e.g. "sets rmpc_l1: A_K Z ⊕ W ⊆ Z"
  bool holds = true;
  bool finding_only = false;  ///< a finding that fails `certify` only with --strict
  std::string detail;  ///< margin, counts, where it failed
};

/// Everything `tubecert reproduce` computed, by reference (the caller owns it).
struct Evaluation {
  const design::Design* design = nullptr;
  const std::vector<design::TubeSets>* sets = nullptr;  ///< [rmpc, rmpc_l1]
  const eval::Grid* grid = nullptr;
  const eval::SweepResult* sweep = nullptr;             ///< complete (not a shard)
  const eval::Metrics* metrics = nullptr;
  std::vector<NamedRun> trajectories;  ///< RMPC, L1AC, RMPC-L1 from trajectory_x0 (RecordLevel::Full); may be empty
  std::vector<CheckLine> checks;       ///< sets, W_ℓ1 estimators, proofs-check, sweep certificates
  std::vector<std::pair<std::string, double>> timings;  ///< stage → wall seconds, in run order
  std::string problem_file;            ///< as given on the command line
  std::string version;                 ///< tubecert's version
  /// The controllers of the seven that cannot run on the problem (unavailable_controllers of
  /// the sweep's suite): "unavailable" in the comparison JSON.
  std::vector<UnavailableController> unavailable;
};

struct Figure {
  std::string file_name;  ///< e.g. "sets_rmpc_l1_grid.svg"
  std::string title;
  std::string caption;    ///< one or two sentences (also inside the SVG)
  std::string svg;
};

/// The figures of the evaluation (2-D problems; none otherwise), in this order:
///   eval_sets_rmpc_l1.svg       RMPC-L1's X, X̄, K_H, X̄f, Z with its feasible grid points;
///   eval_controllable_sets.svg  the seven controllable sets overlaid ((M22), and K_H for RMPC, RMPC-L1);
///   eval_sublevel_sets.svg      the sublevel sets (M23) of L1AC and RMPC-L1 for every ζ;
///   eval_trajectories.svg       RMPC, L1AC, RMPC-L1 from trajectory_x0 with a zoom (when given);
///   eval_final_error.svg        the final-error distribution per controller (log scale).
std::vector<Figure> evaluation_figures(const Evaluation& evaluation);

/// The comparison JSON object of docs/evaluation.md and docs/json.md (the envelope of `sweep`,
/// "controllers", "unavailable", "sublevel", "K_H_area", "validation", "grid_step", "n_grid",
/// "qp_count"; "timings" when with_timings) as text. The problem is evaluation.design->problem.
std::string comparison_json(const Evaluation& evaluation, bool with_timings, int indent = 2);

/// The comparison as plain-text tables (the sweep's and merge's text output).
std::string comparison_text(const Evaluation& evaluation);

/// The report as Markdown (figures referenced by file name) and as one HTML page with the
/// figures inline (no external resource: it opens with no network).
std::string report_markdown(const Evaluation& evaluation, const std::vector<Figure>& figures);
std::string report_html(const Evaluation& evaluation, const std::vector<Figure>& figures);

}  // namespace tubecert::io
