// The scenarios the proof checker runs the ℓ1 loop on.
//
// A scenario fixes the true parameters (θ, ξ), the initial state x0 and the reference. The
// set is the product of
//   parameters:      every vertex of Θ×Ξ, then `random_parameters` points drawn uniformly
//                    from the interior of the box;
//   initial states:  every vertex of X, then `random_initial_states` points drawn uniformly
//                    from X (rejection sampling in its bounding box);
//   references:      the steps r ≡ V.hi and r ≡ V.lo (on from k = 0), r ≡ 0 when
//                    `zero_reference`, then `random_references` piecewise-constant sequences
//                    with levels uniform in V and hold times uniform in 1..max_hold; then
//                    every closed-loop ReferencePolicy given in `policies`.
// References live in V, the bound on the outer controller's signal that is the ℓ1 layer's
// reference (docs/method.md §4; V defaults to U), because ‖r‖ℓ∞ in the bounds is max |v| over V.
//
// Reproducibility: everything random comes from one std::mt19937_64 seeded with `seed`,
// drawn in the order parameters, initial states, references, so scenario i is the same for
// the same (problem, options). Ids are positions in the returned vector.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tubecert {
struct Problem;
}

namespace tubecert::proofs {

/// A closed-loop reference r(k) = policy(k, x(k)): the hook through which references
/// produced by an outer controller enter (RMPC-ℓ1 once the controllers exist: wrap its
/// κ(x) here). It must return values in V; the engine rejects a run that leaves V
/// (std::invalid_argument), since the bounds assume ‖r‖ℓ∞ ≤ max |v| over V.
using ReferencePolicy = std::function<double(int k, const Eigen::VectorXd& x)>;

struct NamedPolicy {
  std::string name;
  ReferencePolicy policy;
};

/// The most scenarios make_scenarios builds, and the most reference steps they store together
/// (8 bytes each: 10^8 is 800 MB); past either it throws InputError naming the count options.
inline constexpr double kMaxScenarios = 1e6;
inline constexpr double kMaxStoredSteps = 1e8;

struct ScenarioOptions {
  std::uint64_t seed = 20240501;
  /// Transitions analysed per run (k = 0..steps−1; pointwise bounds at k = 0..steps).
  int steps = 100;
  bool vertex_parameters = true;   // all 2^(n+1) vertices of Θ×Ξ
  int random_parameters = 8;       // interior points of Θ×Ξ
  bool vertex_initial_states = true;  // all vertices of X
  int random_initial_states = 8;   // points of X
  bool step_references = true;     // r ≡ V.hi and r ≡ V.lo
  bool zero_reference = true;      // r ≡ 0
  int random_references = 4;       // random piecewise-constant sequences in V
  int max_hold = 10;               // hold times of the random references: 1..max_hold
  std::vector<NamedPolicy> policies;  // closed-loop references (hook for RMPC-ℓ1)
  /// Throws std::invalid_argument on negative counts, steps < 1, max_hold < 1.
  void validate() const;
};

struct Scenario {
  int id = 0;
  std::string parameters_label;  // "vertex 3" / "random 2"
  std::string x0_label;          // "vertex 1" / "random 0"
  std::string reference_label;   // "step +5", "step -5", "zero", "random 1", "policy NAME"
  Eigen::VectorXd theta;
  double xi = 0;
  Eigen::VectorXd x0;
  /// Open-loop reference r(0..steps) (steps+1 values) — empty when `policy` is set.
  std::vector<double> r;
  ReferencePolicy policy;
  std::string label() const;  // all three labels in one line
};

/// The product set described in the file comment, for a validated problem.
std::vector<Scenario> make_scenarios(const Problem& problem, const ScenarioOptions& options);

}  // namespace tubecert::proofs
