// The closed-loop report (include/tubecert/io/simulate_report.h).
#include "tubecert/io/simulate_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json_util.h"

namespace tubecert::io {
namespace {

using nlohmann::json;

json violation_json(const std::optional<sim::Violation>& v) {
  if (!v) return nullptr;
  return {{"step", v->step}, {"constraint", v->constraint}, {"amount", v->amount}, {"detail", v->detail}};
}

json run_json(const sim::ClosedLoopRun& r) {
  json j;
  j["x0"] = to_json_vector(r.x0);
  j["completed"] = r.completed;
  j["feasible"] = r.feasible;
  j["feasible_outer"] = r.feasible_outer;
  j["violation"] = violation_json(r.violation);
  j["violation_outer"] = violation_json(r.violation_outer);
  if (r.completed)
    j["final_error"] = r.final_error;
  else
    j["final_error"] = nullptr;
  j["cost"] = r.cost;
  j["cost_outer"] = r.cost_outer;
  json steps = json::array();
  for (const sim::StepRecord& s : r.steps) {
    json st;
    st["k"] = s.k;
    st["x"] = to_json_vector(s.x);
    st["u"] = s.u;
    st["v"] = s.v;
    st["x0_star"] = s.has_plan ? to_json_vector(s.x0_star) : json(nullptr);
    st["qp_status"] = s.qp_status.empty() ? json(nullptr) : json(s.qp_status);
    st["qp_iterations"] = s.qp_iterations;
    st["w"] = s.w.size() ? to_json_vector(s.w) : json(nullptr);
    steps.push_back(st);
  }
  j["steps"] = steps;
  json xs = json::array();
  for (const Eigen::VectorXd& x : r.x) xs.push_back(to_json_vector(x));
  j["x"] = xs;
  json certs = json::array();
  for (const sim::RunCertificate& c : r.certificates)
    certs.push_back({{"name", c.name},
                     {"holds", c.holds},
                     {"margin", c.evaluations ? json(c.margin) : json(nullptr)},
                     {"step", c.step},
                     {"where", c.where},
                     {"evaluations", c.evaluations},
                     {"premise_failed_steps", c.premise_failed_steps}});
  j["certificates"] = certs;
  j["all_certificates_hold"] = r.all_certificates_hold();
  return j;
}

std::string vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.4g}", i ? ", " : "", v(i));
  return s + "]";
}

}  // namespace

std::string simulate_run_json(control::ControllerKind kind, const sim::ClosedLoopRun& run, int indent) {
  json j = run_json(run);
  j["controller"] = control::name(kind);
  return j.dump(indent);
}

std::string simulate_runs_json(const std::vector<NamedRun>& runs, int indent) {
  json all = json::object();
  for (const auto& [k, r] : runs) {
    json j = run_json(r);
    j["controller"] = control::name(k);
    all[control::name(k)] = j;
  }
  return json{{"controllers", all}}.dump(indent);
}

std::string simulate_report_text(const design::Design& d, const std::vector<NamedRun>& runs) {
  const Problem& p = d.problem;
  std::string t = fmt::format("tubecert simulate: {} ({}), N = {}, true theta = {}, xi = {}\n", p.name, p.source_file,
                              p.N, vec(to_double(p.theta_true)), to_double(p.xi_true));
  if (!runs.empty()) t += fmt::format("x0 = {}\n", vec(runs.front().second.x0));
  t += fmt::format("\n{:<8} {:>8} {:>8} {:>12} {:>12} {:>12} {:>6}  {}\n", "", "feasible", "(v in V)", "final |x(N)|",
                   "cost V_N", "cost (v)", "QPs", "why not / certificates");
  for (const auto& [k, r] : runs) {
    int qps = 0;
    for (const sim::StepRecord& s : r.steps) qps += s.qp_status.empty() ? 0 : 1;
    std::string why;
    if (r.violation)
      why = fmt::format("step {}: {}{}", r.violation->step, r.violation->constraint,
                        r.violation->constraint == "QP" ? " " + r.violation->detail
                                                        : fmt::format(" violated by {:.3g}", r.violation->amount));
    else if (r.violation_outer)
      why = fmt::format("outer: step {}: {} violated by {:.3g}", r.violation_outer->step, r.violation_outer->constraint,
                        r.violation_outer->amount);
    if (!r.certificates.empty()) {
      int fails = 0;
      for (const auto& c : r.certificates) fails += c.holds ? 0 : 1;
      why += (why.empty() ? "" : "; ") + (fails ? fmt::format("{} CERTIFICATE(S) FAIL", fails)
                                                : fmt::format("{} certificates hold", r.certificates.size()));
    }
    t += fmt::format("{:<8} {:>8} {:>8} {:>12} {:>12.5g} {:>12.5g} {:>6}  {}\n", control::name(k),
                     r.feasible ? "yes" : "no", r.feasible_outer ? "yes" : "no",
                     r.completed ? fmt::format("{:.4g}", r.final_error) : "-", r.cost, r.cost_outer, qps, why);
  }
  for (const auto& [k, r] : runs) {
    if (r.certificates.empty()) continue;
    t += fmt::format("\n{} trajectory certificates (exact; margin = worst over the steps, at step k):\n", control::name(k));
    for (const sim::RunCertificate& c : r.certificates) {
      t += fmt::format("  [{}] {:<22} ", c.holds ? " ok " : "FAIL", c.name);
      t += c.evaluations ? fmt::format("margin {:>11.4g} at k = {:<3} ({})", c.margin, c.step, c.where)
                         : std::string("not evaluated");
      if (c.premise_failed_steps)
        t += fmt::format("; premise w(k) in W failed at {} step(s), not counted", c.premise_failed_steps);
      t += "\n";
    }
  }
  return t;
}

// ---- SVG ------------------------------------------------------------------------------------

namespace {

const char* kColours[7] = {"#1f77b4", "#ff7f0e", "#d62728", "#9467bd", "#8c564b", "#17becf", "#2ca02c"};

struct Frame {
  double x0, y0, w, h;          // pixel box
  double xlo, xhi, ylo, yhi;    // data box
  double px(double x) const { return x0 + (x - xlo) / (xhi - xlo) * w; }
  double py(double y) const { return y0 + (yhi - y) / (yhi - ylo) * h; }
};

double tick_step(double range) {
  const double raw = range / 6;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

void axes(std::ostringstream& o, const Frame& f, const std::string& title) {
  o << fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"white\" stroke=\"#444\"/>\n",
                   f.x0, f.y0, f.w, f.h);
  const double sx = tick_step(f.xhi - f.xlo), sy = tick_step(f.yhi - f.ylo);
  for (double x = std::ceil(f.xlo / sx) * sx; x <= f.xhi + 1e-12; x += sx) {
    o << fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#eee\"/>\n", f.px(x),
                     f.y0, f.y0 + f.h);
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"11\">{:g}</text>\n", f.px(x),
                     f.y0 + f.h + 14, std::abs(x) < 1e-12 ? 0.0 : x);
  }
  for (double y = std::ceil(f.ylo / sy) * sy; y <= f.yhi + 1e-12; y += sy) {
    o << fmt::format("<line x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#eee\"/>\n", f.x0,
                     f.x0 + f.w, f.py(y));
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\" font-size=\"11\">{:g}</text>\n", f.x0 - 4,
                     f.py(y) + 4, std::abs(y) < 1e-12 ? 0.0 : y);
  }
  o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"12\">x1</text>\n", f.x0 + f.w / 2,
                   f.y0 + f.h + 30);
  o << fmt::format("<text x=\"{0:.1f}\" y=\"{1:.1f}\" text-anchor=\"middle\" font-size=\"12\" "
                   "transform=\"rotate(-90 {0:.1f} {1:.1f})\">x2</text>\n",
                   f.x0 - 34, f.y0 + f.h / 2);
  o << fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"13\" font-weight=\"bold\">{}</text>\n", f.x0, f.y0 - 8,
                   title);
}

void polygon(std::ostringstream& o, const Frame& f, const Eigen::MatrixXd& V, const Eigen::Vector2d& shift,
             const std::string& style) {
  o << "<polygon points=\"";
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    o << fmt::format("{}{:.2f},{:.2f}", i ? " " : "", f.px(V(i, 0) + shift(0)), f.py(V(i, 1) + shift(1)));
  o << "\" " << style << "/>\n";
}

void panel(std::ostringstream& o, const Frame& f, const design::Design& d, const std::vector<design::TubeSets>& sets,
           const std::vector<NamedRun>& runs, const std::string& title, bool tubes) {
  axes(o, f, title);
  o << fmt::format("<clipPath id=\"c{0:.0f}\"><rect x=\"{0:.1f}\" y=\"{1:.1f}\" width=\"{2:.1f}\" height=\"{3:.1f}\"/></clipPath>\n",
                   f.x0, f.y0, f.w, f.h);
  o << fmt::format("<g clip-path=\"url(#c{:.0f})\">\n", f.x0);
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  polygon(o, f, d.rmpc.X.vertices_double(), zero, "fill=\"none\" stroke=\"#222\" stroke-width=\"1.5\"");
  polygon(o, f, sets[0].sets.X_bar.vertices_double(), zero,
          "fill=\"none\" stroke=\"#d62728\" stroke-dasharray=\"6 3\" stroke-width=\"1\"");
  polygon(o, f, sets[1].sets.X_bar.vertices_double(), zero,
          "fill=\"none\" stroke=\"#2ca02c\" stroke-dasharray=\"6 3\" stroke-width=\"1\"");
  for (const auto& [k, r] : runs) {
    const std::string colour = kColours[static_cast<int>(k)];
    if (tubes && control::is_tube(k)) {
      const Eigen::MatrixXd Z = sets[control::has_l1_layer(k) ? 1 : 0].sets.Z.vertices_double();
      for (const sim::StepRecord& s : r.steps)
        if (s.has_plan)
          polygon(o, f, Z, s.x0_star.head<2>(),
                  fmt::format("fill=\"{0}\" fill-opacity=\"0.12\" stroke=\"{0}\" stroke-opacity=\"0.5\" stroke-width=\"0.7\"", colour));
    }
    o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.6\" points=\"";
    for (std::size_t i = 0; i < r.x.size(); ++i) o << fmt::format("{}{:.2f},{:.2f}", i ? " " : "", f.px(r.x[i](0)), f.py(r.x[i](1)));
    o << "\"/>\n";
    for (const Eigen::VectorXd& x : r.x)
      o << fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2\" fill=\"{}\"/>\n", f.px(x(0)), f.py(x(1)), colour);
  }
  o << fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"3\" fill=\"none\" stroke=\"black\"/>\n", f.px(0), f.py(0));
  o << "</g>\n";
}

}  // namespace

std::string simulate_figure_svg(const design::Design& d, const std::vector<design::TubeSets>& sets,
                                const std::vector<NamedRun>& runs) {
  const Eigen::MatrixXd XV = d.rmpc.X.vertices_double();
  double xlo = XV.col(0).minCoeff(), xhi = XV.col(0).maxCoeff(), ylo = XV.col(1).minCoeff(), yhi = XV.col(1).maxCoeff();
  const double px = 0.05 * (xhi - xlo), py = 0.05 * (yhi - ylo);
  const double main_w = 520, main_h = main_w * (yhi - ylo + 2 * py) / (xhi - xlo + 2 * px);
  const Frame big{60, 40, main_w, main_h, xlo - px, xhi + px, ylo - py, yhi + py};
  // Zoom: the last third of every completed trajectory, around the origin.
  double r = 0;
  for (const auto& [k, run] : runs)
    if (run.completed)
      for (std::size_t i = run.x.size() * 2 / 3; i < run.x.size(); ++i) r = std::max(r, run.x[i].head<2>().lpNorm<Eigen::Infinity>());
  r = std::clamp(1.3 * r, 1e-3, 0.25 * (xhi - xlo));
  const Frame zoom{big.x0 + big.w + 70, 40, 300, 300, -r, r, -r, r};
  const double W = zoom.x0 + zoom.w + 30, H = std::max(big.h, zoom.h) + 40 + 60 + 22.0 * 4;
  std::ostringstream o;
  o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} "
                   "{1:.0f}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
                   W, H);
  panel(o, big, d, sets, runs, fmt::format("{}: closed-loop trajectories from x0", d.problem.name), true);
  panel(o, zoom, d, sets, runs, "zoom near the origin (tubes not drawn)", false);
  // Legend and caption.
  double ly = std::max(big.h, zoom.h) + 40 + 50;
  double lx = 60;
  for (const auto& [k, run] : runs) {
    o << fmt::format("<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"{}\" stroke-width=\"3\"/>\n", lx,
                     ly, lx + 22, ly, kColours[static_cast<int>(k)]);
    o << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"12\">{}{}</text>\n", lx + 28, ly + 4, control::name(k),
                     run.feasible ? "" : " (infeasible)");
    lx += 165;
    if (lx > W - 165) lx = 60, ly += 20;
  }
  ly += 24;
  o << fmt::format("<text x=\"60\" y=\"{:.0f}\" font-size=\"11\">Black: X. Dashed: X̄ = X ⊖ Z (red: model (b, W); "
                   "green: (b_l1, W_l1)). Shaded: the tube x̄0*(k) ⊕ Z of RMPC / RMPC-L1 at every step.</text>\n",
                   ly);
  o << fmt::format("<text x=\"60\" y=\"{:.0f}\" font-size=\"11\">Dots: x(k), k = 0..N (N = {}); the circle marks the "
                   "origin. Plant with the true theta, xi.</text>\n",
                   ly + 16, d.problem.N);
  o << "</svg>\n";
  return o.str();
}

}  // namespace tubecert::io
