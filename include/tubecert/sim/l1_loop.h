// One run of the ℓ1 adaptive loop alone: plant (M1) under the ℓ1 controller (M3, M5, M6)
// driven by a given reference sequence, with everything the analysis needs per step.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tubecert/adaptive/l1_controller.h"
#include "tubecert/sim/plant.h"

namespace tubecert::sim {

/// Per-step record of an ℓ1-loop run of N = r.size() steps, k = 0..N−1.
/// x has N+1 entries (x(0) … x(N)); everything else has N, indexed by k. w(k) is the
/// one-step model error against the ideal model (M21b):
///   w(k) = x(k+1) − ( A_m x(k) + b_ℓ1 r(k) ),
/// computed in that order (the bracket first). x_hat(k), x_id(k), rho_hat(k), eta_hat(k)
/// are the controller's time-k values (see adaptive::L1Controller).
struct L1Run {
  std::vector<Eigen::VectorXd> x, x_hat, x_id, rho_hat, w;
  std::vector<double> r, u, u_a, eta_hat;
  /// All states and errors finite.
  bool finite = true;
  int steps() const { return static_cast<int>(r.size()); }
};

/// Simulates the ℓ1 loop from x0 for r.size() steps: at step k the controller gets x(k)
/// and r(k), returns u(k), and the plant moves to x(k+1). The controller starts from its
/// reset state (ρ̂ = rho_hat0, filter state 0). Throws std::invalid_argument on size
/// mismatches. A run that produces a non-finite value stops there with finite = false.
L1Run simulate_l1_loop(const adaptive::L1Design& design, const Plant& plant, const Eigen::VectorXd& x0,
                       const std::vector<double>& r);

}  // namespace tubecert::sim
