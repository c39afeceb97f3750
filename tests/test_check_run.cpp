// `tubecert check-run` (docs/check-run.md): the log simulate --out writes for each controller
// gives the verdicts and margins of simulate (one implementation of the certificates, CSV and
// JSON alike, exact plans included); planted logs (a step pushed out of Z, a u outside U, a NaN,
// a gap in k, a missing column, a log past the limits) get the right failures, messages and exit
// statuses; the reader's rules (io::parse_run_log); x(0) ∈ K_H and the recursive-feasibility
// statement; v from u; timestamps; certify --run.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "tubecert/io/run_log_file.h"

namespace fs = std::filesystem;
using nlohmann::json;
using tubecert_test::CliRun;
using tubecert_test::read_file;
using tubecert_test::run_cli;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kRef = kSource + "/examples/reference.yaml";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tubecert_test_check_run_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string sh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Out {
  int status = -1;
  json j;
};

// check-run with --json: the status and the object (the report or the error object).
Out check(const std::string& problem, const fs::path& log, const std::string& extra = "") {
  const CliRun r = run_cli("--json check-run " + sh(problem) + " " + sh(log.string()) + extra);
  Out o;
  o.status = r.status;
  o.j = json::parse(r.out, nullptr, false);
  return o;
}

// simulate --out DIR on the reference: the object and the directory with simulate-NAME.csv.
struct Simulated {
  fs::path dir;
  json j;
};
const Simulated& simulated() {
  static const Simulated s = [] {
    Simulated s;
    s.dir = temp_dir("simulate");
    const CliRun r = run_cli("--json --out " + sh(s.dir.string()) + " simulate " + sh(kRef));
    BOOST_REQUIRE_EQUAL(r.status, 0);
    s.j = json::parse(r.out);
    return s;
  }();
  return s;
}

// The lines of a CSV log; `edit` may change the cells of a data row (k = its first cell) or
// drop it (return false).
using Cells = std::vector<std::string>;
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> c;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) c.push_back(cell);
  if (!line.empty() && line.back() == ',') c.push_back("");
  return c;
}
std::string join(const Cells& c) {
  std::string s;
  for (std::size_t i = 0; i < c.size(); ++i) s += (i ? "," : "") + c[i];
  return s;
}
void rewrite(const fs::path& from, const fs::path& to, const std::function<bool(Cells& header, Cells& row)>& edit,
             const std::function<void(Cells& header)>& edit_header = nullptr) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  Cells header;
  std::vector<std::size_t> keep;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      out << line << "\n";
      continue;
    }
    Cells c = split(line);
    if (header.empty()) {
      header = c;
      if (edit_header) edit_header(c);
      out << join(c) << "\n";
      continue;
    }
    if (edit(header, c)) out << join(c) << "\n";
  }
}
std::size_t column(const Cells& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  BOOST_FAIL("no column " << name);
  return 0;
}

// A CSV log as the JSON log format: one array per column, null for an empty cell.
void csv_to_json(const fs::path& from, const fs::path& to) {
  std::ifstream in(from);
  std::string line;
  Cells header;
  json j = json::object();
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (line.rfind("# model: ", 0) == 0) j["model"] = line.substr(9);
      continue;
    }
    const Cells c = split(line);
    if (header.empty()) {
      header = c;
      for (const std::string& h : header) j[h] = json::array();
      continue;
    }
    for (std::size_t i = 0; i < header.size(); ++i) {
      const std::string& cell = i < c.size() ? c[i] : std::string();
      if (cell.empty()) j[header[i]].push_back(nullptr);
      else if (cell.find('/') != std::string::npos) j[header[i]].push_back(cell);  // an exact fraction stays text
      else if (header[i] == "k") j[header[i]].push_back(std::stoll(cell));
      else j[header[i]].push_back(std::stod(cell));
    }
  }
  std::ofstream(to) << j.dump();
}

const json* certificate(const json& certs, const std::string& name) {
  for (const json& c : certs)
    if (c["name"] == name) return &c;
  return nullptr;
}

// simulate's certificates and check-run's agree in everything simulate reports.
void same_certificates(const json& simulated, const json& checked) {
  BOOST_REQUIRE_EQUAL(simulated.size(), checked.size());
  for (std::size_t i = 0; i < simulated.size(); ++i) {
    const json& a = simulated[i];
    const json& b = checked[i];
    BOOST_TEST_CONTEXT(a["name"]) {
      for (const char* key : {"name", "holds", "margin", "margin_exact", "step", "where", "evaluations",
                              "premise_failed_steps"})
        BOOST_TEST((a[key] == b[key]), key << ": " << a[key] << " vs " << b[key]);
    }
  }
}

tubecert::io::RunLogFile parse(const std::string& text, Eigen::Index n = 2,
                               std::optional<tubecert::Rational> ts = std::nullopt) {
  tubecert::io::RunLogReadOptions o;
  o.n = n;
  o.sample_time = ts;
  o.problem_file = "p.yaml";
  return tubecert::io::parse_run_log(text, "run.csv", o);
}

// The InputError of parsing `text`: its key (row and column) and message.
std::pair<std::string, std::string> parse_error(const std::string& text, Eigen::Index n = 2) {
  try {
    parse(text, n);
  } catch (const tubecert::InputError& e) {
    BOOST_TEST(e.file() == "run.csv");
    return {e.key(), e.what()};
  }
  BOOST_ERROR("no error for: " << text);
  return {};
}

}  // namespace

// ---- the round trip: simulate --out, then check-run --------------------------------------

BOOST_AUTO_TEST_CASE(the_log_of_every_controller_gives_simulate_s_verdicts_and_margins) {
  const Simulated& s = simulated();
  BOOST_REQUIRE_EQUAL(s.j["controllers"].size(), 7u);
  for (const auto& [name, run] : s.j["controllers"].items()) {
    BOOST_TEST_CONTEXT(name) {
      const fs::path log = s.dir / ("simulate-" + name + ".csv");
      BOOST_REQUIRE(fs::exists(log));
      const Out o = check(kRef, log);
      BOOST_REQUIRE(o.j.is_object());
      BOOST_TEST(o.j["model"] == (name.find("L1") != std::string::npos ? "rmpc_l1" : "rmpc"));
      BOOST_TEST(o.j["model_source"] == "the log");
      BOOST_TEST(o.j["controller"] == name);
      // The verdicts of the run: feasible both ways, the first violation, the cost.
      BOOST_TEST(o.j["feasible"] == run["feasible"]);
      BOOST_TEST(o.j["feasible_outer"] == run["feasible_outer"]);
      BOOST_TEST(o.j["violation"] == run["violation"]);
      BOOST_TEST(o.j["violation_outer"] == run["violation_outer"]);
      BOOST_TEST(o.j["cost"] == run["cost"]);
      BOOST_TEST(o.j["cost_outer"] == run["cost_outer"]);
      BOOST_TEST(o.j["steps"] == run["steps"].size());
      if (name == "RMPC" || name == "RMPC-L1") {
        // The tube runs: every certificate of simulate, the same margins to the last bit.
        same_certificates(run["certificates"], o.j["certificates"]);
        BOOST_TEST(o.status == 0);
        BOOST_TEST(o.j["recursive_feasibility"].is_null());
      } else {
        // No nominal columns: x(0) ∈ K_H instead, and the plain memberships.
        BOOST_TEST(certificate(o.j["certificates"], "x(0) ∈ K_H") != nullptr);
        BOOST_TEST(certificate(o.j["certificates"], "x(k) − x̄0*(k) ∈ Z") == nullptr);
        BOOST_TEST(o.j["recursive_feasibility"].is_object());
        BOOST_TEST(o.status == (run["feasible"] == true ? 0 : 1));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(the_json_log_format_gives_the_same_result) {
  const Simulated& s = simulated();
  const fs::path dir = temp_dir("json_format");
  for (const std::string name : {"RMPC", "RMPC-L1", "LQR"}) {
    BOOST_TEST_CONTEXT(name) {
      const fs::path csv = s.dir / ("simulate-" + name + ".csv"), js = dir / (name + ".json");
      csv_to_json(csv, js);
      const Out a = check(kRef, csv), b = check(kRef, js);
      BOOST_TEST(b.status == a.status);
      BOOST_TEST(b.j["log_format"] == "json");
      same_certificates(a.j["certificates"], b.j["certificates"]);
      BOOST_TEST(a.j["violation"] == b.j["violation"]);
    }
  }
}

// On the boundary of K_H the exact fallback plans in rationals; the log keeps them as p/q and
// check-run certifies the same rationals (rounded to doubles, x − x̄0* would leave Z).
BOOST_AUTO_TEST_CASE(an_exact_plan_round_trips_as_fractions) {
  const fs::path dir = temp_dir("exact_plan");
  const CliRun r = run_cli("--json --out " + sh(dir.string()) + " simulate " + sh(kRef) + " --controller RMPC --x0=-1,2");
  BOOST_REQUIRE_EQUAL(r.status, 0);
  const json run = json::parse(r.out)["controllers"]["RMPC"];
  const std::string text = read_file((dir / "simulate-RMPC.csv").string());
  BOOST_TEST(text.find('/') != std::string::npos);  // the first plan is exact
  const Out o = check(kRef, dir / "simulate-RMPC.csv");
  BOOST_TEST(o.status == 0);
  same_certificates(run["certificates"], o.j["certificates"]);
  const fs::path js = dir / "log.json";
  csv_to_json(dir / "simulate-RMPC.csv", js);
  same_certificates(run["certificates"], check(kRef, js).j["certificates"]);
}

// Three states: Z kept as a zonotope (its margins estimates, the verdicts exact), K_H by LP.
BOOST_AUTO_TEST_CASE(in_three_states_the_round_trip_holds_too) {
  const fs::path dir = temp_dir("three_state");
  const std::string problem = kSource + "/examples/three_state.yaml";
  const CliRun r = run_cli("--json --out " + sh(dir.string()) + " simulate " + sh(problem) + " --x0=0.3,0.2,0.1");
  BOOST_REQUIRE_EQUAL(r.status, 0);
  const json runs = json::parse(r.out)["controllers"];
  for (const std::string name : {"RMPC", "RMPC-L1"}) {
    BOOST_TEST_CONTEXT(name) {
      const Out o = check(problem, dir / ("simulate-" + name + ".csv"));
      BOOST_TEST(o.status == 0);
      same_certificates(runs[name]["certificates"], o.j["certificates"]);
      BOOST_TEST((*certificate(o.j["certificates"], "x(k) − x̄0*(k) ∈ Z"))["margin_exact"] == false);
    }
  }
  const Out lqr = check(problem, dir / "simulate-LQR.csv");
  BOOST_TEST((*certificate(lqr.j["certificates"], "x(0) ∈ K_H"))["holds"] == true);
  BOOST_TEST((*certificate(lqr.j["certificates"], "x(0) ∈ K_H"))["margin_exact"] == false);
}

// ---- planted logs ---------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(a_step_pushed_out_of_Z_fails_there_and_leaves_the_claim_not_covered) {
  const fs::path dir = temp_dir("pushed");
  const fs::path log = dir / "pushed.csv";
  rewrite(simulated().dir / "simulate-RMPC.csv", log, [](Cells& h, Cells& c) {
    if (c[0] == "5") c[column(h, "x1")] = std::to_string(std::stod(c[column(h, "x1")]) + 0.6);
    return true;
  });
  const Out o = check(kRef, log);
  BOOST_TEST(o.status == 1);
  const json& certs = o.j["certificates"];
  const json* tube = certificate(certs, "x(k) − x̄0*(k) ∈ Z");
  BOOST_REQUIRE(tube);
  BOOST_TEST((*tube)["holds"] == false);
  BOOST_TEST((*tube)["first_failing_step"] == 5);
  BOOST_TEST((*tube)["failing_steps"] == 1);
  BOOST_TEST((*tube)["margin"].get<double>() < 0);
  // The jump is a model error outside W at k = 4 (into x(5)) and k = 5 (out of it): the tube's
  // claim there is not covered, and holds where it is.
  const json* w = certificate(certs, "w(k) ∈ W");
  BOOST_TEST((*w)["holds"] == false);
  BOOST_TEST((*w)["first_failing_step"] == 4);
  const json* claim = certificate(certs, "x(k+1) − x̄1*(k) ∈ Z");
  BOOST_TEST((*claim)["holds"] == true);
  BOOST_TEST((*claim)["premise_failed_steps"] == 2);
  BOOST_TEST((*claim)["first_not_covered_step"] == 4);
  BOOST_TEST((*certificate(certs, "x(k) ∈ X"))["first_not_covered_step"] == 5);
  BOOST_TEST((*certificate(certs, "u(k) ∈ U"))["holds"] == true);
  // The text names the first failing step.
  const CliRun text = run_cli("check-run " + sh(kRef) + " " + sh(log.string()));
  BOOST_TEST(text.status == 1);
  BOOST_TEST(text.out.find("fails at 1 step(s), first at k = 5") != std::string::npos, text.out);
  BOOST_TEST(text.out.find("check-run FAILED") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_u_outside_U_fails_u_in_U_alone) {
  const fs::path log = temp_dir("u") / "u.csv";
  rewrite(simulated().dir / "simulate-RMPC.csv", log, [](Cells& h, Cells& c) {
    if (c[0] == "3") c[column(h, "u")] = "6";
    return true;
  });
  const Out o = check(kRef, log);
  BOOST_TEST(o.status == 1);
  for (const json& c : o.j["certificates"]) {
    BOOST_TEST_CONTEXT(c["name"]) {
      if (c["name"] == "u(k) ∈ U") {
        BOOST_TEST(c["holds"] == false);
        BOOST_TEST(c["margin"] == -1.0);  // exactly: 5 − 6
        BOOST_TEST(c["first_failing_step"] == 3);
        BOOST_TEST(c["failing_steps"] == 1);
      } else {
        BOOST_TEST(c["holds"] == true);
      }
    }
  }
  BOOST_TEST(o.j["feasible"] == false);
  BOOST_TEST(o.j["feasible_outer"] == true);  // v is logged apart
  BOOST_TEST(o.j["violation"]["step"] == 3);
  BOOST_TEST(o.j["violation"]["constraint"] == "u(k) ∈ U");
  BOOST_TEST(o.j["violation"]["amount"] == 1.0);
  // --fast: the filter decides first; the same verdicts and first failing steps.
  const Out f = check(kRef, log, " --fast");
  BOOST_TEST(f.status == 1);
  BOOST_REQUIRE_EQUAL(f.j["certificates"].size(), o.j["certificates"].size());
  for (std::size_t i = 0; i < o.j["certificates"].size(); ++i) {
    BOOST_TEST(f.j["certificates"][i]["holds"] == o.j["certificates"][i]["holds"]);
    BOOST_TEST(f.j["certificates"][i]["first_failing_step"] == o.j["certificates"][i]["first_failing_step"]);
  }
}

BOOST_AUTO_TEST_CASE(a_bad_log_is_exit_2_naming_the_file_the_row_and_the_column) {
  const fs::path dir = temp_dir("bad");
  const fs::path src = simulated().dir / "simulate-RMPC.csv";
  struct Case {
    std::string label;
    std::function<bool(Cells&, Cells&)> edit;
    std::function<void(Cells&)> header;
    std::string key, message;
  };
  const std::vector<Case> cases = {
      {"nan", [](Cells& h, Cells& c) { return c[0] == "4" ? (c[column(h, "x2")] = "NaN", true) : true; }, nullptr,
       "row 5 (line 9), column x2", "NaN"},
      {"gap", [](Cells&, Cells& c) { return c[0] != "7"; }, nullptr, "row 8 (line 12), column k", "got 8: a gap"},
      {"missing", [](Cells& h, Cells& c) { return c.erase(c.begin() + column(h, "x2")), true; },
       [](Cells& h) { h.erase(h.begin() + 2); }, "header (line 4)", "a column x2"},
      {"short row", [](Cells&, Cells& c) { return c[0] == "2" ? (c.pop_back(), true) : true; }, nullptr,
       "row 3 (line 7)", "8 cells"},
      {"text", [](Cells& h, Cells& c) { return c[0] == "6" ? (c[column(h, "v")] = "0.1.2", true) : true; }, nullptr,
       "row 7 (line 11), column v", "a finite decimal number"},
      {"empty in the middle", [](Cells& h, Cells& c) { return c[0] == "9" ? (c[column(h, "u")] = "", true) : true; },
       nullptr, "row 10 (line 14), column u", "only the last row"},
  };
  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.label) {
      const fs::path log = dir / (c.label + ".csv");
      rewrite(src, log, c.edit, c.header);
      const Out o = check(kRef, log);
      BOOST_TEST(o.status == 2);
      BOOST_TEST(o.j["exit_status"] == 2);
      BOOST_TEST(o.j["error"]["kind"] == "bad_input");
      BOOST_TEST(o.j["error"]["file"] == log.string());
      BOOST_TEST(o.j["error"]["key"] == c.key);
      const std::string m = o.j["error"]["message"];
      BOOST_TEST(m.find(c.message) != std::string::npos, m);
      BOOST_TEST(m.find(log.string()) == 0u, m);  // the message opens with the file
    }
  }
}

BOOST_AUTO_TEST_CASE(a_log_longer_than_the_limits_is_refused) {
  const fs::path log = temp_dir("long") / "long.csv";
  {
    std::ofstream f(log);
    f << "k,x1,x2,u\n";
    for (std::size_t k = 0; k <= tubecert::io::kMaxRunLogRows; ++k) f << k << ",0,0,0\n";
  }
  const Out o = check(kRef, log);
  BOOST_TEST(o.status == 2);
  const std::string m = o.j["error"]["message"];
  BOOST_TEST(m.find("at most 200001 rows") != std::string::npos, m);
  BOOST_TEST(o.j["error"]["key"] == "line 200003");
}

// ---- the reader's rules ----------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(the_reader_takes_what_logs_look_like) {
  // A byte-order mark, CRLF, comments, quoted and capitalised names, a pandas index column
  // without a name and an unknown column (ignored, listed), spaces around cells.
  const std::string text =
      "\xEF\xBB\xBF# a comment\r\n# model: rmpc_l1\r\n# controller: mine\r\n"
      ",\"K\",X1,x2, U ,time\r\n0,0,1.5,-2,0.25,0.0\r\n1,1, 1e-1 ,2.5E+1,,0.1\r\n\r\n";
  const tubecert::io::RunLogFile f = parse(text);
  BOOST_TEST(f.format == "csv");
  BOOST_TEST(f.log.rows() == 2u);
  BOOST_TEST(f.log.steps() == 1u);
  BOOST_TEST(f.log.x[1](0) == 0.1);
  BOOST_TEST(f.log.x[1](1) == 25.0);
  BOOST_TEST(f.log.u[0] == 0.25);
  BOOST_TEST(f.log.model == "rmpc_l1");
  BOOST_TEST(f.log.controller == "mine");
  BOOST_TEST(!f.log.has_v());
  BOOST_REQUIRE_EQUAL(f.ignored.size(), 2u);
  BOOST_TEST(f.ignored[0] == "(column 1 without a name)");
  BOOST_TEST(f.ignored[1] == "time");
  BOOST_TEST(f.log.k[0] == 0);
  // A subnormal is a double like any other.
  BOOST_TEST(parse("k,x1,x2,u\n0,4.9e-324,0,0\n").log.x[0](0) > 0);
  // The nominal columns may hold exact fractions, and only they.
  const tubecert::io::RunLogFile q = parse("k,x1,x2,u,v,xbar1,xbar2,vbar\n0,0,0,0,0,1/3,0.5,-2/7\n1,0,0,,,,,\n");
  BOOST_REQUIRE_EQUAL(q.log.xbar_exact.size(), 1u);
  BOOST_REQUIRE(q.log.xbar_exact[0].has_value());
  BOOST_TEST((*q.log.xbar_exact[0])(0) == tubecert::Rational(1, 3));
  BOOST_TEST((*q.log.xbar_exact[0])(1) == tubecert::Rational(1, 2));
  BOOST_TEST(*q.log.vbar_exact[0] == tubecert::Rational(-2, 7));
  BOOST_TEST(q.log.xbar[0](0) == 1.0 / 3.0);
  // JSON: arrays per column, null for an empty cell, texts as metadata.
  const tubecert::io::RunLogFile j =
      parse(R"({"model": "rmpc", "source": "bench", "k": [3, 4], "x1": [1, 2.5], "x2": [0, -1e-3], "u": [0.5, null]})");
  BOOST_TEST(j.format == "json");
  BOOST_TEST(j.log.k[0] == 3);
  BOOST_TEST(j.log.x[1](1) == -1e-3);
  BOOST_TEST(j.log.steps() == 1u);
  BOOST_TEST(j.log.notes.size() == 1u);
  // Timestamps equally spaced by the sample time: rows numbered from k = 0.
  const tubecert::io::RunLogFile t = parse("t,x1,x2,u\n10.0,0,0,0\n10.1,0,0,0\n10.2,0,0,\n", 2, tubecert::Rational(1, 10));
  BOOST_TEST(t.timestamps);
  BOOST_TEST(t.log.k[2] == 2);
}

BOOST_AUTO_TEST_CASE(the_reader_refuses_with_the_row_and_the_column) {
  struct Case {
    std::string text, key, message;
  };
  const std::vector<Case> cases = {
      {"k,x1,x2,u\n0,1,inf,0\n", "row 1 (line 2), column x2", "NaN and infinities"},
      {"k,x1,x2,u\n0,1,1e400,0\n", "row 1 (line 2), column x2", "range of a double"},
      {"k,x1,x2,u\n0,1/3,0,0\n", "row 1 (line 2), column x1", "a finite decimal number, got \"1/3\""},
      {"k,x1,x2,u\n0,0x1p3,0,0\n", "row 1 (line 2), column x1", "a finite decimal number"},
      {"k,x1,x2,u\n0,0,0,0\n1.5,0,0,\n", "row 2 (line 3), column k", "an integer step"},
      {"k,x1,x2,u\n5,0,0,0\n4,0,0,\n", "row 2 (line 3), column k", "k = 6"},
      {"k,x1,x2,u,v\n0,0,0,0,0\n1,0,0,,1\n", "row 2 (line 3), column v", "as u is empty"},
      {"k,x1,x2,u,v\n0,0,0,0,\n1,0,0,0,0\n", "row 1 (line 2), column v", "only the last row"},
      {"k,x1,x2,u,xbar1\n0,0,0,0,0\n", "header (line 1)", "a column xbar2"},
      {"k,x1,x2,u,vbar\n0,0,0,0,0\n", "header (line 1)", "xbar1..xbarn with vbar"},
      {"k,x1,x2,x3,u\n0,0,0,0,0\n", "header (line 1)", "the problem has n = 2"},
      {"k;x1;x2;u\n0;0;0;0\n", "header (line 1)", "separated by commas"},
      {"k,x1,x2,x1,u\n0,0,0,0,0\n", "header (line 1)", "twice"},
      {"x1,x2,u\n0,0,0\n", "header (line 1)", "a column k (the step) or t"},
      {"k,x1,x2\n0,0,0\n", "header (line 1)", "a column u"},
      {"k,x1,x2,u\n", "", "at least one row"},
      {"# only a comment\n", "", "a header row"},
      {"t,x1,x2,u\n0,0,0,0\n", "header (line 1)", "plant.sample_time"},
      {R"({"k": [0, 1], "x1": [0, 0], "x2": [0], "u": [0, null]})", "column x2", "2 entries"},
      {R"({"k": [0], "x1": [0], "x2": [[0]], "u": [0]})", "row 1 (x2[0]), column x2", "a number"},
      {R"({"k": [0], "x1": [0], "x2": [true], "u": [0]})", "row 1 (x2[0]), column x2", "a number"},
      {R"({"k": [0], "x1": [0], "x2": [0], "u": [0], "k": [1]})", "(document)", "the key \"k\" twice"},
      {R"({"k": [0], "x1": [0], "x2": ["nan"], "u": [0]})", "row 1 (x2[0]), column x2", "NaN"},
      {R"({"k": [0], "x1": 7, "x2": [0], "u": [0]})", "x1", "an array of numbers"},
      {R"({"k": [0], "x1": [0], "x2": [0], "u": [0])", "byte 42", "valid JSON"},
  };
  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.text) {
      const auto [key, message] = parse_error(c.text);
      BOOST_TEST(key == c.key);
      BOOST_TEST(message.find(c.message) != std::string::npos, message);
    }
  }
}

// ---- without nominal columns: x(0) ∈ K_H and the statement -----------------------------------

BOOST_AUTO_TEST_CASE(without_a_nominal_the_start_is_checked_against_K_H) {
  const fs::path dir = temp_dir("K_H");
  // The RMPC run without its nominal columns: x(0) ∈ K_H, every w in W, the statement covers it.
  const fs::path plain = dir / "plain.csv";
  auto drop_nominal = [](Cells& c) { c.resize(5); };
  rewrite(simulated().dir / "simulate-RMPC.csv", plain, [&](Cells&, Cells& c) { return drop_nominal(c), true; },
          drop_nominal);
  Out o = check(kRef, plain);
  BOOST_TEST(o.status == 0);
  const json* kh = certificate(o.j["certificates"], "x(0) ∈ K_H");
  BOOST_REQUIRE(kh);
  BOOST_TEST((*kh)["holds"] == true);
  BOOST_TEST((*kh)["margin_exact"] == true);
  BOOST_TEST(o.j["recursive_feasibility"]["x0_in_K_H"] == true);
  BOOST_TEST(o.j["recursive_feasibility"]["all_w_in_W"] == true);
  BOOST_TEST(o.j["recursive_feasibility"]["covered_through"] == 15);
  BOOST_TEST(o.j["not_checked"].size() == 3u);
  // The same run with a jump at k = 5: the statement covers the disturbances up to k = 4.
  const fs::path jump = dir / "jump.csv";
  rewrite(plain, jump, [](Cells&, Cells& c) {
    if (c[0] == "5") c[1] = std::to_string(std::stod(c[1]) + 0.6);
    return true;
  });
  o = check(kRef, jump);
  BOOST_TEST(o.status == 1);
  BOOST_TEST(o.j["recursive_feasibility"]["all_w_in_W"] == false);
  BOOST_TEST(o.j["recursive_feasibility"]["first_w_outside"] == 4);
  BOOST_TEST(o.j["recursive_feasibility"]["covered_through"] == 4);
  // A start outside K_H (in X): the certificate fails and the statement says nothing.
  const fs::path outside = dir / "outside.csv";
  std::ofstream(outside) << "k,x1,x2,u\n0,4.9,1.9,\n";
  o = check(kRef, outside);
  BOOST_TEST(o.status == 1);
  BOOST_TEST((*certificate(o.j["certificates"], "x(0) ∈ K_H"))["holds"] == false);
  BOOST_TEST((*certificate(o.j["certificates"], "x(k) ∈ X"))["holds"] == true);
  BOOST_TEST(o.j["recursive_feasibility"]["x0_in_K_H"] == false);
  BOOST_TEST(o.j["recursive_feasibility"]["covered_through"].is_null());
  const std::string st = o.j["recursive_feasibility"]["statement"];
  BOOST_TEST(st.find("says nothing") != std::string::npos, st);
}

// ---- the model, v, timestamps ----------------------------------------------------------------

BOOST_AUTO_TEST_CASE(v_is_u_only_where_the_model_says_so) {
  const fs::path dir = temp_dir("v");
  // RMPC's log without v (k_m = 0, model rmpc): v = u, the same certificates.
  const fs::path no_v = dir / "no_v.csv";
  auto drop_v = [](Cells& c) { c.erase(c.begin() + 4); };
  rewrite(simulated().dir / "simulate-RMPC.csv", no_v, [&](Cells&, Cells& c) { return drop_v(c), true; }, drop_v);
  const Out a = check(kRef, no_v);
  BOOST_TEST(a.status == 0);
  BOOST_TEST(a.j["v_note"].is_string());
  same_certificates(check(kRef, simulated().dir / "simulate-RMPC.csv").j["certificates"], a.j["certificates"]);
  // Without ua, RMPC-L1's e_u(k) is taken from u + k_m'x: with k_m = 0 that is u_a itself.
  const fs::path no_ua = dir / "no_ua.csv";
  auto drop_ua = [](Cells& c) { c.erase(c.begin() + 5); };
  rewrite(simulated().dir / "simulate-RMPC-L1.csv", no_ua, [&](Cells&, Cells& c) { return drop_ua(c), true; }, drop_ua);
  const Out l1 = check(kRef, no_ua);
  BOOST_TEST(l1.status == 0);
  BOOST_TEST(certificate(l1.j["certificates"], "e_u(k) ∈ E_u") != nullptr);
  same_certificates(check(kRef, simulated().dir / "simulate-RMPC-L1.csv").j["certificates"], l1.j["certificates"]);
  // Model rmpc_l1 needs v (the l1 layer's reference is not the plant input).
  const Out b = check(kRef, no_v, " --model rmpc_l1");
  BOOST_TEST(b.status == 2);
  BOOST_TEST(std::string(b.j["error"]["message"]).find("a column v") != std::string::npos);
  // --model overrides the log's own line: RMPC-L1's run against model rmpc (W, not W_l1).
  const Out c = check(kRef, simulated().dir / "simulate-RMPC-L1.csv", " --model rmpc");
  BOOST_TEST(c.j["model"] == "rmpc");
  BOOST_TEST(c.j["model_source"] == "--model");
  BOOST_TEST(certificate(c.j["certificates"], "e_u(k) ∈ E_u") == nullptr);
}

BOOST_AUTO_TEST_CASE(timestamps_need_the_problem_s_sample_time) {
  const fs::path dir = temp_dir("timestamps");
  const fs::path problem = dir / "reference_ts.yaml";
  {
    std::string text = read_file(kRef);
    const std::size_t plant = text.find("\nplant:");
    BOOST_REQUIRE(plant != std::string::npos);
    text.insert(text.find('\n', plant + 1) + 1, "  sample_time: 0.1\n");
    std::ofstream(problem) << text;
  }
  const fs::path src = simulated().dir / "simulate-RMPC.csv";
  auto to_t = [](double scale) {
    return [scale](Cells&, Cells& c) {
      c[0] = std::to_string(std::stoi(c[0]) * scale + 100.0);
      return true;
    };
  };
  const fs::path t1 = dir / "t.csv", t2 = dir / "t2.csv";
  rewrite(src, t1, to_t(0.1), [](Cells& h) { h[0] = "t"; });
  rewrite(src, t2, to_t(0.2), [](Cells& h) { h[0] = "t"; });
  const Out a = check(problem.string(), t1);
  BOOST_TEST(a.status == 0);
  BOOST_TEST(a.j["timestamps"] == true);
  same_certificates(check(kRef, src).j["certificates"], a.j["certificates"]);
  const Out b = check(problem.string(), t2);
  BOOST_TEST(b.status == 2);
  BOOST_TEST(std::string(b.j["error"]["message"]).find("equally spaced by 0.2 s") != std::string::npos,
             b.j["error"]["message"]);
  const Out c = check(kRef, t1);
  BOOST_TEST(c.status == 2);
  BOOST_TEST(std::string(c.j["error"]["message"]).find("gives no plant.sample_time") != std::string::npos);
}

// ---- --out and certify --run -----------------------------------------------------------------

BOOST_AUTO_TEST_CASE(out_writes_the_printed_object) {
  const fs::path dir = temp_dir("out");
  const CliRun r = run_cli("--json --out " + sh(dir.string()) + " check-run " + sh(kRef) + " " +
                           sh((simulated().dir / "simulate-RMPC.csv").string()));
  BOOST_TEST(r.status == 0);
  BOOST_TEST(read_file((dir / "check-run.json").string()) == r.out);
}

// --svg: the figure of simulate for the logged run (with the nominal columns, the tube outlines
// x̄(k) ⊕ Z are drawn); refused before anything is computed in three states.
BOOST_AUTO_TEST_CASE(svg_draws_the_logged_run_with_its_tube) {
  const fs::path dir = temp_dir("svg");
  const CliRun r = run_cli("check-run " + sh(kRef) + " " + sh((simulated().dir / "simulate-RMPC-L1.csv").string()) +
                           " --model rmpc_l1 --svg " + sh(dir.string()));
  BOOST_TEST(r.status == 0);
  const std::string svg = read_file((dir / "check-run.svg").string());
  BOOST_TEST(svg.find("<svg") == 0u);
  BOOST_TEST(svg.find("RMPC-L1") != std::string::npos);
  BOOST_TEST(svg.find("tube x̄0*(k) ⊕ Z (outline") != std::string::npos);
  // The same log without its nominal columns: no tube to draw.
  const fs::path bare = dir / "bare.csv";
  {
    std::ifstream in(simulated().dir / "simulate-RMPC-L1.csv");
    std::ofstream out(bare);
    std::string line;
    std::vector<std::size_t> keep;
    bool header = true;
    while (std::getline(in, line)) {
      if (line.rfind("#", 0) == 0) continue;
      const Cells c = split(line);
      if (header) {
        for (std::size_t i = 0; i < c.size(); ++i)
          if (c[i].rfind("xbar", 0) != 0 && c[i] != "vbar") keep.push_back(i);
        header = false;
      }
      Cells kept;
      for (std::size_t i : keep) kept.push_back(i < c.size() ? c[i] : "");
      out << join(kept) << "\n";
    }
  }
  const fs::path dir2 = temp_dir("svg_bare");
  BOOST_TEST(run_cli("check-run " + sh(kRef) + " " + sh(bare.string()) + " --model rmpc_l1 --svg " + sh(dir2.string()))
                 .status == 0);
  const std::string bare_svg = read_file((dir2 / "check-run.svg").string());
  BOOST_TEST(bare_svg.find("tube x̄0*(k) ⊕ Z (outline") == std::string::npos);
  auto polygons = [](const std::string& t) {
    std::size_t n = 0;
    for (std::size_t at = t.find("<polygon"); at != std::string::npos; at = t.find("<polygon", at + 1)) ++n;
    return n;
  };
  BOOST_TEST(polygons(svg) > polygons(bare_svg));  // the tube outlines
  const CliRun three = run_cli("check-run " + sh(kSource + "/examples/three_state.yaml") + " " + sh(bare.string()) +
                               " --svg " + sh(dir2.string()));
  BOOST_TEST(three.status == 2);
}

BOOST_AUTO_TEST_CASE(certify_gates_on_run_logs) {
  const fs::path dir = temp_dir("certify");
  const fs::path good = simulated().dir / "simulate-RMPC-L1.csv", bad = dir / "bad.csv";
  rewrite(simulated().dir / "simulate-RMPC.csv", bad, [](Cells& h, Cells& c) {
    if (c[0] == "3") c[column(h, "u")] = "6";
    return true;
  });
  const std::string base = "--json certify " + sh(kRef) + " --no-sweep --no-adversarial --run " + sh(good.string());
  const CliRun ok = run_cli(base);
  BOOST_TEST(ok.status == 0);
  const CliRun fail = run_cli(base + " --run " + sh(bad.string()));
  BOOST_TEST(fail.status == 1);
  const json j = json::parse(fail.out);
  std::map<std::string, json> lines;
  for (const json& c : j["checks"]) lines[c["name"]] = c;
  BOOST_REQUIRE(lines.count("run log " + good.string()));
  BOOST_REQUIRE(lines.count("run log " + bad.string()));
  BOOST_TEST(lines["run log " + good.string()]["holds"] == true);
  BOOST_TEST(lines["run log " + bad.string()]["holds"] == false);
  const std::string detail = lines["run log " + bad.string()]["detail"];
  BOOST_TEST(detail.find("u(k) ∈ U fails at 1 step(s), first at k = 3") != std::string::npos, detail);
  // A bad log is bad input before any work.
  const CliRun missing = run_cli("certify " + sh(kRef) + " --run " + sh((dir / "none.csv").string()));
  BOOST_TEST(missing.status == 2);
}
