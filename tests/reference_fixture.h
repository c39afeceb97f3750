// The reference example with its design and both tube models' sets, computed once per test
// program (shared by the tests that run controllers on it), and the other shipped examples the
// same way.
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

/// A shipped example (examples/<name>.yaml) with its design and both tube models' sets.
struct ExampleFixture {
  tubecert::design::Design d;
  tubecert::design::ModelSets sets;
};

inline ExampleFixture load_example(const std::string& name, const tubecert::design::DesignOptions& options = {}) {
  ExampleFixture t{tubecert::design::make_design(
                       tubecert::io::load_problem(std::string(TUBECERT_SOURCE_DIR) + "/examples/" + name + ".yaml"), options),
                   {}};
  t.sets = tubecert::design::compute_tube_sets(t.d);
  return t;
}

/// examples/three_state.yaml (n = 3, Z as a zonotope), computed once per test program.
inline const ExampleFixture& three_state() {
  static const ExampleFixture f = load_example("three_state");
  return f;
}

}  // namespace tubecert_test
