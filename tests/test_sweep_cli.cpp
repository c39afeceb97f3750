// The evaluation commands end to end: sweep (determinism across threads, shards + merge and
// MPI ranks), the structural claims of a coarse reference sweep, certify with a planted
// fault, reproduce, and bad input.
#include <boost/test/unit_test.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"

using tubecert_test::read_file;
using tubecert_test::run_cli;

namespace {

const std::string kRef = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";

std::filesystem::path temp_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_sweep_cli", name); }

// The reference problem with extra lines appended to its (last) disturbance section.
std::string reference_with(const std::string& extra, const std::string& name) {
  const auto f = temp_dir(name) / "problem.yaml";
  std::ofstream(f) << read_file(kRef) << extra;
  return f.string();
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_sweep_json_is_the_same_for_threads_shards_and_mpi_ranks) {
  const std::string args = " sweep " + kRef + " --grid-step 0.25 --json";
  const tubecert_test::CliRun one = run_cli(args + " --threads 1");
  BOOST_REQUIRE(one.status == 0);
  BOOST_TEST(run_cli(args + " --threads 2").out == one.out);
  const auto dir = temp_dir("shards");
  std::string parts;
  for (int i : {3, 1, 2}) {
    BOOST_REQUIRE(run_cli("--out " + dir.string() + args + " --shard " + std::to_string(i) + "/3").status == 0);
    parts += " " + (dir / ("sweep-shard-" + std::to_string(i) + "-of-3.json")).string();
  }
  const tubecert_test::CliRun merged = run_cli("merge " + kRef + parts + " --json");
  BOOST_TEST(merged.status == 0);
  BOOST_TEST(merged.out == one.out);
#ifdef TUBECERT_MPIEXEC
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  // In the sanitize preset, LeakSanitizer's suppressions of Open MPI's own leaks
  // (tests/sanitize/lsan.supp) need full allocation stacks in the ranks; elsewhere the
  // variable is read by nobody.
  const std::string mpiexec = "LSAN_OPTIONS=\"$LSAN_OPTIONS:fast_unwind_on_malloc=0\" " +
                              std::string(TUBECERT_MPIEXEC) + " -n 2 --oversubscribe ";
  const std::string cmd = mpiexec + TUBECERT_CLI + args + " --threads 1 2>/dev/null";
  const tubecert_test::CliRun mpi = tubecert_test::run_shell(cmd);
  BOOST_TEST(mpi.status == 0);
  BOOST_TEST(mpi.out == one.out);
  // Ranks and --shard do not combine.
  const std::string both = mpiexec + TUBECERT_CLI + args + " --shard 1/2 >/dev/null 2>&1";
  BOOST_TEST(WEXITSTATUS(std::system(both.c_str())) == 2);
#else
  BOOST_TEST_MESSAGE("built without MPI: the mpirun case is not run");
#endif
}

BOOST_AUTO_TEST_CASE(a_coarse_reference_sweep_satisfies_the_structural_claims) {
  const tubecert_test::CliRun r = run_cli("sweep " + kRef + " --grid-step 0.2 --json");
  BOOST_REQUIRE(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double area_X = j["area_X"];
  BOOST_TEST(area_X == 40.0);
  BOOST_TEST(j["n_grid"] == 51 * 21);
  for (const char* c : {"LQR", "MPC", "RMPC", "L1AC", "LQR-L1", "MPC-L1", "RMPC-L1"}) {
    BOOST_TEST_CONTEXT(c) {
      const nlohmann::json& o = j["controllers"][c];
      BOOST_TEST(o["area"].get<double>() > 0);
      BOOST_TEST(o["area"].get<double>() < area_X);
      BOOST_TEST(o["n_feasible"].get<int>() > 0);
    }
  }
  // The l1 versions end closer to the origin than their outer controllers alone.
  for (const auto& [outer, l1] : {std::pair{"LQR", "LQR-L1"}, std::pair{"MPC", "MPC-L1"}, std::pair{"RMPC", "RMPC-L1"}})
    BOOST_TEST(j["controllers"][l1]["final_error_max"].get<double>() < j["controllers"][outer]["final_error_min"].get<double>(),
               l1 << " vs " << outer);
  // Validation: every feasible robust point lies in its K_H; K_H below area(X).
  for (const char* c : {"RMPC", "RMPC-L1"}) {
    BOOST_TEST(j["validation"][c]["holds"].get<bool>(), c);
    BOOST_TEST(j["validation"][c]["feasible_outside_K_H"].empty(), c);
    BOOST_TEST(j["K_H_area"][c].get<double>() > 0);
    BOOST_TEST(j["K_H_area"][c].get<double>() < area_X);
    BOOST_TEST(j["controllers"][c]["certificate_failures"].get<int>() == 0);
  }
  // Only an unconstrained outer controller can send a reference outside U.
  for (const char* c : {"MPC", "RMPC", "MPC-L1", "RMPC-L1"}) BOOST_TEST(j["controllers"][c]["reference_outside_U"] == 0, c);
  BOOST_TEST(j["sublevel"].contains("10"));
  BOOST_TEST(j["sublevel"]["60"]["RMPC-L1"]["pct"].get<double>() == 100.0);
}

BOOST_AUTO_TEST_CASE(certify_passes_the_reference_and_fails_a_planted_fault) {
  const std::string fast = " --grid-step 0.25 --no-adversarial";
  const tubecert_test::CliRun ok = run_cli("certify " + kRef + fast);
  BOOST_TEST(ok.status == 0);
  BOOST_TEST(ok.out.find("certify PASSED") != std::string::npos);
  // W_l1 given three times too small: the experiment's errors leave it, and so do the
  // sweep's runs (w(k) ∈ W_l1 fails).
  const std::string bad = reference_with("  W_l1: {lo: [-0.1, -0.1], hi: [0.1, 0.1]}\n", "planted");
  const tubecert_test::CliRun fail = run_cli("certify " + bad + fast);
  BOOST_TEST(fail.status == 1);
  BOOST_TEST(fail.out.find("FAIL     W_l1 (given) contains the (M21b) experiment's errors") != std::string::npos);
  BOOST_TEST(fail.out.find("FAIL     sweep RMPC-L1: trajectory certificates") != std::string::npos);
  BOOST_TEST(fail.out.find("certify FAILED") != std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(run_cli("certify " + bad + fast + " --json").out);
  BOOST_TEST(j["passed"] == false);
}

BOOST_AUTO_TEST_CASE(reproduce_writes_the_report) {
  const auto dir = temp_dir("reproduce");
  const tubecert_test::CliRun r = run_cli("--out " + dir.string() + " reproduce " + kRef + " --grid-step 0.25 --no-adversarial");
  BOOST_TEST(r.status == 0);
  for (const char* f : {"report.json", "report.md", "report.html", "eval_sets_rmpc_l1.svg", "eval_controllable_sets.svg",
                        "eval_sublevel_sets.svg", "eval_trajectories.svg", "eval_final_error.svg"})
    BOOST_TEST(std::filesystem::exists(dir / f), f);
  const nlohmann::json j = nlohmann::json::parse(read_file((dir / "report.json").string()));
  for (const char* k : {"bounds", "disturbance", "sets", "proofs_check", "comparison", "trajectories", "checks", "timings"})
    BOOST_TEST(j.contains(k), k);
  BOOST_TEST(j["comparison"].contains("timings"));
  BOOST_TEST(j["comparison"]["controllers"].size() == 7u);
  // The same comparison numbers as the sweep (the report adds only the timings).
  nlohmann::json sweep = nlohmann::json::parse(run_cli("sweep " + kRef + " --grid-step 0.25 --json").out);
  nlohmann::json comparison = j["comparison"];
  comparison.erase("timings");
  BOOST_TEST((comparison == sweep));
  BOOST_TEST(run_cli("reproduce " + kRef).status == 2);  // no --out
}

BOOST_AUTO_TEST_CASE(bad_options_and_parts_are_input_errors) {
  BOOST_TEST(run_cli("sweep " + kRef + " --grid-step -0.1").status == 2);
  BOOST_TEST(run_cli("sweep " + kRef + " --grid-step nan").status == 2);
  BOOST_TEST(run_cli("sweep " + kRef + " --shard 4/3").status == 2);
  BOOST_TEST(run_cli("sweep " + kRef + " --controllers PID").status == 2);
  BOOST_TEST(run_cli("sweep " + kRef + " --controllers LQR,lqr").status == 2);
  const auto dir = temp_dir("badparts");
  BOOST_REQUIRE(run_cli("--out " + dir.string() + " sweep " + kRef + " --grid-step 1 --shard 1/2").status == 0);
  const std::string p1 = (dir / "sweep-shard-1-of-2.json").string();
  BOOST_TEST(run_cli("merge " + kRef + " " + p1).status == 2);  // shard 2 missing
  BOOST_TEST(run_cli("merge " + kRef + " " + p1 + " " + p1).status == 2);  // shard 1 twice
  std::ofstream(dir / "broken.json") << "{\"format\": ";
  BOOST_TEST(run_cli("merge " + kRef + " " + p1 + " " + (dir / "broken.json").string()).status == 2);
  // A part of another problem file: the fingerprint differs.
  const std::string other = reference_with("# another file\n", "other");
  BOOST_TEST(run_cli("merge " + other + " " + p1).status == 2);
  // Bad input writes nothing: --out stays as it was.
  const auto out = temp_dir("untouched");
  BOOST_TEST(run_cli("--out " + out.string() + " merge " + kRef + " " + p1).status == 2);
  BOOST_TEST(run_cli("--out " + out.string() + " sweep " + kRef + " --grid-step 0").status == 2);
  BOOST_TEST(std::filesystem::is_empty(out));
}
