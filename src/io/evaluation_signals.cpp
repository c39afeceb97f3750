// The figures of the report that follow signals over time or along a path (src/io/report_figures.h):
// the runs from trajectory_x0 in the state plane and per state, their inputs, the ℓ1 layer's
// estimates, and the estimators' worst one-step model errors.
//
// Data. Everything drawn is what the runs recorded (sim::ClosedLoopRun with RecordLevel::Full:
// x(k), u(k), v(k), x̄0*(k)), except two things that the closed loop does not keep and that are
// recomputed here from what it does keep, without touching a verdict:
//   - θ̂(k), ξ̂(k) of an ℓ1 run: the ℓ1 loop is replayed (sim::simulate_l1_loop) with the run's
//     own reference v(k), from its x0, on the problem's true plant, and drawn only when the
//     replay gives the recorded states bit for bit (the same operations in the same order);
//   - w(k) and e_u(k) of an estimator's worst run: the run is re-simulated from its scenario
//     (eval::simulate_scenario), as the estimators themselves replay their maximisers.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/report_figures.h"
#include "tubecert/sim/l1_loop.h"

namespace tubecert::io::figures {
namespace {

using control::ControllerKind;

// ---- panels of signals over k ----------------------------------------------------------------

struct Series {
  std::vector<double> t, y;
  svg::Style style;
  bool dots = false;    ///< a dot at every sample
  bool stairs = false;  ///< y(k) held over [k, k+1) (an input)
};

struct HLine {
  double y = 0;
  svg::Style style;
  /// A bound that may stay outside the frame when it would squash the signals (a tenth of the
  /// frame or less): then the panel's title names it instead.
  std::string far_label{};  // a default: most lines are given as {y, style}
};

struct Band {  ///< the area between lo(t) and hi(t)
  std::vector<double> t, lo, hi;
  svg::Style style;
};

struct Panel {
  std::string title, y_label;
  std::vector<HLine> hlines;
  std::vector<Band> bands;
  std::vector<Series> series;
  std::vector<std::pair<double, double>> circled;  ///< (t, y) marked by a black circle
};

// The y range of a panel: its signals and bands, and every bound line unless a far one would
// leave the signals less than a quarter of the frame (then `far` lists it).
std::pair<double, double> y_range(const Panel& p, std::vector<const HLine*>* far = nullptr) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto take = [&](double v, double& l, double& h) {
    if (std::isfinite(v)) l = std::min(l, v), h = std::max(h, v);
  };
  for (const Band& b : p.bands)
    for (std::size_t i = 0; i < b.t.size(); ++i) take(b.lo[i], lo, hi), take(b.hi[i], lo, hi);
  for (const Series& s : p.series)
    for (double v : s.y) take(v, lo, hi);
  double all_lo = lo, all_hi = hi;
  for (const HLine& h : p.hlines) take(h.y, all_lo, all_hi);
  const bool data = lo <= hi && hi - lo > 1e-12 * std::max(1.0, std::abs(hi));
  if (data && (all_hi - all_lo) > 4 * (hi - lo)) {
    // Keep the near bounds, leave out the far ones.
    double l = lo, h = hi;
    for (const HLine& line : p.hlines)
      if (line.far_label.empty()) take(line.y, l, h);
    if ((h - l) <= 4 * (hi - lo)) {
      for (const HLine& line : p.hlines)
        if (!line.far_label.empty() && (line.y < l || line.y > h) && far) far->push_back(&line);
      all_lo = l, all_hi = h;
    }
  }
  lo = all_lo, hi = all_hi;
  if (!(lo <= hi)) return {-1, 1};
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double d = std::max(std::abs(hi) * 0.1, 1e-9);
    return {lo - d, hi + d};
  }
  return svg::padded(lo, hi, 0.06);
}

void draw_panel(svg::Document& o, const svg::Frame& f, const Panel& p, const std::string& x_label,
                const std::vector<const HLine*>& far) {
  svg::AxisOptions ax;
  ax.title = p.title;
  ax.x_label = x_label;
  ax.y_label = p.y_label;
  ax.x_ticks = 8;
  ax.y_ticks = 5;
  ax.origin_axes = true;
  o.axes(f, ax);
  o.begin_clip(f);
  for (const Band& b : p.bands) {
    if (b.t.empty()) continue;
    Eigen::MatrixXd P(static_cast<Eigen::Index>(2 * b.t.size()), 2);
    const auto m = static_cast<Eigen::Index>(b.t.size());
    for (Eigen::Index i = 0; i < m; ++i) {
      P.row(i) << b.t[static_cast<std::size_t>(i)], b.hi[static_cast<std::size_t>(i)];
      P.row(2 * m - 1 - i) << b.t[static_cast<std::size_t>(i)], b.lo[static_cast<std::size_t>(i)];
    }
    o.polygon(f, P, b.style);
  }
  for (const HLine& h : p.hlines) o.line(f.box.x, f.py(h.y), f.box.x + f.box.w, f.py(h.y), h.style);
  for (const Series& s : p.series) {
    if (s.t.empty()) continue;
    Eigen::MatrixXd P;
    if (s.stairs) {
      P.resize(static_cast<Eigen::Index>(2 * s.t.size()), 2);
      for (std::size_t i = 0; i < s.t.size(); ++i) {
        P.row(static_cast<Eigen::Index>(2 * i)) << s.t[i], s.y[i];
        P.row(static_cast<Eigen::Index>(2 * i + 1)) << s.t[i] + 1, s.y[i];
      }
    } else {
      P.resize(static_cast<Eigen::Index>(s.t.size()), 2);
      for (std::size_t i = 0; i < s.t.size(); ++i) P.row(static_cast<Eigen::Index>(i)) << s.t[i], s.y[i];
    }
    o.polyline(f, P, s.style);
    if (s.dots || s.t.size() <= 2) {  // a run of one or two steps is seen by its dots
      Eigen::MatrixXd D(static_cast<Eigen::Index>(s.t.size()), 2);
      for (std::size_t i = 0; i < s.t.size(); ++i) D.row(static_cast<Eigen::Index>(i)) << s.t[i], s.y[i];
      o.circles(f, D, s.t.size() <= 2 ? 3.5 : 2.2, style(s.style.stroke, 1, "none", 0));
    }
  }
  for (const auto& [t, y] : p.circled) {
    Eigen::MatrixXd D(1, 2);
    D << t, y;
    o.circles(f, D, 5.5, style("none", 1, "#000000", 1.5), "class=\"maximum\"");
  }
  o.end_clip();
  // Bounds left out of the frame (they would squash the signals), named under the axis label.
  std::string names;
  for (const HLine* h : far)
    if (names.find(h->far_label) == std::string::npos) names += (names.empty() ? "" : "; ") + h->far_label;
  if (!names.empty())
    o.text(f.box.x, f.box.y + f.box.h + 50, "off the frame: " + names,
           "font-size=\"10\" fill=\"#555\" font-style=\"italic\"");
}

// Panels in a grid of `cols` columns of w × h pixels from `top`; t from t_lo to t_hi.
// Returns the y below the last row's axis labels.
double draw_grid(svg::Document& o, double top, const std::vector<Panel>& panels, int cols, double w, double h,
                 double t_lo, double t_hi, const std::string& x_label) {
  const double left = 85, col_gap = 95, row_pitch = h + 80;
  double bottom = top;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    svg::Frame f;
    f.box = {left + c * (w + col_gap), top + 22 + r * row_pitch, w, h};
    f.xlo = t_lo, f.xhi = t_hi;
    std::vector<const HLine*> far;
    std::tie(f.ylo, f.yhi) = y_range(panels[i], &far);
    draw_panel(o, f, panels[i], x_label, far);
    bottom = std::max(bottom, f.box.y + f.box.h + 56);
  }
  return bottom;
}

double grid_width(int cols, double w) { return 85 + cols * w + (cols - 1) * 95 + 30; }

svg::Style line_style(ControllerKind k, double width = 1.6) {
  return style("none", 1, svg::controller_colour(k), width, controller_dash(k));
}

std::vector<double> iota(std::size_t n, double from = 0) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = from + static_cast<double>(i);
  return t;
}

// The bounds of a 1-D set or an axis of a polytope, as doubles.
std::pair<double, double> axis_bounds(const Polytope& P, Eigen::Index i) {
  const auto [lo, hi] = P.bounding_box();
  return {to_double(lo(i)), to_double(hi(i))};
}

const design::TubeSets* tube_of(const Evaluation& ev, ControllerKind k) {
  if (!ev.sets || !control::is_tube(k)) return nullptr;
  const design::TubeSets& t = (*ev.sets)[control::model_of(k)];
  return t.fits() ? &t : nullptr;
}

std::string state_name(Eigen::Index i) { return fmt::format("x{}", i + 1); }

const char* kXColour = "#000000";

// ---- eval_states.svg -------------------------------------------------------------------------

Figure states_figure(const Evaluation& ev) {
  const design::Design& d = *ev.design;
  const Eigen::Index n = d.problem.n();
  const Polytope X = design::to_polytope(d.problem.X);
  const bool box = d.problem.X.box_lo.has_value();
  int N = d.problem.N;
  // Columns: every controller, then each tube controller that ran with its tube.
  std::vector<ControllerKind> tubes;
  for (const auto& [k, run] : ev.trajectories)
    if (tube_of(ev, k) && !run.steps.empty()) tubes.push_back(k);
  const int cols = 1 + static_cast<int>(tubes.size());
  std::vector<Panel> panels;
  const svg::Style sX = style("none", 1, kXColour, 1.4);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto [xlo, xhi] = axis_bounds(X, i);
    Panel all;
    all.title = fmt::format("{}(k), every controller", state_name(i));
    all.y_label = state_name(i);
    const std::string xname = fmt::format("{} ∈ [{:.4g}, {:.4g}]", box ? "X: " + state_name(i) : "X's box: " + state_name(i),
                                          xlo, xhi);
    all.hlines = {{xlo, sX, xname}, {xhi, sX, xname}};
    for (const auto& [k, run] : ev.trajectories) {
      Series s{iota(run.x.size()), {}, line_style(k), true, false};
      for (const Eigen::VectorXd& x : run.x) s.y.push_back(x(i));
      all.series.push_back(std::move(s));
    }
    panels.push_back(std::move(all));
    for (ControllerKind k : tubes) {
      const design::TubeSets& ts = *tube_of(ev, k);
      const sim::ClosedLoopRun* run = nullptr;
      for (const auto& [kk, r] : ev.trajectories)
        if (kk == k) run = &r;
      const std::string& c = svg::controller_colour(k);
      QVector e = QVector::Zero(n);
      e(i) = 1;
      const double z_hi = to_double(ts.sets.Z_support(e)), z_lo = -to_double(ts.sets.Z_support(QVector(-e)));
      const auto [xb_lo, xb_hi] = axis_bounds(ts.sets.X_bar, i);
      Panel p;
      p.title = fmt::format("{}(k), {} with its tube", state_name(i), control::name(k));
      p.y_label = state_name(i);
      const std::string xbname = fmt::format("X̄: {} ∈ [{:.4g}, {:.4g}]", state_name(i), xb_lo, xb_hi);
      p.hlines = {{xlo, sX, xname}, {xhi, sX, xname}, {xb_lo, style("none", 1, "#555555", 1.2, "6 4"), xbname},
                  {xb_hi, style("none", 1, "#555555", 1.2, "6 4"), xbname}};
      Band band;
      band.style = style(c, 0.18, "none", 0);
      Series nominal{{}, {}, style("none", 1, c, 1.4, "5 3"), false, false};
      for (const sim::StepRecord& s : run->steps)
        if (s.has_plan && s.x0_star.size() == n) {
          band.t.push_back(s.k);
          band.lo.push_back(s.x0_star(i) + z_lo);
          band.hi.push_back(s.x0_star(i) + z_hi);
          nominal.t.push_back(s.k);
          nominal.y.push_back(s.x0_star(i));
        }
      p.bands.push_back(std::move(band));
      p.series.push_back(std::move(nominal));
      Series s{iota(run->x.size()), {}, style("none", 1, c, 1.6), true, false};
      for (const Eigen::VectorXd& x : run->x) s.y.push_back(x(i));
      p.series.push_back(std::move(s));
      panels.push_back(std::move(p));
    }
  }
  const double w = cols == 1 ? 760 : cols == 2 ? 440 : 330, h = 170;
  svg::Document o(grid_width(cols, w), 0, "ev-states");
  o.set_title(figure_title(ev, "the states x(k) of every run from trajectory_x0"));
  double y = draw_grid(o, 8, panels, cols, w, h, 0, N, "step k");
  std::vector<svg::LegendEntry> legend;
  for (const auto& [k, run] : ev.trajectories)
    legend.push_back({fmt::format("{}{}", control::name(k), run.feasible ? "" : " (infeasible)"), line_style(k, 2.2),
                      svg::LegendEntry::Kind::Line});
  legend.push_back({box ? "X's bounds" : "bounding box of X", style("none", 1, kXColour, 1.4), svg::LegendEntry::Kind::Line});
  if (!tubes.empty()) {
    legend.push_back({"X̄ = X ⊖ Z of the model (bounding box)", style("none", 1, "#555555", 1.2, "6 4"),
                      svg::LegendEntry::Kind::Line});
    for (ControllerKind k : tubes) {
      const std::string& c = svg::controller_colour(k);
      legend.push_back({fmt::format("{}: nominal x̄0*(k)", control::name(k)), style("none", 1, c, 1.4, "5 3"),
                        svg::LegendEntry::Kind::Line});
      legend.push_back({fmt::format("{}: tube x̄0*(k) ⊕ Z on the axis", control::name(k)), style(c, 0.18, "none", 0),
                        svg::LegendEntry::Kind::Swatch});
    }
  }
  const int lcols = std::max(1, static_cast<int>((o.width() - 80) / 330));
  y = o.legend(85, y + 16, legend, lcols, 330);
  o.set_height(y + 10);
  Figure fig;
  fig.file_name = "eval_states.svg";
  fig.title = "States over time";
  fig.caption = fmt::format(
      "Each state x_i(k) against the step k (k = 0..N, N = {} the simulation length) of the closed-loop runs from "
      "trajectory_x0 = ({}) with the true θ, ξ; one row per state. Left column: every controller (a dot per step; a run "
      "that stops early ends where it stopped), with the bounds of X{}. {}",
      N,
      [&] {
        std::string s;
        for (Eigen::Index i = 0; i < n; ++i)
          s += fmt::format("{}{}", i ? ", " : "", short_number(ev.trajectories.front().second.x0(i)));
        return s;
      }(),
      box ? "" : " (its bounding box)",
      tubes.empty() ? std::string("No tube controller ran.")
                    : std::string("Other columns: a tube controller's own run (solid), its nominal state x̄0*(k) (dashed) and "
                                  "the tube x̄0*(k) ⊕ Z projected on the axis (shaded band): the tube's claim is that x(k) "
                                  "stays in the band, and x̄0*(k) in X̄ (grey dashed)."));
  fig.svg = o.str();
  return fig;
}

// ---- eval_inputs.svg -------------------------------------------------------------------------

Figure inputs_figure(const Evaluation& ev) {
  const design::Design& d = *ev.design;
  const int N = d.problem.N;
  const double ulo = to_double(d.problem.U.lo), uhi = to_double(d.problem.U.hi);
  const double vlo = to_double(d.problem.V.lo), vhi = to_double(d.problem.V.hi);
  const svg::Style sU = style("none", 1, kXColour, 1.4), sV = style("none", 1, "#555555", 1.4, "6 4");
  Panel pu, pv;
  pu.title = "plant input u(k)";
  pu.y_label = "u";
  pu.hlines = {{ulo, sU}, {uhi, sU}};
  pv.title = "outer signal v(k) (the reference r(k) of an ℓ1 controller)";
  pv.y_label = "v";
  pv.hlines = {{vlo, sV}, {vhi, sV}};
  for (const auto& [k, run] : ev.trajectories) {
    pu.series.push_back({iota(run.u.size()), run.u, line_style(k), false, true});
    pv.series.push_back({iota(run.v.size()), run.v, line_style(k), false, true});
  }
  const double w = 760, h = 190;
  svg::Document o(grid_width(1, w), 0, "ev-inputs");
  o.set_title(figure_title(ev, "the plant input u(k) and the outer signal v(k)"));
  double y = draw_grid(o, 8, {pu, pv}, 1, w, h, 0, N, "step k");
  std::vector<svg::LegendEntry> legend;
  for (const auto& [k, run] : ev.trajectories)
    legend.push_back({control::name(k), line_style(k, 2.2), svg::LegendEntry::Kind::Line});
  legend.push_back({fmt::format("U = [{}, {}] (plant-input bound)", short_number(ulo), short_number(uhi)), sU,
                    svg::LegendEntry::Kind::Line});
  legend.push_back({fmt::format("V = [{}, {}] (outer-signal bound)", short_number(vlo), short_number(vhi)), sV,
                    svg::LegendEntry::Kind::Line});
  y = o.legend(85, y + 16, legend, 3, 290);
  o.set_height(y + 10);
  Figure fig;
  fig.file_name = "eval_inputs.svg";
  fig.title = "Inputs over time";
  fig.caption = fmt::format(
      "Top: the plant input u(k), held over each step, against U; it is u = −k_mᵀx + v without an ℓ1 layer and "
      "u = −k_mᵀx + u_a with one (docs/method.md §4). Bottom: the outer controller's signal v(k) against V (for an ℓ1 "
      "controller the reference it sends to the ℓ1 layer; L1AC has no outer controller, v ≡ 0). A run is feasible "
      "when u(k) ∈ U at every step, feasible (outer) when v(k) ∈ V; N = {}.",
      N);
  fig.svg = o.str();
  return fig;
}

}  // namespace

// Every run has the problem's dimension (the figures index x(k) by the problem's states).
bool runs_fit(const Evaluation& ev) {
  for (const auto& [k, run] : ev.trajectories)
    if (run.x0.size() != ev.design->problem.n()) return false;
  return true;
}

std::vector<Figure> time_series_figures(const Evaluation& ev) {
  if (!ev.design || ev.trajectories.empty() || !runs_fit(ev)) return {};
  return {states_figure(ev), inputs_figure(ev)};
}

// ---- eval_disturbance.svg, eval_estimates.svg ---------------------------------------------------

namespace {

struct Worst {
  std::string label;
  std::string colour;
  sim::L1Run run;
  int step = -1;
};

Figure disturbance_figure(const Evaluation& ev) {
  const design::Design& d = *ev.design;
  const eval::DisturbanceReport& dr = *ev.disturbance;
  const eval::DisturbanceSetup& setup = d.loop;
  const Eigen::Index n = d.problem.n();
  const double k_g = setup.design.k_g;
  // The worst runs by ‖w(k)‖∞ of each estimator, re-simulated from their scenarios.
  std::vector<Worst> w_runs, e_runs;
  auto add = [&](std::vector<Worst>& to, const std::string& label, const std::string& colour, const eval::WorstCase& wc) {
    if (wc.step < 0 || wc.scenario.r.empty()) return;
    to.push_back({label, colour, eval::simulate_scenario(setup, wc.scenario), wc.step});
  };
  const std::string cE = "#0072b2", cR = "#e69f00", cA = "#cc79a7";
  add(w_runs, "(M21b) experiment: its worst run", cE, dr.experiment.argmax);
  if (dr.has_random) add(w_runs, "random estimate: its worst run", cR, dr.random.argmax);
  if (dr.has_adversarial) add(w_runs, "adversarial search: its worst run", cA, dr.adversarial.worst);
  auto e_worst = [](const eval::InputErrorRange& r) -> const eval::WorstCase& {
    return std::abs(r.hi) >= std::abs(r.lo) ? r.at_hi : r.at_lo;
  };
  add(e_runs, "(M21b) experiment", cE, e_worst(dr.experiment.e_u));
  if (dr.has_random) add(e_runs, "random estimate", cR, e_worst(dr.random.e_u));
  if (dr.has_adversarial) add(e_runs, "adversarial search", cA, e_worst(dr.adversarial.e_u));

  const svg::Style sW = style("none", 1, kXColour, 1.5), sBox = style("none", 1, "#555555", 1.2, "6 4");
  const bool W_given = d.problem.W_l1_given.has_value();
  std::vector<Panel> panels;
  int t_max = 1;
  for (Eigen::Index i = 0; i < n; ++i) {
    Panel p;
    p.title = fmt::format("w{}(k)", i + 1);
    p.y_label = fmt::format("w{}", i + 1);
    const auto [lo, hi] = axis_bounds(d.rmpc_l1.W, i);
    p.hlines = {{lo, sW}, {hi, sW}};
    if (W_given) p.hlines.push_back({dr.experiment.lo(i), sBox}), p.hlines.push_back({dr.experiment.hi(i), sBox});
    for (const Worst& r : w_runs) {
      Series s{iota(r.run.w.size()), {}, style("none", 1, r.colour, 1.6), true, false};
      for (const Eigen::VectorXd& w : r.run.w) s.y.push_back(w(i));
      t_max = std::max(t_max, static_cast<int>(r.run.w.size()));
      p.series.push_back(std::move(s));
    }
    panels.push_back(std::move(p));
  }
  if (d.rmpc_l1.E_u) {
    Panel p;
    p.title = "e_u(k) = u_a(k) − k_g r(k)";
    p.y_label = "e_u";
    const auto [lo, hi] = axis_bounds(*d.rmpc_l1.E_u, 0);
    p.hlines = {{lo, sW}, {hi, sW}};
    if (d.problem.E_u_given)
      p.hlines.push_back({-dr.experiment.e_u.max_abs(), sBox}), p.hlines.push_back({dr.experiment.e_u.max_abs(), sBox});
    for (const Worst& r : e_runs) {
      Series s{iota(r.run.r.size()), {}, style("none", 1, r.colour, 1.6), true, false};
      for (std::size_t k = 0; k < r.run.r.size(); ++k) s.y.push_back(eval::input_error(r.run, k, k_g));
      t_max = std::max(t_max, static_cast<int>(r.run.r.size()));
      p.series.push_back(std::move(s));
    }
    panels.push_back(std::move(p));
  }
  // The maxima, circled.
  for (Eigen::Index i = 0; i < n; ++i)
    for (const Worst& r : w_runs)
      if (r.step >= 0 && static_cast<std::size_t>(r.step) < r.run.w.size()) {
        const double v = r.run.w[static_cast<std::size_t>(r.step)](i);
        if (std::abs(v) >= r.run.w[static_cast<std::size_t>(r.step)].lpNorm<Eigen::Infinity>() * (1 - 1e-12))
          panels[static_cast<std::size_t>(i)].circled.emplace_back(r.step, v);
      }
  const int cols = panels.size() > 2 ? 2 : static_cast<int>(panels.size());
  const double w = cols == 1 ? 760 : 440, h = 180;
  svg::Document o(grid_width(cols, w), 0, "ev-dist");
  o.set_title(figure_title(ev, "the one-step model errors w(k) and input errors e_u(k) of the estimators' worst runs"));
  double y = draw_grid(o, 8, panels, cols, w, h, 0, t_max, "step k");
  std::vector<svg::LegendEntry> legend;
  for (const Worst& r : w_runs)
    legend.push_back({r.label, style("none", 1, r.colour, 2.2), svg::LegendEntry::Kind::Line});
  legend.push_back({fmt::format("W_l1 used ({})", W_given ? "given" : "the experiment's box"), sW, svg::LegendEntry::Kind::Line});
  if (W_given) legend.push_back({"the experiment's box", sBox, svg::LegendEntry::Kind::Line});
  if (d.rmpc_l1.E_u) {
    legend.push_back({fmt::format("E_u used ({})", d.problem.E_u_given ? "given" : "the experiment's"), sW,
                      svg::LegendEntry::Kind::Line});
    if (d.problem.E_u_given) legend.push_back({"the experiment's E_u", sBox, svg::LegendEntry::Kind::Line});
  }
  legend.push_back({"the maximum ‖w(k)‖∞ of the run", style("none", 1, "#000000", 1.5), svg::LegendEntry::Kind::Circle});
  y = o.legend(85, y + 16, legend, 2, 420);
  o.set_height(y + 10);
  Figure fig;
  fig.file_name = "eval_disturbance.svg";
  fig.title = "Model errors of the worst runs";
  fig.caption = fmt::format(
      "The one-step model error w(k) = x(k+1) − (A_m x(k) + b_l1 r(k)) of the ℓ1 loop (M21b), per component, along the "
      "run in which each estimator found its largest ‖w(k)‖∞ (circled), re-simulated from that run's scenario (x0, θ, "
      "ξ, r(k)), against W_l1 as the tube of RMPC-L1 uses it{}.{} The adversarial search's runs end at the step it "
      "maximised (a run of one step is a dot). docs/disturbance.md says what each estimate guarantees.",
      W_given ? " (given in the problem file; the experiment's own box dashed)" : "",
      d.rmpc_l1.E_u ? " Last panel: the ℓ1 layer's input error e_u(k) along the run with each estimator's largest |e_u|, "
                      "against E_u (the premise of RMPC-L1's plant-input tube)."
                    : "");
  if (!dr.has_adversarial || !dr.has_random)
    fig.caption += fmt::format(" Not run here: {}.", !dr.has_random && !dr.has_adversarial ? "the random estimate and the adversarial search"
                                                   : !dr.has_random                         ? "the random estimate"
                                                                                            : "the adversarial search (--no-adversarial)");
  fig.svg = o.str();
  return fig;
}

Figure estimates_figure(const Evaluation& ev, std::vector<std::pair<ControllerKind, sim::L1Run>> replays,
                        const std::vector<ControllerKind>& not_replayed) {
  const design::Design& d = *ev.design;
  const Problem& p = d.problem;
  const Eigen::Index n = p.n();
  const svg::Style sBound = style("none", 1, kXColour, 1.4), sTrue = style("none", 1, "#555555", 1.6, "7 4");
  std::vector<Panel> panels;
  for (Eigen::Index i = 0; i <= n; ++i) {
    const bool xi = i == n;
    Panel pan;
    pan.title = xi ? "ξ̂(k), with Ξ and the true ξ" : fmt::format("θ̂{0}(k), with Θ's interval for θ{0} and the true θ{0}", i + 1);
    pan.y_label = xi ? "ξ̂" : fmt::format("θ̂{}", i + 1);
    const double lo = to_double(xi ? p.Xi.lo : p.theta_lo(i)), hi = to_double(xi ? p.Xi.hi : p.theta_hi(i));
    pan.hlines = {{lo, sBound}, {hi, sBound}, {to_double(xi ? p.xi_true : p.theta_true(i)), sTrue}};
    for (const auto& [k, r] : replays) {
      Series s{iota(r.rho_hat.size()), {}, line_style(k), true, false};
      for (const Eigen::VectorXd& rho : r.rho_hat) s.y.push_back(rho(i));
      pan.series.push_back(std::move(s));
    }
    panels.push_back(std::move(pan));
  }
  const int cols = n + 1 > 2 ? 2 : static_cast<int>(n + 1);
  const double w = 440, h = 170;
  svg::Document o(grid_width(cols, w), 0, "ev-est");
  o.set_title(figure_title(ev, "the adaptive estimates θ̂(k), ξ̂(k) against the true values and Θ, Ξ"));
  double y = draw_grid(o, 8, panels, cols, w, h, 0, p.N, "step k");
  std::vector<svg::LegendEntry> legend;
  for (const auto& [k, r] : replays) legend.push_back({control::name(k), line_style(k, 2.2), svg::LegendEntry::Kind::Line});
  legend.push_back({"Θ, Ξ (the bounds the estimator projects onto)", sBound, svg::LegendEntry::Kind::Line});
  legend.push_back({"the true θ_i, ξ of the plant", sTrue, svg::LegendEntry::Kind::Line});
  y = o.legend(85, y + 16, legend, 3, 330);
  o.set_height(y + 10);
  Figure fig;
  fig.file_name = "eval_estimates.svg";
  fig.title = "Adaptive estimates over time";
  fig.caption = fmt::format(
      "The estimates ρ̂(k) = [θ̂(k); ξ̂(k)] of the estimator (M5) in the ℓ1 controllers' runs from trajectory_x0, one panel "
      "per component, against the true θ, ξ of the plant (dashed) and the box Θ×Ξ (solid) the projection keeps them "
      "in; ρ̂(0) = rho_hat0. The estimates are replayed from each run's recorded reference v(k) and match its states "
      "bit for bit.{}",
      not_replayed.empty() ? std::string()
                           : " Not drawn (the replay did not reproduce the run): " + [&] {
                               std::string s;
                               for (ControllerKind k : not_replayed) s += (s.empty() ? "" : ", ") + std::string(control::name(k));
                               return s + ".";
                             }());
  fig.svg = o.str();
  return fig;
}

}  // namespace

std::vector<Figure> estimator_figures(const Evaluation& ev) {
  std::vector<Figure> out;
  if (!ev.design || !ev.design->has_tube_models || !runs_fit(ev)) return out;
  if (ev.disturbance) out.push_back(disturbance_figure(ev));
  std::vector<std::pair<ControllerKind, sim::L1Run>> replays;
  std::vector<ControllerKind> not_replayed;
  const sim::Plant plant = sim::Plant::from_problem(ev.design->problem);
  for (const auto& [k, run] : ev.trajectories) {
    if (!control::has_l1_layer(k)) continue;
    sim::L1Run r = sim::simulate_l1_loop(ev.design->loop.design, plant, run.x0, run.v);
    bool same = r.x.size() == run.x.size();
    for (std::size_t i = 0; same && i < r.x.size(); ++i) same = r.x[i] == run.x[i];
    for (std::size_t i = 0; same && i < r.u.size() && i < run.u.size(); ++i) same = r.u[i] == run.u[i];
    if (same)
      replays.emplace_back(k, std::move(r));
    else
      not_replayed.push_back(k);
  }
  if (!replays.empty() || !not_replayed.empty()) out.push_back(estimates_figure(ev, std::move(replays), not_replayed));
  return out;
}

// ---- the state plane (n = 2) -----------------------------------------------------------------------

namespace {

struct PlaneOptions {
  bool tubes = false;    ///< every k-th x̄0*(k) ⊕ Z as an outline, and the nominal x̄0*(k)
  bool zoom = false;     ///< a zoom panel: no sets but X's outline where visible
};

// The plans (indices among the steps with a plan) whose tube is drawn: every m-th, m chosen
// so that about six are, the last included.
std::vector<std::size_t> tube_steps(std::size_t plans) {
  std::vector<std::size_t> s;
  if (plans == 0) return s;
  const std::size_t stride = std::max<std::size_t>(1, (plans + 5) / 6);
  for (std::size_t i = 0; i < plans; i += stride) s.push_back(i);
  if (s.back() != plans - 1) s.push_back(plans - 1);
  return s;
}

Eigen::MatrixXd states_of(const sim::ClosedLoopRun& r) {
  Eigen::MatrixXd P(static_cast<Eigen::Index>(r.x.size()), 2);
  for (std::size_t i = 0; i < r.x.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = r.x[i].head<2>().transpose();
  return P;
}

void plane_panel(svg::Document& o, const svg::Frame& f, const design::Design& d, const design::ModelSets& sets,
                 const std::vector<NamedRun>& runs, const std::string& title, const PlaneOptions& opt) {
  svg::AxisOptions axes;
  axes.title = title;
  axes.x_label = "state x1";
  axes.y_label = "state x2";
  axes.origin_axes = true;
  axes.note = svg::scale_note(f, "x1", "x2");
  o.axes(f, axes);
  o.begin_clip(f);
  o.polygon(f, d.rmpc.X.vertices_double(), style("none", 1, kXColour, 1.5));
  for (const design::ModelId m : design::kModelIds)
    if (sets[m].fits())
      o.polygon(f, sets[m].sets.X_bar.vertices_double(),
                style("none", 1, svg::controller_colour(control::tube_controller(m)), 1, "6 3"));
  if (opt.tubes)
    for (const auto& [k, r] : runs) {
      if (!control::is_tube(k) || !sets[control::model_of(k)].fits()) continue;
      const std::string& colour = svg::controller_colour(k);
      const Eigen::MatrixXd Z = sets[control::model_of(k)].sets.Z.vertices_double();
      std::vector<const sim::StepRecord*> plans;
      for (const sim::StepRecord& s : r.steps)
        if (s.has_plan && s.x0_star.size() == 2) plans.push_back(&s);
      svg::Style tube = style("none", 1, colour, 1.1);
      tube.stroke_opacity = 0.75;
      for (std::size_t i : tube_steps(plans.size()))
        o.polygon(f, Z, tube, plans[i]->x0_star(0), plans[i]->x0_star(1));
      Eigen::MatrixXd P(static_cast<Eigen::Index>(plans.size()), 2);
      for (std::size_t i = 0; i < plans.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = plans[i]->x0_star.transpose();
      if (P.rows() > 1) o.polyline(f, P, style("none", 1, colour, 1.2, "4 3"));
      o.squares(f, P, 3.5, colour);
    }
  for (const auto& [k, r] : runs) {
    const std::string& colour = svg::controller_colour(k);
    const Eigen::MatrixXd P = states_of(r);
    o.polyline(f, P, style("none", 1, colour, 1.6, controller_dash(k)));
    o.circles(f, P, 2, style(colour, 1, "none", 0));
    o.arrows(f, P, colour, 8, 22);
    if (!r.completed && P.rows() > 0) o.crosses(f, P.bottomRows(1), 10, style("none", 1, colour, 2.2), "class=\"stopped\"");
  }
  o.circles(f, Eigen::MatrixXd::Zero(1, 2), 3.5, style("white", 1, "#000000", 1.2));
  if (!runs.empty()) {
    const Eigen::MatrixXd x0 = states_of(runs.front().second).topRows(1);
    o.raw(fmt::format("<rect class=\"x0\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"10\" height=\"10\" fill=\"none\" stroke=\"#000\" "
                      "stroke-width=\"1.8\"/>\n",
                      f.px(x0(0, 0)) - 5, f.py(x0(0, 1)) - 5));
    const bool right = f.px(x0(0, 0)) < f.box.x + f.box.w - 40;
    o.text(f.px(x0(0, 0)) + (right ? 9 : -9), f.py(x0(0, 1)) - 8, "x0",
           right ? "font-size=\"13\" font-weight=\"bold\"" : "font-size=\"13\" font-weight=\"bold\" text-anchor=\"end\"");
  }
  o.end_clip();
}

}  // namespace

std::string trajectory_plane_caption(const design::Design& d, const std::vector<NamedRun>& runs, bool tubes) {
  std::string c = fmt::format(
      "The closed-loop runs from x0 (black square) in the state plane, with the true θ, ξ: a dot per state x(k), "
      "k = 0..N (N = {}), arrows in the direction of travel, a cross where a run stopped early (infeasible: a QP "
      "failed or x(k+1) left X). Black: X; dashed: X̄ = X ⊖ Z of each tube model (red: (b, W) of RMPC; green: "
      "(b_l1, W_l1) of RMPC-L1); the small circle is the origin. The right panel zooms in near the origin.",
      d.problem.N);
  bool any_tube = false;
  for (const auto& [k, r] : runs) any_tube = any_tube || control::is_tube(k);
  if (tubes && any_tube)
    c += " For the tube controllers, the nominal state x̄0*(k) (small squares, dashed) and the tube x̄0*(k) ⊕ Z at every "
         "few steps (outlines; the first and the last included).";
  return c;
}

std::string trajectory_plane_svg(const design::Design& d, const design::ModelSets& sets,
                                 const std::vector<NamedRun>& runs, const std::string& title, bool tubes,
                                 const std::string& caption) {
  const Eigen::MatrixXd XV = d.rmpc.X.vertices_double();
  const double xlo = XV.col(0).minCoeff(), xhi = XV.col(0).maxCoeff();
  const double ylo = XV.col(1).minCoeff(), yhi = XV.col(1).maxCoeff();
  // X and every state of the runs (a run that left X is seen where it stopped), at most half
  // of X's extent beyond X on each side.
  double dxlo = xlo, dxhi = xhi, dylo = ylo, dyhi = yhi;
  for (const auto& [k, run] : runs)
    for (const Eigen::VectorXd& x : run.x)
      if (x.allFinite()) {
        dxlo = std::min(dxlo, std::max(x(0), xlo - 0.5 * (xhi - xlo)));
        dxhi = std::max(dxhi, std::min(x(0), xhi + 0.5 * (xhi - xlo)));
        dylo = std::min(dylo, std::max(x(1), ylo - 0.5 * (yhi - ylo)));
        dyhi = std::max(dyhi, std::min(x(1), yhi + 0.5 * (yhi - ylo)));
      }
  const auto [bxlo, bxhi] = svg::padded(dxlo, dxhi, 0.05);
  const auto [bylo, byhi] = svg::padded(dylo, dyhi, 0.05);
  const svg::Frame big = svg::Frame::legible(80, 36, 560, bxlo, bxhi, bylo, byhi);
  // Zoom: around the origin, over the last third of every completed run.
  double rx = 0, ry = 0;
  for (const auto& [k, run] : runs)
    if (run.completed)
      for (std::size_t i = run.x.size() * 2 / 3; i < run.x.size(); ++i)
        rx = std::max(rx, std::abs(run.x[i](0))), ry = std::max(ry, std::abs(run.x[i](1)));
  rx = std::clamp(1.3 * rx, 1e-3 * (xhi - xlo), 0.25 * (xhi - xlo));
  ry = std::clamp(1.3 * ry, 1e-3 * (yhi - ylo), 0.25 * (yhi - ylo));
  // Equal scales in the zoom when they are legible, as in the big panel.
  const double r = std::max(rx / (xhi - xlo), ry / (yhi - ylo));
  rx = r * (xhi - xlo), ry = r * (yhi - ylo);
  const svg::Frame zoom = svg::Frame::legible(big.box.x + big.box.w + 95, 36, 330, -rx, rx, -ry, ry);
  const double W = zoom.box.x + zoom.box.w + 30;
  svg::Document o(W, 0, tubes ? "sim" : "ev-traj", 13);
  o.set_title(title);
  PlaneOptions po;
  po.tubes = tubes;
  plane_panel(o, big, d, sets, runs, "state plane", po);
  PlaneOptions pz;
  pz.zoom = true;
  plane_panel(o, zoom, d, sets, runs, "zoom near the origin", pz);
  const bool note = big.y_stretch != 1 || zoom.y_stretch != 1;
  double ly = std::max(big.box.y + big.box.h, zoom.box.y + zoom.box.h) + (note ? 70 : 54);
  std::vector<svg::LegendEntry> legend;
  for (const auto& [k, run] : runs)
    legend.push_back({fmt::format("{}{}", control::name(k), run.feasible ? "" : run.completed ? " (infeasible: u ∉ U)" : " (stopped)"),
                      style("none", 1, svg::controller_colour(k), 2.2, controller_dash(k)), svg::LegendEntry::Kind::Arrow});
  legend.push_back({"X (state constraints)", style("none", 1, kXColour, 1.5), svg::LegendEntry::Kind::Line});
  if (sets.rmpc.fits())
    legend.push_back({"X̄ of RMPC's model (b, W)", style("none", 1, svg::controller_colour(ControllerKind::Rmpc), 1, "6 3"),
                      svg::LegendEntry::Kind::Line});
  if (sets.rmpc_l1.fits())
    legend.push_back({"X̄ of RMPC-L1's model (b_l1, W_l1)",
                      style("none", 1, svg::controller_colour(ControllerKind::RmpcL1), 1, "6 3"), svg::LegendEntry::Kind::Line});
  legend.push_back({"x0, the start", style("none", 1, "#000000", 1.8), svg::LegendEntry::Kind::Marker});
  bool stopped = false;
  for (const auto& [k, run] : runs) stopped = stopped || !run.completed;
  if (stopped) legend.push_back({"a run stopped here", style("none", 1, "#333333", 2), svg::LegendEntry::Kind::Cross});
  bool any_tube = false;
  // Only what is drawn is listed: a tube controller's run without a plan (a logged run
  // without nominal columns, check-run --svg) has no tube.
  for (const auto& [k, run] : runs)
    if (tubes && control::is_tube(k))
      for (const sim::StepRecord& s : run.steps) any_tube = any_tube || s.has_plan;
  if (any_tube) {
    legend.push_back({"nominal x̄0*(k) (squares, dashed)", style("none", 1, "#555555", 1.2, "4 3"), svg::LegendEntry::Kind::Line});
    legend.push_back({"tube x̄0*(k) ⊕ Z (outline, every few steps)", style("none", 1, "#555555", 1.1),
                      svg::LegendEntry::Kind::Swatch});
  }
  const int columns = std::max(1, static_cast<int>((W - 80) / 240));
  ly = o.legend(80, ly, legend, columns, 240);
  if (!caption.empty()) ly = o.paragraph(80, ly + 14, W - 110, caption, 11);
  o.set_height(ly + 10);
  return o.str();
}

std::vector<Figure> plane_trajectory_figures(const Evaluation& ev) {
  std::vector<Figure> out;
  if (!ev.design || !ev.sets || ev.trajectories.empty() || ev.design->problem.n() != 2) return out;
  Figure fig;
  fig.file_name = "eval_trajectories.svg";
  fig.title = "Trajectories in the state plane";
  fig.caption = trajectory_plane_caption(*ev.design, ev.trajectories, false);
  fig.svg = trajectory_plane_svg(*ev.design, *ev.sets, ev.trajectories,
                                 figure_title(ev, "closed-loop trajectories from trajectory_x0"), false);
  out.push_back(std::move(fig));
  // The tubes: one panel per tube controller that ran.
  std::vector<NamedRun> tube_runs;
  for (const auto& nr : ev.trajectories)
    if (control::is_tube(nr.first) && (*ev.sets)[control::model_of(nr.first)].fits()) tube_runs.push_back(nr);
  if (tube_runs.empty()) return out;
  const design::Design& d = *ev.design;
  const Eigen::MatrixXd XV = d.rmpc.X.vertices_double();
  const double xlo = XV.col(0).minCoeff(), xhi = XV.col(0).maxCoeff(), ylo = XV.col(1).minCoeff(), yhi = XV.col(1).maxCoeff();
  // The frame fits what is drawn of the tubes and the runs (X when they fill most of it), so
  // that small tubes in a large X stay readable.
  double dxlo = INFINITY, dxhi = -INFINITY, dylo = INFINITY, dyhi = -INFINITY;
  auto take = [&](double x, double y) {
    if (std::isfinite(x) && std::isfinite(y)) dxlo = std::min(dxlo, x), dxhi = std::max(dxhi, x), dylo = std::min(dylo, y), dyhi = std::max(dyhi, y);
  };
  for (const auto& [k, run] : tube_runs) {
    const Eigen::MatrixXd Z = (*ev.sets)[control::model_of(k)].sets.Z.vertices_double();
    for (const Eigen::VectorXd& x : run.x) take(x(0), x(1));
    for (const sim::StepRecord& s : run.steps)
      if (s.has_plan && s.x0_star.size() == 2)
        for (Eigen::Index r = 0; r < Z.rows(); ++r) take(s.x0_star(0) + Z(r, 0), s.x0_star(1) + Z(r, 1));
  }
  const bool fit = dxlo <= dxhi && (dxhi - dxlo < 0.6 * (xhi - xlo) || dyhi - dylo < 0.6 * (yhi - ylo));
  const auto [bxlo, bxhi] = fit ? svg::padded(dxlo, dxhi, 0.08) : svg::padded(xlo, xhi, 0.05);
  const auto [bylo, byhi] = fit ? svg::padded(dylo, dyhi, 0.08) : svg::padded(ylo, yhi, 0.05);
  const double pw = 480, gap = 95;
  svg::Document o(std::max(80 + static_cast<double>(tube_runs.size()) * (pw + gap), 850.0), 0, "ev-tubes", 13);
  o.set_title(figure_title(ev, "the tubes of the tube controllers from trajectory_x0"));
  double bottom = 0;
  bool note = false;
  for (std::size_t i = 0; i < tube_runs.size(); ++i) {
    const svg::Frame f = svg::Frame::legible(80 + static_cast<double>(i) * (pw + gap), 36, pw, bxlo, bxhi, bylo, byhi);
    PlaneOptions po;
    po.tubes = true;
    plane_panel(o, f, d, *ev.sets, {tube_runs[i]}, control::name(tube_runs[i].first), po);
    bottom = std::max(bottom, f.box.y + f.box.h);
    note = note || f.y_stretch != 1;
  }
  std::vector<svg::LegendEntry> legend;
  for (const auto& [k, run] : tube_runs) {
    const std::string& c = svg::controller_colour(k);
    legend.push_back({fmt::format("{}: x(k)", control::name(k)), style("none", 1, c, 2.2, controller_dash(k)),
                      svg::LegendEntry::Kind::Arrow});
    legend.push_back({fmt::format("{}: nominal x̄0*(k)", control::name(k)), style("none", 1, c, 1.2, "4 3"),
                      svg::LegendEntry::Kind::Line});
    legend.push_back({fmt::format("{}: x̄0*(k) ⊕ Z", control::name(k)), style("none", 1, c, 1.1), svg::LegendEntry::Kind::Swatch});
  }
  legend.push_back({"X", style("none", 1, kXColour, 1.5), svg::LegendEntry::Kind::Line});
  legend.push_back({"X̄ = X ⊖ Z (dashed, the model's colour)", style("none", 1, "#555555", 1, "6 3"), svg::LegendEntry::Kind::Line});
  legend.push_back({"x0", style("none", 1, "#000000", 1.8), svg::LegendEntry::Kind::Marker});
  const double ly = o.legend(80, bottom + (note ? 70 : 54), legend, 3, 250);
  o.set_height(ly + 10);
  Figure t;
  t.file_name = "eval_tubes.svg";
  t.title = "The tubes of the tube controllers";
  std::string steps;
  for (const auto& [k, run] : tube_runs) {
    std::vector<int> plan_k;
    for (const sim::StepRecord& s : run.steps)
      if (s.has_plan) plan_k.push_back(s.k);
    std::string ks;
    for (std::size_t s : tube_steps(plan_k.size())) ks += (ks.empty() ? "" : ", ") + std::to_string(plan_k[s]);
    steps += fmt::format("{}{}: k = {}", steps.empty() ? "" : "; ", control::name(k), ks);
  }
  t.caption = fmt::format(
      "Each tube controller's run from x0 (black square): the state x(k) with arrows in the direction of travel, the "
      "nominal state x̄0*(k) its QP plans (small squares, dashed), and the tube x̄0*(k) ⊕ Z as outlines at every few "
      "steps ({}). The tube's claim (docs/method.md §6): x(k) ∈ x̄0*(k) ⊕ Z and x̄0*(k) ∈ X̄ (dashed) at every step, "
      "checked on this run by its certificates.{}",
      steps, fit ? " The frame fits the tubes and the runs; X and X̄ may lie partly outside it." : "");
  t.svg = o.str();
  out.push_back(std::move(t));
  return out;
}

}  // namespace tubecert::io::figures
