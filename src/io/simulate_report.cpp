// The closed-loop report (include/tubecert/io/simulate_report.h).
#include "tubecert/io/simulate_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/report_values.h"
#include "io/report_figures.h"
#include "io/svg_plot.h"
#include "io/text_escape.h"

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
                     {"margin_exact", c.margin_exact},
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
  return dump_json(j, indent);
}

nlohmann::json simulate_report_value(const Problem& problem, const std::vector<NamedRun>& runs,
                                     const std::vector<UnavailableController>& unavailable) {
  json j;
  put_envelope(j, "simulate", problem);
  json all = json::object();
  for (const auto& [k, r] : runs) {
    json one = run_json(r);
    one["controller"] = control::name(k);
    all[control::name(k)] = std::move(one);
  }
  j["controllers"] = std::move(all);
  json why = json::object();
  for (const auto& [k, reason] : unavailable) why[control::name(k)] = reason;
  j["unavailable"] = std::move(why);
  return j;
}

std::string simulate_report_json(const Problem& problem, const std::vector<NamedRun>& runs,
                                 const std::vector<UnavailableController>& unavailable, int indent) {
  return dump_json(simulate_report_value(problem, runs, unavailable), indent);
}

std::vector<UnavailableController> unavailable_controllers(const control::ControllerSuite& suite) {
  std::vector<UnavailableController> out;
  for (control::ControllerKind k : control::kAllControllers)
    if (!suite.available(k)) out.emplace_back(k, suite.unavailable_reason(k));
  return out;
}

std::string simulate_report_text(const design::Design& d, const std::vector<NamedRun>& runs) {
  const Problem& p = d.problem;
  std::string t = fmt::format("tubecert simulate: {} ({}), N = {}, true theta = {}, xi = {}\n", text_escape(p.name),
                              text_escape(p.source_file),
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
    t += fmt::format("\n{} trajectory certificates (exact; margin = worst over the steps, at step k{}):\n",
                     control::name(k),
                     std::any_of(r.certificates.begin(), r.certificates.end(),
                                 [](const sim::RunCertificate& c) { return !c.margin_exact; })
                         ? "; ~ an estimate of the l1 distance to Z's boundary"
                         : "");
    for (const sim::RunCertificate& c : r.certificates) {
      t += fmt::format("  [{}] {:<22} ", c.holds ? " ok " : "FAIL", c.name);
      // "~": the margin is the certified filter's estimate (the verdict is exact either way).
      t += c.evaluations ? fmt::format("margin {}{:>11.4g} at k = {:<3} ({})", c.margin_exact ? " " : "~", c.margin,
                                       c.step, c.where)
                         : std::string("not evaluated");
      if (c.premise_failed_steps)
        t += fmt::format("; premise w(k) in W failed at {} step(s), not counted", c.premise_failed_steps);
      t += "\n";
    }
  }
  return t;
}

// ---- SVG ------------------------------------------------------------------------------------

std::string simulate_figure_svg(const design::Design& d, const design::ModelSets& sets,
                                const std::vector<NamedRun>& runs) {
  return figures::trajectory_plane_svg(d, sets, runs, fmt::format("{}: closed-loop trajectories from x0", d.problem.name),
                                       true, figures::trajectory_plane_caption(d, runs, true));
}

}  // namespace tubecert::io
