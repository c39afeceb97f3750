#include "cli/memory_guard.h"

#include <execinfo.h>
#include <gmp.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "io/json_util.h"
#include "tubecert/io/output_files.h"

namespace tubecert::cli {
namespace {

constexpr const char* kMessage =
    "out of memory (--memory-limit reached); nothing was written (a coarser grid, fewer steps or a larger "
    "mrpi_epsilon need less)";
constexpr int kStatus = 3;

// Given back at the first failed allocation, so that the unwinding after it can allocate
// (nlohmann::json's destructor moves the children of a large array into a vector of its own; a
// second failure inside that noexcept destructor would abort).
constexpr std::size_t kReserve = std::size_t{32} << 20;
std::atomic<void*> g_reserve{nullptr};  // atomic: allocations fail on any thread
std::atomic<bool> g_failed{false};
// Formatted while memory is plentiful: the end below must not allocate.
std::string* g_stderr_line = nullptr;
std::string* g_json_line = nullptr;

void write_all(int fd, const std::string* s) {
  if (!s) return;
  std::size_t done = 0;
  while (done < s->size()) {
    const ssize_t w = ::write(fd, s->data() + done, s->size() - done);
    if (w <= 0) return;
    done += static_cast<std::size_t>(w);
  }
}

void give_back_reserve() noexcept {
  g_failed = true;
  std::free(g_reserve.exchange(nullptr));  // once, whichever thread comes first
}

// Async-signal-safe: unlink, write and _exit only.
[[noreturn]] void end_out_of_memory() noexcept {
  io::unlink_staged_temporaries();
  write_all(STDERR_FILENO, g_stderr_line);
  write_all(STDOUT_FILENO, g_json_line);
  ::_exit(kStatus);
}

void on_new_failure() {
  give_back_reserve();
  throw std::bad_alloc();
}

void* gmp_allocate(std::size_t n) {
  void* p = std::malloc(n);
  if (!p) {
    give_back_reserve();
    end_out_of_memory();
  }
  return p;
}

void* gmp_reallocate(void* old, std::size_t, std::size_t n) {
  void* p = std::realloc(old, n);
  if (!p && n != 0) {
    give_back_reserve();
    end_out_of_memory();
  }
  return p;
}

void gmp_free(void* p, std::size_t) { std::free(p); }

std::terminate_handler g_previous_terminate = nullptr;
void on_terminate() {
  if (g_failed) end_out_of_memory();
  // Not ours: the usual end, with the runtime's own message (the SIGABRT handler passes it on).
  if (g_previous_terminate) g_previous_terminate();
  std::abort();
}

void on_abort(int) {
  if (g_failed) end_out_of_memory();
  // An abort that no failed allocation explains: the default action, unchanged.
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGABRT, &sa, nullptr);
  ::raise(SIGABRT);
}

}  // namespace

const char* out_of_memory_message() { return kMessage; }

bool install_memory_limit(double bytes, bool json) {
  // Load the unwinder's library now: glibc opens libgcc_s on first use, and under the limit
  // that open can fail ("libgcc_s.so.1 must be installed for unwinding to work", an abort).
  void* frames[4];
  (void)::backtrace(frames, 4);

  g_stderr_line = new std::string(std::string("tubecert: limit: ") + kMessage + "\n");
  if (json) {
    nlohmann::json j;
    j["error"] = {{"kind", "limit"}, {"message", kMessage}, {"file", ""}, {"key", ""}};
    j["exit_status"] = kStatus;
    g_json_line = new std::string(io::dump_json(j, 2) + "\n");
  }

  struct rlimit rl {};
  rl.rlim_cur = rl.rlim_max = bytes >= 1.8e19 ? RLIM_INFINITY : static_cast<rlim_t>(bytes);
  if (::setrlimit(RLIMIT_AS, &rl) != 0) return false;

  g_reserve = std::malloc(kReserve);  // within the limit
  std::set_new_handler(on_new_failure);
  ::mp_set_memory_functions(gmp_allocate, gmp_reallocate, gmp_free);
  g_previous_terminate = std::set_terminate(on_terminate);
  struct sigaction sa {};
  sa.sa_handler = on_abort;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGABRT, &sa, nullptr);
  return true;
}

}  // namespace tubecert::cli
