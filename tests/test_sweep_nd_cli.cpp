// `tubecert sweep` in three dimensions (examples/three_state.yaml, Z kept as a zonotope): the
// grid of METHOD §5 in 3-D, the runs certified with Z's rows, the validation with the rows of
// K_H = K̄_H ⊕ Z. Two independent answers to "is x0 in K_H?" must agree at every grid point:
// the RMPC's QP (floating point, feasible iff a nominal plan from K̄_H and x0 − x̄0 ∈ Z exist)
// and the exact rows of K̄_H ⊕ Z.
#include <boost/test/unit_test.hpp>

#include <nlohmann/json.hpp>

#include "cli_run.h"

using tubecert_test::run_cli;

BOOST_AUTO_TEST_CASE(three_state_sweep_validates_with_the_implicit_K_H) {
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml";
  const tubecert_test::CliRun r = run_cli("sweep " + file + " --grid-step 1.5 --controllers RMPC,RMPC-L1 --json");
  BOOST_TEST(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  BOOST_TEST(j["n_grid"].get<int>() == 125);  // 5 × 5 × 5 points of [-3, 3]^3
  BOOST_TEST(j["K_H_area"]["RMPC"].is_null());  // K_H kept as a sum: no volume
  BOOST_TEST(j["measure"] == "volume");
  BOOST_TEST(j["area_X"].get<double>() == 216.0);  // [-3, 3]^3
  for (const char* c : {"RMPC", "RMPC-L1"}) {
    BOOST_TEST_CONTEXT(c) {
      const nlohmann::json& v = j["validation"][c];
      const nlohmann::json& o = j["controllers"][c];
      BOOST_TEST(v["holds"].get<bool>());
      // (M22) in 3-D: a positive volume within X's.
      BOOST_TEST(o["area"].get<double>() > 0);
      BOOST_TEST(o["area"].get<double>() <= 216.0);
      BOOST_TEST(o["area_pct_of_rmpc_l1"].is_null());
      BOOST_TEST(v["feasible_outside_K_H"].empty());
      BOOST_TEST(v["n_in_K_H"].get<int>() > 0);
      // QP feasibility (the outer signal in V: what the tube guarantees) and the exact rows agree.
      BOOST_TEST(o["n_feasible_outer"].get<int>() == v["n_in_K_H"].get<int>());
      // The points of K_H that are not `feasible` are exactly those where u = v − k_mᵀx left U.
      BOOST_TEST(v["in_K_H_infeasible"].size() ==
                 static_cast<std::size_t>(v["n_in_K_H"].get<int>() - o["n_feasible"].get<int>()));
    }
  }
}
