#include "tubecert/io/bounds_report.h"

#include <fmt/format.h>

#include <sstream>

#include "io/json_envelope.h"
#include "io/json_util.h"
#include "io/report_values.h"
#include "io/text_escape.h"

namespace tubecert::io {

namespace {

std::string vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.10g}", i ? ", " : "", v(i));
  return s + "]";
}

std::string mat(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + vec(m.row(i).transpose());
  return s + "]";
}

std::string maybe(const MaybeValue& v) {
  if (v.value) return fmt::format("{:.10g}", *v.value);
  return "undefined (" + v.reason + ")";
}

struct NormRow {
  const char* key;
  const char* label;
  const char* tag;
  const NormEntry* e;
};

std::vector<NormRow> norm_rows(const TheoremBounds& B) {
  return {{"G", "||G|| = ||H (1 - C)||", "M10", &B.G},
          {"C", "||C||", "M17", &B.C},
          {"kgHC", "||k_g H C||", "M12", &B.kgHC},
          {"H_kg_C_minus_1", "||H k_g (C - 1)||", "M18", &B.H_kg_C_minus_1},
          {"H_one_minus_C_kg", "||H (1 - C k_g)||  [circulated form, not used]", "M18", &B.H_one_minus_C_kg},
          {"H_H1", "||H H1||", "M18", &B.H_H1},
          {"H1", "||H1||", "M16", &B.H1}};
}

}  // namespace

std::string bounds_report_text(const Problem& p, const TheoremBounds& B) {
  std::string o;
  auto line = [&](const std::string& s) { o += s + "\n"; };
  line(fmt::format("tubecert bounds — {} ({})", text_escape(p.name),
                   p.source_file.empty() ? "in memory" : text_escape(p.source_file)));
  line("Theorem bounds of the l1 adaptive layer (docs/method.md §2.5). l1 norms are certified upper bounds;");
  line("'+-' is the proven accuracy. All bounds below use the upper bounds.");
  line("");
  line("Model (M3, M4)");
  line(fmt::format("  A_m                 {}", mat(B.A_m)));
  line(fmt::format("  k_g                 {:.12g}   (exact {})", B.k_g, to_exact_string(B.k_g_exact)));
  line(fmt::format("  b_l1 = k_g b        {}", vec(B.b_l1)));
  line(fmt::format("  c0 (M16)            {}   from cbar = {}", vec(B.c0), vec(B.cbar)));
  line("");
  line("Certified l1 norms");
  for (const auto& r : norm_rows(B)) {
    std::string extra;
    if (r.e->noncausal_taps > 0)
      extra = fmt::format("  NON-CAUSAL: {} tap(s) before k=0, two-sided sum", r.e->noncausal_taps);
    line(fmt::format("  {:<48} {:>16.10g}  +- {:.1e}  ({} taps){}  [{}]", r.label, r.e->value, r.e->error,
                     r.e->terms, extra, r.tag));
  }
  line(fmt::format("  tail bound: {}", B.G.tail_bound));
  line("");
  line("Conditions (M2, M10, M11)");
  line(fmt::format("  L_theta             {:.10g}", B.L_theta));
  line(fmt::format("  L_xi                {:.10g}", B.L_xi));
  line(fmt::format("  lambda_theta        {:.10g}   {}", B.lambda_theta,
                   B.lambda_condition_holds ? "< 1: holds" : ">= 1: FAILS"));
  line(fmt::format("  lambda_xi           {:.10g}", B.lambda_xi));
  line(fmt::format("  P (R + I)           {}   Lyapunov residual {:.1e}", mat(B.P), B.lyapunov_residual));
  line(fmt::format("  sigma^2             {:.10g}", B.sigma2));
  line(fmt::format("  lambda_min(P)       {:.10g}", B.lambda_min_P));
  line(fmt::format("  b^T P b             {:.10g}", B.bPb));
  line(fmt::format("  tau                 {:.10g}", B.tau));
  line(fmt::format("  rho_max             {:.10g}", B.rho_max));
  line("");
  line("Constants (M12, M13)");
  line(fmt::format("  ||r||               {:.10g}   (bound on the outer signal V)", B.r_inf));
  line(fmt::format("  ||x_in||            {:.10g}   (from vertex {} of X)", B.x_in, vec(B.x_in_argmax)));
  line(fmt::format("  c1                  {}", maybe(B.c1)));
  line(fmt::format("  c2                  {}", maybe(B.c2)));
  line(fmt::format("  a                   {}", maybe(B.a)));
  line(fmt::format("  4 n a c1^2          {}   Assumption A2 {}", maybe(B.assumption2_lhs),
                   B.assumption2_holds ? "holds" : "FAILS"));
  line(fmt::format("  gamma0*             {}", maybe(B.gamma0_star)));
  line(fmt::format("  gamma0 (used)       {}{}", maybe(B.gamma0),
                   B.gamma0.value && !B.gamma0.reason.empty() ? "   NOTE: " + B.gamma0.reason : ""));
  line("");
  line("Bounds (M14, M15, M17)");
  line(fmt::format("  ||x~|| <= gamma0    {}   (M14)", maybe(B.gamma0)));
  line(fmt::format("  ||x^|| <=           {}   (M15)", maybe(B.xhat_bound)));
  line(fmt::format("  gamma1              {}", maybe(B.gamma1)));
  line(fmt::format("  gamma2              {}{}", maybe(B.gamma2),
                   B.gamma2.value && !B.gamma2.reason.empty() ? "   NOTE: " + B.gamma2.reason : ""));
  line("");
  const auto& M = B.modeling_error;
  line("Modeling-error bound ||x_id - x|| (M18), term by term");
  line(fmt::format("  ||k_g H (C-1)|| ||r||       {}", maybe(M.reference_term)));
  line(fmt::format("  ||H H1|| gamma0             {}", maybe(M.h_h1_term)));
  line(fmt::format("  lambda_theta (||x^||+gamma0) {}", maybe(M.lambda_term)));
  line(fmt::format("  lambda_xi                   {}", maybe(M.xi_term)));
  line(fmt::format("  total                       {}", maybe(M.total)));
  line(fmt::format("  (circulated form ||H (1 - C k_g)|| ||r|| = {} — a different, larger quantity; not used)",
                   maybe(M.alternative_reference_term)));
  line("");
  line("LQR (u = K x) and Riccati solutions");
  line(fmt::format("  (A_m, b):     K = {}   P = {}   residual {:.1e}", mat(B.lqr.K), mat(B.lqr.P), B.lqr.residual));
  line(fmt::format("  (A_m, b_l1):  K = {}   P = {}   residual {:.1e}", mat(B.lqr_l1.K), mat(B.lqr_l1.P),
                   B.lqr_l1.residual));
  if (!B.sensitivity.empty()) {
    line("");
    line("Sensitivity to the Lyapunov design matrix (R -> s R)");
    line(fmt::format("  {:>8} {:>14} {:>14} {:>16} {:>16}", "s", "sigma^2", "tau", "gamma0*", "(M18) total"));
    for (const auto& r : B.sensitivity)
      line(fmt::format("  {:>8g} {:>14.6g} {:>14.6g} {:>16} {:>16}", r.scale, r.sigma2, r.tau,
                       r.gamma0_star.value ? fmt::format("{:.6g}", *r.gamma0_star.value) : "undefined",
                       r.modeling_error_total.value ? fmt::format("{:.6g}", *r.modeling_error_total.value)
                                                    : "undefined"));
  }
  line("");
  line("These bounds are rigorous but conservative; `tubecert disturbance` estimates W_l1 by simulation.");
  return o;
}

nlohmann::json bounds_report_value(const Problem& p, const TheoremBounds& B) {
  using nlohmann::json;
  json j;
  put_envelope(j, "bounds", p);
  j["A_m"] = to_json_matrix(B.A_m);
  j["k_g"] = B.k_g;
  j["k_g_exact"] = to_exact_string(B.k_g_exact);
  j["b_l1"] = to_json_vector(B.b_l1);
  j["c0"] = to_json_vector(B.c0);
  j["cbar"] = to_json_vector(B.cbar);
  json norms, errors, details;
  for (const auto& r : norm_rows(B)) {
    norms[r.key] = r.e->value;
    errors[r.key] = r.e->error;
    details[r.key] = {{"terms", r.e->terms}, {"noncausal_taps", r.e->noncausal_taps},
                      {"tail_bound", r.e->tail_bound}, {"tag", r.tag}};
  }
  j["l1_norms"] = norms;
  j["l1_norm_errors"] = errors;
  j["l1_norm_details"] = details;
  j["H1_noncausal"] = B.H1.noncausal_taps > 0;
  j["H1_noncausal_taps"] = B.H1.noncausal_taps;
  j["L_theta"] = B.L_theta;
  j["L_xi"] = B.L_xi;
  j["lambda_theta"] = B.lambda_theta;
  j["lambda_theta_condition_holds"] = B.lambda_condition_holds;
  j["lambda_xi"] = B.lambda_xi;
  j["P"] = to_json_matrix(B.P);
  j["lyapunov_residual"] = B.lyapunov_residual;
  j["sigma2"] = B.sigma2;
  j["lambda_min_P"] = B.lambda_min_P;
  j["bPb"] = B.bPb;
  j["tau"] = B.tau;
  j["rho_max"] = B.rho_max;
  j["r_inf"] = B.r_inf;
  j["x_in"] = B.x_in;
  j["x_in_argmax"] = to_json_vector(B.x_in_argmax);
  put_maybe(j, "c1", B.c1.value, B.c1.reason);
  put_maybe(j, "c2", B.c2.value, B.c2.reason);
  put_maybe(j, "a", B.a.value, B.a.reason);
  put_maybe(j, "assumption2_lhs", B.assumption2_lhs.value, B.assumption2_lhs.reason);
  j["assumption2_holds"] = B.assumption2_holds;
  put_maybe(j, "gamma0_star", B.gamma0_star.value, B.gamma0_star.reason);
  put_maybe(j, "gamma0", B.gamma0.value, B.gamma0.reason);
  put_maybe(j, "xhat_bound", B.xhat_bound.value, B.xhat_bound.reason);
  put_maybe(j, "gamma1", B.gamma1.value, B.gamma1.reason);
  put_maybe(j, "gamma2", B.gamma2.value, B.gamma2.reason);
  const auto& M = B.modeling_error;
  json m;
  put_maybe(m, "reference_term", M.reference_term.value, M.reference_term.reason);
  put_maybe(m, "H_H1_term", M.h_h1_term.value, M.h_h1_term.reason);
  put_maybe(m, "lambda_theta_term", M.lambda_term.value, M.lambda_term.reason);
  put_maybe(m, "lambda_xi_term", M.xi_term.value, M.xi_term.reason);
  put_maybe(m, "total", M.total.value, M.total.reason);
  put_maybe(m, "alternative_reference_term_H_one_minus_C_kg", M.alternative_reference_term.value,
            M.alternative_reference_term.reason);
  j["modeling_error_bound"] = m;
  j["lqr"] = {{"K", to_json_matrix(B.lqr.K)}, {"P", to_json_matrix(B.lqr.P)}, {"residual", B.lqr.residual}};
  j["lqr_l1"] = {{"K", to_json_matrix(B.lqr_l1.K)}, {"P", to_json_matrix(B.lqr_l1.P)},
                 {"residual", B.lqr_l1.residual}};
  json sens = json::array();
  for (const auto& r : B.sensitivity) {
    json row{{"scale", r.scale}, {"sigma2", r.sigma2}, {"tau", r.tau}};
    put_maybe(row, "gamma0_star", r.gamma0_star.value, r.gamma0_star.reason);
    put_maybe(row, "modeling_error_total", r.modeling_error_total.value, r.modeling_error_total.reason);
    sens.push_back(row);
  }
  j["lyapunov_sensitivity"] = sens;
  return j;
}

std::string bounds_report_json(const Problem& p, const TheoremBounds& B, int indent) {
  return dump_json(bounds_report_value(p, B), indent);
}

}  // namespace tubecert::io
