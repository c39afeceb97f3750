// Budgets for the long exact computations. Exact sets can grow without bound (a slow pole makes
// the mRPI sum need thousands of terms, a Pontryagin difference can multiply facets, rationals
// can gain bits at every step), so a run that the machine cannot finish must stop early, say
// why and what to change, instead of running for hours or meeting the out-of-memory killer.
//
// Two kinds, both process-wide and set by the CLI's global options:
//   * a wall-clock budget (--time-limit): the iterative constructions (the mRPI index search
//     and its Minkowski sums, Gilbert–Tan, the Pre recursion) check it at every step;
//   * size limits (--max-facets, --max-vertices, --max-bits): every exact polytope checks its
//     canonical forms when they are formed, and the mRPI generators their bit lengths, so a
//     set that grows past what the machine can handle stops at once instead of after minutes.
// Reaching a limit throws LimitError, whose message names the limit, the value reached, the
// stage that was running (LimitStage) and what to change; the CLI reports it with exit status 3.
// Nothing is ever delivered truncated.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "tubecert/error.h"

namespace tubecert {

/// A limit was reached (ErrorKind::Limit, exit status 3): the computation stopped and
/// delivered nothing.
class LimitError : public Error {
 public:
  explicit LimitError(const std::string& what) : Error(ErrorKind::Limit, what) {}
};

/// Sets the budget to `seconds` from now (<= 0: no limit, the default). Process-wide.
void set_time_limit(double seconds);

/// Throws LimitError when the budget is spent, naming `where` (e.g. "mrpi: term s = 340") and
/// what makes that stage cheaper (`cheaper`; the default speaks of the exact set computations).
void check_time_limit(const std::string& where,
                      const char* cheaper = "a larger mrpi_epsilon, a shorter horizon, coarser data");

/// Whether the budget is spent (cheap: one clock read).
bool time_limit_reached();

/// Size limits of the exact sets. 0 means "no limit" for each field. The defaults are far
/// above what the shipped examples reach (docs/reliability.md gives both) and well below what
/// exhausts memory or time on a 2-core machine.
struct SizeLimits {
  std::int64_t max_facets = 200000;    ///< facets (inequality rows) of any one polytope
  std::int64_t max_vertices = 200000;  ///< vertices of any one polytope
  std::int64_t max_bits = 200000;      ///< bits of any numerator or denominator of a set's data
};

/// Replaces the process-wide size limits (not thread-safe against concurrent checks: set them
/// before the computation starts, as the CLI does).
void set_size_limits(const SizeLimits& limits);
const SizeLimits& size_limits();

/// Throw LimitError if `count` exceeds the limit; `what` names the object ("a polytope in R^4").
void check_facet_count(std::int64_t count, const std::string& what);
void check_vertex_count(std::int64_t count, const std::string& what);
/// Before a set is formed: throw LimitError if its known upper bound on facets exceeds the limit.
void check_facet_bound(std::int64_t bound, const std::string& what);
void check_bit_length(std::int64_t bits, const std::string& what);

/// Names the stage running on this thread while it lives (nestable: the messages join the
/// open stages, outermost first, e.g. "model rmpc_l1, the Pre recursion (M24)").
class LimitStage {
 public:
  explicit LimitStage(std::string name);
  ~LimitStage();
  LimitStage(const LimitStage&) = delete;
  LimitStage& operator=(const LimitStage&) = delete;

  /// The open stages of this thread, joined by ", " ("" when none is open).
  static std::string current();
};

}  // namespace tubecert
