// Regression tests for the hostile-input probe of issue 12: every option value and every byte
// of a problem file is untrusted; a failed premise is a finding (exit 1), not bad input.
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.h"

using tubecert_test::Outcome;
using tubecert_test::read_file;
using tubecert_test::run_cli;
using tubecert_test::run_err;

namespace {

const std::string kSource = TUBECERT_SOURCE_DIR;
const std::string kRef = kSource + "/examples/reference.yaml";

std::filesystem::path temp_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_cli_hardening", name); }

std::string write(const std::string& name, const std::string& bytes) {
  const auto f = temp_dir(name) / "problem.yaml";
  std::ofstream(f, std::ios::binary) << bytes;
  return f.string();
}

}  // namespace

BOOST_AUTO_TEST_CASE(non_finite_and_wrapped_numbers_are_usage_errors) {
  for (const std::string& a : {"bounds " + kRef + " --gamma0 nan", "bounds " + kRef + " --r-inf inf",
                               "bounds " + kRef + " --l1-tol nan", "proofs-check " + kRef + " --gamma0 nan",
                               "simulate-l1 " + kRef + " --x0 nan,0", "simulate-l1 " + kRef + " --xi inf",
                               "simulate-l1 " + kRef + " --r -inf", "disturbance " + kRef + " --seed -1",
                               "disturbance " + kRef + " --seed 99999999999999999999",
                               "simulate-l1 " + kRef + " --steps 5000000"}) {
    const Outcome o = run_err(a);
    BOOST_TEST(o.status == 2, a);
    BOOST_TEST(o.err.find("internal") == std::string::npos, a);  // a usage error, said as one
  }
  // The largest seed that fits is accepted.
  BOOST_TEST(run_cli("disturbance " + kRef + " --seed 18446744073709551615 --no-adversarial --runs 5").status == 0);
}

BOOST_AUTO_TEST_CASE(a_report_that_cannot_be_written_fails_the_run_and_writes_nothing) {
  if (!std::filesystem::exists("/dev/full")) return;
  const auto out = temp_dir("devfull");
  const tubecert_test::CliRun r = run_cli("--out " + out.string() + " bounds " + kRef + " > /dev/full");
  BOOST_TEST(r.status == 2);
  BOOST_TEST(std::filesystem::is_empty(out));
}

BOOST_AUTO_TEST_CASE(a_failed_premise_is_a_finding_with_the_whole_report) {
  // λθ >= 1 (the tutorial's slow filter) and Assumption A2 failing (the reference with a
  // filter of ω = 0.01): the report is printed in full, the exit status is 1, stderr says why.
  const std::string slow = kSource + "/tests/tutorial/slow_filter.yaml";
  const tubecert_test::CliRun r = run_cli("bounds " + slow);
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.out.find(">= 1: FAILS") != std::string::npos);
  BOOST_TEST(run_err("bounds " + slow).err.find("finding") != std::string::npos);
  std::string text = read_file(kRef);
  text.replace(text.find("omega: 0.95"), 11, "omega: 0.01");
  const std::string a2 = write("a2_fails", text);
  const tubecert_test::CliRun r2 = run_cli("bounds " + a2);
  BOOST_TEST(r2.status == 1);
  BOOST_TEST(r2.out.find("Assumption A2 FAILS") != std::string::npos);
  BOOST_TEST(run_err("bounds " + a2).err.find("Assumption A2 (M13) fails") != std::string::npos);
  BOOST_TEST(run_cli("bounds " + kRef).status == 0);
}

BOOST_AUTO_TEST_CASE(the_bytes_of_a_problem_file_are_checked_first) {
  const std::string ref = read_file(kRef);
  struct Case {
    const char* name;
    std::string bytes;
    const char* message;
  };
  const Case cases[] = {
      {"second_document", ref + "---\nname: other\n", "one YAML document"},
      {"broken_second_document", ref + "---\n[unclosed\n", "valid YAML"},
      {"latin1", "name: caf\xe9\n" + ref, "not UTF-8"},
      {"overlong", ref + "# \xc0\xaf\n", "not UTF-8"},
      {"surrogate", ref + "# \xed\xa0\x80\n", "not UTF-8"},
      {"huge", ref + std::string(5u << 20, '#'), "at most"},
  };
  for (const Case& c : cases) {
    const auto out = temp_dir(std::string("out_") + c.name);
    const Outcome o = run_err("--out " + out.string() + " bounds " + write(c.name, c.bytes));
    BOOST_TEST(o.status == 2, c.name);
    BOOST_TEST(o.err.find(c.message) != std::string::npos, c.name << ": " << o.err);
    BOOST_TEST(std::filesystem::is_empty(out), c.name);
  }
  // Valid UTF-8 beyond ASCII (a comment in Greek, a BOM) is fine.
  BOOST_TEST(run_cli("bounds " + write("greek", "\xef\xbb\xbf" + ref + "# θ ξ ℓ1\n")).status == 0);
  // A directory is not a problem file.
  BOOST_TEST(run_cli("bounds " + kSource + "/examples").status == 2);
}

BOOST_AUTO_TEST_CASE(numbers_double_cannot_hold_or_too_long_are_refused_by_key) {
  const std::string ref = read_file(kRef);
  const std::string anchor = "  r_max: 5 ";
  BOOST_REQUIRE(ref.find(anchor) != std::string::npos);
  for (const std::string& v : {std::string("1e-400"), std::string("1e400"), std::string("5e-324"),
                               "0." + std::string(80, '3')}) {
    std::string text = ref;
    text.replace(text.find(anchor), anchor.size(), "  r_max: " + v + " ");
    const Outcome o = run_err("bounds " + write("number", text));
    BOOST_TEST(o.status == 2, v);
    BOOST_TEST(o.err.find("disturbance.r_max") != std::string::npos, v << ": " << o.err);
  }
}

BOOST_AUTO_TEST_CASE(the_problem_name_is_escaped_in_every_figure) {
  std::string text = read_file(kRef);
  text.replace(text.find("name: reference"), 15, "name: \"R&D <plant>\"");
  const std::string f = write("markup_name", text);
  const auto dir = temp_dir("markup_svg");
  BOOST_REQUIRE(run_cli("sets " + f + " --svg " + dir.string()).status == 0);
  BOOST_REQUIRE(run_cli("simulate " + f + " --svg " + dir.string()).status == 0);
  BOOST_REQUIRE(run_cli("--out " + dir.string() + " reproduce " + f + " --grid-step 0.5 --no-adversarial").status == 0);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".svg" && ext != ".html") continue;
    ++files;
    const std::string s = read_file(e.path().string());
    BOOST_TEST(s.find("R&D") == std::string::npos, e.path());      // the raw text never appears
    BOOST_TEST(s.find("<plant>") == std::string::npos, e.path());
    BOOST_TEST(s.find("R&amp;D &lt;plant&gt;") != std::string::npos, e.path());
  }
  BOOST_TEST(files >= 8);  // 2 sets + 1 simulate + 5 evaluation figures + report.html
}

BOOST_AUTO_TEST_CASE(runaway_work_ends_at_the_time_limit_with_a_message) {
  // A slow pole (A_K's spectral radius near 0.97) needs s = 194 mRPI terms at the reference's
  // ε and set certificates over 776 vertices of K_H (more than 10 s in all): with a 2 s budget
  // the run stops in one of the set stages with exit 3, says where and what to change, and
  // writes nothing. Which stage depends on the machine and its load: the mRPI sum (before the 2-D
  // partial sums kept only the polygon, always there), the terminal sets, the Pre recursion or
  // the certificates. (This was
  // ε = 1e-300 on the reference, which validation now refuses.)
  const std::string f = kSource + "/tests/data/probe2/limits_slow_pole.yaml";
  const auto out = temp_dir("slow_pole_out");
  const Outcome o = run_err("--time-limit 2 --out " + out.string() + " sets " + f);
  BOOST_TEST(o.status == 3);
  BOOST_TEST(o.err.find("time limit of 2 s") != std::string::npos, o.err);
  // "reached in <what>, in model rmpc, <stage>; nothing was delivered": the step and the stage named.
  BOOST_TEST(std::regex_search(o.err, std::regex("reached in [^,]+.*, in model rmpc, [^;]+; nothing was delivered")),
             o.err);
  BOOST_TEST(o.err.find("mrpi_epsilon") != std::string::npos, o.err);
  BOOST_TEST(std::filesystem::is_empty(out));
  BOOST_TEST(run_cli("--time-limit nan sets " + kRef).status == 2);
  BOOST_TEST(run_cli("--time-limit -1 sets " + kRef).status == 2);
}

BOOST_AUTO_TEST_CASE(an_unknown_key_gets_a_did_you_mean_hint_when_it_is_a_plausible_typo) {
  std::string text = read_file(kRef);
  text.replace(text.find("  grid_step: 0.05"), 17, "  grid_stpe: 0.05");
  Outcome o = run_err("bounds " + write("typo", text));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(o.err.find("evaluation.grid_stpe") != std::string::npos, o.err);
  BOOST_TEST(o.err.find("did you mean \"grid_step\"") != std::string::npos, o.err);
  text = read_file(kRef);
  text.replace(text.find("  grid_step: 0.05"), 17, "  zzzzzzzzz: 0.05");
  o = run_err("bounds " + write("nonsense", text));
  BOOST_TEST(o.status == 2);
  BOOST_TEST(o.err.find("did you mean") == std::string::npos, o.err);  // no hint for a far-off key
}

// The test and the tubecert program are compiled with the same flags (CMAKE_CXX_FLAGS), so
// this says whether the program has AddressSanitizer (the sanitize preset).
#if defined(__SANITIZE_ADDRESS__)
#define TUBECERT_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TUBECERT_TEST_ASAN 1
#endif
#endif

BOOST_AUTO_TEST_CASE(running_out_of_memory_is_a_limit_with_a_message_not_a_crash) {
  // The option itself, in every build: a size in GiB, 0 for none.
  for (const std::string v : {"-1", "nan", "inf", "lots"}) {
    const Outcome bad = run_err("--memory-limit " + v + " bounds " + kRef);
    BOOST_TEST(bad.status == 2, v);
    BOOST_TEST(bad.err.find("--memory-limit") != std::string::npos, bad.err);
  }
  BOOST_TEST(run_cli("--memory-limit 0 bounds " + kRef).status == 0);
  const auto out = temp_dir("oom");
#ifdef TUBECERT_TEST_ASAN
  // AddressSanitizer reserves terabytes of shadow address space before main, and its
  // operator new reports and aborts instead of throwing std::bad_alloc: under an address-space
  // limit (RLIMIT_AS) its allocator cannot map memory, so the out-of-memory path below (exit 3
  // with its message) cannot run in this build. What must still hold: a limit the program cannot
  // honour never gives a successful run, and publishes nothing.
  BOOST_TEST_MESSAGE("AddressSanitizer build: --memory-limit cannot be honoured, checking that it never succeeds");
  const Outcome o = run_err("--memory-limit 0.3 --out " + out.string() + " bounds " + kRef + " --json");
  BOOST_TEST(o.status != 0, o.err);
  BOOST_TEST(std::filesystem::is_empty(out));
#else
  // 200000 steps of simulate-l1 as JSON need about 250 MB resident, more address space than
  // these limits. At several limits, since where the first allocation fails decides whether the
  // unwinding must allocate too (a large nlohmann::json being destroyed; without the reserve of
  // main.cpp that second failure aborted the process, status 134, at 0.1 to 0.3 GiB).
  for (const std::string limit : {"0.1", "0.15", "0.2"}) {
    const Outcome o =
        run_err("--memory-limit " + limit + " --out " + out.string() + " simulate-l1 " + kRef + " --steps 200000 --json");
    BOOST_TEST(o.status == 3, limit << ": " << o.err);
    BOOST_TEST(o.err.find("out of memory (--memory-limit reached)") != std::string::npos, o.err);
    BOOST_TEST(std::filesystem::is_empty(out));
  }
  BOOST_TEST(run_cli("--memory-limit 0.3 bounds " + kRef).status == 0);  // a small run fits
#endif
}

// ---- The second hostile-input probe (issue 12, at 6defcc5) ----------------------------------

BOOST_AUTO_TEST_CASE(option_values_follow_one_rule_for_every_command) {
  struct Case {
    std::string args;
    const char* names;  // what the message must name
  };
  const std::string sweep = "sweep " + kRef + " --controllers LQR ";
  const Case cases[] = {
      // Counts that would crash or exhaust the machine are refused up front.
      {sweep + "--grid-step 1 --threads 100000", "--threads"},
      {"disturbance " + kRef + " --no-random --no-adversarial --steps 99999999", "--steps"},
      {"proofs-check " + kRef + " --steps 2147483647", "--steps"},
      // Numbers by the problem file's rule (io/user_number.h).
      {sweep + "--grid-step 1e400", "double can hold"},
      {sweep + "--grid-step 0." + std::string(100, '5'), "at most 64 characters"},
      {sweep + "--grid-step 1e-300", "at most 20000000 grid points"},
      {"--time-limit 0x10 bounds " + kRef, "--time-limit"},
      {"--max-facets 99999999999999999999 bounds " + kRef, "--max-facets"},
      {"disturbance " + kRef + " --beta -1e-10", "a number from 0 to 1"},
      // A value is never empty.
      {"--out '' bounds " + kRef, "--out"},
      {sweep + "--grid-step ''", "--grid-step"},
      {"sets " + kRef + " --svg ''", "--svg"},
      // Lists: no empty entries, given once.
      {"simulate " + kRef + " --x0 1,,1", "none empty"},
      {"simulate " + kRef + " --x0 1 --x0 2", "--x0"},
      {"simulate-l1 " + kRef + " --r 1,,2", "--r"},
      {"simulate " + kRef + " --x0 1,2,3", "2 comma-separated numbers"},
      {sweep.substr(0, sweep.size() - 4) + "LQR,", "an empty name"},
      // A start outside X is bad input, as evaluation.trajectory_x0 outside X is.
      {"simulate " + kRef + " --x0 100,100", "inside X"},
      // A grid with a single point along an axis (δ wider than X) certifies nothing.
      {"certify " + kRef + " --no-adversarial --grid-step 11", "at least two points along every axis"},
  };
  for (const Case& c : cases) {
    const Outcome o = run_err(c.args);
    BOOST_TEST(o.status == 2, c.args << ": " << o.err);
    BOOST_TEST(o.err.find(c.names) != std::string::npos, c.args << ": " << o.err);
    BOOST_TEST(o.err.find("internal") == std::string::npos, c.args);
  }
  // What the rule accepts: a fraction (read exactly, passed on as the nearest double), an
  // integer in exponent form, and a time limit beyond the clock's range (no limit).
  BOOST_TEST(run_cli("simulate " + kRef + " --x0 1/2,0 --controller LQR").status == 0);
  BOOST_TEST(run_cli("--max-facets 1e3 bounds " + kRef).status == 0);
  BOOST_TEST(run_cli("--time-limit 1e300 sets " + kRef).status == 0);
}

BOOST_AUTO_TEST_CASE(the_estimators_stop_at_the_time_limit) {
  const Outcome o = run_err("--time-limit 1 disturbance " + kRef + " --no-adversarial --runs 2000000000 --steps 1");
  BOOST_TEST(o.status == 3, o.err);
  BOOST_TEST(o.err.find("randomised estimate") != std::string::npos, o.err);
}

BOOST_AUTO_TEST_CASE(a_file_name_that_is_not_utf8_is_carried_into_the_json) {
  const auto dir = temp_dir("latin1_name");
  const std::string f = (dir / "ref\xff.yaml").string();
  std::ofstream(f, std::ios::binary) << read_file(kRef);
  const tubecert_test::CliRun r = run_cli("sets '" + f + "' --json");
  BOOST_TEST(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);  // valid UTF-8, or this throws
  BOOST_TEST(j.dump().find("ref\xef\xbf\xbd.yaml") != std::string::npos);  // the byte as U+FFFD
}

BOOST_AUTO_TEST_CASE(a_failed_run_leaves_no_directory_and_a_report_no_stale_figure) {
  if (std::filesystem::exists("/dev/full")) {
    const auto base = temp_dir("no_dirs");
    BOOST_TEST(run_cli("--out " + (base / "a" / "b").string() + " bounds " + kRef + " > /dev/full").status == 2);
    BOOST_TEST(std::filesystem::is_empty(base));  // neither a/ nor a/b/ was left behind
  }
  // An earlier run's figure that this report does not draw goes; other files stay.
  const auto out = temp_dir("stale");
  std::ofstream(out / "eval_from_an_earlier_run.svg") << "<svg/>";
  std::ofstream(out / "notes.txt") << "mine";
  BOOST_REQUIRE(run_cli("--out " + out.string() + " reproduce " + kRef + " --grid-step 1 --no-adversarial").status == 0);
  BOOST_TEST(!std::filesystem::exists(out / "eval_from_an_earlier_run.svg"));
  BOOST_TEST(std::filesystem::exists(out / "notes.txt"));
  BOOST_TEST(std::filesystem::exists(out / "report.json"));
}

BOOST_AUTO_TEST_CASE(help_that_cannot_be_written_is_an_error) {
  if (!std::filesystem::exists("/dev/full")) return;
  BOOST_TEST(run_cli("--help > /dev/full").status == 2);
  BOOST_TEST(run_cli("--version > /dev/full").status == 2);
  BOOST_TEST(run_cli("--help > /dev/null").status == 0);
}

BOOST_AUTO_TEST_CASE(the_parts_of_a_merge_are_checked_like_any_input) {
  const auto dir = temp_dir("merge_parts");
  for (int i = 1; i <= 2; ++i)
    BOOST_REQUIRE(run_cli("--out " + dir.string() + " sweep " + kRef + " --grid-step 1 --controllers LQR,RMPC --shard " +
                          std::to_string(i) + "/2")
                      .status == 0);
  const std::string s1 = (dir / "sweep-shard-1-of-2.json").string(), s2 = (dir / "sweep-shard-2-of-2.json").string();
  BOOST_REQUIRE(run_cli("merge " + kRef + " " + s1 + " " + s2).status == 0);
  const nlohmann::json part = nlohmann::json::parse(read_file(s1));
  const auto tampered = [&](const std::string& name, auto change) {
    nlohmann::json j = part;
    change(j);
    const std::string f = (dir / (name + ".json")).string();
    std::ofstream(f) << j.dump();
    return f;
  };
  struct Case {
    std::string first;
    const char* message;
  };
  const std::string fifo = (dir / "fifo").string();
  BOOST_REQUIRE(tubecert_test::run_shell("mkfifo " + fifo).status == 0);
  const Case cases[] = {
      {"/dev/zero", "a device"},
      {dir.string(), "a directory"},
      {fifo, "a FIFO"},  // would block the read forever
      {tampered("qp", [](nlohmann::json& j) { j["qp_count"] = -5; }), "qp_count: expected an integer from 0"},
      {tampered("qp_sum", [](nlohmann::json& j) { j["qp_count"] = j["qp_count"].get<int>() + 1; }),
       "the sum of the points' qp_count"},
      {tampered("steps", [](nlohmann::json& j) { j["controllers"][0]["steps"][0] = -3; }), "steps[0]"},
      {tampered("steps_float", [](nlohmann::json& j) { j["controllers"][0]["steps"][0] = 1.5; }), "steps[0]"},
      {tampered("cost", [](nlohmann::json& j) { j["controllers"][0]["cost"][0] = -1.0; }), "cost[0]"},
      {tampered("index_float", [](nlohmann::json& j) { j["shard"]["index"] = 1.5; }), "shard.index"},
      {tampered("count", [](nlohmann::json& j) { j["shard"]["count"] = 1000000000000000LL; }),
       "got 1000000000000000"},  // as given, not truncated
      {tampered("index_huge", [](nlohmann::json& j) { j["shard"]["index"] = 10000000000000000000ULL; }),
       "got 10000000000000000000"},
      {tampered("unknown", [](nlohmann::json& j) { j["extra"] = 1; }), "an unknown key"},
      {tampered("unknown_column", [](nlohmann::json& j) { j["controllers"][0]["extra"] = 1; }), "controllers[0].extra"},
      {tampered("grid", [](nlohmann::json& j) { j["grid_step"] = "1/3"; }), "shards 1 and 2 have different grids"},
  };
  for (const Case& c : cases) {
    const Outcome o = run_err("merge " + kRef + " " + c.first + " " + s2);
    BOOST_TEST(o.status == 2, c.first << ": " << o.err);
    BOOST_TEST(o.err.find(c.message) != std::string::npos, c.first << ": " << o.err);
  }
  // The problem file follows the same rule.
  const Outcome o = run_err("bounds " + fifo);
  BOOST_TEST(o.status == 2);
  BOOST_TEST(o.err.find("a FIFO") != std::string::npos, o.err);
}

BOOST_AUTO_TEST_CASE(options_that_would_do_nothing_or_nonsense_are_refused) {
  struct Case {
    std::string args;
    const char* message;
  };
  const Case cases[] = {
      {"bounds " + kRef + " --gamma0 1e-300", "above gamma0*"},  // the help says it must exceed gamma0*
      {"bounds " + kRef + " --l1-tol 1e300", "--l1-tol"},         // not a premise failure: bad usage
      {"sweep " + kRef + " --grid-step 1 --points", "--out DIR"},  // --points writes a file only
      {"sets " + kRef + " --exact", "--json, --out DIR or --mpt3"},
      {"report " + kRef, "unknown command 'report'"},
      {"--x0 1 bounds " + kRef, "not expected"},  // a misplaced option is not an unknown command
      // Compared exactly: the double nearest 0.01 is above it, and so is this value.
      {"bounds " + kRef + " --l1-tol 0.0100000000000000001", "--l1-tol"},
      {"simulate-l1 " + kRef + " --x0 -5.000000000000000000001,0", "inside X"},  // its double is -5
      {"sweep " + kRef + " --grid-step 1 --shard 1/20000001", "N <= 20000000"},  // merge's limit too
      {"--out /tmp sweep " + kRef + " --grid-step 1 --shard 1/2 --points", "no --shard"},
      {"sets " + kSource + "/examples/three_state.yaml --svg /tmp", "a 2-D problem"},
      {"disturbance " + kRef + " --method \xff", "'\\xFF'"},  // a choice's value is shown escaped
      {"sets " + kRef + " --svg /tmp/" + std::string(5000, 'd'), "bytes in all"},  // too long: cut, exit 2
  };
  for (const Case& c : cases) {
    const Outcome o = run_err(c.args);
    BOOST_TEST(o.status == 2, c.args << ": " << o.err);
    BOOST_TEST(o.err.find(c.message) != std::string::npos, c.args << ": " << o.err);
  }
  BOOST_TEST(run_cli("--json bounds " + kRef + " --gamma0 1000").status == 0);  // above gamma0* (about 502)
#ifndef TUBECERT_TEST_ASAN  // AddressSanitizer cannot run under an address-space limit (above)
  const Outcome threads = run_err("--memory-limit 4 sweep " + kRef + " --grid-step 1 --threads 400");
  BOOST_TEST(threads.status == 2, threads.err);
  BOOST_TEST(threads.err.find("at most 128 threads") != std::string::npos, threads.err);
#endif
}
