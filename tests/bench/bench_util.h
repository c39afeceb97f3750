// What the set benchmarks share: a stopwatch, and the loop over the problem files named on the
// command line (a default when none is) and over their models whose tube fits.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"

namespace tubecert_bench {

/// Wall-clock seconds of one call of f.
template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The files, or examples/<fallback>.yaml when there are none.
inline std::vector<std::string> problem_files(std::vector<std::string> files, const std::string& fallback) {
  if (files.empty()) files.push_back(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + fallback + ".yaml");
  return files;
}

/// Calls f(design, outcome) for each model of each file whose tube fits (outcome.sets set).
template <class F>
void for_each_model(const std::vector<std::string>& files, const tubecert::SetBundleOptions& options, F&& f) {
  for (const std::string& file : files) {
    const tubecert::design::Design d = tubecert::design::make_design(tubecert::io::load_problem(file));
    for (const tubecert::design::TubeSetsOutcome& o : tubecert::design::compute_tube_sets_each(d, options))
      if (o.sets) f(d, o);
  }
}

}  // namespace tubecert_bench
