// The report page of `tubecert reproduce` (include/tubecert/io/evaluation_report.h): one
// description of the page's content (write_page) rendered by two writers, Markdown and HTML,
// so that both always carry the same tables.
//
// Escaping. Every string that comes from the problem or the data is plain text here; the
// writers escape it (io/text_escape.h: html_escape, and markdown_escape, which also keeps
// Markdown's own syntax (links, images, emphasis, '|' of a table cell) from forming).
// Figures are SVG markup made by evaluation_figures (already escaped) and are inlined as is.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "io/svg_plot.h"
#include "io/text_escape.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::io {
namespace {

using control::ControllerKind;

/// Exception lists of the validation show at most this many grid points, then the count.
constexpr std::size_t kMaxListedPoints = 20;

struct Cell {
  std::string text;
  std::string css;  ///< HTML class ("pass", "fail", "finding", …); "" none
  Cell(std::string t = "", std::string c = "") : text(std::move(t)), css(std::move(c)) {}
  Cell(const char* t) : text(t) {}
};

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<Cell>> rows;
};

class Writer {
 public:
  virtual ~Writer() = default;
  virtual void heading(int level, const std::string& text) = 0;
  virtual void paragraph(const std::string& text) = 0;
  virtual void table(const Table& t) = 0;
  virtual void figure(const Figure& f) = 0;
  virtual std::string finish() = 0;
};

// ---- Markdown ------------------------------------------------------------------------------

class MarkdownWriter : public Writer {
 public:
  void heading(int level, const std::string& text) override {
    out_ += std::string(static_cast<std::size_t>(level), '#') + " " + markdown_escape(text) + "\n\n";
  }
  void paragraph(const std::string& text) override { out_ += markdown_escape(text) + "\n\n"; }
  void table(const Table& t) override {
    out_ += "|";
    for (const std::string& h : t.header) out_ += " " + markdown_escape(h, true) + " |";
    out_ += "\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) out_ += i == 0 ? " --- |" : " ---: |";
    out_ += "\n";
    for (const auto& row : t.rows) {
      out_ += "|";
      for (const Cell& c : row) {
        const bool strong = c.css == "fail" || c.css == "finding";
        out_ += " " + std::string(strong ? "**" : "") + markdown_escape(c.text, true) + (strong ? "**" : "") + " |";
      }
      out_ += "\n";
    }
    out_ += "\n";
  }
  void figure(const Figure& f) override {
    out_ += fmt::format("![{}]({})\n\n*{}*\n\n", markdown_escape(f.title), f.file_name, markdown_escape(f.caption));
  }
  std::string finish() override { return out_; }

 private:
  std::string out_;
};

// ---- HTML ----------------------------------------------------------------------------------

const char* kStyle = R"(body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; margin: 24px auto; max-width: 1360px;
       color: #222; line-height: 1.4; padding: 0 16px; }
h1 { font-size: 1.6em; border-bottom: 2px solid #444; padding-bottom: 4px; }
h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #bbb; }
h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 8px 0 16px; font-size: 0.92em; }
th, td { border: 1px solid #c8c8c8; padding: 3px 8px; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.pass { color: #1b7a1b; font-weight: bold; }
td.fail { color: #fff; background: #c62828; font-weight: bold; }
td.finding { color: #000; background: #ffcc80; font-weight: bold; }
td.dim { color: #888; }
figure { margin: 16px 0 32px; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #333; max-width: 1100px; }
.scroll { overflow-x: auto; }
)";

class HtmlWriter : public Writer {
 public:
  explicit HtmlWriter(const std::string& title) {
    out_ = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title) +
           "</title>\n<style>\n" + kStyle + "</style>\n</head>\n<body>\n";
  }
  void heading(int level, const std::string& text) override {
    out_ += fmt::format("<h{0}>{1}</h{0}>\n", level, html_escape(text));
  }
  void paragraph(const std::string& text) override { out_ += "<p>" + html_escape(text) + "</p>\n"; }
  void table(const Table& t) override {
    out_ += "<div class=\"scroll\"><table>\n<thead><tr>";
    for (const std::string& h : t.header) out_ += "<th>" + html_escape(h) + "</th>";
    out_ += "</tr></thead>\n<tbody>\n";
    for (const auto& row : t.rows) {
      out_ += "<tr>";
      for (const Cell& c : row) {
        // Lines of a cell ('\n') as <br>.
        std::string text = html_escape(c.text);
        for (std::size_t i = text.find('\n'); i != std::string::npos; i = text.find('\n', i)) text.replace(i, 1, "<br>");
        out_ += (c.css.empty() ? "<td>" : "<td class=\"" + c.css + "\">") + text + "</td>";
      }
      out_ += "</tr>\n";
    }
    out_ += "</tbody>\n</table></div>\n";
  }
  void figure(const Figure& f) override {
    out_ += "<figure id=\"" + html_escape(f.file_name) + "\">\n" + f.svg + "<figcaption>" + html_escape(f.caption) +
            " (" + html_escape(f.file_name) + ")</figcaption>\n</figure>\n";
  }
  std::string finish() override { return out_ + "</body>\n</html>\n"; }

 private:
  std::string out_;
};

// ---- the content ---------------------------------------------------------------------------

std::string num(double v, int digits = 6) { return fmt::format("{:.{}g}", v, digits); }
std::string pct(double v) { return fmt::format("{:.2f} %", v); }
// A containment that was decided, or "—" when it was not (RMPC-L1 not swept).
std::string yes_no(const std::optional<bool>& v) { return !v ? "—" : *v ? "yes" : "no"; }
std::string opt(const std::optional<double>& v, int digits = 4) { return v ? num(*v, digits) : std::string("—"); }
Cell num_cell(std::string s) { return Cell(std::move(s), "num"); }

std::string point_text(const Evaluation& ev, std::int64_t id) {
  if (!ev.grid || id < 0 || id >= ev.grid->size()) return fmt::format("#{}", id);
  std::string s = fmt::format("#{} (", id);
  for (Eigen::Index j = 0; j < ev.grid->points.cols(); ++j) s += fmt::format("{}{:.6g}", j ? ", " : "", ev.grid->points(id, j));
  return s + ")";
}

std::string point_list(const Evaluation& ev, const std::vector<std::int64_t>& ids) {
  if (ids.empty()) return "none";
  std::string s;
  for (std::size_t i = 0; i < std::min(ids.size(), kMaxListedPoints); ++i) s += (i ? ", " : "") + point_text(ev, ids[i]);
  if (ids.size() > kMaxListedPoints) s += fmt::format(", … and {} more", ids.size() - kMaxListedPoints);
  return s;
}

Cell check_marker(const CheckLine& c) {
  if (c.holds) return Cell("PASS", "pass");
  return c.finding_only ? Cell("FINDING", "finding") : Cell("FAIL", "fail");
}

void write_header(Writer& w, const Evaluation& ev) {
  const Problem* p = ev.design ? &ev.design->problem : nullptr;
  w.heading(1, "tubecert reproduce: " + (p ? p->name : std::string("(no problem)")));
  std::string meta = fmt::format("Problem file: {}. tubecert {}.", ev.problem_file.empty() ? "—" : ev.problem_file,
                                 ev.version.empty() ? "(version unknown)" : ev.version);
  if (p) meta += fmt::format(" State dimension n = {}, simulation length N = {}, horizon H = {}.", p->n(), p->N, p->H);
  if (ev.grid && ev.sweep)
    meta += fmt::format(" Grid X_δ with δ = {}: {} points, swept with {} controllers.",
                        to_decimal_string(ev.grid->step, 8), ev.sweep->n_grid, ev.sweep->controllers.size());
  if (ev.metrics)
    meta += ev.metrics->planar
                ? fmt::format(" B(δ) of (M22) is the regular {}-gon inscribed in the circle of radius δ.", ev.metrics->ball_sides)
                : std::string(" B(δ) of (M22) is the hull of the cross-polytope {±δ e_i} and a cube inscribed in the ball of "
                              "radius δ; the areas are n-D volumes.");
  w.paragraph(meta);
  int pass = 0, fail = 0, finding = 0;
  for (const CheckLine& c : ev.checks) (c.holds ? pass : c.finding_only ? finding : fail) += 1;
  w.paragraph(fmt::format("Checks: {} PASS, {} FAIL, {} FINDING (a finding fails certify only with --strict).", pass,
                          fail, finding));
}

void write_checks(Writer& w, const Evaluation& ev) {
  w.heading(2, "Checks");
  if (ev.checks.empty()) {
    w.paragraph("No checks were run.");
    return;
  }
  Table t{{"Result", "Check", "Detail"}, {}};
  for (const CheckLine& c : ev.checks) t.rows.push_back({check_marker(c), c.name, c.detail});
  w.table(t);
}

void write_controllable_sets(Writer& w, const eval::Metrics& m, const eval::SweepResult* sweep) {
  w.heading(2, "Controllable sets (M22, M24)");
  const std::string measure = m.planar ? "area" : "volume";
  w.paragraph(fmt::format(
      "{0} of X: {1}. {0} of K_H: RMPC {2}, RMPC-L1 {3}. Percentages are of the {4} of RMPC-L1's K_H{5}; "
      "feasible points counted with the plant input (u(k) ∈ U) and with the outer signal (v(k) ∈ V).",
      m.planar ? "Area" : "Volume", num(m.area_X), opt(m.area_K_H_rmpc, 6), opt(m.area_K_H_rmpc_l1, 6), measure,
      m.K_H_bounds_rmpc_l1 ? " (the midpoint of its proven enclosure below)" : ""));
  for (const auto& [name, b] : {std::pair{"RMPC", &m.K_H_bounds_rmpc}, std::pair{"RMPC-L1", &m.K_H_bounds_rmpc_l1}})
    if (*b)
      w.paragraph(fmt::format("{} K_H = K̄_H ⊕ Z is kept as a sum (n ≥ 3): its {} is proven to lie in {}.", name, measure,
                              (*b)->text()));
  Table t{{"Controller", "feasible (u ∈ U)", "feasible (v ∈ V)", measure + " K_N,δ", "% of K_H(RMPC-L1)",
           measure + " K_H", "K_H % of K_H(RMPC-L1)"},
          {}};
  for (const eval::ControllerMetrics& c : m.controllers) {
    t.rows.push_back({control::name(c.kind), num_cell(std::to_string(c.n_feasible)),
                      num_cell(std::to_string(c.n_feasible_outer)), num_cell(num(c.area)),
                      num_cell(c.area_pct_of_rmpc_l1 ? pct(*c.area_pct_of_rmpc_l1) : "—"), num_cell(c.area_K_H ? num(*c.area_K_H) : "—"),
                      num_cell(c.area_K_H_pct_of_rmpc_l1 ? pct(*c.area_K_H_pct_of_rmpc_l1) : "—")});
  }
  w.table(t);
  if (sweep) w.paragraph(fmt::format("Grid points: {}.", sweep->n_grid));
}

void write_sublevel(Writer& w, const eval::Metrics& m) {
  w.heading(2, "Cost sublevel sets (M23)");
  if (m.sublevel.empty()) {
    w.paragraph("No sublevels ζ were given.");
    return;
  }
  w.paragraph("Each cell: the area of V_δ(ζ) = conv{feasible x0 : V_N(x0) <= ζ} (one row per ζ, one column per "
              "controller), its percentage of RMPC-L1's area at the same ζ, and whether it is a subset (⊆) or a "
              "superset (⊇) of RMPC-L1's V_δ(ζ).");
  Table t{{"ζ"}, {}};
  for (const eval::ControllerMetrics& c : m.controllers) t.header.push_back(control::name(c.kind));
  for (const auto& [zeta, row] : m.sublevel) {
    std::vector<Cell> cells{Cell(zeta)};
    for (const eval::SublevelMetrics& s : row)
      cells.push_back(Cell(fmt::format("{}\n{} · ⊆ {} · ⊇ {}", num(s.area), s.pct ? pct(*s.pct) : "—",
                                       yes_no(s.subset_of_rmpc_l1), yes_no(s.superset_of_rmpc_l1)),
                           "num"));
    t.rows.push_back(std::move(cells));
  }
  w.table(t);
}

void write_validation(Writer& w, const Evaluation& ev, const eval::Metrics& m) {
  w.heading(2, "Validation (docs/method.md §5)");
  w.paragraph("Every feasible RMPC (resp. RMPC-L1) grid point must lie in its K_H. Grid points in K_H whose run was "
              "infeasible are listed for information. Points are given as grid index (x1, x2).");
  if (m.validation.empty()) {
    w.paragraph("No robust controller was swept.");
    return;
  }
  Table t{{"Controller", "grid points in K_H", "feasible, outside K_H", "verdict", "in K_H, infeasible",
           "… on the boundary of K_H"},
          {}};
  for (const eval::Validation& v : m.validation) {
    const bool ok = v.feasible_outside_K_H.empty();
    t.rows.push_back({control::name(v.kind), num_cell(std::to_string(v.n_in_K_H)),
                      num_cell(std::to_string(v.feasible_outside_K_H.size())), ok ? Cell("PASS", "pass") : Cell("FAIL", "fail"),
                      num_cell(std::to_string(v.in_K_H_infeasible.size())),
                      num_cell(std::to_string(v.in_K_H_infeasible_on_boundary))});
  }
  w.table(t);
  w.paragraph("The QPs see every set row moved inwards by a tiny distance (ControllerOptions::constraint_backoff), so "
              "that what the solver accepts lies inside the exact sets; grid points on the boundary of K_H can therefore "
              "be refused.");
  Table lists{{"Controller", "list", "grid points"}, {}};
  for (const eval::Validation& v : m.validation) {
    lists.rows.push_back({control::name(v.kind), "feasible, outside K_H", point_list(ev, v.feasible_outside_K_H)});
    lists.rows.push_back({control::name(v.kind), "in K_H, infeasible", point_list(ev, v.in_K_H_infeasible)});
  }
  w.table(lists);
}

void write_accuracy(Writer& w, const eval::Metrics& m) {
  w.heading(2, "Accuracy");
  w.paragraph("Over the feasible grid points of each controller: the final error ‖x(N)‖ (Euclidean) and the largest "
              "cost V_N; for the tube controllers, the points where a trajectory certificate failed.");
  Table t{{"Controller", "feasible points", "final error min", "final error max", "max cost V_N", "certificate failures"},
          {}};
  for (const eval::ControllerMetrics& c : m.controllers)
    t.rows.push_back({control::name(c.kind), num_cell(std::to_string(c.n_feasible)), num_cell(opt(c.final_error_min, 3)),
                      num_cell(opt(c.final_error_max, 3)), num_cell(opt(c.cost_max, 5)),
                      control::is_tube(c.kind)
                          ? Cell(std::to_string(c.certificate_failures), c.certificate_failures ? "fail" : "num")
                          : Cell("—", "dim")});
  w.table(t);
  Table r{{"Controller", "feasible points", "of them with v(k) ∉ U at some step"}, {}};
  for (const eval::ControllerMetrics& c : m.controllers)
    if (control::has_l1_layer(c.kind))
      r.rows.push_back({control::name(c.kind), num_cell(std::to_string(c.n_feasible)),
                        num_cell(std::to_string(c.reference_outside_U))});
  if (!r.rows.empty()) {
    w.heading(3, "ℓ1 controllers: reference outside U");
    w.paragraph("The feasible points at which the reference v(k) the outer controller sent to the ℓ1 layer left U "
                "(only an unconstrained outer controller can do that).");
    w.table(r);
  }
}

void write_sweep_and_timings(Writer& w, const Evaluation& ev) {
  w.heading(2, "Sweep and timings");
  if (ev.sweep)
    w.paragraph(fmt::format("QPs solved or attempted in the sweep: {}. Sweep wall time {} s on {} thread(s).",
                            ev.sweep->qp_count, num(ev.sweep->seconds, 4), ev.sweep->threads_used));
  if (ev.timings.empty()) return;
  Table t{{"Stage", "wall time [s]"}, {}};
  double total = 0;
  for (const auto& [stage, seconds] : ev.timings) {
    t.rows.push_back({stage, num_cell(fmt::format("{:.3f}", seconds))});
    total += seconds;
  }
  t.rows.push_back({Cell("total"), num_cell(fmt::format("{:.3f}", total))});
  w.table(t);
}

void write_page(Writer& w, const Evaluation& ev, const std::vector<Figure>& figures) {
  write_header(w, ev);
  write_checks(w, ev);
  if (ev.metrics) {
    write_controllable_sets(w, *ev.metrics, ev.sweep);
    write_sublevel(w, *ev.metrics);
    write_validation(w, ev, *ev.metrics);
    write_accuracy(w, *ev.metrics);
  } else {
    w.paragraph("No metrics: the sweep was not run.");
  }
  write_sweep_and_timings(w, ev);
  if (!figures.empty()) {
    w.heading(2, "Figures");
    for (const Figure& f : figures) {
      w.heading(3, f.title);
      w.figure(f);
    }
  }
}

}  // namespace

std::string report_markdown(const Evaluation& evaluation, const std::vector<Figure>& figures) {
  MarkdownWriter w;
  write_page(w, evaluation, figures);
  return w.finish();
}

std::string report_html(const Evaluation& evaluation, const std::vector<Figure>& figures) {
  HtmlWriter w("tubecert reproduce: " + (evaluation.design ? evaluation.design->problem.name : std::string()));
  write_page(w, evaluation, figures);
  return w.finish();
}

}  // namespace tubecert::io
