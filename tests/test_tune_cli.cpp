// tubecert tune (docs/tune.md) as a program: every invalid option is bad input with its own
// message (exit 2), a run writes its files (the tuned problem file reads back and certifies, the
// JSON follows docs/schema/tune.schema.json), the JSON is the same for any --threads, and the
// two-objective mode writes its Pareto front.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.h"

namespace fs = std::filesystem;
using nlohmann::json;
using tubecert_test::read_file;
using tubecert_test::run_cli;
using tubecert_test::run_err;
using tubecert_test::run_shell;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kScalar = kSource + "/tests/data/tune_scalar.yaml";
const std::string kRef = kSource + "/examples/reference.yaml";

fs::path temp_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_tune_cli", name); }

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

int validate(const std::string& schema, const fs::path& file) {
  return run_shell("python3 '" + kSource + "/tests/schema/validate.py' '" + kSource + "/docs/schema/" + schema + "' '" +
                   file.string() + "' >&2")
      .status;
}

// The object without what may differ between runs (wall times, the output paths).
json comparable(json j) {
  j.erase("timings");
  j.erase("files");
  return j;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tune_cli)

BOOST_AUTO_TEST_CASE(invalid_options_are_bad_input_with_their_own_message) {
  const std::string t = "tune '" + kScalar + "' ";
  const auto expect = [&](const std::string& args, const std::string& part) {
    const tubecert_test::Outcome o = run_err(args);
    BOOST_TEST(o.status == 2, args);
    BOOST_TEST(contains(o.err, part), args << " -> " << o.err);
  };
  expect(t + "--vary foo=1:2", "--vary: expected a key the search can vary");
  expect(t + "--vary omega=1.5:0.5", "lo < hi");
  expect(t + "--vary omega=0.5:0.5", "lo < hi");
  expect(t + "--vary omega=nan:1", "got 'nan'");
  expect(t + "--vary omega=0.5:inf", "got 'inf'");
  expect(t + "--vary omega=", "KEY=LO:HI");
  expect(t + "--vary omega=0:1", "0 < ω < 2");
  expect(t + "--vary mpc.R=-1:1", "positive");
  expect(t + "--vary 'poles[1]=0.1:0.5'", "the poles l1.filter.poles[0]");
  expect(t + "--vary omega=0.5:1.5,'poles[0]=0.1:0.5'", "either the first-order filter's omega or the poles");
  expect(t + "--budget 0", "--budget: expected a budget of at least 1");
  expect(t + "--budget -3", "--budget: expected a budget of at least 1");
  expect(t + "--objective bogus", "--objective: expected one of kh_volume");
  expect(t + "--objective gamma0,gamma0", "two different objectives");
  expect(t + "--objective gamma0,w_l1,kh_volume", "one objective, or two");
  expect(t + "--seed -2", "--seed");
  expect("tune '" + kRef + "'", "--vary: expected the keys to vary");
  expect("tune '" + kRef + "' --vary mpc.R", "--vary mpc.R: expected a range");
  // --json: the error object.
  const tubecert_test::CliRun j = run_cli("--json tune '" + kScalar + "' --budget 0");
  BOOST_TEST(j.status == 2);
  BOOST_TEST(json::parse(j.out)["error"]["kind"] == "bad_input");
  BOOST_TEST(json::parse(j.out)["error"]["key"] == "--budget");
}

// A bad tune: section is bad input for every command that reads the file, with file and key.
BOOST_AUTO_TEST_CASE(a_bad_tune_section_is_refused_everywhere) {
  const fs::path d = temp_dir("bad_section");
  std::string text = read_file(kScalar);
  text.replace(text.find("{lo: 0.3, hi: 1.8}"), 18, "{lo: 1.8, hi: 0.3}");
  const fs::path f = d / "bad.yaml";
  std::ofstream(f) << text;
  for (const std::string cmd : {"tune", "certify", "bounds"}) {
    const tubecert_test::Outcome o = run_err(cmd + " '" + f.string() + "'");
    BOOST_TEST(o.status == 2, cmd);
    BOOST_TEST(contains(o.err, "bad.yaml: tune.vary.l1.filter.first_order.omega: expected a range with lo < hi"), o.err);
  }
}

BOOST_AUTO_TEST_CASE(a_run_writes_its_files_and_the_tuned_file_certifies) {
  const fs::path d = temp_dir("run");
  const tubecert_test::CliRun r =
      run_shell(std::string(TUBECERT_CLI) + " --json --out '" + d.string() + "' tune '" + kScalar +
                "' --budget 12 --threads 2 2>'" + (d / "stderr.txt").string() + "'");
  BOOST_TEST(r.status == 0);
  const json j = json::parse(r.out);
  BOOST_TEST(j["command"] == "tune");
  BOOST_TEST(j["candidates"].size() == 12u);
  BOOST_TEST(j["candidates"][0]["stage"] == "shipped");
  BOOST_TEST(j["objectives"][0]["name"] == "gamma0");  // from the tune: section
  BOOST_TEST(j["candidate_adversarial"] == false);
  BOOST_TEST(!j["best"].is_null());
  BOOST_TEST(j["final"].size() == 1u);
  BOOST_TEST(j["final"][0]["gate_passed"] == true);
  for (const char* f : {"tuned.yaml", "certify.txt", "certify.json", "candidates.csv", "tune.json", "tune.svg"})
    BOOST_TEST(fs::exists(d / f), f);
  BOOST_TEST(validate("tune.schema.json", d / "tune.json") == 0);
  BOOST_TEST(validate("certify.schema.json", d / "certify.json") == 0);
  BOOST_TEST(json::parse(read_file((d / "tune.json").string())) == j);
  // No progress line when stderr is not a terminal.
  BOOST_TEST(!contains(read_file((d / "stderr.txt").string()), "\r"));
  // The tuned file says where it came from, reads back, and certifies as the full run said.
  const std::string tuned = read_file((d / "tuned.yaml").string());
  BOOST_TEST(tuned.rfind("# Tuned by tubecert tune", 0) == 0u);
  BOOST_TEST(contains(tuned, "# Changed: l1.filter.first_order.omega 0.5 -> "));
  const tubecert_test::CliRun c = run_cli("--json certify '" + (d / "tuned.yaml").string() + "'");
  BOOST_TEST(c.status == 0);
  BOOST_TEST(json::parse(c.out)["checks"] == json::parse(read_file((d / "certify.json").string()))["checks"]);
  // One row per candidate and a header.
  const std::string csv = read_file((d / "candidates.csv").string());
  BOOST_TEST(std::count(csv.begin(), csv.end(), '\n') == 13);
  BOOST_TEST(csv.rfind("index,stage,status,in_box,l1.filter.first_order.omega,gamma0,", 0) == 0u);
  BOOST_TEST(contains(read_file((d / "tune.svg").string()), "<svg"));
}

BOOST_AUTO_TEST_CASE(the_json_is_the_same_for_any_thread_count) {
  const fs::path d1 = temp_dir("threads1"), d2 = temp_dir("threads2");
  const std::string args = " tune '" + kSource + "/tests/data/tune_corner.yaml' --budget 10";
  const tubecert_test::CliRun a = run_cli("--json --out '" + d1.string() + "'" + args + " --threads 1");
  const tubecert_test::CliRun b = run_cli("--json --out '" + d2.string() + "'" + args + " --threads 2");
  BOOST_TEST(a.status == b.status);
  BOOST_TEST(comparable(json::parse(a.out)) == comparable(json::parse(b.out)));
  BOOST_TEST(read_file((d1 / "candidates.csv").string()) == read_file((d2 / "candidates.csv").string()));
  BOOST_TEST(read_file((d1 / "tuned.yaml").string()) == read_file((d2 / "tuned.yaml").string()));
}

// --time-limit bounds the search (75 % of it): the candidates that did not start are counted, the
// chosen design still gets its full certify run.
BOOST_AUTO_TEST_CASE(the_time_limit_stops_the_search) {
  const tubecert_test::CliRun r =
      run_cli("--json --time-limit 8 tune '" + kScalar + "' --budget 100000 --threads 2");
  BOOST_TEST(r.status == 0);
  const json j = json::parse(r.out);
  BOOST_TEST(j["stopped_by_deadline"] == true);
  BOOST_TEST(j["counts"]["not_started"].get<int>() > 0);
  BOOST_TEST(j["candidates"].size() < 100000u);
  BOOST_TEST(j["timings"]["search"].get<double>() < 7.5);
  BOOST_TEST(j["final"].size() == 1u);
}

BOOST_AUTO_TEST_CASE(two_objectives_give_the_pareto_front) {
  const fs::path d = temp_dir("pareto");
  const tubecert_test::CliRun r = run_cli("--json --out '" + d.string() + "' tune '" + kScalar +
                                          "' --objective gamma0,w_l1 --budget 10 --threads 2");
  BOOST_TEST(r.status == 0);
  const json j = json::parse(r.out);
  BOOST_TEST(j["best"].is_null());
  BOOST_REQUIRE(!j["pareto"].empty());
  BOOST_TEST(j["final"].size() == j["pareto"].size());
  for (const json& i : j["pareto"]) {
    BOOST_TEST(fs::exists(d / ("pareto-" + std::to_string(i.get<int>()) + ".yaml")));
    BOOST_TEST(j["candidates"][i.get<std::size_t>()]["status"] == "accepted");
  }
  // No candidate on the front is dominated by another accepted one.
  for (const json& i : j["pareto"])
    for (const json& c : j["candidates"]) {
      if (c["status"] != "accepted") continue;
      const json& p = j["candidates"][i.get<std::size_t>()]["objectives"];
      const double a0 = c["objectives"][0], a1 = c["objectives"][1], p0 = p[0], p1 = p[1];
      BOOST_TEST(!(a0 <= p0 && a1 <= p1 && (a0 < p0 || a1 < p1)));
    }
  BOOST_TEST(validate("tune.schema.json", d / "tune.json") == 0);
}

BOOST_AUTO_TEST_SUITE_END()
