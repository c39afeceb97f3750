// Helpers shared by the libFuzzer harnesses of tests/fuzz (not a harness itself).
//
// A harness turns the fuzzer's bytes into structured input with ByteReader and states its
// oracles with require(): a violated oracle prints what failed and aborts, which libFuzzer
// (and the replay driver) report as a crash with the input that caused it.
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

/// An oracle: when `ok` is false, print the harness name and the message, then abort.
inline void require(bool ok, const char* harness, const std::string& what) {
  if (ok) return;
  std::fprintf(stderr, "\n%s: ORACLE VIOLATED: %s\n", harness, what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Exact equality of two matrices or vectors of any sizes (false if the sizes differ).
template <class X, class Y>
bool same(const Eigen::MatrixBase<X>& a, const Eigen::MatrixBase<Y>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a.cwiseEqual(b).all();
}

}  // namespace tubecert_fuzz
