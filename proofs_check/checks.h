// The inequalities of the ℓ1 analysis (docs/method.md §2.5 and the proof steps behind it), one
// function per inequality, evaluated on observed data.
//
// Every check takes the quantities it tests as inputs — the analysis constants (γ0, P, μ,
// τ, …) in AnalysisQuantities and the observed signals of one step in StepData — so a
// caller (or a test) can feed deliberately wrong ones and see the check fail. Nothing here
// simulates; proofs_check/engine.h runs the loop and calls these.
//
// Conventions (docs/method.md §2): ρ = [θ; ξ] the true parameters, ρ̂ = [θ̂; ξ̂] the estimate,
// ρ̃ = ρ̂ − ρ, φ(k) = [x(k); 1], ε(k) = ρ̃(k)ᵀφ(k) = θ̃ᵀx(k) + ξ̃, x̃ = x̂ − x (M8),
// V_ρ = ρ̃ᵀρ̃, V_x = ln(1 + μ x̃ᵀP x̃), V = V_x + τ V_ρ. Norms: ‖·‖∞ for states (as in
// (M14)–(M18)), Euclidean for ρ (projection and V_ρ).
//
// Outcome of one evaluation: a claim `value ≤ bound` (an identity is the claim
// |residual| ≤ 0) with a `scale`, the magnitude of the numbers the claim is computed from.
// slack = bound − value; it is a violation when slack < −tol · scale, with tol the named
// relative tolerance of CheckOptions (identity_rel_tol or inequality_rel_tol). See
// docs/proofs-check.md for each check's scale.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace tubecert {
struct Problem;
struct TheoremBounds;
}  // namespace tubecert

namespace tubecert::proofs {

/// Tolerances of the checks. Both are relative to the per-evaluation `scale`.
struct CheckOptions {
  /// Identity checks (predictor error recursion, estimator update, unprojected ΔV_ρ,
  /// Lyapunov equation): violated when |residual| > identity_rel_tol · scale. Double
  /// rounding of these short computations stays near 1e-15 · scale; 1e-9 leaves six
  /// orders of margin while still catching any modelling error.
  double identity_rel_tol = 1e-9;
  /// Inequality checks: `value ≤ bound` is violated when value − bound > inequality_rel_tol
  /// · scale. A true inequality that is tight (slack 0 in exact arithmetic, e.g. the
  /// projection when only ξ̂ clips) must not be reported because of rounding.
  double inequality_rel_tol = 1e-9;
  /// How many violations per check are kept with full details (all are counted).
  int max_recorded_violations = 20;
  /// Throws std::invalid_argument when a tolerance is negative or not finite.
  void validate() const;
};

/// Which structural premises of the theory hold for the problem.
struct Premises {
  bool lambda_condition = false;   // λθ = ‖G‖ℓ1 Lθ < 1 (M10)
  bool assumption2 = false;        // A2: 4 n a c1² < 1 (M13)
  bool gamma0_admissible = false;  // the γ0 used is ≥ γ0* (false when γ0* does not exist)
  bool c_strictly_proper = false;  // the filter C has no direct feedthrough (d_c = 0)
};

/// The constants of the analysis that the checks test, in double. Built from a problem and
/// its TheoremBounds by analysis_quantities(); tests overwrite single fields to feed wrong
/// values. Absent (nullopt) entries do not exist for the design (e.g. no γ0 when A2 fails
/// and none was given); checks that need them are then not evaluated.
struct AnalysisQuantities {
  int n = 0;
  Eigen::MatrixXd A_m;       // n×n
  Eigen::VectorXd b;         // n
  double k_g = 1.0;          // (M4)
  Eigen::MatrixXd R;         // the Lyapunov design matrix (M11)
  Eigen::MatrixXd P;         // P = A_mᵀ P A_m + R + I (M11)
  double sigma2 = 0;         // λ_max(A_mᵀ P A_m)
  double bPb = 0;            // bᵀ P b
  double lambda_min_P = 0;   // λ_min(P)
  double tau = 0;            // (M11): 2 (σ² + 1) bᵀPb / λ_min(P)
  double rho_max = 0;        // (M11): 4 max ‖ρ‖² over Θ×Ξ
  Eigen::VectorXd rho_lo, rho_hi;  // the box Θ×Ξ (n+1)

  // Norms and constants of (M10), (M12) used by the γ0-dependent bounds.
  double norm_G = 0, norm_C = 0, norm_kgHC = 0, norm_H1 = 0, norm_H_H1 = 0, norm_H_kg_C_minus_1 = 0;
  double L_theta = 0, L_xi = 0, lambda_theta = 0, lambda_xi = 0, r_inf = 0, x_in = 0;
  std::optional<double> c1, c2;           // (M12), absent when λθ ≥ 1
  std::optional<double> gamma0_star;      // (M13), absent when A2 fails
  std::optional<double> x_ref_bound;      // (‖k_g H C‖ ‖r‖ + ‖G‖ Lξ + ‖x_in‖)/(1 − λθ)

  // Depend on γ0 (set_gamma0 recomputes all of them).
  std::optional<double> gamma0;           // where (M14)–(M18) are evaluated
  std::optional<double> alpha;            // Lemma 2: 4 n c1² γ0² + 4 n c2²
  std::optional<double> xhat_bound;       // (M15)
  std::optional<double> gamma1, gamma2;   // (M17)
  std::optional<double> modeling_error_bound;  // (M18) total
  /// μ of V_x. With γ0: 2 / (λ_min(P)(1 + α)). Without (Lemma 1 holds for every μ > 0):
  /// 2 / λ_min(P), and mu_from_gamma0 is false.
  double mu = 0;
  bool mu_from_gamma0 = false;

  Premises premises;
  std::string gamma0_source;  // "gamma0*", "given", or why there is none
};

/// The quantities for a validated problem. γ0 = `gamma0` when given (> 0, any value: the
/// premise flag gamma0_admissible says whether it is ≥ γ0*), otherwise γ0*. The formulas
/// are those of docs/method.md (M11)–(M18), evaluated here from the certified norms in `bounds`
/// (so at γ0 = γ0* they agree with bounds.xhat_bound, gamma1, … up to rounding).
AnalysisQuantities analysis_quantities(const Problem& problem, const TheoremBounds& bounds,
                                       std::optional<double> gamma0 = std::nullopt);

/// Sets γ0 and recomputes α, μ, (M15), γ1, γ2 and (M18); requires c1, c2 (λθ < 1) and a
/// finite g0 ≥ 0, otherwise throws std::invalid_argument. (g0 = 0 is γ0* of a problem without
/// uncertainty, Θ × Ξ = {0}.) Updates premises.gamma0_admissible.
void set_gamma0(AnalysisQuantities& q, double g0);

/// One evaluation of a claim value ≤ bound (see the file comment).
struct Evaluation {
  double value = 0;
  double bound = 0;
  double scale = 0;
  double slack() const { return bound - value; }
  /// slack / scale; for scale = 0: 0 when slack = 0, ±∞ otherwise.
  double rel_slack() const;
};

/// Observed data of one transition k → k+1 of an ℓ1-loop run plus the time-k signals of
/// the reference system. Vectors: x, x_next, x_hat, x_hat_next, x_id, x_ref n-vectors;
/// rho_hat, rho_hat_unprojected, rho_hat_next, rho (n+1).
struct StepData {
  Eigen::VectorXd x, x_next;            // x(k), x(k+1) of the plant (M1)
  Eigen::VectorXd x_hat, x_hat_next;    // x̂(k), x̂(k+1) as the controller reports them (M8)
  Eigen::VectorXd rho_hat;              // ρ̂(k)
  Eigen::VectorXd rho_hat_unprojected;  // ρ̂(k) + φ(k) e(k)/(1 + x(k)ᵀx(k)), before Π (M5)
  Eigen::VectorXd rho_hat_next;         // ρ̂(k+1) as the estimator produced it
  Eigen::VectorXd rho;                  // the true [θ; ξ]
  double u_a = 0;                       // u_a(k) (M6)
};

// ---- identities -------------------------------------------------------------------------

/// (M8) x̃(k+1) = A_m x̃(k) + b ε(k): value = ‖residual‖∞, bound 0; scale = the largest
/// ∞-norm among x(k), x̂(k), x(k+1), x̂(k+1), A_m x(k), A_m x̂(k), b u_a, b ρ̂ᵀφ, b ρᵀφ
/// (x̃ is a difference of such terms).
Evaluation predictor_error_recursion(const AnalysisQuantities& q, const StepData& s);

/// (M5) ρ̂(k+1) = Π(unprojected): value = ‖ρ̂(k+1) − Π(ρ̂_unprojected)‖∞ (Π the clip to the
/// box of q); scale = max(‖ρ̂(k)‖∞, ‖ρ̂_unprojected‖∞, ‖box bounds‖∞).
Evaluation estimator_update(const AnalysisQuantities& q, const StepData& s);

/// Without projection ΔV_ρ = −ε²/(1 + xᵀx) (M5): value = |ΔV_ρ + ε²/(1+xᵀx)| with ΔV_ρ from
/// rho_hat_unprojected; scale = max(V_ρ(k), V_ρ(k+1), ε²/(1+xᵀx), (‖ρ̃(k)‖ + ‖ρ̃(k+1)‖)·M_ρ),
/// M_ρ the magnitude of the numbers ρ̃ is a difference of (ρ̂, ρ, the terms of the update):
/// a squared distance from numbers of size M carries a rounding error ~ eps·distance·M.
Evaluation estimator_decrease_unprojected(const AnalysisQuantities& q, const StepData& s);

/// P = A_mᵀ P A_m + R + I (M11): value = max-entry of the residual; scale = max-entry of P.
Evaluation lyapunov_equation(const AnalysisQuantities& q);

// ---- inequalities along a run ---------------------------------------------------------

/// Whether Π changes the unprojected estimate (some component outside the box).
bool projection_clips(const AnalysisQuantities& q, const StepData& s);

/// ‖ρ̂(k+1) − ρ‖ ≤ ‖ρ̂_unprojected − ρ‖ (Euclidean; meaningful where Π clips, ρ ∈ Θ×Ξ);
/// scale = the bound.
Evaluation projection_nonexpansive(const StepData& s);

/// ΔV_ρ = ‖ρ̃(k+1)‖² − ‖ρ̃(k)‖² ≤ −ε²/(1 + xᵀx) with the projected ρ̂(k+1) (M5);
/// scale as for estimator_decrease_unprojected.
Evaluation estimator_decrease_projected(const AnalysisQuantities& q, const StepData& s);

/// Lemma 1: ΔV_x ≤ μ(−x̃ᵀR x̃ + (σ²+1) bᵀPb ε²)/(1 + μ x̃ᵀP x̃), with μ = q.mu and x̃(k+1)
/// from x_hat_next − x_next; scale = max(V_x(k), V_x(k+1), the two terms of the bound,
/// μ‖P‖(‖x̃(k)‖ + ‖x̃(k+1)‖)·M_x) with M_x the magnitude of predictor_error_recursion's
/// scale (plus ‖x(k)‖∞, ‖x̂(k)‖∞): the numbers x̃ is a difference of.
Evaluation lemma1(const AnalysisQuantities& q, const StepData& s);

/// Lemma 2 at time k: 1 + xᵀx ≤ (1 + α)(1 + μ x̃ᵀP x̃); needs q.alpha; scale = the bound.
Evaluation lemma2(const AnalysisQuantities& q, const Eigen::VectorXd& x, const Eigen::VectorXd& x_hat);

/// Composite decrease: ΔV_x + τ ΔV_ρ ≤ min(−μ x̃ᵀR x̃/(1 + μ x̃ᵀP x̃), 0), with τ = q.tau and
/// the projected ρ̂(k+1); scale = max(V_x(k), V_x(k+1), τV_ρ(k), τV_ρ(k+1), |bound|, and the
/// rounding terms of lemma1 and estimator_decrease_unprojected).
Evaluation composite_decrease(const AnalysisQuantities& q, const StepData& s);

/// V(k) = V_x(k) + τ V_ρ(k) ≤ τ ρ_max (V(0) ≤ τρ_max since x̃(0) = 0, and V does not increase):
/// the level the proof of (M13) turns into ‖x̃‖ ≤ γ0. scale = the bound.
Evaluation lyapunov_level(const AnalysisQuantities& q, const Eigen::VectorXd& x, const Eigen::VectorXd& x_hat,
                          const Eigen::VectorXd& rho_hat, const Eigen::VectorXd& rho);

/// A uniform bound ‖signal‖∞ ≤ bound; scale = the bound. Used for (M14) ‖x̃‖ ≤ γ0,
/// (M15) ‖x̂‖, the reference system's ‖x_ref‖, (M17) ‖x_ref − x‖ ≤ γ1 and |u_ref − u_a| ≤ γ2,
/// and (M18) ‖x_id − x‖.
Evaluation norm_bound(const Eigen::VectorXd& signal, double bound);

/// V_x = ln(1 + μ x̃ᵀP x̃) (log1p, accurate for small x̃).
double lyapunov_vx(const AnalysisQuantities& q, const Eigen::VectorXd& x_tilde);

// ---- results ----------------------------------------------------------------------------

/// Identifiers of the checks, in report order.
enum class CheckId : int {
  kPredictorErrorRecursion = 0,
  kEstimatorUpdate,
  kLyapunovEquation,
  kProjectionNonexpansive,
  kEstimatorDecreaseUnprojected,
  kEstimatorDecreaseProjected,
  kLemma1,
  kLemma2,
  kCompositeDecrease,
  kLyapunovLevel,
  kPredictorErrorBound,   // (M14)
  kPredictorStateBound,   // (M15)
  kReferenceStateBound,   // ‖x_ref‖
  kReferenceStateError,   // γ1
  kReferenceInputError,   // γ2
  kModelingError,         // (M18)
  kCount
};

/// A violation with where it happened. scenario = −1 for checks on constants only.
struct Violation {
  int scenario = -1;
  int step = -1;
  double value = 0, bound = 0, slack = 0, rel_slack = 0;
};

/// The outcome of one check over all evaluations.
struct CheckResult {
  std::string name;       // e.g. "predictor_error_bound"
  std::string tag;        // docs/method.md tag, e.g. "M14" or "Lemma 1 (M11)"
  std::string statement;  // the inequality in words
  bool identity = false;  // an identity (value = |residual|, bound 0)
  bool has_tightness = false;  // a bound with value ≥ 0, bound > 0: tightness = max value/bound
  bool premise_holds = true;
  std::string premise;    // what the proof step assumes and, if it fails, why
  bool evaluable = true;  // false: a quantity it needs does not exist (see not_evaluated)
  std::string not_evaluated;
  double tolerance = 0;   // the relative tolerance applied

  long evaluations = 0;
  double min_slack = std::numeric_limits<double>::infinity();
  double min_rel_slack = std::numeric_limits<double>::infinity();
  int min_rel_slack_scenario = -1, min_rel_slack_step = -1;
  std::optional<double> tightness;  // max value/bound (bounds only; a NaN ratio is skipped)
  int tightness_scenario = -1, tightness_step = -1;
  double max_residual = 0, max_rel_residual = 0;  // identities: max |residual|, max |residual|/scale
  long violations = 0;
  std::vector<Violation> recorded;  // the first CheckOptions::max_recorded_violations

  /// Accounts one evaluation at (scenario, step).
  void add(const Evaluation& e, int scenario, int step, int max_recorded);
  /// Adds another result of the same check (evaluations over a different set of scenarios).
  void merge(const CheckResult& other, int max_recorded);
};

/// The empty results of every check, in CheckId order, with names, tags, statements,
/// premises (from q.premises) and tolerances (from opt) filled in.
std::vector<CheckResult> make_check_results(const AnalysisQuantities& q, const CheckOptions& opt);

}  // namespace tubecert::proofs
