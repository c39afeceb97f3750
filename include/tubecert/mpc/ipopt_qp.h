// The Ipopt backend for the QP of qp.h: an interior-point reference solver for the tests
// and for cross-checks (milliseconds per QP; the per-step MPC path is ActiveSetSolver).
//
// The QP is passed to Ipopt as an NLP with its exact constant Hessian and Jacobians.
// Statuses: Solve_Succeeded and Solved_To_Acceptable_Level -> Solved;
// Infeasible_Problem_Detected and Restoration_Failed -> Infeasible (for a convex feasible
// set a stationary point of the infeasibility measure is a global one, so Ipopt's local
// infeasibility verdicts are what an infeasible QP produces) WITHOUT Farkas evidence
// (has_farkas = false, detail says which Ipopt status it was); the iteration and time caps
// -> IterationLimit; everything else -> NumericalFailure. Multipliers follow qp.h.
#pragma once

#include "tubecert/mpc/qp.h"

namespace tubecert::mpc {

struct IpoptQpOptions {
  /// Ipopt's "tol": its scaled KKT error (NLP error) must fall below this.
  double tolerance = 1e-10;
  /// Ipopt's "bound_relax_factor": Ipopt relaxes every bound and row by this relative
  /// amount; the returned z may violate the constraints by about this much.
  double bound_relax_factor = 1e-10;
  /// Ipopt's "max_iter"; IterationLimit when reached.
  int max_iterations = 3000;
  /// A row or bound is reported in QpResult::active_set when its multiplier exceeds this
  /// (the interior-point iterate never makes slacks exactly 0).
  double active_multiplier_threshold = 1e-6;

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// True when tubecert was built with Ipopt (TUBECERT_HAVE_IPOPT).
bool ipopt_qp_available();

/// Solves qp with Ipopt (validates qp; the banner and all output are silenced). Throws
/// std::invalid_argument on misuse or when built without Ipopt, std::runtime_error when
/// Ipopt cannot be initialised.
QpResult solve_qp_ipopt(const Qp& qp, const IpoptQpOptions& options = {});

}  // namespace tubecert::mpc
