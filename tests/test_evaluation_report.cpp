// The evaluation report (io/evaluation_report.h): figures and page built from the reference
// problem's real design and tube sets plus a synthetic sweep and synthetic metrics (planted
// values whose place in the output is known), so these tests do not depend on the sweep.
#include <boost/test/unit_test.hpp>

#include <fmt/core.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/evaluation_report.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using control::ControllerKind;
namespace fs = std::filesystem;

namespace {

const std::string kReference = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
constexpr double kPlantedArea = 12.3456;  // MPC's area in the synthetic metrics

bool inside(const Polytope& P, double x1, double x2, double scale) {
  const Eigen::MatrixXd A = P.A_double();
  const Eigen::VectorXd b = P.b_double();
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    if (A(i, 0) * x1 + A(i, 1) * x2 > scale * b(i) + 1e-12) return false;
  return true;
}

// Controller i is feasible on kShrink[i]·K_H(RMPC-L1); its final errors are
// 10^-(i+2)·(|x0|² + 0.01) (the largest decreases with i), except LQR's near the origin: 0 and 1e-17.
constexpr double kShrink[7] = {0.7, 0.8, 0.85, 0.6, 0.75, 0.9, 0.98};

struct Data {
  design::Design design;
  std::vector<design::TubeSets> sets;
  eval::Grid grid;
  eval::SweepResult sweep;
  eval::Metrics metrics;
  std::vector<io::NamedRun> runs;

  io::Evaluation evaluation() const {
    io::Evaluation e;
    e.design = &design, e.sets = &sets, e.grid = &grid, e.sweep = &sweep, e.metrics = &metrics;
    e.trajectories = runs;
    e.checks = {{"sets rmpc_l1: A_K Z ⊕ W ⊆ Z", true, false, "margin 1.2e-3"},
                {"W_l1 estimator: sampled bound", false, true, "exceeded at 2 of 100 samples"},
                {"sweep certificates", false, false, "3 points fail x − x̄0* ∈ Z"}};
    e.timings = {{"design", 0.5}, {"sets", 2.25}, {"sweep", 100.125}};
    e.problem_file = "examples/reference.yaml";
    e.version = "0.1.0";
    return e;
  }
};

Data make_data() {
  Data d;
  d.design = design::make_design(io::load_problem(kReference));
  d.sets = design::compute_tube_sets(d.design);
  const Polytope& X = d.design.rmpc.X;
  const Polytope& KH = d.sets[1].sets.K_H;
  // The lattice X_δ, δ = 1/20, over X's bounding box (the reference X is a box: all of it).
  const Rational step(1, 20);
  const auto [lo, hi] = X.bounding_box();
  const auto n1 = static_cast<std::int64_t>(std::floor(to_double((hi(0) - lo(0)) / step)));
  const auto n2 = static_cast<std::int64_t>(std::floor(to_double((hi(1) - lo(1)) / step)));
  std::vector<std::array<std::int64_t, 2>> idx;
  for (std::int64_t j1 = 0; j1 <= n1; ++j1)
    for (std::int64_t j2 = 0; j2 <= n2; ++j2)
      if (inside(X, to_double(lo(0) + j1 * step), to_double(lo(1) + j2 * step), 1)) idx.push_back({j1, j2});
  d.grid.origin = lo;
  d.grid.step = step;
  d.grid.index.resize(static_cast<Eigen::Index>(idx.size()), 2);
  d.grid.points.resize(static_cast<Eigen::Index>(idx.size()), 2);
  for (std::size_t i = 0; i < idx.size(); ++i)
    for (int j = 0; j < 2; ++j) {
      d.grid.index(static_cast<Eigen::Index>(i), j) = idx[i][j];
      d.grid.points(static_cast<Eigen::Index>(i), j) = to_double(lo(j) + idx[i][j] * step);
    }
  const auto n = static_cast<std::int64_t>(idx.size());
  d.sweep.grid_step = step;
  d.sweep.n_grid = n;
  for (std::int64_t i = 0; i < n; ++i) d.sweep.point_ids.push_back(i);
  d.sweep.qp_count = 987654;
  d.sweep.seconds = 42.5;
  d.sweep.threads_used = 2;
  d.metrics.delta = step;
  d.metrics.area_X = to_double(X.volume());
  d.metrics.area_K_H_rmpc = to_double(d.sets[0].sets.K_H.volume());
  d.metrics.area_K_H_rmpc_l1 = to_double(KH.volume());
  std::vector<std::int64_t> outside_rmpc_l1;
  for (std::size_t k = 0; k < control::kAllControllers.size(); ++k) {
    eval::ControllerSweep cs;
    cs.kind = control::kAllControllers[k];
    eval::ControllerMetrics cm;
    cm.kind = cs.kind;
    for (std::int64_t i = 0; i < n; ++i) {
      const double x1 = d.grid.points(i, 0), x2 = d.grid.points(i, 1);
      eval::PointOutcome p;
      p.feasible = inside(KH, x1, x2, kShrink[k]);
      // RMPC-L1: 25 planted feasible points just outside its K_H (the validation lists them).
      if (cs.kind == ControllerKind::RmpcL1 && !p.feasible && outside_rmpc_l1.size() < 25 && inside(KH, x1, x2, 1.03) &&
          !inside(KH, x1, x2, 1)) {
        p.feasible = true;
        outside_rmpc_l1.push_back(i);
      }
      p.feasible_outer = p.feasible;
      if (p.feasible) {
        const double r2 = x1 * x1 + x2 * x2;
        p.final_error = std::pow(10.0, -static_cast<double>(k + 2)) * (r2 + 0.01);
        if (k == 0 && r2 < 0.01) p.final_error = i % 2 ? 0.0 : 1e-17;
        p.cost = 3 * r2;
        p.steps = 15;
        ++cm.n_feasible, ++cm.n_feasible_outer;
        cm.final_error_min = std::min(cm.final_error_min.value_or(1e300), p.final_error);
        cm.final_error_max = std::max(cm.final_error_max.value_or(0), p.final_error);
        cm.cost_max = std::max(cm.cost_max.value_or(0), p.cost);
      }
      cs.points.push_back(p);
    }
    cm.hull = KH.scale(Rational(kShrink[k]));
    cm.approximation = cm.hull;
    cm.area = cs.kind == ControllerKind::Mpc ? kPlantedArea : to_double(cm.approximation.volume());
    cm.area_pct_of_rmpc_l1 = 100 * cm.area / *d.metrics.area_K_H_rmpc_l1;
    if (cs.kind == ControllerKind::Rmpc || cs.kind == ControllerKind::RmpcL1) {
      cm.area_K_H = to_double(d.sets[cs.kind == ControllerKind::Rmpc ? 0 : 1].sets.K_H.volume());
      cm.area_K_H_pct_of_rmpc_l1 = 100 * *cm.area_K_H / *d.metrics.area_K_H_rmpc_l1;
    }
    if (control::has_l1_layer(cs.kind)) cm.reference_outside_U = cs.kind == ControllerKind::LqrL1 ? 77 : 0;
    d.sweep.controllers.push_back(std::move(cs));
    d.metrics.controllers.push_back(std::move(cm));
  }
  for (const Rational& zeta : d.design.problem.sublevels) {
    const Rational f = zeta / 70;
    std::vector<eval::SublevelMetrics> row;
    const Polytope ref = KH.scale(f * Rational(kShrink[6]));
    for (std::size_t k = 0; k < 7; ++k) {
      eval::SublevelMetrics s;
      s.set = KH.scale(f * Rational(kShrink[k]));
      if (k == 0) {  // LQR's off-centre: neither a subset nor a superset of RMPC-L1's
        QVector t(2);
        t << Rational(3, 10), 0;
        s.set = s.set.translate(t);
      }
      s.area = to_double(s.set.volume());
      s.pct = 100 * s.area / to_double(ref.volume());
      s.subset_of_rmpc_l1 = ref.contains(s.set);
      s.superset_of_rmpc_l1 = s.set.contains(ref);
      row.push_back(s);
    }
    d.metrics.sublevel.emplace_back(zeta.get_str(), row);
  }
  eval::Validation v_rmpc;
  v_rmpc.kind = ControllerKind::Rmpc;
  v_rmpc.n_in_K_H = 5000;
  v_rmpc.in_K_H_infeasible = {3, 4};
  eval::Validation v_l1;
  v_l1.kind = ControllerKind::RmpcL1;
  v_l1.n_in_K_H = 6000;
  v_l1.feasible_outside_K_H = outside_rmpc_l1;
  d.metrics.validation = {v_rmpc, v_l1};
  // The trajectories, as `reproduce` gets them.
  const control::ControllerSuite suite(d.design, d.sets);
  Eigen::VectorXd x0(2);
  x0 << -3, -1;
  for (ControllerKind k : {ControllerKind::Rmpc, ControllerKind::L1ac, ControllerKind::RmpcL1})
    d.runs.emplace_back(k, suite.run(k, x0));
  return d;
}

const Data& data() {
  static const Data d = make_data();
  return d;
}

// Tags balance (a tiny XML-ish checker): every <a …> is closed by </a> in order, or is
// self-closing; comments, <!DOCTYPE …> and HTML's void elements are skipped. Quoted
// attribute values may contain '>'. Returns "" or what is wrong.
std::string unbalanced_tags(const std::string& s, bool html) {
  static const std::vector<std::string> kVoid{"meta", "br", "hr", "img", "link", "input"};
  std::vector<std::string> open;
  std::size_t i = 0;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t e = s.find("-->", i);
      if (e == std::string::npos) return "unterminated comment";
      i = e + 3;
      continue;
    }
    std::size_t e = i + 1;
    char quote = 0;
    for (; e < s.size(); ++e) {
      if (quote) {
        if (s[e] == quote) quote = 0;
      } else if (s[e] == '"' || s[e] == '\'') {
        quote = s[e];
      } else if (s[e] == '>') {
        break;
      } else if (s[e] == '<') {
        return "'<' inside a tag at " + std::to_string(i);
      }
    }
    if (e >= s.size()) return "unterminated tag at " + std::to_string(i);
    const std::string tag = s.substr(i + 1, e - i - 1);
    i = e + 1;
    if (tag.empty()) return "empty tag";
    if (tag[0] == '!' || tag[0] == '?') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name)
        return "</" + name + "> closes " + (open.empty() ? std::string("nothing") : "<" + open.back() + ">");
      open.pop_back();
      continue;
    }
    if (tag.back() == '/') continue;
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n"));
    if (html && std::find(kVoid.begin(), kVoid.end(), name) != kVoid.end()) continue;
    open.push_back(name);
  }
  return open.empty() ? "" : "<" + open.back() + "> not closed";
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

// The y of the line with this id in an SVG.
double line_y(const std::string& svg, const std::string& id) {
  const std::regex re("<line id=\"" + id + "\"[^>]* y1=\"([-0-9.]+)\"");
  std::smatch m;
  BOOST_REQUIRE_MESSAGE(std::regex_search(svg, m, re), "no line " << id);
  return std::stod(m[1].str());
}

// The part of `page` from `from` to the next `to` (or the end).
std::string section(const std::string& page, const std::string& from, const std::string& to) {
  const std::size_t a = page.find(from);
  BOOST_REQUIRE_MESSAGE(a != std::string::npos, "no " << from);
  const std::size_t b = page.find(to, a + from.size());
  return page.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

}  // namespace

BOOST_AUTO_TEST_CASE(five_figures_in_order_each_well_formed_and_small) {
  const std::vector<io::Figure> figs = io::evaluation_figures(data().evaluation());
  const std::vector<std::string> names{"eval_sets_rmpc_l1.svg", "eval_controllable_sets.svg", "eval_sublevel_sets.svg",
                                       "eval_trajectories.svg", "eval_final_error.svg"};
  BOOST_REQUIRE_EQUAL(figs.size(), names.size());
  for (std::size_t i = 0; i < figs.size(); ++i) {
    const io::Figure& f = figs[i];
    BOOST_TEST(f.file_name == names[i]);
    BOOST_TEST(!f.title.empty());
    BOOST_TEST(!f.caption.empty());
    BOOST_TEST(f.svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0u, f.file_name);
    BOOST_TEST(unbalanced_tags(f.svg, false) == "", f.file_name);
    BOOST_TEST(f.svg.find(i + 1 < figs.size() ? "state x1" : "final error") != std::string::npos, f.file_name);
    BOOST_TEST(f.svg.size() < 200'000u, f.file_name << ": " << f.svg.size() << " bytes");
    BOOST_TEST_MESSAGE(f.file_name << ": " << f.svg.size() << " bytes");
  }
  // The sets figure draws the ~16000 lattice points of δ = 0.05 as a few hundred dashed runs.
  BOOST_TEST(data().grid.size() > 16000);
  BOOST_TEST(figs[0].svg.size() < 60'000u);
  // The 25 planted points outside K_H are circled.
  BOOST_TEST(count(figs[0].svg, "class=\"outside-K_H\"") == 25u);
  // Without trajectories there are four figures and no trajectory figure.
  io::Evaluation e = data().evaluation();
  e.trajectories.clear();
  const auto four = io::evaluation_figures(e);
  BOOST_REQUIRE_EQUAL(four.size(), 4u);
  for (const io::Figure& f : four) BOOST_TEST(f.file_name != "eval_trajectories.svg");
}

BOOST_AUTO_TEST_CASE(log_scale_places_larger_final_errors_higher) {
  const auto figs = io::evaluation_figures(data().evaluation());
  const std::string& svg = figs.back().svg;
  BOOST_REQUIRE(figs.back().file_name == "eval_final_error.svg");
  // The max final errors decrease with k: the marks go down (pixel y grows), and on a log
  // axis the pixel distance from LQR's mark is the same per decade for every controller.
  std::vector<double> y, max;
  for (ControllerKind k : control::kAllControllers) {
    y.push_back(line_y(svg, std::string("fe-max-") + control::name(k)));
    max.push_back(*data().metrics.controllers[y.size() - 1].final_error_max);
  }
  const double per_decade = (y[1] - y[0]) / std::log10(max[0] / max[1]);
  BOOST_TEST(per_decade > 10);
  for (std::size_t k = 1; k < y.size(); ++k) {
    BOOST_TEST(y[k] > y[k - 1], control::name(control::kAllControllers[k]));
    BOOST_TEST(std::abs((y[k] - y[0]) / std::log10(max[0] / max[k]) - per_decade) < 0.05);
  }
  // Within a controller: min below median below max.
  for (ControllerKind k : control::kAllControllers) {
    const std::string n = control::name(k);
    BOOST_TEST(line_y(svg, "fe-min-" + n) > line_y(svg, "fe-median-" + n), n);
    BOOST_TEST(line_y(svg, "fe-median-" + n) > line_y(svg, "fe-max-" + n), n);
  }
  // LQR's 0 and 1e-17 are clamped to the floor 1e-16, which the caption says.
  BOOST_TEST(figs.back().caption.find("1e-16") != std::string::npos);
  BOOST_TEST(svg.find("1e-16") != std::string::npos);
  const double floor_y = line_y(svg, "fe-min-LQR");
  BOOST_TEST(floor_y > line_y(svg, "fe-min-RMPC-L1"));
}

BOOST_AUTO_TEST_CASE(html_is_one_self_contained_file_with_the_figures_inline) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string html = io::report_html(e, figs);
  BOOST_TEST(html.rfind("<!DOCTYPE html>", 0) == 0u);
  BOOST_TEST(unbalanced_tags(html, true) == "");
  BOOST_TEST(html.find("src=") == std::string::npos);
  BOOST_TEST(html.find("<script") == std::string::npos);
  BOOST_TEST(html.find("<link") == std::string::npos);
  BOOST_TEST(html.find("<img") == std::string::npos);
  BOOST_TEST(html.find("@import") == std::string::npos);
  BOOST_TEST(html.find("<style>") != std::string::npos);
  // "http" only in the SVG namespaces, one per figure.
  BOOST_TEST(count(html, "http") == figs.size());
  BOOST_TEST(count(html, "xmlns=\"http://www.w3.org/2000/svg\"") == figs.size());
  // url(…) only to ids in the page (clip paths), and every such id unique in the page.
  const std::regex url_re("url\\(([^)]*)\\)");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), url_re); it != std::sregex_iterator(); ++it)
    BOOST_TEST((*it)[1].str().front() == '#');
  std::map<std::string, int> ids;
  const std::regex id_re(" id=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), id_re); it != std::sregex_iterator(); ++it)
    ++ids[(*it)[1].str()];
  for (const auto& [id, n] : ids) BOOST_TEST(n == 1, id);
  for (const io::Figure& f : figs) {
    BOOST_TEST(html.find(f.svg) != std::string::npos, f.file_name);
    BOOST_TEST(html.find("<figure id=\"" + f.file_name + "\">") != std::string::npos, f.file_name);
  }
}

BOOST_AUTO_TEST_CASE(markdown_references_the_figures_by_file_name) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string md = io::report_markdown(e, figs);
  for (const io::Figure& f : figs) BOOST_TEST(md.find("](" + f.file_name + ")") != std::string::npos, f.file_name);
  BOOST_TEST(md.find("<svg") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(tables_carry_every_controller_and_the_planted_numbers) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string md = io::report_markdown(e, figs), html = io::report_html(e, figs);
  const std::string md_cs = section(md, "## Controllable sets", "\n## ");
  const std::string html_cs = section(html, "<h2>Controllable sets", "<h2>");
  for (ControllerKind k : control::kAllControllers) {
    const std::string n = control::name(k);
    BOOST_TEST(md_cs.find("\n| " + n + " |") != std::string::npos, n);
    BOOST_TEST(html_cs.find("<td>" + n + "</td>") != std::string::npos, n);
  }
  // MPC's planted area, in the table of both and in the figure's legend.
  BOOST_TEST(md_cs.find("12.3456") != std::string::npos);
  BOOST_TEST(html_cs.find("12.3456") != std::string::npos);
  BOOST_TEST(figs[1].svg.find("12.3456") != std::string::npos);
  // Its percentage of RMPC-L1's K_H, with two decimals.
  const std::string p = fmt::format("{:.2f} %", 100 * kPlantedArea / *data().metrics.area_K_H_rmpc_l1);
  BOOST_TEST(md_cs.find(p) != std::string::npos, p);
  // The sublevel table has a row per ζ and a column per controller.
  const std::string md_sub = section(md, "## Cost sublevel sets", "\n## ");
  for (const Rational& z : data().design.problem.sublevels)
    BOOST_TEST(md_sub.find("\n| " + z.get_str() + " |") != std::string::npos, z.get_str());
  BOOST_TEST(count(md_sub, "⊆ yes") > 0u);
  BOOST_TEST(count(md_sub, "⊆ no") > 0u);
  // QP count, L1 reference counts, timings.
  for (const std::string* page : {&md, &html}) {
    BOOST_TEST(page->find("987654") != std::string::npos);
    BOOST_TEST(page->find("100.125") != std::string::npos);
    BOOST_TEST(page->find("102.875") != std::string::npos);  // the timings' total
    BOOST_TEST(page->find("0.1.0") != std::string::npos);
    BOOST_TEST(page->find("examples/reference.yaml") != std::string::npos);
  }
  const std::string md_l1 = section(md, "### ℓ1 controllers", "\n## ");
  BOOST_TEST(md_l1.find("| 77 |") != std::string::npos);
  BOOST_TEST(md_l1.find("\n| RMPC |") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(checks_and_validation_are_marked) {
  const io::Evaluation e = data().evaluation();
  const std::string md = io::report_markdown(e, {}), html = io::report_html(e, {});
  BOOST_TEST(html.find("<td class=\"pass\">PASS</td><td>sets rmpc_l1: A_K Z ⊕ W ⊆ Z</td>") != std::string::npos);
  BOOST_TEST(html.find("<td class=\"finding\">FINDING</td><td>W_l1 estimator") != std::string::npos);
  BOOST_TEST(html.find("<td class=\"fail\">FAIL</td><td>sweep certificates") != std::string::npos);
  BOOST_TEST(md.find("| **FAIL** | sweep certificates |") != std::string::npos);
  BOOST_TEST(md.find("Checks: 1 PASS, 1 FAIL, 1 FINDING") != std::string::npos);
  // RMPC-L1's 25 points outside K_H: FAIL, 20 listed, then the rest counted.
  const std::string val = section(md, "## Validation", "\n## ");
  BOOST_TEST(val.find("| RMPC-L1 | 6000 | 25 | **FAIL** |") != std::string::npos);
  BOOST_TEST(val.find("| RMPC | 5000 | 0 | PASS | 2 |") != std::string::npos);
  BOOST_TEST(val.find("… and 5 more") != std::string::npos);
  const std::int64_t first = data().metrics.validation[1].feasible_outside_K_H.front();
  BOOST_TEST(val.find(fmt::format("#{} ({:.6g}, {:.6g})", first, data().grid.points(first, 0),
                                  data().grid.points(first, 1))) != std::string::npos);
}

BOOST_AUTO_TEST_CASE(text_from_the_problem_is_escaped) {
  Data d = data();
  d.design.problem.name = "<script>alert(1)</script> & \"co\" | x";
  io::Evaluation e = d.evaluation();
  e.problem_file = "a<b>.yaml";
  e.checks.push_back({"check <b>bold</b>", true, false, "x < y & z"});
  const auto figs = io::evaluation_figures(e);
  const std::string html = io::report_html(e, figs), md = io::report_markdown(e, figs);
  BOOST_TEST(html.find("<script") == std::string::npos);
  BOOST_TEST(html.find("<b>bold") == std::string::npos);
  BOOST_TEST(html.find("&lt;script&gt;alert(1)&lt;/script&gt; &amp; &quot;co&quot;") != std::string::npos);
  BOOST_TEST(html.find("a&lt;b&gt;.yaml") != std::string::npos);
  BOOST_TEST(html.find("x &lt; y &amp; z") != std::string::npos);
  BOOST_TEST(unbalanced_tags(html, true) == "");
  for (const io::Figure& f : figs) {
    BOOST_TEST(f.svg.find("<script") == std::string::npos, f.file_name);
    BOOST_TEST(unbalanced_tags(f.svg, false) == "", f.file_name);
  }
  BOOST_TEST(md.find("<script") == std::string::npos);
  BOOST_TEST(md.find("| **FAIL** |") != std::string::npos);
  BOOST_TEST(md.find("check &lt;b&gt;bold&lt;/b&gt;") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(only_dimension_free_figures_unless_planar) {
  Data d = data();
  d.design.problem.A = QMatrix::Zero(3, 3);  // a 3-state problem as far as the report can tell
  const io::Evaluation e = d.evaluation();
  // None of the planar figures; the final errors are the same in any n (and the grid here is
  // 2-D, so there is no 3-D slice to draw either; test_sweep_nd_cli draws one).
  const std::vector<io::Figure> figs = io::evaluation_figures(e);
  BOOST_REQUIRE(figs.size() == 1);
  BOOST_TEST(figs[0].file_name == "eval_final_error.svg");
  // Nothing to draw without the data either.
  io::Evaluation none = data().evaluation();
  none.sweep = nullptr;
  BOOST_TEST(io::evaluation_figures(none).empty());
}

// Writes the page and the figures to a temporary directory (scripts/check_report.sh opens it).
BOOST_AUTO_TEST_CASE(writes_the_report_for_viewing) {
  const fs::path dir = fs::temp_directory_path() / "tubecert_test_evaluation_report";
  fs::create_directories(dir);
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  std::ofstream(dir / "report.html") << io::report_html(e, figs);
  std::ofstream(dir / "report.md") << io::report_markdown(e, figs);
  for (const io::Figure& f : figs) std::ofstream(dir / f.file_name) << f.svg;
  BOOST_TEST(fs::file_size(dir / "report.html") > 10'000u);
  BOOST_TEST_MESSAGE("report written to " << (dir / "report.html").string());
}
