// Helpers shared by the disturbance estimators (src/eval/disturbance*.cpp); not installed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>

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

/// The step/component of the largest |w_i(k)| of a run.
WorstCase worst_of_run(const sim::L1Run& run, const Scenario& s);

}  // namespace tubecert::eval::detail
