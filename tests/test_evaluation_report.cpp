// The evaluation report (io/evaluation_report.h): figures and page built from the reference
// problem's real design, tube sets, bounds, disturbance estimates (the experiment and a small
// random estimate) and runs from x0 = (-3, -1) of all seven controllers, plus a synthetic
// sweep and synthetic metrics (planted values whose place in the output is known), so these
// tests do not depend on the sweep. The rendered page is checked in a browser by the CTest
// test report_page_browser (tests/report/).
#include <boost/test/unit_test.hpp>

#include <fmt/core.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "tubecert/adaptive/bounds.h"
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
  design::ModelSets sets;
  eval::Grid grid;
  eval::SweepResult sweep;
  eval::Metrics metrics;
  std::vector<io::NamedRun> runs;
  TheoremBounds bounds;
  eval::DisturbanceReport disturbance;

  io::Evaluation evaluation() const {
    io::Evaluation e;
    e.design = &design, e.sets = &sets, e.grid = &grid, e.sweep = &sweep, e.metrics = &metrics;
    e.trajectories = runs;
    e.bounds = &bounds;
    e.disturbance = &disturbance;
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
  const Polytope& KH = d.sets.rmpc_l1.sets.K_H;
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
  d.metrics.area_K_H_rmpc = to_double(d.sets.rmpc.sets.K_H.volume());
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
      cm.area_K_H = to_double(d.sets[control::model_of(cs.kind)].sets.K_H.volume());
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
  // The trajectories, as `reproduce` gets them: every controller.
  const control::ControllerSuite suite(d.design, d.sets);
  Eigen::VectorXd x0(2);
  x0 << -3, -1;
  for (ControllerKind k : control::kAllControllers) d.runs.emplace_back(k, suite.run(k, x0));
  d.design.problem.trajectory_x0 = QVector(2);
  *d.design.problem.trajectory_x0 << -3, -1;
  d.bounds = compute_bounds(d.design.problem);
  eval::DisturbanceOptions dopt;
  dopt.random.runs = 30;
  dopt.run_adversarial = false;
  d.disturbance = eval::estimate_disturbances(d.design.problem, d.design.loop, dopt);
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

// The d="…" of the first <path> of class `cls` in an SVG ("" when there is none).
std::string path_d(const std::string& svg, const std::string& cls) {
  const std::regex re("<path d=\"([^\"]*)\"[^>]*class=\"" + cls + "\"");
  std::smatch m;
  return std::regex_search(svg, m, re) ? m[1].str() : std::string();
}

const io::Figure& figure(const std::vector<io::Figure>& figs, const std::string& name) {
  for (const io::Figure& f : figs)
    if (f.file_name == name) return f;
  BOOST_FAIL("no figure " << name);
  return figs.front();
}

// The <polygon> elements of an SVG that are filled (fill other than "none").
std::vector<std::string> filled_polygons(const std::string& svg) {
  std::vector<std::string> out;
  const std::regex re("<polygon [^>]*>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    if ((*it)[0].str().find("fill=\"none\"") == std::string::npos) out.push_back((*it)[0].str());
  return out;
}

// Positions of `needles` in `hay`, each after the previous; "" or the first out of order.
std::string out_of_order(const std::string& hay, const std::vector<std::string>& needles) {
  std::size_t at = 0;
  for (const std::string& n : needles) {
    const std::size_t i = hay.find(n, at);
    if (i == std::string::npos) return n;
    at = i + n.size();
  }
  return "";
}

// The part of `page` from `from` to the next `to` (or the end).
std::string section(const std::string& page, const std::string& from, const std::string& to) {
  const std::size_t a = page.find(from);
  BOOST_REQUIRE_MESSAGE(a != std::string::npos, "no " << from);
  const std::size_t b = page.find(to, a + from.size());
  return page.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

}  // namespace


const std::vector<std::string> kFigureOrder{
    "eval_trajectories.svg",  "eval_states.svg",     "eval_inputs.svg",        "eval_tubes.svg",
    "eval_controllable_sets.svg", "eval_sets_rmpc_l1.svg", "eval_sets_rmpc.svg", "eval_sublevel_sets.svg",
    "eval_final_error.svg",   "eval_disturbance.svg", "eval_estimates.svg"};

BOOST_AUTO_TEST_CASE(figures_in_order_each_titled_once_well_formed_and_small) {
  const std::vector<io::Figure> figs = io::evaluation_figures(data().evaluation());
  BOOST_REQUIRE_EQUAL(figs.size(), kFigureOrder.size());
  for (std::size_t i = 0; i < figs.size(); ++i) {
    const io::Figure& f = figs[i];
    BOOST_TEST(f.file_name == kFigureOrder[i]);
    BOOST_TEST(!f.title.empty());
    BOOST_TEST(f.caption.size() > 80u, f.file_name);
    BOOST_TEST(f.svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0u, f.file_name);
    BOOST_TEST(unbalanced_tags(f.svg, false) == "", f.file_name);
    // One <title> with the problem's name; the caption is the page's, not repeated in the SVG.
    BOOST_TEST(count(f.svg, "<title>") == 1u, f.file_name);
    BOOST_TEST(f.svg.find("<title>reference: ") != std::string::npos, f.file_name);
    BOOST_TEST(f.svg.find(f.caption.substr(0, 50)) == std::string::npos, f.file_name);
    BOOST_TEST(f.svg.size() < 200'000u, f.file_name << ": " << f.svg.size() << " bytes");
  }
  // The sets figure draws the ~16000 lattice points of δ = 0.05 as a few hundred dashed runs.
  BOOST_TEST(data().grid.size() > 16000);
  BOOST_TEST(figure(figs, "eval_sets_rmpc_l1.svg").svg.size() < 60'000u);
  // Without trajectories: none of the figures of the runs from trajectory_x0.
  io::Evaluation e = data().evaluation();
  e.trajectories.clear();
  std::vector<std::string> names;
  for (const io::Figure& f : io::evaluation_figures(e)) names.push_back(f.file_name);
  BOOST_TEST(names == (std::vector<std::string>{"eval_controllable_sets.svg", "eval_sets_rmpc_l1.svg", "eval_sets_rmpc.svg",
                                                "eval_sublevel_sets.svg", "eval_final_error.svg", "eval_disturbance.svg"}),
             boost::test_tools::per_element());
  // Without the disturbance report either: no eval_disturbance.svg.
  e.disturbance = nullptr;
  BOOST_TEST(io::evaluation_figures(e).size() == 5u);
}

BOOST_AUTO_TEST_CASE(sets_are_outlines_so_the_legend_names_every_colour_on_the_page) {
  const auto figs = io::evaluation_figures(data().evaluation());
  for (const char* name : {"eval_sets_rmpc_l1.svg", "eval_sets_rmpc.svg", "eval_controllable_sets.svg",
                           "eval_sublevel_sets.svg", "eval_trajectories.svg", "eval_tubes.svg"}) {
    const std::vector<std::string> filled = filled_polygons(figure(figs, name).svg);
    BOOST_TEST(filled.empty(), name << ": " << (filled.empty() ? "" : filled.front()));
  }
  // The tube bands of eval_states.svg are the only fills: one per state and tube controller,
  // alone in their panel.
  BOOST_TEST(filled_polygons(figure(figs, "eval_states.svg").svg).size() == 4u);
}

BOOST_AUTO_TEST_CASE(the_validation_exceptions_are_marked_in_the_sets_figures) {
  const auto figs = io::evaluation_figures(data().evaluation());
  // RMPC-L1: the 25 planted feasible points outside K_H, circled.
  const std::string& l1 = figure(figs, "eval_sets_rmpc_l1.svg").svg;
  BOOST_TEST(count(l1, "class=\"outside-K_H\"") == 25u);
  BOOST_TEST(l1.find("feasible, outside K_H (25)") != std::string::npos);
  // RMPC: its two planted points in K_H whose run was infeasible, crossed (two strokes each).
  const std::string& r = figure(figs, "eval_sets_rmpc.svg").svg;
  BOOST_TEST(count(path_d(r, "infeasible-in-K_H"), "M") == 4u);
  BOOST_TEST(r.find("in K_H, infeasible (2)") != std::string::npos);
  BOOST_TEST(count(r, "class=\"outside-K_H\"") == 0u);
}

BOOST_AUTO_TEST_CASE(trajectories_mark_x0_the_direction_every_controller_and_where_runs_stopped) {
  const auto figs = io::evaluation_figures(data().evaluation());
  const std::string& svg = figure(figs, "eval_trajectories.svg").svg;
  BOOST_TEST(count(svg, "class=\"x0\"") == 2u);  // in both panels
  BOOST_TEST(svg.find(">x0</text>") != std::string::npos);
  std::size_t stopped = 0;
  for (const auto& [k, run] : data().runs) {
    BOOST_TEST(svg.find(std::string(">") + control::name(k)) != std::string::npos, control::name(k));
    stopped += run.completed ? 0 : 1;
  }
  BOOST_TEST(count(svg, "class=\"arrow\"") >= data().runs.size());
  BOOST_TEST(count(svg, "class=\"stopped\"") == 2 * stopped);
  BOOST_TEST(stopped > 0u);  // LQR leaves X from (-3, -1): the figure must show where
}

BOOST_AUTO_TEST_CASE(tubes_show_the_nominal_state_and_every_few_cross_sections) {
  const auto figs = io::evaluation_figures(data().evaluation());
  const io::Figure& t = figure(figs, "eval_tubes.svg");
  for (const auto& [k, run] : data().runs) {
    if (!control::is_tube(k)) continue;
    std::vector<int> plans;
    for (const sim::StepRecord& s : run.steps)
      if (s.has_plan) plans.push_back(s.k);
    BOOST_REQUIRE_EQUAL(plans.size(), 15u);
    // Every third of the 15 plans and the last: k = 0, 3, 6, 9, 12 and 14.
    BOOST_TEST(t.caption.find(std::string(control::name(k)) + ": k = 0, 3, 6, 9, 12, 14") != std::string::npos, t.caption);
    BOOST_TEST(t.svg.find(std::string(">") + control::name(k) + ": nominal x̄0*(k)") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(signals_over_time_have_a_panel_per_state_and_the_bounds) {
  const auto figs = io::evaluation_figures(data().evaluation());
  const std::string& x = figure(figs, "eval_states.svg").svg;
  for (const char* title : {"x1(k), every controller", "x2(k), every controller", "x1(k), RMPC with its tube",
                            "x2(k), RMPC-L1 with its tube"})
    BOOST_TEST(x.find(title) != std::string::npos, title);
  const std::string& u = figure(figs, "eval_inputs.svg").svg;
  BOOST_TEST(u.find("plant input u(k)") != std::string::npos);
  BOOST_TEST(u.find("U = [-5, 5] (plant-input bound)") != std::string::npos);
  BOOST_TEST(u.find("V = [-5, 5] (outer-signal bound)") != std::string::npos);
  const std::string& w = figure(figs, "eval_disturbance.svg").svg;
  for (const char* title : {">w1(k)<", ">w2(k)<", ">e_u(k) = u_a(k) − k_g r(k)<"}) BOOST_TEST(w.find(title) != std::string::npos, title);
  BOOST_TEST(w.find("W_l1 used (the experiment&#39;s box)") != std::string::npos);
  BOOST_TEST(w.find("random estimate: its worst run") != std::string::npos);
  BOOST_TEST(figure(figs, "eval_disturbance.svg").caption.find("Not run here: the adversarial search") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(estimates_are_drawn_only_when_the_replay_gives_the_recorded_run) {
  const auto figs = io::evaluation_figures(data().evaluation());
  const io::Figure& est = figure(figs, "eval_estimates.svg");
  for (const char* title : {"θ̂1(k)", "θ̂2(k)", "ξ̂(k)"}) BOOST_TEST(est.svg.find(title) != std::string::npos, title);
  BOOST_TEST(est.caption.find("Not drawn") == std::string::npos);
  BOOST_TEST(est.svg.find(">RMPC-L1<") != std::string::npos);
  // A run whose recorded reference differs from the one it was run with cannot be replayed.
  Data d = data();
  for (auto& [k, run] : d.runs)
    if (k == ControllerKind::L1ac) run.v[3] += 1e-3;
  const auto changed = io::evaluation_figures(d.evaluation());
  const io::Figure& e2 = figure(changed, "eval_estimates.svg");
  BOOST_TEST(e2.caption.find("Not drawn (the replay did not reproduce the run): L1AC.") != std::string::npos, e2.caption);
  BOOST_TEST(e2.svg.find(">L1AC<") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(log_scale_places_larger_final_errors_higher) {
  const auto figs = io::evaluation_figures(data().evaluation());
  const io::Figure& fe = figure(figs, "eval_final_error.svg");
  const std::string& svg = fe.svg;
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
  BOOST_TEST(fe.caption.find("below 1e-16") != std::string::npos);
  BOOST_TEST(svg.find("1e-16") != std::string::npos);
  BOOST_TEST(line_y(svg, "fe-min-LQR") > line_y(svg, "fe-min-RMPC-L1"));
}

BOOST_AUTO_TEST_CASE(a_controller_with_one_final_error_gets_one_label) {
  Data d = data();
  for (eval::ControllerSweep& cs : d.sweep.controllers)
    for (eval::PointOutcome& p : cs.points) {
      if (cs.kind == ControllerKind::Mpc && p.feasible) p.final_error = 0.125;
      if (cs.kind == ControllerKind::Lqr && p.feasible) p.final_error = std::max(p.final_error, 1e-3);  // none clamped
    }
  const auto figs = io::evaluation_figures(d.evaluation());
  const io::Figure& fe = figure(figs, "eval_final_error.svg");
  BOOST_TEST(count(fe.svg, ">all 0.125<") == 1u);
  BOOST_TEST(count(fe.svg, ">all ") == 1u);
  // The other six: a max and a min label each.
  const std::regex max_re(">max [0-9]"), min_re(">min [0-9]");
  BOOST_TEST(std::distance(std::sregex_iterator(fe.svg.begin(), fe.svg.end(), max_re), std::sregex_iterator()) == 6);
  BOOST_TEST(std::distance(std::sregex_iterator(fe.svg.begin(), fe.svg.end(), min_re), std::sregex_iterator()) == 6);
  // Nothing clamped: the caption does not talk about a floor ("0 of the … values").
  BOOST_TEST(fe.caption.find("below") == std::string::npos, fe.caption);
  BOOST_TEST(fe.svg.find("floor") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(page_sections_in_order_in_both_formats) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string html = io::report_html(e, figs), md = io::report_markdown(e, figs);
  BOOST_TEST(out_of_order(html, {"<h1>", "id=\"verdict\"", "id=\"contents\"", "<h2 id=\"problem\">", "<h2 id=\"bounds\">",
                                 "<h2 id=\"disturbance\">", "<h2 id=\"sets\">", "<h2 id=\"comparison\">", "<h2 id=\"sublevel\">",
                                 "<h2 id=\"validation\">", "<h2 id=\"trajectories\">", "<h2 id=\"figures\">",
                                 "<figure id=\"fig-eval_trajectories\">", "<figure id=\"fig-eval_estimates\">",
                                 "<h2 id=\"timings\">", "<h2 id=\"checks\">", "<details class=\"checks\""}) == "");
  BOOST_TEST(out_of_order(md, {"# tubecert reproduce: reference", "**Verdict: FAIL.**", "**Contents:**",
                               "## The problem at a glance", "## Bounds of the l1 adaptive layer",
                               "## Disturbance sets W, W\\_l1 and E\\_u", "## Tube sets and their certificates",
                               "## Controller comparison over the grid", "## Cost sublevel sets", "## Validation",
                               "## Runs from trajectory\\_x0", "## Figures", "### Figure 1: Trajectories in the state plane",
                               "### Figure 11: ", "## Sweep and timings", "## All checks"}) == "");
  // The contents link every section and figure (in Markdown: by the headings' anchors).
  for (const char* id : {"problem", "bounds", "disturbance", "sets", "comparison", "sublevel", "validation", "trajectories",
                         "figures", "timings", "checks"})
    BOOST_TEST(html.find(std::string("<a href=\"#") + id + "\">") != std::string::npos, id);
  for (const io::Figure& f : figs)
    BOOST_TEST(html.find("<a href=\"#fig-" + f.file_name.substr(0, f.file_name.size() - 4) + "\">") != std::string::npos);
  BOOST_TEST(md.find("(#runs-from-trajectory_x0)") != std::string::npos);
  BOOST_TEST(md.find("(#all-checks)") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(the_verdict_comes_first_with_the_counts_and_links_to_the_failing_lines) {
  const io::Evaluation e = data().evaluation();
  const std::string html = io::report_html(e, {}), md = io::report_markdown(e, {});
  const std::string box = section(html, "<section id=\"verdict\"", "</section>");
  BOOST_TEST(box.find("class=\"verdict fail\"") != std::string::npos);
  BOOST_TEST(box.find("<div class=\"word\">FAIL</div>") != std::string::npos);
  BOOST_TEST(box.find("3 checks: 1 PASS, 1 FAIL, 1 FINDING.") != std::string::npos);
  // The failure first, then the finding, each linked to its row of the check table.
  BOOST_TEST(out_of_order(box, {"<a href=\"#check-3\">sweep certificates</a>: 3 points fail",
                                "<a href=\"#check-2\">W_l1 estimator: sampled bound</a>"}) == "");
  BOOST_TEST(box.find("#check-1") == std::string::npos);
  BOOST_TEST(html.find("<tr id=\"check-3\" class=\"row-fail\">") != std::string::npos);
  BOOST_TEST(md.find("**Verdict: FAIL.** 3 checks: 1 PASS, 1 FAIL, 1 FINDING.") != std::string::npos);
  BOOST_TEST(md.find("- **FAIL** [sweep certificates](#all-checks): 3 points fail") != std::string::npos);
  // Findings only: FINDING; everything holding: PASS, and nothing listed.
  io::Evaluation f = e;
  f.checks.pop_back();
  BOOST_TEST(io::report_html(f, {}).find("<div class=\"word\">FINDING</div>") != std::string::npos);
  f.checks.pop_back();
  const std::string pass = io::report_html(f, {});
  BOOST_TEST(pass.find("<div class=\"word\">PASS</div>") != std::string::npos);
  BOOST_TEST(section(pass, "<section id=\"verdict\"", "</section>").find("<ul>") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(the_check_table_is_last_collapsed_and_filterable) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string html = io::report_html(e, figs);
  const std::size_t details = html.find("<details class=\"checks\" id=\"checks-table\">");
  BOOST_REQUIRE(details != std::string::npos);
  BOOST_TEST(details > html.rfind("</figure>"));
  BOOST_TEST(html.find("<details", details + 1) == std::string::npos);
  BOOST_TEST(html.find("<summary>Show all 3 checks (1 PASS, 1 FAIL, 1 FINDING)</summary>") != std::string::npos);
  BOOST_TEST(html.find("<input type=\"radio\" name=\"check-filter\" id=\"filter-all\" checked>") != std::string::npos);
  for (const char* s : {"fail", "finding", "pass"})
    BOOST_TEST(html.find(std::string("<input type=\"radio\" name=\"check-filter\" id=\"filter-") + s + "\">") != std::string::npos);
  // The filter is CSS: choosing FAIL hides the rows that passed and the findings.
  BOOST_TEST(html.find("#filter-fail:checked ~ .scroll tr.row-pass, #filter-fail:checked ~ .scroll tr.row-finding") !=
             std::string::npos);
  BOOST_TEST(html.find("<tr id=\"check-1\" class=\"row-pass\"><td class=\"num\">1</td><td class=\"pass\">PASS</td>"
                       "<td>sets rmpc_l1: A_K Z ⊕ W ⊆ Z</td>") != std::string::npos);
  BOOST_TEST(html.find("<td class=\"finding\">FINDING</td><td>W_l1 estimator") != std::string::npos);
  BOOST_TEST(html.find("<td class=\"fail\">FAIL</td><td>sweep certificates") != std::string::npos);
  // Printing expands it.
  BOOST_TEST(html.find("@media print") != std::string::npos);
  BOOST_TEST(html.find("details.checks::details-content { content-visibility: visible; display: block; }") != std::string::npos);
  const std::string md = io::report_markdown(e, figs);
  BOOST_TEST(md.find("| 3 | **FAIL** | sweep certificates |") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(html_is_one_self_contained_file_with_unique_ids_and_links_that_resolve) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string html = io::report_html(e, figs);
  BOOST_TEST(html.rfind("<!DOCTYPE html>", 0) == 0u);
  BOOST_TEST(unbalanced_tags(html, true) == "");
  for (const char* bad : {"src=", "<script", "<link", "<img", "@import", "<iframe"}) BOOST_TEST(html.find(bad) == std::string::npos, bad);
  BOOST_TEST(html.find("<style>") != std::string::npos);
  // "http" only in the SVG namespaces, one per figure.
  BOOST_TEST(count(html, "http") == figs.size());
  BOOST_TEST(count(html, "xmlns=\"http://www.w3.org/2000/svg\"") == figs.size());
  // url(…) only to ids in the page (clip paths), and every id unique in the page.
  const std::regex url_re("url\\(([^)]*)\\)");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), url_re); it != std::sregex_iterator(); ++it)
    BOOST_TEST((*it)[1].str().front() == '#');
  std::map<std::string, int> ids;
  const std::regex id_re(" id=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), id_re); it != std::sregex_iterator(); ++it)
    ++ids[(*it)[1].str()];
  for (const auto& [id, n] : ids) BOOST_TEST(n == 1, id);
  // Every in-page link names an id.
  const std::regex href_re("href=\"#([^\"]*)\"");
  std::size_t links = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), href_re); it != std::sregex_iterator(); ++it, ++links)
    BOOST_TEST(ids.count((*it)[1].str()) == 1u, (*it)[1].str());
  BOOST_TEST(links > figs.size() + 10);
  // Each figure inline once, with one caption (the figcaption; none inside the SVG).
  BOOST_TEST(count(html, "<figcaption>") == figs.size());
  for (std::size_t i = 0; i < figs.size(); ++i) {
    const io::Figure& f = figs[i];
    BOOST_TEST(count(html, f.svg) == 1u, f.file_name);
    const std::string fig = section(html, "<figure id=\"fig-" + f.file_name.substr(0, f.file_name.size() - 4) + "\">", "</figure>");
    BOOST_TEST(fig.find(fmt::format("<figcaption><b>Figure {}. ", i + 1)) != std::string::npos, f.file_name);
    BOOST_TEST(count(fig, "<figcaption>") == 1u, f.file_name);
  }
}

BOOST_AUTO_TEST_CASE(markdown_references_the_figures_by_file_name) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string md = io::report_markdown(e, figs);
  for (const io::Figure& f : figs) {
    BOOST_TEST(md.find("](" + f.file_name + ")") != std::string::npos, f.file_name);
    BOOST_TEST(count(md, "](" + f.file_name + ")") == 1u, f.file_name);
  }
  BOOST_TEST(md.find("<svg") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(tables_carry_every_controller_and_the_planted_numbers) {
  const io::Evaluation e = data().evaluation();
  const auto figs = io::evaluation_figures(e);
  const std::string md = io::report_markdown(e, figs), html = io::report_html(e, figs);
  const std::string md_cs = section(md, "## Controller comparison", "\n## ");
  const std::string html_cs = section(html, "<h2 id=\"comparison\">", "<h2");
  for (ControllerKind k : control::kAllControllers) {
    const std::string n = control::name(k);
    BOOST_TEST(count(md_cs, "\n| " + n + " |") == 2u, n);  // the sets table and the accuracy table
    BOOST_TEST(html_cs.find("<td>" + n + "</td>") != std::string::npos, n);
  }
  // MPC's planted area, in the table of both and in the figure's legend.
  BOOST_TEST(md_cs.find("12.3456") != std::string::npos);
  BOOST_TEST(html_cs.find("12.3456") != std::string::npos);
  BOOST_TEST(figure(figs, "eval_controllable_sets.svg").svg.find("12.3456") != std::string::npos);
  // Its percentage of RMPC-L1's K_H, with two decimals.
  const std::string p = fmt::format("{:.2f} %", 100 * kPlantedArea / *data().metrics.area_K_H_rmpc_l1);
  BOOST_TEST(md_cs.find(p) != std::string::npos, p);
  // r ∉ U: LQR-L1's planted 77; "—" for the controllers without an ℓ1 layer.
  BOOST_TEST(md_cs.find("| LQR-L1 |") != std::string::npos);
  BOOST_TEST(std::regex_search(md_cs, std::regex("\\| LQR-L1 \\|[^\\n]*\\| 77 \\|")));
  BOOST_TEST(std::regex_search(md_cs, std::regex("\\| RMPC \\|[^\\n]*\\| — \\| 0 \\|")));
  // The sublevel table: a row per ζ, a column per controller; RMPC-L1's own set "=", LQR's
  // (off-centre) no mark.
  const std::string md_sub = section(md, "## Cost sublevel sets", "\n## ");
  for (const Rational& z : data().design.problem.sublevels)
    BOOST_TEST(md_sub.find("\n| " + z.get_str() + " |") != std::string::npos, z.get_str());
  BOOST_TEST(count(md_sub, " (100.0 %) = |") == data().design.problem.sublevels.size());
  BOOST_TEST(count(md_sub, " ⊆ |") > 0u);
  // QP count, timings, version and file.
  for (const std::string* page : {&md, &html}) {
    BOOST_TEST(page->find("987654") != std::string::npos);
    BOOST_TEST(page->find("100.125") != std::string::npos);
    BOOST_TEST(page->find("102.875") != std::string::npos);  // the timings' total
    BOOST_TEST(page->find("0.1.0") != std::string::npos);
    BOOST_TEST(page->find("examples/reference.yaml") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(the_problem_bounds_disturbance_and_sets_are_summarised) {
  const io::Evaluation e = data().evaluation();
  const std::string md = io::report_markdown(e, {});
  const std::string problem = section(md, "## The problem at a glance", "\n## ");
  // (Markdown's brackets escaped.)
  for (const char* row : {"| A, b | \\[1 0.5; -0.5 -0.2\\], b = (0.5, 0.5) |", "| X | \\[-5, 5\\] × \\[-2, 2\\] |",
                          "| U, V | \\[-5, 5\\], V = \\[-5, 5\\] |", "| N, H | N = 15, H = 9 |"})
    BOOST_TEST(problem.find(row) != std::string::npos, row);
  BOOST_TEST(problem.find("| W\\_ℓ1 |") != std::string::npos);
  BOOST_TEST(problem.find("| E\\_u |") != std::string::npos);
  const std::string bounds = section(md, "## Bounds of the l1", "\n## ");
  BOOST_TEST(bounds.find(fmt::format("| λ\\_θ = ‖G‖ L\\_θ | {:.6g} | M10 |", data().bounds.lambda_theta)) != std::string::npos);
  const std::string dist = section(md, "## Disturbance sets", "\n## ");
  const auto& ex = data().disturbance.experiment;
  BOOST_TEST(dist.find(fmt::format("| (M21b) experiment | {} | {:.4g} |", ex.runs, ex.inf)) != std::string::npos, dist);
  BOOST_TEST(dist.find("| random estimate | 30 |") != std::string::npos);
  BOOST_TEST(dist.find("| adversarial search") == std::string::npos);  // not run
  const std::string sets = section(md, "## Tube sets", "\n## ");
  for (const design::TubeSets& t : data().sets) {
    const std::size_t n = t.sets.certificates.size();
    BOOST_TEST(sets.find(fmt::format("{0} of {0} hold", n)) != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(columns_and_symbols_are_explained_where_they_appear) {
  const io::Evaluation e = data().evaluation();
  const std::string md = io::report_markdown(e, {});
  const std::string cs = section(md, "## Controller comparison", "\n## ");
  for (const char* term : {"- **feasible**: ", "- **feasible (outer)**: ", "- **area K\\_N,δ**: ", "- **% RL1**: ",
                           "- **r ∉ U**: ", "- **V\\_N**: ", "- **‖x(N)‖**: ", "- **certificate failures**: "})
    BOOST_TEST(cs.find(term) != std::string::npos, term);
  const std::string tr = section(md, "## Runs from trajectory", "\n## ");
  BOOST_TEST(tr.find("N = 15 is the simulation length; H = 9 the MPCs' prediction horizon") != std::string::npos);
  BOOST_TEST(tr.find("- **V\\_N, V\\_N (v)**: ") != std::string::npos);
  BOOST_TEST(section(md, "## Cost sublevel sets", "\n## ").find("- **⊆, ⊇, =**: ") != std::string::npos);
  BOOST_TEST(section(md, "## Bounds of the l1", "\n## ").find("- **tag**: ") != std::string::npos);
  const std::string html = io::report_html(e, {});
  BOOST_TEST(html.find("<dt>feasible (outer)</dt><dd>the same with the outer signal v(k) ∈ V") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(the_trajectory_table_has_every_controller_and_where_each_run_stopped) {
  const io::Evaluation e = data().evaluation();
  const std::string tr = section(io::report_markdown(e, {}), "## Runs from trajectory", "\n## ");
  for (const auto& [k, run] : data().runs) {
    const std::string name = control::name(k);
    std::smatch m;
    BOOST_REQUIRE_MESSAGE(std::regex_search(tr, m, std::regex("\\n\\| " + name + " \\|([^\\n]*)")), name);
    const std::string row = m[1].str();
    BOOST_TEST(row.find(run.feasible ? " yes |" : " **no** |") == 0u, name << ": " << row);
    if (!run.completed)
      BOOST_TEST(row.find(fmt::format("stopped after {} step{}; {} fails at k = {}", run.u.size(), run.u.size() == 1 ? "" : "s",
                                      run.violation->constraint, run.violation->step)) != std::string::npos,
                 name << ": " << row);
    else if (run.feasible && run.feasible_outer)
      BOOST_TEST(row.find("ran all 15 steps |") != std::string::npos, name << ": " << row);
    BOOST_TEST(row.find(control::is_tube(k) ? fmt::format("{0} of {0} hold", run.certificates.size()) : "| — |") !=
                   std::string::npos,
               name << ": " << row);
  }
}

BOOST_AUTO_TEST_CASE(checks_and_validation_are_marked) {
  const io::Evaluation e = data().evaluation();
  const std::string md = io::report_markdown(e, {});
  // RMPC-L1's 25 points outside K_H: FAIL, 20 listed, then the rest counted.
  const std::string val = section(md, "## Validation", "\n## ");
  BOOST_TEST(val.find("| RMPC-L1 | 6000 | 25 | **FAIL** |") != std::string::npos);
  BOOST_TEST(val.find("| RMPC | 5000 | 0 | PASS | 2 |") != std::string::npos);
  BOOST_TEST(val.find("… and 5 more") != std::string::npos);
  BOOST_TEST(val.find("grid points: index (x1, x2)") != std::string::npos);
  const std::int64_t first = data().metrics.validation[1].feasible_outside_K_H.front();
  BOOST_TEST(val.find(fmt::format("#{} ({:.6g}, {:.6g})", first, data().grid.points(first, 0),
                                  data().grid.points(first, 1))) != std::string::npos);
}

BOOST_AUTO_TEST_CASE(volumes_not_areas_in_n_dimensions) {
  Data d = data();
  d.metrics.planar = false;
  const std::string md = io::report_markdown(d.evaluation(), {});
  const std::string cs = section(md, "## Controller comparison", "\n## ");
  BOOST_TEST(cs.find("Volume of X: 40.") != std::string::npos);
  BOOST_TEST(cs.find("| volume K\\_N,δ |") != std::string::npos);
  BOOST_TEST(cs.find("area") == std::string::npos, cs);
  BOOST_TEST(section(md, "## Cost sublevel sets", "\n## ").find("the volume of V\\_δ(ζ)") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(text_from_the_problem_is_escaped) {
  Data d = data();
  d.design.problem.name = "<script>alert(1)</script> & \"co\" | x";
  io::Evaluation e = d.evaluation();
  e.problem_file = "a<b>.yaml";
  e.checks.push_back({"check <b>bold</b>", false, false, "x < y & z"});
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
    BOOST_TEST(f.svg.find("&lt;script&gt;alert(1)") != std::string::npos, f.file_name);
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
  // None of the planar figures, and none of the runs (they have 2 states, not the problem's 3);
  // the final errors are the same in any n (the grid here is 2-D, so there is no 3-D slice to
  // draw either; tests/report draws them for the 3-state example).
  const std::vector<io::Figure> figs = io::evaluation_figures(e);
  BOOST_REQUIRE(figs.size() == 1);
  BOOST_TEST(figs[0].file_name == "eval_final_error.svg");
  // Nothing to draw without the data either.
  io::Evaluation none = data().evaluation();
  none.sweep = nullptr;
  BOOST_TEST(io::evaluation_figures(none).empty());
}

// Writes the page and the figures to a temporary directory (to look at:
// scripts/check_report.sh checks it in a browser and takes a screenshot).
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
