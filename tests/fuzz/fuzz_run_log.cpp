// libFuzzer harness: the run-log reader of check-run, io::parse_run_log (CSV or JSON text ->
// sim::RunLog; docs/check-run.md).
//
// The first byte picks the state dimension n (1..4) and whether a sample time is given; the
// rest is the log's text. Oracle. Any byte string either
//   - reads into a RunLog that check_run_log can take: at least one row, one x of length n
//     and one consecutive k per row, u on every row or every row but the last, v, u_a, xbar
//     and vbar each absent or one per step, vbar only with xbar, exact nominal values sized
//     like the steps and equal to their doubles' nearest, every number finite; or
//   - is refused with tubecert::InputError naming the file.
// Any other exception, a crash, a sanitizer report or a hang is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "fuzz_util.h"
#include "tubecert/io/run_log_file.h"

namespace {

constexpr const char* kHarness = "fuzz_run_log";
constexpr const char* kFileName = "fuzz-run.csv";

void check_log(const tubecert::io::RunLogFile& f, Eigen::Index n) {
  const tubecert::sim::RunLog& log = f.log;
  const std::size_t R = log.rows(), S = log.steps();
  FUZZ_REQUIRE(log.n == n, "the log's n differs from the one asked for");
  FUZZ_REQUIRE(R >= 1 && R <= tubecert::io::kMaxRunLogRows, "a row count out of range: " + std::to_string(R));
  FUZZ_REQUIRE(S == R || S + 1 == R, "steps " + std::to_string(S) + " for " + std::to_string(R) + " rows");
  FUZZ_REQUIRE(log.k.size() == R, "k is not one per row");
  for (std::size_t i = 0; i < R; ++i) {
    FUZZ_REQUIRE(log.x[i].size() == n && log.x[i].allFinite(), "x at row " + std::to_string(i));
    FUZZ_REQUIRE(log.k[i] >= 0, "a negative k");
    if (i) FUZZ_REQUIRE(log.k[i] == log.k[i - 1] + 1, "k not consecutive at row " + std::to_string(i));
  }
  auto per_step = [&](const std::vector<double>& c, const char* name) {
    FUZZ_REQUIRE(c.empty() || c.size() == S, std::string(name) + " is neither absent nor one per step");
    for (double d : c) FUZZ_REQUIRE(std::isfinite(d), std::string(name) + " holds a non-finite number");
  };
  per_step(log.u, "u");
  FUZZ_REQUIRE(log.u.size() == S, "u is not one per step");
  per_step(log.v, "v");
  per_step(log.u_a, "u_a");
  per_step(log.vbar, "vbar");
  FUZZ_REQUIRE(log.xbar.empty() || log.xbar.size() == S, "xbar is neither absent nor one per step");
  for (const Eigen::VectorXd& xb : log.xbar) FUZZ_REQUIRE(xb.size() == n && xb.allFinite(), "an xbar entry");
  FUZZ_REQUIRE(log.vbar.empty() || !log.xbar.empty(), "vbar without xbar");
  FUZZ_REQUIRE(log.xbar_exact.empty() || log.xbar_exact.size() == S, "xbar_exact sized unlike the steps");
  FUZZ_REQUIRE(log.vbar_exact.empty() || log.vbar_exact.size() == S, "vbar_exact sized unlike the steps");
  for (std::size_t i = 0; i < log.xbar_exact.size(); ++i) {
    if (!log.xbar_exact[i]) continue;
    FUZZ_REQUIRE(!log.xbar.empty() && log.xbar_exact[i]->size() == n, "an exact xbar without its doubles");
    for (Eigen::Index j = 0; j < n; ++j)
      FUZZ_REQUIRE(tubecert::to_double((*log.xbar_exact[i])(j)) == log.xbar[i](j),
                   "an exact xbar entry whose nearest double is not the logged one");
  }
  for (std::size_t i = 0; i < log.vbar_exact.size(); ++i)
    if (log.vbar_exact[i])
      FUZZ_REQUIRE(!log.vbar.empty() && tubecert::to_double(*log.vbar_exact[i]) == log.vbar[i],
                   "an exact vbar whose nearest double is not the logged one");
  FUZZ_REQUIRE(f.format == "csv" || f.format == "json", "an unknown format");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > tubecert::io::kMaxRunLogBytes) return 0;
  tubecert::io::RunLogReadOptions o;
  o.n = 1 + data[0] % 4;
  if (data[0] & 0x10) o.sample_time = tubecert::Rational(1, 10);
  o.problem_file = "fuzz-problem.yaml";
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    check_log(tubecert::io::parse_run_log(text, kFileName, o), o.n);
  } catch (const tubecert::InputError& e) {
    FUZZ_REQUIRE(std::string(e.what()).rfind(kFileName, 0) == 0,
                 std::string("an InputError that does not open with the file: ") + e.what());
  } catch (const std::exception& e) {
    FUZZ_REQUIRE(false, std::string("an exception other than InputError: ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    FUZZ_REQUIRE(false, "a non-std exception escaped parse_run_log");
  }
  return 0;
}
