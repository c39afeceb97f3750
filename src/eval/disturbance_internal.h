// Helpers shared by the disturbance estimators (src/eval/disturbance*.cpp); not installed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "tubecert/eval/disturbance.h"

namespace tubecert::eval::detail {

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, fully specified generator, so that a
/// (seed, index) pair names the same scenario on every platform and standard library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  /// The stream of run `index` under `seed`: the state is mixed from both.
  static SplitMix64 stream(std::uint64_t seed, std::uint64_t index) {
    SplitMix64 g(seed ^ 0x6A09E667F3BCC909ULL);
    const std::uint64_t a = g.next();
    SplitMix64 h(a + 0x9E3779B97F4A7C15ULL * (index + 1));
    return SplitMix64(h.next());
  }
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi] (lo + (hi − lo)u, clamped against rounding).
  double uniform(double lo, double hi) { return std::clamp(lo + (hi - lo) * uniform01(), lo, hi); }

 private:
  std::uint64_t state_;
};

/// Draws θ (component by component), ξ, x0 (rejection from the bounding box of X), then a
/// piecewise-constant reference of `steps` values in [r_lo, r_hi] that switches to a new
/// uniform level with probability `switch_probability` at every k >= 1.
/// `proposed`/`accepted` count the x0 proposals. Throws std::runtime_error after
/// `max_rejections` consecutive rejections.
Scenario draw_scenario(const DisturbanceSetup& setup, SplitMix64& rng, int steps,
                       double switch_probability, int max_rejections, long* proposed = nullptr,
                       long* accepted = nullptr);

/// Running maxima of the model error over runs and steps.
struct ErrorStats {
  double max_inf = -1;
  Eigen::VectorXd max_abs, lo, hi;
  WorstCase argmax;
  std::vector<WorstCase> argmax_per_component;
  explicit ErrorStats(Eigen::Index n);
  /// Adds every step of a run; returns true if the run raised max_inf.
  bool add(const sim::L1Run& run, const Scenario& s);
};

/// The objective of one adversarial target with its exact gradient, by forward sensitivities
/// through the plain-double ℓ1 loop (plant M1, estimator M5, filter and control law M6).
///
/// The decision vector for target step k is z = [θ (n) | ξ | x0 (n) | r(0..k)] (dimension
/// 2n + 2 + k); evaluate() runs the loop for k + 1 steps from z and returns s·w_i(k) for
/// i < n, or s·e_u(k) = s·(u_a(k) − k_g r(k)) for i = n. The loop is piecewise polynomial in
/// z: its only kinks are the clips of the projection Π of (M5). On a piece the derivative is
/// exact (up to rounding); where a component of ρ̂ is clipped the derivative of that
/// component is 0, and at a pre-clip value exactly on a bound it is the interior one (a
/// one-sided derivative). No allocation after construction (one object per thread).
///
/// The value follows the order of operations of simulate_l1_loop but not Eigen's summation
/// order, so it may differ from simulate_scenario by rounding: callers that report a value
/// re-simulate with simulate_scenario.
class LoopGradient {
 public:
  LoopGradient(const DisturbanceSetup& setup, int k);
  Eigen::Index dim() const { return dim_; }
  /// s·w_i(k) (i < n) or s·e_u(k) (i = n); grad (dim() entries) when non-null. Returns −∞
  /// (and a zero gradient) when the run is not finite.
  /// The gradient by reverse mode (one forward pass that records the trajectory, one
  /// backward pass: a few simulations' worth of work for any number of variables).
  double evaluate(const double* z, int component, double sign, double* grad);
  /// The same by forward sensitivities (d tangent directions carried along): an independent
  /// derivation, kept for the tests.
  double evaluate_forward(const double* z, int component, double sign, double* grad);

 private:
  const DisturbanceSetup& setup_;
  int k_;
  Eigen::Index n_, m_, dim_;
  std::vector<double> x_, xp_, xn_, rho_, s_, sn_;
  std::vector<double> Dx_, Dxp_, Dxn_, Drho_, Ds_, Dsn_, Dua_, Duap_, Dv_, Deta_, Dg_, Dm_;
  std::vector<double> hx_, hrho_, hg_, hq_, ax_, aua_, arho_, as_;  // reverse mode: record, adjoints
  std::vector<char> hpass_;
};

/// Box-constrained maximisation by a projected limited-memory BFGS method in the coordinates
/// u = (z − lo) / (hi − lo) (variables with lo = hi stay fixed).
///
/// Each iteration takes the L-BFGS direction on the free variables (those not on a bound
/// that the gradient pushes against; the pairs are restricted to them), falls back to the
/// steepest ascent when that is not an ascent direction, and searches along the projected
/// arc z(α) = P(z + α d) with an Armijo condition (backtracking by halves). Pairs with
/// sᵀy <= 10⁻¹⁰ |s||y| are skipped (the function has kinks). `project` maps a box point
/// into the feasible set (identity when the set is the box; for a general X it may move the
/// x0 block); it must be idempotent on feasible points.
struct LbfgsOptions {
  int max_iterations = 40;
  int memory = 8;
  /// Converged when the projected gradient in the u coordinates has ∞-norm <= tolerance·max(1, |f|).
  double tolerance = 1e-8;
  /// Also converged when an accepted step raised f by at most this relative amount twice in a row.
  double f_tolerance = 1e-13;
  int max_backtracks = 40;
};
struct LbfgsResult {
  std::vector<double> z;       ///< the final iterate (feasible)
  double f = -std::numeric_limits<double>::infinity();
  int iterations = 0;
  bool converged = false;      ///< a stationarity test held (else: iteration limit or no ascent step found)
};
using ValueGradient = std::function<double(const std::vector<double>& z, std::vector<double>* grad)>;
using Projection = std::function<std::vector<double>(std::vector<double> z)>;
/// `stop` (may be empty) is called once per iteration (the time limit: it may throw).
LbfgsResult maximize_projected_lbfgs(const ValueGradient& f, const Projection& project,
                                     const std::vector<double>& lo, const std::vector<double>& hi,
                                     std::vector<double> z0, const LbfgsOptions& opt,
                                     const std::function<void()>& stop = {});

/// The step/component of the largest |w_i(k)| of a run.
WorstCase worst_of_run(const sim::L1Run& run, const Scenario& s);

}  // namespace tubecert::eval::detail
