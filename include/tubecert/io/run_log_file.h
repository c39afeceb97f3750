// Run-log files (docs/check-run.md): a closed-loop run as CSV (a header row naming the
// columns) or JSON (an object of arrays, one per column), read into a sim::RunLog for
// `tubecert check-run` and `certify --run`, and written by `simulate --out`.
//
// Columns (names case-insensitive; any other column is ignored and listed):
//   k            the step, consecutive integers (or t: timestamps, equally spaced by the problem
//                file's plant.sample_time; the first row is then k = 0)
//   x1 … xn      the state x(k) (all n required)
//   u            the plant input u(k) (required)
//   v            the outer signal v(k) (required unless it equals u: model rmpc with k_m = 0)
//   ua           the ℓ1 layer's output u_a(k) (optional; RMPC-ℓ1's e_u(k) = u_a − k_g v)
//   xbar1 … xbarn, vbar   the nominal x̄0*(k), ū0*(k) of a tube controller (optional, xbar all
//                or none; vbar needs xbar)
// Every cell is a decimal number (the nearest double is the value, taken exactly); the nominal
// columns may also hold exact fractions p/q. The last row may leave u, v, ua and the nominal
// columns empty together (the final state); every other cell must be filled. NaN, inf, a gap
// in k, a missing column, a short row or a log longer than the limits is an InputError naming
// the file, the row and the column.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tubecert/geometry/rational.h"
#include "tubecert/problem.h"
#include "tubecert/sim/run_log.h"

namespace tubecert::io {

/// The largest log: a run of at most kMaxSimulationSteps steps (the limit of mpc.N), so at most
/// that many rows plus the final state, in at most kMaxRunLogBytes bytes.
inline constexpr std::size_t kMaxRunLogRows = static_cast<std::size_t>(kMaxSimulationSteps) + 1;
inline constexpr std::size_t kMaxRunLogBytes = std::size_t(256) << 20;

struct RunLogReadOptions {
  Eigen::Index n = 0;                  ///< the problem's state dimension
  std::optional<Rational> sample_time; ///< plant.sample_time, for a t column
  std::string problem_file;            ///< named in the message about a missing sample time
};

/// What was read besides the run.
struct RunLogFile {
  sim::RunLog log;
  std::string format;                   ///< "csv" or "json"
  std::vector<std::string> columns;     ///< the columns used, in the file's order
  std::vector<std::string> ignored;     ///< the columns ignored (unknown names)
  bool timestamps = false;              ///< the steps came from a t column
};

/// Reads `path` (at most kMaxRunLogBytes; a regular file): JSON when its first non-blank byte
/// is '{', CSV otherwise. Throws InputError(path, "row R (line L), column C", …).
RunLogFile read_run_log(const std::string& path, const RunLogReadOptions& options);
/// The same from text (`file_name` only for messages).
RunLogFile parse_run_log(std::string_view text, const std::string& file_name, const RunLogReadOptions& options);

/// The log as CSV: comment lines (# …: what wrote it, `# model: …`, `# controller: …`, the
/// notes), the header, one row per state; doubles in the shortest text that reads back as the
/// same double, exact nominal values as p/q. A run that left the finite numbers is written up to
/// its last finite state, with a note.
std::string run_log_csv(const sim::RunLog& log, const std::string& source);

/// plant.sample_time of a problem file that load_problem has accepted (none when absent).
std::optional<Rational> read_sample_time(const std::string& problem_path);

}  // namespace tubecert::io
