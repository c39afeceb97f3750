// The reference example with its design and both tube models' sets, computed once per test
// program (shared by the tests that run controllers on it).
#pragma once

#include <string>
#include <vector>

#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"

namespace tubecert_test {

struct ReferenceFixture {
  tubecert::Problem p = tubecert::io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml");
  tubecert::design::Design d = tubecert::design::make_design(p);
  tubecert::design::ModelSets sets = tubecert::design::compute_tube_sets(d);
};

inline const ReferenceFixture& reference() {
  static const ReferenceFixture f;
  return f;
}

}  // namespace tubecert_test
