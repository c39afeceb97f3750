// The budgets of the long exact computations (include/tubecert/limits.h).
#include "tubecert/limits.h"

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <chrono>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "tubecert/budget.h"

namespace tubecert {

namespace {
std::atomic<std::int64_t> deadline_ns{0};  // steady_clock nanoseconds; 0: no limit
std::atomic<double> budget_s{0};
SizeLimits g_size_limits;
std::atomic<bool> g_scope_alive{false};  // a BudgetScope lives
thread_local std::vector<std::string> t_stages;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string in_stage() {
  const std::string s = LimitStage::current();
  return s.empty() ? std::string() : ", in " + s;
}

[[noreturn]] void size_limit_reached(const char* field, const char* option, std::int64_t limit, std::int64_t value,
                                     const char* unit, const std::string& what, const char* with = "with") {
  throw LimitError(fmt::format("the limit {} = {} ({}) was reached: {} {} {} {}{}; nothing was delivered (raise {}, "
                               "0 for no limit, or make the problem smaller: a larger mrpi_epsilon, a shorter "
                               "horizon, shorter decimals in the problem file)",
                               field, limit, option, what, with, value, unit, in_stage(), option));
}
}  // namespace

void set_time_limit(double seconds) {
  budget_s = seconds;
  // A budget past the int64 nanosecond clock's range (about 292 years) is no limit at all.
  const std::int64_t now = now_ns(), max = std::numeric_limits<std::int64_t>::max();
  const double ns = seconds * 1e9;
  deadline_ns = !(seconds > 0) ? 0 : ns >= static_cast<double>(max - now) ? max : now + static_cast<std::int64_t>(ns);
}

bool time_limit_reached() {
  const std::int64_t d = deadline_ns.load(std::memory_order_relaxed);
  return d != 0 && now_ns() >= d;
}

void check_time_limit(const std::string& where, const char* cheaper) {
  if (!time_limit_reached()) return;
  throw LimitError(fmt::format("the time limit of {:g} s was reached in {}{}; nothing was delivered (raise --time-limit, "
                               "or make it cheaper: {})",
                               budget_s.load(), where, in_stage(), cheaper));
}

void set_size_limits(const SizeLimits& limits) { g_size_limits = limits; }

void Budget::validate() const {
  if (std::isnan(seconds)) throw std::invalid_argument("Budget: seconds is NaN (<= 0 means no time limit)");
  const std::pair<const char*, std::int64_t> fields[] = {
      {"max_facets", sizes.max_facets}, {"max_vertices", sizes.max_vertices}, {"max_bits", sizes.max_bits}};
  for (const auto& [name, value] : fields)
    if (value < 0) throw std::invalid_argument(fmt::format("Budget: sizes.{} = {} is negative (0 means no limit)", name, value));
}

BudgetScope::BudgetScope(const Budget& budget) {
  budget.validate();
  if (g_scope_alive.exchange(true))
    throw std::logic_error("BudgetScope: another computation's budget is in force in this process");
  saved_deadline_ns_ = deadline_ns.load();
  saved_seconds_ = budget_s.load();
  saved_sizes_ = g_size_limits;
  set_time_limit(budget.seconds);
  g_size_limits = budget.sizes;
}

BudgetScope::~BudgetScope() {
  deadline_ns = saved_deadline_ns_;
  budget_s = saved_seconds_;
  g_size_limits = saved_sizes_;
  g_scope_alive = false;
}
const SizeLimits& size_limits() { return g_size_limits; }

void check_facet_count(std::int64_t count, const std::string& what) {
  const std::int64_t m = g_size_limits.max_facets;
  if (m > 0 && count > m) size_limit_reached("max_facets", "--max-facets", m, count, "facets", what);
}

void check_facet_bound(std::int64_t bound, const std::string& what) {
  const std::int64_t m = g_size_limits.max_facets;
  if (m > 0 && bound > m) size_limit_reached("max_facets", "--max-facets", m, bound, "facets", what, "would have up to");
}

void check_vertex_count(std::int64_t count, const std::string& what) {
  const std::int64_t m = g_size_limits.max_vertices;
  if (m > 0 && count > m) size_limit_reached("max_vertices", "--max-vertices", m, count, "vertices", what);
}

void check_bit_length(std::int64_t bits, const std::string& what) {
  const std::int64_t m = g_size_limits.max_bits;
  if (m > 0 && bits > m) size_limit_reached("max_bits", "--max-bits", m, bits, "bits in one number", what);
}

LimitStage::LimitStage(std::string name) { t_stages.push_back(std::move(name)); }
LimitStage::~LimitStage() { t_stages.pop_back(); }

std::string LimitStage::current() {
  std::string s;
  for (const auto& n : t_stages) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace tubecert
