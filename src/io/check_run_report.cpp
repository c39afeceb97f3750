// The check-run report (include/tubecert/io/check_run_report.h).
#include "tubecert/io/check_run_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/text_escape.h"

namespace tubecert::io {
namespace {

using nlohmann::json;

const char* W_name(const CheckRunReport& r) { return r.model == "rmpc_l1" ? "W_ℓ1" : "W"; }

json violation_json(const std::optional<sim::Violation>& v) {
  if (!v) return nullptr;
  return {{"step", v->step}, {"constraint", v->constraint}, {"amount", v->amount}, {"detail", v->detail}};
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + text_escape(n);
  return s;
}

std::string violation_text(const std::optional<sim::Violation>& v) {
  if (!v) return "yes";
  return fmt::format("no: first at k = {}, {} violated by {:.4g} ({})", v->step, v->constraint, v->amount, v->detail);
}

}  // namespace

std::string recursive_feasibility_text(const CheckRunReport& r) {
  if (!r.result || !r.result->recursive_feasibility.evaluated) return "";
  const sim::RecursiveFeasibility& f = r.result->recursive_feasibility;
  const std::string tube = "the tube MPC of model " + r.model;
  if (!f.x0_in_K_H)
    return fmt::format("x(0) ∉ K_H: {} has no feasible plan at x(0), so recursive feasibility says nothing about this "
                       "start.",
                       tube);
  const std::string keeps = std::string("x ∈ X, v ∈ V") +
                            (r.plant_input_in_tube ? (r.model == "rmpc_l1" ? " and u ∈ U (while e_u ∈ E_u)" : " and u ∈ U")
                                                   : "");
  std::string s = fmt::format(
      "x(0) ∈ K_H: {} has a feasible plan at x(0) and, by recursive feasibility (docs/method.md §3, (M24)), keeps one "
      "at every later step for every disturbance sequence in {}, with {}. ",
      tube, W_name(r), keeps);
  if (f.all_w_in_W)
    s += fmt::format("Every logged w(k) lies in {}: the disturbances of this log are among those covered.", W_name(r));
  else
    s += fmt::format("The logged w(k) at k = {} lies outside {}: this plant showed a disturbance the statement does not "
                     "cover (covered through k = {}).",
                     f.first_w_outside, W_name(r), f.covered_through);
  return s + " (A statement about the tube MPC started at x(0), not about the controller that made the log.)";
}

std::string check_run_report_text(const Problem& p, const CheckRunReport& r) {
  const RunLogFile& f = *r.file;
  const sim::RunLog& log = f.log;
  std::string t = fmt::format("tubecert check-run: {} ({}, {} rows, {} steps, k = {}..{}{}) against model {} ({}) of {} ({})\n",
                              text_escape(r.log_file), f.format, log.rows(), log.steps(), log.k.front(), log.k.back(),
                              f.timestamps ? ", from the timestamps" : "", r.model, r.model_source,
                              text_escape(p.name), text_escape(p.source_file));
  t += "columns: " + join(f.columns);
  if (!f.ignored.empty()) t += "; ignored: " + join(f.ignored);
  t += "\n";
  if (!log.controller.empty()) t += "the log says: controller " + text_escape(log.controller) + "\n";
  if (!r.v_note.empty()) t += r.v_note + "\n";
  if (!r.result) {
    t += "[FAIL] the tube of model " + r.model + " does not fit: " + r.finding + "\n";
    return t + "check-run: FAILED (no tube to certify the log against)\n";
  }
  const sim::CheckRunResult& res = *r.result;
  t += fmt::format("\nexact certificates (margin = worst over the steps, at step k{}):\n",
                   std::any_of(res.certificates.begin(), res.certificates.end(),
                               [](const sim::RunCertificate& c) { return !c.margin_exact; })
                       ? "; ~ an estimate, the verdict is exact"
                       : "");
  int fails = 0;
  for (std::size_t i = 0; i < res.certificates.size(); ++i) {
    const sim::RunCertificate& c = res.certificates[i];
    const sim::CertificateSteps& s = res.certificate_steps[i];
    fails += c.holds ? 0 : 1;
    t += fmt::format("  [{}] {:<22} ", c.holds ? " ok " : "FAIL", c.name);
    t += c.evaluations ? fmt::format("margin {}{:>11.4g} at k = {:<3} ({})", c.margin_exact ? " " : "~", c.margin, c.step,
                                     c.where)
                       : std::string("not evaluated");
    if (!c.holds) t += fmt::format("; fails at {} step(s), first at k = {}", s.failing_steps, s.first_failing_step);
    if (c.premise_failed_steps) {
      const char* premise = c.name == sim::kCertXinX ? "w(k−1) ∈ W" : c.name == sim::kCertTubeClaim ? "w(k) ∈ W" : "e_u(k) ∈ E_u";
      t += fmt::format("; not covered at {} step(s), first k = {} (its premise {} failed)", c.premise_failed_steps,
                       s.first_premise_failed_step, premise);
    }
    t += "\n";
  }
  for (const auto& [name, why] : res.not_checked) t += fmt::format("  [ -- ] {:<22} not checked: {}\n", name, why);
  if (const std::string rf = recursive_feasibility_text(r); !rf.empty()) t += "\nrecursive feasibility: " + rf + "\n";
  t += "\nverdicts: feasible (x ∈ X, u ∈ U at every step): " + violation_text(res.violation) + "\n";
  t += "          feasible (x ∈ X, v ∈ V at every step): " + violation_text(res.violation_outer) + "\n";
  t += fmt::format("cost Σ x'Qx + R u² = {:.6g} (with v: {:.6g})\n", res.cost, res.cost_outer);
  t += fmt::format("check-run {}: {} certificates, {} failed\n", fails ? "FAILED" : "PASSED", res.certificates.size(), fails);
  return t;
}

std::string check_run_report_json(const Problem& p, const CheckRunReport& r, int indent) {
  const RunLogFile& f = *r.file;
  const sim::RunLog& log = f.log;
  json j;
  put_envelope(j, "check-run", p);
  j["log_file"] = r.log_file;
  j["log_format"] = f.format;
  j["model"] = r.model;
  j["model_source"] = r.model_source;
  j["controller"] = log.controller.empty() ? json(nullptr) : json(log.controller);
  j["rows"] = log.rows();
  j["steps"] = log.steps();
  j["first_k"] = log.k.front();
  j["timestamps"] = f.timestamps;
  j["columns"] = f.columns;
  j["ignored_columns"] = f.ignored;
  j["v_note"] = r.v_note.empty() ? json(nullptr) : json(r.v_note);
  j["finding"] = r.result ? json(nullptr) : json(r.finding);
  json certs = json::array(), not_checked = json::array();
  json rf = nullptr;
  if (r.result) {
    const sim::CheckRunResult& res = *r.result;
    for (std::size_t i = 0; i < res.certificates.size(); ++i) {
      const sim::RunCertificate& c = res.certificates[i];
      const sim::CertificateSteps& s = res.certificate_steps[i];
      certs.push_back({{"name", c.name},
                       {"holds", c.holds},
                       {"margin", c.evaluations ? json(c.margin) : json(nullptr)},
                       {"margin_exact", c.margin_exact},
                       {"step", c.step},
                       {"where", c.where},
                       {"evaluations", c.evaluations},
                       {"premise_failed_steps", c.premise_failed_steps},
                       {"first_failing_step", s.first_failing_step >= 0 ? json(s.first_failing_step) : json(nullptr)},
                       {"failing_steps", s.failing_steps},
                       {"first_not_covered_step",
                        s.first_premise_failed_step >= 0 ? json(s.first_premise_failed_step) : json(nullptr)}});
    }
    for (const auto& [name, why] : res.not_checked) not_checked.push_back({{"name", name}, {"reason", why}});
    const sim::RecursiveFeasibility& f2 = res.recursive_feasibility;
    if (f2.evaluated)
      rf = {{"x0_in_K_H", f2.x0_in_K_H},
            {"all_w_in_W", f2.all_w_in_W},
            {"first_w_outside", f2.first_w_outside >= 0 ? json(f2.first_w_outside) : json(nullptr)},
            {"covered_through", f2.covered_through >= 0 ? json(f2.covered_through) : json(nullptr)},
            {"statement", recursive_feasibility_text(r)}};
    j["feasible"] = res.feasible;
    j["feasible_outer"] = res.feasible_outer;
    j["violation"] = violation_json(res.violation);
    j["violation_outer"] = violation_json(res.violation_outer);
    j["cost"] = res.cost;
    j["cost_outer"] = res.cost_outer;
  } else {
    j["feasible"] = nullptr;
    j["feasible_outer"] = nullptr;
    j["violation"] = nullptr;
    j["violation_outer"] = nullptr;
    j["cost"] = nullptr;
    j["cost_outer"] = nullptr;
  }
  j["certificates"] = certs;
  j["not_checked"] = not_checked;
  j["recursive_feasibility"] = rf;
  j["all_certificates_hold"] = r.result && r.result->all_certificates_hold();
  return dump_json(j, indent);
}

std::string check_run_summary(const CheckRunReport& r) {
  const sim::RunLog& log = r.file->log;
  std::string s = fmt::format("{} steps, model {}: ", log.steps(), r.model);
  if (!r.result) return s + "the tube does not fit: " + r.finding;
  const sim::CheckRunResult& res = *r.result;
  std::string failed;
  for (std::size_t i = 0; i < res.certificates.size(); ++i) {
    const sim::RunCertificate& c = res.certificates[i];
    if (c.holds) continue;
    failed += fmt::format("{}{} fails at {} step(s), first at k = {}, worst margin {:.4g} at k = {}", failed.empty() ? "" : "; ",
                          c.name, res.certificate_steps[i].failing_steps, res.certificate_steps[i].first_failing_step,
                          c.margin, c.step);
  }
  if (failed.empty()) return s + fmt::format("all {} certificates hold", res.certificates.size());
  return s + failed;
}

}  // namespace tubecert::io
