// The inequalities of the ℓ1 analysis; see proofs_check/checks.h.
#include "proofs_check/checks.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tubecert/adaptive/bounds.h"
#include "tubecert/problem.h"

namespace tubecert::proofs {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

double inf_norm(const VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

VectorXd phi_of(const VectorXd& x) {
  VectorXd phi(x.size() + 1);
  phi.head(x.size()) = x;
  phi(x.size()) = 1.0;
  return phi;
}

void check_sizes(const AnalysisQuantities& q, const StepData& s) {
  const Eigen::Index n = q.n;
  if (s.x.size() != n || s.x_next.size() != n || s.x_hat.size() != n || s.x_hat_next.size() != n ||
      s.rho_hat.size() != n + 1 || s.rho_hat_next.size() != n + 1 || s.rho.size() != n + 1 ||
      s.rho_hat_unprojected.size() != n + 1)
    throw std::invalid_argument("proofs_check: StepData sizes do not match n = " + std::to_string(n));
}

// ε = ρ̃ᵀφ.
double epsilon(const StepData& s) { return (s.rho_hat - s.rho).dot(phi_of(s.x)); }

// Rounding scales. A squared distance ‖a − c‖² computed from a, c of magnitude M carries an
// absolute error of order eps·‖a − c‖·M, which for small distances dominates ‖a − c‖²
// itself. So every ΔV scale below includes (distance)·(magnitude of what was subtracted).

// Magnitude of the numbers ρ̃(k), ρ̃(k+1) are formed from: ρ̂(k), ρ, the estimates at k+1, and
// the update φ e/(1 + xᵀx), whose e (M5) is a difference of terms of size
// ‖b0‖₁ max(‖x(k+1)‖∞, ‖A_m x(k)‖∞, ‖b‖∞|u_a|) + |ρ̂ᵀφ|.
double rho_magnitude(const AnalysisQuantities& q, const StepData& s) {
  const VectorXd phi = phi_of(s.x);
  const double b0 = q.b.cwiseAbs().sum() / q.b.squaredNorm();
  const double m_e = b0 * std::max({inf_norm(s.x_next), inf_norm(q.A_m * s.x), inf_norm(q.b) * std::abs(s.u_a)}) +
                     std::abs(s.rho_hat.dot(phi));
  return std::max({inf_norm(s.rho_hat), inf_norm(s.rho), inf_norm(s.rho_hat_unprojected), inf_norm(s.rho_hat_next),
                   inf_norm(phi) * m_e / (1.0 + s.x.squaredNorm())});
}

// Magnitude of the numbers x̃(k) = x̂(k) − x(k) and x̃(k+1) are formed from: the states and
// the terms of the recursions (M1), (M8) that produced them (A_m x, A_m x̂, b u_a, b ρ̂ᵀφ,
// b ρᵀφ). Near the origin the states are tiny but the terms are not, and they set the
// rounding of x̃.
double recursion_magnitude(const AnalysisQuantities& q, const StepData& s) {
  const VectorXd phi = phi_of(s.x);
  const double bn = inf_norm(q.b);
  return std::max({inf_norm(s.x), inf_norm(s.x_hat), inf_norm(s.x_next), inf_norm(s.x_hat_next),
                   inf_norm(q.A_m * s.x), inf_norm(q.A_m * s.x_hat), bn * std::abs(s.u_a),
                   bn * std::abs(s.rho_hat.dot(phi)), bn * std::abs(s.rho.dot(phi))});
}

}  // namespace

void CheckOptions::validate() const {
  for (double t : {identity_rel_tol, inequality_rel_tol})
    if (!(t >= 0.0) || !std::isfinite(t))
      throw std::invalid_argument("CheckOptions: tolerances must be finite and non-negative");
  if (max_recorded_violations < 0)
    throw std::invalid_argument("CheckOptions: max_recorded_violations must be non-negative");
}

double Evaluation::rel_slack() const {
  const double s = slack();
  if (scale > 0.0) return s / scale;
  if (s == 0.0) return 0.0;
  return s > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
}

// ---- quantities -------------------------------------------------------------------------

AnalysisQuantities analysis_quantities(const Problem& p, const TheoremBounds& B, std::optional<double> gamma0) {
  AnalysisQuantities q;
  q.n = static_cast<int>(p.n());
  q.A_m = B.A_m;
  q.b = to_double(p.b);
  q.k_g = B.k_g;
  q.R = to_double(p.lyap_R);
  q.P = B.P;
  q.sigma2 = B.sigma2;
  q.bPb = B.bPb;
  q.lambda_min_P = B.lambda_min_P;
  q.tau = B.tau;
  q.rho_max = B.rho_max;
  q.rho_lo.resize(q.n + 1);
  q.rho_hi.resize(q.n + 1);
  for (int i = 0; i < q.n; ++i) {
    q.rho_lo(i) = to_double(p.theta_lo(i));
    q.rho_hi(i) = to_double(p.theta_hi(i));
  }
  q.rho_lo(q.n) = to_double(p.Xi.lo);
  q.rho_hi(q.n) = to_double(p.Xi.hi);

  q.norm_G = B.G.value;
  q.norm_C = B.C.value;
  q.norm_kgHC = B.kgHC.value;
  q.norm_H1 = B.H1.value;
  q.norm_H_H1 = B.H_H1.value;
  q.norm_H_kg_C_minus_1 = B.H_kg_C_minus_1.value;
  q.L_theta = B.L_theta;
  q.L_xi = B.L_xi;
  q.lambda_theta = B.lambda_theta;
  q.lambda_xi = B.lambda_xi;
  q.r_inf = B.r_inf;
  q.x_in = B.x_in;
  q.c1 = B.c1.value;
  q.c2 = B.c2.value;
  q.gamma0_star = B.gamma0_star.value;

  q.premises.lambda_condition = B.lambda_condition_holds;
  q.premises.assumption2 = B.assumption2_holds;
  q.premises.c_strictly_proper = p.filter.strictly_proper();
  if (q.premises.lambda_condition)
    q.x_ref_bound = (q.norm_kgHC * q.r_inf + q.norm_G * q.L_xi + q.x_in) / (1.0 - q.lambda_theta);

  q.mu = 2.0 / q.lambda_min_P;  // Lemma 1 holds for every μ > 0; replaced below when γ0 exists
  q.mu_from_gamma0 = false;
  if (gamma0) {
    if (!(*gamma0 > 0)) throw std::invalid_argument("analysis_quantities: gamma0 must be positive");
    if (q.c1 && q.c2) {
      set_gamma0(q, *gamma0);
      q.gamma0_source = "given";
    } else {
      q.gamma0_source = "given, but c1, c2 do not exist (lambda_theta >= 1): " + B.c1.reason;
    }
  } else if (q.gamma0_star && q.c1 && q.c2) {
    set_gamma0(q, *q.gamma0_star);
    q.gamma0_source = "gamma0*";
  } else {
    q.gamma0_source = "none: " + (B.gamma0_star.reason.empty() ? B.c1.reason : B.gamma0_star.reason);
  }
  return q;
}

void set_gamma0(AnalysisQuantities& q, double g0) {
  // γ0 = 0 is allowed: it is γ0* when Θ × Ξ = {0} (ρ_max = 0, so a = 0 in (M13)). Then
  // ρ̂ ≡ ρ = 0, ε ≡ 0 and x̃ ≡ 0 (M8), and (M14)-(M18) hold at γ0 = 0 itself, not only as the
  // limit γ0 → γ0*; a γ0 = 0 of a problem with uncertainty only makes (M14) fail, as it should.
  if (!(g0 >= 0) || !std::isfinite(g0))
    throw std::invalid_argument("set_gamma0: gamma0 must be finite and non-negative");
  if (!q.c1 || !q.c2 || !(q.lambda_theta < 1.0))
    throw std::invalid_argument("set_gamma0: c1, c2 (lambda_theta < 1) are required");
  const double n = q.n, c1 = *q.c1, c2 = *q.c2, d = 1.0 - q.lambda_theta;
  q.gamma0 = g0;
  q.alpha = 4.0 * n * c1 * c1 * g0 * g0 + 4.0 * n * c2 * c2;  // Lemma 2
  q.mu = 2.0 / (q.lambda_min_P * (1.0 + *q.alpha));
  q.mu_from_gamma0 = true;
  // (M15)
  const double xhat = (q.lambda_theta * g0 + q.norm_G * q.L_xi + q.norm_kgHC * q.r_inf + q.x_in) / d;
  q.xhat_bound = xhat;
  // (M17), with ‖Cθᵀ‖ ≤ ‖C‖ Lθ
  q.gamma1 = q.norm_C * g0 / d;
  q.gamma2 = q.norm_H1 * g0 + q.norm_C * q.L_theta * *q.gamma1;
  // (M18)
  q.modeling_error_bound =
      q.norm_H_kg_C_minus_1 * q.r_inf + q.norm_H_H1 * g0 + q.lambda_theta * (xhat + g0) + q.lambda_xi;
  q.premises.gamma0_admissible =
      q.premises.lambda_condition && q.premises.assumption2 && q.gamma0_star && g0 >= *q.gamma0_star;
}

// ---- identities -------------------------------------------------------------------------

Evaluation predictor_error_recursion(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  const VectorXd phi = phi_of(s.x);
  const double eps = epsilon(s);
  const VectorXd xt = s.x_hat - s.x, xt_next = s.x_hat_next - s.x_next;
  const VectorXd residual = xt_next - q.A_m * xt - q.b * eps;  // (M8) error recursion
  Evaluation e;
  e.value = inf_norm(residual);
  e.bound = 0.0;
  e.scale = recursion_magnitude(q, s);
  return e;
}

Evaluation estimator_update(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  const VectorXd projected = s.rho_hat_unprojected.cwiseMax(q.rho_lo).cwiseMin(q.rho_hi);  // Π (M5)
  Evaluation e;
  e.value = inf_norm(s.rho_hat_next - projected);
  e.bound = 0.0;
  e.scale = std::max({inf_norm(s.rho_hat), inf_norm(s.rho_hat_unprojected), inf_norm(q.rho_lo), inf_norm(q.rho_hi)});
  return e;
}

Evaluation estimator_decrease_unprojected(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  const double eps = epsilon(s);
  const double target = -eps * eps / (1.0 + s.x.squaredNorm());
  const double v0 = (s.rho_hat - s.rho).squaredNorm();
  const double v1 = (s.rho_hat_unprojected - s.rho).squaredNorm();
  Evaluation e;
  e.value = std::abs((v1 - v0) - target);
  e.bound = 0.0;
  e.scale = std::max({v0, v1, std::abs(target), (std::sqrt(v0) + std::sqrt(v1)) * rho_magnitude(q, s)});
  return e;
}

Evaluation lyapunov_equation(const AnalysisQuantities& q) {
  const Eigen::Index n = q.n;
  if (q.P.rows() != n || q.P.cols() != n || q.R.rows() != n || q.R.cols() != n)
    throw std::invalid_argument("lyapunov_equation: P and R must be n x n");
  const MatrixXd residual = q.P - q.A_m.transpose() * q.P * q.A_m - q.R - MatrixXd::Identity(n, n);  // (M11)
  Evaluation e;
  e.value = residual.cwiseAbs().maxCoeff();
  e.bound = 0.0;
  e.scale = q.P.cwiseAbs().maxCoeff();
  return e;
}

// ---- inequalities -----------------------------------------------------------------------

bool projection_clips(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  for (int i = 0; i <= q.n; ++i)
    if (s.rho_hat_unprojected(i) < q.rho_lo(i) || s.rho_hat_unprojected(i) > q.rho_hi(i)) return true;
  return false;
}

Evaluation projection_nonexpansive(const StepData& s) {
  Evaluation e;
  e.value = (s.rho_hat_next - s.rho).norm();
  e.bound = (s.rho_hat_unprojected - s.rho).norm();
  e.scale = e.bound;
  return e;
}

Evaluation estimator_decrease_projected(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  const double eps = epsilon(s);
  const double target = -eps * eps / (1.0 + s.x.squaredNorm());
  const double v0 = (s.rho_hat - s.rho).squaredNorm();
  const double v1 = (s.rho_hat_next - s.rho).squaredNorm();
  Evaluation e;
  e.value = v1 - v0;
  e.bound = target;
  e.scale = std::max({v0, v1, std::abs(target), (std::sqrt(v0) + std::sqrt(v1)) * rho_magnitude(q, s)});
  return e;
}

double lyapunov_vx(const AnalysisQuantities& q, const VectorXd& xt) {
  return std::log1p(q.mu * xt.dot(q.P * xt));
}

Evaluation lemma1(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  const VectorXd xt = s.x_hat - s.x, xt_next = s.x_hat_next - s.x_next;
  const double eps = epsilon(s);
  const double denom = 1.0 + q.mu * xt.dot(q.P * xt);
  const double neg = q.mu * xt.dot(q.R * xt) / denom;
  const double pos = q.mu * (q.sigma2 + 1.0) * q.bPb * eps * eps / denom;
  const double v0 = lyapunov_vx(q, xt), v1 = lyapunov_vx(q, xt_next);
  Evaluation e;
  e.value = v1 - v0;
  e.bound = pos - neg;
  const double pn = q.mu * q.P.cwiseAbs().maxCoeff() * q.n;  // ≥ μ‖P‖₂
  e.scale = std::max({v0, v1, neg, pos, pn * (xt.norm() + xt_next.norm()) * recursion_magnitude(q, s)});
  return e;
}

Evaluation lemma2(const AnalysisQuantities& q, const VectorXd& x, const VectorXd& x_hat) {
  if (!q.alpha) throw std::invalid_argument("lemma2: alpha (gamma0) is required");
  const VectorXd xt = x_hat - x;
  Evaluation e;
  e.value = 1.0 + x.squaredNorm();
  e.bound = (1.0 + *q.alpha) * (1.0 + q.mu * xt.dot(q.P * xt));
  e.scale = e.bound;
  return e;
}

Evaluation composite_decrease(const AnalysisQuantities& q, const StepData& s) {
  check_sizes(q, s);
  const VectorXd xt = s.x_hat - s.x, xt_next = s.x_hat_next - s.x_next;
  const double vx0 = lyapunov_vx(q, xt), vx1 = lyapunov_vx(q, xt_next);
  const double vr0 = q.tau * (s.rho_hat - s.rho).squaredNorm();
  const double vr1 = q.tau * (s.rho_hat_next - s.rho).squaredNorm();
  Evaluation e;
  e.value = (vx1 - vx0) + (vr1 - vr0);
  // Both claims at once: ΔV ≤ −μ x̃ᵀRx̃/(1 + μ x̃ᵀPx̃) and ΔV ≤ 0.
  e.bound = std::min(-q.mu * xt.dot(q.R * xt) / (1.0 + q.mu * xt.dot(q.P * xt)), 0.0);
  const double pn = q.mu * q.P.cwiseAbs().maxCoeff() * q.n;  // ≥ μ‖P‖₂
  const double dr0 = (s.rho_hat - s.rho).norm(), dr1 = (s.rho_hat_next - s.rho).norm();
  e.scale = std::max({vx0, vx1, vr0, vr1, std::abs(e.bound), pn * (xt.norm() + xt_next.norm()) * recursion_magnitude(q, s),
                      q.tau * (dr0 + dr1) * rho_magnitude(q, s)});
  return e;
}

Evaluation lyapunov_level(const AnalysisQuantities& q, const VectorXd& x, const VectorXd& x_hat,
                          const VectorXd& rho_hat, const VectorXd& rho) {
  Evaluation e;
  e.value = lyapunov_vx(q, x_hat - x) + q.tau * (rho_hat - rho).squaredNorm();
  e.bound = q.tau * q.rho_max;
  e.scale = e.bound;
  return e;
}

Evaluation norm_bound(const VectorXd& signal, double bound) {
  Evaluation e;
  e.value = inf_norm(signal);
  e.bound = bound;
  e.scale = std::abs(bound);
  return e;
}

// ---- results ----------------------------------------------------------------------------

void CheckResult::add(const Evaluation& e, int scenario, int step, int max_recorded) {
  ++evaluations;
  const double slack = e.slack(), rel = e.rel_slack();
  if (slack < min_slack) min_slack = slack;
  if (rel < min_rel_slack) {
    min_rel_slack = rel;
    min_rel_slack_scenario = scenario;
    min_rel_slack_step = step;
  }
  if (identity) {
    max_residual = std::max(max_residual, e.value);
    if (e.scale > 0) max_rel_residual = std::max(max_rel_residual, e.value / e.scale);
    else if (e.value > 0) max_rel_residual = std::numeric_limits<double>::infinity();
  }
  if (has_tightness && e.bound > 0) {
    // A NaN ratio (inf/inf, a NaN value) is no tightness: its evaluation counts as a violation
    // below; taken as the first maximum it would hide every later ratio.
    const double t = e.value / e.bound;
    if (!std::isnan(t) && (!tightness || t > *tightness)) {
      tightness = t;
      tightness_scenario = scenario;
      tightness_step = step;
    }
  }
  // Violated when value − bound exceeds the tolerance relative to the magnitudes involved;
  // NaN anywhere is a violation (a claim on a non-finite number does not hold).
  const bool ok = slack >= -tolerance * e.scale;
  if (!ok) {
    ++violations;
    if (static_cast<int>(recorded.size()) < max_recorded)
      recorded.push_back(Violation{scenario, step, e.value, e.bound, slack, rel});
  }
}

void CheckResult::merge(const CheckResult& o, int max_recorded) {
  evaluations += o.evaluations;
  min_slack = std::min(min_slack, o.min_slack);
  if (o.min_rel_slack < min_rel_slack) {
    min_rel_slack = o.min_rel_slack;
    min_rel_slack_scenario = o.min_rel_slack_scenario;
    min_rel_slack_step = o.min_rel_slack_step;
  }
  max_residual = std::max(max_residual, o.max_residual);
  max_rel_residual = std::max(max_rel_residual, o.max_rel_residual);
  if (o.tightness && (!tightness || *o.tightness > *tightness)) {
    tightness = o.tightness;
    tightness_scenario = o.tightness_scenario;
    tightness_step = o.tightness_step;
  }
  violations += o.violations;
  for (const Violation& v : o.recorded)
    if (static_cast<int>(recorded.size()) < max_recorded) recorded.push_back(v);
}

std::vector<CheckResult> make_check_results(const AnalysisQuantities& q, const CheckOptions& opt) {
  opt.validate();
  std::vector<CheckResult> out(static_cast<int>(CheckId::kCount));
  const Premises& pr = q.premises;
  const bool theorem = pr.lambda_condition && pr.assumption2 && pr.gamma0_admissible;
  std::string theorem_premise = "lambda_theta < 1 (M10), Assumption A2 (M13), gamma0 >= gamma0*";
  if (!pr.lambda_condition) theorem_premise += " — fails: lambda_theta >= 1";
  else if (!pr.assumption2) theorem_premise += " — fails: A2 does not hold";
  else if (!pr.gamma0_admissible) theorem_premise += " — fails: gamma0 < gamma0*";
  const std::string rho_box = "the true rho lies in Theta x Xi";
  const bool have_g0 = q.gamma0.has_value();
  const std::string no_g0 = "no gamma0 (" + q.gamma0_source + "); pass one with --gamma0";

  auto set = [&](CheckId id, const char* name, const char* tag, const char* statement, bool identity,
                 bool tight, bool premise, const std::string& premise_text, bool evaluable,
                 const std::string& why_not) {
    CheckResult& r = out[static_cast<int>(id)];
    r.name = name;
    r.tag = tag;
    r.statement = statement;
    r.identity = identity;
    r.has_tightness = tight;
    r.premise_holds = premise;
    r.premise = premise_text;
    r.evaluable = evaluable;
    r.not_evaluated = evaluable ? "" : why_not;
    r.tolerance = identity ? opt.identity_rel_tol : opt.inequality_rel_tol;
  };
  using C = CheckId;
  set(C::kPredictorErrorRecursion, "predictor_error_recursion", "M8",
      "x~(k+1) = A_m x~(k) + b (theta~' x(k) + xi~(k))", true, false, true, "none (an identity of (M1), (M8))",
      true, "");
  set(C::kEstimatorUpdate, "estimator_update", "M5", "rho^(k+1) = Pi(rho^(k) + phi e / (1 + x'x))", true, false,
      true, "none (the definition of (M5))", true, "");
  set(C::kLyapunovEquation, "lyapunov_equation", "M11", "P = A_m' P A_m + R + I", true, false, true,
      "R = R' > 0", true, "");
  set(C::kProjectionNonexpansive, "projection_nonexpansive", "M5",
      "||Pi(rho^') - rho|| <= ||rho^' - rho|| where Pi clips", false, true, true, rho_box, true, "");
  set(C::kEstimatorDecreaseUnprojected, "estimator_decrease_unprojected", "M5",
      "without projection: dV_rho = -(rho~' phi)^2 / (1 + x'x)", true, false, true,
      "none (algebra of (M5) with phi'phi = 1 + x'x)", true, "");
  set(C::kEstimatorDecreaseProjected, "estimator_decrease_projected", "M5",
      "with projection: dV_rho <= -(rho~' phi)^2 / (1 + x'x)", false, false, true, rho_box, true, "");
  set(C::kLemma1, "lemma1", "Lemma 1 (M11)",
      "dV_x <= mu (-x~'R x~ + (sigma2+1) b'Pb (x'theta~ + xi~)^2) / (1 + mu x~'P x~)", false, false, true,
      std::string("P solves (M11); holds for every mu > 0") +
          (q.mu_from_gamma0 ? "" : " (evaluated at mu = 2/lambda_min(P): no gamma0)"),
      true, "");
  set(C::kLemma2, "lemma2", "Lemma 2 (M12, M13)", "1 + x'x <= (1 + alpha)(1 + mu x~'P x~)", false, true, theorem,
      theorem_premise, have_g0, no_g0);
  set(C::kCompositeDecrease, "composite_decrease", "M11, M13",
      "V = V_x + tau V_rho: dV <= -mu x~'R x~ / (1 + mu x~'P x~) <= 0", false, false, theorem, theorem_premise,
      have_g0, no_g0);
  set(C::kLyapunovLevel, "lyapunov_level", "M13", "V(k) <= V(0) <= tau rho_max", false, true, theorem,
      theorem_premise, have_g0, no_g0);
  set(C::kPredictorErrorBound, "predictor_error_bound", "M14", "||x~(k)||inf <= gamma0", false, true, theorem,
      theorem_premise, have_g0, no_g0);
  set(C::kPredictorStateBound, "predictor_state_bound", "M15",
      "||x^(k)||inf <= (lambda_theta gamma0 + ||G|| L_xi + ||k_g H C|| ||r|| + ||x_in||) / (1 - lambda_theta)",
      false, true, theorem, theorem_premise, have_g0, no_g0);
  set(C::kReferenceStateBound, "reference_state_bound", "M17",
      "||x_ref(k)||inf <= (||k_g H C|| ||r|| + ||G|| L_xi + ||x_in||) / (1 - lambda_theta)", false, true,
      pr.lambda_condition,
      std::string("lambda_theta < 1 (M10)") + (pr.lambda_condition ? "" : " — fails"), q.x_ref_bound.has_value(),
      "lambda_theta >= 1: the bound does not exist");
  set(C::kReferenceStateError, "reference_state_error", "M17", "||x_ref(k) - x(k)||inf <= gamma1", false, true,
      theorem, theorem_premise, have_g0, no_g0);
  {
    const bool prem = theorem && pr.c_strictly_proper;
    std::string text = theorem_premise + "; C strictly proper (H1 causal)";
    if (!pr.c_strictly_proper) text += " — fails: C has direct feedthrough, H1 is non-causal";
    set(C::kReferenceInputError, "reference_input_error", "M17", "|u_ref(k) - u_a(k)| <= gamma2", false, true,
        prem, text, have_g0, no_g0);
  }
  set(C::kModelingError, "modeling_error", "M18", "||x_id(k) - x(k)||inf <= (M18) total", false, true, theorem,
      theorem_premise, have_g0, no_g0);
  return out;
}

}  // namespace tubecert::proofs
