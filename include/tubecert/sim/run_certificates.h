// The trajectory certificates of docs/method.md §6, evaluated one step at a time: the one
// implementation behind `tubecert simulate` (run_closed_loop, sim/closed_loop.h) and
// `tubecert check-run` (check_run_log, sim/check_run.h), so that a run simulated here and the
// same run read back from its log get the same verdicts and the same margins.
//
// A step is given as doubles (x(k), u(k), v(k), x(k+1), and the nominal plan x̄0*(k), ū0*(k)
// when there is one, possibly as exact rationals); every membership is decided exactly on the
// rationals those doubles are (with ClosedLoopSpec::exact_margins = false the certified filter
// of geometry/filtered_rows.h decides first, with the same verdicts). The certificates, their
// order and their premises are those listed in sim/closed_loop.h:
//   x(k) ∈ X, v(k) ∈ V, w(k) ∈ W, x(k) − x̄0*(k) ∈ Z, x̄0*(k) ∈ X̄, x(k+1) − x̄1*(k) ∈ Z,
//   u(k) ∈ U, and e_u(k) ∈ E_u (RMPC-ℓ1 with the plant input in its tube);
// x(k+1) ∈ X and the tube claim rest on w(k) ∈ W, u(k) ∈ U (RMPC-ℓ1) on e_u(k) ∈ E_u: a step
// where the premise fails is counted in premise_failed_steps, not as a failure.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/geometry/polytope.h"
#include "tubecert/geometry/rational.h"
#include "tubecert/sim/closed_loop.h"

namespace tubecert::sim {

/// The certificate names, as in RunCertificate::name (certificate_name of the ids).
inline constexpr const char* kCertXinX = certificate_name(RunCertificateId::XinX);
inline constexpr const char* kCertVinV = certificate_name(RunCertificateId::VinV);
inline constexpr const char* kCertWinW = certificate_name(RunCertificateId::WinW);
inline constexpr const char* kCertTube0 = certificate_name(RunCertificateId::Tube0);
inline constexpr const char* kCertNominalInXbar = certificate_name(RunCertificateId::NominalInXbar);
inline constexpr const char* kCertTubeClaim = certificate_name(RunCertificateId::TubeClaim);
inline constexpr const char* kCertUinU = certificate_name(RunCertificateId::UinU);
inline constexpr const char* kCertEinE = certificate_name(RunCertificateId::EinE);

/// One membership decided: the verdict, the margin (exact, or the filter's estimate) and where
/// the margin is attained.
struct Membership {
  bool holds = false;
  double margin = 0;
  std::optional<Rational> exact;  ///< the exact margin when it was computed
  const char* label = "";
  Eigen::Index row = -1;          ///< -1: an interval or a special case (named by `side`)
  const char* side = "";
  const Polytope* set = nullptr;  ///< the set of `row`, to name the row by its inequality
  /// The row (by its inequality) or the side attaining the margin.
  std::string where() const;
};

/// The nominal plan a step is checked against (tube runs, or a log with nominal columns).
struct NominalPlan {
  Eigen::VectorXd x0_star;               ///< x̄0*(k), nearest doubles
  std::optional<double> v0_star;         ///< ū0*(k); none: the claim is not evaluated
  std::optional<QVector> x0_star_exact;  ///< an exact plan: checked as these rationals
  std::optional<Rational> v0_star_exact;
};

/// One step of a run as the certificates see it.
struct StepInput {
  int k = 0;
  const Eigen::VectorXd* x = nullptr;       ///< x(k)
  double u = 0, v = 0;                      ///< the plant input and the outer signal
  const Eigen::VectorXd* x_next = nullptr;  ///< x(k+1); nullptr: not known (the end of a log)
  const NominalPlan* plan = nullptr;        ///< nullptr: no plan
  /// The ℓ1 layer's output u_a(k), for e_u(k) = u_a(k) − k_g v(k) (RMPC-ℓ1 with the plant
  /// input in its tube): the double the layer gave, or an exact value (check_run_log derives
  /// it from a log without u_a as u(k) + k_mᵀx(k)). One of them is needed there.
  const double* u_a = nullptr;
  const Rational* u_a_exact = nullptr;
};

/// What one step decided (for the verdicts `feasible`, `feasible_outer` and the violations).
struct StepVerdicts {
  Membership u, v;          ///< u(k) ∈ U, v(k) ∈ V
  bool finite_next = true;  ///< x(k+1) known and finite
  bool w_in_W = true;       ///< w(k) ∈ W (true when there is no W or no x(k+1))
  Membership x_next;        ///< x(k+1) ∈ X; evaluated only when finite_next and x_next given
  bool x_next_evaluated = false;
};

/// Per certificate, beyond RunCertificate: the first step where it failed and how many steps
/// failed, and the first step where its premise failed (-1: none).
struct CertificateSteps {
  int first_failing_step = -1;
  int failing_steps = 0;
  int first_premise_failed_step = -1;
};

/// The certificates of one run, evaluated step by step and aggregated.
class RunCertifier {
 public:
  /// `certify`: record the certificates (tube runs); otherwise only the verdicts of each step
  /// are computed. `filters` must outlive the certifier (prepare_filters(spec)).
  RunCertifier(const ClosedLoopSpec& spec, const RunFilters& filters, bool certify);
  RunCertifier(const RunCertifier&) = delete;
  RunCertifier& operator=(const RunCertifier&) = delete;
  ~RunCertifier();

  /// x(0) ∈ X, recorded at step 0 without a premise.
  Membership initial_state(const Eigen::VectorXd& x0);
  /// One step: u ∈ U (and e_u ∈ E_u), v ∈ V, w ∈ W, the plan's three certificates, x(k+1) ∈ X.
  StepVerdicts step(const StepInput& in);
  /// The exact model error w(k) = x(k+1) − (A x(k) + B v(k)) rounded to double.
  Eigen::VectorXd model_error(const Eigen::VectorXd& x, double v, const Eigen::VectorXd& x_next) const;

  /// The certificates in their fixed order (empty when not certifying); call once, at the end.
  /// `texts`: every evaluated certificate's where-text; false: only those of failing ones.
  std::vector<RunCertificate> take(bool texts = true);
  /// Parallel to take()'s list (call before take()).
  const std::vector<CertificateSteps>& steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubecert::sim
