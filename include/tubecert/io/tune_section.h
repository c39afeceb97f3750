// The `tune:` section of a problem file and the --vary option of `tubecert tune` (docs/tune.md,
// docs/problem-file.md "tune"): which problem-file keys the design search may change, over which
// range, and the search's defaults. This is the format only; the search is tubecert::tune.
//
// A key is written as its problem-file path (or a short form):
//   l1.filter.first_order.omega   (omega)          the bandwidth ω of the first-order filter (M7)
//   l1.filter.poles[i]            (poles[i])       pole i of the all-pole filter Π (1 − p_i)/(z − p_i)
//   l1.lyapunov_R                 (lyapunov_R)     a factor s: R = s · (the file's R) (M11)
//   l1.lyapunov_R.diag[i]         (lyapunov_R.diag[i])
//   l1.cbar[i], i >= 1            (cbar[i])        a coefficient of c̄, which fixes c0 = N⁻ᵀc̄ (M16)
//   mpc.Q                         (Q)              a factor s: Q = s · (the file's Q)
//   mpc.Q.diag[i]                 (Q.diag[i])
//   mpc.R                         (R)              the LQR / MPC input weight
//   mpc.H                         (H)              the horizon (an integer)
//   mpc.mrpi_epsilon              (mrpi_epsilon)   ε of (M20)
// Errors are InputError: for the file "<file>: tune.vary.<key>[.lo]: expected …, got …", for the
// command line the key is "--vary".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tubecert/problem.h"

namespace tubecert::io {

enum class TuneKeyKind {
  Omega,
  FilterPole,
  LyapunovScale,
  LyapunovDiag,
  CbarCoefficient,
  QScale,
  QDiag,
  R,
  Horizon,
  MrpiEpsilon
};

/// A key the search may vary.
struct TuneKey {
  TuneKeyKind kind = TuneKeyKind::Omega;
  int index = -1;  ///< the [i] of the indexed keys, -1 otherwise
  /// The canonical problem-file path, e.g. "l1.filter.first_order.omega", "mpc.Q.diag[1]".
  std::string name() const;
  bool integer() const { return kind == TuneKeyKind::Horizon; }
  bool operator==(const TuneKey&) const = default;
};

/// The key named by `text` (canonical or short form), or none.
std::optional<TuneKey> parse_tune_key(std::string_view text);

/// The keys in words, for messages.
std::string tune_key_list();

/// How a range is sampled: Linear in the value, Log in its logarithm (the default for the
/// weights and ε, which span decades), Auto the key's default.
enum class TuneScale { Auto, Linear, Log };

struct TuneRange {
  TuneKey key;
  Rational lo, hi;
  TuneScale scale = TuneScale::Auto;
  /// The scale used: `scale`, or the key's default for Auto.
  TuneScale effective_scale() const;
};

/// The objectives `tune` knows, by name (docs/tune.md): kh_volume, feasible_fraction, gamma0,
/// modeling_error, w_l1.
const std::vector<std::string>& tune_objective_names();

/// The `tune:` section. Every field is optional; `present` says whether the file had the section.
struct TuneSection {
  bool present = false;
  std::vector<TuneRange> vary;
  std::vector<std::string> objectives;  ///< one or two names
  std::optional<std::string> model;     ///< rmpc or rmpc_l1
  std::optional<std::int64_t> budget, seed;
};

/// The checks of one range for a problem with n states: lo < hi, the key's domain (0 < ω < 2,
/// |p_i| < 1, weights and ε positive, H an integer in [1, 1000], indices in range), log scale
/// only with lo > 0. Throws InputError(file, key_path, …); key_path is where the range was given
/// ("tune.vary.mpc.R" or "--vary").
void check_tune_range(const TuneRange& range, Eigen::Index n, const std::string& file, const std::string& key_path);

/// The --vary option: a comma-separated list of KEY or KEY=LO:HI or KEY=LO:HI:SCALE (SCALE lin or
/// log; numbers by the problem file's rule). A KEY without a range takes it from the tune: section.
struct VaryItem {
  TuneKey key;
  std::optional<TuneRange> range;
};
std::vector<VaryItem> parse_vary_option(const std::string& text, Eigen::Index n);

/// A problem file with its `tune:` section (load_problem reads and checks the section too, and
/// drops it).
struct ProblemWithTune {
  Problem problem;
  TuneSection tune;
};
ProblemWithTune load_problem_with_tune(const std::string& path);
ProblemWithTune parse_problem_with_tune(const std::string& yaml_text, const std::string& file_name);

}  // namespace tubecert::io
