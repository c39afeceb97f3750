// A logged run certified against a tube model (`tubecert check-run`, docs/check-run.md): the
// trajectory certificates of `simulate` (sim/run_certificates.h, the same code), evaluated on
// a RunLog (sim/run_log.h) that may come from a controller run anywhere.
//
// Every step is checked exactly, the logged doubles taken as the rationals they are:
//   x(k) ∈ X, u(k) ∈ U, v(k) ∈ V, w(k) = x(k+1) − A_m x(k) − B v(k) ∈ W (W or W_ℓ1 of the
//   model, with B = b or b_ℓ1), and for RMPC-ℓ1 e_u(k) = u_a(k) − k_g v(k) ∈ E_u;
//   with the nominal columns: x(k) − x̄(k) ∈ Z, x̄(k) ∈ X̄, and with v̄ as well the tube's claim
//   x(k+1) − (A_m x̄(k) + B v̄(k)) ∈ Z, not counted where w(k) ∉ W (its premise);
//   without them: x(0) ∈ K_H, and what recursive feasibility gives for the log's start.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tubecert/geometry/rational.h"
#include "tubecert/invariance/set_bundle.h"
#include "tubecert/sim/closed_loop.h"
#include "tubecert/sim/run_certificates.h"
#include "tubecert/sim/run_log.h"

namespace tubecert::sim {

inline constexpr const char* kCertX0inKH = certificate_name(RunCertificateId::X0inKH);

struct CheckRunOptions {
  /// The model's sets: K_H for x(0) ∈ K_H (used when the log has no nominal columns).
  const SetBundle* sets = nullptr;
  /// k_m exactly (the problem's), for u_a(k) = u(k) + k_mᵀx(k) when the log has no u_a column.
  QVector k_m;
  /// The plant input in the tube (its tube covers u ∈ U, not only v ∈ V): for the statement.
  bool plant_input_in_tube = true;
};

/// What recursive feasibility (docs/method.md §3, (M24)) says about the log's start: from
/// x(0) ∈ K_H the tube MPC of the model has a plan, and it keeps one at every step while the
/// disturbance stays in W. Not a claim about the logged controller.
struct RecursiveFeasibility {
  bool evaluated = false;        ///< the log has no nominal columns and K_H was given
  bool x0_in_K_H = false;
  bool all_w_in_W = false;       ///< every logged w(k) ∈ W
  std::int64_t first_w_outside = -1;  ///< the first k with w(k) ∉ W (-1: none)
  /// The last k up to which the tube MPC started at x(0) stays feasible for the logged
  /// disturbances (-1: not even at x(0)).
  std::int64_t covered_through = -1;
};

struct CheckRunResult {
  std::size_t rows = 0, steps = 0;
  std::int64_t first_k = 0;
  /// The certificates the log's columns allow, in simulate's order (x(0) ∈ K_H last).
  std::vector<RunCertificate> certificates;
  std::vector<CertificateSteps> certificate_steps;  ///< parallel to certificates
  /// The certificates of simulate that this log cannot have, each with the reason.
  std::vector<std::pair<std::string, std::string>> not_checked;
  RecursiveFeasibility recursive_feasibility;
  /// The verdicts of simulate: every x(k) ∈ X and u(k) ∈ U (feasible), or v(k) ∈ V instead of
  /// u(k) ∈ U (feasible_outer), with the first violation of each.
  bool feasible = true, feasible_outer = true;
  std::optional<Violation> violation, violation_outer;
  double cost = 0, cost_outer = 0;  ///< Σ x(k)ᵀQx(k) + R u(k)² over the steps (with v(k))
  bool all_certificates_hold() const;
};

/// Certifies `log` against the tube model of `spec` (a tube controller's spec: RMPC for the
/// model rmpc, RMPC-L1 for rmpc_l1; ControllerSuite::spec). The log must have spec's n and
/// a v column (check-run derives v where the model allows it before calling this). Throws
/// std::invalid_argument for a log or spec that do not fit each other, LimitError past the time
/// limit (read every 4096 steps).
CheckRunResult check_run_log(const ClosedLoopSpec& spec, const RunLog& log, const CheckRunOptions& options);

}  // namespace tubecert::sim
