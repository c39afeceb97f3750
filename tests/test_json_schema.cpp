// One JSON schema (docs/json.md, docs/schema/*.schema.json): every command's --json output
// on the reference example is validated against its schema by tests/schema/validate.py
// (python3-jsonschema, Draft 7), and so is the error object of bad input; the envelope
// (command, problem, problem_file, tubecert_version) has the same names and types in all; a
// comparison that was not computed is null; a dropped key or a changed type fails validation.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"

namespace fs = std::filesystem;
using nlohmann::json;
using tubecert_test::CliRun;
using tubecert_test::read_file;
using tubecert_test::run_cli;
using tubecert_test::run_shell;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kRef = kSource + "/examples/reference.yaml";
const std::string kSchemas = kSource + "/docs/schema/";
const std::vector<std::string> kEnvelope = {"command", "problem", "problem_file", "tubecert_version"};

fs::path temp_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_json_schema", name); }

// Single quotes for the shell (paths of the build and the temporary directory).
std::string sh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs tests/schema/validate.py; its stdout names every error. `resolver` "refresolver" forces
// the RefResolver path that python3-jsonschema 4.10 (Debian 12) takes.
CliRun validate(const std::string& schema, const fs::path& file, const std::string& resolver = "") {
  const std::string env = resolver.empty() ? "" : "TUBECERT_SCHEMA_RESOLVER=" + resolver + " ";
  return run_shell(env + "python3 " + sh(kSource + "/tests/schema/validate.py") + " " + sh(kSchemas + schema) + " " +
                   sh(file.string()) + " 2>&1");
}

void write(const fs::path& f, const json& j) { std::ofstream(f) << j.dump(2) << "\n"; }

// What one command run gives: its schema, the expected exit status and the object.
struct Output {
  std::string schema;
  int status = 0;
  fs::path file;
  json object;
};

// Every command once with --json on the reference example (cheap options), plus the variants
// whose shape differs: one controller, a sweep without RMPC-L1, a shard, a merge.
const std::map<std::string, Output>& outputs() {
  static const std::map<std::string, Output> all = [] {
    const fs::path dir = temp_dir("outputs");
    const fs::path parts = dir / "parts";
    const fs::path logs = dir / "logs";  // simulate --out's run logs, read back by check-run
    struct Run {
      std::string label, args, schema;
    };
    const std::string grid = " --grid-step 0.5";
    std::vector<Run> runs = {
        {"bounds", "bounds " + kRef, "bounds.schema.json"},
        {"sets", "sets " + kRef, "sets.schema.json"},
        {"disturbance", "disturbance " + kRef + " --runs 50 --starts 1 --screen 2 --adv-iter 5", "disturbance.schema.json"},
        {"disturbance-no-estimates", "disturbance " + kRef + " --no-random --no-adversarial", "disturbance.schema.json"},
        {"simulate", "simulate " + kRef, "simulate.schema.json"},
        {"simulate-one", "simulate " + kRef + " --controller RMPC-L1", "simulate.schema.json"},
        {"simulate-l1", "simulate-l1 " + kRef, "simulate-l1.schema.json"},
        {"simulate-logs", "--out " + sh(logs.string()) + " simulate " + kRef, "simulate.schema.json"},
        {"check-run", "check-run " + kRef + " " + sh((logs / "simulate-RMPC-L1.csv").string()), "check-run.schema.json"},
        {"check-run-plain", "check-run " + kRef + " " + sh((logs / "simulate-MPC.csv").string()), "check-run.schema.json"},
        {"proofs-check", "proofs-check " + kRef, "proofs-check.schema.json"},
        {"sweep", "sweep " + kRef + grid, "sweep.schema.json"},
        {"sweep-MPC", "sweep " + kRef + grid + " --controllers MPC", "sweep.schema.json"},
        {"sweep-shard", "--out " + sh(parts.string()) + " sweep " + kRef + grid + " --shard 1/2", "sweep-points.schema.json"},
        {"sweep-shard-2", "--out " + sh(parts.string()) + " sweep " + kRef + grid + " --shard 2/2",
         "sweep-points.schema.json"},
        {"certify", "certify " + kRef + grid + " --no-adversarial", "certify.schema.json"},
        {"reproduce", "--out " + sh((dir / "report").string()) + " reproduce " + kRef + grid + " --no-adversarial",
         "reproduce.schema.json"},
    };
    std::map<std::string, Output> out;
    auto one = [&](const Run& r) {
      Output o;
      o.schema = r.schema;
      o.file = dir / (r.label + ".json");
      const CliRun c = run_cli("--json " + r.args);
      o.status = c.status;
      std::ofstream(o.file) << c.out;
      o.object = json::parse(c.out, nullptr, false);
      out[r.label] = std::move(o);
    };
    for (const Run& r : runs) one(r);
    one({"merge",
         "merge " + kRef + " " + sh((parts / "sweep-shard-1-of-2.json").string()) + " " +
             sh((parts / "sweep-shard-2-of-2.json").string()),
         "sweep.schema.json"});
    return out;
  }();
  return all;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_validator_runs) {
  const CliRun r = run_shell("python3 -c 'import jsonschema; jsonschema.Draft7Validator' 2>&1");
  BOOST_REQUIRE_MESSAGE(r.status == 0, "python3 with jsonschema is needed (scripts/setup.sh installs python3-jsonschema): "
                                           << r.out);
}

BOOST_AUTO_TEST_CASE(every_command_s_output_matches_its_schema) {
  for (const auto& [label, o] : outputs()) {
    BOOST_TEST_CONTEXT(label) {
      BOOST_TEST(o.status == 0);
      BOOST_TEST(o.object.is_object());
      const CliRun v = validate(o.schema, o.file);
      BOOST_TEST(v.status == 0, o.schema << ": " << v.out);
    }
  }
}

// --out DIR writes the object that --json prints (report.json for reproduce).
BOOST_AUTO_TEST_CASE(the_report_file_is_the_printed_object) {
  const fs::path dir = temp_dir("report_file");
  const CliRun r = run_cli("--json --out " + sh(dir.string()) + " reproduce " + kRef + " --grid-step 0.5 --no-adversarial");
  BOOST_REQUIRE(r.status == 0);
  BOOST_TEST(read_file((dir / "report.json").string()) == r.out);
  BOOST_TEST(validate("reproduce.schema.json", dir / "report.json").status == 0);
}

BOOST_AUTO_TEST_CASE(the_envelope_has_the_same_names_and_types_everywhere) {
  std::string version;
  for (const auto& [label, o] : outputs()) {
    BOOST_TEST_CONTEXT(label) {
      BOOST_REQUIRE(o.object.is_object());
      for (const std::string& key : kEnvelope) {
        BOOST_TEST(o.object.contains(key), key);
        if (o.object.contains(key)) BOOST_TEST(o.object[key].is_string(), key);
      }
      if (!o.object.contains("command") || !o.object.contains("tubecert_version")) continue;
      // Each schema is named after its command (merge prints the unsplit sweep's object, and a
      // shard's partial result is the sweep's too).
      const std::string named = o.schema.substr(0, o.schema.find(".schema.json"));
      BOOST_TEST(o.object["command"] == (named == "sweep-points" ? std::string("sweep") : named));
      BOOST_TEST(o.object["problem"] == "reference");
      BOOST_TEST(o.object["problem_file"] == kRef);
      if (version.empty()) version = o.object["tubecert_version"];
      BOOST_TEST(o.object["tubecert_version"] == version);
      // The old names are gone.
      BOOST_TEST(!o.object.contains("file"));
    }
  }
  // report.json: every part is its command's object, with its envelope.
  const json& rep = outputs().at("reproduce").object;
  for (const auto& [part, command] : std::map<std::string, std::string>{{"bounds", "bounds"},
                                                                        {"disturbance", "disturbance"},
                                                                        {"sets", "sets"},
                                                                        {"proofs_check", "proofs-check"},
                                                                        {"comparison", "sweep"},
                                                                        {"trajectories", "simulate"}}) {
    BOOST_TEST_CONTEXT(part) {
      BOOST_REQUIRE(rep[part].is_object());
      BOOST_TEST(rep[part]["command"] == command);
      for (const char* key : {"problem", "problem_file", "tubecert_version"}) BOOST_TEST(rep[part][key] == rep[key]);
    }
  }
  // merge reports the unsplit sweep, byte for byte.
  BOOST_TEST(read_file(outputs().at("merge").file.string()) == read_file(outputs().at("sweep").file.string()));
}

BOOST_AUTO_TEST_CASE(every_schema_requires_the_envelope) {
  for (const auto& [schema, command] :
       std::map<std::string, std::string>{{"bounds", "bounds"},           {"sets", "sets"},
                                          {"disturbance", "disturbance"}, {"simulate", "simulate"},
                                          {"simulate-l1", "simulate-l1"}, {"proofs-check", "proofs-check"},
                                          {"sweep", "sweep"},             {"sweep-points", "sweep"},
                                          {"certify", "certify"},         {"reproduce", "reproduce"},
                                          {"check-run", "check-run"}}) {
    BOOST_TEST_CONTEXT(schema) {
      const json s = json::parse(read_file(kSchemas + schema + ".schema.json"));
      BOOST_TEST(s["$schema"] == "http://json-schema.org/draft-07/schema#");
      BOOST_TEST(s["additionalProperties"] == false);  // the top level lists its keys
      for (const std::string& key : kEnvelope) {
        bool required = false;
        for (const json& r : s["required"]) required = required || r == key;
        BOOST_TEST(required, key);
      }
      BOOST_TEST(s["properties"]["command"]["const"] == command);
      for (const std::string key : {"problem", "problem_file", "tubecert_version"})
        BOOST_TEST(s["properties"][key]["$ref"] == "common.schema.json#/definitions/" + key);
      BOOST_TEST(s["properties"].size() >= s["required"].size());
    }
  }
}

BOOST_AUTO_TEST_CASE(one_controller_has_the_shape_of_all) {
  const json& one = outputs().at("simulate-one").object;
  const json& all = outputs().at("simulate").object;
  std::vector<std::string> k1, k7;
  for (auto it = one.begin(); it != one.end(); ++it) k1.push_back(it.key());
  for (auto it = all.begin(); it != all.end(); ++it) k7.push_back(it.key());
  BOOST_TEST(k1 == k7, boost::test_tools::per_element());
  BOOST_REQUIRE(one["controllers"].size() == 1u);
  BOOST_TEST(all["controllers"].size() == 7u);
  // The same run, with or without the other six.
  BOOST_TEST((one["controllers"]["RMPC-L1"] == all["controllers"]["RMPC-L1"]));
}

BOOST_AUTO_TEST_CASE(a_comparison_that_was_not_computed_is_null) {
  // RMPC-L1 not swept: no containment in it and no percentage of it, for any zeta.
  const json& mpc = outputs().at("sweep-MPC").object;
  BOOST_REQUIRE(!mpc["sublevel"].empty());
  for (const auto& [zeta, row] : mpc["sublevel"].items()) {
    BOOST_TEST_CONTEXT("zeta " << zeta) {
      BOOST_TEST(row["MPC"]["subset_of_rmpc_l1"].is_null());
      BOOST_TEST(row["MPC"]["superset_of_rmpc_l1"].is_null());
      BOOST_TEST(row["MPC"]["pct"].is_null());
    }
  }
  BOOST_TEST(mpc["validation"].empty());  // no tube controller swept
  // Swept, they are decided.
  for (const auto& [zeta, row] : outputs().at("sweep").object["sublevel"].items()) {
    BOOST_TEST(row["MPC"]["subset_of_rmpc_l1"].is_boolean(), zeta);
    BOOST_TEST(row["RMPC-L1"]["superset_of_rmpc_l1"] == true, zeta);
  }
  // An estimator that was not run is null in disturbance.
  const json& d = outputs().at("disturbance-no-estimates").object;
  BOOST_TEST(d["random"].is_null());
  BOOST_TEST(d["adversarial"].is_null());
  BOOST_TEST(d["E_u"]["random"].is_null());
  BOOST_TEST(outputs().at("disturbance").object["adversarial"].is_object());
}

BOOST_AUTO_TEST_CASE(a_controller_that_cannot_run_is_named_in_the_same_shape) {
  // The pendulum: RMPC-L1's plant-input tube does not fit (a finding, exit 1).
  const fs::path dir = temp_dir("pendulum");
  const std::string pendulum = kSource + "/examples/pendulum.yaml";
  struct Case {
    std::string args, schema;
  };
  const std::string sweep = "sweep " + pendulum + " --grid-step 0.5 --controllers ";
  for (const Case& c : {Case{"simulate " + pendulum + " --controller RMPC-L1", "simulate.schema.json"},
                        Case{sweep + "RMPC-L1", "sweep.schema.json"},
                        Case{sweep + "RMPC,RMPC-L1", "sweep.schema.json"},
                        Case{"sets " + pendulum, "sets.schema.json"}}) {
    BOOST_TEST_CONTEXT(c.args) {
      const CliRun r = run_cli("--json " + c.args);
      BOOST_TEST(r.status == 1);
      const fs::path f = dir / "out.json";
      std::ofstream(f) << r.out;
      const CliRun v = validate(c.schema, f);
      BOOST_TEST(v.status == 0, v.out);
      const json j = json::parse(r.out);
      if (j["command"] == "sets") {
        BOOST_TEST(j["rmpc_l1"]["sets"].is_null());
        BOOST_TEST(j["rmpc_l1"]["finding"].is_string());
        continue;
      }
      BOOST_TEST(j["unavailable"].contains("RMPC-L1"));
      BOOST_TEST(!j["controllers"].contains("RMPC-L1"));
      if (j["controllers"].contains("RMPC")) {
        // RMPC's own K_H is known; its percentage of RMPC-L1's K_H is not (there is none).
        BOOST_TEST(j["controllers"]["RMPC"]["area_K_H"].is_number());
        BOOST_TEST(j["controllers"]["RMPC"]["area_K_H_pct_of_rmpc_l1"].is_null());
        BOOST_TEST(j["K_H_area"]["RMPC-L1"].is_null());
      } else {
        BOOST_TEST(j["controllers"].empty());
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(bad_input_gives_the_error_object) {
  const fs::path dir = temp_dir("errors");
  const fs::path bad = dir / "bad.yaml";
  run_shell("sed 's/omega: 0.9/omega: 2.5/' " + sh(kRef) + " > " + sh(bad.string()));
  struct Case {
    std::string args;
    int status;
    std::string kind, key;
  };
  const std::vector<Case> cases = {
      {"bounds " + (dir / "missing.yaml").string(), 2, "bad_input", ""},
      {"simulate " + bad.string(), 2, "bad_input", "l1.filter.first_order.omega"},
      {"sweep " + kRef + " --grid-step 0", 2, "bad_input", "--grid-step"},
      {"certify " + kRef + " --no-such-option", 2, "usage", ""},
      {"frobnicate", 2, "usage", ""},
      {"--max-facets 3 sets " + kRef, 3, "limit", ""},
      {"merge " + kRef + " /dev/null", 2, "bad_input", ""},
  };
  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.args) {
      const CliRun r = run_cli("--json " + c.args);
      BOOST_TEST(r.status == c.status);
      const fs::path f = dir / "error.json";
      std::ofstream(f) << r.out;
      const CliRun v = validate("error.schema.json", f);
      BOOST_TEST(v.status == 0, v.out);
      const json j = json::parse(r.out, nullptr, false);
      BOOST_TEST(j["error"]["kind"] == c.kind);
      BOOST_TEST(j["error"]["key"] == c.key);
      BOOST_TEST(j["exit_status"] == c.status);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_dropped_key_or_a_changed_type_fails_validation) {
  const fs::path dir = temp_dir("tampered");
  struct Tamper {
    std::string output, what;
    std::function<void(json&)> change;
    std::string expected;  // in the validator's message
  };
  const std::vector<Tamper> tampers = {
      {"bounds", "envelope key dropped", [](json& j) { j.erase("problem_file"); }, "'problem_file' is a required property"},
      {"sets", "old key name", [](json& j) { j["file"] = j["problem_file"]; }, "'file' was unexpected"},
      {"simulate-one", "bare controller object",
       [](json& j) { j = j["controllers"]["RMPC-L1"]; }, "'command' is a required property"},
      {"sweep", "integer as text", [](json& j) { j["n_grid"] = "189"; }, "n_grid: '189' is not of type 'integer'"},
      {"sweep-MPC", "false for not computed",
       [](json& j) { j["sublevel"]["10"]["MPC"]["subset_of_rmpc_l1"] = false; }, "False is not of type 'null'"},
      {"sweep", "null where computed",
       [](json& j) { j["sublevel"]["10"]["MPC"]["subset_of_rmpc_l1"] = nullptr; }, "None is not of type 'boolean'"},
      {"certify", "check verdict as text", [](json& j) { j["checks"][0]["holds"] = "yes"; }, "checks/0/holds"},
      {"check-run", "first failing step as text", [](json& j) { j["certificates"][0]["first_failing_step"] = "3"; },
       "certificates/0/first_failing_step"},
      {"check-run-plain", "statement dropped", [](json& j) { j["recursive_feasibility"].erase("statement"); },
       "recursive_feasibility"},
      {"proofs-check", "nested key dropped", [](json& j) { j["checks"][0].erase("min_slack"); }, "'min_slack' is a required"},
      {"disturbance", "vector entry as text", [](json& j) { j["W"]["lo"][0] = "x"; }, "W/lo/0"},
      {"simulate-l1", "version not a version", [](json& j) { j["tubecert_version"] = 1; }, "is not of type 'string'"},
      {"sweep-shard", "wrong command", [](json& j) { j["command"] = "merge"; }, "command: 'sweep' was expected"},
      {"reproduce", "a part's envelope dropped", [](json& j) { j["bounds"].erase("command"); }, "bounds"},
      {"reproduce", "a part's type changed", [](json& j) { j["comparison"]["qp_count"] = 1.5; }, "comparison"},
  };
  for (const Tamper& t : tampers) {
    BOOST_TEST_CONTEXT(t.output << ": " << t.what) {
      const Output& o = outputs().at(t.output);
      json j = o.object;
      t.change(j);
      const fs::path f = dir / (t.output + ".json");
      write(f, j);
      for (const std::string resolver : {"", "refresolver"}) {
        const CliRun v = validate(o.schema, f, resolver);
        BOOST_TEST(v.status == 1, "resolver '" << resolver << "': " << v.out);
        BOOST_TEST(v.out.find(t.expected) != std::string::npos, "resolver '" << resolver << "': " << v.out);
      }
      // The untouched object passes with either resolver.
      write(f, o.object);
      BOOST_TEST(validate(o.schema, f, "refresolver").status == 0);
    }
  }
}

// A part of a sweep carries the envelope; merge checks its types, and still reads a part
// without it (one written before the envelope, or by the MPI ranks, which exchange none).
BOOST_AUTO_TEST_CASE(merge_reads_the_envelope_of_a_part) {
  const fs::path dir = temp_dir("merge_envelope");
  const json& first = outputs().at("sweep-shard").object;
  const fs::path second = outputs().at("sweep-shard-2").file;
  const auto merge_with = [&](const json& part) {
    const fs::path f = dir / "part-1.json";
    write(f, part);
    return run_shell(std::string(TUBECERT_CLI) + " --json merge " + sh(kRef) + " " + sh(f.string()) + " " +
                     sh(second.string()) + " 2>" + sh((dir / "err.txt").string()));
  };
  json bare = first;
  for (const std::string& key : kEnvelope) bare.erase(key);
  const CliRun ok = merge_with(bare);
  BOOST_TEST(ok.status == 0);
  BOOST_TEST(ok.out == read_file(outputs().at("sweep").file.string()));
  json wrong = first;
  wrong["command"] = "merge";
  BOOST_TEST(merge_with(wrong).status == 2);
  BOOST_TEST(read_file((dir / "err.txt").string()).find("command: expected \"sweep\"") != std::string::npos);
  json typed = first;
  typed["problem_file"] = 7;
  BOOST_TEST(merge_with(typed).status == 2);
  BOOST_TEST(read_file((dir / "err.txt").string()).find("problem_file: expected a string") != std::string::npos);
}
