// The wall-clock budget (include/tubecert/limits.h).
#include "tubecert/limits.h"

#include <atomic>
#include <chrono>
#include <cstdint>

#include <fmt/format.h>

namespace tubecert {

namespace {
std::atomic<std::int64_t> deadline_ns{0};  // steady_clock nanoseconds; 0: no limit
std::atomic<double> budget_s{0};

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

void set_time_limit(double seconds) {
  budget_s = seconds;
  deadline_ns = seconds > 0 ? now_ns() + static_cast<std::int64_t>(seconds * 1e9) : 0;
}

bool time_limit_reached() {
  const std::int64_t d = deadline_ns.load(std::memory_order_relaxed);
  return d != 0 && now_ns() >= d;
}

void check_time_limit(const std::string& where) {
  if (!time_limit_reached()) return;
  throw LimitError(fmt::format("the time limit of {:g} s was reached in {}; nothing was delivered (raise --time-limit, "
                               "or make the problem cheaper: a larger mrpi_epsilon, a shorter horizon, coarser data)",
                               budget_s.load(), where));
}

}  // namespace tubecert
