// Verdicts that agree across the commands: a model whose tube does not fit is a failed check
// while the other model's controllers still run; certify lists every premise finding of
// `bounds`; the last line of `sets` agrees with its exit status; --json prints one JSON object
// for every outcome (a finding, bad input).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.h"
#include "tubecert/eval/sweep.h"
#include "tubecert/geometry/polytope.h"

using tubecert_test::run_cli;
using tubecert_test::run_shell;

namespace {

const std::string kExamples = std::string(TUBECERT_SOURCE_DIR) + "/examples/";

int count_lines_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
  return n;
}

std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string last;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

// The pendulum: RMPC-l1's plant-input tube does not fit (a failed check with its numbers), and
// RMPC still runs from the whole grid with every certificate, u(k) ∈ U included.
BOOST_AUTO_TEST_CASE(certify_runs_the_model_that_fits_and_fails_on_the_one_that_does_not) {
  const tubecert_test::CliRun r = run_cli("certify " + kExamples + "pendulum.yaml --no-adversarial");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.out.find("FAIL     sets rmpc_l1: the tube fits in the constraints and a terminal set exists: rmpc_l1: "
                        "U ⊖ ((k_g K − k_mᵀ) Z ⊕ E_u) is empty") != std::string::npos);
  BOOST_TEST(r.out.find("PASS     sweep RMPC: trajectory certificates (docs/method.md §6) of every run: 1701 runs, 0 with a "
                        "failed certificate") != std::string::npos);
  BOOST_TEST(r.out.find("sweep RMPC-L1") == std::string::npos);
  BOOST_TEST(last_line(r.out).rfind("certify FAILED", 0) == 0);
  // sweep: the same finding, and the other six controllers in the table.
  const tubecert_test::CliRun s = run_cli("sweep " + kExamples + "pendulum.yaml --grid-step 0.1");
  BOOST_TEST(s.status == 1);
  BOOST_TEST(s.out.find("[FAIL] sets rmpc_l1: the tube fits") != std::string::npos);
  BOOST_TEST(s.out.find("\nRMPC   ") != std::string::npos);
  BOOST_TEST(s.out.find("\nMPC-L1 ") != std::string::npos);
  // sets: the last line is the finding, not "All certificates hold."
  const tubecert_test::CliRun t = run_cli("sets " + kExamples + "pendulum.yaml");
  BOOST_TEST(t.status == 1);
  BOOST_TEST(last_line(t.out).rfind("FINDING: 1 of the 2 models have no sets", 0) == 0);
}

// Every premise finding that `bounds` reports (stderr lines "tubecert: finding:") is a failed
// "bounds:" line of certify, and the two exit statuses agree: derived, so they cannot drift.
BOOST_AUTO_TEST_CASE(certify_lists_every_premise_finding_of_bounds) {
  for (const char* example : {"stabilised_km.yaml", "reference.yaml"}) {
    const std::string file = kExamples + example;
    const tubecert_test::CliRun b = run_shell(std::string(TUBECERT_CLI) + " bounds " + file + " 2>&1 >/dev/null");
    const int findings = count_lines_starting(b.out, "tubecert: finding:");
    const tubecert_test::CliRun c = run_cli("certify " + file + " --no-adversarial --no-sweep");
    BOOST_TEST_CONTEXT(example) {
      BOOST_TEST(count_lines_starting(c.out, "FAIL     bounds:") == findings);
      BOOST_TEST(count_lines_starting(c.out, "PASS     bounds:") + findings == 2);
      if (findings > 0) BOOST_TEST(c.status == 1);
    }
  }
}

// --json: one parseable object on stdout for a finding and for bad input (with the key path).
BOOST_AUTO_TEST_CASE(json_is_one_object_for_every_outcome) {
  const tubecert_test::CliRun f = run_cli("--json sweep " + kExamples + "pendulum.yaml --grid-step 0.1");
  BOOST_TEST(f.status == 1);
  const nlohmann::json j = nlohmann::json::parse(f.out);  // throws (fails the test) unless one object
  BOOST_TEST(j.is_object());
  const std::string bad = "/tmp/tubecert_test_findings_bad.yaml";
  run_shell("sed 's/omega: 0.9/omega: 2.5/' " + kExamples + "pendulum.yaml > " + bad);
  const tubecert_test::CliRun e = run_cli("--json sets " + bad);
  BOOST_TEST(e.status == 2);
  const nlohmann::json je = nlohmann::json::parse(e.out);
  BOOST_TEST(je["error"]["kind"] == "bad_input");
  BOOST_TEST(je["error"]["key"] == "l1.filter.first_order.omega");
  BOOST_TEST(je["error"]["file"] == bad);
  BOOST_TEST(je["exit_status"] == 2);
  const tubecert_test::CliRun u = run_cli("--json sets");
  BOOST_TEST(u.status == 2);
  BOOST_TEST(nlohmann::json::parse(u.out)["error"]["kind"] == "usage");
}

// One rule for the start point: a state exactly in X whose nearest double lies outside X (X's
// bound 4.2; the double 4.2000000000000002 > 21/5) starts from the double moved inside, in
// simulate as in the sweep's grid, so x(0) ∈ X holds for the run as started.
BOOST_AUTO_TEST_CASE(a_start_on_the_boundary_of_X_starts_inside_it) {
  const tubecert::Polytope X = tubecert::Polytope::box(tubecert::QVector::Constant(2, tubecert::Rational(-21, 5)),
                                                       tubecert::QVector::Constant(2, tubecert::Rational(21, 5)));
  tubecert::QVector x(2);
  x << tubecert::Rational(21, 5), tubecert::Rational(-21, 5);
  BOOST_REQUIRE(!X.contains(tubecert::QVector(tubecert::from_double(tubecert::to_double(x)))));
  const Eigen::VectorXd y = tubecert::eval::start_inside(X, x);
  BOOST_TEST(X.contains(tubecert::QVector(tubecert::from_double(y))));
  BOOST_TEST(std::abs(y(0) - 4.2) <= 2e-15);
  BOOST_TEST(std::abs(y(1) + 4.2) <= 2e-15);
  // The same through the command line: X's x1-bound 4.2 and --x0 on it.
  const std::string file = "/tmp/tubecert_test_start_rule.yaml";
  run_shell("sed 's/X: {box: {lo: \\[-2, -2\\], hi: \\[2, 2\\]}}/X: {box: {lo: [-4.2, -2], hi: [4.2, 2]}}/' " + kExamples +
            "tutorial.yaml > " + file);
  BOOST_REQUIRE(tubecert_test::read_file(file).find("4.2") != std::string::npos);
  const tubecert_test::CliRun r = run_cli("simulate " + file + " --x0 4.2,0 --controller rmpc");
  BOOST_TEST(r.out.find("[FAIL] x(k) ∈ X") == std::string::npos, r.out);
}
