// A wall-clock budget for the long exact computations (issue 12, "limits instead of runaway
// work"). The CLI sets it from --time-limit; the iterative constructions (the mRPI index search
// and its Minkowski sums, Gilbert–Tan, the Pre recursion) check it at every step, so a problem
// that would run for hours (a tiny ε, A_K near marginal stability) ends with a message that
// names the limit, where it was reached and what to change, and exit status 3 — never a
// silently truncated result.
#pragma once

#include <stdexcept>
#include <string>

namespace tubecert {

/// A limit was reached: the computation stopped and delivered nothing.
class LimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Sets the budget to `seconds` from now (<= 0: no limit, the default). Process-wide.
void set_time_limit(double seconds);

/// Throws LimitError when the budget is spent, naming `where` (e.g. "mrpi: term s = 340").
void check_time_limit(const std::string& where);

/// Whether the budget is spent (cheap: one clock read).
bool time_limit_reached();

}  // namespace tubecert
