// Shared helpers of the tests that run the tubecert program (TUBECERT_CLI).
#pragma once

#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace tubecert_test {

struct CliRun {
  int status = -1;   ///< exit status (-1 when the program did not exit normally)
  std::string out;   ///< its stdout (stderr is discarded)
};

/// Runs `tubecert <args>` through the shell.
inline CliRun run_cli(const std::string& args) {
  CliRun r;
  FILE* p = popen((std::string(TUBECERT_CLI) + " " + args + " 2>/dev/null").c_str(), "r");
  BOOST_REQUIRE(p != nullptr);
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace tubecert_test
