// Shared helpers of the tests that run the tubecert program (TUBECERT_CLI).
#pragma once

#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tubecert_test {

struct CliRun {
  int status = -1;   ///< exit status (-1 when the program did not exit normally)
  std::string out;   ///< its stdout (stderr is discarded)
};

/// Runs a shell command line and returns its exit status and stdout (redirect stderr in the
/// command itself, e.g. "2>&1 >/dev/null" to read stderr instead).
inline CliRun run_shell(const std::string& command) {
  CliRun r;
  FILE* p = popen(command.c_str(), "r");
  BOOST_REQUIRE(p != nullptr);
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// Runs `tubecert <args>` through the shell (stderr discarded).
inline CliRun run_cli(const std::string& args) { return run_shell(std::string(TUBECERT_CLI) + " " + args + " 2>/dev/null"); }

/// Runs `tubecert <args>` through the shell; `out` holds its stderr (stdout discarded).
inline CliRun run_cli_stderr(const std::string& args) {
  return run_shell(std::string(TUBECERT_CLI) + " " + args + " 2>&1 >/dev/null");
}

/// The exit status and stderr of `tubecert <args>` (stdout discarded).
struct Outcome {
  int status;
  std::string err;
};
inline Outcome run_err(const std::string& args) {
  const CliRun r = run_cli_stderr(args);
  return {r.status, r.out};
}

/// A fresh, empty directory <system temp>/tubecert_<build>_<tag>_<name> (whatever was there is
/// removed). `tag` names the test file, `name` the use, so tests that CTest runs in parallel never
/// share one; <build> is the name of the build directory (of TUBECERT_CLI), so the suites of two
/// build trees (build, build-sanitize) run at once do not either.
inline std::filesystem::path fresh_temp_dir(const std::string& tag, const std::string& name) {
  const std::string build = std::filesystem::path(TUBECERT_CLI).parent_path().filename().string();
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("tubecert_" + build + "_" + tag + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace tubecert_test
