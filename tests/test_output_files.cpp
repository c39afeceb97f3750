// The all-or-nothing result writer (io/output_files.h), alone and through the CLI: nothing is
// published before commit, a failed run leaves nothing, links are replaced and never followed,
// concurrent runs into one directory leave whole files.
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "tubecert/io/output_files.h"

using namespace tubecert;
namespace fs = std::filesystem;

namespace {

const std::string kReference = std::string(TUBECERT_SOURCE_DIR) + "/examples/reference.yaml";

fs::path fresh_dir(const std::string& name) { return tubecert_test::fresh_temp_dir("test_output_files", name); }

std::string read_file(const fs::path& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

int status_of(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

BOOST_AUTO_TEST_CASE(nothing_appears_before_commit_and_everything_after) {
  const fs::path d = fresh_dir("commit");
  {
    io::OutputFiles out;
    out.stage(d / "a.json", "{\"a\": 1}\n", "--out");
    out.stage(d / "sub" / "b.svg", "<svg/>\n", "--svg");
    out.stage(d / "a.json", "{\"a\": 2}\n", "--out");  // staged twice: the later text wins
    BOOST_TEST(!fs::exists(d / "a.json"));
    BOOST_TEST(!fs::exists(d / "sub" / "b.svg"));
    BOOST_TEST(out.size() == 2u);
    out.commit();
  }
  BOOST_TEST(read_file(d / "a.json") == "{\"a\": 2}\n");
  BOOST_TEST(read_file(d / "sub" / "b.svg") == "<svg/>\n");
  BOOST_TEST(entries(d) == (std::vector<std::string>{"a.json", "sub"}));
  BOOST_TEST(entries(d / "sub") == std::vector<std::string>{"b.svg"});
}

BOOST_AUTO_TEST_CASE(an_uncommitted_run_leaves_no_file) {
  const fs::path d = fresh_dir("discard");
  {
    io::OutputFiles out;
    out.stage(d / "a.json", "x", "--out");
    BOOST_TEST(entries(d).size() == 1u);  // the temporary
  }
  BOOST_TEST(entries(d).empty());
}

BOOST_AUTO_TEST_CASE(a_link_at_the_target_is_replaced_not_followed) {
  const fs::path d = fresh_dir("link");
  std::ofstream(d / "victim") << "precious";
  fs::create_symlink(d / "victim", d / "a.json");
  io::OutputFiles out;
  out.stage(d / "a.json", "new", "--out");
  out.commit();
  BOOST_TEST(!fs::is_symlink(d / "a.json"));
  BOOST_TEST(read_file(d / "a.json") == "new");
  BOOST_TEST(read_file(d / "victim") == "precious");
}

BOOST_AUTO_TEST_CASE(an_unwritable_location_is_an_output_error_naming_the_option) {
  const fs::path d = fresh_dir("unwritable");
  std::ofstream(d / "plain") << "a regular file";
  io::OutputFiles out;
  try {
    out.stage(d / "plain" / "x.svg", "x", "--svg");
    BOOST_FAIL("expected OutputError");
  } catch (const io::OutputError& e) {
    BOOST_TEST(e.key() == "--svg");
    BOOST_TEST(e.file() == (d / "plain" / "x.svg").string());
  }
  fs::create_directories(d / "dir.json");
  BOOST_CHECK_THROW(out.stage(d / "dir.json", "x", "--out"), io::OutputError);
  BOOST_TEST(out.size() == 0u);
  BOOST_TEST(entries(d) == (std::vector<std::string>{"dir.json", "plain"}));
}

BOOST_AUTO_TEST_CASE(cli_a_run_that_fails_late_publishes_nothing) {
  const fs::path d = fresh_dir("cli_late_failure");
  std::ofstream(d / "regular") << "not a directory";
  const std::string cmd = std::string(TUBECERT_CLI) + " --out " + (d / "out").string() + " sets " + kReference +
                          " --svg " + (d / "regular").string() + " >/dev/null 2>&1";
  BOOST_TEST(status_of(cmd) == 2);
  BOOST_TEST(!fs::exists(d / "out" / "sets.json"));
  if (fs::exists(d / "out")) BOOST_TEST(entries(d / "out").empty());
}

BOOST_AUTO_TEST_CASE(cli_concurrent_runs_into_one_directory_leave_whole_files) {
  const fs::path d = fresh_dir("cli_concurrent");
  std::string script;
  for (int i = 0; i < 8; ++i)
    script += std::string(TUBECERT_CLI) + " --out " + d.string() + " bounds " + kReference +
              " >/dev/null 2>&1 || echo fail >> " + (d.parent_path() / "concurrent_failures").string() + " &\n";
  fs::remove(d.parent_path() / "concurrent_failures");
  BOOST_TEST(status_of("sh -c '" + script + "wait'") == 0);
  BOOST_TEST(!fs::exists(d.parent_path() / "concurrent_failures"));
  BOOST_TEST(entries(d) == std::vector<std::string>{"bounds.json"});
  const nlohmann::json j = nlohmann::json::parse(read_file(d / "bounds.json"));  // throws if spliced
  BOOST_TEST(j.at("k_g_exact").get<std::string>() == "5/17");
}

BOOST_AUTO_TEST_CASE(the_signal_cleanup_removes_staged_temporaries_and_spares_published_files) {
  const fs::path d = fresh_dir("signal_cleanup");
  io::OutputFiles published;
  published.stage(d / "done.json", "{}\n", "--out");
  published.commit();
  io::OutputFiles pending;
  pending.stage(d / "a.json", "{\"a\": 1}\n", "--out");
  pending.stage(d / "b.svg", "<svg/>\n", "--svg");
  BOOST_TEST(entries(d).size() == 3u);  // done.json and two temporaries
  io::unlink_staged_temporaries();      // what the SIGINT/SIGTERM handler does first
  BOOST_TEST(entries(d) == std::vector<std::string>{"done.json"});
  BOOST_TEST(read_file(d / "done.json") == "{}\n");
}

BOOST_AUTO_TEST_CASE(cli_a_run_stopped_by_a_signal_exits_128_plus_the_signal_and_writes_nothing) {
  // A long run (a slow pole: 194 mRPI terms and their certificates take minutes), stopped after
  // two seconds (its handlers are long installed) by each signal.
  const fs::path d = fresh_dir("signal_cli");
  const std::string slow = std::string(TUBECERT_SOURCE_DIR) + "/tests/data/probe2/limits_slow_pole.yaml";
  for (const auto& [sig, status] : {std::pair{"INT", 130}, std::pair{"TERM", 143}}) {
    const fs::path out = d / (std::string("out_") + sig);
    const std::string script = "sh -c '" + std::string(TUBECERT_CLI) + " --out " + out.string() + " sets " +
                               slow + " >/dev/null 2>&1 & p=$!; sleep 2; kill -" + sig +
                               " $p; wait $p; exit $?'";
    BOOST_TEST(status_of(script) == status, sig);
    BOOST_TEST((!fs::exists(out) || fs::is_empty(out)), sig);
  }
}
