// Replays a fuzzing corpus without libFuzzer: calls the harness's LLVMFuzzerTestOneInput on
// the empty input and on every regular file of each directory (or file) named on the command
// line, in sorted order. Used by the CTest tests fuzz_replay_<harness> (any compiler).
//
// A crash or a violated oracle aborts the process, so the test fails; the last "replay:" line
// printed names the input. Exit status 2 when an argument is missing, unreadable or a
// directory holds no file: a replay of nothing must not pass.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

namespace {

bool run_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
    return false;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::fprintf(stderr, "replay: %s (%zu bytes)\n", path.c_str(), bytes.size());
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  LLVMFuzzerTestOneInput(nullptr, 0);
  std::size_t count = 0;
  for (int a = 1; a < argc; ++a) {
    const fs::path arg(argv[a]);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(arg, ec))
        if (entry.is_regular_file()) files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) {
        std::fprintf(stderr, "replay: %s holds no file\n", arg.c_str());
        return 2;
      }
      for (const auto& f : files) {
        if (!run_file(f)) return 2;
        ++count;
      }
    } else {
      if (!run_file(arg)) return 2;
      ++count;
    }
  }
  std::printf("replay: %zu inputs (and the empty input) ran without a finding\n", count);
  return 0;
}
