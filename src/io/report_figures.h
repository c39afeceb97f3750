// What the figure files of the report share (internal to src/io): styles, the controllers'
// line patterns, and the figures of src/io/evaluation_signals.cpp (the runs from
// trajectory_x0 and the estimators' worst runs over time).
//
// Colours. A controller has one colour everywhere (svg::controller_colour) and one dash
// pattern (controller_dash), so that two lines that coincide stay distinguishable. Sets are
// drawn as outlines, not as translucent fills: a fill over a fill makes a colour that no
// legend names. Where a band is filled (a tube projected on an axis) it is alone in its panel,
// so the legend's swatch is the colour on the page.
#pragma once

#include <string>
#include <vector>

#include "io/svg_plot.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::io::figures {

svg::Style style(std::string fill, double fill_opacity, std::string stroke, double width, std::string dash = "");
/// P's vertices as a polygon (nothing when P is empty).
void draw_set(svg::Document& o, const svg::Frame& f, const Polytope& P, const svg::Style& style);
/// The controller's dash pattern ("" solid).
const std::string& controller_dash(control::ControllerKind kind);
/// "name: what" for a figure's <title>.
std::string figure_title(const Evaluation& ev, const std::string& what);
/// A number for a legend or label: six significant digits.
std::string short_number(double v);

/// n = 2, with trajectories: eval_trajectories.svg (every run in the state plane with a zoom)
/// and, when a tube controller ran, eval_tubes.svg.
std::vector<Figure> plane_trajectory_figures(const Evaluation& ev);
/// Any n, with trajectories: eval_states.svg and eval_inputs.svg.
std::vector<Figure> time_series_figures(const Evaluation& ev);
/// Any n: eval_disturbance.svg (needs Evaluation::disturbance) and, with trajectories of an ℓ1
/// controller, eval_estimates.svg.
std::vector<Figure> estimator_figures(const Evaluation& ev);

/// The state-plane figure of `simulate --svg` and of eval_trajectories.svg: X, each model's
/// X̄, every run with x0 marked and arrows along it, the origin, and a zoom near the origin.
/// With `tubes`, every k-th x̄0*(k) ⊕ Z of the tube runs as an outline (simulate --svg). A
/// non-empty `caption` is drawn under the legend (a figure that stands alone: simulate --svg;
/// the report page has its figcaption instead).
std::string trajectory_plane_svg(const design::Design& d, const design::ModelSets& sets,
                                 const std::vector<NamedRun>& runs, const std::string& title, bool tubes,
                                 const std::string& caption = "");
/// The caption of trajectory_plane_svg.
std::string trajectory_plane_caption(const design::Design& d, const std::vector<NamedRun>& runs, bool tubes);

}  // namespace tubecert::io::figures
