// The figures of the evaluation report (include/tubecert/io/evaluation_report.h).
//
// Every figure carries its title, axis labels, a legend and its caption inside the SVG, so
// that it reads on its own. Controllers have one colour each everywhere (svg::controller_colour).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "io/svg_plot.h"
#include "tubecert/geometry/zonotope_lp.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::io {
namespace {

using control::ControllerKind;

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

svg::Style make_style(std::string fill, double fill_opacity, std::string stroke, double width, std::string dash = "") {
  svg::Style s;
  s.fill = std::move(fill), s.fill_opacity = fill_opacity, s.stroke = std::move(stroke), s.stroke_width = width;
  s.dash = std::move(dash);
  return s;
}

void draw_set(svg::Document& o, const svg::Frame& f, const Polytope& P, const svg::Style& style) {
  if (!P.is_empty()) o.polygon(f, P.vertices_double(), style);
}

// The data box of X, padded.
struct DataBox {
  double xlo, xhi, ylo, yhi;
};

DataBox box_of(const Polytope& X) {
  const Eigen::MatrixXd V = X.vertices_double();
  const auto [xlo, xhi] = svg::padded(V.col(0).minCoeff(), V.col(0).maxCoeff(), 0.05);
  const auto [ylo, yhi] = svg::padded(V.col(1).minCoeff(), V.col(1).maxCoeff(), 0.05);
  return {xlo, xhi, ylo, yhi};
}

svg::AxisOptions state_axes(std::string title) {
  svg::AxisOptions a;
  a.title = std::move(title);
  a.x_label = "state x1";
  a.y_label = "state x2";
  a.origin_axes = true;
  return a;
}

// Title line at the top; the caption under everything, then the final height.
void finish(svg::Document& o, double y, const std::string& caption) {
  y = o.paragraph(20, y + 8, o.width() - 40, caption, 12);
  o.set_height(y + 6);
}

std::string fmt_area(double a) { return fmt::format("{:.6g}", a); }

// Every controller's K_N,δ (M22), seen through `view` (the identity in 2-D, a slice in n-D),
// outlined in its colour and dash, with its legend entry.
template <class View, class Label>
void draw_approximations(svg::Document& o, const svg::Frame& f, const eval::Metrics& m, View view,
                         std::vector<svg::LegendEntry>& legend, Label label) {
  // Distinct dashes as well as colours: sets that nearly coincide stay distinguishable.
  static const char* kDash[7] = {"", "9 3", "", "3 3", "12 3 3 3", "6 2 2 2", ""};
  for (const eval::ControllerMetrics& c : m.controllers) {
    const auto i = static_cast<std::size_t>(std::find(control::kAllControllers.begin(), control::kAllControllers.end(),
                                                      c.kind) -
                                            control::kAllControllers.begin());
    const svg::Style st = make_style("none", 1, svg::controller_colour(c.kind), 2, i < 7 ? kDash[i] : "");
    draw_set(o, f, view(c.approximation), st);
    legend.push_back({label(c), st, svg::LegendEntry::Kind::Line});
  }
}

// ---- eval_sets_rmpc_l1.svg ----------------------------------------------------------------

Figure sets_figure(const Evaluation& ev) {
  const design::TubeSets& ts = (*ev.sets)[1];
  const SetBundle& s = ts.sets;
  const DataBox b = box_of(ts.model.X);
  const svg::Frame f = svg::Frame::equal_scale(75, 60, 600, b.xlo, b.xhi, b.ylo, b.yhi);
  svg::Document o(f.box.x + f.box.w + 300, 0, "ev-sets");
  o.text(20, 26, fmt::format("{}: RMPC-L1 sets and its feasible grid points", ev.design->problem.name),
         "font-size=\"16\" font-weight=\"bold\"");
  o.axes(f, state_axes(""));
  o.begin_clip(f);
  const svg::Style sX = make_style("none", 1, "#222222", 1.6), sXbar = make_style("none", 1, "#1f5fbf", 1.4, "6 4");
  const svg::Style sKH = make_style("#bdbdbd", 0.45, "#636363", 1.4), sXf = make_style("#ff9800", 0.55, "#e65100", 1.4);
  const svg::Style sZ = make_style("#e53935", 0.6, "#b71c1c", 1.4);
  draw_set(o, f, ts.model.X, sX);
  draw_set(o, f, s.K_H, sKH);
  // The feasible points of RMPC-L1, as vertical runs of consecutive lattice points.
  const eval::ControllerSweep* cs = find_sweep(*ev.sweep, ControllerKind::RmpcL1);
  const std::string& colour = svg::controller_colour(ControllerKind::RmpcL1);
  std::int64_t n_feasible = 0;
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
    const double delta = to_double(ev.grid->step);
    const double px_step = delta / (f.xhi - f.xlo) * f.box.w;
    o.point_runs(f, runs, delta, std::clamp(0.6 * px_step, 0.8, 4.0), colour);
  }
  draw_set(o, f, s.X_bar, sXbar);
  draw_set(o, f, s.Xf_bar, sXf);
  draw_set(o, f, s.Z, sZ);
  // Feasible points outside K_H (the validation's exceptions), circled.
  std::size_t n_outside = 0;
  for (const eval::Validation& v : ev.metrics->validation) {
    if (v.kind != ControllerKind::RmpcL1) continue;
    Eigen::MatrixXd P(static_cast<Eigen::Index>(v.feasible_outside_K_H.size()), 2);
    Eigen::Index r = 0;
    for (std::int64_t id : v.feasible_outside_K_H)
      if (id >= 0 && id < ev.grid->size()) P.row(r++) = ev.grid->points.row(id).head<2>();
    n_outside = static_cast<std::size_t>(r);
    o.circles(f, P.topRows(r), 4, make_style("none", 1, "#000000", 1.5), "class=\"outside-K_H\"");
  }
  o.end_clip();
  std::vector<svg::LegendEntry> legend{
      {"X (state constraints)", sX, svg::LegendEntry::Kind::Swatch},
      {"X̄ = X ⊖ Z", sXbar, svg::LegendEntry::Kind::Swatch},
      {fmt::format("K_H (H = {}), area {}", ts.model.H, fmt_area(ev.metrics->area_K_H_rmpc_l1.value_or(0))), sKH,
       svg::LegendEntry::Kind::Swatch},
      {"X̄f (terminal set)", sXf, svg::LegendEntry::Kind::Swatch},
      {"Z (tube cross-section)", sZ, svg::LegendEntry::Kind::Swatch},
      {fmt::format("feasible grid point ({})", n_feasible), make_style(colour, 1, "none", 0),
       svg::LegendEntry::Kind::Marker},
      {fmt::format("feasible, outside K_H ({})", n_outside), make_style("none", 1, "#000000", 1.5),
       svg::LegendEntry::Kind::Circle},
  };
  o.legend(f.box.x + f.box.w + 20, f.box.y, legend, 1, 0, "Legend");
  Figure fig;
  fig.file_name = "eval_sets_rmpc_l1.svg";
  fig.title = "RMPC-L1: sets and feasible grid points";
  fig.caption = fmt::format(
      "The exact sets of the RMPC-L1 model (A_m, b_l1, W_l1) and the grid points x0 of X_δ (δ = {}) from which the "
      "RMPC-L1 run of N = {} steps is feasible (u(k) ∈ U, x(k+1) ∈ X, every QP feasible); grid points not drawn are "
      "infeasible. Every feasible point should lie in K_H (the validation of docs/method.md §5); circled points do not.",
      to_decimal_string(ev.grid->step, 6), ev.design->problem.N);
  finish(o, f.box.y + f.box.h + 50, fig.caption);
  fig.svg = o.str();
  return fig;
}

// ---- eval_controllable_sets.svg -----------------------------------------------------------

Figure controllable_sets_figure(const Evaluation& ev) {
  const eval::Metrics& m = *ev.metrics;
  const DataBox b = box_of(ev.design->rmpc.X);
  const svg::Frame f = svg::Frame::equal_scale(75, 60, 600, b.xlo, b.xhi, b.ylo, b.yhi);
  svg::Document o(f.box.x + f.box.w + 360, 0, "ev-cs");
  o.text(20, 26, fmt::format("{}: controllable-set approximations of the seven controllers", ev.design->problem.name),
         "font-size=\"16\" font-weight=\"bold\"");
  o.axes(f, state_axes(""));
  o.begin_clip(f);
  const svg::Style sX = make_style("none", 1, "#222222", 1.2);
  draw_set(o, f, ev.design->rmpc.X, sX);
  std::vector<svg::LegendEntry> legend{{"X (state constraints)", sX, svg::LegendEntry::Kind::Line}};
  draw_approximations(o, f, m, [](const Polytope& P) { return P; }, legend, [](const eval::ControllerMetrics& c) {
    // No percentage without RMPC-L1's K_H (its tube does not fit): "0.00 %" would be false.
    return c.area_pct_of_rmpc_l1
               ? fmt::format("{} K_N,δ: area {} ({:.2f} %)", control::name(c.kind), fmt_area(c.area), *c.area_pct_of_rmpc_l1)
               : fmt::format("{} K_N,δ: area {}", control::name(c.kind), fmt_area(c.area));
  });
  const std::pair<ControllerKind, std::pair<const Polytope*, double>> kh[2] = {
      {ControllerKind::Rmpc, {&(*ev.sets)[0].sets.K_H, m.area_K_H_rmpc.value_or(0)}},
      {ControllerKind::RmpcL1, {&(*ev.sets)[1].sets.K_H, m.area_K_H_rmpc_l1.value_or(0)}}};
  for (const auto& [kind, set] : kh) {
    if (!(*ev.sets)[kind == ControllerKind::Rmpc ? 0 : 1].fits()) continue;  // no K_H: the tube does not fit
    const std::string& c = svg::controller_colour(kind);
    const svg::Style st = make_style(c, 0.10, c, 1.2, "2 3");
    draw_set(o, f, *set.first, st);
    legend.push_back({fmt::format("{} K_H: area {}", control::name(kind), fmt_area(set.second)), st,
                      svg::LegendEntry::Kind::Swatch});
  }
  o.end_clip();
  const double ly = o.legend(f.box.x + f.box.w + 20, f.box.y, legend, 1, 0, "Legend");
  o.text(f.box.x + f.box.w + 20, ly + 14, fmt::format("area X = {}", fmt_area(m.area_X)), "font-size=\"11\"");
  Figure fig;
  fig.file_name = "eval_controllable_sets.svg";
  fig.title = "Controllable sets of the seven controllers";
  fig.caption = fmt::format(
      "For each controller, K_N,δ = (conv(feasible grid points) ⊕ B(δ)) ∩ X (M22), with B(δ) the regular {}-gon in "
      "the circle of radius δ = {}; for RMPC and RMPC-L1 also the robust controllable set K_H (M24), shaded and dotted. "
      "Percentages are of the area of RMPC-L1's K_H.",
      m.ball_sides, to_decimal_string(ev.grid->step, 6));
  finish(o, f.box.y + f.box.h + 50, fig.caption);
  fig.svg = o.str();
  return fig;
}

// ---- eval_controllable_sets_slice.svg (n >= 3) ---------------------------------------------

// The slice {x : x_j = c_j for j >= 2} of P as a polygon in (x1, x2): P's rows with the fixed
// coordinates moved to the right-hand side (exact; empty when the plane misses P).
Polytope slice_2d(const Polytope& P, const QVector& c) {
  const Eigen::Index n = P.dim();
  QVector b = P.b();
  for (Eigen::Index j = 2; j < n; ++j) b -= P.A().col(j) * c(j);
  return Polytope::from_halfspaces(P.A().leftCols(2), b);
}

// The slice's fixed coordinates: per coordinate j >= 2, the lattice value origin_j + kδ nearest
// to 0 with k >= 0 (0 itself when it is on the grid).
QVector slice_point(const eval::Grid& g) {
  QVector c = QVector::Zero(g.dim());
  for (Eigen::Index j = 2; j < g.dim(); ++j) {
    const Rational k = -g.origin(j) / g.step;
    mpz_class fl;
    mpz_fdiv_q(fl.get_mpz_t(), k.get_num_mpz_t(), k.get_den_mpz_t());  // floor
    Rational cand(fl);
    if ((k - cand) * 2 > 1) cand += 1;
    if (cand < 0) cand = 0;
    c(j) = g.origin(j) + cand * g.step;
  }
  return c;
}

Figure controllable_sets_slice_figure(const Evaluation& ev) {
  const eval::Metrics& m = *ev.metrics;
  const eval::Grid& g = *ev.grid;
  const Eigen::Index n = g.dim();
  const QVector c = slice_point(g);
  std::string plane;
  for (Eigen::Index j = 2; j < n; ++j) plane += fmt::format("{}x{} = {}", j > 2 ? ", " : "", j + 1, to_decimal_string(c(j), 6));
  const Polytope X = slice_2d(ev.design->rmpc.X, c);
  const DataBox b = box_of(X);
  const svg::Frame f = svg::Frame::equal_scale(75, 60, 600, b.xlo, b.xhi, b.ylo, b.yhi);
  svg::Document o(f.box.x + f.box.w + 380, 0, "ev-slice");
  o.text(20, 26, fmt::format("{}: controllable sets, the slice {}", ev.design->problem.name, plane),
         "font-size=\"16\" font-weight=\"bold\"");
  o.axes(f, state_axes(""));
  o.begin_clip(f);
  const svg::Style sX = make_style("none", 1, "#222222", 1.2);
  draw_set(o, f, X, sX);
  std::vector<svg::LegendEntry> legend{{"X (state constraints)", sX, svg::LegendEntry::Kind::Line}};
  draw_approximations(o, f, m, [&](const Polytope& P) { return P.is_empty() ? Polytope::empty(2) : slice_2d(P, c); },
                      legend, [](const eval::ControllerMetrics& cm) {
                        return fmt::format("{} K_N,δ (volume {})", control::name(cm.kind), fmt_area(cm.area));
                      });
  for (std::size_t t = 0; t < 2; ++t) {
    const ControllerKind kind = t == 0 ? ControllerKind::Rmpc : ControllerKind::RmpcL1;
    const std::string& col = svg::controller_colour(kind);
    const svg::Style st = make_style(col, 0.10, col, 1.2, "2 3");
    if (!(*ev.sets)[t].fits()) continue;  // no K_H: the tube does not fit
    const SetBundle& sb = (*ev.sets)[t].sets;
    if (sb.explicit_sets) {
      draw_set(o, f, slice_2d(sb.K_H, c), st);
      legend.push_back({fmt::format("{} K_H", control::name(kind)), st, svg::LegendEntry::Kind::Swatch});
      continue;
    }
    // K_H = K̄_H ⊕ Z is kept as the sum: its slice is drawn through boundary points found by
    // ray shots in the plane (double, geometry/zonotope_lp.h), from a point of K̄_H's slice
    // (inside K_H since 0 ∈ Z); K̄_H's own slice is drawn too.
    const Polytope Kb = slice_2d(sb.K_bar.back(), c);
    if (!Kb.is_empty() && sb.Z_zonotope) {
      const ZonotopeSumLp lp(sb.K_bar.back(), *sb.Z_zonotope);
      Eigen::VectorXd from = to_double(c);
      from.head(2) = to_double(QVector(Kb.interior_point()));
      constexpr int kRays = 128;
      Eigen::MatrixXd pts(kRays, 2);
      Eigen::Index k = 0;
      for (int r = 0; r < kRays; ++r) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        d(0) = std::cos(2 * std::numbers::pi * r / kRays);
        d(1) = std::sin(2 * std::numbers::pi * r / kRays);
        const double len = lp.ray(from, d);
        if (std::isfinite(len)) pts.row(k++) = (from.head(2) + len * d.head(2)).transpose();
      }
      if (k >= 3) {
        const svg::Style sk = make_style(col, 0.06, col, 1.6);
        draw_set(o, f, Polytope::from_vertices(from_double(Eigen::MatrixXd(pts.topRows(k)))), sk);
        legend.push_back({fmt::format("{} K_H (through {} boundary points)", control::name(kind), k), sk,
                          svg::LegendEntry::Kind::Swatch});
      }
    }
    draw_set(o, f, Kb, st);
    legend.push_back({fmt::format("{} K̄_H (inside K_H)", control::name(kind)), st, svg::LegendEntry::Kind::Swatch});
  }
  // RMPC-L1's feasible grid points on the slice.
  if (const eval::ControllerSweep* cs = find_sweep(*ev.sweep, ControllerKind::RmpcL1)) {
    std::vector<Eigen::Index> rows;
    for (std::size_t p = 0; p < cs->points.size(); ++p) {
      if (!cs->points[p].feasible) continue;
      const QVector y = g.exact_point(grid_id(*ev.sweep, p));
      bool on = true;
      for (Eigen::Index j = 2; j < n && on; ++j) on = y(j) == c(j);
      if (on) rows.push_back(static_cast<Eigen::Index>(p));
    }
    Eigen::MatrixXd P(static_cast<Eigen::Index>(rows.size()), 2);
    for (std::size_t r = 0; r < rows.size(); ++r)
      P.row(static_cast<Eigen::Index>(r)) = g.points.row(grid_id(*ev.sweep, static_cast<std::size_t>(rows[r]))).head(2);
    const svg::Style sp = make_style(svg::controller_colour(ControllerKind::RmpcL1), 1, "none", 0);
    if (P.rows() > 0) o.circles(f, P, 2.5, sp, "class=\"feasible\"");
    legend.push_back({fmt::format("RMPC-L1 feasible grid points on the slice ({})", P.rows()), sp,
                      svg::LegendEntry::Kind::Swatch});
  }
  o.end_clip();
  const double ly = o.legend(f.box.x + f.box.w + 20, f.box.y, legend, 1, 0, "Legend");
  o.text(f.box.x + f.box.w + 20, ly + 14, fmt::format("volume X = {}", fmt_area(m.area_X)), "font-size=\"11\"");
  Figure fig;
  fig.file_name = "eval_controllable_sets_slice.svg";
  fig.title = "Controllable sets: a 2-D slice";
  fig.caption = fmt::format(
      "The slice {} (a section, not a projection) of the {}-D sets: X, each controller's K_N,δ = "
      "(conv(feasible grid points) ⊕ B(δ)) ∩ X (M22) with δ = {}, and for RMPC and RMPC-L1 {} (shaded, dotted); the "
      "dots are RMPC-L1's feasible grid points that lie on the slice. Volumes are of the {}-D sets.",
      plane, n, to_decimal_string(ev.grid->step, 6),
      (*ev.sets)[1].sets.explicit_sets ? "the robust controllable set K_H (M24)"
                                       : "K̄_H, whose sum with Z is K_H (K_H itself is kept as that sum and not drawn)",
      n);
  finish(o, f.box.y + f.box.h + 50, fig.caption);
  fig.svg = o.str();
  return fig;
}

// ---- eval_sublevel_sets.svg ---------------------------------------------------------------

// A light-to-dark ramp for the sublevels (viridis, reversed: small ζ dark).
std::string zeta_colour(std::size_t i, std::size_t count) {
  static const char* kRamp[6] = {"#440154", "#414487", "#2a788e", "#22a884", "#7ad151", "#e3c800"};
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
  const double panel_w = 440, gap = 90;
  const double width = 75 + std::max<double>(1, static_cast<double>(shown.size())) * (panel_w + gap);
  svg::Document o(width, 0, "ev-sub");
  o.text(20, 26, fmt::format("{}: cost sublevel sets V_δ(ζ) of L1AC and RMPC-L1", ev.design->problem.name),
         "font-size=\"16\" font-weight=\"bold\"");
  double bottom = 70;
  const std::size_t nz = m.sublevel.size();
  for (std::size_t p = 0; p < shown.size(); ++p) {
    const svg::Frame f =
        svg::Frame::equal_scale(75 + static_cast<double>(p) * (panel_w + gap), 70, panel_w, b.xlo, b.xhi, b.ylo, b.yhi);
    o.axes(f, state_axes(control::name(shown[p].first)));
    o.begin_clip(f);
    draw_set(o, f, ev.design->rmpc.X, make_style("none", 1, "#222222", 1.2));
    // Largest ζ first, so that the smaller sets are drawn over it.
    for (std::size_t z = nz; z-- > 0;) {
      const std::vector<eval::SublevelMetrics>& row = m.sublevel[z].second;
      if (shown[p].second >= row.size()) continue;
      const std::string c = zeta_colour(z, nz);
      draw_set(o, f, row[shown[p].second].set, make_style(c, 0.18, c, 1.6));
    }
    o.end_clip();
    bottom = std::max(bottom, f.box.y + f.box.h);
  }
  std::vector<svg::LegendEntry> legend;
  for (std::size_t z = 0; z < nz; ++z) {
    const std::string c = zeta_colour(z, nz);
    std::string label = "ζ = " + m.sublevel[z].first;
    for (const auto& [kind, i] : shown)
      if (i < m.sublevel[z].second.size())
        label += fmt::format("; {} {}", control::name(kind), fmt_area(m.sublevel[z].second[i].area));
    legend.push_back({label, make_style(c, 0.18, c, 1.6), svg::LegendEntry::Kind::Swatch});
  }
  const double y = o.legend(75, bottom + 50, legend, 2, 380, "Sublevel ζ (areas)");
  Figure fig;
  fig.file_name = "eval_sublevel_sets.svg";
  fig.title = "Cost sublevel sets of L1AC and RMPC-L1";
  fig.caption =
      "V_δ(ζ) = conv{feasible grid points x0 with V_N(x0) <= ζ} (M23), V_N the cost of the run with the plant input "
      "and the LQR weights Q, R; one colour per ζ, the same in both panels. The sublevel table of the report gives "
      "the areas relative to RMPC-L1 and the subset relations for all seven controllers.";
  finish(o, y + 4, fig.caption);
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
  std::size_t clamped = 0;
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
    cols.push_back(std::move(c));
  }
  // Whole decades around the data with room for the labels below min and above max, at least two.
  double a = std::floor(std::log10(lo) - 0.5), bdec = std::ceil(std::log10(hi) + 0.3);
  if (bdec - a < 2) a -= 1, bdec += 1;
  const double col_w = 100;
  svg::Frame f;
  f.box = {90, 60, col_w * static_cast<double>(std::max<std::size_t>(cols.size(), 1)), 420};
  f.xlo = 0, f.xhi = static_cast<double>(std::max<std::size_t>(cols.size(), 1));
  f.ylo = std::pow(10.0, a), f.yhi = std::pow(10.0, bdec), f.log_y = true;
  svg::Document o(f.box.x + f.box.w + 40, 0, "ev-fe");
  o.text(20, 26, fmt::format("{}: final error ‖x(N)‖ over the feasible grid points", ev.design->problem.name),
         "font-size=\"16\" font-weight=\"bold\"");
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
    // Density: a histogram on 60 bins of log10 over the axis, drawn as a mirrored outline.
    constexpr int kBins = 60;
    std::vector<double> count(kBins, 0);
    for (double v : c.values) {
      const int bin = std::clamp(static_cast<int>((std::log10(v) - la) / (lb - la) * kBins), 0, kBins - 1);
      count[bin] += 1;
    }
    const double peak = *std::max_element(count.begin(), count.end());
    const double half = 0.42 * col_w;
    // Only over the occupied bins (an empty bin at either end would draw a line along the axis).
    int first = 0, last = kBins - 1;
    while (count[first] == 0) ++first;
    while (count[last] == 0) --last;
    const int nb = last - first + 1;
    Eigen::MatrixXd violin(2 * nb, 2);
    for (int i = first; i <= last; ++i) {
      const double w = std::max(count[i] / peak * half, 0.5);
      const double y = f.box.y + f.box.h - (i + 0.5) / kBins * f.box.h;
      violin.row(i - first) << cx + w, y;
      violin.row(2 * nb - 1 - (i - first)) << cx - w, y;
    }
    std::string pts;
    for (Eigen::Index i = 0; i < violin.rows(); ++i)
      pts += fmt::format("{}{:.1f},{:.1f}", i ? " " : "", violin(i, 0), violin(i, 1));
    o.raw(fmt::format("<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"0.30\" stroke=\"{}\" stroke-width=\"0.8\"/>\n",
                      pts, colour, colour));
    // Quartile box, median, min and max.
    const double q1 = f.py(quantile(c.values, 0.25)), q3 = f.py(quantile(c.values, 0.75));
    const double med = f.py(quantile(c.values, 0.5));
    const double ymin = f.py(c.values.front()), ymax = f.py(c.values.back());
    o.line(cx, ymin, cx, ymax, make_style("none", 1, "#333333", 1));
    o.raw(fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"16\" height=\"{:.1f}\" fill=\"white\" stroke=\"#333\"/>\n",
                      cx - 8, q3, std::max(q1 - q3, 0.5)));
    o.raw(fmt::format("<line id=\"fe-median-{0}\" x1=\"{1:.1f}\" y1=\"{2:.2f}\" x2=\"{3:.1f}\" y2=\"{2:.2f}\" "
                      "stroke=\"black\" stroke-width=\"2.5\"/>\n",
                      name, cx - 12, med, cx + 12));
    o.raw(fmt::format("<line id=\"fe-min-{0}\" x1=\"{1:.1f}\" y1=\"{2:.2f}\" x2=\"{3:.1f}\" y2=\"{2:.2f}\" "
                      "stroke=\"{4}\" stroke-width=\"2\"/>\n",
                      name, cx - 18, ymin, cx + 18, colour));
    o.raw(fmt::format("<line id=\"fe-max-{0}\" x1=\"{1:.1f}\" y1=\"{2:.2f}\" x2=\"{3:.1f}\" y2=\"{2:.2f}\" "
                      "stroke=\"{4}\" stroke-width=\"2\"/>\n",
                      name, cx - 18, ymax, cx + 18, colour));
    o.text(cx, ymax - 5, fmt::format("max {:.2g}", c.values.back()), "text-anchor=\"middle\" font-size=\"10\"");
    o.text(cx, ymin + 13, c.clamped ? fmt::format("{} below {:g}", c.clamped, kFinalErrorFloor)
                                    : fmt::format("min {:.2g}", c.values.front()),
           "text-anchor=\"middle\" font-size=\"10\"");
  }
  if (clamped) {
    const double yf = f.py(kFinalErrorFloor);
    o.line(f.box.x, yf, f.box.x + f.box.w, yf, make_style("none", 1, "#777777", 1, "5 4"));
    o.text(f.box.x + f.box.w - 4, yf - 4, fmt::format("floor {:g}: smaller errors and 0 drawn here", kFinalErrorFloor),
           "text-anchor=\"end\" font-size=\"10\" fill=\"#555\"");
  }
  // Legend of the glyphs.
  const double ly = f.box.y + f.box.h + 50;
  std::vector<svg::LegendEntry> legend{
      {"distribution (histogram on log scale)", make_style("#888888", 0.3, "#888888", 0.8), svg::LegendEntry::Kind::Swatch},
      {"quartiles 25 %–75 %", make_style("white", 1, "#333333", 1), svg::LegendEntry::Kind::Swatch},
      {"median", make_style("none", 1, "black", 2.5), svg::LegendEntry::Kind::Line},
      {"min and max (controller colour)", make_style("none", 1, "#555555", 2), svg::LegendEntry::Kind::Line},
  };
  const double y = o.legend(f.box.x, ly, legend, 2, 300);
  Figure fig;
  fig.file_name = "eval_final_error.svg";
  fig.title = "Final error per controller";
  fig.caption = fmt::format(
      "For each controller, the final error ‖x(N)‖ (Euclidean, N = {}) of the runs from its feasible grid points; "
      "n is their number. Errors below {:g} (exact zeros among them) are drawn at {:g}: {} of the {} values shown.",
      ev.design->problem.N, kFinalErrorFloor, kFinalErrorFloor, clamped,
      [&] {
        std::size_t t = 0;
        for (const ErrorColumn& c : cols) t += c.values.size();
        return t;
      }());
  finish(o, y + 4, fig.caption);
  fig.svg = o.str();
  return fig;
}

}  // namespace

std::vector<Figure> evaluation_figures(const Evaluation& ev) {
  std::vector<Figure> figures;
  if (!ev.design || !ev.sets || ev.sets->size() < 2 || !ev.grid || !ev.sweep || !ev.metrics) return figures;
  if (ev.design->problem.n() != 2 || ev.grid->dim() != 2) {
    // n >= 3: a 2-D slice of the controllable sets, and the final errors (any n).
    if (ev.grid->dim() >= 3 && !slice_2d(ev.design->rmpc.X, slice_point(*ev.grid)).is_empty())
      figures.push_back(controllable_sets_slice_figure(ev));
    figures.push_back(final_error_figure(ev));
    return figures;
  }
  if ((*ev.sets)[1].fits()) figures.push_back(sets_figure(ev));
  figures.push_back(controllable_sets_figure(ev));
  figures.push_back(sublevel_figure(ev));
  if (!ev.trajectories.empty()) {
    Figure fig;
    fig.file_name = "eval_trajectories.svg";
    fig.title = "Trajectories of RMPC, L1AC and RMPC-L1";
    fig.caption = "Closed-loop runs from trajectory_x0 with the true θ, ξ; the tube x̄0*(k) ⊕ Z of the tube "
                  "controllers is shaded, and the right panel zooms in near the origin.";
    fig.svg = simulate_figure_svg(*ev.design, *ev.sets, ev.trajectories);
    figures.push_back(std::move(fig));
  }
  figures.push_back(final_error_figure(ev));
  return figures;
}

}  // namespace tubecert::io
