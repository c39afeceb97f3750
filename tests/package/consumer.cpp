// Uses the installed headers and libraries only: load a problem, derive its design, count the
// proof-check scenarios. Prints "k_g = 5/17 scenarios = N" for the reference example.
#include <iostream>

#include "tubecert/design/design.h"
#include "tubecert/io/problem_file.h"
#include "tubecert/proofs_check/scenarios.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const tubecert::Problem p = tubecert::io::load_problem(argv[1]);
  const tubecert::design::Design d = tubecert::design::make_design(p, tubecert::design::DesignOptions::loop_only());
  const auto scenarios = tubecert::proofs::make_scenarios(p, tubecert::proofs::ScenarioOptions{});
  std::cout << "k_g = " << d.k_g.get_str() << " scenarios = " << scenarios.size() << "\n";
  return scenarios.empty() ? 1 : 0;
}
