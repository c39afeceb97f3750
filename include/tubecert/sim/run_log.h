// A closed-loop run as a log of columns (docs/check-run.md): what `tubecert simulate --out`
// writes for each run and what `tubecert check-run` certifies, whether the run came from
// tubecert or from a controller run elsewhere (io/run_log_file.h reads and writes the files).
//
// Row i holds x(k_i); the rows are consecutive steps, k_{i+1} = k_i + 1. A row with an input
// is a step: u(k), and when logged v(k), u_a(k), the nominal x̄0*(k) and ū0*(k). The last row
// may be the final state alone (no input): a run of N steps has N + 1 rows and N steps.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tubecert/geometry/rational.h"
#include "tubecert/sim/closed_loop.h"

namespace tubecert::sim {

struct RunLog {
  Eigen::Index n = 0;
  std::vector<std::int64_t> k;     ///< one per row
  std::vector<Eigen::VectorXd> x;  ///< x(k), one per row
  // One per step (the first steps() rows); empty when the log has no such column.
  std::vector<double> u;           ///< plant input (always present)
  std::vector<double> v;           ///< outer signal
  std::vector<double> u_a;         ///< the ℓ1 layer's output
  std::vector<Eigen::VectorXd> xbar;  ///< nominal x̄0*(k) (nearest doubles)
  std::vector<double> vbar;           ///< nominal ū0*(k) (needs xbar)
  /// A nominal value given exactly (a fraction p/q in the log; an exact plan of the exact
  /// fallback, control/exact_plan.h): per step, empty or that step's exact value. Sized like
  /// xbar and vbar when any step has one, empty otherwise.
  std::vector<std::optional<QVector>> xbar_exact;
  std::vector<std::optional<Rational>> vbar_exact;
  /// What the log says about itself (a CSV comment "# model: …", a JSON key): "" when not said.
  std::string model, controller;
  /// Free text about the run (CSV comment lines), e.g. why it ended before N steps.
  std::vector<std::string> notes;

  std::size_t rows() const { return x.size(); }
  std::size_t steps() const { return u.size(); }
  bool has_v() const { return !v.empty(); }
  bool has_u_a() const { return !u_a.empty(); }
  bool has_nominal() const { return !xbar.empty(); }
  bool has_vbar() const { return !vbar.empty(); }
};

/// run_closed_loop (sim/closed_loop.h) that also logs the run: x(0..last), and per step taken
/// u, v, u_a (with the ℓ1 layer) and, for tube runs, the plan x̄0*, ū0* (exact where the plan
/// is). `log` may be nullptr; the run is the same either way.
ClosedLoopRun run_closed_loop(const ClosedLoopSpec& spec, OuterController* outer, const Eigen::VectorXd& x0,
                              RunLog* log);

}  // namespace tubecert::sim
