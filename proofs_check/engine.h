// The proof checker: simulates the ℓ1 loop over a scenario set and evaluates every check of
// proofs_check/checks.h at every step.
//
// A run is the real implementation: adaptive::L1Controller (M3, M5, M6, with its predictor
// (M8) and ideal model (M9)) driving sim::Plant (M1) with the scenario's θ, ξ. Alongside it
// the reference system of the γ1/γ2 bounds (docs/method.md (M17)) is simulated with the same θ, ξ, r:
//   x_ref(k+1) = A_m x_ref(k) + b (u_ref(k) + θᵀx_ref(k) + ξ),  x_ref(0) = x0,
//   u_ref      = −C(z)[θᵀx_ref + ξ − k_g r]   (the filter C from zero initial state).
// Reference-system and ideal-model signals are compared with the ℓ1 part u_a of the plant
// input (u = −k_mᵀx + u_a (M3); u_a = u when k_m = 0).
//
// Steps: a run of `steps` = N analyses the transitions k → k+1 for k = 0..N−1 and the
// pointwise bounds at k = 0..N; it takes N+1 controller steps, so x has N+2 entries.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "checks.h"     // proofs_check/checks.h (sibling include: works from the library and tests)
#include "scenarios.h"  // proofs_check/scenarios.h
#include "tubecert/adaptive/bounds.h"

namespace tubecert::proofs {

/// Everything one run records. Index k is time; controller quantities have N+1 entries
/// (k = 0..N), x has N+2. rho_hat_unprojected(k) (k = 0..N−1) is recomputed from the
/// observed x(k), x(k+1), u_a(k), ρ̂(k) by the pre-projection formula of (M5); the checks
/// compare the estimator's ρ̂(k+1) with it.
struct RunRecord {
  Eigen::VectorXd rho;  // true [θ; ξ]
  std::vector<Eigen::VectorXd> x, x_hat, x_id, x_ref, rho_hat, rho_hat_unprojected;
  std::vector<double> r, u_a, u_ref;
  bool finite = true;  // false: a non-finite value appeared; the record stops before it
  int steps() const { return static_cast<int>(rho_hat_unprojected.size()); }
  /// The observed data of transition k (0 ≤ k < steps()).
  StepData step_data(int k) const;
};

/// The pre-projection estimate of (M5) from observed data, as the engine records it:
///   e = b0ᵀ(x(k+1) − A_m x(k) − b u_a(k)) − ρ̂(k)ᵀφ(k),  returns ρ̂(k) + φ(k) e / (1 + x(k)ᵀx(k)),
/// b0 = b / (bᵀb), φ = [x; 1].
Eigen::VectorXd m5_unprojected(const Eigen::MatrixXd& A_m, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                               double u_a, const Eigen::VectorXd& x_next, const Eigen::VectorXd& rho_hat);

/// Simulates one scenario for `steps` transitions (see the file comment). Throws
/// std::invalid_argument when θ, ξ lie outside Θ×Ξ, a reference (open-loop or from a
/// policy) leaves [V.lo, V.hi], or sizes disagree.
RunRecord simulate_scenario(const Problem& problem, const Scenario& scenario, int steps);

/// Evaluates every evaluable check on one run into `results` (from make_check_results).
void check_run(const RunRecord& run, const AnalysisQuantities& q, const CheckOptions& opt, int scenario_id,
               std::vector<CheckResult>& results);

struct ProofsCheckOptions {
  CheckOptions checks;
  ScenarioOptions scenarios;
  BoundsOptions bounds;
  /// γ0 at which the γ0-dependent checks run; unset: γ0* (see analysis_quantities).
  std::optional<double> gamma0;
  /// When there is no γ0* (A2 fails; λθ < 1 so c1, c2 exist) and no `gamma0` is given, run
  /// the γ0-dependent checks at the observed sup ‖x̃‖∞ over the whole scenario set (the
  /// smallest γ0 these runs are consistent with; the premise stays flagged as failing, and
  /// (M14) then holds with tightness 1 by construction). false: those checks are not evaluated.
  bool observed_gamma0_fallback = true;
  /// Run only this scenario id (reproduces a reported violation with the same seed).
  std::optional<int> only_scenario;
  /// Threads the scenarios run on (0: the hardware's threads; 1: the calling thread only). The
  /// report is the same for any number. Scenarios with a closed-loop reference policy always
  /// run on one thread (a policy is a function of the caller's and may keep state).
  int threads = 0;
};

struct ProofsCheckReport {
  std::string problem_name, problem_file;
  std::uint64_t seed = 0;
  int steps = 0;
  ScenarioOptions scenario_options;  // as run (policies included), for the reproduce line
  std::optional<double> gamma0_given;  // ProofsCheckOptions::gamma0
  int scenarios_run = 0;
  int scenarios_total = 0;
  int nonfinite_runs = 0;
  AnalysisQuantities quantities;
  std::vector<CheckResult> checks;            // CheckId order
  std::vector<std::string> scenario_labels;   // by id, for the scenarios named in violations
  /// Violations of checks whose premise holds (exit status 1 when > 0) and of all checks.
  long violations_premise_holds = 0;
  long violations_total = 0;
};

/// Computes the bounds, builds the scenarios and runs every check.
ProofsCheckReport run_proofs_check(const Problem& problem, const ProofsCheckOptions& options = {});

/// The same for given quantities (tests feed wrong ones here): runs `scenarios` and checks
/// with `q`, without computing bounds.
ProofsCheckReport run_proofs_check(const Problem& problem, const AnalysisQuantities& q,
                                   const std::vector<Scenario>& scenarios, const ProofsCheckOptions& options);

}  // namespace tubecert::proofs
