// Helpers shared by the libFuzzer harnesses of tests/fuzz (not a harness itself).
//
// A harness turns the fuzzer's bytes into structured input with ByteReader and states its
// oracles with FUZZ_REQUIRE(): a violated oracle prints where and what failed and aborts,
// which libFuzzer (and the replay driver) report as a crash with the input that caused it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <Eigen/Core>

namespace tubecert_fuzz {

/// Reads small integers from the fuzzer's bytes. Once the bytes run out every read gives the
/// lowest value of its range, so any input decodes to something (short inputs, small cases).
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

  /// An integer in [lo, hi] (hi - lo < 256).
  int in_range(int lo, int hi) {
    const int span = hi - lo + 1;
    return lo + static_cast<int>(byte() % span);
  }

  bool flag() { return (byte() & 1u) != 0; }
  bool exhausted() const { return pos_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Prints the harness, the oracle's place in the source and what failed, then aborts.
[[noreturn]] inline void fail(const char* harness, const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "\n%s: ORACLE VIOLATED at %s:%d: %s\n", harness, file, line, what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace tubecert_fuzz

/// An oracle: when `ok` is false, report where and what (the message, built only then, since
/// the oracles run in the fuzzer's hot loop) and abort. Needs a `kHarness` name in scope.
#define FUZZ_REQUIRE(ok, ...) \
  ((ok) ? void() : ::tubecert_fuzz::fail(kHarness, __FILE__, __LINE__, std::string(__VA_ARGS__)))

namespace tubecert_fuzz {

/// Exact equality of two matrices or vectors of any sizes (false if the sizes differ).
template <class X, class Y>
bool same(const Eigen::MatrixBase<X>& a, const Eigen::MatrixBase<Y>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a.cwiseEqual(b).all();
}

}  // namespace tubecert_fuzz
