// The evaluation report of `tubecert reproduce` (docs/method.md §5): the figures (SVG), the page
// (Markdown and one self-contained HTML file with the tables and the figures inline) and
// the comparison JSON of docs/evaluation.md. docs/evaluation.md "The report page" describes
// the page section by section.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/eval/checks.h"
#include "tubecert/eval/metrics.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/io/simulate_report.h"

namespace tubecert {
struct TheoremBounds;
}

namespace tubecert::io {

/// One verdict of `certify` and of the report's check table (eval/checks.h).
using CheckLine = eval::CheckLine;

/// Everything `tubecert reproduce` computed, by reference (the caller owns it).
struct Evaluation {
  const design::Design* design = nullptr;
  const design::ModelSets* sets = nullptr;
  const eval::Grid* grid = nullptr;
  const eval::SweepResult* sweep = nullptr;             ///< complete (not a shard)
  const eval::Metrics* metrics = nullptr;
  /// The runs from trajectory_x0 of every controller that can run, in kAllControllers order
  /// (RecordLevel::Full, exact margins); empty without evaluation.trajectory_x0.
  std::vector<NamedRun> trajectories;
  std::vector<CheckLine> checks;       ///< sets, W_ℓ1 estimators, proofs-check, sweep certificates
  std::vector<std::pair<std::string, double>> timings;  ///< stage → wall seconds, in run order
  std::string problem_file;            ///< as given on the command line
  std::string version;                 ///< tubecert's version
  /// The controllers of the seven that cannot run on the problem (unavailable_controllers of
  /// the sweep's suite): "unavailable" in the comparison JSON.
  std::vector<UnavailableController> unavailable;
  /// The bounds of docs/method.md §2.5 (the page's bounds table); null: the table is left out.
  const TheoremBounds* bounds = nullptr;
  /// W, W_ℓ1 and E_u with the three estimators (the page's disturbance table and the w(k),
  /// e_u(k) figure, whose worst runs are re-simulated from their scenarios); null: left out.
  const eval::DisturbanceReport* disturbance = nullptr;
  /// n >= 3: the pairs of axes (0-based, i < j) of the slice figures (reproduce --slice);
  /// empty: (x1, x2).
  std::vector<std::pair<int, int>> slices;
};

struct Figure {
  std::string file_name;  ///< e.g. "eval_sets_rmpc_l1.svg"
  std::string title;      ///< also the SVG's <title> (with the problem's name)
  std::string caption;    ///< what is drawn, every mark and colour; the page's figcaption (not in the SVG)
  std::string svg;
};

/// The figures of the evaluation, in the page's order (each when its data exist):
///   eval_trajectories.svg   n = 2: the state plane, every controller from trajectory_x0, x0 marked,
///                           arrows along the paths, with a zoom near the origin;
///   eval_states.svg         x_i(k) per state against X's bounds, and per tube controller the
///                           nominal x̄0*_i(k) with the tube band x̄0*(k) ⊕ Z projected on the axis;
///   eval_inputs.svg         the plant input u(k) against U and the outer signal v(k) against V;
///   eval_tubes.svg          n = 2: per tube controller, x(k), x̄0*(k) and every k-th x̄0*(k) ⊕ Z;
///   eval_controllable_sets.svg  n = 2: the seven K_N,δ (M22) and K_H (M24) as outlines;
///   eval_controllable_sets_slice[_xi_xj].svg  n >= 3: the same on 2-D slices (Evaluation::slices);
///   eval_sets_rmpc_l1.svg, eval_sets_rmpc.svg  n = 2: a model's exact sets with its grid points
///                           (feasible, and the validation's exceptions marked);
///   eval_sublevel_sets.svg  n = 2: V_δ(ζ) (M23) of L1AC and RMPC-L1;
///   eval_final_error.svg    the final-error distribution per controller (log scale, any n);
///   eval_disturbance.svg    w(k) of the worst runs of the three estimators against W_ℓ1, and e_u(k)
///                           against E_u;
///   eval_estimates.svg      θ̂(k), ξ̂(k) of the ℓ1 controllers against the true values and Θ, Ξ.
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
