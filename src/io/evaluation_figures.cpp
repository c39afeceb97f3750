// The figures of the evaluation report (include/tubecert/io/evaluation_report.h): the sets and
// the grid, the controllable and sublevel sets, the final errors; the signals over time are in
// src/io/evaluation_signals.cpp.
//
// Every figure carries its name in the SVG's <title>, axis labels and a legend; its caption is
// Figure::caption, which the report page shows once, as the figcaption. Controllers have one
// colour and one dash pattern everywhere (src/io/report_figures.h). Sets are outlines, so that
// every colour on the page is one the legend shows; a state-plane frame keeps equal scales
// unless that makes it flatter than 0.4 or taller than 1 times its width, and then says so on
// its axes.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "io/report_figures.h"
#include "io/svg_plot.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::io {

namespace figures {

svg::Style style(std::string fill, double fill_opacity, std::string stroke, double width, std::string dash) {
  svg::Style s;
  s.fill = std::move(fill), s.fill_opacity = fill_opacity, s.stroke = std::move(stroke), s.stroke_width = width;
  s.dash = std::move(dash);
  return s;
}

void draw_set(svg::Document& o, const svg::Frame& f, const Polytope& P, const svg::Style& style) {
  if (!P.is_empty()) o.polygon(f, P.vertices_double(), style);
}

const std::string& controller_dash(control::ControllerKind kind) {
  // LQR, MPC, RMPC, L1AC, LQR-L1, MPC-L1, RMPC-L1: distinct dashes as well as colours, so that
  // sets and paths that nearly coincide stay distinguishable.
  static const std::array<std::string, 7> kDash{"", "9 3", "", "3 3", "12 3 3 3", "6 2 2 2", ""};
  for (std::size_t i = 0; i < control::kAllControllers.size(); ++i)
    if (control::kAllControllers[i] == kind) return kDash[i];
  return kDash[0];
}

std::string figure_title(const Evaluation& ev, const std::string& what) {
  return (ev.design ? ev.design->problem.name : std::string("(no problem)")) + ": " + what;
}

std::string short_number(double v) { return fmt::format("{:.6g}", v == 0 ? 0.0 : v); }

}  // namespace figures

namespace {

using control::ControllerKind;
using figures::draw_set;
using figures::figure_title;
using figures::short_number;
using figures::style;

/// Final errors below this are drawn at it on the log axis (exact zeros among them).
constexpr double kFinalErrorFloor = 1e-16;

const eval::ControllerSweep* find_sweep(const eval::SweepResult& s, ControllerKind kind) {
  for (const eval::ControllerSweep& c : s.controllers)
    if (c.kind == kind) return &c;
  return nullptr;
}

// The grid index of the i-th swept point (the identity for an unsharded sweep).
std::int64_t grid_id(const eval::SweepResult& s, std::size_t i) {
  return i < s.point_ids.size() ? s.point_ids[i] : static_cast<std::int64_t>(i);
}

// The data box of X on the axes (i, j), padded.
struct DataBox {
  double xlo, xhi, ylo, yhi;
};

DataBox box_of(const Polytope& X) {
  const Eigen::MatrixXd V = X.vertices_double();
  const auto [xlo, xhi] = svg::padded(V.col(0).minCoeff(), V.col(0).maxCoeff(), 0.05);
  const auto [ylo, yhi] = svg::padded(V.col(1).minCoeff(), V.col(1).maxCoeff(), 0.05);
  return {xlo, xhi, ylo, yhi};
}

svg::Frame plane_frame(double x, double y, double w, const DataBox& b) {
  return svg::Frame::legible(x, y, w, b.xlo, b.xhi, b.ylo, b.yhi);
}

svg::AxisOptions state_axes(const svg::Frame& f, std::string title, int i = 0, int j = 1) {
  svg::AxisOptions a;
  a.title = std::move(title);
  a.x_label = fmt::format("state x{}", i + 1);
  a.y_label = fmt::format("state x{}", j + 1);
  a.origin_axes = true;
  a.note = svg::scale_note(f, fmt::format("x{}", i + 1), fmt::format("x{}", j + 1));
  return a;
}

// The space under a frame for its tick labels, axis label and (when there is one) scale note.
double below(const svg::Frame& f) { return f.y_stretch != 1 ? 72 : 54; }

// Every controller's K_N,δ (M22), seen through `view` (the identity in 2-D, a slice in n-D),
// outlined in its colour and dash, with its legend entry.
template <class View, class Label>
void draw_approximations(svg::Document& o, const svg::Frame& f, const eval::Metrics& m, View view,
                         std::vector<svg::LegendEntry>& legend, Label label) {
  for (const eval::ControllerMetrics& c : m.controllers) {
    const svg::Style st = style("none", 1, svg::controller_colour(c.kind), 2, figures::controller_dash(c.kind));
    draw_set(o, f, view(c.approximation), st);
    legend.push_back({label(c), st, svg::LegendEntry::Kind::Line});
  }
}

// The style of a K_H outline: thick, dotted, in the tube controller's colour.
svg::Style K_H_style(ControllerKind kind) { return style("none", 1, svg::controller_colour(kind), 3, "1 4"); }

// ---- eval_sets_rmpc_l1.svg, eval_sets_rmpc.svg --------------------------------------------------

Figure sets_figure(const Evaluation& ev, design::ModelId model) {
  const design::TubeSets& ts = (*ev.sets)[model];
  const ControllerKind kind = control::tube_controller(model);
  const std::string cname = control::name(kind);
  const SetBundle& s = ts.sets;
  const svg::Frame f = plane_frame(75, 30, 600, box_of(ts.model.X));
  svg::Document o(f.box.x + f.box.w + 330, 0, model == design::ModelId::Rmpc ? "ev-sets-rmpc" : "ev-sets");
  o.set_title(figure_title(ev, fmt::format("{} sets and its feasible grid points", cname)));
  o.axes(f, state_axes(f, ""));
  o.begin_clip(f);
  const svg::Style sX = style("none", 1, "#000000", 1.6), sXbar = style("none", 1, "#1f5fbf", 1.4, "6 4");
  const svg::Style sKH = style("none", 1, "#444444", 2.4), sXf = style("none", 1, "#e65100", 1.8, "10 3");
  const svg::Style sZ = style("none", 1, "#c2185b", 1.8);
  // The feasible points of the controller, as vertical runs of consecutive lattice points.
  const eval::ControllerSweep* cs = find_sweep(*ev.sweep, kind);
  const std::string& colour = svg::controller_colour(kind);
  std::int64_t n_feasible = 0;
  const double delta = to_double(ev.grid->step);
  if (cs) {
    std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t>> lattice;  // j1, j2, id
    for (std::size_t i = 0; i < cs->points.size(); ++i)
      if (cs->points[i].feasible) {
        const std::int64_t id = grid_id(*ev.sweep, i);
        if (id < 0 || id >= ev.grid->size()) continue;
        lattice.emplace_back(ev.grid->index(id, 0), ev.grid->index(id, 1), id);
      }
    std::sort(lattice.begin(), lattice.end());
    n_feasible = static_cast<std::int64_t>(lattice.size());
    std::vector<svg::PointRun> runs;
    for (std::size_t i = 0; i < lattice.size(); ++i) {
      const auto [j1, j2, id] = lattice[i];
      if (i > 0 && std::get<0>(lattice[i - 1]) == j1 && std::get<1>(lattice[i - 1]) + 1 == j2) {
        ++runs.back().count;
      } else {
        runs.push_back({ev.grid->points(id, 0), ev.grid->points(id, 1), 1});
      }
    }
    const double px_step = delta / (f.xhi - f.xlo) * f.box.w;
    o.point_runs(f, runs, delta, std::clamp(0.5 * px_step, 0.8, 4.0), colour);
  }
  draw_set(o, f, ts.model.X, sX);
  draw_set(o, f, s.K_H, sKH);
  draw_set(o, f, s.X_bar, sXbar);
  draw_set(o, f, s.Xf_bar, sXf);
  draw_set(o, f, s.Z, sZ);
  // The validation's exceptions: feasible outside K_H circled, in K_H but infeasible crossed.
  std::size_t n_outside = 0, n_infeasible = 0;
  auto rows_of = [&](const std::vector<std::int64_t>& ids) {
    Eigen::MatrixXd P(static_cast<Eigen::Index>(ids.size()), 2);
    Eigen::Index r = 0;
    for (std::int64_t id : ids)
      if (id >= 0 && id < ev.grid->size()) P.row(r++) = ev.grid->points.row(id).head<2>();
    return Eigen::MatrixXd(P.topRows(r));
  };
  const svg::Style sOut = style("none", 1, "#000000", 1.5), sInf = style("none", 1, "#000000", 1.6);
  for (const eval::Validation& v : ev.metrics->validation) {
    if (v.kind != kind) continue;
    const Eigen::MatrixXd out = rows_of(v.feasible_outside_K_H), inf = rows_of(v.in_K_H_infeasible);
    n_outside = static_cast<std::size_t>(out.rows()), n_infeasible = static_cast<std::size_t>(inf.rows());
    o.circles(f, out, 4, sOut, "class=\"outside-K_H\"");
    o.crosses(f, inf, 7, sInf, "class=\"infeasible-in-K_H\"");
  }
  o.end_clip();
  const auto area = model == design::ModelId::Rmpc ? ev.metrics->area_K_H_rmpc : ev.metrics->area_K_H_rmpc_l1;
  std::vector<svg::LegendEntry> legend{
      {"X (state constraints)", sX, svg::LegendEntry::Kind::Line},
      {"X̄ = X ⊖ Z (tightened)", sXbar, svg::LegendEntry::Kind::Line},
      {fmt::format("K_H (H = {}), area {}", ts.model.H, area ? short_number(*area) : std::string("—")), sKH,
       svg::LegendEntry::Kind::Line},
      {"X̄f (terminal set)", sXf, svg::LegendEntry::Kind::Line},
      {"Z (tube cross-section)", sZ, svg::LegendEntry::Kind::Line},
      {fmt::format("feasible grid point ({})", n_feasible), style(colour, 1, "none", 0), svg::LegendEntry::Kind::Marker},
      {fmt::format("feasible, outside K_H ({})", n_outside), sOut, svg::LegendEntry::Kind::Circle},
      {fmt::format("in K_H, infeasible ({})", n_infeasible), sInf, svg::LegendEntry::Kind::Cross},
  };
  const double ly = o.legend(f.box.x + f.box.w + 24, f.box.y, legend, 1, 0, "Legend");
  o.set_height(std::max(f.box.y + f.box.h + below(f), ly + 10));
  Figure fig;
  fig.file_name = model == design::ModelId::Rmpc ? "eval_sets_rmpc.svg" : "eval_sets_rmpc_l1.svg";
  fig.title = fmt::format("{}: sets and feasible grid points", cname);
  fig.caption = fmt::format(
      "The exact sets of the {} model ({}) as outlines, and the grid points x0 of X_δ (δ = {}) from which the {} run "
      "of N = {} steps is feasible (u(k) ∈ U, x(k+1) ∈ X, every QP feasible), as small squares; grid points not drawn "
      "are infeasible. The validation of docs/method.md §5: every feasible point should lie in K_H (circled points do "
      "not), and a point of K_H whose run was infeasible is crossed.",
      cname, model == design::ModelId::Rmpc ? "A_m, b, W" : "A_m, b_l1, W_l1", to_decimal_string(ev.grid->step, 6), cname, ev.design->problem.N);
  fig.svg = o.str();
  return fig;
}

// ---- eval_controllable_sets.svg -----------------------------------------------------------

Figure controllable_sets_figure(const Evaluation& ev) {
  const eval::Metrics& m = *ev.metrics;
  const svg::Frame f = plane_frame(75, 30, 600, box_of(ev.design->rmpc.X));
  svg::Document o(f.box.x + f.box.w + 370, 0, "ev-cs");
  o.set_title(figure_title(ev, "controllable-set approximations of the seven controllers"));
  o.axes(f, state_axes(f, ""));
  o.begin_clip(f);
  const svg::Style sX = style("none", 1, "#000000", 1.2);
  draw_set(o, f, ev.design->rmpc.X, sX);
  std::vector<svg::LegendEntry> legend{{"X (state constraints)", sX, svg::LegendEntry::Kind::Line}};
  draw_approximations(o, f, m, [](const Polytope& P) { return P; }, legend, [](const eval::ControllerMetrics& c) {
    // No percentage without RMPC-L1's K_H (its tube does not fit): "0.00 %" would be false.
    return c.area_pct_of_rmpc_l1
               ? fmt::format("{} K_N,δ: area {} ({:.2f} %)", control::name(c.kind), short_number(c.area), *c.area_pct_of_rmpc_l1)
               : fmt::format("{} K_N,δ: area {}", control::name(c.kind), short_number(c.area));
  });
  const std::pair<ControllerKind, std::pair<const Polytope*, double>> kh[2] = {
      {ControllerKind::Rmpc, {&ev.sets->rmpc.sets.K_H, m.area_K_H_rmpc.value_or(0)}},
      {ControllerKind::RmpcL1, {&ev.sets->rmpc_l1.sets.K_H, m.area_K_H_rmpc_l1.value_or(0)}}};
  for (const auto& [kind, set] : kh) {
    if (!(*ev.sets)[control::model_of(kind)].fits()) continue;  // no K_H: the tube does not fit
    const svg::Style st = K_H_style(kind);
    draw_set(o, f, *set.first, st);
    legend.push_back({fmt::format("{} K_H: area {}", control::name(kind), short_number(set.second)), st,
                      svg::LegendEntry::Kind::Line});
  }
  o.end_clip();
  const double ly = o.legend(f.box.x + f.box.w + 24, f.box.y, legend, 1, 0, "Legend");
  o.text(f.box.x + f.box.w + 24, ly + 14, fmt::format("area X = {}", short_number(m.area_X)), "font-size=\"11\"");
  o.set_height(std::max(f.box.y + f.box.h + below(f), ly + 30));
  Figure fig;
  fig.file_name = "eval_controllable_sets.svg";
  fig.title = "Controllable sets of the seven controllers";
  fig.caption = fmt::format(
      "For each controller, K_N,δ = (conv(feasible grid points) ⊕ B(δ)) ∩ X (M22), with B(δ) the regular {}-gon in "
      "the circle of radius δ = {}, as an outline in the controller's colour and dash; for RMPC and RMPC-L1 also the "
      "robust controllable set K_H (M24), thick and dotted. Percentages are of the area of RMPC-L1's K_H.",
      m.ball_sides, to_decimal_string(ev.grid->step, 6));
  fig.svg = o.str();
  return fig;
}

// ---- eval_controllable_sets_slice[_xi_xj].svg (n >= 3) ----------------------------------------

// The slice {x : x_k = c_k for k ∉ {i, j}} of P as a polygon in (x_i, x_j): P's rows with the
// fixed coordinates moved to the right-hand side (exact; empty when the plane misses P).
Polytope slice_2d(const Polytope& P, const QVector& c, int i, int j) {
  const Eigen::Index n = P.dim();
  QVector b = P.b();
  for (Eigen::Index k = 0; k < n; ++k)
    if (k != i && k != j) b -= P.A().col(k) * c(k);
  QMatrix A(P.A().rows(), 2);
  A.col(0) = P.A().col(i), A.col(1) = P.A().col(j);
  return Polytope::from_halfspaces(A, b);
}

// The slice's fixed coordinates: per coordinate k ∉ {i, j}, the lattice value origin_k + mδ
// nearest to 0 with m >= 0 (0 itself when it is on the grid).
QVector slice_point(const eval::Grid& g, int i, int j) {
  QVector c = QVector::Zero(g.dim());
  for (Eigen::Index k = 0; k < g.dim(); ++k) {
    if (k == i || k == j) continue;
    const Rational q = -g.origin(k) / g.step;
    mpz_class fl;
    mpz_fdiv_q(fl.get_mpz_t(), q.get_num_mpz_t(), q.get_den_mpz_t());  // floor
    Rational cand(fl);
    if ((q - cand) * 2 > 1) cand += 1;
    if (cand < 0) cand = 0;
    c(k) = g.origin(k) + cand * g.step;
  }
  return c;
}

std::string slice_file_name(int i, int j) {
  return i == 0 && j == 1 ? std::string("eval_controllable_sets_slice.svg")
                          : fmt::format("eval_controllable_sets_slice_x{}_x{}.svg", i + 1, j + 1);
}

Figure controllable_sets_slice_figure(const Evaluation& ev, int i, int j) {
  const eval::Metrics& m = *ev.metrics;
  const eval::Grid& g = *ev.grid;
  const Eigen::Index n = g.dim();
  const QVector c = slice_point(g, i, j);
  std::string plane;
  for (Eigen::Index k = 0; k < n; ++k)
    if (k != i && k != j) plane += fmt::format("{}x{} = {}", plane.empty() ? "" : ", ", k + 1, to_decimal_string(c(k), 6));
  const Polytope X = slice_2d(ev.design->rmpc.X, c, i, j);
  const svg::Frame f = plane_frame(75, 30, 600, box_of(X));
  svg::Document o(f.box.x + f.box.w + 400, 0, fmt::format("ev-slice-{}-{}", i + 1, j + 1));
  o.set_title(figure_title(ev, fmt::format("controllable sets, the slice {}", plane)));
  o.axes(f, state_axes(f, fmt::format("the slice {}", plane), i, j));
  o.begin_clip(f);
  const svg::Style sX = style("none", 1, "#000000", 1.2);
  draw_set(o, f, X, sX);
  std::vector<svg::LegendEntry> legend{{"X (state constraints)", sX, svg::LegendEntry::Kind::Line}};
  draw_approximations(
      o, f, m, [&](const Polytope& P) { return P.is_empty() ? Polytope::empty(2) : slice_2d(P, c, i, j); }, legend,
      [](const eval::ControllerMetrics& cm) {
        return fmt::format("{} K_N,δ (volume {})", control::name(cm.kind), short_number(cm.area));
      });
  bool K_H_drawn = false, K_bar_drawn = false;
  for (const design::ModelId t : design::kModelIds) {
    const ControllerKind kind = control::tube_controller(t);
    const std::string& col = svg::controller_colour(kind);
    if (!(*ev.sets)[t].fits()) continue;  // no K_H: the tube does not fit
    const SetBundle& sb = (*ev.sets)[t].sets;
    if (sb.explicit_sets) {
      draw_set(o, f, slice_2d(sb.K_H, c, i, j), K_H_style(kind));
      legend.push_back({fmt::format("{} K_H", control::name(kind)), K_H_style(kind), svg::LegendEntry::Kind::Line});
      K_H_drawn = true;
      continue;
    }
    // K_H = K̄_H ⊕ Z is kept as the sum: its slice is drawn through boundary points found by
    // ray shots in the plane (double, geometry/zonotope_lp.h), from a point of K̄_H's slice
    // (inside K_H since 0 ∈ Z); K̄_H's own slice is drawn too.
    const Polytope Kb = slice_2d(sb.K_bar.back(), c, i, j);
    if (!Kb.is_empty() && sb.Z_zonotope) {
      const geometry_detail::ZonotopeSumLp lp(sb.K_bar.back(), *sb.Z_zonotope);
      Eigen::VectorXd from = to_double(c);
      const Eigen::VectorXd inner = to_double(QVector(Kb.interior_point()));
      from(i) = inner(0), from(j) = inner(1);
      constexpr int kRays = 128;
      Eigen::MatrixXd pts(kRays, 2);
      Eigen::Index k = 0;
      for (int r = 0; r < kRays; ++r) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        d(i) = std::cos(2 * std::numbers::pi * r / kRays);
        d(j) = std::sin(2 * std::numbers::pi * r / kRays);
        const double len = lp.ray(from, d);
        if (std::isfinite(len)) pts.row(k++) << from(i) + len * d(i), from(j) + len * d(j);
      }
      if (k >= 3) {
        const svg::Style sk = K_H_style(kind);
        draw_set(o, f, Polytope::from_vertices(from_double(Eigen::MatrixXd(pts.topRows(k)))), sk);
        legend.push_back({fmt::format("{} K_H (through {} boundary points)", control::name(kind), k), sk,
                          svg::LegendEntry::Kind::Line});
        K_H_drawn = true;
      }
    }
    const svg::Style sb_style = style("none", 1, col, 1.2, "2 3");
    draw_set(o, f, Kb, sb_style);
    legend.push_back({fmt::format("{} K̄_H (inside K_H)", control::name(kind)), sb_style, svg::LegendEntry::Kind::Line});
    K_bar_drawn = true;
  }
  // RMPC-L1's feasible grid points on the slice.
  std::size_t on_slice = 0;
  if (const eval::ControllerSweep* cs = find_sweep(*ev.sweep, ControllerKind::RmpcL1)) {
    std::vector<std::int64_t> ids;
    for (std::size_t p = 0; p < cs->points.size(); ++p) {
      if (!cs->points[p].feasible) continue;
      const std::int64_t id = grid_id(*ev.sweep, p);
      const QVector y = g.exact_point(id);
      bool on = true;
      for (Eigen::Index k = 0; k < n && on; ++k) on = k == i || k == j || y(k) == c(k);
      if (on) ids.push_back(id);
    }
    Eigen::MatrixXd P(static_cast<Eigen::Index>(ids.size()), 2);
    for (std::size_t r = 0; r < ids.size(); ++r)
      P.row(static_cast<Eigen::Index>(r)) << g.points(ids[r], i), g.points(ids[r], j);
    const svg::Style sp = style(svg::controller_colour(ControllerKind::RmpcL1), 1, "none", 0);
    if (P.rows() > 0) o.circles(f, P, 2.5, sp, "class=\"feasible\"");
    on_slice = ids.size();
    legend.push_back({fmt::format("RMPC-L1 feasible grid points on the slice ({})", on_slice), sp,
                      svg::LegendEntry::Kind::Dot});
  }
  o.end_clip();
  const double ly = o.legend(f.box.x + f.box.w + 24, f.box.y, legend, 1, 0, "Legend");
  o.text(f.box.x + f.box.w + 24, ly + 14, fmt::format("volume X = {}", short_number(m.area_X)), "font-size=\"11\"");
  o.set_height(std::max(f.box.y + f.box.h + below(f), ly + 30));
  Figure fig;
  fig.file_name = slice_file_name(i, j);
  fig.title = fmt::format("Controllable sets: the slice {}", plane);
  std::string K_H_text = K_H_drawn && K_bar_drawn
                             ? "K_H, kept as the sum K̄_H ⊕ Z, through boundary points found by ray shots in the plane "
                               "(a drawing inscribed in the true slice, not a certified set), and K̄_H itself (dotted)"
                         : K_H_drawn ? "the robust controllable set K_H (M24)"
                                     : "K̄_H, whose sum with Z is K_H";
  fig.caption = fmt::format(
      "The slice {} (a section, not a projection) of the {}-D sets, in the plane of x{} and x{}: X, each controller's "
      "K_N,δ = (conv(feasible grid points) ⊕ B(δ)) ∩ X (M22) with δ = {} as an outline, and for RMPC and RMPC-L1 {}; "
      "the dots are RMPC-L1's {} feasible grid points that lie on the slice. Volumes are of the {}-D sets.",
      plane, n, i + 1, j + 1, to_decimal_string(ev.grid->step, 6), K_H_text, on_slice, n);
  fig.svg = o.str();
  return fig;
}

// ---- eval_sublevel_sets.svg ---------------------------------------------------------------

// A dark-to-light ramp for the sublevels (viridis: small ζ dark).
std::string zeta_colour(std::size_t i, std::size_t count) {
  static const char* kRamp[6] = {"#440154", "#414487", "#2a788e", "#22a884", "#7ad151", "#d4b800"};
  if (count <= 1) return kRamp[0];
  const std::size_t k = (i * 5 + (count - 1) / 2) / (count - 1);
  return kRamp[std::min<std::size_t>(k, 5)];
}

Figure sublevel_figure(const Evaluation& ev) {
  const eval::Metrics& m = *ev.metrics;
  const DataBox b = box_of(ev.design->rmpc.X);
  std::vector<std::pair<ControllerKind, std::size_t>> shown;  // kind, position in m.controllers
  for (ControllerKind k : {ControllerKind::L1ac, ControllerKind::RmpcL1})
    for (std::size_t i = 0; i < m.controllers.size(); ++i)
      if (m.controllers[i].kind == k) shown.emplace_back(k, i);
  const double panel_w = 440, gap = 95;
  const double width = 75 + std::max<double>(1, static_cast<double>(shown.size())) * (panel_w + gap);
  std::string names;
  for (const auto& [kind, i] : shown) names += (names.empty() ? "" : " and ") + std::string(control::name(kind));
  svg::Document o(width, 0, "ev-sub");
  o.set_title(figure_title(ev, "cost sublevel sets V_δ(ζ) of " + (names.empty() ? std::string("no controller") : names)));
  double bottom = 60;
  const std::size_t nz = m.sublevel.size();
  for (std::size_t p = 0; p < shown.size(); ++p) {
    const svg::Frame f = plane_frame(75 + static_cast<double>(p) * (panel_w + gap), 36, panel_w, b);
    o.axes(f, state_axes(f, control::name(shown[p].first)));
    o.begin_clip(f);
    draw_set(o, f, ev.design->rmpc.X, style("none", 1, "#000000", 1.2));
    for (std::size_t z = nz; z-- > 0;) {
      const std::vector<eval::SublevelMetrics>& row = m.sublevel[z].second;
      if (shown[p].second >= row.size()) continue;
      draw_set(o, f, row[shown[p].second].set, style("none", 1, zeta_colour(z, nz), 2));
    }
    o.end_clip();
    bottom = std::max(bottom, f.box.y + f.box.h + below(f));
  }
  std::vector<svg::LegendEntry> legend{{"X", style("none", 1, "#000000", 1.2), svg::LegendEntry::Kind::Line}};
  for (std::size_t z = 0; z < nz; ++z) {
    std::string label = "ζ = " + m.sublevel[z].first;
    for (const auto& [kind, i] : shown)
      if (i < m.sublevel[z].second.size())
        label += fmt::format("; {} {}", control::name(kind), short_number(m.sublevel[z].second[i].area));
    legend.push_back({label, style("none", 1, zeta_colour(z, nz), 2), svg::LegendEntry::Kind::Line});
  }
  const double y = o.legend(75, bottom, legend, 2, 400, "Sublevel ζ (areas)");
  o.set_height(y + 10);
  Figure fig;
  fig.file_name = "eval_sublevel_sets.svg";
  fig.title = "Cost sublevel sets of " + (names.empty() ? std::string("no controller") : names);
  fig.caption =
      "V_δ(ζ) = conv{feasible grid points x0 with V_N(x0) <= ζ} (M23), V_N the cost of the run with the plant input "
      "and the LQR weights Q, R, as outlines; one colour per ζ (dark: small ζ), the same in every panel. The sublevel "
      "table gives the areas relative to RMPC-L1 and the subset relations for all seven controllers.";
  if (shown.size() < 2) fig.caption += " Only the controllers that ran are drawn (L1AC and RMPC-L1 when both run).";
  fig.svg = o.str();
  return fig;
}

// ---- eval_final_error.svg -----------------------------------------------------------------

struct ErrorColumn {
  ControllerKind kind;
  std::vector<double> values;  // clamped to the floor, sorted
  std::size_t clamped = 0;
};

double quantile(const std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double t = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - t) + v[i + 1] * t : v[i];
}

Figure final_error_figure(const Evaluation& ev) {
  std::vector<ErrorColumn> cols;
  double lo = 1, hi = 1;
  bool any = false;
  std::size_t clamped = 0, total = 0;
  for (const eval::ControllerSweep& cs : ev.sweep->controllers) {
    ErrorColumn c{cs.kind, {}, 0};
    for (const eval::PointOutcome& p : cs.points) {
      if (!p.feasible) continue;
      const double e = std::isfinite(p.final_error) ? std::max(p.final_error, kFinalErrorFloor) : kFinalErrorFloor;
      c.clamped += p.final_error < kFinalErrorFloor ? 1 : 0;
      c.values.push_back(e);
    }
    std::sort(c.values.begin(), c.values.end());
    if (!c.values.empty()) {
      lo = any ? std::min(lo, c.values.front()) : c.values.front();
      hi = any ? std::max(hi, c.values.back()) : c.values.back();
      any = true;
    }
    clamped += c.clamped;
    total += c.values.size();
    cols.push_back(std::move(c));
  }
  // Whole decades around the data with room for the labels below min and above max, at least two.
  double a = std::floor(std::log10(lo) - 0.5), bdec = std::ceil(std::log10(hi) + 0.3);
  if (bdec - a < 2) a -= 1, bdec += 1;
  const double col_w = 110;
  svg::Frame f;
  f.box = {90, 30, col_w * static_cast<double>(std::max<std::size_t>(cols.size(), 1)), 420};
  f.xlo = 0, f.xhi = static_cast<double>(std::max<std::size_t>(cols.size(), 1));
  f.ylo = std::pow(10.0, a), f.yhi = std::pow(10.0, bdec), f.log_y = true;
  svg::Document o(f.box.x + f.box.w + 40, 0, "ev-fe");
  o.set_title(figure_title(ev, "final error ‖x(N)‖ over the feasible grid points"));
  svg::AxisOptions ax;
  ax.y_label = "final error ‖x(N)‖₂ (log scale)";
  ax.x_tick_labels = false;
  ax.y_ticks = 12;
  o.axes(f, ax);
  const double la = std::log10(f.ylo), lb = std::log10(f.yhi);
  for (std::size_t k = 0; k < cols.size(); ++k) {
    const ErrorColumn& c = cols[k];
    const std::string& colour = svg::controller_colour(c.kind);
    const std::string name = control::name(c.kind);
    const double cx = f.px(static_cast<double>(k) + 0.5);
    o.text(cx, f.box.y + f.box.h + 18, name, fmt::format("text-anchor=\"middle\" font-size=\"12\" fill=\"{}\"", colour));
    o.text(cx, f.box.y + f.box.h + 34, fmt::format("n = {}", c.values.size()),
           "text-anchor=\"middle\" font-size=\"10\" fill=\"#555\"");
    if (c.values.empty()) {
      o.text(cx, f.box.y + f.box.h / 2, "no feasible", "text-anchor=\"middle\" font-size=\"10\" fill=\"#555\"");
      o.text(cx, f.box.y + f.box.h / 2 + 13, "point", "text-anchor=\"middle\" font-size=\"10\" fill=\"#555\"");
      continue;
    }
    const double vmin = c.values.front(), vmax = c.values.back();
    const double ymin = f.py(vmin), ymax = f.py(vmax);
    const double med = f.py(quantile(c.values, 0.5));
    // One value, or all within a pixel: a single mark and a single label.
    const bool single = ymin - ymax < 1.5;
    if (!single) {
      // Density: a fine histogram of log10 over the occupied range, smoothed by a Gaussian of
      // three bins, drawn as a mirrored outline.
      constexpr int kBins = 240;
      std::vector<double> count(kBins, 0);
      auto bin_of = [&](double v) { return std::clamp(static_cast<int>((std::log10(v) - la) / (lb - la) * kBins), 0, kBins - 1); };
      for (double v : c.values) count[static_cast<std::size_t>(bin_of(v))] += 1;
      const int first = bin_of(vmin), last = bin_of(vmax);
      std::vector<double> smooth(kBins, 0);
      constexpr double kSigma = 3;
      for (int i = first; i <= last; ++i)
        for (int j = std::max(first, i - 12); j <= std::min(last, i + 12); ++j)
          smooth[static_cast<std::size_t>(i)] += count[static_cast<std::size_t>(j)] * std::exp(-0.5 * (i - j) * (i - j) / (kSigma * kSigma));
      const double peak = *std::max_element(smooth.begin(), smooth.end());
      const double half = 0.42 * col_w;
      std::string pts;
      auto point = [&](int i, double side) {
        const double w = std::max(smooth[static_cast<std::size_t>(i)] / peak * half, 0.6);
        const double y = std::clamp(f.box.y + f.box.h - (i + 0.5) / kBins * f.box.h, ymax, ymin);
        pts += fmt::format("{}{:.1f},{:.1f}", pts.empty() ? "" : " ", cx + side * w, y);
      };
      for (int i = first; i <= last; ++i) point(i, 1);
      for (int i = last; i >= first; --i) point(i, -1);
      o.raw(fmt::format("<polygon class=\"violin\" points=\"{}\" fill=\"{}\" fill-opacity=\"0.30\" stroke=\"{}\" "
                        "stroke-width=\"0.8\"/>\n",
                        pts, colour, colour));
      const double q1 = f.py(quantile(c.values, 0.25)), q3 = f.py(quantile(c.values, 0.75));
      o.line(cx, ymin, cx, ymax, style("none", 1, "#333333", 1));
      o.raw(fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"16\" height=\"{:.1f}\" fill=\"white\" stroke=\"#333\"/>\n",
                        cx - 8, q3, std::max(q1 - q3, 0.5)));
    }
    o.raw(fmt::format("<line id=\"fe-median-{0}\" x1=\"{1:.1f}\" y1=\"{2:.2f}\" x2=\"{3:.1f}\" y2=\"{2:.2f}\" "
                      "stroke=\"black\" stroke-width=\"2.5\"/>\n",
                      name, cx - 12, med, cx + 12));
    o.raw(fmt::format("<line id=\"fe-min-{0}\" x1=\"{1:.1f}\" y1=\"{2:.2f}\" x2=\"{3:.1f}\" y2=\"{2:.2f}\" "
                      "stroke=\"{4}\" stroke-width=\"2\"/>\n",
                      name, cx - 18, ymin, cx + 18, colour));
    o.raw(fmt::format("<line id=\"fe-max-{0}\" x1=\"{1:.1f}\" y1=\"{2:.2f}\" x2=\"{3:.1f}\" y2=\"{2:.2f}\" "
                      "stroke=\"{4}\" stroke-width=\"2\"/>\n",
                      name, cx - 18, ymax, cx + 18, colour));
    if (single) {
      o.text(cx, ymax - 6, fmt::format("all {:.3g}", vmax), "text-anchor=\"middle\" font-size=\"10\"");
    } else {
      o.text(cx, ymax - 5, fmt::format("max {:.2g}", vmax), "text-anchor=\"middle\" font-size=\"10\"");
      o.text(cx, ymin + 13, c.clamped ? fmt::format("{} below {:g}", c.clamped, kFinalErrorFloor) : fmt::format("min {:.2g}", vmin),
             "text-anchor=\"middle\" font-size=\"10\"");
    }
  }
  if (clamped) {
    const double yf = f.py(kFinalErrorFloor);
    o.line(f.box.x, yf, f.box.x + f.box.w, yf, style("none", 1, "#777777", 1, "5 4"));
    o.text(f.box.x + f.box.w - 4, yf - 4, fmt::format("floor {:g}: smaller errors and 0 drawn here", kFinalErrorFloor),
           "text-anchor=\"end\" font-size=\"10\" fill=\"#555\"");
  }
  const double ly = f.box.y + f.box.h + 50;
  std::vector<svg::LegendEntry> legend{
      {"distribution (smoothed histogram on the log scale)", style("#888888", 0.3, "#888888", 0.8), svg::LegendEntry::Kind::Swatch},
      {"quartiles 25 %–75 %", style("white", 1, "#333333", 1), svg::LegendEntry::Kind::Swatch},
      {"median", style("none", 1, "black", 2.5), svg::LegendEntry::Kind::Line},
      {"min and max (controller colour); one value: \"all\"", style("none", 1, "#555555", 2), svg::LegendEntry::Kind::Line},
  };
  const double y = o.legend(f.box.x, ly, legend, 2, 360);
  o.set_height(y + 10);
  Figure fig;
  fig.file_name = "eval_final_error.svg";
  fig.title = "Final error per controller";
  fig.caption = fmt::format(
      "For each controller, the final error ‖x(N)‖ (Euclidean, N = {}) of the runs from its feasible grid points "
      "({} values in all); n is their number per controller. A controller whose errors all agree to the pixel shows one "
      "mark labelled \"all\".",
      ev.design->problem.N, total);
  if (clamped)
    fig.caption += fmt::format(" {} of the values are below {:g} (exact zeros among them) and are drawn at {:g}.", clamped,
                               kFinalErrorFloor, kFinalErrorFloor);
  fig.svg = o.str();
  return fig;
}

}  // namespace

std::vector<Figure> evaluation_figures(const Evaluation& ev) {
  std::vector<Figure> figures;
  if (!ev.design || !ev.sets || !ev.grid || !ev.sweep || !ev.metrics) return figures;
  auto append = [&](std::vector<Figure> more) {
    for (Figure& f : more) figures.push_back(std::move(f));
  };
  const bool planar = ev.design->problem.n() == 2 && ev.grid->dim() == 2;
  std::vector<Figure> plane = planar ? figures::plane_trajectory_figures(ev) : std::vector<Figure>{};
  // The runs from trajectory_x0 first: the state plane, the states and inputs over time, the tubes.
  if (!plane.empty()) figures.push_back(std::move(plane.front()));
  append(figures::time_series_figures(ev));
  for (std::size_t i = 1; i < plane.size(); ++i) figures.push_back(std::move(plane[i]));
  // The sets and the grid.
  if (planar) {
    figures.push_back(controllable_sets_figure(ev));
    if (ev.sets->rmpc_l1.fits()) figures.push_back(sets_figure(ev, design::ModelId::RmpcL1));
    if (ev.sets->rmpc.fits()) figures.push_back(sets_figure(ev, design::ModelId::Rmpc));
    figures.push_back(sublevel_figure(ev));
  } else if (ev.grid->dim() >= 3 && ev.design->problem.n() == ev.grid->dim()) {
    std::vector<std::pair<int, int>> slices = ev.slices;
    if (slices.empty()) slices.emplace_back(0, 1);
    for (const auto& [i, j] : slices) {
      if (i < 0 || j <= i || j >= ev.grid->dim()) continue;
      if (!slice_2d(ev.design->rmpc.X, slice_point(*ev.grid, i, j), i, j).is_empty())
        figures.push_back(controllable_sets_slice_figure(ev, i, j));
    }
  }
  figures.push_back(final_error_figure(ev));
  // The ℓ1 layer: the estimators' worst runs and the adaptive estimates.
  append(figures::estimator_figures(ev));
  return figures;
}

}  // namespace tubecert::io
