// `tubecert simulate`: JSON layout against the library run, a planted fault giving exit 1,
// bad options giving exit 2 and changing nothing.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "tubecert/control/controllers.h"
#include "tubecert/design/tube_sets.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
namespace fs = std::filesystem;

namespace {

const std::string kReference = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";

using Run = tubecert_test::CliRun;
using tubecert_test::read_file;

Run run(const std::string& args) { return tubecert_test::run_cli(args); }

}  // namespace

BOOST_AUTO_TEST_CASE(json_of_one_controller_matches_the_library_run) {
  const Run r = run("simulate " + kReference + " --controller rmpc-l1 --x0=-3,-1 --json");
  BOOST_REQUIRE_EQUAL(r.status, 0);
  // One controller has the shape of all (docs/json.md): {"controllers": {"RMPC-L1": {…}}, …}.
  const nlohmann::json top = nlohmann::json::parse(r.out);
  BOOST_TEST(top.at("command").get<std::string>() == "simulate");
  BOOST_REQUIRE_EQUAL(top.at("controllers").size(), 1u);
  const nlohmann::json& j = top.at("controllers").at("RMPC-L1");
  for (const char* key : {"controller", "x0", "feasible", "feasible_outer", "violation", "final_error", "cost",
                          "cost_outer", "steps", "certificates"})
    BOOST_TEST(j.contains(key), key);
  BOOST_TEST(j.at("controller").get<std::string>() == "RMPC-L1");
  const Problem p = io::load_problem(kReference);
  const design::Design d = design::make_design(p);
  const control::ControllerSuite suite(d, design::compute_tube_sets(d));
  Eigen::VectorXd x0(2);
  x0 << -3, -1;
  const sim::ClosedLoopRun lib = suite.run(control::ControllerKind::RmpcL1, x0);
  BOOST_TEST(j.at("feasible").get<bool>() == lib.feasible);
  BOOST_TEST(j.at("cost").get<double>() == lib.cost);
  BOOST_TEST(j.at("final_error").get<double>() == lib.final_error);
  BOOST_REQUIRE_EQUAL(j.at("steps").size(), lib.steps.size());
  const auto& s3 = j.at("steps").at(3);
  BOOST_TEST(s3.at("k").get<int>() == 3);
  BOOST_TEST(s3.at("qp_status").get<std::string>() == "solved");
  BOOST_TEST(s3.at("x0_star").at(0).get<double>() == lib.steps[3].x0_star(0));
  BOOST_TEST(s3.at("w").at(1).get<double>() == lib.steps[3].w(1));
  BOOST_TEST(j.at("certificates").size() == lib.certificates.size());
}

BOOST_AUTO_TEST_CASE(all_controllers_and_the_figure) {
  const fs::path dir = fs::temp_directory_path() / "tubecert_test_simulate_cli";
  fs::remove_all(dir);
  const Run r = run("--out " + dir.string() + " simulate " + kReference + " --svg " + dir.string());
  BOOST_REQUIRE_EQUAL(r.status, 0);
  for (const char* name : {"LQR", "MPC", "RMPC", "L1AC", "LQR-L1", "MPC-L1", "RMPC-L1"})
    BOOST_TEST(r.out.find(std::string("\n") + name + " ") != std::string::npos, name);
  const nlohmann::json j = nlohmann::json::parse(read_file((dir / "simulate.json").string()));
  BOOST_TEST(j.at("controllers").size() == 7u);
  const std::string svg = read_file((dir / "simulate.svg").string());
  BOOST_TEST(svg.rfind("<svg", 0) == 0u);
  BOOST_TEST(svg.find("zoom near the origin") != std::string::npos);
  BOOST_TEST(svg.find("</svg>") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_too_small_W_l1_in_the_problem_file_exits_1) {
  const Problem p = io::load_problem(kReference);
  const design::Design d = design::make_design(p);
  const double w = d.W_l1_experiment->inf / 5;
  std::string text = read_file(kReference);
  const auto pos = text.find("  r_max: 5");
  BOOST_REQUIRE(pos != std::string::npos);
  text.insert(text.find('\n', pos) + 1, "  W_l1: {lo: [-" + std::to_string(w) + ", -" + std::to_string(w) + "], hi: [" +
                                            std::to_string(w) + ", " + std::to_string(w) + "]}\n");
  const fs::path f = fs::temp_directory_path() / "tubecert_test_simulate_small_W_l1.yaml";
  std::ofstream(f) << text;
  const Run r = run("simulate " + f.string() + " --controller RMPC-L1 --json");
  BOOST_TEST(r.status == 1);
  const nlohmann::json j = nlohmann::json::parse(r.out).at("controllers").at("RMPC-L1");
  bool w_failed = false;
  for (const auto& c : j.at("certificates"))
    if (c.at("name").get<std::string>() == "w(k) ∈ W") w_failed = !c.at("holds").get<bool>();
  BOOST_TEST(w_failed);
}

BOOST_AUTO_TEST_CASE(bad_options_are_bad_input_and_write_nothing) {
  const fs::path dir = fs::temp_directory_path() / "tubecert_test_simulate_cli_bad";
  fs::remove_all(dir);
  BOOST_TEST(run("--out " + dir.string() + " simulate " + kReference + " --controller PID").status == 2);
  BOOST_TEST(run("--out " + dir.string() + " simulate " + kReference + " --x0=1,2,3").status == 2);
  BOOST_TEST(run("--out " + dir.string() + " simulate " + kReference + " --x0=nan,1").status == 2);
  BOOST_TEST(run("--out " + dir.string() + " simulate " + kReference + " --backend osqp").status == 2);
  BOOST_TEST(!fs::exists(dir / "simulate.json"));
}
