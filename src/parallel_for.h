// A loop over independent indices on a few std::threads, for the library's coarse parallel work
// (tune's candidates, proofs-check's scenario blocks). Private to the libraries (src/).
//
// parallel_for(count, threads, f) calls f(0) … f(count − 1), each once, on up to `threads`
// threads (<= 0: the hardware's threads), handing the indices out in increasing order.
//   * Errors: when calls throw, the exception of the lowest index that threw is rethrown after
//     every thread has ended (the same error whatever the number of threads); indices above an
//     index known to have thrown are not started.
//   * Limits: the caller's open LimitStage names are opened on each worker thread too, so a
//     limit reached there names the same stage as on the calling thread.
//   * No more threads to be had (std::system_error, std::bad_alloc): the threads started and the
//     calling thread share the indices.
// f must be safe to call concurrently for different indices.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tubecert/limits.h"

namespace tubecert::detail {

/// `threads` with 0 (or less) read as the hardware's threads; at least 1.
inline int resolve_threads(int threads) {
  return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

template <class F>
void parallel_for(int count, int threads, F f) {
  std::atomic<int> next{0};
  std::mutex m;
  int failed_at = count;  // the lowest index that threw (count: none), under m
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= count) return;
      {
        const std::lock_guard<std::mutex> lock(m);
        if (i > failed_at) return;  // a lower index failed: nothing above it is started
      }
      try {
        f(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (i < failed_at) failed_at = i, error = std::current_exception();
      }
    }
  };
  const int t = std::min(resolve_threads(threads), count);
  if (t > 1) {
    const std::string stage = LimitStage::current();
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(t - 1));
    try {
      for (int k = 1; k < t; ++k)
        pool.emplace_back([&] {
          std::optional<LimitStage> open;
          try {
            if (!stage.empty()) open.emplace(stage);
          } catch (...) {  // no memory for the name: the work runs, its messages without it
          }
          work();
        });
    } catch (...) {  // no more threads (std::system_error, std::bad_alloc): those started and this one do the rest
    }
    work();
    for (std::thread& th : pool) th.join();
  } else {
    work();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace tubecert::detail
