// A budget object for one computation: what the long exact stages may spend (wall-clock
// seconds and the size limits of limits.h), passed in a call's options instead of set
// process-wide beforehand.
//
// The checks deep in the exact code (check_time_limit, check_facet_count, ...) read the one
// budget in force in the process. BudgetScope puts a Budget in force for its lifetime and
// puts back the one before when it ends (also when the computation throws). One scope at a
// time: a second scope while one lives is refused, since two computations with their own
// budgets in one process would read each other's.
#pragma once

#include <cstdint>

#include "tubecert/limits.h"

namespace tubecert {

struct Budget {
  /// Wall-clock seconds from the start of the call; <= 0: no time limit.
  double seconds = 0;
  /// Facets, vertices and bits of the exact sets (0: no limit for that field).
  SizeLimits sizes{};
  /// Throws std::invalid_argument naming the field when seconds is NaN or a size limit is
  /// negative.
  void validate() const;
};

class BudgetScope {
 public:
  /// Validates `budget` and puts it in force. Throws std::logic_error when another BudgetScope
  /// lives (on any thread).
  explicit BudgetScope(const Budget& budget);
  ~BudgetScope();
  BudgetScope(const BudgetScope&) = delete;
  BudgetScope& operator=(const BudgetScope&) = delete;

 private:
  std::int64_t saved_deadline_ns_ = 0;
  double saved_seconds_ = 0;
  SizeLimits saved_sizes_;
};

}  // namespace tubecert
