// Uses the installed headers and libraries only: load a problem, derive its design, count the
// proof-check scenarios. For the reference example it checks k_g = 5/17 (by hand:
// cᵀ(I − A)⁻¹b = 3.4) and that scenarios exist, and prints "k_g = 5/17 scenarios = N".
#include <cstdlib>
#include <iostream>

#include "tubecert/design/design.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/proofs_check/scenarios.h"

// The consumer's one assertion: a failed condition ends it with status 1.
#define REQUIRE(cond)                                              \
  do {                                                             \
    if (!(cond)) {                                                 \
      std::cerr << "consumer: check failed: " #cond "\n";          \
      std::exit(1);                                                \
    }                                                              \
  } while (0)

int main(int argc, char** argv) {
  REQUIRE(argc == 2);
  const tubecert::Problem p = tubecert::io::load_problem(argv[1]);
  const tubecert::design::Design d = tubecert::design::make_design(p, tubecert::design::DesignOptions::loop_only());
  const auto scenarios = tubecert::proofs::make_scenarios(p, tubecert::proofs::ScenarioOptions{});
  REQUIRE(d.k_g == tubecert::Rational(5, 17));
  REQUIRE(!scenarios.empty());
  std::cout << "k_g = " << d.k_g.get_str() << " scenarios = " << scenarios.size() << "\n";
  return 0;
}
