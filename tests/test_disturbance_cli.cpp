// The `tubecert disturbance` and `tubecert simulate-l1` commands on the shipped examples:
// JSON keys, values that have closed forms, and the adversarial inputs re-simulated here.
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "tubecert/eval/disturbance.h"
#include "tubecert/io/problem_file.h"

using namespace tubecert;
using nlohmann::json;

namespace {

int run_cli(const std::string& args, std::string& out) {
  const std::string cmd = std::string(TUBECERT_CLI) + " " + args + " 2>/dev/null";
  FILE* f = popen(cmd.c_str(), "r");
  BOOST_REQUIRE(f != nullptr);
  char buf[4096];
  out.clear();
  std::size_t got;
  while ((got = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, got);
  const int status = pclose(f);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kReference = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";
const std::string kQuick = " --runs 40 --starts 1 --screen 4 --adv-iter 5 --adv-steps 2 --json";

Eigen::VectorXd vec(const json& a) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) v(static_cast<Eigen::Index>(i)) = a[i].get<double>();
  return v;
}

}  // namespace

BOOST_AUTO_TEST_CASE(disturbance_json_has_the_documented_keys_and_values) {
  std::string out;
  BOOST_REQUIRE(run_cli("disturbance " + kReference + kQuick, out) == 0);
  const json j = json::parse(out);
  // W (M21a) = 0.5 · (0.05·5 + 0.05·2 + 0.2) = 0.275 per component
  BOOST_TEST(j["W"]["inf"].get<double>() == 0.275);
  BOOST_TEST(j["W"]["halfwidth"].size() == 2u);
  BOOST_TEST(j["W"]["halfwidth"][1].get<double>() == 0.275);
  BOOST_TEST(j["W"]["exact"]["inf"].get<std::string>() == "11/40");
  // W_l1 (M21b) contains the closed-form w(0) = b(θᵀx0 + ξ) − (1 − ω) b_ℓ1 r(0) at the vertices
  BOOST_TEST(j["W_l1"]["method"].get<std::string>() == "experiment (M21b)");
  BOOST_TEST(j["W_l1"]["inf"].get<double>() >= 0.275 + 0.05 * 25.0 / 34.0 - 1e-12);
  BOOST_TEST(j["W_l1"]["per_component"].size() == 2u);
  for (const char* key : {"x0", "theta", "xi", "r", "step"}) BOOST_TEST(j["W_l1"]["argmax"].contains(key));
  BOOST_TEST(j["random"]["runs"].get<int>() == 40);
  BOOST_TEST(std::abs(std::pow(1 - j["random"]["epsilon"].get<double>(), 40) - j["random"]["beta"].get<double>()) <=
             1e-15);
  for (const char* key : {"max_inf", "inputs", "method"}) BOOST_TEST(j["adversarial"].contains(key));

  // The adversarial inputs, re-simulated through the library from the same file, give the
  // reported value exactly (JSON numbers round-trip doubles).
  const Problem p = io::load_problem(kReference);
  const eval::DisturbanceSetup s = eval::DisturbanceSetup::from_problem(p);
  const json& in = j["adversarial"]["inputs"];
  eval::Scenario sc;
  sc.x0 = vec(in["x0"]);
  sc.theta = vec(in["theta"]);
  sc.xi = in["xi"].get<double>();
  sc.r = in["r"].get<std::vector<double>>();
  const sim::L1Run run = eval::simulate_scenario(s, sc);
  const int k = in["step"].get<int>();
  BOOST_TEST(run.w[k].lpNorm<Eigen::Infinity>() == j["adversarial"]["max_inf"].get<double>());
}

BOOST_AUTO_TEST_CASE(disturbance_text_report_names_every_estimate) {
  std::string out;
  BOOST_REQUIRE(run_cli("disturbance " + kReference + " --runs 20 --starts 1 --screen 2 --adv-iter 3 --adv-steps 1", out) == 0);
  for (const char* needle : {"W (M21a)", "W_l1 by the experiment (M21b)", "Random estimate", "scenario statement",
                             "Adversarial search", "inputs:"})
    BOOST_TEST(out.find(needle) != std::string::npos, needle);
}

BOOST_AUTO_TEST_CASE(simulate_l1_json_matches_the_closed_form_first_step) {
  std::string out;
  BOOST_REQUIRE(run_cli("simulate-l1 " + kReference + " --x0=-3,-1 --r 5 --steps 6 --json", out) == 0);
  const json j = json::parse(out);
  BOOST_TEST(j["x"].size() == 7u);
  BOOST_TEST(j["w"].size() == 6u);
  BOOST_TEST(j["rho_hat"][0].size() == 3u);
  // θ = [−0.0425, −0.0425], ξ = −0.175: w(0) = 0.5(0.0425·3 + 0.0425·1 − 0.175) − 0.05·(5/34)·5
  const double w0 = 0.5 * (0.0425 * 4 - 0.175) - 0.05 * (5.0 / 34.0) * 5;
  BOOST_TEST(std::abs(j["w"][0][0].get<double>() - w0) <= 1e-15);
  BOOST_TEST(std::abs(j["w"][0][1].get<double>() - w0) <= 1e-15);
}

BOOST_AUTO_TEST_CASE(bad_input_exits_with_status_2) {
  std::string out;
  BOOST_TEST(run_cli("simulate-l1 " + kReference + " --x0=1,2,3", out) == 2);
  BOOST_TEST(run_cli("disturbance /nonexistent/problem.yaml", out) == 2);
  BOOST_TEST(run_cli("disturbance " + kReference + " --method bogus", out) == 2);
}
