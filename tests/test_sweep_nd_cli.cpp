// The closed-loop commands in n >= 3 (Z kept as a zonotope). `tubecert sweep` on
// examples/three_state.yaml: the grid of docs/method.md §5 in 3-D, the runs certified by Z's exact
// membership test, the validation by that of K_H = K̄_H ⊕ Z (both by LP there). Two independent
// answers to "is x0 in K_H?" must agree at every grid point: the RMPC's QP (floating point,
// feasible iff a nominal plan from K̄_H and x0 − x̄0 ∈ Z exist) and the exact test of K̄_H ⊕ Z.
// `tubecert simulate` on examples/six_state.yaml: every certificate holds in R^6.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_run.h"

using tubecert_test::run_cli;

BOOST_AUTO_TEST_CASE(three_state_sweep_validates_with_the_implicit_K_H) {
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml";
  const tubecert_test::CliRun r = run_cli("sweep " + file + " --grid-step 1.5 --controllers RMPC,RMPC-L1 --json");
  BOOST_TEST(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  BOOST_TEST(j["n_grid"].get<int>() == 125);  // 5 × 5 × 5 points of [-3, 3]^3
  BOOST_TEST(j["measure"] == "volume");
  BOOST_TEST(j["area_X"].get<double>() == 216.0);  // [-3, 3]^3
  // K_H kept as a sum: its volume is a proven enclosure (interval arithmetic over all 333 / 198
  // generators), tight, with the midpoint reported; K̄_H ⊂ K_H ⊆ X bounds it independently
  // (RMPC's vol K̄_6 = 149.02, printed by `tubecert sets`).
  for (const char* c : {"RMPC", "RMPC-L1"}) {
    const nlohmann::json& b = j["K_H_area_bounds"][c];
    const double lo = b["lo"].get<double>(), hi = b["hi"].get<double>(), mid = j["K_H_area"][c].get<double>();
    BOOST_TEST(lo <= mid);
    BOOST_TEST(mid <= hi);
    BOOST_TEST(hi - lo <= 1e-12 * hi);
    BOOST_TEST(hi < 216.0);
    BOOST_TEST(b["method"].get<std::string>().find("interval arithmetic over all") != std::string::npos);
  }
  BOOST_TEST(j["K_H_area"]["RMPC"].get<double>() > 149.02);
  BOOST_TEST(j["controllers"]["RMPC-L1"]["area_K_H_pct_of_rmpc_l1"].get<double>() == 100.0);
  for (const char* c : {"RMPC", "RMPC-L1"}) {
    BOOST_TEST_CONTEXT(c) {
      const nlohmann::json& v = j["validation"][c];
      const nlohmann::json& o = j["controllers"][c];
      BOOST_TEST(v["holds"].get<bool>());
      // (M22) in 3-D: a positive volume within X's.
      BOOST_TEST(o["area"].get<double>() > 0);
      BOOST_TEST(o["area"].get<double>() <= 216.0);
      BOOST_TEST(o["area_pct_of_rmpc_l1"].get<double>() > 0);
      BOOST_TEST(v["feasible_outside_K_H"].empty());
      BOOST_TEST(v["n_in_K_H"].get<int>() > 0);
      // QP feasibility (the outer signal in V: what the tube guarantees) and the exact rows agree.
      BOOST_TEST(o["n_feasible_outer"].get<int>() == v["n_in_K_H"].get<int>());
      // The points of K_H that are not `feasible` are exactly those where u = v − k_mᵀx left U.
      BOOST_TEST(v["in_K_H_infeasible"].size() ==
                 static_cast<std::size_t>(v["n_in_K_H"].get<int>() - o["n_feasible"].get<int>()));
      // X̄, V̄, Ū rounded inwards (their exact offsets need 3285 / 2189 bits, more than the
      // default budget): K_H lies strictly inside X, so every grid point on X's faces is outside
      // it and counted as exposed to the rounding: 5³ − 3³ = 98.
      BOOST_TEST(v["rounding_exposed_outside_K_H"].get<int>() == 98);
    }
  }
}

// The n = 3 RMPC controllers solve their QPs over a pool of Z's facet rows; a pool kept from one
// run to the next made a run's last bits depend on the runs its thread had done before (three_state
// at this grid: RMPC's cost_max differed between --threads 1 and 2). Every run now starts from an
// empty pool: the JSON is the same for one thread, two threads and two shards merged.
BOOST_AUTO_TEST_CASE(three_state_sweep_is_the_same_for_any_threads_and_shards) {
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml";
  const std::string args = "sweep " + file + " --grid-step 1 --controllers RMPC,RMPC-L1 --json";
  const auto comparable = [](const std::string& out) {
    nlohmann::json j = nlohmann::json::parse(out);
    for (const char* k : {"seconds", "timings", "command", "tubecert_version"}) j.erase(k);
    return j.dump();
  };
  const tubecert_test::CliRun one = run_cli(args + " --threads 1");
  BOOST_TEST_REQUIRE(one.status == 0);
  const std::string ref = comparable(one.out);
  const tubecert_test::CliRun two = run_cli(args + " --threads 2");
  BOOST_TEST_REQUIRE(two.status == 0);
  BOOST_TEST(comparable(two.out) == ref);
  const std::filesystem::path dir = tubecert_test::fresh_temp_dir("sweep_nd_cli", "three_state_shards");
  for (const char* s : {"1/2", "2/2"})
    BOOST_TEST_REQUIRE(run_cli("--out " + dir.string() + " " + args + " --threads 2 --shard " + s).status == 0);
  const tubecert_test::CliRun merged = run_cli("merge " + file + " " + (dir / "sweep-shard-1-of-2.json").string() + " " +
                                               (dir / "sweep-shard-2-of-2.json").string() + " --json");
  BOOST_TEST_REQUIRE(merged.status == 0);
  BOOST_TEST(comparable(merged.out) == ref);
  std::filesystem::remove_all(dir);
}

// With the sets exact (--tightening-bit-budget above their 3285 bits) the lattice points of X's
// faces that the exact K_H contains are feasible (the exact fallback plans them), nothing is
// declared rounded, and K_H holds more grid points than the rounded one.
BOOST_AUTO_TEST_CASE(three_state_sweep_with_exact_sets_plans_the_faces_of_X) {
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml";
  const std::string args = "sweep " + file + " --grid-step 1.5 --controllers RMPC,RMPC-L1 --json";
  const tubecert_test::CliRun rounded = run_cli(args);
  const tubecert_test::CliRun exact = run_cli("--tightening-bit-budget 4096 " + args);
  BOOST_REQUIRE(rounded.status == 0);
  BOOST_REQUIRE(exact.status == 0);
  const nlohmann::json jr = nlohmann::json::parse(rounded.out), je = nlohmann::json::parse(exact.out);
  for (const char* c : {"RMPC", "RMPC-L1"}) {
    BOOST_TEST_CONTEXT(c) {
      const nlohmann::json& v = je["validation"][c];
      BOOST_TEST(!v.contains("rounding_exposed_outside_K_H"));
      BOOST_TEST(v["holds"].get<bool>());
      BOOST_TEST(v["in_K_H_infeasible"].empty());
      BOOST_TEST(v["n_in_K_H"].get<int>() > jr["validation"][c]["n_in_K_H"].get<int>());
      BOOST_TEST(je["controllers"][c]["n_feasible_outer"].get<int>() == v["n_in_K_H"].get<int>());
    }
  }
}

BOOST_AUTO_TEST_CASE(three_state_report_draws_a_slice) {
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/three_state.yaml";
  const auto dir = std::filesystem::temp_directory_path() / "tubecert_test_sweep_nd_report";
  std::filesystem::remove_all(dir);
  const tubecert_test::CliRun r = run_cli("--out " + dir.string() + " reproduce " + file + " --grid-step 1.5 --no-adversarial");
  BOOST_TEST(r.status == 0);
  // n = 3: the slice x3 = 0 of the controllable sets and the final errors; no 2-D-only figure.
  const std::string svg = tubecert_test::read_file((dir / "eval_controllable_sets_slice.svg").string());
  BOOST_TEST(svg.find("the slice x3 = 0") != std::string::npos);
  // K_H (kept as K̄_H ⊕ Z) through all 128 of its ray-shot boundary points, for both tube models.
  BOOST_TEST(svg.find("RMPC K_H (through 128 boundary points)") != std::string::npos);
  BOOST_TEST(svg.find("RMPC-L1 K_H (through 128 boundary points)") != std::string::npos);
  BOOST_TEST(std::filesystem::exists(dir / "eval_final_error.svg"));
  BOOST_TEST(!std::filesystem::exists(dir / "eval_controllable_sets.svg"));
  const std::string md = tubecert_test::read_file((dir / "report.md").string());
  BOOST_TEST(md.find("Volume of X: 216") != std::string::npos);
  // The caption is the page's (the figure keeps a <title>).
  BOOST_TEST(md.find("The slice x3 = 0 (a section, not a projection)") != std::string::npos);
  std::filesystem::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(six_state_simulate_certifies_by_lp) {
  // Z has 72 generators in R^6: its candidate rows would number 2·C(72, 5) = 27 983 088, so the
  // run certificates are decided by the LP engine, and every one of them must hold.
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/six_state.yaml";
  const tubecert_test::CliRun r = run_cli("simulate " + file + " --x0 0.1,0,0,0,0,0 --json");
  BOOST_TEST(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* c : {"RMPC", "RMPC-L1"}) {
    BOOST_TEST_CONTEXT(c) {
      const nlohmann::json& run = j["controllers"][c];
      BOOST_TEST(run["completed"].get<bool>());
      BOOST_TEST(run["all_certificates_hold"].get<bool>());
      int z_certificates = 0;
      for (const nlohmann::json& cert : run["certificates"]) {
        if (cert["where"] != "Z (by LP)") continue;
        ++z_certificates;
        BOOST_TEST(!cert["margin_exact"].get<bool>());
        BOOST_TEST(cert["margin"].get<double>() >= 0);
        BOOST_TEST(cert["evaluations"].get<int>() == 15);  // N = 15 steps
      }
      BOOST_TEST(z_certificates == 2);  // x(k) − x̄0*(k) ∈ Z and x(k+1) − x̄1*(k) ∈ Z
    }
  }
}

BOOST_AUTO_TEST_CASE(two_mass_drive_boundary_start_outside_K_H_is_proven_infeasible) {
  // x0 on the boundary of X (x4 = 0.5) and just outside K_H (by about 5e-8): the RMPC QP (704
  // λ's) is infeasible. With the active-set step cap at its old default (1000) the solver
  // stopped early, Ipopt's approximate plan was taken, and x(0) − x̄0*(0) ∈ Z failed by 4.6e-8.
  // The QP must be proven infeasible and no certificate may fail.
  const std::string file = std::string(TUBECERT_SOURCE_DIR) + "/examples/two_mass_drive.yaml";
  const tubecert_test::CliRun r = run_cli("simulate " + file + " --x0 -1.5,-0.5,0,0.5 --controller RMPC --json");
  BOOST_TEST(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out)["controllers"]["RMPC"];
  BOOST_TEST(!j["feasible"].get<bool>());
  BOOST_TEST(j["all_certificates_hold"].get<bool>());
  BOOST_REQUIRE(!j["steps"].empty());
  BOOST_TEST(j["steps"][0]["qp_status"] == "infeasible");
}
