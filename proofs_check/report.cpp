// Text and JSON output of the proof checker; see proofs_check/report.h.
#include "proofs_check/report.h"
#include "proofs_check/report_value.h"

#include <fmt/core.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/text_escape.h"

namespace tubecert::proofs {

namespace {

using nlohmann::json;

std::string yes_no(bool b) { return b ? "yes" : "no"; }

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.3e}", v);
}

std::string maybe(const std::optional<double>& v) { return v ? fmt::format("{:.6g}", *v) : "-"; }

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json maybe_json(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }

std::string where(const ProofsCheckReport& r, int scenario, int step) {
  if (scenario < 0) return "constants";
  std::string label = scenario < static_cast<int>(r.scenario_labels.size()) ? r.scenario_labels[scenario] : "";
  return fmt::format("scenario {} ({}), k = {}", scenario, label, step);
}

// The command line that reruns one scenario: every option that changes the scenario set or
// the quantities is spelled out (scenario ids are positions in the product set).
std::string reproduce(const ProofsCheckReport& r, int scenario) {
  const ScenarioOptions& o = r.scenario_options;
  std::string s = fmt::format("tubecert proofs-check {} --seed {} --steps {} --random-parameters {} --random-x0 {} "
                              "--random-references {} --max-hold {}",
                              r.problem_file.empty() ? "<problem>" : r.problem_file, r.seed, r.steps,
                              o.random_parameters, o.random_initial_states, o.random_references, o.max_hold);
  if (r.gamma0_given) s += fmt::format(" --gamma0 {:.17g}", *r.gamma0_given);
  if (!o.policies.empty()) s += " (with the same reference policies)";
  return s + fmt::format(" --scenario {}", scenario);
}

}  // namespace

std::string proofs_report_text(const ProofsCheckReport& r) {
  const AnalysisQuantities& q = r.quantities;
  const Premises& pr = q.premises;
  std::string s;
  s += fmt::format("tubecert proofs-check: {}{}\n", io::text_escape(r.problem_name),
                   r.problem_file.empty() ? "" : " (" + io::text_escape(r.problem_file) + ")");
  s += fmt::format("seed {}; {} of {} scenarios run, {} transitions each (bounds at k = 0..{})\n", r.seed,
                   r.scenarios_run, r.scenarios_total, r.steps, r.steps);
  s += fmt::format("premises: lambda_theta < 1 (M10): {} (lambda_theta = {:.6g}); Assumption A2 (M13): {}; "
                   "gamma0 >= gamma0*: {}; C strictly proper: {}\n",
                   yes_no(pr.lambda_condition), q.lambda_theta, yes_no(pr.assumption2), yes_no(pr.gamma0_admissible),
                   yes_no(pr.c_strictly_proper));
  s += fmt::format("quantities: gamma0 = {} ({}), gamma0* = {}, alpha = {}, mu = {:.6g}{}, tau = {:.6g}, "
                   "rho_max = {:.6g}\n",
                   maybe(q.gamma0), q.gamma0_source, maybe(q.gamma0_star), maybe(q.alpha), q.mu,
                   q.mu_from_gamma0 ? "" : " (2/lambda_min(P): no gamma0)", q.tau, q.rho_max);
  s += fmt::format("bounds: (M15) {}, x_ref {}, gamma1 {}, gamma2 {}, (M18) {}\n", maybe(q.xhat_bound),
                   maybe(q.x_ref_bound), maybe(q.gamma1), maybe(q.gamma2), maybe(q.modeling_error_bound));
  if (!r.checks.empty())
    s += fmt::format("tolerances: identity_rel_tol = {:g}, inequality_rel_tol = {:g} (relative to each "
                     "evaluation's scale)\n",
                     r.checks[static_cast<int>(CheckId::kPredictorErrorRecursion)].tolerance,
                     r.checks[static_cast<int>(CheckId::kLemma1)].tolerance);
  if (r.nonfinite_runs > 0) s += fmt::format("WARNING: {} run(s) produced non-finite values\n", r.nonfinite_runs);
  s += "\n";
  s += fmt::format("{:<31} {:<19} {:<7} {:>9} {:>11} {:>11} {:>10} {:>10}\n", "check", "tag", "premise", "evals",
                   "min slack", "min rel", "tightness", "violations");
  for (const CheckResult& c : r.checks) {
    const bool any = c.evaluations > 0;
    s += fmt::format("{:<31} {:<19} {:<7} {:>9} {:>11} {:>11} {:>10} {:>10}\n", c.name, c.tag,
                     yes_no(c.premise_holds), c.evaluations, any ? num(c.min_slack) : "-",
                     any ? num(c.min_rel_slack) : "-", c.tightness ? fmt::format("{:.4f}", *c.tightness) : "-",
                     c.violations);
  }
  s += "\n(min slack = min over evaluations of bound - value; for identities it is -max |residual|. "
       "min rel = slack / scale. tightness = max value / bound.)\n";

  s += "\nnotes:\n";
  for (const CheckResult& c : r.checks) {
    if (!c.evaluable) s += fmt::format("  {}: not evaluated: {}\n", c.name, c.not_evaluated);
    else if (!c.premise_holds) s += fmt::format("  {}: premise does not hold ({}); evaluated anyway\n", c.name, c.premise);
    if (c.evaluations > 0 && c.min_rel_slack_scenario >= 0)
      s += fmt::format("  {}: min rel slack at {}\n", c.name, where(r, c.min_rel_slack_scenario, c.min_rel_slack_step));
    if (c.tightness && c.tightness_scenario >= 0)
      s += fmt::format("  {}: tightness attained at {}\n", c.name, where(r, c.tightness_scenario, c.tightness_step));
  }

  if (r.violations_total > 0) {
    s += "\nviolations:\n";
    for (const CheckResult& c : r.checks) {
      if (c.violations == 0) continue;
      s += fmt::format("  {} [{}]{}: {} violation(s), {} shown\n", c.name, c.tag,
                       c.premise_holds ? "" : " (premise does not hold)", c.violations, c.recorded.size());
      for (const Violation& v : c.recorded) {
        s += fmt::format("    {}: value {} > bound {} (slack {}, rel {})\n", where(r, v.scenario, v.step),
                         num(v.value), num(v.bound), num(v.slack), num(v.rel_slack));
        if (v.scenario >= 0) s += fmt::format("      reproduce: {}\n", reproduce(r, v.scenario));
      }
    }
  }
  s += fmt::format("\nviolations of checks whose premise holds: {} (all checks: {})\n", r.violations_premise_holds,
                   r.violations_total);
  return s;
}

nlohmann::json proofs_report_value(const ProofsCheckReport& r) {
  const AnalysisQuantities& q = r.quantities;
  json j;
  io::put_envelope(j, "proofs-check", r.problem_name, r.problem_file);
  j["violations"] = r.violations_premise_holds;
  j["violations_all_checks"] = r.violations_total;
  j["seed"] = r.seed;
  j["steps"] = r.steps;
  j["scenarios"] = {{"run", r.scenarios_run}, {"total", r.scenarios_total}, {"nonfinite_runs", r.nonfinite_runs}};
  j["premises"] = {{"lambda_condition", q.premises.lambda_condition},
                   {"assumption2", q.premises.assumption2},
                   {"gamma0_admissible", q.premises.gamma0_admissible},
                   {"c_strictly_proper", q.premises.c_strictly_proper}};
  json qs;
  qs["gamma0"] = maybe_json(q.gamma0);
  qs["gamma0_source"] = q.gamma0_source;
  qs["gamma0_star"] = maybe_json(q.gamma0_star);
  qs["alpha"] = maybe_json(q.alpha);
  qs["mu"] = q.mu;
  qs["mu_from_gamma0"] = q.mu_from_gamma0;
  qs["tau"] = q.tau;
  qs["rho_max"] = q.rho_max;
  qs["sigma2"] = q.sigma2;
  qs["bPb"] = q.bPb;
  qs["lambda_min_P"] = q.lambda_min_P;
  qs["P"] = io::to_json_matrix(q.P);
  qs["lambda_theta"] = q.lambda_theta;
  qs["r_inf"] = q.r_inf;
  qs["x_in"] = q.x_in;
  qs["xhat_bound"] = maybe_json(q.xhat_bound);
  qs["x_ref_bound"] = maybe_json(q.x_ref_bound);
  qs["gamma1"] = maybe_json(q.gamma1);
  qs["gamma2"] = maybe_json(q.gamma2);
  qs["modeling_error_bound"] = maybe_json(q.modeling_error_bound);
  j["quantities"] = qs;
  if (!r.checks.empty())
    j["tolerances"] = {{"identity_rel_tol", r.checks[static_cast<int>(CheckId::kPredictorErrorRecursion)].tolerance},
                       {"inequality_rel_tol", r.checks[static_cast<int>(CheckId::kLemma1)].tolerance}};
  else
    j["tolerances"] = nullptr;  // no check was evaluated
  json checks = json::array();
  for (const CheckResult& c : r.checks) {
    json o;
    o["name"] = c.name;
    o["tag"] = c.tag;
    o["statement"] = c.statement;
    o["identity"] = c.identity;
    o["premise_holds"] = c.premise_holds;
    o["premise"] = c.premise;
    o["evaluable"] = c.evaluable;
    o["not_evaluated"] = c.not_evaluated;
    o["tolerance"] = c.tolerance;
    o["evaluations"] = c.evaluations;
    o["min_slack"] = c.evaluations ? finite_or_null(c.min_slack) : json(nullptr);
    o["min_rel_slack"] = c.evaluations ? finite_or_null(c.min_rel_slack) : json(nullptr);
    o["tightness"] = maybe_json(c.tightness);
    if (c.identity) {
      o["max_residual"] = c.max_residual;
      o["max_rel_residual"] = finite_or_null(c.max_rel_residual);
    } else {
      o["max_residual"] = nullptr;
      o["max_rel_residual"] = nullptr;
    }
    o["violations"] = c.violations;
    json vs = json::array();
    for (const Violation& v : c.recorded)
      vs.push_back({{"scenario", v.scenario},
                    {"scenario_label", v.scenario >= 0 && v.scenario < static_cast<int>(r.scenario_labels.size())
                                           ? r.scenario_labels[v.scenario]
                                           : std::string()},
                    {"step", v.step},
                    {"value", finite_or_null(v.value)},
                    {"bound", finite_or_null(v.bound)},
                    {"slack", finite_or_null(v.slack)},
                    {"rel_slack", finite_or_null(v.rel_slack)},
                    {"reproduce", v.scenario >= 0 ? reproduce(r, v.scenario) : std::string()}});
    o["recorded_violations"] = vs;
    o["worst"] = {{"min_rel_slack_scenario", c.min_rel_slack_scenario},
                  {"min_rel_slack_step", c.min_rel_slack_step},
                  {"tightness_scenario", c.tightness_scenario},
                  {"tightness_step", c.tightness_step}};
    checks.push_back(o);
  }
  j["checks"] = checks;
  return j;
}

std::string proofs_report_json(const ProofsCheckReport& r) { return tubecert::io::dump_json(proofs_report_value(r), 2); }

}  // namespace tubecert::proofs
