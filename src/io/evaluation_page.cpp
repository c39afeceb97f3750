// The report page of `tubecert reproduce` (include/tubecert/io/evaluation_report.h): one
// description of the page's content (write_page) rendered by two writers, Markdown and HTML,
// so that both always carry the same sections in the same order (docs/evaluation.md, "The
// report page"):
//   the verdict, the contents, the problem at a glance, the bounds, the disturbance sets, the
//   tube sets, the controller comparison, the sublevel sets, the validation, the runs from
//   trajectory_x0, the figures (one caption each), the sweep and timings, and last every check
//   (in the HTML page collapsed, with a status filter).
// Every table is followed by what its columns and symbols mean.
//
// The HTML page is one file: its style is inline, its figures are inline SVG, and it has no
// script (the status filter is radio buttons and CSS); it opens with no network and prints
// with every section expanded.
//
// Escaping. Every string that comes from the problem or the data is plain text here; the
// writers escape it (io/text_escape.h: html_escape, and markdown_escape, which also keeps
// Markdown's own syntax (links, images, emphasis, '|' of a table cell) from forming).
// Figures are SVG markup made by evaluation_figures (already escaped) and are inlined as is.
#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "io/svg_plot.h"
#include "io/text_escape.h"
#include "tubecert/adaptive/bounds.h"
#include "tubecert/io/evaluation_report.h"

namespace tubecert::io {
namespace {

using control::ControllerKind;

/// Exception lists of the validation show at most this many grid points, then the count.
constexpr std::size_t kMaxListedPoints = 20;

struct Cell {
  std::string text;
  std::string css;  ///< HTML class ("num", "pass", "fail", "finding", "dim", …); "" none
  Cell(std::string t = "", std::string c = "") : text(std::move(t)), css(std::move(c)) {}
  Cell(const char* t) : text(t) {}
};

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<Cell>> rows;
  std::vector<std::string> row_ids;  ///< HTML ids of the rows (optional, one per row)
  std::vector<std::string> row_css;  ///< HTML classes of the rows (optional)
  std::string css;                   ///< HTML class of the table
};

/// A section of the page: its HTML id and its heading (ASCII, so that a Markdown viewer's
/// heading anchor is predictable).
struct Section {
  std::string id, title;
};

struct TocEntry {
  std::string id, text;
  int level = 1;
};

struct Verdict {
  std::string word;  ///< PASS, FINDING or FAIL
  int pass = 0, fail = 0, finding = 0;
  std::vector<std::pair<std::size_t, const CheckLine*>> failing;  ///< (index in the checks, line)
};

/// The anchor of a Markdown heading as GitHub and most viewers form it: lower case, spaces to
/// '-', everything but letters, digits, '-' and '_' dropped.
std::string markdown_slug(const std::string& title) {
  std::string s;
  for (unsigned char c : title) {
    if (std::isalnum(c) || c == '-' || c == '_') s += static_cast<char>(std::tolower(c));
    else if (c == ' ') s += '-';
  }
  return s;
}

class Writer {
 public:
  virtual ~Writer() = default;
  void set_sections(const std::vector<Section>& sections) {
    for (const Section& s : sections) titles_[s.id] = s.title;
  }
  virtual void heading(int level, const std::string& text, const std::string& id = "") = 0;
  void section(const std::string& id) { heading(2, titles_.at(id), id); }
  virtual void paragraph(const std::string& text) = 0;
  /// What the columns and symbols of the table above mean.
  virtual void definitions(const std::vector<std::pair<std::string, std::string>>& defs) = 0;
  virtual void table(const Table& t) = 0;
  virtual void begin_columns() {}  ///< HTML: the tables that follow side by side
  virtual void end_columns() {}
  virtual void figure(const Figure& f, int number) = 0;
  virtual void verdict(const Verdict& v) = 0;
  virtual void contents(const std::vector<TocEntry>& entries) = 0;
  virtual void checks(const std::vector<CheckLine>& lines) = 0;
  virtual std::string finish() = 0;

 protected:
  std::map<std::string, std::string> titles_;
};

std::string figure_id(const Figure& f) {
  const std::string stem = f.file_name.substr(0, f.file_name.rfind('.'));
  return "fig-" + stem;
}

Cell check_marker(const CheckLine& c) {
  if (c.holds) return Cell("PASS", "pass");
  return c.finding_only ? Cell("FINDING", "finding") : Cell("FAIL", "fail");
}

std::string status_of(const CheckLine& c) { return c.holds ? "pass" : c.finding_only ? "finding" : "fail"; }

const char* kVerdictMeaning =
    "PASS: every check holds. FINDING: every check holds except findings, estimates that disagree with the design "
    "(they fail `certify` only with --strict). FAIL: a certificate or check failed, or a premise of the theory fails.";

// ---- Markdown ------------------------------------------------------------------------------

class MarkdownWriter : public Writer {
 public:
  void heading(int level, const std::string& text, const std::string&) override {
    out_ += std::string(static_cast<std::size_t>(level), '#') + " " + markdown_escape(text) + "\n\n";
  }
  void paragraph(const std::string& text) override { out_ += markdown_escape(text) + "\n\n"; }
  void definitions(const std::vector<std::pair<std::string, std::string>>& defs) override {
    for (const auto& [term, meaning] : defs)
      out_ += "- **" + markdown_escape(term, true) + "**: " + markdown_escape(meaning, true) + "\n";
    out_ += "\n";
  }
  void table(const Table& t) override {
    out_ += "|";
    for (const std::string& h : t.header) out_ += " " + markdown_escape(h, true) + " |";
    out_ += "\n|";
    // Numbers right-aligned: a column whose every cell is a number (or a dash).
    for (std::size_t i = 0; i < t.header.size(); ++i) {
      bool numeric = i > 0 && !t.rows.empty();
      for (const auto& row : t.rows)
        numeric = numeric && i < row.size() && (row[i].css == "num" || row[i].css == "dim" || row[i].text == "—");
      out_ += numeric ? " ---: |" : " --- |";
    }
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
  void figure(const Figure& f, int number) override {
    out_ += fmt::format("### Figure {}: {}\n\n![{}]({})\n\n*Figure {}.* {} ({})\n\n", number, markdown_escape(f.title),
                        markdown_escape(f.title), f.file_name, number, markdown_escape(f.caption), f.file_name);
  }
  void verdict(const Verdict& v) override {
    out_ += fmt::format("**Verdict: {}.** {} checks: {} PASS, {} FAIL, {} FINDING.\n\n", v.word, v.pass + v.fail + v.finding,
                        v.pass, v.fail, v.finding);
    for (const auto& [i, c] : v.failing)
      out_ += fmt::format("- **{}** [{}](#{}): {}\n", check_marker(*c).text, markdown_escape(c->name, true),
                          markdown_slug(titles_.at("checks")), markdown_escape(c->detail, true));
    if (!v.failing.empty()) out_ += "\n";
    out_ += markdown_escape(kVerdictMeaning) + "\n\n";
  }
  void contents(const std::vector<TocEntry>& entries) override {
    out_ += "**Contents:** ";
    bool first = true;
    for (const TocEntry& e : entries) {
      if (e.level != 1) continue;
      out_ += (first ? "" : " · ") + fmt::format("[{}](#{})", markdown_escape(e.text, true), markdown_slug(titles_.at(e.id)));
      first = false;
    }
    out_ += "\n\n";
  }
  void checks(const std::vector<CheckLine>& lines) override {
    Table t{{"#", "Result", "Check", "Detail"}, {}, {}, {}, ""};
    for (std::size_t i = 0; i < lines.size(); ++i)
      t.rows.push_back({Cell(std::to_string(i + 1), "num"), check_marker(lines[i]), lines[i].name, lines[i].detail});
    table(t);
  }
  std::string finish() override { return out_; }

 private:
  std::string out_;
};

// ---- HTML ----------------------------------------------------------------------------------

const char* kStyle = R"(body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; margin: 16px auto; max-width: 1240px;
       color: #222; line-height: 1.4; padding: 0 16px; }
h1 { font-size: 1.5em; margin: 0 0 4px; }
h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #bbb; }
h3 { font-size: 1.05em; margin: 1.2em 0 0.3em; }
p.meta { margin: 0 0 10px; color: #444; font-size: 0.92em; }
.top { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
.verdict { flex: 1 1 560px; border: 3px solid; border-radius: 6px; padding: 8px 14px; }
.verdict.pass { border-color: #1b7a1b; background: #eef8ee; }
.verdict.finding { border-color: #e08a00; background: #fff6e5; }
.verdict.fail { border-color: #c62828; background: #fdecea; }
.verdict .word { font-size: 1.8em; font-weight: bold; }
.verdict.pass .word { color: #1b7a1b; } .verdict.finding .word { color: #a35f00; } .verdict.fail .word { color: #c62828; }
.verdict ul { margin: 4px 0; padding-left: 20px; } .verdict p { margin: 4px 0; }
.verdict .meaning { font-size: 0.85em; color: #444; }
nav.toc { flex: 1 1 380px; font-size: 0.86em; border: 1px solid #ccc; border-radius: 6px; padding: 6px 12px; }
nav.toc ol { margin: 4px 0; padding-left: 22px; }
nav.toc .sub { font-size: 0.92em; line-height: 1.3; margin: 2px 0 2px; }
.cols { display: flex; flex-wrap: wrap; gap: 0 24px; align-items: flex-start; }
.cols > div { flex: 1 1 520px; min-width: 0; }
.cols table { width: 100%; }
td.sym { white-space: nowrap; }
td.what { font-size: 0.92em; color: #444; }
.cols td.wrap { min-width: 13em; }
table { border-collapse: collapse; margin: 8px 0 6px; font-size: 0.88em; }
th, td { border: 1px solid #c8c8c8; padding: 2px 7px; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.pass { color: #1b7a1b; font-weight: bold; }
td.fail { color: #fff; background: #c62828; font-weight: bold; }
td.finding { color: #000; background: #ffcc80; font-weight: bold; }
td.dim { color: #888; }
td.wrap { overflow-wrap: anywhere; }
dl.defs { font-size: 0.85em; color: #333; margin: 2px 0 14px; display: grid; grid-template-columns: max-content 1fr; gap: 1px 12px; }
dl.defs dt { font-weight: bold; } dl.defs dd { margin: 0; }
figure { margin: 16px 0 30px; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; display: block; }
figcaption { font-size: 0.9em; color: #333; max-width: 1100px; margin-top: 4px; }
figcaption .file { color: #777; }
.scroll { overflow-x: auto; max-width: 100%; }
details.checks > summary { cursor: pointer; font-weight: bold; padding: 4px 0; }
.filter { margin: 6px 0; font-size: 0.9em; }
.filter label { margin-right: 14px; }
#filter-fail:checked ~ .scroll tr.row-pass, #filter-fail:checked ~ .scroll tr.row-finding,
#filter-finding:checked ~ .scroll tr.row-pass, #filter-finding:checked ~ .scroll tr.row-fail,
#filter-pass:checked ~ .scroll tr.row-fail, #filter-pass:checked ~ .scroll tr.row-finding { display: none; }
tr:target td { outline: 2px solid #1f5fbf; }
@media print {
  body { max-width: none; margin: 0; padding: 0; font-size: 9.5pt; }
  nav.toc, .filter, details.checks > summary { display: none; }
  details.checks::details-content { content-visibility: visible; display: block; }
  .top { display: block; }
  .scroll { overflow: visible; }
  h2 { break-after: avoid; }
  figure, tr, .verdict { break-inside: avoid; }
  figure svg { border: none; }
  a { color: inherit; text-decoration: none; }
}
)";

class HtmlWriter : public Writer {
 public:
  explicit HtmlWriter(const std::string& title) {
    out_ = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
           "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
           html_escape(title) + "</title>\n<style>\n" + kStyle + "</style>\n</head>\n<body>\n";
  }
  void heading(int level, const std::string& text, const std::string& id) override {
    out_ += fmt::format("<h{0}{2}>{1}</h{0}>\n", level, html_escape(text), id.empty() ? "" : " id=\"" + id + "\"");
  }
  void paragraph(const std::string& text) override { out_ += "<p>" + html_escape(text) + "</p>\n"; }
  void meta(const std::string& text) { out_ += "<p class=\"meta\">" + html_escape(text) + "</p>\n"; }
  void definitions(const std::vector<std::pair<std::string, std::string>>& defs) override {
    out_ += "<dl class=\"defs\">\n";
    for (const auto& [term, meaning] : defs) out_ += "<dt>" + html_escape(term) + "</dt><dd>" + html_escape(meaning) + "</dd>\n";
    out_ += "</dl>\n";
  }
  void table(const Table& t) override {
    out_ += "<div class=\"scroll\"><table" + (t.css.empty() ? std::string() : " class=\"" + t.css + "\"") + ">\n<thead><tr>";
    for (const std::string& h : t.header) out_ += "<th>" + html_escape(h) + "</th>";
    out_ += "</tr></thead>\n<tbody>\n";
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      out_ += "<tr";
      if (r < t.row_ids.size() && !t.row_ids[r].empty()) out_ += " id=\"" + t.row_ids[r] + "\"";
      if (r < t.row_css.size() && !t.row_css[r].empty()) out_ += " class=\"" + t.row_css[r] + "\"";
      out_ += ">";
      for (const Cell& c : t.rows[r]) {
        // Lines of a cell ('\n') as <br>.
        std::string text = html_escape(c.text);
        for (std::size_t i = text.find('\n'); i != std::string::npos; i = text.find('\n', i)) text.replace(i, 1, "<br>");
        out_ += (c.css.empty() ? "<td>" : "<td class=\"" + c.css + "\">") + text + "</td>";
      }
      out_ += "</tr>\n";
    }
    out_ += "</tbody>\n</table></div>\n";
  }
  void begin_columns() override { out_ += "<div class=\"cols\">\n<div>\n"; }
  void next_column() { out_ += "</div>\n<div>\n"; }
  void end_columns() override { out_ += "</div>\n</div>\n"; }
  void figure(const Figure& f, int number) override {
    out_ += "<figure id=\"" + html_escape(figure_id(f)) + "\">\n" + f.svg + "<figcaption><b>Figure " + std::to_string(number) +
            ". " + html_escape(f.title) + ".</b> " + html_escape(f.caption) + " <span class=\"file\">(" +
            html_escape(f.file_name) + ")</span></figcaption>\n</figure>\n";
  }
  void verdict(const Verdict& v) override {
    std::string css = v.word == "PASS" ? "pass" : v.word == "FINDING" ? "finding" : "fail";
    out_ += "<div class=\"top\">\n<section id=\"verdict\" class=\"verdict " + css + "\">\n";
    out_ += fmt::format("<div class=\"word\">{}</div>\n<p><b>{} checks: {} PASS, {} FAIL, {} FINDING.</b></p>\n", v.word,
                        v.pass + v.fail + v.finding, v.pass, v.fail, v.finding);
    if (!v.failing.empty()) {
      out_ += "<ul>\n";
      for (const auto& [i, c] : v.failing)
        out_ += fmt::format("<li><b>{}</b> <a href=\"#check-{}\">{}</a>: {}</li>\n", check_marker(*c).text, i + 1,
                            html_escape(c->name), html_escape(c->detail));
      out_ += "</ul>\n";
    }
    out_ += "<p class=\"meaning\">" + html_escape(kVerdictMeaning) + "</p>\n</section>\n";
  }
  void contents(const std::vector<TocEntry>& entries) override {
    // The sections as a list; the figures (level 2) as one line of links under "Figures".
    out_ += "<nav class=\"toc\" id=\"contents\" aria-label=\"Contents\"><b>Contents</b>\n<ol>\n";
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const TocEntry& e = entries[i];
      if (e.level != 1) continue;
      out_ += fmt::format("<li><a href=\"#{}\">{}</a>", e.id, html_escape(e.text));
      std::string sub;
      for (std::size_t j = i + 1; j < entries.size() && entries[j].level == 2; ++j)
        sub += fmt::format("{}<a href=\"#{}\">{}</a>", sub.empty() ? "" : " · ", entries[j].id, html_escape(entries[j].text));
      if (!sub.empty()) out_ += "<div class=\"sub\">" + sub + "</div>";
      out_ += "</li>\n";
    }
    out_ += "</ol>\n</nav>\n</div>\n";
  }
  void checks(const std::vector<CheckLine>& lines) override {
    int pass = 0, fail = 0, finding = 0;
    for (const CheckLine& c : lines) (c.holds ? pass : c.finding_only ? finding : fail) += 1;
    out_ += fmt::format("<details class=\"checks\" id=\"checks-table\">\n<summary>Show all {} checks ({} PASS, {} FAIL, {} "
                        "FINDING)</summary>\n<div class=\"filter\">Show:\n",
                        lines.size(), pass, fail, finding);
    const std::pair<const char*, int> filters[4] = {{"all", static_cast<int>(lines.size())}, {"fail", fail},
                                                    {"finding", finding}, {"pass", pass}};
    for (const auto& [name, count] : filters)
      out_ += fmt::format("<input type=\"radio\" name=\"check-filter\" id=\"filter-{0}\"{1}><label for=\"filter-{0}\">{2} "
                          "({3})</label>\n",
                          name, std::string(name) == "all" ? " checked" : "",
                          std::string(name) == "all" ? std::string("all") : check_label(name), count);
    Table t{{"#", "Result", "Check", "Detail"}, {}, {}, {}, "checks"};
    for (std::size_t i = 0; i < lines.size(); ++i) {
      t.rows.push_back({Cell(std::to_string(i + 1), "num"), check_marker(lines[i]), lines[i].name, Cell(lines[i].detail, "wrap")});
      t.row_ids.push_back(fmt::format("check-{}", i + 1));
      t.row_css.push_back("row-" + status_of(lines[i]));
    }
    table(t);
    out_ += "</div>\n</details>\n";
  }
  std::string finish() override { return out_ + "</body>\n</html>\n"; }

 private:
  static std::string check_label(const std::string& s) {
    std::string u = s;
    for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return u;
  }
  std::string out_;
};

// ---- numbers -------------------------------------------------------------------------------

std::string num(double v, int digits = 6) { return fmt::format("{:.{}g}", v == 0 ? 0.0 : v, digits); }
std::string pct(double v) { return fmt::format("{:.2f} %", v); }
std::string opt(const std::optional<double>& v, int digits = 4) { return v ? num(*v, digits) : std::string("—"); }
Cell num_cell(std::string s) { return Cell(std::move(s), "num"); }
std::string q(const Rational& r) { return to_decimal_string(r, 6); }

std::string qvec(const QVector& v) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + q(v(i));
  return s + ")";
}

std::string qmat(const QMatrix& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += i ? "; " : "";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? " " : "") + q(m(i, j));
  }
  return s + "]";
}


std::string dmat(const Eigen::MatrixXd& m, int digits = 4) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += i ? "; " : "";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? " " : "") + num(m(i, j), digits);
  }
  return s + "]";
}

std::string interval(const Interval& i) { return fmt::format("[{}, {}]", q(i.lo), q(i.hi)); }

std::string box_text(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int digits = 4) {
  std::string s;
  for (Eigen::Index i = 0; i < lo.size(); ++i) s += fmt::format("{}[{}, {}]", i ? " × " : "", num(lo(i), digits), num(hi(i), digits));
  return s;
}

std::string polytope_box_text(const Polytope& P) {
  if (P.is_empty()) return "empty";
  const auto [lo, hi] = P.bounding_box();
  return box_text(to_double(lo), to_double(hi));
}

std::string set_text(const HalfspaceSet& s) {
  if (s.box_lo && s.box_hi) {
    std::string t;
    for (Eigen::Index i = 0; i < s.box_lo->size(); ++i) t += fmt::format("{}[{}, {}]", i ? " × " : "", q((*s.box_lo)(i)), q((*s.box_hi)(i)));
    return t;
  }
  return fmt::format("{{x : A x ≤ b}}, {} rows", s.A.rows());
}

std::string coords_header(Eigen::Index n) { return n == 2 ? "(x1, x2)" : n == 3 ? "(x1, x2, x3)" : fmt::format("(x1, …, x{})", n); }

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

// ---- the sections --------------------------------------------------------------------------

Verdict make_verdict(const Evaluation& ev) {
  Verdict v;
  for (std::size_t i = 0; i < ev.checks.size(); ++i) {
    const CheckLine& c = ev.checks[i];
    (c.holds ? v.pass : c.finding_only ? v.finding : v.fail) += 1;
    if (!c.holds) v.failing.emplace_back(i, &c);
  }
  // Failures first, then findings, each in run order.
  std::stable_sort(v.failing.begin(), v.failing.end(),
                   [](const auto& a, const auto& b) { return !a.second->finding_only && b.second->finding_only; });
  v.word = v.fail ? "FAIL" : v.finding ? "FINDING" : "PASS";
  return v;
}

std::string meta_text(const Evaluation& ev) {
  const Problem* p = ev.design ? &ev.design->problem : nullptr;
  std::string meta = fmt::format("Problem file: {}. tubecert {}.", ev.problem_file.empty() ? "—" : ev.problem_file,
                                 ev.version.empty() ? "(version unknown)" : ev.version);
  if (p) meta += fmt::format(" n = {} states; simulation length N = {} steps; MPC horizon H = {}.", p->n(), p->N, p->H);
  if (ev.grid && ev.sweep)
    meta += fmt::format(" Grid X_δ with δ = {}: {} points, swept with {} controllers.", to_decimal_string(ev.grid->step, 8),
                        ev.sweep->n_grid, ev.sweep->controllers.size());
  return meta;
}

std::string filter_text(const FilterSpec& f) {
  if (f.kind == FilterSpec::Kind::FirstOrder) return fmt::format("first order, ω = {} (M7)", q(f.omega));
  return fmt::format("state space of order {}, {}", f.order(), f.strictly_proper() ? "strictly proper" : "biproper");
}

void write_problem(Writer& w, const Evaluation& ev) {
  w.section("problem");
  const design::Design& d = *ev.design;
  const Problem& p = d.problem;
  Table given{{"symbol", "given", "what it is"}, {}, {}, {}, ""};
  auto row = [](Table& t, std::string a, std::string b, std::string c) {
    t.rows.push_back({Cell(std::move(a), "sym"), Cell(std::move(b), "wrap"), Cell(std::move(c), "what")});
  };
  row(given, "A, b", qmat(p.A) + ", b = " + qvec(p.b), "plant x(k+1) = A x + b (u + θᵀx + ξ) (M1)");
  row(given, "c, k_m", qvec(p.c) + ", k_m = " + qvec(p.k_m), "output y = cᵀx (for k_g); static feedback u = −k_mᵀx + … (M3)");
  row(given, "X", set_text(p.X), "state constraints");
  row(given, "U, V", interval(p.U) + ", V = " + interval(p.V), "bounds on the plant input u and on the outer signal v");
  std::string theta;
  for (Eigen::Index i = 0; i < p.theta_lo.size(); ++i) theta += fmt::format("{}[{}, {}]", i ? " × " : "", q(p.theta_lo(i)), q(p.theta_hi(i)));
  row(given, "Θ, Ξ", theta + ", Ξ = " + interval(p.Xi), "boxes of the unknown θ and ξ (M2)");
  row(given, "θ, ξ (true)", qvec(p.theta_true) + ", ξ = " + q(p.xi_true), "the plant's values in every simulation");
  row(given, "C(z), ρ̂0", filter_text(p.filter) + ", ρ̂0 = " + qvec(p.rho_hat0), "the ℓ1 filter and the estimator's start [θ̂0; ξ̂0]");
  row(given, "Q, R", qmat(p.Q) + ", R = " + q(p.R), "LQR weights: the MPC costs and the cost V_N of a run");
  row(given, "N, H", fmt::format("N = {}, H = {}", p.N, p.H),
      "N: simulation length (steps of every run); H: prediction horizon of the MPCs and of K_H (M24)");
  row(given, "ε, δ", fmt::format("ε = {}, δ = {}", q(p.mrpi_epsilon), ev.grid ? q(ev.grid->step) : q(p.grid_step)),
      "precision of the mRPI approximation Z (M20); grid step of X_δ");
  std::string zetas;
  for (const Rational& z : p.sublevels) zetas += (zetas.empty() ? "" : ", ") + q(z);
  row(given, "ζ", zetas.empty() ? "—" : zetas, "cost levels of the sublevel sets (M23)");
  row(given, "trajectory_x0", p.trajectory_x0 ? qvec(*p.trajectory_x0) : "— (not given)", "start of the trajectory comparison");
  Table computed{{"symbol", "computed", "from"}, {}, {}, {}, ""};
  row(computed, "A_m", qmat(p.A_m()), "A − b k_mᵀ (M3), Schur stable");
  row(computed, "k_g, b_ℓ1", q(d.k_g) + ", b_ℓ1 = " + qvec(d.b_l1), "k_g = 1 / (cᵀ(I − A_m)⁻¹ b), b_ℓ1 = k_g b (M4)");
  if (d.has_tube_models) {
    row(computed, "K (RMPC)", dmat(d.rmpc.K_double, 6), fmt::format("LQR gain of (A_m, b), u = K x; ρ(A_m + bK) = {}", num(d.rmpc.closed_loop_radius, 4)));
    row(computed, "K (RMPC-L1)", dmat(d.rmpc_l1.K_double, 6),
        fmt::format("LQR gain of (A_m, b_ℓ1); ρ(A_m + b_ℓ1 K) = {}", num(d.rmpc_l1.closed_loop_radius, 4)));
    row(computed, "W", polytope_box_text(d.rmpc.W), d.rmpc.W_source);
    row(computed, "W_ℓ1", polytope_box_text(d.rmpc_l1.W), d.rmpc_l1.W_source);
    row(computed, "E_u", d.rmpc_l1.E_u ? polytope_box_text(*d.rmpc_l1.E_u) : "— (not used)",
        d.rmpc_l1.E_u ? d.rmpc_l1.E_u_source : d.rmpc_l1.plant_input_note);
  }
  w.begin_columns();
  w.table(given);
  if (auto* h = dynamic_cast<HtmlWriter*>(&w)) h->next_column();
  w.table(computed);
  w.end_columns();
  w.definitions({{"outer signal v", "what the outer controller (LQR, MPC, RMPC) sends: without an ℓ1 layer u = −k_mᵀx + v, "
                                    "with one v is the ℓ1 layer's reference r (docs/method.md §4)"},
                 {"W, W_ℓ1, E_u", "the one-step model errors of the two prediction models (M19) and the ℓ1 layer's input "
                                  "error u_a − k_g r; each with its source (given in the problem file, or computed)"}});
}

void write_bounds(Writer& w, const Evaluation& ev) {
  if (!ev.bounds) return;
  const TheoremBounds& B = *ev.bounds;
  w.section("bounds");
  w.paragraph("The bounds of the ℓ1 adaptive theory, each term separately (docs/bounds.md). ℓ1 norms are certified upper "
              "bounds (± their proven accuracy); every bound uses the upper bounds. A quantity that does not exist for "
              "this design says why.");
  auto maybe = [](const MaybeValue& v) { return v.value ? num(*v.value, 6) : "undefined: " + v.reason; };
  Table t{{"quantity", "value", "tag", "what it is"}, {}, {}, {}, ""};
  auto norm = [&](const char* label, const NormEntry& e, const char* tag, const char* what) {
    t.rows.push_back({label, num_cell(fmt::format("{} ± {:.0e}", num(e.value, 6), e.error)), tag, what});
  };
  auto val = [&](const char* label, std::string v, const char* tag, const char* what) {
    t.rows.push_back({label, num_cell(std::move(v)), tag, what});
  };
  norm("‖G‖ℓ1", B.G, "M10", "G = H (1 − C): the loop's sensitivity to the uncertainty");
  norm("‖C‖ℓ1", B.C, "M17", "the filter");
  norm("‖k_g H C‖ℓ1", B.kgHC, "M12", "reference to state");
  norm("‖H k_g (C − 1)‖ℓ1", B.H_kg_C_minus_1, "M18", "the reference term of the modelling error");
  norm("‖H H1‖ℓ1", B.H_H1, "M18", "");
  val("L_θ, L_ξ", num(B.L_theta, 6) + ", " + num(B.L_xi, 6), "M2", "Lipschitz constants of the uncertainty over X");
  t.rows.push_back({"λ_θ = ‖G‖ L_θ", Cell(num(B.lambda_theta, 6), B.lambda_condition_holds ? "num" : "fail"), "M10",
                    B.lambda_condition_holds ? "< 1: the premise holds" : "≥ 1: the premise fails"});
  val("λ_ξ", num(B.lambda_xi, 6), "M10", "");
  val("σ², τ, ρ_max", num(B.sigma2, 5) + ", " + num(B.tau, 5) + ", " + num(B.rho_max, 5), "M11", "estimator constants");
  val("‖r‖∞, ‖x_in‖", num(B.r_inf, 6) + ", " + num(B.x_in, 6), "M12", "reference bound (from V); free response from X");
  val("c1, c2", maybe(B.c1) + ", " + maybe(B.c2), "M12", "");
  t.rows.push_back({"4 n a c1²", Cell(maybe(B.assumption2_lhs), B.assumption2_holds ? "num" : "fail"), "M13",
                    B.assumption2_holds ? "Assumption A2 holds" : "Assumption A2 fails"});
  val("γ0*, γ0", maybe(B.gamma0_star) + ", " + maybe(B.gamma0), "M14", "‖x̃‖ ≤ γ0, evaluated at γ0 = γ0*");
  val("‖x̂‖ bound", maybe(B.xhat_bound), "M15", "the predictor's state");
  val("γ1, γ2", maybe(B.gamma1) + ", " + maybe(B.gamma2), "M17", "");
  const auto& M = B.modeling_error;
  val("(M18) terms", maybe(M.reference_term) + " + " + maybe(M.h_h1_term) + " + " + maybe(M.lambda_term) + " + " + maybe(M.xi_term),
      "M18", "‖k_g H (C−1)‖‖r‖ + ‖H H1‖γ0 + λ_θ(‖x̂‖ + γ0) + λ_ξ");
  val("(M18) total", maybe(M.total), "M18", "the bound on ‖x_id − x‖∞, the modelling error");
  w.table(t);
  w.definitions({{"tag", "the equation of docs/method.md the quantity implements"},
                 {"± e", "the proven accuracy of a certified ℓ1 norm: the true norm lies in [value − e, value]"}});
}

void write_disturbance(Writer& w, const Evaluation& ev) {
  if (!ev.disturbance || !ev.design || !ev.design->has_tube_models) return;
  const eval::DisturbanceReport& r = *ev.disturbance;
  const design::Design& d = *ev.design;
  w.section("disturbance");
  w.paragraph("The one-step model error of the ℓ1 loop, w(k) = x(k+1) − (A_m x(k) + b_ℓ1 r(k)) (M21b), and the ℓ1 "
              "layer's input error e_u(k) = u_a(k) − k_g r(k), as each estimator found them (docs/disturbance.md). The "
              "experiment sizes W_ℓ1 and E_u unless the problem file gives them; the random estimate and the adversarial "
              "search try to find errors outside (a finding when they do).");
  Table t{{"estimate", "runs", "max ‖w(k)‖∞", "box of w(k)", "e_u range", "compared with the experiment"}, {}, {}, {}, ""};
  t.rows.push_back({"W (M21a), exact", num_cell("—"), num_cell(to_decimal_string(r.W.inf, 6)),
                    Cell(box_text(to_double(r.W.lo), to_double(r.W.hi)), "wrap"), num_cell("—"), "the box of b(θᵀx + ξ) over Θ, X, Ξ"});
  const auto& e = r.experiment;
  t.rows.push_back({"(M21b) experiment", num_cell(std::to_string(e.runs)), num_cell(num(e.inf, 4)), Cell(box_text(e.lo, e.hi), "wrap"),
                    num_cell(fmt::format("[{}, {}]", num(e.e_u.lo, 4), num(e.e_u.hi, 4))), "—"});
  if (r.has_random) {
    const auto& x = r.random;
    t.rows.push_back({"random estimate", num_cell(std::to_string(x.runs)), num_cell(num(x.max_inf, 4)), Cell(box_text(x.lo, x.hi), "wrap"),
                      num_cell(fmt::format("[{}, {}]", num(x.e_u.lo, 4), num(x.e_u.hi, 4))),
                      fmt::format("{} runs outside its box, {} outside its E_u; ε = {:.2g} at β = {:.0e}", x.runs_outside_box,
                                  x.runs_outside_E_u, x.epsilon, x.beta)});
  }
  if (r.has_adversarial) {
    const auto& x = r.adversarial;
    t.rows.push_back({"adversarial search (" + x.method + ")", num_cell(std::to_string(x.local_searches)),
                      num_cell(num(x.max_inf, 4)), Cell(box_text(x.lo, x.hi), "wrap"),
                      num_cell(fmt::format("[{}, {}]", num(x.e_u.lo, 4), num(x.e_u.hi, 4))),
                      std::string(r.adversarial_outside_experiment() ? "finds w outside its box" : "w inside its box") + "; " +
                          (r.adversarial_outside_experiment_E_u() ? "e_u outside its E_u" : "e_u inside its E_u")});
  }
  w.table(t);
  w.definitions({{"runs", "simulated runs (the adversarial search: local searches)"},
                 {"max ‖w(k)‖∞", "the largest one-step error over every run and step; the experiment's is W_ℓ1's half-width"},
                 {"box of w(k)", "per component, the smallest and largest w_i(k) seen"},
                 {"e_u range", "the smallest and largest input error; E_u = [−m, m] with m the experiment's largest |e_u|"},
                 {"W_ℓ1 used, E_u used", fmt::format("{}; {}", polytope_box_text(d.rmpc_l1.W),
                                                     d.rmpc_l1.E_u ? polytope_box_text(*d.rmpc_l1.E_u) : std::string("none"))}});
}

void write_sets(Writer& w, const Evaluation& ev) {
  if (!ev.sets) return;
  w.section("sets");
  const bool planar = ev.design->problem.n() == 2;
  const std::string measure = planar ? "area" : "volume";
  Table t{{"", "RMPC (A_m, b, W)", "RMPC-L1 (A_m, b_ℓ1, W_ℓ1)"}, {}, {}, {}, ""};
  auto facets = [](const Polytope& P) {
    return P.is_empty() ? std::string("empty") : fmt::format("{} facets, {} vertices", P.num_facets(), P.num_vertices());
  };
  std::vector<std::string> names{"Z (M20)",      "s, α, δ ≤ ε", "X̄ = X ⊖ Z",  "V̄ = V ⊖ K Z",
                                 "Ū (plant input)", "X̄f",       "K̄_H",        "K_H (M24)",
                                 "certificates", "seconds"};
  std::vector<std::vector<Cell>> cols;
  for (const design::ModelId m : design::kModelIds) {
    const design::TubeSets& ts = (*ev.sets)[m];
    std::vector<Cell> c;
    if (!ts.fits()) {
      c.push_back(Cell("the tube does not fit: " + ts.failure, "fail"));
      for (std::size_t i = 1; i < names.size(); ++i) c.push_back(Cell("—", "dim"));
      cols.push_back(std::move(c));
      continue;
    }
    const SetBundle& s = ts.sets;
    c.push_back(s.explicit_sets ? facets(s.Z)
                                : Cell(fmt::format("zonotope, {} generators", s.Z_zonotope ? s.Z_zonotope->num_generators() : 0)));
    c.push_back(num_cell(fmt::format("{}, {}, {}", s.mrpi.s, to_decimal_string(s.mrpi.alpha, 3),
                                     to_decimal_string(s.mrpi.achieved_precision, 3))));
    c.push_back(facets(s.X_bar));
    c.push_back(polytope_box_text(s.U_bar));
    c.push_back(s.U_plant_bar ? polytope_box_text(*s.U_plant_bar) : std::string("— (u = v ∈ V̄ ⊆ U)"));
    c.push_back(facets(s.Xf_bar) + fmt::format(" (index {})", s.Xf_bar_iterations));
    c.push_back(s.K_bar.empty() ? std::string("—") : facets(s.K_bar.back()));
    const auto area = m == design::ModelId::Rmpc ? ev.metrics->area_K_H_rmpc : ev.metrics->area_K_H_rmpc_l1;
    const auto& bounds = m == design::ModelId::Rmpc ? ev.metrics->K_H_bounds_rmpc : ev.metrics->K_H_bounds_rmpc_l1;
    c.push_back(s.explicit_sets ? Cell(facets(s.K_H) + ", " + measure + " " + opt(area, 8))
                                : Cell(fmt::format("K̄_H ⊕ Z (kept as a sum), {} {}{}", measure, opt(area, 8),
                                                   bounds ? " in " + bounds->text() : std::string())));
    std::size_t held = 0;
    std::string failed;
    for (const Certificate& cert : s.certificates) {
      held += cert.holds ? 1 : 0;
      if (!cert.holds) failed += (failed.empty() ? "; fails: " : ", ") + cert.name;
    }
    c.push_back(Cell(fmt::format("{} of {} hold{}", held, s.certificates.size(), failed), failed.empty() ? "pass" : "fail"));
    c.push_back(num_cell(fmt::format("{:.3f}", ts.seconds)));
    cols.push_back(std::move(c));
  }
  for (std::size_t i = 0; i < names.size(); ++i) t.rows.push_back({names[i], cols[0][i], cols[1][i]});
  w.table(t);
  w.definitions({{"s, α, δ", "the mRPI approximation's number of terms, contraction α and achieved precision δ ≤ ε (M20)"},
                 {"X̄f, index", "the terminal set and its determinedness index (steps of the Gilbert–Tan recursion)"},
                 {"K̄_H, K_H", "the nominal controllable set after H steps and the robust one K̄_H ⊕ Z (M24)"},
                 {"certificates", "the exact set certificates of docs/method.md §6 (each is a line of the check table)"}});
}

void write_comparison(Writer& w, const Evaluation& ev, const eval::Metrics& m) {
  w.section("comparison");
  const std::string measure = m.planar ? "area" : "volume";
  w.paragraph(fmt::format(
      "{0} of X: {1}. {0} of K_H: RMPC {2}, RMPC-L1 {3}. A run starts at a grid point of X_δ and lasts N = {4} steps "
      "with the true θ, ξ.",
      m.planar ? "Area" : "Volume", num(m.area_X), opt(m.area_K_H_rmpc, 6), opt(m.area_K_H_rmpc_l1, 6), ev.design->problem.N));
  for (const auto& [name, b] : {std::pair{"RMPC", &m.K_H_bounds_rmpc}, std::pair{"RMPC-L1", &m.K_H_bounds_rmpc_l1}})
    if (*b)
      w.paragraph(fmt::format("{} K_H = K̄_H ⊕ Z is kept as a sum (n ≥ 3): its volume is proven to lie in {}; the "
                              "table uses the midpoint.",
                              name, (*b)->text()));
  Table t{{"Controller", "feasible", "feasible (outer)", measure + " K_N,δ", "% RL1", measure + " K_H", "K_H % RL1"}, {}, {}, {}, ""};
  for (const eval::ControllerMetrics& c : m.controllers)
    t.rows.push_back({control::name(c.kind), num_cell(std::to_string(c.n_feasible)), num_cell(std::to_string(c.n_feasible_outer)),
                      num_cell(num(c.area)), num_cell(c.area_pct_of_rmpc_l1 ? pct(*c.area_pct_of_rmpc_l1) : "—"),
                      num_cell(c.area_K_H ? num(*c.area_K_H) : "—"),
                      num_cell(c.area_K_H_pct_of_rmpc_l1 ? pct(*c.area_K_H_pct_of_rmpc_l1) : "—")});
  w.table(t);
  w.definitions(
      {{"feasible", "grid points whose run solved every QP, kept x(k+1) ∈ X and the plant input u(k) ∈ U for k < N"},
       {"feasible (outer)", "the same with the outer signal v(k) ∈ V in place of u(k) ∈ U (docs/method.md §4)"},
       {measure + " K_N,δ", fmt::format("the {} of (conv(feasible grid points) ⊕ B(δ)) ∩ X (M22); B(δ) is {}", measure,
                                        m.planar ? fmt::format("the regular {}-gon in the circle of radius δ", m.ball_sides)
                                                 : std::string("the hull of the cross-polytope {±δ e_i} and a cube inscribed in "
                                                               "the ball of radius δ"))},
       {"% RL1", fmt::format("100 · {} / {} of RMPC-L1's K_H", measure, measure)},
       {measure + " K_H", "the robust controllable set (M24), RMPC and RMPC-L1 only"}});
  Table a{{"Controller", "‖x(N)‖ min", "‖x(N)‖ max", "max V_N", "r ∉ U", "certificate failures"}, {}, {}, {}, ""};
  for (const eval::ControllerMetrics& c : m.controllers)
    a.rows.push_back({control::name(c.kind), num_cell(opt(c.final_error_min, 4)), num_cell(opt(c.final_error_max, 4)),
                      num_cell(opt(c.cost_max, 5)),
                      control::has_l1_layer(c.kind) ? num_cell(std::to_string(c.reference_outside_U)) : Cell("—", "dim"),
                      control::is_tube(c.kind) ? Cell(std::to_string(c.certificate_failures), c.certificate_failures ? "fail" : "num")
                                               : Cell("—", "dim")});
  w.table(a);
  w.definitions({{"‖x(N)‖", "the final error (Euclidean) over the feasible grid points"},
                 {"V_N", "the cost Σ_{k<N} x(k)ᵀQx(k) + R u(k)² of a run, with the plant input u"},
                 {"r ∉ U", "ℓ1 controllers: feasible points at which the reference r(k) = v(k) the outer controller sent left U "
                           "(only an unconstrained outer controller can do that)"},
                 {"certificate failures", "tube controllers: runs with a failed trajectory certificate (docs/method.md §6)"}});
  if (ev.sweep) w.paragraph(fmt::format("Grid points: {}.", ev.sweep->n_grid));
}

void write_sublevel(Writer& w, const eval::Metrics& m) {
  w.section("sublevel");
  if (m.sublevel.empty()) {
    w.paragraph("No sublevels ζ were given.");
    return;
  }
  Table t{{"ζ"}, {}, {}, {}, ""};
  for (const eval::ControllerMetrics& c : m.controllers) t.header.push_back(control::name(c.kind));
  for (const auto& [zeta, row] : m.sublevel) {
    std::vector<Cell> cells{Cell(zeta, "num")};
    for (const eval::SublevelMetrics& s : row) {
      const bool sub = s.subset_of_rmpc_l1.value_or(false), sup = s.superset_of_rmpc_l1.value_or(false);
      const std::string mark = !s.subset_of_rmpc_l1 ? "" : sub && sup ? " =" : sub ? " ⊆" : sup ? " ⊇" : "";
      // Two short lines, so that seven columns fit a narrow window.
      cells.push_back(num_cell(fmt::format("{}\n({}){}", num(s.area, 4), s.pct ? fmt::format("{:.1f} %", *s.pct) : "—", mark)));
    }
    t.rows.push_back(std::move(cells));
  }
  w.table(t);
  w.definitions(
      {{"cell", fmt::format("the {} of V_δ(ζ) = conv{{feasible x0 : V_N(x0) ≤ ζ}} (M23), and in brackets its percentage of "
                            "RMPC-L1's at the same ζ",
                            m.planar ? "area" : "volume")},
       {"⊆, ⊇, =", "the set is contained in RMPC-L1's V_δ(ζ), contains it, or both (exact containment); no mark: neither"}});
}

void write_validation(Writer& w, const Evaluation& ev, const eval::Metrics& m) {
  w.section("validation");
  w.paragraph("Every feasible RMPC (RMPC-L1) grid point must lie in its K_H (docs/method.md §5). Grid points in K_H whose "
              "run was infeasible are listed as well: the QPs see every set row moved inwards by a tiny distance "
              "(constraint_backoff), so that what the solver accepts lies inside the exact sets, and a point on the "
              "boundary of K_H can be refused.");
  if (m.validation.empty()) {
    w.paragraph("No robust controller was swept.");
    return;
  }
  Table t{{"Controller", "grid points in K_H", "feasible, outside K_H", "verdict", "in K_H, infeasible", "… on K_H's boundary"},
          {}, {}, {}, ""};
  for (const eval::Validation& v : m.validation) {
    const bool ok = v.feasible_outside_K_H.empty();
    t.rows.push_back({control::name(v.kind), num_cell(std::to_string(v.n_in_K_H)),
                      num_cell(std::to_string(v.feasible_outside_K_H.size())), ok ? Cell("PASS", "pass") : Cell("FAIL", "fail"),
                      num_cell(std::to_string(v.in_K_H_infeasible.size())), num_cell(std::to_string(v.in_K_H_infeasible_on_boundary))});
  }
  w.table(t);
  Table lists{{"Controller", "list", "grid points: index " + coords_header(ev.grid ? ev.grid->dim() : 2)}, {}, {}, {}, ""};
  for (const eval::Validation& v : m.validation) {
    lists.rows.push_back({control::name(v.kind), "feasible, outside K_H", Cell(point_list(ev, v.feasible_outside_K_H), "wrap")});
    lists.rows.push_back({control::name(v.kind), "in K_H, infeasible", Cell(point_list(ev, v.in_K_H_infeasible), "wrap")});
  }
  w.table(lists);
}

std::string stop_text(const sim::ClosedLoopRun& r, int N) {
  auto viol = [](const sim::Violation& v) {
    std::string s = fmt::format("{} fails at k = {}", v.constraint, v.step);
    if (v.constraint == "QP") s = fmt::format("QP at k = {}: {}", v.step, v.detail);
    else if (v.amount > 0) s += fmt::format(" by {}", num(v.amount, 3));
    return s;
  };
  const int steps = static_cast<int>(r.u.size());
  if (r.completed && r.feasible && r.feasible_outer) return fmt::format("ran all {} steps", N);
  std::string s = r.completed ? fmt::format("ran all {} steps", N)
                              : fmt::format("stopped after {} step{}", steps, steps == 1 ? "" : "s");
  if (r.violation) s += "; " + viol(*r.violation);
  if (r.violation_outer && (!r.violation || r.violation_outer->constraint != r.violation->constraint ||
                            r.violation_outer->step != r.violation->step))
    s += "; outer: " + viol(*r.violation_outer);
  return s;
}

void write_trajectories(Writer& w, const Evaluation& ev) {
  w.section("trajectories");
  const Problem& p = ev.design->problem;
  if (ev.trajectories.empty()) {
    w.paragraph("evaluation.trajectory_x0 is not given: no trajectory comparison.");
    return;
  }
  w.paragraph(fmt::format("One run of each controller from x0 = {} with the true θ, ξ, N = {} steps (exact margins).",
                          qvec(*p.trajectory_x0), p.N));
  Table t{{"Controller", "feasible", "feasible (outer)", "‖x(N)‖", "V_N", "V_N (v)", "certificates", "where it stopped, and why"},
          {}, {}, {}, ""};
  for (const auto& [k, r] : ev.trajectories) {
    std::size_t held = 0;
    std::string failed;
    for (const sim::RunCertificate& c : r.certificates) {
      held += c.holds ? 1 : 0;
      if (!c.holds && failed.empty()) failed = fmt::format("; {} fails at k = {}", c.name, c.step);
    }
    t.rows.push_back({control::name(k), r.feasible ? Cell("yes", "pass") : Cell("no", "fail"),
                      r.feasible_outer ? Cell("yes", "pass") : Cell("no", "fail"),
                      num_cell(r.completed ? num(r.final_error, 4) : "—"), num_cell(num(r.cost, 5)), num_cell(num(r.cost_outer, 5)),
                      r.certificates.empty() ? Cell("—", "dim")
                                             : Cell(fmt::format("{} of {} hold{}", held, r.certificates.size(), failed),
                                                    failed.empty() ? "pass" : "fail"),
                      Cell(stop_text(r, p.N), "wrap")});
  }
  for (const UnavailableController& u : ev.unavailable)
    t.rows.push_back({control::name(u.first), Cell("—", "dim"), Cell("—", "dim"), Cell("—", "dim"), Cell("—", "dim"),
                      Cell("—", "dim"), Cell("—", "dim"), Cell("does not run: " + u.second, "wrap")});
  w.table(t);
  w.definitions({{"feasible, feasible (outer)", "as in the comparison: u(k) ∈ U, resp. v(k) ∈ V, every QP solved, x(k+1) ∈ X"},
                 {"V_N, V_N (v)", "the cost of the run with the plant input u, and with the outer signal v in its place"},
                 {"certificates", "the trajectory certificates of the tube controllers (docs/method.md §6), checked at every step"},
                 {"N, H", fmt::format("N = {} is the simulation length; H = {} the MPCs' prediction horizon", p.N, p.H)}});
}

void write_sweep_and_timings(Writer& w, const Evaluation& ev) {
  w.section("timings");
  if (ev.sweep)
    w.paragraph(fmt::format("QPs solved or attempted in the sweep: {}. Sweep wall time {} s on {} thread(s).",
                            ev.sweep->qp_count, num(ev.sweep->seconds, 4), ev.sweep->threads_used));
  if (ev.timings.empty()) return;
  Table t{{"Stage", "wall time [s]"}, {}, {}, {}, ""};
  double total = 0;
  for (const auto& [stage, seconds] : ev.timings) {
    t.rows.push_back({stage, num_cell(fmt::format("{:.3f}", seconds))});
    total += seconds;
  }
  t.rows.push_back({Cell("total"), num_cell(fmt::format("{:.3f}", total))});
  w.table(t);
}

void write_page(Writer& w, const Evaluation& ev, const std::vector<Figure>& figures) {
  std::vector<Section> sections{{"problem", "The problem at a glance"},
                                {"bounds", "Bounds of the l1 adaptive layer"},
                                {"disturbance", "Disturbance sets W, W_l1 and E_u"},
                                {"sets", "Tube sets and their certificates"},
                                {"comparison", "Controller comparison over the grid"},
                                {"sublevel", "Cost sublevel sets"},
                                {"validation", "Validation"},
                                {"trajectories", "Runs from trajectory_x0"},
                                {"figures", "Figures"},
                                {"timings", "Sweep and timings"},
                                {"checks", "All checks"}};
  const bool have_design = ev.design != nullptr;
  auto present = [&](const std::string& id) {
    if (!have_design) return id == "timings" || id == "checks";
    if (id == "bounds") return ev.bounds != nullptr;
    if (id == "disturbance") return ev.disturbance != nullptr && ev.design->has_tube_models;
    if (id == "sets") return ev.sets != nullptr && ev.metrics != nullptr;
    if (id == "comparison" || id == "sublevel" || id == "validation") return ev.metrics != nullptr;
    if (id == "figures") return !figures.empty();
    return true;
  };
  std::vector<Section> shown;
  for (const Section& s : sections)
    if (present(s.id)) shown.push_back(s);
  w.set_sections(shown);

  const Problem* p = ev.design ? &ev.design->problem : nullptr;
  w.heading(1, "tubecert reproduce: " + (p ? p->name : std::string("(no problem)")));
  if (auto* h = dynamic_cast<HtmlWriter*>(&w)) h->meta(meta_text(ev));
  else w.paragraph(meta_text(ev));
  w.verdict(make_verdict(ev));
  std::vector<TocEntry> toc;
  for (const Section& s : shown) {
    toc.push_back({s.id, s.title, 1});
    if (s.id == "figures")
      for (std::size_t i = 0; i < figures.size(); ++i)
        toc.push_back({figure_id(figures[i]), fmt::format("{} {}", i + 1, figures[i].title), 2});
  }
  w.contents(toc);
  if (have_design) {
    write_problem(w, ev);
    write_bounds(w, ev);
    write_disturbance(w, ev);
    if (present("sets")) write_sets(w, ev);
    if (ev.metrics) {
      write_comparison(w, ev, *ev.metrics);
      write_sublevel(w, *ev.metrics);
      write_validation(w, ev, *ev.metrics);
    }
    write_trajectories(w, ev);
  }
  if (!figures.empty()) {
    w.section("figures");
    for (std::size_t i = 0; i < figures.size(); ++i) w.figure(figures[i], static_cast<int>(i + 1));
  }
  write_sweep_and_timings(w, ev);
  w.section("checks");
  if (ev.checks.empty()) {
    w.paragraph("No checks were run.");
  } else {
    w.paragraph("Every check of the run, in the order it ran: the premises of the ℓ1 theory, the disturbance sets, the "
                "set certificates, proofs-check, the sweep's certificates and the validation, the trajectories' "
                "certificates (`tubecert certify` prints the same lines).");
    w.checks(ev.checks);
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
