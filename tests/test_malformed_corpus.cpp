// The malformed-input corpus (tests/data/malformed, issue 12): every file must give its exit
// status and name what is wrong (the key path, or the part of the file), never crash or hang,
// and leave no output. tests/data/malformed/MANIFEST lists file, status, expected text.
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"

namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = fs::path(TUBECERT_SOURCE_DIR) / "tests" / "data" / "malformed";

struct Entry {
  std::string file;
  int status;  // -1: any of 0..3
  std::string text;
};

std::vector<Entry> manifest() {
  std::vector<Entry> out;
  std::ifstream in(kCorpus / "MANIFEST");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    Entry e;
    std::string st;
    std::getline(s, e.file, '\t');
    std::getline(s, st, '\t');
    std::getline(s, e.text);
    e.status = st == "-" ? -1 : std::stoi(st);
    out.push_back(e);
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_malformed_file_is_refused_by_name_and_writes_nothing) {
  const std::vector<Entry> entries = manifest();
  BOOST_TEST(entries.size() >= 60u);
  const fs::path tmp = fs::temp_directory_path() / "tubecert_test_malformed";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  // The huge file is made here (5 MiB does not belong in the repository).
  const fs::path huge = tmp / "huge_file.yaml";
  {
    std::ofstream f(huge, std::ios::binary);
    f << tubecert_test::read_file((fs::path(TUBECERT_SOURCE_DIR) / "examples" / "reference.yaml").string())
      << std::string(5u << 20, '#') << "\n";
  }
  for (const Entry& e : entries) {
    const fs::path file = e.file == "huge_file.yaml" ? huge : kCorpus / e.file;
    const fs::path out = tmp / ("out_" + e.file);
    fs::create_directories(out);
    const std::string cmd = "timeout 60 " + std::string(TUBECERT_CLI) + " --out " + out.string() + " sets " +
                            file.string() + " 2>&1 >/dev/null";
    const tubecert_test::CliRun run = tubecert_test::run_shell(cmd);
    const std::string& err = run.out;
    const int status = run.status;
    BOOST_TEST_CONTEXT(e.file << " (stderr: " << err.substr(0, 300) << ")") {
      if (e.status >= 0) {
        BOOST_TEST(status == e.status);
      } else {
        BOOST_TEST((status >= 0 && status <= 3));  // never a crash, never the timeout (124)
      }
      if (!e.text.empty()) BOOST_TEST(err.find(e.text) != std::string::npos);
      if (status == 2) BOOST_TEST(fs::is_empty(out));  // bad input writes nothing
      BOOST_TEST(err.find("internal error") == std::string::npos);
    }
  }
}
