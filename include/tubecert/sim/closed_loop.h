// Closed-loop runs of any controller of docs/method.md §4 on the plant (M1), with the trajectory
// certificates of §6 evaluated at every step in exact arithmetic.
//
// Composition (docs/method.md §4). An outer controller (LQR, nominal MPC or tube RMPC) maps x(k) to
// its signal v(k); without an ℓ1 layer the plant input is u(k) = −k_mᵀx(k) + v(k), with one
// it is u(k) = −k_mᵀx(k) + u_a(k) where v(k) is the reference r(k) of (M6). No outer
// controller means v ≡ 0 (the "ℓ1 AC" row of the table).
//
// A run of N steps from x0, k = 0..N−1: the outer controller decides; an unsolved QP ends the
// run (the point is infeasible, with the QP's status and whether its infeasibility was
// verified); otherwise the input is applied and the plant moves. x(k+1) ∉ X ends the run.
// Input violations are recorded and the run goes on, so that both notions of feasibility of
// §4 get a verdict:
//   feasible        every QP solved, x(k+1) ∈ X and the plant input u(k) ∈ U for all k < N;
//   feasible_outer  every QP solved, x(k+1) ∈ X and the outer signal v(k) ∈ V for all k < N.
// (With k_m = 0 and no ℓ1 layer, u = v and the two agree when U = V.)
// Every membership is decided exactly: a double is the rational it is (from_double); with
// exact_margins = false a certified floating-point filter decides first and exact arithmetic
// only the cases it cannot (geometry/filtered_rows.h), with the same verdicts.
//
// The model error of the run is w(k) = x(k+1) − (A x(k) + B v(k)) with the prediction model
// (A, B) = (A_m, b) or (A_m, b_ℓ1) (M19), computed exactly from the doubles.
//
// Certificates: only tube RMPC runs have them (the other controllers claim nothing, so a
// violation there is the verdict "infeasible", not a finding). Each is aggregated over the
// steps (holds at every step, worst margin, its step):
//   "x(k) ∈ X"        x(0) by the first QP's constraints; x(k+1) rests on w(k) ∈ W
//   "v(k) ∈ V"        v = ū0* + K(x − x̄0*) ∈ V̄ ⊕ K Z ⊆ V
//   "u(k) ∈ U"        the plant input (the seventh): covered by the tube's plant-input
//                     constraint (docs/method.md) when the design carries it, for RMPC-ℓ1 on the
//                     premise e_u(k) ∈ E_u (steps where it fails are not counted, see
//                     premise_failed_steps); checked at every step in any case, so a design whose
//                     tube covers only v fails here
//   "e_u(k) ∈ E_u"    RMPC-ℓ1 with the plant input in the tube (ClosedLoopSpec::input_error): the
//                     premise of the line above, an estimate like W_ℓ1, so it can fail on a run
//   "w(k) ∈ W"        the premise of the tube (W or W_ℓ1)
//   "x(k) − x̄0*(k) ∈ Z", "x̄0*(k) ∈ X̄"                        they hold by the QP's
//                                                             constraints, so they check the solver
//   "x(k+1) − x̄1*(k) ∈ Z"                                     tube RMPC: the tube's claim, with
//                                                             x̄1* = A x̄0* + B ū0* (exact). It
//                                                             follows from A_K Z ⊕ W ⊆ Z only when
//                                                             w(k) ∈ W: at steps where w(k) ∉ W the
//                                                             claim is not counted as failing (its
//                                                             premise failed, see premise_failed_steps)
// A margin is min over the set's rows of (b_i − a_iᵀ y) (>= 0 iff y is in the set), in the
// units of the set's canonical rows; for intervals the distance to the nearer end.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/geometry/filtered_rows.h"
#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/zonotope_membership.h"
#include "tubecert/problem.h"
#include "tubecert/sim/plant.h"
#include "tubecert/verdict.h"

namespace tubecert::sim {

/// What an outer controller decided at one step.
struct OuterDecision {
  double v = 0;               ///< the outer signal v(k) (applied when solved)
  bool solved = true;         ///< false: no admissible decision (QP infeasible or failed): the run ends
  std::string qp_status;      ///< "solved", "infeasible", "iteration_limit", ... ("" for no QP)
  int qp_iterations = 0;
  bool infeasibility_verified = false;  ///< an "infeasible" status proven (exact LP or certified Farkas check)
  /// The proof is about the tube QP itself (x ∉ K_H, decided exactly), not only about the QP as
  /// solved with its rows backed off.
  bool infeasibility_exact = false;
  std::string detail;         ///< why not solved, in words
  // Tube controllers: the nominal plan of the step.
  bool has_plan = false;
  Eigen::VectorXd x0_star;    ///< x̄0*(k)
  double v0_star = 0;         ///< ū0*(k)
  std::vector<Eigen::VectorXd> predicted;  ///< x̄0*, x̄1*, …, x̄H* (nominal MPC: from x(k))
  /// A plan found in exact arithmetic (control/exact_plan.h): x̄0*(k) and ū0*(k) as the
  /// rationals they are (x0_star and v0_star are their nearest doubles). The run certificates
  /// then use these exact values.
  std::optional<QVector> x0_star_exact;
  std::optional<Rational> v0_star_exact;
};

/// The outer layer of a composition: LQR, nominal MPC or tube RMPC (control/ builds them).
class OuterController {
 public:
  virtual ~OuterController() = default;
  /// Called before each run.
  virtual void reset() {}
  virtual OuterDecision decide(const Eigen::VectorXd& x) = 0;
};

/// The tube data of a tube RMPC run, exact.
struct TubeSpec {
  Polytope Z;      ///< tube cross-section (the mRPI outer approximation (M20)), when formed
  Polytope X_bar;  ///< tightened state constraints
  /// Z kept as a zonotope (n >= 3): x ∈ Z is decided exactly by its candidate-normal rows or
  /// by linear programming (geometry/zonotope_membership.h) and `Z` is not used. Margins of Z
  /// are then the ℓ1 distance to Z's boundary inside (negative outside), and always estimates
  /// (RunCertificate::margin_exact = false); the verdicts stay exact.
  std::shared_ptr<const ZonotopeMembership> Z_member;
};

/// How much of a run is kept.
enum class RecordLevel {
  /// verdicts, costs, certificates, the state sequence; no per-step plans, and the where-text
  /// of a certificate only when it fails (what a sweep keeps)
  Summary,
  Full      ///< also every step's plan, QP status and w(k)
};

/// An interval's ends as their nearest doubles (±inf beyond the double range), whether those
/// are the ends exactly, and the interval they were taken from (a run compares it with its own
/// before using them).
struct IntervalEnds {
  Interval of;
  double lo = 0, hi = 0;
  bool exact = false;
  bool prepared = false;  ///< made from an interval (a default IntervalEnds describes none)
  IntervalEnds() = default;
  explicit IntervalEnds(const Interval& I);
  /// Whether these are I's ends (taken from an interval equal to I).
  bool of_interval(const Interval& I) const { return prepared && of.lo == I.lo && of.hi == I.hi; }
};

/// The sets of a spec prepared for the certified floating-point filter (prepare_filters).
struct RunFilters {
  FilteredRows X, W, Z, X_bar;
  Eigen::MatrixXd A, B;  ///< the prediction model, nearest doubles
  Eigen::MatrixXd absA;  ///< |A| entrywise
  Eigen::VectorXd absB;  ///< |B| (its one column) entrywise
  IntervalEnds U, V, E;  ///< E: the input-error set E_u, with `input_error`
  Rational k_g_of;       ///< input_error's k_g (a run compares it with its own) …
  double k_g = 0;        ///< … and its nearest double
};

struct ClosedLoopSpec {
  Plant plant;                   ///< the true plant (M1)
  Eigen::VectorXd k_m;           ///< static feedback of (M3), u = −k_mᵀx + …
  std::optional<adaptive::L1Design> l1;  ///< the inner ℓ1 layer, or none
  Polytope X;                    ///< state constraints (exact)
  Interval U;                    ///< plant-input bound
  Interval V;                    ///< outer-signal bound
  Eigen::MatrixXd Q;             ///< stage weights of V_N (docs/method.md §5)
  double R = 1;
  int N = 15;                    ///< steps
  QMatrix A, B;                  ///< the prediction model of w(k): (A_m, b) or (A_m, b_ℓ1), exact
  std::optional<Polytope> W;     ///< the disturbance set the design assumed (W or W_ℓ1); required with `tube`
  std::optional<TubeSpec> tube;  ///< tube RMPC: its sets
  /// RMPC-ℓ1 with the plant input in its tube: the input-error set E_u it assumed and k_g,
  /// exactly. The run then certifies "e_u(k) ∈ E_u" (e_u = u_a − k_g v, exact from the doubles)
  /// and takes it as the premise of "u(k) ∈ U".
  struct InputError {
    Interval E;
    Rational k_g;
  };
  std::optional<InputError> input_error;
  RecordLevel record = RecordLevel::Full;
  /// true: every membership is decided and every margin computed in exact arithmetic.
  /// false: decided by the certified floating-point filter of geometry/filtered_rows.h first
  /// and exactly only when the filter cannot decide; verdicts are the same, margins are then
  /// the filter's estimates (RunCertificate::margin_exact = false) — what a sweep needs.
  bool exact_margins = true;
  /// The filter's data; run_closed_loop prepares it when absent (prepare_filters once saves that).
  std::shared_ptr<const RunFilters> filters;
};

/// The filter data of a spec (its X, W, tube sets and model in double).
std::shared_ptr<const RunFilters> prepare_filters(const ClosedLoopSpec& spec);

/// One step of a run.
struct StepRecord {
  int k = 0;
  Eigen::VectorXd x;    ///< x(k)
  double u = 0, v = 0;  ///< plant input, outer signal
  std::string qp_status;
  int qp_iterations = 0;
  bool has_plan = false;
  Eigen::VectorXd x0_star;                 ///< x̄0*(k) (tube RMPC)
  std::vector<Eigen::VectorXd> predicted;  ///< the plan x̄0*…x̄H*
  Eigen::VectorXd w;                       ///< w(k) rounded to double
  /// ρ̂(k) = [θ̂(k); ξ̂(k)], the ℓ1 layer's estimate used at step k (controllers with the ℓ1
  /// layer; empty otherwise).
  Eigen::VectorXd rho_hat;
};

/// The first violation of one notion of feasibility.
struct Violation {
  int step = -1;           ///< k
  std::string constraint;  ///< "QP", "x(k+1) ∈ X", "u(k) ∈ U", "v(k) ∈ V"
  double amount = 0;       ///< by how much (the negated margin; 0 for a QP)
  std::string detail;
  bool proven = false;     ///< "QP": the QP's infeasibility was proven (not a solver failure)
};

/// The trajectory certificates of docs/method.md §6 as a type: certificate_name(id) is the
/// RunCertificate::name a run reports (the same strings as sim::kCert* in run_certificates.h).
enum class RunCertificateId { XinX, VinV, WinW, Tube0, NominalInXbar, TubeClaim, UinU, EinE, X0inKH };

constexpr const char* certificate_name(RunCertificateId id) noexcept {
  switch (id) {
    case RunCertificateId::XinX: return "x(k) ∈ X";
    case RunCertificateId::VinV: return "v(k) ∈ V";
    case RunCertificateId::WinW: return "w(k) ∈ W";
    case RunCertificateId::Tube0: return "x(k) − x̄0*(k) ∈ Z";
    case RunCertificateId::NominalInXbar: return "x̄0*(k) ∈ X̄";
    case RunCertificateId::TubeClaim: return "x(k+1) − x̄1*(k) ∈ Z";
    case RunCertificateId::UinU: return "u(k) ∈ U";
    case RunCertificateId::EinE: return "e_u(k) ∈ E_u";
    case RunCertificateId::X0inKH: return "x(0) ∈ K_H";  // check-run, a log without the plans
  }
  return "";
}

/// One certificate (a Verdict: tubecert/verdict.h) aggregated over the steps of a run. It is
/// declared holding and set false at the first step that fails; evaluations == 0 means no step
/// evaluated it (it holds vacuously: the sweep's vacuity rule counts such runs).
struct RunCertificate : Verdict {
  double margin = 0;   ///< worst margin over the steps (exact value rounded, or the filter's estimate; >= 0 iff holds)
  bool margin_exact = true;  ///< margin is the exact value rounded (false: a floating-point estimate)
  int step = -1;       ///< where the worst margin was attained
  int evaluations = 0;
  int premise_failed_steps = 0;  ///< the tube claim and x(k+1) ∈ X: steps where w(k) ∉ W (not counted)
  std::string where;   ///< the row / side attaining the worst margin
};

struct ClosedLoopRun {
  Eigen::VectorXd x0;
  std::vector<Eigen::VectorXd> x;  ///< x(0) … x(last): N+1 states when the run completed
  std::vector<StepRecord> steps;   ///< RecordLevel::Full only
  std::vector<double> u, v;        ///< per step taken
  bool completed = false;          ///< N steps taken (no QP failure, no state violation)
  bool feasible = false, feasible_outer = false;
  std::optional<Violation> violation, violation_outer;
  double cost = 0;        ///< Σ_{k<N} x(k)ᵀQx(k) + R u(k)² (plant input)
  double cost_outer = 0;  ///< the same with v(k)
  double final_error = 0; ///< ‖x(N)‖ (Euclidean) of a completed run
  std::vector<RunCertificate> certificates;
  bool all_certificates_hold() const;
  const RunCertificate* certificate(const std::string& name) const;
  /// The certificate `id`, or null when the run has none of that kind.
  const RunCertificate* certificate(RunCertificateId id) const { return certificate(certificate_name(id)); }
};

/// Runs `outer` (nullptr: v ≡ 0) on `spec` from x0. Throws std::invalid_argument on size
/// mismatches; outcomes (infeasible QPs, violations, failed certificates) are in the result.
ClosedLoopRun run_closed_loop(const ClosedLoopSpec& spec, OuterController* outer, const Eigen::VectorXd& x0);

}  // namespace tubecert::sim
